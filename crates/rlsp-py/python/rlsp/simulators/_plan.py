"""How :class:`~rlsp.simulators.attributes.AttributeAdapter` goes through
an environment's attributes on save and restore: the plan of which
attributes are settled in bulk and which one by one (:class:`Plan`), and
each attribute's part of a snapshot specialised on the kind of value it
held at the reset (:func:`part_function`)."""

from __future__ import annotations

from operator import itemgetter
from typing import Any, Callable, Dict, Hashable, Optional, Sequence, Tuple

import numpy as np

from rlsp.simulators._snapshot import _ARRAY, _ATOM, _BARE, _PLAIN, SAME, _atom, freeze_array, immutable

_ndarray = np.ndarray


def getter(keys: Sequence[Any]) -> "Optional[Callable[[Any], Tuple[Any, ...]]]":
    """A function of a dict (or tuple) giving its items at ``keys`` as a
    tuple, in one call; None for no keys."""
    if not keys:
        return None
    if len(keys) == 1:
        key = keys[0]
        return lambda d: (d[key],)
    return itemgetter(*keys)


class Plan:
    """How :meth:`AttributeAdapter.save` and ``restore`` go through the
    attributes, given those changed so far, and the save and restore
    compiled for it (:mod:`rlsp.simulators._compiled`). An attribute never
    changed is most often still the very object it was: save settles each
    of those of immutable kinds by identity (a step that changed one made
    a new object), restore all of them together (and their parts of the
    snapshot with them); the attributes that change, or might in place,
    are checked by value."""

    __slots__ = (
        "size", "changed", "entries", "loud",
        "all_names", "loud_names", "still_parts", "sames", "still_get", "still_objects", "save", "restore",
    )

    def __init__(self, names: Sequence[str], reference: Dict[str, Hashable], parts: Dict[str, Any], objects: Dict[str, Any], changed: set) -> None:
        self.size = len(names)
        self.changed = len(changed)
        self.entries = tuple((i, n, parts[n]) for i, n in enumerate(names))
        # save: the attributes not settled by identity (the others never
        # changed, immutable, and still the very object they were).
        quiet = [e for e in self.entries if e[1] not in changed and e[1] in objects and immutable(objects[e[1]])]
        self.loud = tuple(e for e in self.entries if e not in quiet)
        # restore: every attribute never changed (of any kind: one SAME in
        # the snapshot and still the object it was is left as it is).
        still = [(i, n) for i, n in enumerate(names) if n not in changed and n in objects]
        self.all_names = tuple(enumerate(names))
        self.loud_names = tuple(p for p in self.all_names if p not in still)
        self.still_parts = getter([i for i, _ in still])
        self.sames = (SAME,) * len(still)
        self.still_get = getter([n for _, n in still])
        self.still_objects = tuple(objects[n] for _, n in still)
        # The save and restore compiled for this plan (rlsp.simulators._compiled).
        self.save: Any = None
        self.restore: Any = None


def part_function(same: Any, ref: Any, slow: Callable[[Any], Hashable]) -> Callable[[Any], Hashable]:
    """The function of an attribute's value giving its part of a
    snapshot (SAME where it freezes to the reference ``ref``), specialised
    on the reference's kind: the common kinds frozen inline, the rest (and
    values of another type than the reference's) through ``slow``; ``same``
    is the attribute's fast check (``checker``'s) or None."""
    kind = type(ref)

    def frozen_part(of_type: type, freeze_value: Callable[[Any], Hashable]) -> Callable[[Any], Hashable]:
        # A value of the reference's type frozen at once and compared whole
        # with the reference; any other the slow way.
        def part(value: Any) -> Hashable:
            if type(value) is not of_type:
                return slow(value)
            frozen = freeze_value(value)
            return SAME if frozen == ref else frozen

        return part

    if kind is tuple and len(ref) == 4 and ref[0] is _ARRAY:
        # (An array changes in place, so identity says nothing.)
        return frozen_part(_ndarray, freeze_array)
    if kind in _BARE:
        # A bare reference: a value of its type freezes to itself.
        def bare_part(value: Any) -> Hashable:
            if value is ref:
                return SAME
            if type(value) is kind:
                return SAME if value == ref else value
            return slow(value)

        return bare_part
    if kind is tuple and len(ref) == 3 and ref[0] is _ATOM and ref[1] is bool:
        # A bool: two values, each frozen once.
        other = (_ATOM, bool, not ref[2])

        def bool_part(value: Any) -> Hashable:
            if value is ref[2]:
                return SAME
            if value is other[2]:
                return other
            return slow(value)

        return bool_part
    if kind is tuple and len(ref) == 3 and ref[0] is _ATOM and ref[1] in _PLAIN:
        # A plain atom with its tag (a float, a numpy scalar).
        return frozen_part(ref[1], _atom)
    if same is not None:

        def checked_part(value: Any) -> Hashable:
            return SAME if same(value) else slow(value)

        return checked_part
    return slow
