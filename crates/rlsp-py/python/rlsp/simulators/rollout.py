"""A robot's policy scored in the real simulator, by rollouts."""

from __future__ import annotations

import math
from typing import Any, Optional, Tuple

import numpy as np

from rlsp.errors import InvalidInputError


def rollout_return(
    env: Any,
    problem: Any,
    policy: Any,
    *,
    theta: Optional[Any] = None,
    episodes: int = 100,
    seed: int = 0,
    living_reward: Optional[float] = None,
) -> Tuple[float, float]:
    """The true return of ``policy`` (``[H, S, A]``, or an ``Evaluation``,
    whose ``policy`` is used) run in the simulator itself from s_0: ``(mean, standard error)`` over
    ``episodes`` rollouts, each state read back from the environment by
    ``mdp.state_index``. The return counts the reward of s_0 and of each of
    the H states after it, plus ``living_reward`` per state, as
    ``Evaluation.achieved`` does, so on exact dynamics the two agree within
    the standard error. The environment is left in s_0.

    Args:
        theta: the reward to count (default: the problem's theta_true).
        living_reward: per state (default: the library's, as ``evaluate``).
    """
    if living_reward is None:
        from rlsp._rlsp import defaults

        living_reward = float(defaults()["living_reward"])
    mdp = problem.mdp
    if mdp.simulator is None:
        raise InvalidInputError("the problem's MDP was not made from a simulator (Problem.from_gymnasium)")
    pi = np.asarray(getattr(policy, "policy", policy), dtype=np.float64)
    if pi.ndim != 3 or pi.shape[1:] != (mdp.n_states, mdp.n_actions):
        raise InvalidInputError(f"policy must be [H, S, A] = [H, {mdp.n_states}, {mdp.n_actions}], got shape {pi.shape}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise InvalidInputError(f"episodes must be an integer >= 1, got {episodes!r}")
    weights = problem.theta_true if theta is None else np.asarray(theta, dtype=np.float64)
    if weights is None:
        raise InvalidInputError("the problem has no theta_true; give theta=")
    reward = mdp.reward(weights)
    sim = mdp.simulator
    values = sim.action_values
    adapter = sim.adapter
    rng = np.random.default_rng(seed)
    env.unwrapped.np_random = np.random.default_rng([seed, 1])
    s0 = problem.observed_state
    totals = np.empty(episodes)
    try:
        for e in range(episodes):
            sim.restore(env, s0)
            s = s0
            total = reward[s] + living_reward
            for t in range(pi.shape[0]):
                if sim.terminal[s]:
                    total += reward[s] + living_reward
                    continue
                a = int(rng.choice(len(values), p=pi[t, s] / pi[t, s].sum()))
                if adapter is None:
                    ended = bool(env.unwrapped.step(values[a])[2])
                else:
                    ended = bool(adapter.step(env, values[a]))
                # A step that ended the episode enters the state's absorbing
                # copy where the MDP has one.
                s = sim.state_index(env, terminated=ended)
                total += reward[s] + living_reward
            totals[e] = total
    finally:
        sim.restore(env, s0)
    std = float(totals.std(ddof=1)) if episodes > 1 else math.nan
    return float(totals.mean()), std / math.sqrt(episodes)
