"""Arguments read as arrays of real numbers, and an adapter's answers
(snapshots hashable and comparable, a step's answer a bool), refused as one
``InvalidInputError`` otherwise."""

from __future__ import annotations

from typing import Any, List, Optional

import numpy as np

from rlsp.errors import InvalidInputError
from rlsp.simulators._protocol import Adapter


def real_array(name: str, value: Any, expected: str) -> np.ndarray:
    """``value`` as float64, refusing strings, objects, complex numbers and
    what numpy cannot read (``expected`` says what was wanted)."""
    if isinstance(value, (str, bytes)):
        raise InvalidInputError(f"{name} must be {expected}, got a {type(value).__name__}")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(f"{name} must be {expected}, got {value!r:.40}") from None
    if raw.dtype.kind not in "biuf":
        raise InvalidInputError(f"{name} must be {expected} (real numbers), got an array of {raw.dtype}")
    return raw.astype(np.float64)


def action_values(actions: Any) -> Optional[List[int]]:
    """The action values of ``actions=`` for the toy-text and attribute
    adapters: integers, distinct, not empty (None: every action)."""
    if actions is None:
        return None
    if (
        isinstance(actions, (str, bytes))
        or not isinstance(actions, (list, tuple, range, np.ndarray))
        or (isinstance(actions, np.ndarray) and actions.ndim != 1)
    ):
        raise InvalidInputError(f"actions must be a list of the environment's action values, got {actions!r:.40}")
    values = []
    for a in actions:
        if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)) or not -(2**63) <= int(a) < 2**63:
            raise InvalidInputError(f"each of actions must be an integer (the environment's action value), got {a!r:.40}")
        values.append(int(a))
    if not values or len(set(values)) != len(values):
        raise InvalidInputError(f"actions must be distinct and not empty, got {actions!r:.40}")
    return values


def _unhashable(value: Any) -> str:
    """The type name of the first part of ``value`` that cannot be hashed."""
    if isinstance(value, tuple):
        for v in value:
            try:
                hash(v)
            except TypeError:
                return _unhashable(v)
    return type(value).__name__


def check_hashable(key: Any) -> None:
    """Refuses a snapshot that cannot be a dictionary key."""
    try:
        hash(key)
    except TypeError:
        raise InvalidInputError(
            f"the adapter's save returned a snapshot holding a {_unhashable(key)}, which cannot be hashed; "
            "a snapshot must be hashable (tuples, numbers, strings, bytes: a numpy array as arr.tobytes() or "
            "tuple(arr.tolist()), a list as a tuple)"
        ) from None


def _same(x: Any, y: Any) -> bool:
    """Whether two snapshots (or outcomes) are equal; snapshots that cannot
    be compared are refused as unhashable ones are."""
    try:
        return bool(x == y)
    except Exception as e:  # noqa: BLE001 - numpy arrays in a snapshot, most often
        for v in (x, y):
            check_hashable(v)
            if isinstance(v, tuple):
                for part in v:
                    check_hashable(part)
        raise InvalidInputError(
            f"the adapter's snapshots cannot be compared ({type(e).__name__}: {e}); a snapshot must be hashable "
            "and compare with =="
        ) from e


def _stepped(adapter: Adapter, env: Any, value: Any) -> bool:
    return _ended(adapter.step(env, value))


def _ended(ended: Any) -> bool:
    """An adapter step's answer as a bool, refused where it is none."""
    if not isinstance(ended, (bool, np.bool_)):
        raise InvalidInputError(
            f"the adapter's step must return a bool (did the episode end?), got a {type(ended).__name__}; "
            "return terminated, not the 5-tuple of env.step"
        )
    return bool(ended)
