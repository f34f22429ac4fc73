"""An adapter for any environment whose state lives in its instance
attributes: :class:`AttributeAdapter`.

A snapshot is the value of each state attribute of ``env.unwrapped``,
frozen into something hashable and compared by value and type: ints,
strings, bytes and None as they are, bools, floats, complex numbers, numpy
scalars and enums with their type (True, 1 and 1.0 are three values);
numpy arrays as their dtype (field names included), shape and bytes;
tuples, lists, dicts, sets and frozensets of these, element by element (a
dict's entries in an order of their own: the order it was filled in does
not make two states, and a restored dict has the order of its snapshot).
The attributes are chosen, and their values "as at
the reset" recorded, at the first reset ``tabular_mdp`` makes.
Restoring builds fresh copies (an environment that updates an array in
place, ``self.pos += move``, never writes into a snapshot).

Left out of every snapshot, as constant or as not state: Gymnasium's own
attributes (``action_space``, ``observation_space``, ``spec``,
``metadata``, ``render_mode``, ``reward_range``), every
``gymnasium.spaces.Space``, the random number generator (``np_random``:
the enumeration seeds it itself when it samples or checks determinism),
renderers (attributes holding a pygame, pyglet or matplotlib object, and
those named ``window``, ``clock``, ``screen``, ``viewer``, ``renderer``,
``surface`` or ``font`` while they hold None or anything else it cannot
snapshot: a ``self.clock = 0`` counting ticks is state), and callables. An attribute whose value equals the one it had at
the reset (a dict of action directions, a map) is kept as one shared marker,
so constants neither enlarge a snapshot nor make equal states differ.

A save costs little more than the attributes it must look at: save and
restore are compiled for the attributes and what each held at the reset
(:mod:`rlsp.simulators._compiled`: an immutable value by identity, an
array by its dtype, shape and bytes, a table of arrays and a set of
constants item by item, each inline), the attributes never yet changed
and of immutable kinds are settled by identity, and a restore writes only
the attributes that have changed or are no longer the object they were. Every
attribute is still looked at on every save: a constant changed in place (a
dict's array, a set's item) makes a state of its own. Naming the state
attributes (``attributes=[...]``) leaves the constants out altogether.
"""

from __future__ import annotations

from functools import partial
from operator import is_
from typing import Any, Dict, FrozenSet, Hashable, List, Optional, Sequence, Tuple

from rlsp.errors import InvalidInputError
from rlsp.simulators._checks import action_values
from rlsp.simulators._compiled import TEMPLATE_BYTES as _TEMPLATE_BYTES
from rlsp.simulators._compiled import TEMPLATES as _TEMPLATES
from rlsp.simulators._compiled import restore_function, save_function
# Which attributes are never state lives in its own module; its names stay
# importable from here.
from rlsp.simulators._constant_kinds import _GYMNASIUM, _RENDER_MODULES, _RENDERERS, _is_constant_kind  # noqa: F401
from rlsp.simulators._plan import Plan, part_function
# The snapshots' values live in their own module; their names stay
# importable from here (pickled snapshots name rlsp.simulators.attributes's
# tags and SAME).
from rlsp.simulators._snapshot import (  # noqa: F401
    _ARRAY,
    _ATOM,
    _DICT,
    _LIST,
    _NAN,
    _SET,
    _TUPLE,
    _TUPLE_OF,
    _BARE,
    _PLAIN,
    _atom,
    SAME,
    Unsnapshottable,
    _plain_set,
    checker,
    freeze,
    freeze_array,
    immutable,
    matches,
    text,
    thaw,
)

__all__ = ["AttributeAdapter", "SAME", "Unsnapshottable", "freeze", "matches", "thaw"]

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
            if isinstance(attributes, (str, bytes)):
                raise InvalidInputError(f"attributes must be a list of attribute names, got the string {attributes!r:.40}")
            try:
                # Once: a generator read twice would be empty the second time.
                attributes = list(attributes)
            except TypeError:
                raise InvalidInputError(
                    f"attributes must be a list of attribute names, got a {type(attributes).__name__}"
                ) from None
            if not all(isinstance(a, str) for a in attributes):
                raise InvalidInputError(f"attributes must be a list of attribute names, got {attributes!r:.80}")
            if not attributes:
                raise InvalidInputError("attributes is empty; name at least one state attribute, or leave it None")
        self._named: Optional[Tuple[str, ...]] = None if attributes is None else tuple(attributes)
        self._actions = action_values(actions)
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
        # Each state attribute's fast check that a value freezes to its
        # reference (built at prepare; None after unpickling: rebuilt from
        # the references), the plan save and restore follow (rebuilt as
        # attributes change), and a private copy of each small array value
        # restored, copied on each restore of it.
        self._checks: Optional[Dict[str, Any]] = None
        self._plan: Optional[Plan] = None
        self._templates: Dict[Hashable, Any] = {}
        # Prepared by a save before any reset (the current state, not a
        # reset): the next prepare, at a reset, chooses again, and
        # _rebase turns what was saved before into its terms.
        self._provisional = False
        self._before: Optional[Tuple[Tuple[str, ...], Dict[str, Hashable]]] = None
        # With attributes=None, the instance attributes at the prepare: one
        # that appears later is refused by name.
        self._known: FrozenSet[str] = frozenset()

    @property
    def attributes(self) -> List[str]:
        """The state attributes a snapshot holds (after the first reset)."""
        return list(self._names)

    def prepare(self, env: Any) -> None:
        """Chooses the state attributes on the first reset and records what
        they hold there; refuses an attribute it cannot snapshot. (A save
        before any reset prepares it from the current state until the next
        prepare, which ``tabular_mdp`` calls after each reset.)"""
        u = env.unwrapped
        values = vars(u)
        if self._provisional:
            self._before = (self._names, self._reference)
            self._class = None
            self._provisional = False
        if self._class is not None:
            if type(u) is not self._class:
                raise InvalidInputError(
                    f"this AttributeAdapter serves {self._class.__name__}, not {type(u).__name__}; use one adapter per environment"
                )
            rebuilt = {}
            for n in self._names:
                # A reset that rebuilt a constant: its new object is the one
                # to leave alone (and the one its check knows by identity).
                if n in values and n not in self._changed and self._freeze(u, n, values[n]) == self._reference[n]:
                    if values[n] is not self._objects.get(n):
                        rebuilt[n] = values[n]
                    self._objects[n] = values[n]
            if rebuilt:
                self._checks = self._make_checks(rebuilt)
                self._plan = None
            return
        if self._named is not None:
            missing = [n for n in self._named if n not in values]
            if missing:
                raise InvalidInputError(
                    f"{type(u).__name__} has no attribute {missing[0]!r} after reset; "
                    f"its attributes are {', '.join(sorted(map(str, values)))}"
                )
            names = list(self._named)
        else:
            odd = [n for n in values if type(n) is not str]
            if odd:
                raise InvalidInputError(
                    f"{type(u).__name__} has an instance attribute whose name is not a string ({odd[0]!r}); "
                    "name the state attributes (AttributeAdapter(attributes=[...])) or pass adapter="
                )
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
                if _plain_set(items):
                    self._reference_sets[n] = (type(values[n])(), items)
        self._class = type(u)
        self._known = frozenset(values)
        self._checks = self._make_checks({n: values[n] for n in names})
        self._plan = None
        self._templates = {}

    def _make_checks(self, sources: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
        """Each attribute's fast check of ``save`` (see ``checker``), built
        from a value that freezes to its reference: the environment's own
        where ``sources`` has it (its objects then settle it by identity),
        else the reference thawed (after unpickling: the same checks, less
        often settled by identity)."""
        out = {}
        for n in self._names:
            value = sources[n] if sources is not None and n in sources else thaw(self._reference[n])
            out[n] = checker(value)
        return out

    def _rebase(self, snapshot: Hashable) -> Hashable:
        """A snapshot saved before the first reset, in the attributes and
        reference chosen at the reset."""
        if self._before is None:
            return snapshot
        names, reference = self._before
        # Once: an adapter used again (another from_gymnasium) saves its s_0
        # in the terms chosen at this reset, with nothing to rebase.
        self._before = None
        assert isinstance(snapshot, tuple)
        old = {n: reference[n] if f is SAME else f for n, f in zip(names, snapshot)}
        cls = self._class.__name__ if self._class is not None else "the environment"
        for n in names:
            if n not in self._reference:
                raise InvalidInputError(
                    f"{cls}.{n} is an attribute of the current state but not of the state reset() leaves; "
                    f"set it in reset(), or name the state with AttributeAdapter(attributes=[...])"
                )
        out: List[Hashable] = []
        for n in self._names:
            if n not in old:
                raise InvalidInputError(
                    f"{cls}.{n} is set by reset() but is not an attribute of the current state; "
                    "call env.reset() before acting, or name the state with AttributeAdapter(attributes=[...])"
                )
            out.append(SAME if old[n] == self._reference[n] else old[n])
        return tuple(out)

    def _check_new(self, u: Any, values: Dict[str, Any]) -> None:
        """Refuses a state attribute that appeared after the reset (it would
        be in no snapshot, so states differing in it would be one)."""
        new = [n for n in values if n not in self._known]
        for n in new:
            if not _is_constant_kind(n, values[n]):
                raise InvalidInputError(
                    f"{type(u).__name__}.{n} appeared after the reset, so the states reset() chose do not hold it; "
                    f"set it in reset(), or name the state with AttributeAdapter(attributes=[...])"
                )
        self._known = frozenset(values)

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
            self._provisional = True
        values = vars(u)
        if self._named is None and len(values) != len(self._known):
            self._check_new(u, values)
        changed = self._changed
        plan = self._plan
        if plan is None or plan.changed != len(changed):
            plan = self._replan()
        try:
            return plan.save(values)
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

    def _slow_part(self, n: str, value: Any, ref: Hashable) -> Hashable:
        """An attribute's part of a snapshot where its fast check was unsure:
        SAME where it freezes to its reference, else its frozen value."""
        ref_set = self._reference_sets.get(n)
        if ref_set is not None and type(value) is type(ref_set[0]):
            # A set of plain atoms or tuples of them, as at the reset:
            # equal items are the reference's own.
            try:
                if frozenset(value) == ref_set[1] and _plain_set(value):
                    return SAME
            except TypeError:
                pass
        if matches(value, ref):
            return SAME
        frozen = freeze(value)
        return SAME if frozen == ref else frozen

    def _replan(self) -> Plan:
        """The plan of save and restore for the attributes changed so far
        (rebuilt when one changes for the first time: at most once each)."""
        checks = self._checks
        if checks is None:
            checks = self._checks = self._make_checks()
        parts = {}
        for n in self._names:
            ref = self._reference[n]
            parts[n] = part_function(checks[n], ref, partial(self._slow_part, n, ref=ref))
        plan = Plan(self._names, self._reference, parts, self._objects, self._changed)
        plan.save = save_function(plan, self._reference, self._objects, self._changed)
        plan.restore = restore_function(plan, self._reference, self._objects, self._changed, self._thaw_part)
        self._plan = plan
        return plan

    def restore(self, env: Any, snapshot: Hashable) -> None:
        u = env.unwrapped
        if not isinstance(snapshot, tuple) or len(snapshot) != len(self._names):
            raise InvalidInputError(
                f"not a snapshot of this AttributeAdapter (it has {len(self._names)} attributes): {text(snapshot):.80}"
            )
        values = vars(u)
        changed = self._changed
        plan = self._plan
        if plan is None or plan.changed != len(changed):
            plan = self._replan()
        if plan.restore is not None and plan.restore(values, snapshot):
            return
        names = plan.loud_names
        if plan.still_get is not None and plan.still_parts is not None:
            # The attributes never changed: each SAME in the snapshot and
            # still the object it was (the common case) leaves nothing to do.
            try:
                if not (
                    all(map(is_, plan.still_parts(snapshot), plan.sames))
                    and all(map(is_, plan.still_get(values), plan.still_objects))
                ):
                    names = plan.all_names
            except KeyError:
                names = plan.all_names
        reference = self._reference
        objects = self._objects
        for i, n in names:
            frozen = snapshot[i]
            if frozen is SAME:
                if n not in changed and values.get(n) is objects.get(n):
                    continue
                frozen = reference[n]
            else:
                changed.add(n)
            values[n] = self._thaw_part(frozen)

    def _thaw_part(self, frozen: Hashable) -> Any:
        """An attribute's value of its part of a snapshot (not SAME)."""
        if type(frozen) is not tuple:
            # A bare atom (int, str, bytes, None): thawed, it is itself.
            return frozen
        if len(frozen) == 4 and frozen[0] is _ARRAY:
            return self._thaw_array(frozen)
        if len(frozen) == 3 and frozen[0] is _ATOM and frozen[2] is not _NAN and type(frozen[2]) is not tuple:
            # A tagged atom (a bool, a float, an enum): immutable, itself.
            return frozen[2]
        return thaw(frozen)

    def _thaw_array(self, frozen: Hashable) -> Any:
        """A fresh array of a frozen one: a copy of this adapter's private
        copy of the value, made at its first restore (never handed out, so
        no step writes into it)."""
        templates = self._templates
        template = templates.get(frozen)
        if template is None:
            template = thaw(frozen)
            if template.nbytes > _TEMPLATE_BYTES:
                return template
            if len(templates) >= _TEMPLATES:
                templates.clear()
            templates[frozen] = template
        return template.copy()

    def __getstate__(self) -> Dict[str, Any]:
        # The checks are closures and the copies a cache: both rebuilt.
        state = dict(self.__dict__)
        state["_checks"] = None
        state["_plan"] = None
        state["_templates"] = {}
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        # Pickled before these were recorded: no prepare pending, no
        # snapshot awaiting its rebase, no fast path for sets, and the
        # attributes known those of the snapshots (one that appears later
        # is refused as at the reset; the known set is then refreshed).
        state.setdefault("_named", None)
        state.setdefault("_actions", None)
        state.setdefault("_names", ())
        state.setdefault("_reference", {})
        state.setdefault("_objects", {})
        state.setdefault("_changed", set())
        state.setdefault("_reference_sets", {})
        state.setdefault("_class", None)
        state.setdefault("_provisional", False)
        state.setdefault("_before", None)
        state.setdefault("_known", frozenset(state["_names"]))
        state.setdefault("_checks", None)
        state.setdefault("_plan", None)
        state.setdefault("_templates", {})
        self.__dict__.update(state)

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
            return text(snapshot)
        parts = [f"{n}={text(thaw(frozen))}" for n, frozen in zip(self._names, snapshot) if frozen is not SAME]
        return ", ".join(parts) if parts else "every attribute as at the first reset"

    def __repr__(self) -> str:
        return f"AttributeAdapter(attributes={list(self._names) if self._names else self._named!r})"
