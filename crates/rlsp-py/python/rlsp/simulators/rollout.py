"""A robot's policy scored in the real simulator, by rollouts."""

from __future__ import annotations

import math
from typing import Any, Optional, Tuple

import gymnasium as gym
import numpy as np

from rlsp.errors import InvalidInputError, RlspError
from rlsp.simulators._checks import real_array
from rlsp.simulators._env import _Fields, _restore_wrappers, _wrapper_state

#: Most rollouts one call runs (past it a typo, refused before any work).
MAX_EPISODES = 10_000_000


def _steps_unwrapped(adapter: Any) -> bool:
    """Whether ``adapter`` steps ``env.unwrapped`` as a built-in adapter
    does (None: a published table's)."""
    from rlsp.simulators.attributes import AttributeAdapter
    from rlsp.simulators.minigrid import MiniGridAdapter
    from rlsp.simulators.toy_text import ToyTextAdapter

    if adapter is None:
        return True
    return getattr(type(adapter), "step", None) in (AttributeAdapter.step, MiniGridAdapter.step, ToyTextAdapter.step)


def _wrapped_step(env: Any, action: Any) -> bool:
    """``env.step(action)`` through the wrapper stack: did the episode
    end (terminated; a truncation is not an end)?"""
    try:
        out = env.step(action)
    except RlspError:
        raise
    except Exception as e:  # noqa: BLE001 - the environment's or a wrapper's failure, reported once
        raise InvalidInputError(
            f"could not step the environment through its wrappers ({type(e).__name__}: {e}); "
            "reset it (env.reset()) before the rollouts"
        ) from e
    if not isinstance(out, tuple) or len(out) != 5:
        raise InvalidInputError(
            f"env.step returned {type(out).__name__} {out!r:.60}, not Gymnasium's "
            "(observation, reward, terminated, truncated, info)"
        )
    return bool(out[2])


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
    ``mdp.state_index``, stepped through the environment's wrappers (an
    ``ActionWrapper`` remaps the policy's actions, as it does the agent's;
    the MDP's action ``a`` is passed to ``env.step`` as
    ``mdp.simulator.action_values[a]``; a ``TimeLimit``'s truncation never
    ends a rollout, and each starts from the wrappers' state as found;
    a bare environment, or one whose adapter has a ``step`` of its own, is
    stepped by the adapter, as the enumeration stepped it). The return
    counts the reward of s_0 and of each of
    the H states after it, plus ``living_reward`` per state, as
    ``Evaluation.achieved`` does, so on exact dynamics the two agree within
    the standard error. The environment, its wrappers and its generator
    are left as they were, in s_0.

    Args:
        theta: the reward to count (default: the problem's theta_true).
        episodes: rollouts to run, 1..10,000,000.
        seed: seeds the policy's choices and the environment's generator
            for the rollouts (the environment's own generator is put back
            afterwards).
        living_reward: per state (default: the library's, as ``evaluate``).

    Raises:
        InvalidInputError: a policy that is not a distribution (NaN,
            negative, rows not summing to 1, the wrong shape), an
            out-of-range ``episodes`` or ``seed``, a wrong ``theta``, an
            environment of another class than the MDP's.
    """
    if living_reward is None:
        from rlsp._rlsp import defaults

        living_reward = float(defaults()["living_reward"])
    mdp = problem.mdp
    if mdp.simulator is None:
        raise InvalidInputError("the problem's MDP was not made from a simulator (Problem.from_gymnasium)")
    pi = real_array("policy", getattr(policy, "policy", policy), f"[H, S, A] = [H, {mdp.n_states}, {mdp.n_actions}]")
    if pi.ndim != 3 or pi.shape[1:] != (mdp.n_states, mdp.n_actions) or pi.shape[0] == 0:
        raise InvalidInputError(f"policy must be [H, S, A] = [H, {mdp.n_states}, {mdp.n_actions}], got shape {pi.shape}")
    if not np.all(np.isfinite(pi)) or np.any(pi < 0):
        raise InvalidInputError("policy must be probabilities (finite, non-negative)")
    sums = pi.sum(axis=2)
    worst = np.unravel_index(np.argmax(np.abs(sums - 1.0)), sums.shape)
    if abs(sums[worst] - 1.0) > 1e-6:
        raise InvalidInputError(
            f"policy[{worst[0]}, {worst[1]}] sums to {float(sums[worst])!r}; each row of a policy must sum to 1"
        )
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or not 1 <= int(episodes) <= MAX_EPISODES:
        raise InvalidInputError(f"episodes must be an integer in 1..{MAX_EPISODES}, got {episodes!r:.40}")
    episodes = int(episodes)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
        raise InvalidInputError(f"seed must be an integer in 0..2**64-1, got {seed!r:.40}")
    seed = int(seed)
    try:
        finite = not isinstance(living_reward, bool) and math.isfinite(float(living_reward))
    except (TypeError, ValueError, OverflowError):
        finite = False
    if not finite:
        raise InvalidInputError(f"living_reward must be a finite number, got {living_reward!r:.40}")
    living_reward = float(living_reward)
    if theta is None:
        weights = problem.theta_true
        if weights is None:
            raise InvalidInputError("the problem has no theta_true; give theta=")
    else:
        weights = real_array("theta", theta, f"{mdp.n_features} weights")
        if weights.shape != (mdp.n_features,) or not np.all(np.isfinite(weights)):
            raise InvalidInputError(f"theta must be {mdp.n_features} finite weights, got shape {weights.shape}")
    reward = mdp.reward(weights)
    sim = mdp.simulator
    values = sim.action_values
    adapter = sim.adapter
    sim.check_env(env)
    # Through the user's wrappers where there are any (an ActionWrapper
    # remapping actions, a RewardWrapper, a TimeLimit): the environment
    # the agent acts in. Each rollout starts from the wrappers' state as
    # found (a TimeLimit's count), and its truncation never ends one: the
    # policy's horizon does.
    # An adapter's own step (not a built-in one's) is how the environment
    # is stepped, as in the enumeration: it may go through the wrappers
    # itself (env.step).
    wrapped = isinstance(env, gym.Wrapper) and _steps_unwrapped(adapter)
    wrappers = _wrapper_state(env)
    per_rollout = [w for w in wrappers if not isinstance(w[0], _Fields)]
    rng = np.random.default_rng(seed)
    # The environment's own generator is put back afterwards: rollouts
    # leave its random state as they found it.
    u = env.unwrapped
    saved_rng = getattr(u, "_np_random", None)
    u.np_random = np.random.default_rng([seed, 1])
    s0 = problem.observed_state
    totals = np.empty(episodes)
    try:
        for e in range(episodes):
            sim.restore(env, s0)
            _restore_wrappers(per_rollout)
            s = s0
            total = reward[s] + living_reward
            for t in range(pi.shape[0]):
                if sim.terminal[s]:
                    total += reward[s] + living_reward
                    continue
                a = int(rng.choice(len(values), p=pi[t, s] / pi[t, s].sum()))
                if wrapped:
                    ended = _wrapped_step(env, values[a])
                elif adapter is None:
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
        _restore_wrappers(wrappers)
        if saved_rng is None:
            u._np_random = None
        else:
            u.np_random = saved_rng
    std = float(totals.std(ddof=1)) if episodes > 1 else math.nan
    return float(totals.mean()), std / math.sqrt(episodes)
