"""Gymnasium's toy-text environments (FrozenLake, CliffWalking, Taxi):
their published table ``env.unwrapped.P`` converted exactly, and an adapter
that steps them like any other simulator (their state is the integer
``env.unwrapped.s``)."""

from __future__ import annotations

from typing import Any, Dict, Hashable, List, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError
from rlsp.simulators._enumerate import compressed_rows


def published_table(env: Any) -> Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]] | None:
    """``env.unwrapped.P`` when the environment publishes one (s -> a -> [(p,
    s', r, terminated)]), else None."""
    table = getattr(env.unwrapped, "P", None)
    if isinstance(table, dict) and table and all(isinstance(k, (int, np.integer)) for k in table):
        return table
    return None


def table_rows(
    table: Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]], n_actions: int
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The table as compressed rows ``(offsets [S*A + 1], successors,
    probabilities)``, row ``s*A + a``, successors increasing, the
    probabilities of a successor listed twice summed (FrozenLake's slippery
    rows list one successor up to three times)."""
    n_states = len(table)
    if sorted(table) != list(range(n_states)):
        raise InvalidInputError(
            f"env.unwrapped.P must have the states 0..{n_states - 1} as keys; got {sorted(table)[:5]}..."
        )
    rows = []
    for s in range(n_states):
        for a in range(n_actions):
            outcomes = table[s].get(a)
            if not outcomes:
                raise InvalidInputError(f"env.unwrapped.P[{s}][{a}] is missing or empty; every action needs its outcomes")
            row: Dict[int, float] = {}
            for entry in outcomes:
                p, nxt = float(entry[0]), int(entry[1])
                if not 0 <= nxt < n_states:
                    raise InvalidInputError(f"env.unwrapped.P[{s}][{a}] goes to {nxt}, not a state (0..{n_states - 1})")
                row[nxt] = row.get(nxt, 0.0) + p
            rows.append(row)
    return compressed_rows(rows)


class ToyTextAdapter:
    """Steps a toy-text environment from any of its states: the state is
    ``env.unwrapped.s``; the episode ends where ``step`` says terminated."""

    def __init__(self, actions: Sequence[int] | None = None) -> None:
        self._actions = None if actions is None else [int(a) for a in actions]

    def save(self, env: Any) -> Hashable:
        return int(env.unwrapped.s)

    def restore(self, env: Any, snapshot: Hashable) -> None:
        env.unwrapped.s = snapshot

    def actions(self, env: Any) -> Sequence[int]:
        if self._actions is not None:
            return self._actions
        return list(range(int(env.unwrapped.action_space.n)))

    def step(self, env: Any, action: int) -> bool:
        _, _, terminated, _, _ = env.unwrapped.step(action)
        return bool(terminated)
