"""The adapter protocol: what rlsp needs of a simulator to enumerate it."""

from __future__ import annotations

from typing import Any, Hashable, Protocol, Sequence, runtime_checkable


@runtime_checkable
class Adapter(Protocol):
    """How rlsp saves, restores and steps one kind of environment.

    A state is whatever :meth:`save` returns: it must be hashable (two
    simulator states that behave the same must give equal snapshots) and
    :meth:`restore` must put the environment back into exactly that state.
    The built-in adapters are :class:`rlsp.simulators.ToyTextAdapter`
    (``env.unwrapped.s``) and :class:`rlsp.simulators.MiniGridAdapter`.

    An adapter must pickle together with its environment when
    ``workers > 1`` (the pair is sent to each worker process once). It may
    also have ``prepare(env)``, called after each reset, before any state
    is saved (the MiniGrid adapter registers the room's objects there).
    """

    def save(self, env: Any) -> Hashable:
        """The environment's current state, as a hashable snapshot."""
        ...

    def restore(self, env: Any, snapshot: Hashable) -> None:
        """Puts the environment into the state ``snapshot`` describes."""
        ...

    def actions(self, env: Any) -> Sequence[int]:
        """The actions the MDP has, as the environment's action values; the
        MDP's action ``a`` is ``actions(env)[a]``."""
        ...

    def step(self, env: Any, action: int) -> bool:
        """Takes ``action`` from the current state; True if the episode
        ended there (the state is then absorbing)."""
        ...

