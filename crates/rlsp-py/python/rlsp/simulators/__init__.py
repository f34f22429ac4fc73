"""RLSP on simulators: Gymnasium environments as tabular MDPs.

``rlsp.TabularMdp.from_gymnasium(env, features)`` and
``rlsp.Problem.from_gymnasium(env, features, horizon=..., theta_spec=...)``
call :func:`tabular_mdp` and :func:`problem` here.

- Environments that publish their transition table (Gymnasium's toy-text
  FrozenLake, CliffWalking, Taxi: ``env.unwrapped.P``) convert exactly.
- Any environment whose state can be saved and restored (MiniGrid built in,
  :class:`MiniGridAdapter`; an environment whose state is its instance
  attributes, :class:`AttributeAdapter`, chosen by itself; any other
  through an :class:`Adapter`) is enumerated breadth-first from its reset
  state(s) through its own ``step``, up to ``max_states``; states where an
  episode ends absorb. Every adapter is checked as it runs.
- Stochastic simulators: ``samples_per_pair`` steps per state and action
  (seeded), the empirical distribution used, the largest standard error
  reported (``mdp.simulator.max_standard_error``). Without it, each pair is
  stepped twice and a difference refused (``deterministic=True`` skips
  the check).

``mdp.state_index(env)`` and ``mdp.restore(env, i)`` map between the
simulator and the MDP; :func:`rollout_return` scores a robot's policy in the
real simulator; :class:`RewardWrapper` gives the environment the reward
RLSP inferred, for any RL library to train on.
"""

from __future__ import annotations

# The builders live in private modules; every name stays importable from
# here (rlsp.TabularMdp.from_gymnasium and rlsp.Problem.from_gymnasium call
# rlsp.simulators.tabular_mdp and rlsp.simulators.problem).
from rlsp.simulators._build import MAX_SAMPLES_PER_PAIR, MAX_STATES, MAX_WORKERS, Features, tabular_mdp  # noqa: F401
from rlsp.simulators._checks import action_values, check_hashable  # noqa: F401
from rlsp.simulators._enumerate import (  # noqa: F401
    breadth_first,
    compressed_rows,
    counts_to_rows,
    feature_matrix,
    observations,
)
from rlsp.simulators._problem import AUTO_MAX_HORIZON, problem  # noqa: F401
from rlsp.simulators._protocol import Adapter
from rlsp.simulators.attributes import AttributeAdapter
from rlsp.simulators.enumeration import Enumeration, UnknownStateError, env_class  # noqa: F401
from rlsp.simulators.export import to_seals
from rlsp.simulators.minigrid import MiniGridAdapter, MiniGridFeatures
from rlsp.simulators.observation import OneHotObservation, discrete_size, wrapped_observation  # noqa: F401
from rlsp.simulators.reward import RewardWrapper
from rlsp.simulators.rollout import rollout_return
from rlsp.simulators.toy_text import ToyTextAdapter, published_table, table_dynamics  # noqa: F401


__all__ = [
    "Adapter",
    "AttributeAdapter",
    "Enumeration",
    "MiniGridAdapter",
    "MiniGridFeatures",
    "OneHotObservation",
    "RewardWrapper",
    "ToyTextAdapter",
    "problem",
    "rollout_return",
    "UnknownStateError",
    "tabular_mdp",
    "to_seals",
]
