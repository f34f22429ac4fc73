"""The inferred reward back in the environment: :class:`RewardWrapper`, a
``gymnasium.Wrapper`` any RL library can train on."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, SupportsFloat, Tuple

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


def _action_wrappers(env: Any) -> List[str]:
    """The class names of the ``gymnasium.ActionWrapper``s between ``env``
    and ``env.unwrapped``, outermost first."""
    out = []
    e = env
    while isinstance(e, gym.Wrapper):
        if isinstance(e, gym.ActionWrapper):
            out.append(type(e).__name__)
        e = e.env
    return out


def _mdp_actions(mdp: Any) -> List[int]:
    """The environment's action of each of the MDP's actions."""
    return [int(v) for v in getattr(mdp.simulator, "action_values", None) or range(int(mdp.n_actions))]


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
        restrict_actions: an MDP built with ``actions=`` holds only some of
            the environment's actions. True: the wrapper's action space is
            ``Discrete(mdp.n_actions)``, action ``a`` the MDP's action
            ``a`` (``mdp.simulator.action_values[a]`` in the
            environment); refused with an ``ActionWrapper`` inside, which
            would remap it (put the ActionWrapper around the RewardWrapper).
            False (default): the environment's own action space; a step
            with an action the MDP does not hold is refused (where it holds
            only some), as its state would be unknown. With an
            ``ActionWrapper`` inside, the agent's action is the wrapper's
            to remap: the state the step enters is checked instead.

    The wrapper stack may be in any order: ``mdp.state_index`` and the
    reward read ``env.unwrapped``'s state wherever the RewardWrapper sits.

    Raises:
        InvalidInputError: a wrong theta, reward, mode or environment; from
            ``step`` an action outside the MDP's; and from ``step`` or
            ``reset``,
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
        restrict_actions: bool = False,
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
        if not isinstance(restrict_actions, (bool, np.bool_)):
            raise InvalidInputError(f"restrict_actions must be True or False, got {restrict_actions!r:.40}")
        remapped = _action_wrappers(env)
        if restrict_actions and remapped:
            raise InvalidInputError(
                f"restrict_actions=True passes the MDP's action a on as the environment's action "
                f"mdp.simulator.action_values[a], which the {remapped[0]} inside this wrapper would change; "
                "wrap the environment in the RewardWrapper first and the ActionWrapper around it"
            )
        super().__init__(env)
        self.mdp = mdp
        self.mode = mode
        self.restrict_actions = bool(restrict_actions)
        self._action_values = _mdp_actions(mdp)
        self._allowed = self._allowed_actions()
        if self.restrict_actions:
            self.action_space = gym.spaces.Discrete(len(self._action_values))
        #: the reward of each MDP state ``[S]``
        self.state_reward = values
        self._simulator = simulator

    def _allowed_actions(self) -> "Optional[frozenset]":
        """Where the MDP holds only some of a Discrete space's actions, the
        ones a step may take (None: every one, or not known here: an
        ActionWrapper inside remaps the agent's action, so what reaches the
        environment is checked by the state it enters)."""
        if self.restrict_actions or _action_wrappers(self.env):
            return None
        space = self.env.unwrapped.action_space
        if not isinstance(space, gym.spaces.Discrete):
            return None
        start = int(space.start)
        if set(self._action_values) == set(range(start, start + int(space.n))):
            return None
        return frozenset(self._action_values)

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)
        # Pickled before actions were checked: the environment's own action
        # space, an action the MDP lacks refused as a new wrapper does.
        if "restrict_actions" not in state:
            self.restrict_actions = False
        if "_action_values" not in state:
            self._action_values = _mdp_actions(self.mdp)
        if "_allowed" not in state:
            self._allowed = self._allowed_actions()

    def _state(self, terminated: bool = False) -> int:
        return int(self._simulator.state_index(self.env, terminated=terminated))

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[Any, Dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        info = dict(info)
        info["rlsp_state"] = self._state()
        return obs, info

    def _env_action(self, action: Any) -> Any:
        """The environment's action of the agent's ``action``."""
        if not self.restrict_actions and self._allowed is None:
            return action
        try:
            a = int(action)
        except (TypeError, ValueError, OverflowError):
            raise InvalidInputError(f"the action must be an integer, got {action!r:.40}") from None
        if self.restrict_actions:
            if not 0 <= a < len(self._action_values) or a != action:
                raise InvalidInputError(
                    f"the action must be an integer in 0..{len(self._action_values) - 1} (one of the MDP's actions), got {action!r:.40}"
                )
            return self._action_values[a]
        if a not in self._allowed or a != action:  # type: ignore[operator]
            raise InvalidInputError(
                f"action {action!r:.40} is not one of the MDP's actions {sorted(self._allowed)} (it was built with "  # type: ignore[arg-type]
                "actions=), so the state it leads to may not be in the MDP; take one of them, or wrap with "
                "restrict_actions=True for an action space of the MDP's actions alone"
            )
        return action

    def step(self, action: Any) -> Tuple[Any, SupportsFloat, bool, bool, Dict[str, Any]]:
        obs, env_reward, terminated, truncated, info = self.env.step(self._env_action(action))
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
