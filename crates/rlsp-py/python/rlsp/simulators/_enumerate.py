"""States enumerated from a simulator: breadth-first through its own step,
the dynamics counted where it is stochastic, and the map back from the
simulator to the MDP's states (:class:`Enumeration`)."""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Dict, Hashable, Iterable, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError, RlspError
from rlsp.simulators._protocol import Adapter

#: Draw a progress bar when asked and the enumeration has run this long.
_PROGRESS_AFTER_SECONDS = 2.0
#: Below this many states per level, workers cost more than they save.
_PARALLEL_LEVEL = 64


class Enumeration:
    """How an MDP was made from a simulator (``TabularMdp.simulator``):
    the snapshot of each state, and how its dynamics were found.

    Attributes:
        source: "published table" (``env.unwrapped.P``, exact) or
            "enumerated" (breadth-first through ``step``).
        adapter: the :class:`rlsp.simulators.Adapter` that saves and
            restores states (None for a published table, whose states are
            the integers ``env.unwrapped.s``).
        samples_per_pair: steps taken from each state and action (1: the
            simulator was taken as deterministic; None: exact).
        n_samples: steps taken in all.
        max_standard_error: the largest standard error sqrt(p (1 - p) / n)
            of an estimated transition probability (0 where every sample of
            a pair agreed; None when exact or not sampled).
        terminal: ``[S]`` bool, the states where an episode ended (they
            absorb).
        action_values: the environment's action of each MDP action.
    """

    def __init__(
        self,
        source: str,
        adapter: Optional[Adapter],
        snapshots: List[Hashable],
        samples_per_pair: Optional[int],
        n_samples: int,
        max_standard_error: Optional[float],
        terminal: np.ndarray,
        action_values: List[int],
        index: Optional[Dict[Hashable, int]] = None,
    ) -> None:
        self.source = source
        self.adapter = adapter
        self.snapshots = snapshots
        self.samples_per_pair = samples_per_pair
        self.n_samples = n_samples
        self.max_standard_error = max_standard_error
        self.terminal = terminal
        self.action_values = action_values
        self._index = index if index is not None else {k: i for i, k in enumerate(snapshots)}

    @property
    def n_states(self) -> int:
        return len(self.snapshots)

    def save(self, env: Any) -> Hashable:
        if self.adapter is None:
            s = getattr(env.unwrapped, "s", None)
            if s is None:
                raise InvalidInputError("the environment has no state yet; call env.reset() first")
            return int(s)
        try:
            return self.adapter.save(env)
        except RlspError:
            raise
        except Exception as e:  # noqa: BLE001 - the simulator's failure, reported once
            raise InvalidInputError(f"could not save the environment's state ({type(e).__name__}: {e})") from e

    def state_index(self, env: Any) -> int:
        """The MDP's index of the environment's current state."""
        key = self.save(env)
        i = self._index.get(key)
        if i is None:
            raise InvalidInputError(
                f"the environment's state is not among the {self.n_states} states of the MDP "
                "(enumerated from its reset states); reset it, or enumerate with a larger max_states"
            )
        return i

    def restore(self, env: Any, i: int) -> None:
        """Puts the environment into the MDP's state ``i``."""
        if not isinstance(i, (int, np.integer)) or not 0 <= int(i) < self.n_states:
            raise InvalidInputError(f"state {i!r} is not one of the MDP's states 0..{self.n_states - 1}")
        if self.adapter is None:
            env.unwrapped.s = int(i)
        else:
            self.adapter.restore(env, self.snapshots[int(i)])

    def __getstate__(self) -> Dict[str, Any]:
        state = self.__dict__.copy()
        del state["_index"]
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._index = {k: i for i, k in enumerate(self.snapshots)}

    def __repr__(self) -> str:
        how = "exact" if self.samples_per_pair is None else f"{self.samples_per_pair} samples per pair"
        return f"Enumeration({self.source}, {self.n_states} states, {how})"


def _reseed(env: Any, seed: Sequence[int]) -> None:
    env.unwrapped.np_random = np.random.default_rng(list(seed))


def _expand(
    env: Any, adapter: Adapter, states: Sequence[Tuple[int, Hashable]], actions: Sequence[int], samples: int, seed: int
) -> List[List[List[Tuple[Hashable, bool]]]]:
    """For each (MDP index, snapshot) and action, the outcome of each
    sample: (next snapshot, episode ended)."""
    out = []
    for i, snap in states:
        per_action = []
        for a, value in enumerate(actions):
            if samples > 1:
                # Seeded by state and action: the same counts whatever the
                # number of workers.
                _reseed(env, (seed, i, a))
            outcomes = []
            for _ in range(samples):
                try:
                    adapter.restore(env, snap)
                    ended = adapter.step(env, value)
                    outcomes.append((adapter.save(env), ended))
                except RlspError:
                    raise
                except Exception as e:  # noqa: BLE001 - the simulator's or adapter's failure, reported once
                    raise InvalidInputError(
                        f"the simulator failed in state {i}, action {value} ({type(e).__name__}: {e}); "
                        "check the adapter's save, restore and step"
                    ) from e
            per_action.append(outcomes)
        out.append(per_action)
    return out


# The environment and adapter of a worker process, sent once.
_WORKER: Dict[str, Any] = {}


def _worker_init(payload: bytes) -> None:
    import cloudpickle

    _WORKER["env"], _WORKER["adapter"] = cloudpickle.loads(payload)


def _worker_expand(args: Tuple[Sequence[Tuple[int, Hashable]], Sequence[int], int, int]) -> Any:
    states, actions, samples, seed = args
    return _expand(_WORKER["env"], _WORKER["adapter"], states, actions, samples, seed)


class _Progress:
    """A bar once the enumeration has run for two seconds, if asked."""

    def __init__(self, enabled: bool) -> None:
        self._enabled = enabled
        self._bar: Any = None
        self._t0 = time.monotonic()

    def update(self, done: int) -> None:
        if not self._enabled:
            return
        if self._bar is None:
            if time.monotonic() - self._t0 < _PROGRESS_AFTER_SECONDS:
                return
            from rlsp._progress import Bar

            self._bar = Bar()
            self._bar.start("states expanded", 0)
        self._bar.update(done)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


class Search(NamedTuple):
    """What :func:`breadth_first` found."""

    snapshots: List[Hashable]
    counts: List[List[Dict[int, int]]]
    terminal: np.ndarray
    steps: int
    #: each snapshot's state index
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
) -> "Search":
    """Every state reachable from ``starts`` through ``adapter.step``: the
    snapshots in breadth-first order, the successor counts of each state
    and action, which states ended an episode (they absorb), and the steps
    taken."""
    try:
        actions = list(adapter.actions(env))
    except RlspError:
        raise
    except Exception as e:  # noqa: BLE001
        raise InvalidInputError(f"the adapter's actions(env) failed ({type(e).__name__}: {e})") from e
    snapshots: List[Hashable] = []
    index: Dict[Hashable, int] = {}
    terminal: List[bool] = []

    def add(key: Hashable, ended: bool) -> int:
        i = index.get(key)
        if i is None:
            if len(snapshots) >= max_states:
                raise InvalidInputError(
                    f"more than max_states = {max_states} states are reachable from the start; "
                    "raise max_states (each state costs |A| simulator steps), restrict the actions, "
                    "or make the environment smaller"
                )
            i = len(snapshots)
            index[key] = i
            snapshots.append(key)
            terminal.append(ended)
        elif ended:
            if i < expanded[0] and not terminal[i]:
                # Found expanded before a step ended the episode in it:
                # made absorbing once the search is done.
                late.add(i)
            terminal[i] = True
        return i

    expanded = [0]
    late: set = set()
    steps = 0
    for key in starts:
        add(key, False)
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
                    jobs.append((part, pool.submit(_worker_expand, (part, actions, samples_per_pair, seed))))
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
                    outcomes = _expand(env, adapter, [(i, snapshots[i])], actions, samples_per_pair, seed)[0]
                row = []
                for per_action in outcomes:
                    successors: Dict[int, int] = {}
                    for key, ended in per_action:
                        j = add(key, ended)
                        successors[j] = successors.get(j, 0) + 1
                    row.append(successors)
                counts.append(row)
                bar.update(i + 1)
            expanded[0] = last
    finally:
        bar.close()
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    # A state where a step ended the episode absorbs, whichever was found
    # first (states reached only through its old rows stay, unreachable).
    for i in late:
        counts[i] = [{i: samples_per_pair} for _ in actions]
    return Search(snapshots, counts, np.asarray(terminal, dtype=bool), steps, index)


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
    rows = []
    worst = 0.0
    for per_state in counts:
        for c in per_state:
            n = sum(c.values())
            row = {j: k / n for j, k in c.items()}
            worst = max([worst] + [math.sqrt(p * (1.0 - p) / n) for p in row.values()])
            rows.append(row)
    return (*compressed_rows(rows), worst)


def feature_matrix(
    env: Any, restore: Callable[[int], None], n_states: int, features: Callable[[Any], Any]
) -> np.ndarray:
    """The features callable on the environment in each state, ``[S, F]``,
    after checking each returns the same number of finite values."""
    rows: List[np.ndarray] = []
    width = None
    for i in range(n_states):
        restore(i)
        try:
            phi = np.asarray(features(env), dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise InvalidInputError(f"features(env) in state {i} did not return numbers: {e}") from e
        except RlspError:
            raise
        except Exception as e:  # noqa: BLE001 - the user's callable failed
            raise InvalidInputError(f"features(env) failed in state {i} ({type(e).__name__}: {e})") from e
        if phi.ndim != 1:
            raise InvalidInputError(f"features(env) must return a vector [F]; in state {i} it returned shape {phi.shape}")
        if width is None:
            width = phi.shape[0]
            if width == 0:
                raise InvalidInputError("features(env) returned an empty vector; give at least one feature")
        elif phi.shape[0] != width:
            raise InvalidInputError(
                f"features(env) returned {phi.shape[0]} values in state {i} but {width} in state 0; every state needs the same features"
            )
        if not np.all(np.isfinite(phi)):
            bad = phi[~np.isfinite(phi)][0]
            raise InvalidInputError(f"features(env) returned {bad} in state {i}; every feature must be finite")
        rows.append(phi)
    return np.vstack(rows)
