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
from typing import Any, Dict, Hashable, List, Optional, Sequence, Tuple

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


class _Same:
    """The marker of an attribute equal to its value at the reset."""

    _instance: "Optional[_Same]" = None

    def __new__(cls) -> "_Same":
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __reduce__(self) -> Any:
        return (_Same, ())

    def __repr__(self) -> str:
        return "<as at reset>"


SAME = _Same()


class Unsnapshottable(Exception):
    """A value :func:`freeze` cannot make hashable (``path`` says where)."""

    def __init__(self, path: str, value: Any) -> None:
        super().__init__(path)
        self.path = path
        self.value = value


def freeze(value: Any, path: str = "") -> Hashable:
    """``value`` as a hashable description that :func:`thaw` turns back
    into an equal, independent copy."""
    if isinstance(value, _ATOMS):
        if isinstance(value, float) and value != value:
            # NaN is not equal to itself: one NaN state would never be found
            # again.
            return ("nan",)
        return value
    if isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise Unsnapshottable(path, value)
        return ("ndarray", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, tuple):
        return ("tuple", tuple(freeze(v, f"{path}[{i}]") for i, v in enumerate(value)))
    if isinstance(value, list):
        return ("list", tuple(freeze(v, f"{path}[{i}]") for i, v in enumerate(value)))
    if isinstance(value, dict):
        return ("dict", tuple((freeze(k, f"{path} key"), freeze(v, f"{path}[{k!r}]")) for k, v in value.items()))
    if isinstance(value, (set, frozenset)):
        items = frozenset(freeze(v, f"{path} item") for v in value)
        return ("set" if isinstance(value, set) else "frozenset", items)
    raise Unsnapshottable(path, value)


def thaw(frozen: Any) -> Any:
    """A fresh copy of the value :func:`freeze` described."""
    if type(frozen) is not tuple:
        return frozen
    kind = frozen[0]
    if kind == "ndarray":
        _, dtype, shape, data = frozen
        return np.frombuffer(data, dtype=np.dtype(dtype)).reshape(shape).copy()
    if kind == "tuple":
        return tuple(thaw(v) for v in frozen[1])
    if kind == "list":
        return [thaw(v) for v in frozen[1]]
    if kind == "dict":
        return {thaw(k): thaw(v) for k, v in frozen[1]}
    if kind == "set":
        return {thaw(v) for v in frozen[1]}
    if kind == "frozenset":
        return frozenset(thaw(v) for v in frozen[1])
    if kind == "nan":
        return float("nan")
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
        self._class = type(u)

    def _freeze(self, u: Any, name: str, value: Any) -> Hashable:
        try:
            return freeze(value, name)
        except Unsnapshottable as e:
            what = type(e.value).__name__
            where = e.path if e.path != name else name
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
        for n in self._names:
            try:
                value = values[n]
            except KeyError:
                raise InvalidInputError(
                    f"{type(u).__name__} has no attribute {n!r} now (it had one at the reset); "
                    "call env.reset() first, or name the state with attributes="
                ) from None
            frozen = self._freeze(u, n, value)
            if frozen == reference[n]:
                out.append(SAME)
            else:
                self._changed.add(n)
                out.append(frozen)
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
