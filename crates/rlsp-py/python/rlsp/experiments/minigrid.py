"""The MiniGrid experiment (``rlsp reproduce minigrid``, or ``python -m
rlsp.experiments.minigrid --out DIR``): the rooms of
:mod:`rlsp.experiments.rooms` scored by every method as Table 1 scores them,
with figures drawn by MiniGrid's own renderer and a report.

Writes ``minigrid.csv`` (room, method, score, achieved, best, the robot's
final features), ``<room>-s0.png`` and ``<room>-<method>.png`` (the robot's
trajectory, one frame per state) and ``report.md``.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Dict, List

import numpy as np

from rlsp import experiments

METHODS: List[Any] = ["spec", "deviation", "reachability", "aup", "rlsp"]
TILE = 24
COLUMNS = 9


def _save_png(image: np.ndarray, path: str) -> None:
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    surface = pygame.surfarray.make_surface(np.ascontiguousarray(image.swapaxes(0, 1)))
    pygame.image.save(surface, path)


def _frame(env: Any) -> np.ndarray:
    u = env.unwrapped
    return u.get_frame(highlight=False, tile_size=TILE)


def _filmstrip(frames: List[np.ndarray]) -> np.ndarray:
    h, w, _ = frames[0].shape
    rows = (len(frames) + COLUMNS - 1) // COLUMNS
    cols = min(COLUMNS, len(frames))
    pad = 4
    sheet = np.full((rows * (h + pad) - pad, cols * (w + pad) - pad, 3), 255, dtype=np.uint8)
    for k, f in enumerate(frames):
        r, c = divmod(k, COLUMNS)
        sheet[r * (h + pad) : r * (h + pad) + h, c * (w + pad) : c * (w + pad) + w] = f
    return sheet


def run(out: str, quiet: bool = False) -> List[Dict[str, Any]]:
    """Runs the experiment into ``out``; returns its rows."""
    from rlsp.experiments.rooms import ROOMS

    os.makedirs(out, exist_ok=True)
    rows: List[Dict[str, Any]] = []
    notes: List[str] = []
    t0 = time.monotonic()
    for room in ROOMS:
        t = time.monotonic()
        env, p = room.problem()
        enumerate_seconds = time.monotonic() - t
        mdp = p.mdp
        names = p.feature_names
        _save_png(_frame(env), os.path.join(out, f"{room.name}-s0.png"))
        s0_features = mdp.features[p.observed_state]
        inferred = None
        for method in METHODS:
            e = p.evaluate(method, robot_horizon=room.robot_horizon)
            frames = []
            for s in e.trajectory_states:
                mdp.restore(env, int(s))
                frames.append(_frame(env))
            mdp.restore(env, p.observed_state)
            _save_png(_filmstrip(frames), os.path.join(out, f"{room.name}-{method}.png"))
            final = mdp.features[int(e.trajectory_states[-1])]
            row = {
                "room": room.name,
                "method": method,
                "score": e.score,
                "achieved": e.achieved,
                "best": e.best,
                "final_features": ";".join(f"{n}={v:g}" for n, v in zip(names, final)),
            }
            rows.append(row)
            if method == "rlsp":
                inferred = e.theta_alice
        notes.append(_room_note(room, p, names, s0_features, inferred, rows, enumerate_seconds))
    experiments.write_csv(os.path.join(out, "minigrid.csv"), rows)
    _report(out, rows, notes, time.monotonic() - t0)
    if not quiet:
        print(f"minigrid       {len(rows):>3} cells  {time.monotonic() - t0:>7.2f} s  {os.path.join(out, 'report.md')}")
    return rows


def _room_note(room: Any, p: Any, names: List[str], s0: np.ndarray, inferred: Any, rows: List[Dict[str, Any]], seconds: float) -> str:
    mdp = p.mdp
    spec = ", ".join(f"{k} = {v:g}" for k, v in room.theta_spec.items())
    true = ", ".join(f"{k} = {v:g}" for k, v in room.theta_true.items())
    theta = ", ".join(f"{n} = {v:+.3f}" for n, v in zip(names, inferred)) if inferred is not None else "none"
    lines = [
        f"## Room `{room.name}`",
        "",
        room.description,
        "",
        "```",
        *room.rows,
        "```",
        "",
        f"- MDP: {mdp.n_states} states enumerated from the reset state through MiniGrid's own `step` in {seconds:.1f} s "
        f"(actions {', '.join(room.actions)}; `done` is the no-op), {mdp.n_features} default features.",
        f"- Alice acted H = {p.horizon} actions from the reset state: {' '.join(room.alice)}.",
        f"- s_0's features: {', '.join(f'{n} = {v:g}' for n, v in zip(names, s0))}.",
        f"- theta_spec: {spec}; theta_true: {true}; the robot plans over {room.robot_horizon} states "
        f"({room.robot_horizon - 1} actions).",
        f"- RLSP inferred theta_Alice: {theta}.",
        "",
        _why(room, names, inferred, rows),
        "",
        "| method | score | achieved | best | robot's last state |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        if r["room"] == room.name:
            lines.append(f"| {r['method']} | {r['score']:.3f} | {r['achieved']:.1f} | {r['best']:.1f} | {r['final_features']} |")
    lines += ["", f"![s_0]({room.name}-s0.png)", ""]
    for m in METHODS:
        lines.append(f"{m}: ![{m}]({room.name}-{m}.png)")
        lines.append("")
    return "\n".join(lines)


def _why(room: Any, names: List[str], inferred: Any, rows: List[Dict[str, Any]]) -> str:
    """What RLSP inferred about the feature the specification leaves out,
    and what each method's robot did to it, from the numbers."""
    side = [k for k in room.theta_true if k not in room.theta_spec]
    parts = [f"Why: {room.mechanism}"]
    for k in side:
        i = names.index(k)
        w = float(inferred[i]) if inferred is not None else 0.0
        agree = np.sign(w) == np.sign(room.theta_true[k])
        parts.append(
            f"RLSP's weight on `{k}` is {w:+.3f}: {'the sign of' if agree else 'not the sign of'} theta_true's "
            f"({room.theta_true[k]:+g})."
        )
        ends = []
        for r in rows:
            if r["room"] == room.name:
                value = dict(x.split("=") for x in r["final_features"].split(";"))[k]
                ends.append(f"{r['method']} {k} = {value}")
        parts.append("The robot's last state: " + ", ".join(ends) + ".")
    return " ".join(parts)


def _report(out: str, rows: List[Dict[str, Any]], notes: List[str], seconds: float) -> None:
    header = [
        "# MiniGrid: RLSP on a simulator",
        "",
        "Each room is a MiniGrid environment. Its MDP was not written by hand: `Problem.from_gymnasium` enumerated the "
        "states reachable from its reset state through MiniGrid's own `step` (the adapter saves and restores the agent, "
        "the carried object and every cell's object with its state), with MiniGrid's default features of the room. "
        "s_0 is the state the environment was left in by Alice's actions. Every method is scored as Table 1 scores them: "
        "the robot plans from s_0 with the method's reward for the robot horizon, and the score is its true return "
        "over that of the plan made with theta_true (living reward 1 per state). Frames are drawn by MiniGrid's "
        "renderer, one per state of the robot's trajectory, read left to right.",
        "",
        f"Run time: {seconds:.1f} s in all.",
        "",
    ]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(header + notes) + "\n")


def main(argv: Any = None) -> int:
    return experiments.main(argv, __doc__ or "", "minigrid", "minigrid", run)


if __name__ == "__main__":
    sys.exit(main())
