"""States enumerated from a simulator: breadth-first through its own step,
every adapter checked on the way, the dynamics counted where it is
stochastic (the map back from the simulator to the MDP's states is
:mod:`rlsp.simulators.enumeration`)."""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Dict, Hashable, Iterable, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError, RlspError
from rlsp.simulators._checks import check_hashable
from rlsp.simulators._protocol import Adapter
from rlsp.simulators._snapshot import text
# The map lives in its own module; its names stay importable from here
# (MDPs pickled before the split name rlsp.simulators._enumerate.Enumeration).
from rlsp.simulators.enumeration import Enumeration, UnknownStateError, env_class  # noqa: F401

#: Draw a progress bar when asked and the enumeration has run this long.
_PROGRESS_AFTER_SECONDS = 2.0
#: Below this many states per level, workers cost more than they save.
_PARALLEL_LEVEL = 64
#: Up to this many features a state's are checked for finiteness in Python.
_FEW_FEATURES = 64


def _reseed(env: Any, seed: Sequence[int]) -> None:
    env.unwrapped.np_random = np.random.default_rng(list(seed))


def _same(x: Any, y: Any) -> bool:
    """Whether two snapshots (or outcomes) are equal; snapshots that cannot
    be compared are refused as unhashable ones are."""
    try:
        return bool(x == y)
    except Exception as e:  # noqa: BLE001 - numpy arrays in a snapshot, most often
        for v in (x, y):
            check_hashable(v)
            if isinstance(v, tuple):
                for part in v:
                    check_hashable(part)
        raise InvalidInputError(
            f"the adapter's snapshots cannot be compared ({type(e).__name__}: {e}); a snapshot must be hashable "
            "and compare with =="
        ) from e


def _stepped(adapter: Adapter, env: Any, value: Any) -> bool:
    return _ended(adapter.step(env, value))


def _ended(ended: Any) -> bool:
    """An adapter step's answer as a bool, refused where it is none."""
    if not isinstance(ended, (bool, np.bool_)):
        raise InvalidInputError(
            f"the adapter's step must return a bool (did the episode end?), got a {type(ended).__name__}; "
            "return terminated, not the 5-tuple of env.step"
        )
    return bool(ended)


def _outcome(env: Any, adapter: Adapter, i: int, snap: Hashable, value: Any, restore: bool) -> Tuple[Hashable, bool]:
    """(next snapshot, episode ended) of ``value`` stepped from ``snap``."""
    try:
        if restore:
            adapter.restore(env, snap)
        ended = adapter.step(env, value)
        if type(ended) is not bool:
            # numpy's bool passes; anything else is refused by _stepped's rule.
            ended = _ended(ended)
        return (adapter.save(env), ended)
    except RlspError:
        raise
    except Exception as e:  # noqa: BLE001 - the simulator's or adapter's failure, reported once
        raise InvalidInputError(
            f"the simulator failed in state {i}, action {value} ({type(e).__name__}: {e}); "
            "check the adapter's save, restore and step"
        ) from e


def _diagnose(
    env: Any, adapter: Adapter, i: int, snap: Hashable, value: Any, outcomes: Sequence[Tuple[Hashable, bool]]
) -> None:
    """Raises the error of a pair whose two steps differed: a restore that
    does not restore (tried on the state and both outcomes, which a restore
    that does nothing cannot all pass), else a simulator stochastic or not
    all in its snapshot."""
    for target in [snap] + [o[0] for o in outcomes]:
        adapter.restore(env, target)
        again = adapter.save(env)
        if not _same(again, target):
            raise InvalidInputError(
                "the adapter does not restore: save() after restore(snapshot) gave another snapshot "
                f"({text(again):.60} for {text(target):.60}); restore must put back everything save records"
            )
    raise InvalidInputError(
        f"stepping state {i} with action {value} twice gave two different outcomes: the environment is "
        "stochastic, or the adapter's snapshot leaves out part of the state its step reads; for a "
        "stochastic environment pass samples_per_pair=k (or, where it publishes env.unwrapped.P, leave "
        "adapter= out to convert the table); for a deterministic one make save() hold everything step "
        "reads, or pass deterministic=True to skip this check"
    )


def _expand(
    env: Any,
    adapter: Adapter,
    states: Sequence[Tuple[int, Hashable]],
    actions: Sequence[int],
    samples: int,
    seed: int,
    check: bool = False,
) -> List[List[List[Tuple[Hashable, bool]]]]:
    """For each (MDP index, snapshot) and action, the outcome of each
    sample: (next snapshot, episode ended). Checks on the way that
    ``save`` after ``restore`` gives the snapshot back, that ``step``
    returns a bool and, with ``check``, that stepping each pair a second
    time (the simulator's random state moved on by the first steps) gives
    the same outcome."""
    out = []
    for i, snap in states:
        per_action = []
        try:
            adapter.restore(env, snap)
            again = adapter.save(env)
        except RlspError:
            raise
        except Exception as e:  # noqa: BLE001 - the simulator's or adapter's failure, reported once
            raise InvalidInputError(
                f"the simulator failed restoring state {i} ({type(e).__name__}: {e}); check the adapter's save and restore"
            ) from e
        if not _same(again, snap):
            raise InvalidInputError(
                "the adapter does not restore: save() after restore(snapshot) gave another snapshot "
                f"({text(again):.60} for {text(snap):.60}); restore must put back everything save records"
            )
        for a, value in enumerate(actions):
            if samples > 1:
                # Seeded by state and action: the same counts whatever the
                # number of workers.
                _reseed(env, (seed, i, a))
            outcomes = []
            for k in range(samples):
                outcomes.append(_outcome(env, adapter, i, snap, value, restore=bool(k or a)))
            per_action.append(outcomes)
        if check:
            # Each pair again, in the same order: the simulator's random
            # state has moved on, and so has any state the snapshot leaves
            # out (a lamp toggled once per pass is the other way round in
            # every pair).
            for a in range(len(actions)):
                second = _outcome(env, adapter, i, snap, actions[a], restore=True)
                if not _same(second, per_action[a][0]):
                    _diagnose(env, adapter, i, snap, actions[a], [per_action[a][0], second])
        out.append(per_action)
    return out


# The environment and adapter of a worker process, sent once.
_WORKER: Dict[str, Any] = {}


def _worker_init(payload: bytes) -> None:
    import cloudpickle

    _WORKER["env"], _WORKER["adapter"] = cloudpickle.loads(payload)


def _worker_expand(args: Tuple[Sequence[Tuple[int, Hashable]], Sequence[int], int, int, bool]) -> Any:
    states, actions, samples, seed, check = args
    return _expand(_WORKER["env"], _WORKER["adapter"], states, actions, samples, seed, check)


class _Progress:
    """A bar once the enumeration has run for two seconds, if asked: the
    states expanded, found and on the frontier."""

    def __init__(self, enabled: bool) -> None:
        self._enabled = enabled
        self._bar: Any = None
        self._t0 = time.monotonic()

    def update(self, done: int, found: int) -> None:
        """``done`` states expanded of the ``found`` so far (the rest are
        the frontier)."""
        if not self._enabled:
            return
        if self._bar is None:
            if time.monotonic() - self._t0 < _PROGRESS_AFTER_SECONDS:
                return
            from rlsp._progress import Bar

            self._bar = Bar()
            self._bar.start("states expanded", 0)
        self._bar.update(done)
        postfix = getattr(getattr(self._bar, "_tqdm", None), "set_postfix", None)
        if postfix is not None:
            postfix(found=found, frontier=found - done, refresh=False)
        else:
            import sys

            sys.stderr.write(f", {found} found, frontier {found - done}  ")
            sys.stderr.flush()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


class Search(NamedTuple):
    """What :func:`breadth_first` found."""

    snapshots: List[Hashable]
    counts: List[List[Dict[int, int]]]
    terminal: np.ndarray
    steps: int
    #: each snapshot's state index (its own state where it has one as well
    #: as an absorbing copy)
    numbering: Dict[Hashable, int]


def breadth_first(
    env: Any,
    adapter: Adapter,
    starts: Sequence[Hashable],
    *,
    max_states: int,
    samples_per_pair: int,
    seed: int,
    workers: int,
    progress: bool,
    check_determinism: bool = False,
    parents: Optional[Dict[int, Optional[Tuple[int, int]]]] = None,
) -> "Search":
    """Every state reachable from ``starts`` through ``adapter.step``: the
    snapshots in breadth-first order, the successor counts of each state
    and action, which states absorb, and the steps taken.

    A step that ends the episode leads to an absorbing state with the
    snapshot it reached: the state itself where no step reaches it
    without ending the episode (and it is not a start), else a copy beside
    it (the same snapshot, ``terminal``), so that the result does not depend
    on the order states are found in. With ``check_determinism`` each pair is stepped twice and a
    difference refused (see :func:`_expand`). ``parents``, if given, is
    filled with the (state, action index) each state was first reached
    from (None for a start)."""
    try:
        actions = list(adapter.actions(env))
    except RlspError:
        raise
    except Exception as e:  # noqa: BLE001
        raise InvalidInputError(f"the adapter's actions(env) failed ({type(e).__name__}: {e})") from e
    if not actions:
        raise InvalidInputError("the adapter's actions(env) is empty; the MDP needs at least one action")
    snapshots: List[Hashable] = []
    # A snapshot's state, and its absorbing state where a step that ended
    # the episode reached it: termination is a property of the step, so a
    # state also reached without it keeps its own dynamics.
    index: Dict[Hashable, int] = {}
    absorbing: Dict[Hashable, int] = {}
    terminal: List[bool] = []

    def add(key: Hashable, ended: bool) -> int:
        table = absorbing if ended else index
        try:
            i = table.get(key)
        except TypeError:
            check_hashable(key)
            raise
        if i is None:
            if len(snapshots) >= max_states:
                raise InvalidInputError(
                    f"more than max_states = {max_states} states are reachable from the start; "
                    "raise max_states (each state costs |A| simulator steps), restrict the actions, "
                    "or make the environment smaller"
                )
            i = len(snapshots)
            table[key] = i
            snapshots.append(key)
            terminal.append(ended)
        return i

    expanded = [0]
    steps = 0
    for key in starts:
        j = add(key, False)
        if parents is not None:
            parents[j] = None
    counts: List[List[Dict[int, int]]] = []
    pool = None
    bar = _Progress(progress)
    try:
        if workers > 1:
            import concurrent.futures.process
            import multiprocessing

            import cloudpickle

            payload = cloudpickle.dumps((env, adapter))
            pool = concurrent.futures.ProcessPoolExecutor(
                max_workers=workers,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_worker_init,
                initargs=(payload,),
            )
        while expanded[0] < len(snapshots):
            first, last = expanded[0], len(snapshots)
            level = [i for i in range(first, last) if not terminal[i]]
            results: Dict[int, Any] = {}
            if pool is not None and len(level) >= _PARALLEL_LEVEL:
                chunk = math.ceil(len(level) / (4 * workers))
                jobs = []
                for begin in range(0, len(level), chunk):
                    part = [(i, snapshots[i]) for i in level[begin : begin + chunk]]
                    jobs.append((part, pool.submit(_worker_expand, (part, actions, samples_per_pair, seed, check_determinism))))
                for part, job in jobs:
                    try:
                        done = job.result()
                    except concurrent.futures.process.BrokenProcessPool as e:
                        raise InvalidInputError(
                            "a worker process of the enumeration stopped; a script that asks for workers must "
                            "start them under `if __name__ == \"__main__\":` (they are spawned), and the "
                            "environment and adapter must pickle with cloudpickle"
                        ) from e
                    for (i, _), r in zip(part, done):
                        results[i] = r
            for i in range(first, last):
                expanded[0] = i + 1
                if terminal[i]:
                    counts.append([{i: 1} for _ in actions])
                    continue
                steps += len(actions) * samples_per_pair
                if i in results:
                    outcomes = results.pop(i)
                else:
                    outcomes = _expand(env, adapter, [(i, snapshots[i])], actions, samples_per_pair, seed, check_determinism)[0]
                row = []
                for a, per_action in enumerate(outcomes):
                    successors: Dict[int, int] = {}
                    for key, ended in per_action:
                        # A state found before (most successors): looked up
                        # here; a new one (or an unhashable key) through add.
                        try:
                            known = (absorbing if ended else index).get(key)
                        except TypeError:
                            known = None
                        j = add(key, ended) if known is None else known
                        successors[j] = successors.get(j, 0) + 1
                        if parents is not None and j not in parents:
                            parents[j] = (i, a)
                    row.append(successors)
                counts.append(row)
                bar.update(i + 1, len(snapshots))
            expanded[0] = last
        bar.update(len(snapshots), len(snapshots))
    finally:
        bar.close()
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    numbering = dict(absorbing)
    numbering.update(index)
    return Search(snapshots, counts, np.asarray(terminal, dtype=bool), steps, numbering)


def compressed_rows(rows: Iterable[Dict[int, float]]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(offsets, successors, probabilities)`` of rows given as dicts of
    successor to probability, one per state and action in order, each
    row's successors increasing (what ``_mdp_from_rows`` takes)."""
    offsets = [0]
    cols: List[int] = []
    probs: List[float] = []
    for row in rows:
        for j in sorted(row):
            cols.append(j)
            probs.append(row[j])
        offsets.append(len(cols))
    return np.asarray(offsets, dtype=np.int64), np.asarray(cols, dtype=np.int64), np.asarray(probs)


def counts_to_rows(counts: List[List[Dict[int, int]]]) -> Tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Compressed rows of the empirical dynamics and the largest standard
    error sqrt(p (1 - p) / n) of an estimated probability."""
    offsets = [0]
    cols: List[int] = []
    probs: List[float] = []
    worst = 0.0
    for per_state in counts:
        for c in per_state:
            if len(c) == 1:
                # One successor (every pair of a deterministic simulator):
                # probability 1, standard error 0.
                cols.extend(c)
                probs.append(1.0)
                offsets.append(len(cols))
                continue
            n = sum(c.values())
            for j in sorted(c):
                p = c[j] / n
                worst = max(worst, math.sqrt(p * (1.0 - p) / n))
                cols.append(j)
                probs.append(p)
            offsets.append(len(cols))
    return np.asarray(offsets, dtype=np.int64), np.asarray(cols, dtype=np.int64), np.asarray(probs), worst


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
