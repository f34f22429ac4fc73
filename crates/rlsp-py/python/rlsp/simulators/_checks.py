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
