"""A Gymnasium environment as a ``rlsp.TabularMdp``: :func:`tabular_mdp`
(``rlsp.TabularMdp.from_gymnasium``), a published table converted exactly,
any other environment enumerated through its adapter."""

from __future__ import annotations

import copy
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from rlsp.errors import InvalidInputError
from rlsp.simulators._checks import action_values, check_hashable
from rlsp.simulators._enumerate import breadth_first, compressed_rows, counts_to_rows, feature_matrix, observations
from rlsp.simulators._env import _call, _reset, _restore_wrappers, _wrapper_state
from rlsp.simulators._protocol import Adapter
from rlsp.simulators.attributes import AttributeAdapter
from rlsp.simulators.enumeration import Enumeration, env_class
from rlsp.simulators.minigrid import MiniGridAdapter, MiniGridFeatures
from rlsp.simulators.observation import OneHotObservation, discrete_size, wrapped_observation
from rlsp.simulators.toy_text import ToyTextAdapter, published_table, table_dynamics


#: Default most states an enumeration may reach.
MAX_STATES = 100_000

Features = Union[None, Callable[[Any], Any], Any]


def _is_minigrid(env: Any) -> bool:
    try:
        from minigrid.minigrid_env import MiniGridEnv
    except ImportError:
        return False
    return isinstance(env.unwrapped, MiniGridEnv)


def _check_count(name: str, value: Any, low: int, high: Optional[int] = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < low:
        bound = f">= {low}" if high is None else f"in {low}..{high}"
        raise InvalidInputError(f"{name} must be an integer {bound}, got {value!r:.40}")
    if high is not None and int(value) > high:
        raise InvalidInputError(f"{name} must be an integer in {low}..{high}, got {value!r:.40}")
    return int(value)


#: The largest max_states taken (an index of the MDP is a 64-bit
#: integer; past it a typo).
MAX_MAX_STATES = 2**63 - 1

#: Most worker processes and most samples per pair taken (past them a
#: typo, refused before any work).
MAX_WORKERS = 1024
MAX_SAMPLES_PER_PAIR = 1_000_000


def _check_seeds(reset_seeds: Any) -> List[int]:
    if reset_seeds is None:
        return [0]
    if (
        isinstance(reset_seeds, (str, bytes))
        or not isinstance(reset_seeds, (list, tuple, range, np.ndarray))
        # a 0-d array cannot be iterated, a 2-d one is not a list of seeds
        or (isinstance(reset_seeds, np.ndarray) and reset_seeds.ndim != 1)
    ):
        raise InvalidInputError(f"reset_seeds must be a list of seeds (integers >= 0), got {reset_seeds!r:.40}")
    seeds = [_check_count("each of reset_seeds", s, 0, 2**64 - 1) for s in reset_seeds]
    if not seeds:
        raise InvalidInputError("reset_seeds is empty; give at least one seed")
    return seeds


def _action_values(actions: Any) -> Optional[List[int]]:
    """The action values of ``actions=`` for the toy-text and attribute
    adapters (integers, distinct, not empty)."""
    return action_values(actions)


def _action_names(adapter: Any) -> Optional[List[str]]:
    names = getattr(adapter, "action_names", None)
    return None if names is None else [str(n) for n in names]


def _check_feature_names(feature_names: Any) -> None:
    if feature_names is None:
        return
    if isinstance(feature_names, (str, bytes)) or not isinstance(feature_names, (list, tuple)):
        raise InvalidInputError(f"feature_names must be a list of strings, one per feature, got {feature_names!r:.40}")
    for n in feature_names:
        if not isinstance(n, str):
            raise InvalidInputError(f"feature_names must be a list of strings, one per feature, got {n!r:.40} in it")


def _names(features: Any, feature_names: Optional[Sequence[str]], width: int) -> List[str]:
    names = feature_names if feature_names is not None else getattr(features, "names", None)
    if names is None:
        return [f"f{i}" for i in range(width)]
    names = [str(n) for n in names]
    if len(names) != width:
        raise InvalidInputError(f"{len(names)} feature names for {width} features; give one name per feature")
    return names



def tabular_mdp(
    env: Any,
    features: Features = None,
    *,
    obs_features: Optional[Callable[[Any], Any]] = None,
    feature_names: Optional[Sequence[str]] = None,
    adapter: Optional[Adapter] = None,
    actions: Optional[Sequence[Any]] = None,
    noop: Optional[int] = None,
    reset_seeds: Optional[Sequence[int]] = None,
    max_states: int = MAX_STATES,
    samples_per_pair: Optional[int] = None,
    deterministic: bool = False,
    seed: int = 0,
    workers: int = 1,
    progress: Optional[bool] = None,
) -> Any:
    """A Gymnasium environment as a ``rlsp.TabularMdp`` whose ``simulator``
    is an :class:`Enumeration`; the environment is left in its state.

    Args:
        env: a Gymnasium environment (wrappers are looked through).
        features: ``features(env) -> [F]`` in the environment's current
            state (names from ``feature_names`` or the callable's ``names``);
            for a published table also an array ``[S, F]``. Default for
            MiniGrid: :class:`MiniGridFeatures` of the reset room; for a
            ``Discrete`` observation space, the observation one-hot
            (:class:`OneHotObservation`, features ``obs_<value>``).
        obs_features: in place of ``features``, ``obs_features(obs) -> [F]``
            of a state's observation: the one ``env.step`` returned
            entering the state from the one it was first found from (the
            reset's for a start; a published table's state is its
            observation). Give one or the other.
        adapter: how to save, restore and step the environment (default:
            :class:`MiniGridAdapter` for MiniGrid, :class:`ToyTextAdapter`
            for toy-text environments when sampling, else
            :class:`AttributeAdapter`, the environment's instance
            attributes). Every adapter is checked as it runs: ``save``
            after ``restore`` must give the snapshot back, snapshots must
            be hashable, ``step`` must return a bool, ``actions`` must not
            be empty.
        actions: MiniGrid actions to keep (names or values; default all).
        noop: the do-nothing action (default: MiniGrid's "done" when kept).
        reset_seeds: the seeds of the reset states enumeration starts from
            (default ``[0]``).
        max_states: most states to enumerate; past it, an error.
        samples_per_pair: steps per state and action to estimate stochastic
            dynamics from (default: the published table if there is one,
            else 1: one step per pair, the simulator checked for
            determinism by stepping each pair a second time, its random
            state moved on, and refused where the two differ).
        deterministic: the promise that the simulator is deterministic:
            skips that check (half the steps).
        seed: seeds the sampling (per state and action).
        workers: worker processes for the enumeration (each gets a copy of
            the environment and adapter; they must pickle with cloudpickle).
        progress: a progress bar (states expanded, found, on the frontier)
            once the enumeration runs past 2 s; default None: when stderr
            is a terminal.
    """
    from rlsp._rlsp import _mdp_from_rows

    max_states = _check_count("max_states", max_states, 1, MAX_MAX_STATES)
    workers = _check_count("workers", workers, 1, MAX_WORKERS)
    seed = _check_count("seed", seed, 0, 2**64 - 1)
    if samples_per_pair is not None:
        samples_per_pair = _check_count("samples_per_pair", samples_per_pair, 1, MAX_SAMPLES_PER_PAIR)
    if not isinstance(deterministic, (bool, np.bool_)):
        raise InvalidInputError(f"deterministic must be True or False, got {deterministic!r:.40}")
    if deterministic and samples_per_pair is not None and samples_per_pair > 1:
        raise InvalidInputError(
            f"deterministic=True and samples_per_pair={samples_per_pair} contradict; sample a stochastic "
            "simulator, or promise a deterministic one"
        )
    if progress is None:
        import sys

        # By itself where someone watches: a bar once enumeration runs
        # past 2 s.
        progress = bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not isinstance(progress, (bool, np.bool_)):
        raise InvalidInputError(f"progress must be True, False or None (a bar on a terminal), got {progress!r:.40}")
    if not hasattr(env, "unwrapped"):
        raise InvalidInputError(f"env must be a Gymnasium environment, got {type(env).__name__}")
    if adapter is not None and not isinstance(adapter, Adapter):
        missing = [m for m in ("save", "restore", "actions", "step") if not callable(getattr(adapter, m, None))]
        raise InvalidInputError(f"the adapter has no {missing[0]}(); see rlsp.simulators.Adapter")
    if features is not None and obs_features is not None:
        raise InvalidInputError(
            "give features= (a callable of the environment) or obs_features= (a callable of the observation), not both"
        )
    if obs_features is not None and not callable(obs_features):
        raise InvalidInputError(f"obs_features must be a callable obs_features(obs) -> [F], got {type(obs_features).__name__}")
    seeds = _check_seeds(reset_seeds)
    _check_feature_names(feature_names)
    if noop is not None:
        # Its upper bound, the number of actions, is checked once known.
        _check_count("noop", noop, 0)
    table = published_table(env)
    if actions is not None and not _is_minigrid(env):
        # Checked before any work, whichever path reads them.
        _action_values(actions)
    if table is not None and samples_per_pair is None and adapter is None:
        if actions is not None:
            raise InvalidInputError(
                "actions= keeps some actions of an enumerated environment; a published table (env.unwrapped.P) "
                "converts with all of them: pass adapter=rlsp.simulators.ToyTextAdapter([...]) to enumerate "
                "only those actions"
            )
        return _from_table(env, table, features, obs_features, feature_names, noop, max_states)
    if adapter is None:
        if _is_minigrid(env):
            adapter = MiniGridAdapter(actions)
        elif table is not None or hasattr(env.unwrapped, "s"):
            adapter = ToyTextAdapter(_action_values(actions))
        else:
            adapter = AttributeAdapter(actions=_action_values(actions))
    elif actions is not None:
        raise InvalidInputError("actions= chooses MiniGrid's actions for the built-in adapter; with adapter= let it choose")
    for method in ("save", "restore", "actions", "step"):
        if not callable(getattr(adapter, method, None)):
            raise InvalidInputError(f"the adapter has no {method}(); see rlsp.simulators.Adapter")
    wrappers = _wrapper_state(env)
    observed = _call("save the environment's state (call env.reset() first)", adapter.save, env)
    check_hashable(observed)
    samples = 1 if samples_per_pair is None else samples_per_pair
    try:
        starts = []
        reset_observations = []
        for k, s in enumerate(seeds):
            obs = _reset(env, s)
            prepare = getattr(adapter, "prepare", None)
            if prepare is not None:
                _call("prepare the adapter", prepare, env)
            if k == 0:
                # An adapter that chose its state attributes at s_0 (no reset
                # before its first save) chooses them at the first reset.
                rebase = getattr(adapter, "_rebase", None)
                if rebase is not None:
                    observed = rebase(observed)
            starts.append(_call("save the reset state", adapter.save, env))
            reset_observations.append(copy.deepcopy(obs))
        if features is None and obs_features is None:
            if _is_minigrid(env):
                features = MiniGridFeatures(env)
            elif discrete_size(env) is not None:
                obs_features = OneHotObservation(env)
            else:
                raise InvalidInputError(
                    "give features= (a callable features(env) -> [F]) or obs_features= (a callable obs_features(obs) "
                    "-> [F]); MiniGrid and Discrete observation spaces alone have a default"
                )
        if features is not None and not callable(features):
            raise InvalidInputError("features must be a callable features(env) -> [F] for an enumerated environment")
        parents: Optional[Dict[int, Any]] = {} if obs_features is not None else None
        snapshots, counts, terminal, steps, index = breadth_first(
            env, adapter, starts, max_states=max_states, samples_per_pair=samples,
            seed=seed, workers=workers, progress=progress,
            check_determinism=samples == 1 and not deterministic, parents=parents,
        )
        if observed not in index:
            raise InvalidInputError(
                f"the environment's current state (s_0) is not among the {len(snapshots)} states reachable "
                "from its reset state(s); give the reset_seeds it came from, or act from a reset"
            )
        if obs_features is not None:
            assert parents is not None
            first_reset: Dict[int, Any] = {}
            for key, obs in zip(starts, reset_observations):
                first_reset.setdefault(index[key], obs)
            seen = observations(env, adapter, snapshots, parents, first_reset, list(adapter.actions(env)))
            of_obs = obs_features
            phi = _observation_matrix(env, seen, of_obs)
            features = of_obs
        else:
            assert features is not None
            phi = feature_matrix(env, lambda i: adapter.restore(env, snapshots[i]), len(snapshots), features)
    except BaseException:
        # Back to s_0 if the simulator can; the first error is the one
        # reported.
        try:
            adapter.restore(env, observed)
            _restore_wrappers(wrappers)
        except Exception:  # noqa: BLE001
            pass
        raise
    adapter.restore(env, observed)
    # The wrappers as they were at s_0: the resets and replayed steps left
    # TimeLimit's count and the like at other values.
    _restore_wrappers(wrappers)
    offsets, cols, probs, worst = counts_to_rows(counts)
    if noop is None:
        noop = getattr(adapter, "noop", None)
    enumeration = Enumeration(
        source="enumerated",
        adapter=adapter,
        snapshots=snapshots,
        samples_per_pair=samples,
        n_samples=steps,
        max_standard_error=worst if samples > 1 else None,
        terminal=terminal,
        action_values=list(adapter.actions(env)),
        env_class=env_class(env),
        reset_seeds=seeds,
        action_names=_action_names(adapter),
        reset_states=sorted({index[key] for key in starts}),
    )
    n, na = len(snapshots), len(enumeration.action_values)
    names = _names(features, feature_names, phi.shape[1])
    if noop is not None:
        noop = _check_count("noop", noop, 0, na - 1)
    return _mdp_from_rows(n, na, noop, offsets, cols, probs, phi.ravel(), names, enumeration)


def _observation_matrix(env: Any, seen: Sequence[Any], obs_features: Callable[[Any], Any]) -> np.ndarray:
    """``obs_features`` of each state's observation, ``[S, F]``."""
    current = [0]

    def point(i: int) -> None:
        current[0] = i

    return feature_matrix(env, point, len(seen), lambda _: obs_features(seen[current[0]]), label="obs_features(obs)")


def _from_table(
    env: Any, table: Any, features: Features, obs_features: Any, feature_names: Any, noop: Any, max_states: int
) -> Any:
    """A published table converted exactly."""
    from rlsp._rlsp import _mdp_from_rows

    u = env.unwrapped
    n = len(table)
    if n > max_states:
        raise InvalidInputError(f"the table has {n} states, more than max_states = {max_states}; raise max_states")
    na = int(u.action_space.n)
    distribution = getattr(u, "initial_state_distrib", None)
    starts = range(n) if distribution is None else [int(s) for s in np.flatnonzero(np.asarray(distribution) > 0)]
    rows, snapshots, terminal = table_dynamics(table, na, starts)
    offsets, cols, probs = compressed_rows(rows)
    if features is None and obs_features is None:
        if discrete_size(env) != n:
            raise InvalidInputError(
                "give features= (a callable features(env) -> [F], or an array [S, F]) or obs_features= "
                "(a callable obs_features(obs) -> [F])"
            )
        obs_features = OneHotObservation(env)
    if obs_features is not None:
        # A toy-text environment's observation is its state, shown through
        # the user's observation wrappers.
        seen = [_call("apply the observation wrappers", wrapped_observation, env, s) for s in range(n)]
        phi = _observation_matrix(env, seen, obs_features)
        features = obs_features
    elif callable(features):
        saved = getattr(u, "s", None)
        try:
            phi = feature_matrix(env, lambda i: setattr(u, "s", i), n, features)
        finally:
            # Back to the state it was in, or to none (a table's features
            # were read from an environment never reset).
            if saved is not None:
                u.s = saved
            elif hasattr(u, "s"):
                del u.s
    else:
        raw = np.asarray(features) if not isinstance(features, (str, bytes)) else np.asarray(None, dtype=object)
        if raw.dtype.kind not in "biuf":
            raise InvalidInputError(
                f"features must be a callable features(env) -> [F] or real numbers [S, F] = [{n}, F], "
                f"got {type(features).__name__} of {raw.dtype}"
            )
        phi = raw.astype(np.float64)
        if phi.ndim != 2 or phi.shape[0] != n or phi.shape[1] == 0:
            raise InvalidInputError(f"features must be [S, F] = [{n}, F] with F >= 1, got shape {phi.shape}")
        if not np.all(np.isfinite(phi)):
            raise InvalidInputError(f"features must be finite, got {phi[~np.isfinite(phi)][0]}")
    # An absorbing copy has the features of the state it copies.
    phi = phi[snapshots]
    enumeration = Enumeration(
        source="published table",
        adapter=None,
        snapshots=snapshots,
        samples_per_pair=None,
        n_samples=0,
        max_standard_error=None,
        terminal=np.asarray(terminal, dtype=bool),
        action_values=list(range(na)),
        env_class=env_class(env),
        reset_states=list(starts),
        initial_distribution=None if distribution is None else _padded(distribution, len(snapshots)),
    )
    names = _names(features, feature_names, phi.shape[1])
    if noop is not None:
        noop = _check_count("noop", noop, 0, na - 1)
    return _mdp_from_rows(len(snapshots), na, noop, offsets, cols, probs, phi.ravel(), names, enumeration)


def _padded(distribution: Any, n: int) -> List[float]:
    """A table's initial distribution over its states, 0 on the absorbing
    copies after them (where no episode starts)."""
    full = np.zeros(n)
    d = np.asarray(distribution, dtype=np.float64)
    full[: len(d)] = d
    return [float(p) for p in full / full.sum()]
