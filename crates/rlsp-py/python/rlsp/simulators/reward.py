"""The inferred reward back in the environment: :class:`RewardWrapper`, a
``gymnasium.Wrapper`` any RL library can train on."""

from __future__ import annotations

from typing import Any, Dict, Optional, SupportsFloat, Tuple

import gymnasium as gym
import numpy as np

from rlsp.errors import InvalidInputError
from rlsp.simulators._checks import real_array

MODES = ("replace", "add")


def _vector(name: str, value: Any, length: int, what: str) -> np.ndarray:
    v = real_array(name, value, f"{length} numbers ({what})")
    if v.ndim != 1 or v.shape[0] != length:
        raise InvalidInputError(f"{name} must be {length} numbers ({what}), got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InvalidInputError(f"{name} must be finite, got {v[~np.isfinite(v)][0]}")
    return v


class RewardWrapper(gym.Wrapper):  # type: ignore[type-arg]
    """An environment whose reward is one an MDP of it assigns: ``step``
    returns ``theta . phi(s')`` (or ``reward[s']``) of the state ``s'`` the
    step enters, read back by ``mdp.state_index``.

    ``mode="replace"`` returns that reward alone; ``mode="add"`` adds it to
    the environment's own (the robot's additive combination of the
    specified and the inferred reward). ``info`` gains ``"rlsp_state"``
    (the MDP's index of the state, on ``reset`` too) and
    ``"env_reward"`` (the environment's own reward). ``mdp.state_index``
    and ``mdp.restore`` work on the wrapper itself. It pickles (with its
    environment and MDP), so it runs inside
    ``gymnasium.vector.SyncVectorEnv`` and ``AsyncVectorEnv``.

    Args:
        env: the environment, of the class the MDP was made from (any
            wrappers around it are kept).
        mdp: a ``rlsp.TabularMdp`` made from it (``from_gymnasium``).
        theta: feature weights ``[F]`` (``mdp.n_features``), or a dict of
            feature name to weight (the others 0).
        reward: a reward per state ``[S]`` instead (give one of the two).
        mode: "replace" or "add".

    Raises:
        InvalidInputError: a wrong theta, reward, mode or environment; and
            from ``step`` or ``reset``,
            :class:`rlsp.simulators.UnknownStateError` (an
            ``InvalidInputError``) naming a state the MDP does not hold.
    """

    def __init__(
        self,
        env: Any,
        mdp: Any,
        theta: Any = None,
        reward: Any = None,
        mode: str = "replace",
    ) -> None:
        if not isinstance(env, gym.Env):
            raise InvalidInputError(f"env must be a Gymnasium environment, got {type(env).__name__}")
        simulator = getattr(mdp, "simulator", None)
        if simulator is None or not hasattr(mdp, "state_index"):
            raise InvalidInputError(
                "mdp must be a rlsp.TabularMdp made from this kind of environment (TabularMdp.from_gymnasium)"
                + (" (this one was not made from a simulator)" if hasattr(mdp, "state_index") else f", got {type(mdp).__name__}")
            )
        simulator.check_env(env)
        if not isinstance(mode, str) or mode not in MODES:
            raise InvalidInputError(f"mode must be one of {', '.join(MODES)}, got {mode!r:.40}")
        if (theta is None) == (reward is None):
            raise InvalidInputError("give theta (feature weights) or reward (one value per state), one of the two")
        if theta is not None:
            names = list(mdp.feature_names)
            if isinstance(theta, dict):
                unknown = [k for k in theta if k not in names]
                if unknown:
                    raise InvalidInputError(
                        f"theta names {unknown[0]!r:.40}, not a feature; the features are {', '.join(names)}"
                    )
                theta = [theta.get(n, 0.0) for n in names]
            weights = _vector("theta", theta, mdp.n_features, "one weight per feature")
            values = np.asarray(mdp.reward(weights), dtype=np.float64)
        else:
            values = _vector("reward", reward, mdp.n_states, "one value per state of the MDP")
        super().__init__(env)
        self.mdp = mdp
        self.mode = mode
        #: the reward of each MDP state ``[S]``
        self.state_reward = values
        self._simulator = simulator

    def _state(self, terminated: bool = False) -> int:
        return int(self._simulator.state_index(self.env, terminated=terminated))

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[Any, Dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        info = dict(info)
        info["rlsp_state"] = self._state()
        return obs, info

    def step(self, action: Any) -> Tuple[Any, SupportsFloat, bool, bool, Dict[str, Any]]:
        obs, env_reward, terminated, truncated, info = self.env.step(action)
        # A step that ended the episode enters the state's absorbing copy
        # where the MDP has one (its features, so its reward, are the same).
        s = self._state(bool(terminated))
        r = float(self.state_reward[s])
        if self.mode == "add":
            r += float(env_reward)
        info = dict(info)
        info["rlsp_state"] = s
        info["env_reward"] = env_reward
        return obs, r, terminated, truncated, info

    def __repr__(self) -> str:
        return f"<RewardWrapper mode={self.mode} {self.env}>"
