"""Features of a state from its observation: the default one-hot of a
``Discrete`` observation space (:class:`OneHotObservation`)."""

from __future__ import annotations

from typing import Any, List, Optional

import numpy as np

from rlsp.errors import InvalidInputError


def discrete_size(env: Any) -> Optional[int]:
    """The number of observations of a ``Discrete`` observation space, or
    None for any other space."""
    try:
        from gymnasium.spaces import Discrete
    except ImportError:  # pragma: no cover - gymnasium is how environments get here
        return None
    space = getattr(env, "observation_space", None)
    return int(space.n) if isinstance(space, Discrete) else None


class OneHotObservation:
    """``obs -> [n]``, 1 at the observation's place in a ``Discrete(n,
    start)`` observation space (features named ``obs_<value>``)."""

    def __init__(self, env: Any) -> None:
        space = env.observation_space
        self.n = int(space.n)
        self.start = int(getattr(space, "start", 0))

    @property
    def names(self) -> List[str]:
        return [f"obs_{self.start + k}" for k in range(self.n)]

    def __call__(self, obs: Any) -> np.ndarray:
        k = int(obs) - self.start
        if not 0 <= k < self.n:
            raise InvalidInputError(f"observation {obs!r} is outside the Discrete({self.n}, start={self.start}) space")
        phi = np.zeros(self.n)
        phi[k] = 1.0
        return phi


def wrapped_observation(env: Any, obs: Any) -> Any:
    """``obs`` of ``env.unwrapped`` as the wrapper stack shows it: each
    ``gymnasium.ObservationWrapper``'s ``observation``, innermost first."""
    import gymnasium as gym

    stack = []
    e = env
    while isinstance(e, gym.Wrapper):
        stack.append(e)
        e = e.env
    for w in reversed(stack):
        if isinstance(w, gym.ObservationWrapper):
            obs = w.observation(obs)
    return obs
