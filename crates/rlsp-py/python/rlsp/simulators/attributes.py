"""An adapter for any environment whose state lives in its instance
attributes: :class:`AttributeAdapter`.

A snapshot is the value of each state attribute of ``env.unwrapped``,
frozen into something hashable and compared by value: numbers, bools,
strings, bytes, enums and None as they are; numpy arrays as their dtype,
shape and bytes; tuples, lists, dicts, sets and frozensets of these,
element by element. Restoring builds fresh copies (an environment that
updates an array in place, ``self.pos += move``, never writes into a
snapshot).

Left out of every snapshot, as constant or as not state: Gymnasium's own
attributes (``action_space``, ``observation_space``, ``spec``,
``metadata``, ``render_mode``, ``reward_range``), every
``gymnasium.spaces.Space``, the random number generator (``np_random``:
the enumeration seeds it itself when it samples or checks determinism),
renderers (attributes named ``window``, ``clock``, ``screen``, ``viewer``,
``renderer``, ``surface``, ``font`` or holding a pygame or matplotlib
object), and callables. An attribute whose value equals the one it had at
the reset (a dict of action directions, a map) is kept as one shared marker,
so constants neither enlarge a snapshot nor make equal states differ.
"""

from __future__ import annotations

import enum
from typing import Any, Dict, FrozenSet, Hashable, List, Optional, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError

#: Gymnasium's attributes of an environment that are never its state.
_GYMNASIUM = frozenset(
    {
        "action_space",
        "observation_space",
        "spec",
        "metadata",
        "render_mode",
        "reward_range",
        "np_random",
        "_np_random",
        "_np_random_seed",
        "closed",
    }
)
#: Names under which environments keep their renderers.
_RENDERERS = frozenset({"window", "clock", "screen", "viewer", "renderer", "surface", "font", "window_surface"})
#: Modules whose objects are drawing state, never the world's.
_RENDER_MODULES = ("pygame", "matplotlib", "pyglet")

_ATOMS = (bool, int, float, complex, str, bytes, type(None), np.generic, enum.Enum)
#: The exact types taken as they are without a closer look (their
#: subclasses, enums among them, go through isinstance).
_PLAIN = frozenset({bool, int, float, complex, str, bytes, type(None), np.int64, np.int32, np.float64, np.bool_})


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
    """Whether every item is a plain atom (not NaN: it never equals itself)."""
    for v in items:
        if type(v) not in _PLAIN or v != v:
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


def freeze(value: Any) -> Hashable:
    """``value`` as a hashable description that :func:`thaw` turns back
    into an equal, independent copy: an atom as itself, a tuple or
    frozenset of plain atoms as itself, a container tagged with its kind.

    Raises:
        Unsnapshottable: a value of another kind (``path`` says where).
    """
    t = type(value)
    if t in _PLAIN:
        return _NAN if value != value else value
    if t is tuple:
        if _plain(value):
            return value
        return (_TUPLE, _items(value))
    if t is np.ndarray:
        if value.dtype.hasobject:
            raise Unsnapshottable(value)
        return (_ARRAY, value.dtype.str, value.shape, value.tobytes())
    if t is list:
        return (_LIST, _items(value))
    if t is dict:
        try:
            return (_DICT, tuple([(freeze(k), freeze(v)) for k, v in value.items()]))
        except Unsnapshottable as e:
            for k, v in value.items():
                try:
                    freeze(v)
                except Unsnapshottable:
                    e.parts.append(f"[{k!r}]")
                    break
            raise
    if t is set or t is frozenset:
        if all(type(v) is tuple and _plain(v) for v in value) or _plain(value):
            items = frozenset(value)
        else:
            items = frozenset(_items(list(value)))
        return (_SET, t is set, items)
    if isinstance(value, _ATOMS):
        if isinstance(value, (float, np.floating)) and value != value:
            return _NAN
        return value
    if isinstance(value, np.ndarray):
        return freeze(np.asarray(value))
    raise Unsnapshottable(value)


def matches(value: Any, frozen: Any) -> bool:
    """Whether ``freeze(value) == frozen``, found without building the
    frozen value (the common case of a constant, checked on every save);
    False where unsure."""
    t = type(value)
    if t in _PLAIN:
        if value != value:
            return frozen is _NAN
        return type(frozen) is t and value == frozen
    if isinstance(value, _ATOMS):
        if isinstance(value, (float, np.floating)) and value != value:
            return frozen is _NAN
        return type(frozen) is t and bool(value == frozen)
    if type(frozen) is not tuple:
        return False
    if t is tuple and _plain(value):
        return value == frozen
    if not frozen:
        return False
    kind = frozen[0]
    if t is tuple:
        if kind is not _TUPLE or len(value) != len(frozen[1]):
            return False
        return all(matches(v, fv) for v, fv in zip(value, frozen[1]))
    if t is np.ndarray:
        return (
            kind is _ARRAY and value.shape == frozen[2] and value.dtype.str == frozen[1] and value.tobytes() == frozen[3]
        )
    if t is dict:
        if kind is not _DICT or len(value) != len(frozen[1]):
            return False
        for (k, v), (fk, fv) in zip(value.items(), frozen[1]):
            # Inline for the common tables (plain keys, arrays or plain
            # values): a constant is matched on every save.
            if type(k) in _PLAIN and k == k:
                if type(fk) is not type(k) or k != fk:
                    return False
            elif not matches(k, fk):
                return False
            tv = type(v)
            if tv is np.ndarray:
                if not (
                    type(fv) is tuple
                    and fv[0] is _ARRAY
                    and v.shape == fv[2]
                    and v.tobytes() == fv[3]
                    and v.dtype.str == fv[1]
                ):
                    return False
            elif tv in _PLAIN and v == v:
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
        # Raw items equal to frozen ones are plain (a frozen item of any
        # other kind is tagged or NaN's marker, which no raw item equals).
        return kind is _SET and frozen[1] == (t is set) and frozenset(value) == frozen[2]
    return False


def thaw(frozen: Any) -> Any:
    """A fresh copy of the value :func:`freeze` described."""
    if type(frozen) is not tuple:
        return float("nan") if frozen is _NAN else frozen
    if not frozen or type(frozen[0]) is not _Tag:
        return frozen  # a tuple of plain atoms: immutable, shared
    kind = frozen[0]
    if kind is _ARRAY:
        _, dtype, shape, data = frozen
        return np.frombuffer(data, dtype=np.dtype(dtype)).reshape(shape).copy()
    if kind is _TUPLE:
        return tuple([thaw(v) for v in frozen[1]])
    if kind is _LIST:
        return [thaw(v) for v in frozen[1]]
    if kind is _DICT:
        return {thaw(k): thaw(v) for k, v in frozen[1]}
    if kind is _SET:
        items = (thaw(v) for v in frozen[2])
        return set(items) if frozen[1] else frozenset(items)
    raise AssertionError(f"not a frozen value: {frozen!r}")


def _is_constant_kind(name: str, value: Any) -> bool:
    """Attributes that are never the world's state."""
    if name in _GYMNASIUM or name in _RENDERERS or name.startswith("__"):
        return True
    try:
        from gymnasium.spaces import Space
    except ImportError:  # pragma: no cover - gymnasium is how environments get here
        Space = ()  # type: ignore[assignment,misc]
    if isinstance(value, (Space, np.random.Generator, np.random.RandomState)):
        return True
    if callable(value) and not isinstance(value, (np.ndarray, enum.Enum)):
        return True
    module = type(value).__module__ or ""
    return module.split(".")[0] in _RENDER_MODULES


class AttributeAdapter:
    """Saves, restores and steps an environment whose state is its instance
    attributes (``env.unwrapped``'s), with no code of its own.

    ``rlsp.TabularMdp.from_gymnasium`` chooses it when no other adapter
    applies. It serves environments whose state is numpy arrays, numbers,
    bools, strings, enums, and tuples, lists, dicts and sets of these; it
    refuses (one ``InvalidInputError`` naming the attribute) one whose
    state attribute holds any other object, and one with no state
    attributes at all. Where an environment keeps such an object beside
    its state, name the state with ``attributes=``; where its state lives
    elsewhere (a C extension, objects of its own), write an adapter
    (:class:`rlsp.simulators.Adapter`).

    Args:
        attributes: the names of the state attributes (default: every
            instance attribute except those the module lists as constant).
        actions: the environment's action values the MDP has (default:
            every value of a ``Discrete`` action space).
    """

    def __init__(self, attributes: Optional[Sequence[str]] = None, actions: Optional[Sequence[int]] = None) -> None:
        if attributes is not None:
            if isinstance(attributes, str) or not all(isinstance(a, str) for a in attributes):
                raise InvalidInputError(f"attributes must be a list of attribute names, got {attributes!r}")
            if not attributes:
                raise InvalidInputError("attributes is empty; name at least one state attribute, or leave it None")
        self._named: Optional[Tuple[str, ...]] = None if attributes is None else tuple(attributes)
        self._actions = None if actions is None else [int(a) for a in actions]
        # Set by prepare: the state attributes in order and their frozen
        # values at the first reset (the markers' meaning).
        self._names: Tuple[str, ...] = ()
        self._reference: Dict[str, Hashable] = {}
        # The object each attribute held when its reference was taken, and
        # the attributes this adapter has seen or set to another value:
        # restoring the marker of one never changed, still holding its
        # object, has nothing to do.
        self._objects: Dict[str, Any] = {}
        self._changed: set = set()
        # Attributes holding a set (or frozenset) of plain values at the
        # reset: (an empty one of its type, its items), compared fast.
        self._reference_sets: Dict[str, Tuple[Any, FrozenSet[Any]]] = {}
        self._class: Optional[type] = None

    @property
    def attributes(self) -> List[str]:
        """The state attributes a snapshot holds (after the first reset)."""
        return list(self._names)

    def prepare(self, env: Any) -> None:
        """Chooses the state attributes on the first reset and records what
        they hold there; refuses an attribute it cannot snapshot."""
        u = env.unwrapped
        values = vars(u)
        if self._class is not None:
            if type(u) is not self._class:
                raise InvalidInputError(
                    f"this AttributeAdapter serves {self._class.__name__}, not {type(u).__name__}; use one adapter per environment"
                )
            for n in self._names:
                # A reset that rebuilt a constant: its new object is the one
                # to leave alone.
                if n in values and n not in self._changed and self._freeze(u, n, values[n]) == self._reference[n]:
                    self._objects[n] = values[n]
            return
        if self._named is not None:
            missing = [n for n in self._named if n not in values]
            if missing:
                raise InvalidInputError(
                    f"{type(u).__name__} has no attribute {missing[0]!r} after reset; "
                    f"its attributes are {', '.join(sorted(values))}"
                )
            names = list(self._named)
        else:
            names = [n for n, v in values.items() if not _is_constant_kind(n, v)]
            if not names:
                raise InvalidInputError(
                    f"{type(u).__name__} keeps no state in its attributes that rlsp can save and restore; "
                    "pass adapter= (an object with save, restore, actions and step: rlsp.simulators.Adapter)"
                )
        reference = {}
        for n in names:
            reference[n] = self._freeze(u, n, values[n])
        self._names = tuple(names)
        self._reference = reference
        self._objects = {n: values[n] for n in names}
        self._changed = set()
        self._reference_sets = {}
        for n in names:
            frozen = reference[n]
            if type(frozen) is tuple and frozen and frozen[0] is _SET and type(values[n]) in (set, frozenset):
                items = frozen[2]
                if all(type(v) is tuple and _plain(v) for v in items) or _plain(items):
                    self._reference_sets[n] = (type(values[n])(), items)
        self._class = type(u)

    def _freeze(self, u: Any, name: str, value: Any) -> Hashable:
        try:
            return freeze(value)
        except Unsnapshottable as e:
            what = type(e.value).__name__
            where = name + e.path
            raise InvalidInputError(
                f"AttributeAdapter cannot snapshot {type(u).__name__}.{where} (a {what}: it can copy and compare "
                "numbers, strings, enums, numpy arrays and tuples, lists, dicts and sets of these); name the state "
                f"attributes without it, AttributeAdapter(attributes=[...]), or write an adapter (rlsp.simulators.Adapter)"
            ) from None

    def save(self, env: Any) -> Hashable:
        u = env.unwrapped
        if self._class is None:
            self.prepare(env)
        values = vars(u)
        out: List[Hashable] = []
        reference = self._reference
        sets = self._reference_sets
        try:
            for n in self._names:
                value = values[n]
                ref_set = sets.get(n)
                if ref_set is not None and type(value) is type(ref_set[0]):
                    # A set of plain atoms or tuples of them, as at the
                    # reset: equal items are the reference's own.
                    try:
                        if frozenset(value) == ref_set[1]:
                            out.append(SAME)
                            continue
                    except TypeError:
                        pass
                ref = reference[n]
                if matches(value, ref):
                    out.append(SAME)
                    continue
                frozen = freeze(value)
                if frozen == ref:
                    out.append(SAME)
                else:
                    self._changed.add(n)
                    out.append(frozen)
        except KeyError as e:
            raise InvalidInputError(
                f"{type(u).__name__} has no attribute {e.args[0]!r} now (it had one at the reset); "
                "call env.reset() first, or name the state with attributes="
            ) from None
        except Unsnapshottable:
            # Named, with its path, by the slow way round.
            for n in self._names:
                self._freeze(u, n, values[n])
            raise
        return tuple(out)

    def restore(self, env: Any, snapshot: Hashable) -> None:
        u = env.unwrapped
        if not isinstance(snapshot, tuple) or len(snapshot) != len(self._names):
            raise InvalidInputError(
                f"not a snapshot of this AttributeAdapter (it has {len(self._names)} attributes): {snapshot!r:.80}"
            )
        values = vars(u)
        reference = self._reference
        objects = self._objects
        changed = self._changed
        for n, frozen in zip(self._names, snapshot):
            if frozen is SAME:
                if n not in changed and values.get(n) is objects[n]:
                    continue
                values[n] = thaw(reference[n])
            else:
                changed.add(n)
                values[n] = thaw(frozen)

    def actions(self, env: Any) -> Sequence[int]:
        if self._actions is not None:
            return self._actions
        space = env.unwrapped.action_space
        n = getattr(space, "n", None)
        if n is None:
            raise InvalidInputError(
                f"AttributeAdapter needs a Discrete action space or actions=; {type(env.unwrapped).__name__} has {space}"
            )
        start = int(getattr(space, "start", 0))
        return list(range(start, start + int(n)))

    def step(self, env: Any, action: int) -> bool:
        _, _, terminated, _, _ = env.unwrapped.step(action)
        return bool(terminated)

    def describe(self, snapshot: Hashable) -> str:
        """A snapshot as ``name=value`` pairs of the attributes that differ
        from the first reset, to name a state in a message."""
        if not isinstance(snapshot, tuple) or len(snapshot) != len(self._names):
            return repr(snapshot)
        parts = [f"{n}={thaw(frozen)!r}" for n, frozen in zip(self._names, snapshot) if frozen is not SAME]
        return ", ".join(parts) if parts else "every attribute as at the first reset"

    def __repr__(self) -> str:
        return f"AttributeAdapter(attributes={list(self._names) if self._names else self._named!r})"
