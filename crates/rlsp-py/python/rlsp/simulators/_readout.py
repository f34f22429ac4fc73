"""What each enumerated state shows: its features (:func:`feature_matrix`)
and the observation the step into it returned (:func:`observations`)."""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Hashable, List, Optional, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError, RlspError
from rlsp.simulators._checks import _same, _stepped
from rlsp.simulators._protocol import Adapter

#: Up to this many features a state's are checked for finiteness in Python.
_FEW_FEATURES = 64


def _observed_step(env: Any, adapter: Adapter, value: Any) -> Any:
    """The observation of the adapter's step of ``value``: the last one
    ``env.unwrapped.step`` returned while the adapter stepped (its own
    ``step``, the one the enumeration took, whatever else it does)."""
    u = env.unwrapped
    seen: List[Any] = []
    own = vars(u).get("step")
    inner = u.step

    def recording(*args: Any, **kwargs: Any) -> Any:
        out = inner(*args, **kwargs)
        seen.append(out)
        return out

    u.step = recording
    try:
        _stepped(adapter, env, value)
    finally:
        if own is None:
            vars(u).pop("step", None)
        else:
            u.step = own
    if not seen or not isinstance(seen[-1], tuple) or not seen[-1]:
        raise InvalidInputError(
            f"the adapter's step of action {value} did not call env.unwrapped.step (or it returned no observation), "
            "so the observations obs_features= reads are unknown; give features= (of the environment) in place of obs_features="
        )
    return seen[-1][0]


def observations(
    env: Any,
    adapter: Adapter,
    snapshots: Sequence[Hashable],
    parents: Dict[int, Optional[Tuple[int, int]]],
    start_observations: Dict[int, Any],
    actions: Sequence[Any],
    tries: int = 100,
) -> List[Any]:
    """The observation of each state: the one the adapter's step (the
    enumeration's) got from ``env.unwrapped.step`` entering it from the
    state it was first reached from, through the ``ObservationWrapper``s
    (replayed; for a stochastic simulator up to ``tries`` times until the
    step reaches it again), or the reset's for a start; copied."""
    import copy

    from rlsp.simulators.observation import wrapped_observation

    out: List[Any] = []
    for i, snap in enumerate(snapshots):
        parent = parents.get(i)
        if parent is None:
            out.append(start_observations[i])
            continue
        j, a = parent
        for _ in range(tries):
            try:
                adapter.restore(env, snapshots[j])
                # The step the enumeration took (the adapter's: for the
                # built-in ones the environment's own, no ActionWrapper
                # between, no TimeLimit counting), its observation shown
                # through the user's ObservationWrappers: the one the agent
                # sees.
                obs = wrapped_observation(env, _observed_step(env, adapter, actions[a]))
                reached = _same(adapter.save(env), snap)
            except RlspError:
                raise
            except Exception as e:  # noqa: BLE001 - the simulator's failure, reported once
                raise InvalidInputError(f"the simulator failed observing state {i} ({type(e).__name__}: {e})") from e
            if reached:
                out.append(copy.deepcopy(obs))
                break
        else:
            raise InvalidInputError(
                f"stepping state {j} with action {actions[a]} {tries} times never reached state {i} again, so its "
                "observation is unknown; give features= (of the environment) in place of obs_features="
            )
    return out


def feature_matrix(
    env: Any,
    restore: Callable[[int], None],
    n_states: int,
    features: Callable[[Any], Any],
    label: str = "features(env)",
) -> np.ndarray:
    """The features callable on the environment in each state, ``[S, F]``,
    after checking each returns the same number of finite values
    (``label`` names the callable in messages)."""
    rows: List[np.ndarray] = []
    width = None
    for i in range(n_states):
        restore(i)
        try:
            phi = np.asarray(features(env), dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise InvalidInputError(f"{label} in state {i} did not return numbers: {e}") from e
        except RlspError:
            raise
        except Exception as e:  # noqa: BLE001 - the user's callable failed
            raise InvalidInputError(f"{label} failed in state {i} ({type(e).__name__}: {e})") from e
        if phi.ndim != 1:
            raise InvalidInputError(f"{label} must return a vector [F]; in state {i} it returned shape {phi.shape}")
        if width is None:
            width = phi.shape[0]
            if width == 0:
                raise InvalidInputError(f"{label} returned an empty vector; give at least one feature")
        elif phi.shape[0] != width:
            raise InvalidInputError(
                f"{label} returned {phi.shape[0]} values in state {i} but {width} in state 0; every state needs the same features"
            )
        # A few features checked as Python floats: numpy's isfinite costs
        # more than most features callables on so short a vector.
        if not ((width <= _FEW_FEATURES and all(map(math.isfinite, phi.tolist()))) or np.isfinite(phi).all()):
            bad = phi[~np.isfinite(phi)][0]
            raise InvalidInputError(f"{label} returned {bad} in state {i}; every feature must be finite")
        rows.append(phi)
    return np.vstack(rows)
