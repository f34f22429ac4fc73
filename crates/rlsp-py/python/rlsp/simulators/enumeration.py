"""The map between a simulator and the MDP made from it
(:class:`Enumeration`, ``TabularMdp.simulator``): each state's snapshot,
how the dynamics were found, and the lookups both ways."""

from __future__ import annotations

from typing import Any, Dict, Hashable, List, Optional, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError, RlspError
from rlsp.simulators._checks import check_hashable
from rlsp.simulators._protocol import Adapter
from rlsp.simulators._snapshot import text


class UnknownStateError(InvalidInputError):
    """The environment is in a state the MDP does not hold (``state``: the
    adapter's snapshot of it)."""

    def __init__(self, message: str, state: Any = None) -> None:
        super().__init__(message)
        self.state = state


def env_class(env: Any) -> str:
    """The class of ``env.unwrapped``, as ``module.QualifiedName``."""
    t = type(env.unwrapped)
    return f"{t.__module__}.{t.__qualname__}"


def _numbering(snapshots: Sequence[Hashable], terminal: Any) -> Tuple[Dict[Hashable, int], Dict[Hashable, int]]:
    """(each snapshot's state: its own where it also has an absorbing copy,
    else the first; each snapshot's absorbing state)."""
    own: Dict[Hashable, int] = {}
    absorbing: Dict[Hashable, int] = {}
    for i, k in enumerate(snapshots):
        if terminal[i]:
            absorbing.setdefault(k, i)
            own.setdefault(k, i)
        elif k not in own or terminal[own[k]]:
            own[k] = i
    return own, absorbing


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
        terminal: ``[S]`` bool, the absorbing states: those a step that
            ended the episode entered (a copy beside a state also entered
            without ending it, which keeps its own dynamics).
        action_values: the environment's action of each MDP action.
        env_class: the class of the environment it was made from
            (``module.QualifiedName``), which every environment mapped to
            the MDP must be.
        reset_seeds: the seeds of the reset states it was enumerated from
            (None for a published table).
        action_names: each MDP action's name where the adapter names them
            (MiniGrid's "left", "right", ...), else None.
        reset_states: the states the resets it was made from left the
            environment in (a published table's: those its initial
            distribution gives weight), increasing; None if pickled before
            they were recorded.
        initial_distribution: a published table's initial distribution
            ``[S]`` (0 on the absorbing copies), else None.
    """

    def __init__(
        self,
        source: str,
        adapter: Optional[Adapter],
        snapshots: Sequence[Hashable],
        samples_per_pair: Optional[int],
        n_samples: int,
        max_standard_error: Optional[float],
        terminal: np.ndarray,
        action_values: List[int],
        env_class: Optional[str] = None,
        reset_seeds: Optional[List[int]] = None,
        action_names: Optional[List[str]] = None,
        reset_states: Optional[List[int]] = None,
        initial_distribution: Optional[List[float]] = None,
    ) -> None:
        self.reset_states = reset_states
        self.initial_distribution = initial_distribution
        self.env_class = env_class
        self.reset_seeds = reset_seeds
        self.action_names = action_names
        self.source = source
        self.adapter = adapter
        self.snapshots: List[Hashable] = list(snapshots)
        self.samples_per_pair = samples_per_pair
        self.n_samples = n_samples
        self.max_standard_error = max_standard_error
        self.terminal = terminal
        self.action_values = action_values
        self._index, self._absorbing = _numbering(snapshots, terminal)

    @property
    def n_states(self) -> int:
        return len(self.snapshots)

    def check_env(self, env: Any) -> None:
        """Refuses an environment of another class than the MDP's."""
        try:
            t = type(env.unwrapped)
        except AttributeError:
            raise InvalidInputError(f"env must be a Gymnasium environment, got {type(env).__name__}") from None
        checked = self.__dict__.get("_checked")
        if checked is None:
            checked = self.__dict__["_checked"] = set()
        elif t in checked:
            return  # once per class: state_index runs on every step of a RewardWrapper
        want = getattr(self, "env_class", None)
        if want is not None and env_class(env) != want:
            raise InvalidInputError(
                f"the MDP was made from a {want.rsplit('.', 1)[-1]}, not a {type(env.unwrapped).__name__} "
                f"({env_class(env)}); map an environment of the MDP's own kind"
            )
        checked.add(t)

    def save(self, env: Any) -> Hashable:
        self.check_env(env)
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

    def state_index(self, env: Any, terminated: bool = False) -> int:
        """The MDP's index of the environment's current state; with
        ``terminated`` (the step into it ended the episode), the absorbing
        state of it where the MDP has one beside its own."""
        key = self.save(env)
        try:
            i = self._absorbing.get(key) if terminated else None
            if i is None:
                i = self._index.get(key)
        except TypeError:
            check_hashable(key)
            raise
        if i is None:
            seeds = getattr(self, "reset_seeds", None)
            raise UnknownStateError(
                f"the environment's state ({self.describe(key)}) is not among the {self.n_states} states of the MDP, "
                f"every state reachable from the reset states of reset_seeds={seeds}; if it came from a reset with "
                "another seed, build the MDP with that seed in reset_seeds, else reset the environment with one of them",
                key,
            )
        return i

    def describe(self, snapshot: Hashable) -> str:
        """A snapshot in words, short enough for a message."""
        describe = getattr(self.adapter, "describe", None)
        words = describe(snapshot) if describe is not None else text(snapshot)
        return words if len(words) <= 160 else words[:157] + "..."

    def restore(self, env: Any, i: int) -> None:
        """Puts the environment into the MDP's state ``i``."""
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= int(i) < self.n_states:
            raise InvalidInputError(f"state {i!r} is not one of the MDP's states 0..{self.n_states - 1}")
        self.check_env(env)
        if self.adapter is None:
            env.unwrapped.s = int(i)
        else:
            self.adapter.restore(env, self.snapshots[int(i)])

    def __getstate__(self) -> Dict[str, Any]:
        state = self.__dict__.copy()
        del state["_index"]
        del state["_absorbing"]
        state.pop("_checked", None)
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        state.pop("_absorbing", None)
        # Pickled before these were recorded.
        for name in ("env_class", "reset_seeds", "action_names", "reset_states", "initial_distribution"):
            state.setdefault(name, None)
        self.__dict__.update(state)
        self._index, self._absorbing = _numbering(self.snapshots, self.terminal)

    def __repr__(self) -> str:
        how = "exact" if self.samples_per_pair is None else f"{self.samples_per_pair} samples per pair"
        return f"Enumeration({self.source}, {self.n_states} states, {how})"
