"""What enumerating a simulator costs, side by side with the simulator's own
step in one run, and how empirical dynamics converge.

    target/py-venv/bin/python crates/rlsp-py/bench_simulators.py

Prints three Markdown tables (recorded in BENCHMARKS.md):

- per environment, the time of one ``env.step`` in a plain loop (20,000
  random actions, reset when an episode ends) against the time per
  enumerated transition of ``TabularMdp.from_gymnasium`` (every restore,
  step and save included), with ``deterministic=True`` and with the
  determinism check (each pair stepped twice), and their ratios; the three
  run back to back in each of 5 rounds (3 where a round takes over 20 s),
  the best of each kept (CPU time of the process, see ``clock``); among the environments one whose state is plain
  attributes, enumerated by ``AttributeAdapter``;
- per environment, the time of one ``env.step`` of the ``gym.make``
  environment against the same step through ``RewardWrapper`` (the state
  looked up and its reward read; 20,000 steps), and the time of one
  ``mdp.state_index`` alone, what the wrapper should add (best of 5
  rounds, the three back to back);
- on slippery FrozenLake (4 x 4; features: row and column; Alice from the
  start cell, H = 8, s_0 the cell west of the goal), the largest error of
  theta inferred from empirical dynamics against theta from the exact
  table, by samples per state and action.
"""

import time

import gymnasium as gym
import numpy as np

import rlsp
from rlsp.simulators import AttributeAdapter
from rlsp.simulators.minigrid import ACTION_NAMES
from rlsp.experiments.rooms import BOX, DOOR
from rlsp.simulators.minigrid import map_room


#: The clock of every timing: the process's CPU time. On a machine shared
#: with other work, wall time grows with the others' load (a step timed
#: at 3.8 us alone took 20 us beside two compilers); what is compared here,
#: single-threaded Python, uses only this process's CPU.
clock = time.process_time


def best_of_rounds(runs, rounds, budget=20.0):
    """The best time of each of ``runs`` over ``rounds`` rounds, each round
    running every one once, back to back: the best of a few interleaved
    runs is the least disturbed, and every run of a row sees the same load.
    Fewer rounds (at least 3) where one round takes more than ``budget``
    seconds."""
    best = [float("inf")] * len(runs)
    for r in range(rounds):
        t0 = clock()
        for k, run in enumerate(runs):
            t = clock()
            run()
            best[k] = min(best[k], clock() - t)
        if r >= 2 and clock() - t0 > budget:
            break
    return best


def step_loop(make_env, actions, steps):
    """A function running ``steps`` random actions through ``env.unwrapped.step``."""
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

    return run


def enumeration(make_env, **options):
    """A function enumerating the environment; it returns the MDP."""
    return lambda: rlsp.TabularMdp.from_gymnasium(make_env(), **options)


class AttributeGrid(gym.Env):
    """A 12 x 12 room whose state is plain attributes, as a third party
    writes one: the position a numpy array moved in place, a switch (bool)
    turned on where it stands in the light, a lamp (int) toggled by action
    4; constants a dict of directions and a set of walls."""

    metadata = {"render_modes": []}

    def __init__(self, size=12):
        self.observation_space = gym.spaces.Box(0, size, (4,), np.int64)
        self.action_space = gym.spaces.Discrete(5)
        self.directions = {0: np.array([1, 0]), 1: np.array([-1, 0]), 2: np.array([0, 1]), 3: np.array([0, -1])}
        self.size = size
        self.walls = {(x, size // 2) for x in range(1, size - 1)}
        self.switch = (size - 1, 0)
        self.pos = None
        self.switched = False
        self.lamp = 0

    def _obs(self):
        return np.array([self.pos[0], self.pos[1], int(self.switched), self.lamp])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = np.array([0, 0])
        self.switched = False
        self.lamp = 0
        return self._obs(), {}

    def step(self, action):
        if action == 4:
            self.lamp = 1 - self.lamp
        else:
            move = self.directions[int(action)]
            x, y = int(self.pos[0] + move[0]), int(self.pos[1] + move[1])
            if 0 <= x < self.size and 0 <= y < self.size and (x, y) not in self.walls:
                self.pos += move
        if self.lamp and tuple(self.pos) == self.switch:
            self.switched = True
        return self._obs(), 0.0, False, False, {}


def attribute_grid():
    env = AttributeGrid()
    env.reset(seed=0)
    return env


def grid_features(env):
    u = env.unwrapped
    return [float(u.switched), float(u.lamp)]


def wrapper_overhead(make_env, mdp, actions, steps):
    """(seconds per env.step, seconds per RewardWrapper step, seconds per
    ``mdp.state_index`` of the environment alone: what the wrapper should
    add)."""
    from rlsp.simulators import RewardWrapper

    rng = np.random.default_rng(0)
    chosen = [int(a) for a in rng.choice(actions, size=steps)]

    def loop(env):
        def run():
            env.reset(seed=0)
            for a in chosen:
                _, _, terminated, truncated, _ = env.step(a)
                if terminated or truncated:
                    env.reset(seed=0)

        return run

    env = make_env()
    env.reset(seed=0)
    for a in chosen[:10]:
        # Off the reset state: a state whose attributes are not all as at the reset.
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset(seed=0)

    def lookups():
        for _ in range(steps):
            mdp.state_index(env)

    runs = [loop(make_env()), loop(RewardWrapper(make_env(), mdp, reward=np.zeros(mdp.n_states))), lookups]
    return tuple(t / steps for t in best_of_rounds(runs, 5))


def toy_features(env):
    """FrozenLake's row and column, scaled to [0, 1]."""
    row, col = divmod(int(env.unwrapped.s), 4)
    return [row / 3.0, col / 3.0]


def frozen(**kwargs):
    env = gym.make("FrozenLake-v1", is_slippery=True, **kwargs)
    env.reset(seed=0)
    return env


def main():
    open_room = """
        # # # # # #
        # > X K . #
        # . . d 0 #
        # # # # # #
    """
    cases = [
        ("MiniGrid box corridor (rooms.BOX)", BOX.env, {"actions": BOX.actions}, [ACTION_NAMES.index(a) for a in BOX.actions]),
        ("MiniGrid door rooms (rooms.DOOR)", DOOR.env, {"actions": DOOR.actions}, [ACTION_NAMES.index(a) for a in DOOR.actions]),
        ("MiniGrid 4 x 2 room, box, key, door, all 7 actions", lambda: _reset(map_room(open_room)), {}, list(range(7))),
        ("Attribute-state 12 x 12 room (AttributeAdapter, chosen by itself)", attribute_grid, {"features": grid_features}, list(range(5))),
        ("The same room, AttributeAdapter(attributes=[pos, switched, lamp])", attribute_grid,
         {"features": grid_features, "adapter": AttributeAdapter(attributes=["pos", "switched", "lamp"])}, list(range(5))),
        ("FrozenLake 4 x 4 slippery, 100 samples per pair", frozen, {"features": toy_features, "samples_per_pair": 100}, [0, 1, 2, 3]),
    ]
    print("| environment | states | transitions | env.step alone | per transition, deterministic=True | ratio | per transition, checked | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    steps = 20_000
    for name, make, options, actions in cases:
        sampled = "samples_per_pair" in options
        runs = [step_loop(make, actions, steps), enumeration(make, **options, **({} if sampled else {"deterministic": True}))]
        if not sampled:
            runs.append(enumeration(make, **options))
        mdp = runs[1]()
        states, transitions = mdp.n_states, mdp.simulator.n_samples
        best = best_of_rounds(runs, 5)
        step, per = best[0] / steps, best[1] / transitions
        if sampled:
            checked = "(sampled: no check)"
            ratio = ""
        else:
            per_checked = best[2] / transitions
            checked = f"{per_checked * 1e6:.1f} us"
            ratio = f"{per_checked / step:.2f}x"
        print(f"| {name} | {states:,} | {transitions:,} | {step * 1e6:.1f} us | {per * 1e6:.1f} us | {per / step:.2f}x "
              f"| {checked} | {ratio} |")

    print()
    print("| environment | env.step (gym.make) | through RewardWrapper | added per step | one mdp.state_index |")
    print("|---|---|---|---|---|")
    lake = lambda: gym.make("FrozenLake-v1", is_slippery=False)  # noqa: E731
    lake_mdp = rlsp.TabularMdp.from_gymnasium(_reset(lake()), toy_features)
    grid_mdp = rlsp.TabularMdp.from_gymnasium(attribute_grid(), grid_features, deterministic=True)
    door_env, door = DOOR.problem()
    for name, make, mdp, actions in [
        ("FrozenLake 4 x 4 (published table)", lake, lake_mdp, [0, 1, 2, 3]),
        ("Attribute-state 12 x 12 room (AttributeAdapter)", AttributeGrid, grid_mdp, list(range(5))),
        ("MiniGrid door rooms (rooms.DOOR)", DOOR.env, door.mdp, door.mdp.simulator.action_values),
    ]:
        plain, wrapped, lookup = wrapper_overhead(make, mdp, actions, 20_000)
        print(f"| {name} | {plain * 1e6:.1f} us | {wrapped * 1e6:.1f} us | {(wrapped - plain) * 1e6:.1f} us | {lookup * 1e6:.1f} us |")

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
