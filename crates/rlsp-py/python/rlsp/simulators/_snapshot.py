"""Values frozen into hashable snapshots and thawed back
(:func:`freeze`, :func:`matches`, :func:`thaw`), for
:class:`rlsp.simulators.attributes.AttributeAdapter`: compared by value and
type, containers tagged with their kind, a dict's entries in an order of
their own (the same in every process) that carries the dict's own order for
:func:`thaw`."""

from __future__ import annotations

import enum
from operator import is_
from typing import Any, Callable, Dict, Hashable, List, Optional, Tuple

import numpy as np


_ATOMS = (bool, int, float, complex, str, bytes, type(None), np.generic, enum.Enum)
#: The exact types taken as they are without a closer look (their
#: subclasses, enums among them, go through isinstance).
_PLAIN = frozenset({bool, int, float, complex, str, bytes, type(None), np.int64, np.int32, np.float64, np.bool_})
#: The plain types kept bare in a frozen value: no value of one equals a
#: value of another (True == 1 == 1.0 == np.int64(1), so bools, floats,
#: complex numbers and numpy scalars are tagged with their type).
_BARE = frozenset({int, str, bytes, type(None)})


class _Tag:
    """The first element of a frozen container: no value of the
    environment's can be one, so a frozen list never equals a tuple.
    Hashed by identity (in C: snapshots are hashed on every lookup), which
    holds within a process; unpickling gives the process's own instance."""

    def __init__(self, name: str) -> None:
        self.name = name

    def __reduce__(self) -> Any:
        # One instance per tag in every process (snapshots cross to worker
        # processes and back, and pickle with the MDP).
        return self.name

    def __repr__(self) -> str:
        return f"<{self.name}>"


_ARRAY = _Tag("_ARRAY")
_LIST = _Tag("_LIST")
_DICT = _Tag("_DICT")
_SET = _Tag("_SET")
_TUPLE = _Tag("_TUPLE")
_NAN = _Tag("_NAN")
#: An atom with its type: ``(_ATOM, type, value)`` (NaN's value ``_NAN``,
#: a complex number's ``(real, imag)`` of floats or ``_NAN``).
_ATOM = _Tag("_ATOM")
#: A tuple of atoms of one plain type, none NaN: ``(_TUPLE_OF, type, tuple)``.
_TUPLE_OF = _Tag("_TUPLE_OF")


class _Same:
    """The marker of an attribute equal to its value at the reset."""

    _instance: "Optional[_Same]" = None

    def __new__(cls) -> "_Same":
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __reduce__(self) -> Any:
        return "SAME"

    def __repr__(self) -> str:
        return "<as at reset>"


SAME = _Same()


class Unsnapshottable(Exception):
    """A value :func:`freeze` cannot make hashable; ``path`` says where in
    the attribute (``[1]['w']``), built as the error unwinds."""

    def __init__(self, value: Any) -> None:
        super().__init__(type(value).__name__)
        self.value = value
        self.parts: List[str] = []

    @property
    def path(self) -> str:
        return "".join(reversed(self.parts))


def _plain(items: Any) -> bool:
    """Whether every item is a bare atom (an int, str, bytes or None: equal
    only to values of its own type)."""
    for v in items:
        if type(v) not in _BARE:
            return False
    return True


def _plain_set(items: Any) -> bool:
    """Whether every item of a set is a bare atom or a tuple of them (kept
    as they are in a frozen set)."""
    for v in items:
        t = type(v)
        if t not in _BARE and not (t is tuple and _plain(v)):
            return False
    return True


def _items(values: Any) -> Tuple[Hashable, ...]:
    """Each of a sequence's values frozen (its index named on a failure)."""
    try:
        return tuple([freeze(v) for v in values])
    except Unsnapshottable as e:
        for i, v in enumerate(values):
            try:
                freeze(v)
            except Unsnapshottable:
                e.parts.append(f"[{i}]")
                break
        raise


def _sort_key(frozen: Any) -> Any:
    """A key ordering frozen values the same way in every process: a
    frozenset's items sorted (its iteration order, so its repr, follows the
    string hashes, which each process salts), containers element by
    element, any other value by its type and repr."""
    t = type(frozen)
    if t is tuple:
        return ("tuple", tuple([_sort_key(v) for v in frozen]))
    if t is frozenset:
        return ("frozenset", tuple(sorted([_sort_key(v) for v in frozen])))
    if t is _Tag:
        return ("tag", frozen.name)
    if t is type:
        return ("type", f"{frozen.__module__}.{frozen.__qualname__}")
    if t is _Entries:
        return ("tuple", tuple([_sort_key(v) for v in frozen]))
    return (f"{t.__module__}.{t.__qualname__}", repr(frozen))


def _order(frozen_key: Hashable) -> Any:
    """The order of a frozen dict's entries, so that equal dicts filled in
    different orders freeze equal: a bare key (int, str, bytes, None) by
    its type and repr, any other by :func:`_sort_key`."""
    t = type(frozen_key)
    if t in _BARE:
        return ("", t.__name__, repr(frozen_key))
    return ("~", _sort_key(frozen_key))


class _Entries(tuple):  # type: ignore[type-arg]
    """A frozen dict's entries in their canonical order, carrying the order
    the dict had (``order``: the canonical positions in the dict's order,
    None where it was already canonical) for :func:`thaw`. Equal to, and
    hashed as, the plain tuple of the entries: the order a dict was filled
    in never makes two states (snapshots pickled before the order was kept
    compare equal to new ones)."""

    order: "Optional[Tuple[int, ...]]" = None

    def __reduce__(self) -> Any:
        return (_entries, (tuple(self), self.order))


def _entries(items: Tuple[Any, ...], order: "Optional[Tuple[int, ...]]") -> "_Entries":
    out = _Entries(items)
    if order is not None:
        out.order = order
    return out


def text(value: Any) -> str:
    """``repr(value)`` with every set's items sorted, so that a message
    names a state the same way in every process."""
    t = type(value)
    if t is set or t is frozenset:
        if not value:
            return "set()" if t is set else "frozenset()"
        items = sorted(value, key=lambda v: _sort_key(freeze_or_self(v)))
        inner = "{" + ", ".join(text(v) for v in items) + "}"
        return inner if t is set else f"frozenset({inner})"
    if t is tuple or t is _Entries:
        return "(" + ", ".join(text(v) for v in value) + ("," if len(value) == 1 else "") + ")"
    if t is list:
        return "[" + ", ".join(text(v) for v in value) + "]"
    if t is dict:
        return "{" + ", ".join(f"{text(k)}: {text(v)}" for k, v in value.items()) + "}"
    return repr(value)


def freeze_or_self(value: Any) -> Any:
    """``freeze(value)``, or the value itself where it cannot be frozen."""
    try:
        return freeze(value)
    except Unsnapshottable:
        return value


def _atom(value: Any) -> Any:
    """An atom that is not bare, tagged with its exact type."""
    t = type(value)
    if isinstance(value, enum.Enum):
        return (_ATOM, t, value)
    if isinstance(value, (complex, np.complexfloating)):
        re, im = float(value.real), float(value.imag)
        return (_ATOM, t, (_NAN if re != re else re, _NAN if im != im else im))
    if value != value:
        return (_ATOM, t, _NAN)
    return (_ATOM, t, value)


def _thaw_atom(t: type, payload: Any) -> Any:
    if payload is _NAN:
        return t(float("nan"))
    if type(payload) is tuple:
        re, im = (float("nan") if p is _NAN else p for p in payload)
        return t(complex(re, im))
    return payload


def freeze(value: Any) -> Hashable:
    """``value`` as a hashable description that :func:`thaw` turns back
    into an equal, independent copy of the same type: an int, string,
    bytes or None as itself, a tuple or frozenset of these as itself, any
    other atom tagged with its type (so True, 1 and 1.0 freeze apart), a
    container tagged with its kind (a dict's entries in an order of their
    own, so that the order it was filled in does not matter; the thawed
    copy has the dict's order).

    Raises:
        Unsnapshottable: a value of another kind (``path`` says where).
    """
    t = type(value)
    if t in _BARE:
        return value
    if t in _PLAIN:
        return _atom(value)
    if t is tuple:
        if _plain(value):
            return value
        if value:
            first = type(value[0])
            if first in _PLAIN and all(type(v) is first and v == v for v in value):
                tagged: Any = (_TUPLE_OF, first, value)
                return tagged
        return (_TUPLE, _items(value))
    if t is np.ndarray:
        if value.dtype.hasobject:
            raise Unsnapshottable(value)
        # The dtype itself: a structured array keeps its field names.
        return (_ARRAY, value.dtype, value.shape, value.tobytes())
    if t is list:
        return (_LIST, _items(value))
    if t is dict:
        try:
            entries = [(freeze(k), freeze(v)) for k, v in value.items()]
        except Unsnapshottable as e:
            for k, v in value.items():
                try:
                    freeze(v)
                except Unsnapshottable:
                    e.parts.append(f"[{text(k)}]")
                    break
            raise
        keys = [_order(k) for k, _ in entries]
        canonical = sorted(range(len(entries)), key=keys.__getitem__)
        frozen_entries = _Entries([entries[i] for i in canonical])
        if canonical != list(range(len(canonical))):
            # Where the dict's order is not the canonical one: the position
            # of each of its entries among the canonical, for thaw.
            position = [0] * len(canonical)
            for rank, i in enumerate(canonical):
                position[i] = rank
            frozen_entries.order = tuple(position)
        return (_DICT, frozen_entries)
    if t is set or t is frozenset:
        if _plain_set(value):
            items = frozenset(value)
        else:
            items = frozenset(_items(list(value)))
        return (_SET, t is set, items)
    if isinstance(value, _ATOMS):
        return _atom(value)
    if isinstance(value, np.ndarray):
        return freeze(np.asarray(value))
    raise Unsnapshottable(value)


def _matches_array(value: np.ndarray, frozen: Any) -> bool:
    return (
        type(frozen) is tuple
        and len(frozen) == 4
        and frozen[0] is _ARRAY
        and value.shape == frozen[2]
        and value.dtype == frozen[1]
        and value.tobytes() == frozen[3]
    )


def matches(value: Any, frozen: Any) -> bool:
    """Whether ``freeze(value) == frozen``, found without building the
    frozen value (the common case of a constant, checked on every save);
    False where unsure."""
    t = type(value)
    if t in _BARE:
        return type(frozen) is t and value == frozen
    if type(frozen) is not tuple:
        return False
    if t is tuple and _plain(value):
        return value == frozen
    if not frozen:
        return False
    kind = frozen[0]
    if kind is _ATOM:
        return frozen[1] is t and _atom(value) == frozen
    if t is tuple:
        if kind is _TUPLE_OF:
            return frozen[1] is type(value[0]) and value == frozen[2] and all(type(v) is frozen[1] for v in value)
        if kind is not _TUPLE or len(value) != len(frozen[1]):
            return False
        return all(matches(v, fv) for v, fv in zip(value, frozen[1]))
    if t is np.ndarray:
        return _matches_array(value, frozen)
    if t is dict:
        if kind is not _DICT or len(value) != len(frozen[1]):
            return False
        keys = list(value)
        if not _plain(keys):
            return False  # unsure: the caller freezes it
        # Bare keys freeze to themselves: in the frozen entries' order.
        keys.sort(key=_order)
        for k, (fk, fv) in zip(keys, frozen[1]):
            if type(fk) is not type(k) or k != fk:
                return False
            v = value[k]
            tv = type(v)
            # Inline for the common tables (arrays or bare values): a
            # constant is matched on every save.
            if tv is np.ndarray:
                if not _matches_array(v, fv):
                    return False
            elif tv in _BARE:
                if type(fv) is not tv or v != fv:
                    return False
            elif not matches(v, fv):
                return False
        return True
    if t is list:
        if kind is not _LIST or len(value) != len(frozen[1]):
            return False
        return all(matches(v, fv) for v, fv in zip(value, frozen[1]))
    if t is set or t is frozenset:
        # Bare items (and tuples of them) freeze to themselves; no other
        # frozen item equals a raw one.
        return kind is _SET and frozen[1] == (t is set) and _plain_set(value) and frozenset(value) == frozen[2]
    return False


def thaw(frozen: Any) -> Any:
    """A fresh copy of the value :func:`freeze` described."""
    if type(frozen) is not tuple:
        return float("nan") if frozen is _NAN else frozen
    if not frozen or type(frozen[0]) is not _Tag:
        return frozen  # a tuple of bare atoms: immutable, shared
    kind = frozen[0]
    if kind is _ATOM:
        return _thaw_atom(frozen[1], frozen[2])
    if kind is _TUPLE_OF:
        return frozen[2]
    if kind is _ARRAY:
        _, dtype, shape, data = frozen
        return np.frombuffer(data, dtype=dtype).reshape(shape).copy()
    if kind is _TUPLE:
        return tuple([thaw(v) for v in frozen[1]])
    if kind is _LIST:
        return [thaw(v) for v in frozen[1]]
    if kind is _DICT:
        entries = frozen[1]
        # In the order the dict had (a snapshot pickled before the order
        # was kept is a plain tuple: the canonical order).
        order = getattr(entries, "order", None)
        if order is not None:
            entries = [entries[rank] for rank in order]
        return {thaw(k): thaw(v) for k, v in entries}
    if kind is _SET:
        items = (thaw(v) for v in frozen[2])
        return set(items) if frozen[1] else frozenset(items)
    raise AssertionError(f"not a frozen value: {frozen!r}")



#: Atoms no step can change in place: holding the very object seen at the
#: reset means holding its value (and type).
_IMMUTABLE = frozenset({bool, int, float, complex, str, bytes, type(None), np.int64, np.int32, np.float64, np.bool_})
_ndarray = np.ndarray


def immutable(value: Any) -> bool:
    """Whether ``value`` is of a kind no step can change in place (an atom,
    or a tuple or frozenset of bare atoms): an attribute still holding it,
    the very object, still freezes as it did."""
    t = type(value)
    if t in _IMMUTABLE or isinstance(value, enum.Enum):
        return True
    if t is tuple:
        return _plain(value)
    return t is frozenset and _plain_set(value)


def checker(value: Any) -> "Optional[Callable[[Any], bool]]":
    """A function of a later value telling fast whether it freezes equal to
    ``value`` as it is now (``freeze(later) == freeze(value)``): True only
    where that is certain, False where it is not (the caller then freezes
    the later value). None for a value of a kind with no fast check.

    Built once per state attribute at the reset and called on every save,
    so each kind has its own check, specialised on what the value holds
    now: an immutable atom by identity, then type and ``==``; an array by
    its bytes, shape and dtype (arrays change in place, so never by
    identity); a set of bare items by the identity of each item (equal
    items of other types, 1 and True, fail it and go the slow way); a dict
    or list element by element."""
    t = type(value)
    if t in _BARE:

        def same_bare(v: Any, r: Any = value, t: type = t) -> bool:
            return v is r or (type(v) is t and v == r)

        return same_bare
    if immutable(value) and t is not tuple and t is not frozenset:
        # Tagged atoms (bools, floats, numpy scalars, enums): the object
        # itself, else the slow way (NaN, -0.0 and the tags are freeze's).

        def same_object(v: Any, r: Any = value) -> bool:
            return v is r

        return same_object
    if t is tuple and _plain(value):

        def same_tuple(v: Any, r: Any = value) -> bool:
            return v is r or (type(v) is tuple and v == r and _plain(v))

        return same_tuple
    if t is np.ndarray and not value.dtype.hasobject:
        data, shape, dtype = value.tobytes(), value.shape, value.dtype

        def same_array(v: Any) -> bool:
            return type(v) is _ndarray and v.tobytes() == data and v.shape == shape and v.dtype == dtype

        return same_array
    if (t is set or t is frozenset) and _plain_set(value):
        return _set_checker(value)
    if t is dict and _plain(value):
        return _dict_checker(value)
    if t is list or t is tuple:
        checks = []
        for v in value:
            check = checker(v)
            if check is None:
                return None
            checks.append(check)
        size = len(value)

        def same_sequence(v: Any) -> bool:
            if type(v) is not t or len(v) != size:
                return False
            for check, x in zip(checks, v):
                if not check(x):
                    return False
            return True

        return same_sequence
    return None


def _set_checker(value: Any) -> "Callable[[Any], bool]":
    """A set (or frozenset) of bare items or tuples of them: immutable, so
    an item that is the very object the reset's set held has its value and
    type, and ``len(value)`` of them, distinct, are exactly its items. Most
    sets of constants are the reset's own, unchanged, iterating in the same
    order: checked item against item in C; else each item looked up."""
    t = type(value)
    order = list(value)
    own = {x: x for x in order}
    size = len(order)
    get = own.get

    def same_set(v: Any) -> bool:
        if type(v) is not t or len(v) != size:
            return False
        return all(map(is_, v, order)) or all(map(is_, map(get, v), v))

    return same_set


def _dict_checker(value: Dict[Any, Any]) -> "Optional[Callable[[Any], bool]]":
    """A dict of bare keys: a key found by == is the reset's where its type
    is too (no two bare types have equal values). Keys in the reset's
    order, the very objects, are checked in C, then each value (arrays
    inline)."""
    keys = list(value)
    entries = {}
    for k, v in value.items():
        check = checker(v)
        if check is None:
            return None
        entries[k] = (type(k), check)
    size = len(keys)
    lookup = entries.get
    checks = [entries[k][1] for k in keys]
    values = list(value.values())
    if values and all(type(v) is _ndarray and not v.dtype.hasobject for v in values):
        # Inline, one by one: mapping attribute getters over the values
        # in C builds more than it saves.
        specs = [(v.tobytes(), v.shape, v.dtype) for v in values]

        def same_values(vs: List[Any]) -> bool:
            for x, (data, shape, dtype) in zip(vs, specs):
                if type(x) is not _ndarray or x.tobytes() != data or x.shape != shape or x.dtype != dtype:
                    return False
            return True

    else:

        def same_values(vs: List[Any]) -> bool:
            for check, x in zip(checks, vs):
                if not check(x):
                    return False
            return True

    def same_dict(v: Any) -> bool:
        if type(v) is not dict or len(v) != size:
            return False
        if all(map(is_, v, keys)):
            return same_values(list(v.values()))
        for k, x in v.items():
            e = lookup(k)
            if e is None or type(k) is not e[0] or not e[1](x):
                return False
        return True

    return same_dict


def freeze_array(value: np.ndarray) -> Hashable:
    """``freeze`` of an ndarray (exactly ``np.ndarray``), for the fast path
    of an attribute that held an array at the reset."""
    if value.dtype.hasobject:
        raise Unsnapshottable(value)
    return (_ARRAY, value.dtype, value.shape, value.tobytes())
