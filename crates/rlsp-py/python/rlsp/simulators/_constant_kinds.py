"""The instance attributes :class:`~rlsp.simulators.attributes.AttributeAdapter`
leaves out of every snapshot as never the world's state: Gymnasium's own,
spaces, random number generators, renderers and callables
(:func:`_is_constant_kind`)."""

from __future__ import annotations

import enum
from typing import Any

import numpy as np

from rlsp.simulators._snapshot import Unsnapshottable, freeze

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


def _is_constant_kind(name: str, value: Any) -> bool:
    """Attributes that are never the world's state. A renderer's name
    (``clock``, ``window``, ...) leaves out only None and what cannot be
    snapshotted: ``self.clock = 0`` counting the world's ticks is state."""
    if name in _GYMNASIUM or name.startswith("__"):
        return True
    if name in _RENDERERS:
        if value is None:
            return True
        try:
            freeze(value)
        except Unsnapshottable:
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
