"""What enumerating a simulator costs, side by side with the simulator's own
step in one run, and how empirical dynamics converge.

    target/py-venv/bin/python crates/rlsp-py/bench_simulators.py

Prints two Markdown tables (recorded in BENCHMARKS.md):

- per environment, the time of one ``env.step`` in a plain loop (random
  actions, reset when an episode ends; median of 5 runs) against the time
  per enumerated transition of ``TabularMdp.from_gymnasium`` (every restore,
  step and save included; median of 3 runs), and their ratio;
- on slippery FrozenLake (4 x 4; features: row and column; Alice from the
  start cell, H = 8, s_0 the cell west of the goal), the largest error of
  theta inferred from empirical dynamics against theta from the exact
  table, by samples per state and action.
"""

import gymnasium as gym
import numpy as np

import rlsp
from bench import median_time  # crates/rlsp-py/bench.py, beside this script
from rlsp.simulators.minigrid import ACTION_NAMES
from rlsp.experiments.rooms import BOX, DOOR
from rlsp.simulators.minigrid import map_room


def step_loop(make_env, actions, steps):
    env = make_env()
    rng = np.random.default_rng(0)
    chosen = rng.choice(actions, size=steps)

    def run():
        env.reset(seed=0)
        u = env.unwrapped
        clock = hasattr(u, "step_count")
        for a in chosen:
            if clock:
                u.step_count = 0
            _, _, terminated, _, _ = u.step(int(a))
            if terminated:
                env.reset(seed=0)

    return median_time(run, 5) / steps


def enumeration(make_env, **options):
    mdp = None

    def run():
        nonlocal mdp
        mdp = rlsp.TabularMdp.from_gymnasium(make_env(), **options)

    seconds = median_time(run, 3)
    transitions = mdp.simulator.n_samples
    return seconds / transitions, mdp.n_states, transitions


def toy_features(env):
    """FrozenLake's row and column, scaled to [0, 1]."""
    row, col = divmod(int(env.unwrapped.s), 4)
    return [row / 3.0, col / 3.0]


def frozen(**kwargs):
    env = gym.make("FrozenLake-v1", is_slippery=True, **kwargs)
    env.reset(seed=0)
    return env


def main():
    open_room = [
        "######",
        "#>BK.#",
        "#..dG#",
        "######",
    ]
    cases = [
        ("MiniGrid box corridor (rooms.BOX)", BOX.env, {"actions": BOX.actions}, [ACTION_NAMES.index(a) for a in BOX.actions]),
        ("MiniGrid door rooms (rooms.DOOR)", DOOR.env, {"actions": DOOR.actions}, [ACTION_NAMES.index(a) for a in DOOR.actions]),
        ("MiniGrid 4 x 2 room, box, key, door, all 7 actions", lambda: _reset(map_room(open_room)), {}, list(range(7))),
        ("FrozenLake 4 x 4 slippery, 100 samples per pair", frozen, {"features": toy_features, "samples_per_pair": 100}, [0, 1, 2, 3]),
    ]
    print("| environment | states | transitions stepped | env.step alone | per enumerated transition | ratio |")
    print("|---|---|---|---|---|---|")
    for name, make, options, actions in cases:
        step = step_loop(make, actions, 20_000)
        per, states, transitions = enumeration(make, **options)
        print(f"| {name} | {states:,} | {transitions:,} | {step * 1e6:.1f} us | {per * 1e6:.1f} us | {per / step:.2f}x |")

    print()
    exact = rlsp.Problem.from_gymnasium(_walked(frozen()), toy_features, horizon=8, theta_spec=[0, 0])
    theta = exact.infer().theta
    print(f"theta from the exact table: ({theta[0]:+.4f}, {theta[1]:+.4f})")
    print()
    print("| samples per pair | largest standard error of a probability | largest error of theta | relative |")
    print("|---|---|---|---|")
    for k in (10, 30, 100, 300, 1000, 3000):
        p = rlsp.Problem.from_gymnasium(
            _walked(frozen()), toy_features, horizon=8, theta_spec=[0, 0], samples_per_pair=k, seed=1
        )
        err = np.abs(p.infer().theta - theta).max()
        rel = err / np.abs(theta).max()
        print(f"| {k:,} | {p.mdp.simulator.max_standard_error:.4f} | {err:.4f} | {rel:.1%} |")


def _reset(env):
    env.reset(seed=0)
    return env


def _walked(env):
    """s_0: the cell west of the goal (Alice started on the start cell)."""
    env.unwrapped.s = 14
    return env


if __name__ == "__main__":
    main()
