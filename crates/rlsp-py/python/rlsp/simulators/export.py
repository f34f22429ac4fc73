"""An MDP out to the field's types: seals' ``TabularModelPOMDP``
(``TabularMdp.to_seals``), which imitation's MCE IRL and every seals
consumer take."""

from __future__ import annotations

import os
from typing import Any, Optional

import numpy as np

from rlsp.errors import InvalidInputError, MemoryBudgetError
from rlsp.simulators._checks import real_array


def _budget() -> Optional[int]:
    """The memory budget in bytes: ``rlsp.set_max_memory``'s, else the
    machine's memory where the system tells it."""
    from rlsp._rlsp import max_memory

    set_budget = max_memory()
    if set_budget is not None:
        return int(set_budget)
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return None


def default_start(mdp: Any) -> np.ndarray:
    """``to_seals``' start ``[S]`` when none is given: the published
    table's initial distribution (CliffWalking's state 36), else uniform
    over the reset states the MDP was enumerated from
    (``mdp.simulator.reset_states``), else uniform over every state."""
    n = int(mdp.n_states)
    sim = getattr(mdp, "simulator", None)
    dist = getattr(sim, "initial_distribution", None)
    if dist is not None and len(dist) == n:
        return np.asarray(dist, dtype=np.float64)
    states = getattr(sim, "reset_states", None)
    start = np.zeros(n)
    if states:
        start[list(states)] = 1.0 / len(states)
    else:
        start[:] = 1.0 / n
    return start


def to_seals(mdp: Any, reward: Any, horizon: Any, initial_state_dist: Any = None) -> Any:
    """``mdp`` as a ``seals.base_envs.TabularModelPOMDP``: the same
    transitions ``[S, A, S]``, the features as its observation matrix
    ``[S, F]`` (so ``TabularMdp.from_seals`` gives the MDP back), and the
    reward given.

    Args:
        mdp: a ``rlsp.TabularMdp``.
        reward: ``[S]`` (of the state), ``[S, A]`` or ``[S, A, S]``, as
            seals takes it (``mdp.reward(theta)`` is theta's ``[S]``).
        horizon: episode length in actions, an integer >= 1, or None for
            no limit.
        initial_state_dist: ``[S]``, non-negative, summing to 1 (default:
            :func:`default_start`: a published table's initial
            distribution, else uniform over the MDP's recorded reset
            states, else, for an MDP made from no simulator, uniform over
            every state).

    Raises:
        InvalidInputError: a reward, horizon or distribution of the wrong
            shape, type or range; ``seals`` not installed.
        MemoryBudgetError: the dense transitions would not fit the memory
            budget (``rlsp.set_max_memory``, by default the machine's).
    """
    try:
        from seals.base_envs import TabularModelPOMDP
    except ImportError as e:
        raise InvalidInputError(f"to_seals needs seals (pip install seals): {e}") from e
    n, na = int(mdp.n_states), int(mdp.n_actions)
    r = real_array("reward", reward, f"numbers [S], [S, A] or [S, A, S] = [{n}], [{n}, {na}] or [{n}, {na}, {n}]")
    shapes = [(n,), (n, na), (n, na, n)]
    if r.shape not in shapes:
        raise InvalidInputError(
            f"reward must be [S], [S, A] or [S, A, S] = [{n}], [{n}, {na}] or [{n}, {na}, {n}], got shape {r.shape}"
        )
    if not np.all(np.isfinite(r)):
        raise InvalidInputError(f"reward must be finite, got {r[~np.isfinite(r)].flat[0]}")
    if horizon is not None:
        if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or not 1 <= int(horizon) <= 2**63 - 1:
            raise InvalidInputError(f"horizon must be an integer >= 1 (or None: no limit), got {horizon!r:.40}")
        horizon = int(horizon)
    if initial_state_dist is None:
        start = default_start(mdp)
    else:
        start = real_array("initial_state_dist", initial_state_dist, f"{n} probabilities")
        if start.shape != (n,):
            raise InvalidInputError(f"initial_state_dist must be [S] = [{n}], got shape {start.shape}")
        if not np.all(np.isfinite(start)) or np.any(start < 0) or abs(start.sum() - 1.0) > 1e-9:
            raise InvalidInputError(
                f"initial_state_dist must be non-negative and sum to 1, got sum {float(start.sum())!r} (least {float(start.min())!r})"
            )
    needed = 8 * n * na * n
    budget = _budget()
    if budget is not None and needed > budget:
        raise MemoryBudgetError(
            f"to_seals needs the dense transitions [S, A, S] = [{n}, {na}, {n}], {needed:,} bytes, over the memory "
            f"budget of {budget:,}; seals' tabular environments are dense (rlsp.set_max_memory to raise it)"
        )
    dense = mdp.transitions.toarray().reshape(n, na, n)
    return TabularModelPOMDP(
        transition_matrix=dense,
        observation_matrix=np.asarray(mdp.features, dtype=np.float64),
        reward_matrix=r,
        horizon=horizon,
        initial_state_dist=start,
    )
