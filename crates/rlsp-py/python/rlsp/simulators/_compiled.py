""":class:`~rlsp.simulators.attributes.AttributeAdapter`'s save and
restore compiled for one :class:`~rlsp.simulators._plan.Plan`: the
attributes and what each held at the reset are known once the plan is
built, so each becomes a few inline lines of one function (its dict key,
its reference and its checks as constants), with no loop, call or
container per attribute. A value of another kind than expected goes
through the attribute's part function (save) or the generic thaw
(restore), so the compiled functions give exactly what the plan's loop
gives; they only make the common case cheap.

``save_function(plan, ...)`` returns ``f(values)``, the snapshot of the
instance dict ``values``.
``restore_function(plan, ...)`` returns ``f(values, snapshot)``,
True once it has restored, False where the attributes never changed are
not as it expects (the caller then goes through every attribute).

The source holds no value of the environment's: every reference, object
and check is a name of the function's namespace, and an attribute's name
is the literal of it (its repr, for an exact str) or, for a str subclass,
a name of the namespace too (its repr is its own code). So a source's
compiled code serves every plan with that source, whatever their
constants (``_CODE`` is keyed by the source alone)."""

from __future__ import annotations

from operator import is_
from types import CodeType
from typing import Any, Callable, Dict, Hashable, List, Optional, Tuple

import numpy as np

from rlsp.simulators._snapshot import _ARRAY, _ATOM, _BARE, _NAN, _SET, SAME, _plain_set, thaw

#: Arrays up to this size keep a private copy per value for restore
#: (copying one is several times faster than rebuilding it from its
#: bytes), and at most this many per attribute (then the copies start over).
TEMPLATE_BYTES = 4096
TEMPLATES = 1 << 16

_ndarray = np.ndarray


def _is_array(ref: Any) -> bool:
    return type(ref) is tuple and len(ref) == 4 and ref[0] is _ARRAY


def _is_bool(ref: Any) -> bool:
    return type(ref) is tuple and len(ref) == 3 and ref[0] is _ATOM and ref[1] is bool


def _array_dict(value: Any) -> bool:
    """A dict of bare keys and arrays (a table of directions): checked inline."""
    return (
        type(value) is dict
        and 0 < len(value) <= 16
        and all(type(k) in _BARE for k in value)
        and all(type(v) is _ndarray and not v.dtype.hasobject for v in value.values())
    )


#: The compiled code of each source built so far (the same environment's
#: plans have the same source, their constants apart): compiling costs a
#: millisecond, running the code (defining the function) a microsecond.
_CODE: Dict[str, CodeType] = {}
_MOST_CODE = 1024


def _same_set(value: Any, ref: Any) -> bool:
    """Whether a set of bare items freezes, as it is now, to ``ref``."""
    return type(ref) is tuple and len(ref) == 3 and ref[0] is _SET and ref[1] == (type(value) is set) and frozenset(value) == ref[2]


def _key(ns: Dict[str, Any], i: int, n: str) -> str:
    """The source of attribute ``i``'s key ``n``: a literal where it is
    exactly a str (a str's repr is a literal of it, whatever it holds:
    quotes, newlines, code), else a constant of the namespace (a str
    subclass's repr is its own code, not its value's literal)."""
    if type(n) is str:
        return repr(n)
    ns[f"name{i}"] = n
    return f"name{i}"


def _build(source: List[str], namespace: Dict[str, Any], name: str) -> Any:
    text = "\n".join(source)
    code = _CODE.get(text)
    if code is None:
        if len(_CODE) >= _MOST_CODE:
            _CODE.clear()
        code = _CODE[text] = compile(text, f"<AttributeAdapter.{name}>", "exec")
    exec(code, namespace)  # noqa: S102 - our own source, its constants in namespace
    return namespace[name]


def save_function(plan: Any, reference: Dict[str, Hashable], objects: Dict[str, Any], changed: set) -> "Callable[[Any], tuple]":
    """The compiled save of ``plan`` (see the module's docs). ``changed``
    is the adapter's own set: a part that is not SAME adds its name."""
    ns: Dict[str, Any] = {"SAME": SAME, "_ARRAY": _ARRAY, "ndarray": _ndarray, "is_": is_, "mark": changed.add}
    src = ["def save(values):"]
    loud = {e[0] for e in plan.loud}
    for i, n, part_of in plan.entries:
        ref: Any = reference[n]
        ns[f"part{i}"] = part_of
        ns[f"ref{i}"] = ref
        key = _key(ns, i, n)
        src.append(f"    v = values[{key}]")
        if i not in loud:
            # Never changed, immutable: still the very object, its value.
            ns[f"q{i}"] = objects[n]
            src += [f"    if v is q{i}:", f"        p{i} = SAME", "    else:", f"        p{i} = part{i}(v)"]
        elif _is_array(ref):
            # Frozen as freeze_array would, its dtype the reference's.
            ns[f"dtype{i}"], ns[f"shape{i}"], ns[f"data{i}"] = ref[1], ref[2], ref[3]
            src += [
                f"    if type(v) is ndarray and v.dtype is dtype{i}:",
                "        data = v.tobytes()",
                "        shape = v.shape",
                f"        p{i} = SAME if data == data{i} and shape == shape{i} else (_ARRAY, dtype{i}, shape, data)",
                "    else:",
                f"        p{i} = part{i}(v)",
            ]
        elif type(ref) in _BARE:
            ns[f"kind{i}"] = type(ref)
            src += [
                f"    if v is ref{i}:",
                f"        p{i} = SAME",
                f"    elif type(v) is kind{i}:",
                f"        p{i} = SAME if v == ref{i} else v",
                "    else:",
                f"        p{i} = part{i}(v)",
            ]
        elif _is_bool(ref):
            ns[f"atom{i}"], ns[f"other{i}"], ns[f"frozen_other{i}"] = ref[2], not ref[2], (_ATOM, bool, not ref[2])
            src += [
                f"    if v is atom{i}:",
                f"        p{i} = SAME",
                f"    elif v is other{i}:",
                f"        p{i} = frozen_other{i}",
                "    else:",
                f"        p{i} = part{i}(v)",
            ]
        elif n not in changed and _array_dict(thaw(ref)):
            # A constant table of arrays, looked at on every save (a step may
            # change one in place): its keys the very objects, in order, and
            # each array's dtype, shape and bytes as at the reset (the
            # reference's: the dict itself may have changed since); anything
            # else the part function's way.
            value = thaw(ref)
            ns[f"keys{i}"] = tuple(value)
            names = [f"x{i}_{k}" for k in range(len(value))]
            checks = []
            for k, x in enumerate(value.values()):
                ns[f"d{i}_{k}"], ns[f"s{i}_{k}"], ns[f"b{i}_{k}"] = x.dtype, x.shape, x.tobytes()
                checks.append(
                    f"type({names[k]}) is ndarray and {names[k]}.dtype is d{i}_{k} and {names[k]}.shape == s{i}_{k} "
                    f"and {names[k]}.tobytes() == b{i}_{k}"
                )
            src += [
                f"    if type(v) is dict and len(v) == {len(value)} and all(map(is_, v, keys{i})):",
                f"        {', '.join(names)}{',' if len(names) == 1 else ''} = v.values()",
                f"        p{i} = SAME if ({' and '.join(checks)}) else part{i}(v)",
                "    else:",
                f"        p{i} = part{i}(v)",
            ]
        elif n not in changed and type(objects.get(n)) in (set, frozenset) and _plain_set(objects[n]) and _same_set(objects[n], ref):
            # A constant set of bare items (or tuples of them): immutable
            # items, so holding the very objects, as many, means holding
            # its items. Checked against the order they iterate in at the
            # reset, then against the order of a set found equal before
            # (another environment's, by its id: the items' identity is what
            # is checked, so an id reused is harmless); anything else the
            # part function's way, and a set it finds equal remembered.
            ns[f"kind{i}"], ns[f"items{i}"] = type(objects[n]), tuple(objects[n])
            ns[f"seen{i}"], ns[f"never{i}"] = {}, (object(),) * len(objects[n])
            ns["learn"], ns["id"] = _learn, id
            src += [
                f"    if type(v) is kind{i} and len(v) == {len(objects[n])} and (all(map(is_, v, items{i})) or all(map(is_, v, seen{i}.get(id(v), never{i})))):",
                f"        p{i} = SAME",
                "    else:",
                f"        p{i} = part{i}(v)",
                f"        if p{i} is SAME:",
                f"            learn(seen{i}, v, kind{i})",
            ]
        else:
            src.append(f"    p{i} = part{i}(v)")
        src += [f"    if p{i} is not SAME:", f"        mark({key})"]
    parts = [f"p{i}" for i in range(plan.size)]
    src.append(f"    return ({', '.join(parts)}{',' if plan.size == 1 else ''})")
    return _build(src, ns, "save")


#: Most orders of equal sets remembered per attribute (then they start over).
_MOST_SEEN = 64


def _learn(seen: Dict[int, tuple], value: Any, kind: type) -> None:
    """Remembers the order of a set found to freeze to its reference (its
    items bare atoms or tuples of them, so immutable)."""
    if type(value) is kind and _plain_set(value):
        if len(seen) >= _MOST_SEEN:
            seen.clear()
        items: Any = value
        seen[id(value)] = tuple(items)


def template_cache() -> "Tuple[Callable[[bytes], Any], Callable[[Hashable], Any]]":
    """For one attribute, (the private copy of a frozen array's value by
    its bytes, or None; a fresh array of a frozen one). The private copy
    is made at the value's first restore and never handed out (so no step
    writes into it), looked up by the bytes alone (the caller has matched
    the dtype and shape); restore hands out copies of it."""
    templates: Dict[bytes, Any] = {}
    get = templates.get

    def fresh(frozen: Any) -> Any:
        template = get(frozen[3])
        if template is not None:
            return template.copy()
        template = thaw(frozen)
        if template.nbytes > TEMPLATE_BYTES:
            return template
        if len(templates) >= TEMPLATES:
            templates.clear()
        templates[frozen[3]] = template
        return template.copy()

    return get, fresh


def restore_function(
    plan: Any, reference: Dict[str, Hashable], objects: Dict[str, Any], changed: set, thaw_part: Callable[[Any], Any]
) -> "Optional[Callable[[Any, tuple], bool]]":
    """The compiled restore of ``plan`` (see the module's docs); None
    where an attribute it would write is not among the ``changed`` (the
    plan's loop handles that case). ``thaw_part`` is the generic thaw of
    a snapshot's part."""
    if any(n not in changed for _, n in plan.loud_names):
        return None
    ns: Dict[str, Any] = {"SAME": SAME, "_ARRAY": _ARRAY, "_ATOM": _ATOM, "thaw_part": thaw_part, "thaw": thaw}
    names = [f"s{i}" for i in range(plan.size)]
    src = ["def restore(values, snapshot):", f"    {', '.join(names)}{',' if plan.size == 1 else ''} = snapshot"]
    loud = {i for i, _ in plan.loud_names}
    still = [(i, n) for i, n in plan.all_names if i not in loud]
    if still:
        tests = []
        for i, n in still:
            ns[f"o{i}"] = objects[n]
            tests.append(f"s{i} is SAME and values[{_key(ns, i, n)}] is o{i}")
        src += [
            "    try:",
            f"        if not ({' and '.join(tests)}):",
            "            return False",
            "    except KeyError:",
            "        return False",
        ]
    for i, n in plan.loud_names:
        ref: Any = reference[n]
        key = _key(ns, i, n)
        src.append(f"    if s{i} is SAME:")
        if type(ref) is not tuple:
            ns[f"ref{i}"] = ref
            src.append(f"        values[{key}] = ref{i}")
        elif _is_array(ref):
            ns[f"template{i}"] = thaw(ref)
            src.append(f"        values[{key}] = template{i}.copy()")
        elif len(ref) == 3 and ref[0] is _ATOM and ref[2] is not _NAN and type(ref[2]) is not tuple:
            ns[f"ref{i}"] = ref[2]
            src.append(f"        values[{key}] = ref{i}")
        else:
            ns[f"ref{i}"] = ref
            src.append(f"        values[{key}] = thaw(ref{i})")
        if _is_array(ref):
            ns[f"dtype{i}"], ns[f"shape{i}"] = ref[1], ref[2]
            ns[f"copy{i}"], ns[f"fresh{i}"] = template_cache()
            src += [
                f"    elif type(s{i}) is tuple and len(s{i}) == 4 and s{i}[0] is _ARRAY and s{i}[1] is dtype{i} and s{i}[2] == shape{i}:",
                f"        t = copy{i}(s{i}[3])",
                f"        values[{key}] = t.copy() if t is not None else fresh{i}(s{i})",
            ]
        elif type(ref) in _BARE:
            # Another bare atom is itself.
            src += [f"    elif type(s{i}) is not tuple:", f"        values[{key}] = s{i}"]
        elif _is_bool(ref):
            src += [f"    elif type(s{i}) is tuple and len(s{i}) == 3 and s{i}[0] is _ATOM and s{i}[1] is bool:", f"        values[{key}] = s{i}[2]"]
        src += ["    else:", f"        values[{key}] = thaw_part(s{i})"]
    src.append("    return True")
    return _build(src, ns, "restore")
