"""Gymnasium's toy-text environments (FrozenLake, CliffWalking, Taxi):
their published table ``env.unwrapped.P`` converted exactly, and an adapter
that steps them like any other simulator (their state is the integer
``env.unwrapped.s``)."""

from __future__ import annotations

from typing import Any, Dict, Hashable, List, Sequence, Tuple

import numpy as np

from rlsp.errors import InvalidInputError


def published_table(env: Any) -> Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]] | None:
    """``env.unwrapped.P`` when the environment publishes one (s -> a -> [(p,
    s', r, terminated)]), else None."""
    table = getattr(env.unwrapped, "P", None)
    if isinstance(table, dict) and table and all(isinstance(k, (int, np.integer)) for k in table):
        return table
    return None


def table_dynamics(
    table: Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]], n_actions: int, starts: Sequence[int]
) -> Tuple[List[Dict[int, float]], List[int], List[bool]]:
    """The table's MDP with termination a property of the step, as
    enumeration through ``step`` makes it: ``(rows, snapshots, terminal)``,
    one row (successor -> probability) per state and action, row
    ``s*A + a``.

    A "done" outcome leads to an absorbing state with its successor's
    features: the successor itself where, from the states reachable from
    ``starts``, no step reaches it without ending the episode (and it is
    not a start): its own rows become self-loops, whatever the table lets
    it do (CliffWalking's goal, Taxi after a drop-off); else a copy
    appended after the table's states (snapshot: the table state it
    copies). States 0..n-1 stay the table's (``env.unwrapped.s``)."""
    from collections import deque

    n_states = len(table)
    if sorted(table) != list(range(n_states)):
        raise InvalidInputError(
            f"env.unwrapped.P must have the states 0..{n_states - 1} as keys; got {sorted(table)[:5]}..."
        )
    # outcomes[s][a]: (successor, done) -> probability, duplicates summed
    outcomes: List[List[Dict[Tuple[int, bool], float]]] = []
    for s in range(n_states):
        per_action = []
        for a in range(n_actions):
            entries = table[s].get(a)
            if not entries:
                raise InvalidInputError(f"env.unwrapped.P[{s}][{a}] is missing or empty; every action needs its outcomes")
            merged: Dict[Tuple[int, bool], float] = {}
            for entry in entries:
                p, nxt, done = float(entry[0]), int(entry[1]), bool(entry[3])
                if not 0 <= nxt < n_states:
                    raise InvalidInputError(f"env.unwrapped.P[{s}][{a}] goes to {nxt}, not a state (0..{n_states - 1})")
                merged[(nxt, done)] = merged.get((nxt, done), 0.0) + p
            per_action.append(merged)
        outcomes.append(per_action)
    plain = set(int(s) for s in starts)
    ended: set = set()
    queue = deque(sorted(plain))
    while queue:
        s = queue.popleft()
        for merged in outcomes[s]:
            for (nxt, done), p in merged.items():
                if p <= 0.0:
                    continue
                if done:
                    ended.add(nxt)
                elif nxt not in plain:
                    plain.add(nxt)
                    queue.append(nxt)
    copies = sorted(ended & plain)
    copy_of = {s: n_states + k for k, s in enumerate(copies)}
    absorbs = ended - plain
    rows: List[Dict[int, float]] = []
    for s in range(n_states):
        for merged in outcomes[s]:
            if s in absorbs:
                rows.append({s: 1.0})
                continue
            row: Dict[int, float] = {}
            for (nxt, done), p in merged.items():
                target = copy_of.get(nxt, nxt) if done else nxt
                row[target] = row.get(target, 0.0) + p
            rows.append(row)
    for s in copies:
        for _ in range(n_actions):
            rows.append({copy_of[s]: 1.0})
    snapshots = list(range(n_states)) + copies
    terminal = [s in absorbs for s in range(n_states)] + [True] * len(copies)
    return rows, snapshots, terminal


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
