"""States enumerated from a simulator: breadth-first through its own step,
every adapter checked on the way, the dynamics counted where it is
stochastic (the map back from the simulator to the MDP's states is
:mod:`rlsp.simulators.enumeration`)."""

from __future__ import annotations

import math
import time
from typing import Any, Dict, Hashable, Iterable, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError, RlspError
from rlsp.simulators._checks import _ended, _same, _stepped, check_hashable  # noqa: F401
from rlsp.simulators._protocol import Adapter
from rlsp.simulators._snapshot import text
# The map lives in its own module; its names stay importable from here
# (MDPs pickled before the split name rlsp.simulators._enumerate.Enumeration).
from rlsp.simulators.enumeration import Enumeration, UnknownStateError, env_class  # noqa: F401
# What each state shows lives in its own module; its names stay importable
# from here.
from rlsp.simulators._readout import _observed_step, feature_matrix, observations  # noqa: F401

#: Draw a progress bar when asked and the enumeration has run this long.
_PROGRESS_AFTER_SECONDS = 2.0
#: Below this many states per level, workers cost more than they save.
_PARALLEL_LEVEL = 64


def _reseed(env: Any, seed: Sequence[int]) -> None:
    env.unwrapped.np_random = np.random.default_rng(list(seed))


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
        raise _failed(i, value, e) from e


def _failed(i: int, value: Any, e: Exception) -> InvalidInputError:
    """The error of a simulator or adapter that failed stepping a pair."""
    return InvalidInputError(
        f"the simulator failed in state {i}, action {value} ({type(e).__name__}: {e}); "
        "check the adapter's save, restore and step"
    )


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
        if samples == 1:
            # One step per pair: _outcome inline (a call and a frame per
            # transition cost a tenth of a small simulator's step).
            restore, step, save = adapter.restore, adapter.step, adapter.save
            for a, value in enumerate(actions):
                try:
                    if a:
                        restore(env, snap)
                    ended = step(env, value)
                    if type(ended) is not bool:
                        ended = _ended(ended)
                    per_action.append([(save(env), ended)])
                except RlspError:
                    raise
                except Exception as e:  # noqa: BLE001 - the simulator's or adapter's failure, reported once
                    raise _failed(i, value, e) from e
        else:
            for a, value in enumerate(actions):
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
                    if len(per_action) == 1 and parents is None:
                        # One sample (the common case), its lookup inline.
                        key, ended = per_action[0]
                        try:
                            known = (absorbing if ended else index).get(key)
                        except TypeError:
                            known = None
                        row.append({add(key, ended) if known is None else known: 1})
                        continue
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
    rows = [c for per_state in counts for c in per_state]
    if set(map(len, rows)) == {1}:
        # One successor per pair (a deterministic simulator): probability
        # 1, standard error 0.
        single = [j for c in rows for j in c]
        return (np.arange(len(rows) + 1, dtype=np.int64), np.asarray(single, dtype=np.int64),
                np.ones(len(rows)), 0.0)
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
