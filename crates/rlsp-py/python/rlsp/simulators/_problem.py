"""An RLSP problem on a Gymnasium environment: :func:`problem`
(``rlsp.Problem.from_gymnasium``), s_0 the environment's current state and
the MDP :func:`rlsp.simulators.tabular_mdp`'s."""

from __future__ import annotations

from typing import Any, List, Optional, Sequence, Union

import numpy as np

from rlsp.errors import InvalidInputError
from rlsp.simulators._build import Features, tabular_mdp
from rlsp.simulators._checks import real_array
from rlsp.simulators._env import _reset, _restore_wrappers, _wrapper_state


#: The longest horizon ``horizon="auto"`` tries (the methods' search from
#: a horizon of 1: max(2 H, 20)).
AUTO_MAX_HORIZON = 20


def _start(env: Any, mdp: Any, start: Any, reset_seeds: Optional[Sequence[int]]) -> Any:
    """Alice's start: the reset state(s) (their distribution for a
    published table), "uniform", a state index or a distribution."""
    if isinstance(start, str) and start == "uniform":
        return "uniform"
    if not (isinstance(start, str) and start == "reset"):
        return start
    sim = mdp.simulator
    if sim.source == "published table":
        dist = getattr(env.unwrapped, "initial_state_distrib", None)
        if dist is not None:
            # The table's states first; absorbing copies after them, where
            # no episode starts.
            full = np.zeros(mdp.n_states)
            full[: len(dist)] = np.asarray(dist, dtype=np.float64)
            return full
    observed = sim.state_index(env)
    wrappers = _wrapper_state(env)
    states = []
    try:
        for s in [0] if reset_seeds is None else list(reset_seeds):
            _reset(env, int(s))
            states.append(sim.state_index(env))
    finally:
        sim.restore(env, observed)
        _restore_wrappers(wrappers)
    distinct = sorted(set(states))
    if len(distinct) == 1:
        return distinct[0]
    dist = np.zeros(mdp.n_states)
    dist[distinct] = 1.0 / len(distinct)
    return dist


def _theta(value: Any, names: List[str], what: str) -> Any:
    """``theta_spec`` or ``theta_true`` as weights ``[F]``: a dict by
    feature name, or an array, refused naming the keyword."""
    if isinstance(value, dict):
        unknown = [k for k in value if k not in names]
        if unknown:
            raise InvalidInputError(f"{what} names {unknown[0]!r:.40}, not a feature; the features are {', '.join(names)}")
        weights = [value.get(n, 0.0) for n in names]
        for n, w in zip(names, weights):
            if isinstance(w, bool) or not isinstance(w, (int, float, np.integer, np.floating)):
                raise InvalidInputError(f"{what}[{n!r}] must be a number, got {w!r:.40}")
        value = weights
    array = real_array(what, value, f"{len(names)} weights, one per feature ({', '.join(names)})")
    if array.shape != (len(names),):
        raise InvalidInputError(
            f"{what} must be {len(names)} weights, one per feature ({', '.join(names)}), got shape {array.shape}"
        )
    if not np.all(np.isfinite(array)):
        raise InvalidInputError(f"{what} must be finite, got {array[~np.isfinite(array)][0]}")
    return array


def _temperature(value: Any) -> float:
    """``temperature`` (1/beta) as a number; its range is Problem's to
    check."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"temperature must be a positive number (1/beta), got {value!r:.40}")
    try:
        return float(value)
    except OverflowError:
        raise InvalidInputError(f"temperature must be a positive number (1/beta), got {value!r:.40}") from None


def _check_start(start: Any, n_states: int) -> None:
    """Refuses a ``start`` that is not "reset", "uniform", a state index or
    a distribution, naming the keyword (a distribution's values are
    Problem's to check)."""
    if isinstance(start, str):
        if start not in ("reset", "uniform"):
            raise InvalidInputError(f'start must be "reset", "uniform", a state index or a distribution [S], got {start!r:.40}')
        return
    if isinstance(start, (int, np.integer)) and not isinstance(start, (bool, np.bool_)):
        if not 0 <= int(start) < n_states:
            raise InvalidInputError(f"start must be a state index in 0..{n_states - 1}, got {start!r:.40}")
        return
    dist = real_array("start", start, f'"reset", "uniform", a state index or a distribution [S] = [{n_states}]')
    if dist.shape != (n_states,):
        raise InvalidInputError(f"start as a distribution must be [S] = [{n_states}], got shape {dist.shape}")


def problem(
    env: Any,
    features: Features = None,
    *,
    horizon: Union[int, str],
    theta_spec: Any,
    theta_true: Any = None,
    start: Any = "reset",
    temperature: float = 1.0,
    name: Optional[str] = None,
    **options: Any,
) -> Any:
    """An RLSP problem whose observed state s_0 is the environment's current
    state (the environment is left in it) and whose MDP is
    :func:`tabular_mdp`'s (every keyword of it accepted).

    Args:
        horizon: Alice's horizon in actions, or "auto": the horizon in
            1..20 with the largest Laplace evidence p(s_0 | H)
            (``Problem.choose_horizon``, as the methods' ``horizon="auto"``
            searches).
        theta_spec: the specified reward, ``[F]`` or a dict of feature name
            to weight (the others 0).
        theta_true: the true reward, to score methods against (optional).
        start: Alice's start: "reset" (the reset state(s); for a published
            table its initial distribution), "uniform", a state index or a
            distribution ``[S]``.
    """
    from rlsp._rlsp import Problem

    temperature = _temperature(temperature)
    if name is not None and not isinstance(name, str):
        raise InvalidInputError(f"name must be a string, got {name!r:.40}")
    mdp = tabular_mdp(env, features, **options)
    observed = mdp.state_index(env)
    names = mdp.feature_names
    _check_start(start, mdp.n_states)
    initial = _start(env, mdp, start, options.get("reset_seeds"))
    label = name if name is not None else getattr(getattr(env, "spec", None), "id", None) or type(env.unwrapped).__name__
    auto = isinstance(horizon, str) and horizon == "auto"
    args = (
        _theta(theta_spec, names, "theta_spec"),
        None if theta_true is None else _theta(theta_true, names, "theta_true"),
        initial,
        temperature,
        label,
    )
    # Any other value goes to Problem, which refuses what is not a horizon.
    chosen = Problem(mdp, observed, 1 if auto else horizon, *args)  # type: ignore[arg-type]
    if auto:
        best, _ = chosen.choose_horizon(AUTO_MAX_HORIZON)
        chosen = Problem(mdp, observed, int(best), *args)
    return chosen
