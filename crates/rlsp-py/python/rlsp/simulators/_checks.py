"""Arguments read as arrays of real numbers, refused as one
``InvalidInputError`` otherwise."""

from __future__ import annotations

from typing import Any

import numpy as np

from rlsp.errors import InvalidInputError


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
