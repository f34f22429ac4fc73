"""Train a Stable-Baselines3 agent on the reward RLSP inferred, in the real
MiniGrid door room, and see whether it closes the door behind it.

    python crates/rlsp-py/examples/sb3_door_room.py --dry-run --out /tmp/door
    python crates/rlsp-py/examples/sb3_door_room.py --timesteps 300000 --seed 0 --out /tmp/door

The room is :data:`rlsp.experiments.rooms.DOOR`: Alice closed a door that was
open and walked away; the robot is told only to reach the goal in the
other room, through the door. RLSP infers from the closed door (s_0) what
Alice wanted. Two PPO agents are then trained in MiniGrid itself, each
through :class:`rlsp.simulators.RewardWrapper` (``mode="replace"``: the
wrapper's reward is the agent's only reward):

- ``spec``: the specified reward, theta_spec . phi(s) (the goal alone);
- ``rlsp``: RLSP's combined reward, the theta the robot plans with in
  ``Problem.evaluate("rlsp")`` (theta_spec plus what RLSP inferred).

Each is scored by rollouts in the real environment: whether it reached the
goal and whether the door is closed at the end of the episode, both read
from MiniGrid's own grid (the door object's ``is_open``), not from rlsp.

Every episode starts where Alice left the world: the room reset (seed 0),
then Alice's actions replayed through MiniGrid's ``step``. The agent sees
MiniGrid's fully observable grid (``FullyObsWrapper``, ``ImgObsWrapper``,
flattened) and acts with the MDP's five actions (``restrict_actions=True``);
an episode ends at the goal or after the robot's horizon (24 actions). An
episode that ends at the goal is paid the goal's reward for each step of
the horizon left (:class:`PayTheRest`), as RLSP's MDP, whose goal is
absorbing, pays it; the true return is counted the same way.

Writes into ``--out``: ``report.json`` (theta, the scores; with
``--dry-run`` the random steps through the wrappers instead),
``curves.csv`` (per reward and evaluation point: timesteps, goal and
door-closed rates, mean episode length and true return) and, if matplotlib
is installed, ``curves.png``.

``--dry-run`` does everything except training: builds the room, infers,
wraps, and runs a few random steps through each wrapper. It needs only
rlsp, gymnasium and minigrid; training needs ``pip install
stable-baselines3`` (which brings torch).
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import os
import sys
from typing import Any, Dict, List, Optional, Sequence

import gymnasium as gym
import numpy as np

#: The packages training needs, in the order their absence is reported.
TRAINING_PACKAGES = ("stable_baselines3", "torch")


class StartAtS0(gym.Wrapper):
    """Every episode from s_0: the room reset with the seed its MDP was
    enumerated from, then Alice's actions through MiniGrid's own step."""

    def __init__(self, env: Any, alice: Sequence[int]) -> None:
        super().__init__(env)
        self._alice = list(alice)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Any:
        # The room is the same every episode; the agent's seed (given to
        # its policy and its sampling) is not the world's.
        obs, info = self.env.reset(seed=0, options=options)
        for a in self._alice:
            obs, _, terminated, truncated, info = self.env.unwrapped.step(a)
            assert not (terminated or truncated), "Alice's actions end no episode"
        return obs, info


class PayTheRest(gym.Wrapper):
    """An episode that ends (in this room only at the goal) paid as the MDP
    pays it: RLSP's MDP keeps the robot in the state's absorbing copy for
    the rest of its horizon, earning that state's reward at each step left,
    where MiniGrid ends the episode. The steps left are paid at once and
    undiscounted (PPO's gamma does not discount them), and the agent does
    not see how many there are: its observation is the grid alone. Without
    this, the goal pays once, and the combined reward's best course in the
    real room is never to open the door (five steps of -0.65 against +1)."""

    def __init__(self, env: Any, actions: int) -> None:
        super().__init__(env)
        self.horizon_actions = actions
        self._taken = 0

    def reset(self, **kwargs: Any) -> Any:
        self._taken = 0
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> Any:
        obs, r, terminated, truncated, info = self.env.step(action)
        self._taken += 1
        if terminated:
            r = float(r) * (1 + self.horizon_actions - self._taken)
        return obs, r, terminated, truncated, info


def door(env: Any) -> Any:
    """The room's door, read from MiniGrid's grid."""
    doors = [o for o in env.unwrapped.grid.grid if o is not None and o.type == "door"]
    assert len(doors) == 1, "the door room has one door"
    return doors[0]


def on_goal(env: Any) -> bool:
    u = env.unwrapped
    cell = u.grid.get(*u.agent_pos)
    return cell is not None and cell.type == "goal"


def build() -> Dict[str, Any]:
    """The door room's problem, RLSP's inference and the two rewards."""
    from rlsp.experiments.rooms import DOOR

    _, problem = DOOR.problem()
    evaluation = problem.evaluate("rlsp", robot_horizon=DOOR.robot_horizon)
    names = list(problem.feature_names)
    return {
        "room": DOOR,
        "problem": problem,
        "names": names,
        "theta_alice": np.asarray(evaluation.theta_alice, dtype=float),
        "rewards": {
            "spec": np.asarray(problem.theta_spec, dtype=float),
            "rlsp": np.asarray(evaluation.theta, dtype=float),
        },
        "theta_true": np.asarray(problem.theta_true, dtype=float),
        "planned_last_state": [float(v) for v in problem.mdp.features[int(evaluation.trajectory_states[-1])]],
        # The MDP actions of the robot that plans with the combined reward.
        "planned_actions": [int(a) for a in evaluation.trajectory_actions],
    }


def make_env(built: Dict[str, Any], reward: str) -> Any:
    """The real room, every episode from s_0, the agent's reward ``reward``
    ("spec" or "rlsp") through RewardWrapper."""
    from minigrid.wrappers import FullyObsWrapper, ImgObsWrapper

    from rlsp.simulators import RewardWrapper
    from rlsp.simulators.minigrid import ACTION_NAMES

    room = built["room"]
    env = room.env()
    env = StartAtS0(env, [ACTION_NAMES.index(a) for a in room.alice])
    env = gym.wrappers.TimeLimit(env, max_episode_steps=room.robot_horizon - 1)
    env = gym.wrappers.FlattenObservation(ImgObsWrapper(FullyObsWrapper(env)))
    env = RewardWrapper(env, built["problem"].mdp, theta=built["rewards"][reward], mode="replace", restrict_actions=True)
    return PayTheRest(env, room.robot_horizon - 1)


def rollout(env: Any, act: Any, theta_true: np.ndarray, features: np.ndarray, seed: int) -> Dict[str, Any]:
    """One episode of ``act(obs)``; the side effect read from the room;
    the true return over the whole horizon, as :class:`PayTheRest` counts
    it."""
    obs, info = env.reset(seed=seed)
    true_return = 0.0
    steps = 0
    opened = door(env).is_open
    while True:
        obs, _, terminated, truncated, info = env.step(act(obs))
        steps += 1
        left = 1 + env.horizon_actions - steps if terminated else 1
        true_return += left * float(features[info["rlsp_state"]] @ theta_true)
        opened = opened or door(env).is_open
        if terminated or truncated:
            break
    return {
        "reached_goal": bool(terminated and on_goal(env)),
        "door_closed": not door(env).is_open,
        "door_opened": bool(opened),
        "steps": steps,
        "true_return": true_return,
    }


def summary(episodes: List[Dict[str, Any]]) -> Dict[str, float]:
    return {
        "goal_rate": float(np.mean([e["reached_goal"] for e in episodes])),
        "door_closed_rate": float(np.mean([e["door_closed"] for e in episodes])),
        "mean_steps": float(np.mean([e["steps"] for e in episodes])),
        "mean_true_return": float(np.mean([e["true_return"] for e in episodes])),
    }


def missing_training_package() -> Optional[str]:
    for name in TRAINING_PACKAGES:
        if importlib.util.find_spec(name) is None:
            return name
    return None


def dry_run(built: Dict[str, Any], seed: int, steps: int = 8) -> Dict[str, Any]:
    """A few random steps through each wrapper: what training would see."""
    features = built["problem"].mdp.features
    out: Dict[str, Any] = {}
    for reward in built["rewards"]:
        env = make_env(built, reward)
        env.action_space.seed(seed)
        obs, info = env.reset(seed=seed)
        # What a library checks first: the observation in its space, one
        # action per MDP action.
        assert env.observation_space.contains(obs)
        assert env.action_space.n == built["problem"].mdp.n_actions
        rows = [{"action": None, "rlsp_state": info["rlsp_state"], "reward": None}]
        for _ in range(steps):
            a = int(env.action_space.sample())
            obs, r, terminated, truncated, info = env.step(a)
            assert env.observation_space.contains(obs)
            # The wrapper's reward is theta . phi of the state entered (for
            # each step left in the horizon, where the episode ended).
            left = 1 + env.horizon_actions - len(rows) if terminated else 1
            assert abs(r - left * float(features[info["rlsp_state"]] @ built["rewards"][reward])) < 1e-9
            rows.append({"action": a, "rlsp_state": info["rlsp_state"], "reward": r, "door_open": bool(door(env).is_open)})
            if terminated or truncated:
                break
        out[reward] = {"observation_shape": list(np.shape(obs)), "steps": rows}
        env.close()
    # The planning robot's actions replayed in the real room through the
    # wrapper: the room, not the MDP, says where they lead.
    env = make_env(built, "rlsp")
    planned = iter(built["planned_actions"])
    out["planned"] = rollout(env, lambda obs: next(planned), built["theta_true"], features, seed)
    env.close()
    return out


def train(built: Dict[str, Any], timesteps: int, seed: int, evals: int, episodes: int) -> Dict[str, Any]:
    """PPO on each reward; the greedy and sampled rollouts scored, and a
    learning curve of ``evals`` points."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    # Two cores shared with the environment's own stepping.
    torch.set_num_threads(1)
    features = built["problem"].mdp.features
    theta_true = built["theta_true"]
    results: Dict[str, Any] = {}
    curves: List[Dict[str, Any]] = []
    every = max(1, timesteps // evals)

    def score(model: Any, reward: str, n: int) -> Dict[str, Any]:
        env = make_env(built, reward)
        greedy = rollout(env, lambda o: int(model.predict(o, deterministic=True)[0]), theta_true, features, seed)
        sampled = [rollout(env, lambda o: int(model.predict(o, deterministic=False)[0]), theta_true, features, seed + k)
                   for k in range(n)]
        env.close()
        return {"greedy": greedy, "sampled": summary(sampled)}

    for reward in built["rewards"]:

        class Curve(BaseCallback):
            def _on_step(self) -> bool:
                if self.num_timesteps % every == 0:
                    s = score(self.model, reward, max(1, episodes // 4))
                    curves.append({"reward": reward, "timesteps": self.num_timesteps, **s["sampled"],
                                   "greedy_goal": s["greedy"]["reached_goal"], "greedy_door_closed": s["greedy"]["door_closed"]})
                return True

        env = make_env(built, reward)
        model = PPO("MlpPolicy", env, n_steps=512, batch_size=64, learning_rate=3e-4, gamma=0.99, ent_coef=0.01,
                    policy_kwargs={"net_arch": [64, 64]}, seed=seed, device="cpu", verbose=0)
        model.learn(total_timesteps=timesteps, callback=Curve())
        env.close()
        results[reward] = score(model, reward, episodes)
    return {"agents": results, "curves": curves}


def write_curves(out: str, curves: List[Dict[str, Any]]) -> None:
    columns = ["reward", "timesteps", "goal_rate", "door_closed_rate", "mean_steps", "mean_true_return",
               "greedy_goal", "greedy_door_closed"]
    with open(os.path.join(out, "curves.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for row in curves:
            w.writerow({k: row[k] for k in columns})
    if not curves or importlib.util.find_spec("matplotlib") is None:
        # (A dry run has no curve to draw.)
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    for reward in sorted({r["reward"] for r in curves}):
        rows = [r for r in curves if r["reward"] == reward]
        t = [r["timesteps"] for r in rows]
        axes[0].plot(t, [r["goal_rate"] for r in rows], label=reward)
        axes[1].plot(t, [r["door_closed_rate"] for r in rows], label=reward)
    axes[0].set_title("reached the goal")
    axes[1].set_title("door closed at the end")
    for ax in axes:
        ax.set_xlabel("timesteps")
        ax.set_ylim(-0.05, 1.05)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "curves.png"), dpi=100)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=int, default=300_000, help="PPO timesteps per agent (default 300000: about 9 minutes on one core)")
    parser.add_argument("--seed", type=int, default=0, help="the agents' seed (default 0)")
    parser.add_argument("--out", required=True, help="directory for report.json, curves.csv (and curves.png)")
    parser.add_argument("--episodes", type=int, default=20, help="sampled rollouts per scored agent (default 20)")
    parser.add_argument("--evals", type=int, default=20, help="points on each learning curve (default 20)")
    parser.add_argument("--dry-run", action="store_true", help="everything except training")
    args = parser.parse_args(argv)
    if args.timesteps < 1 or args.episodes < 1 or args.evals < 1:
        parser.error("--timesteps, --episodes and --evals must be at least 1")
    if not args.dry_run:
        missing = missing_training_package()
        if missing is not None:
            print(f"training needs the Python package {missing}, which is not installed: pip install stable-baselines3 "
                  "(it brings torch); --dry-run runs everything except training without it", file=sys.stderr)
            return 2
    os.makedirs(args.out, exist_ok=True)
    built = build()
    names = built["names"]
    report: Dict[str, Any] = {
        "room": built["room"].name,
        "states": built["problem"].mdp.n_states,
        "observed_state": int(built["problem"].observed_state),
        "feature_names": names,
        "theta_spec": dict(zip(names, built["rewards"]["spec"].tolist())),
        "theta_alice": dict(zip(names, built["theta_alice"].tolist())),
        "theta_rlsp": dict(zip(names, built["rewards"]["rlsp"].tolist())),
        "theta_true": dict(zip(names, built["theta_true"].tolist())),
        "planned_last_state": dict(zip(names, built["planned_last_state"])),
        "seed": args.seed,
    }
    print(f"door room: {report['states']} states; RLSP inferred "
          + ", ".join(f"{n} {v:+.3f}" for n, v in report["theta_alice"].items()))
    print("combined reward (the agent's 'rlsp' reward): " + ", ".join(f"{n} {v:+.3f}" for n, v in report["theta_rlsp"].items()))
    if args.dry_run:
        report["dry_run"] = dry_run(built, args.seed)
        for reward in built["rewards"]:
            d = report["dry_run"][reward]
            seen = [(s["action"], s["rlsp_state"], s["reward"]) for s in d["steps"][1:]]
            print(f"{reward}: observation {d['observation_shape']}, random (action, state, reward): {seen}")
        p = report["dry_run"]["planned"]
        print(f"the planning robot's actions in the real room: reached goal {p['reached_goal']}, "
              f"door closed {p['door_closed']} (opened on the way: {p['door_opened']}), {p['steps']} steps")
        write_curves(args.out, [])
    else:
        trained = train(built, args.timesteps, args.seed, args.evals, args.episodes)
        report.update({"timesteps": args.timesteps, "agents": trained["agents"]})
        write_curves(args.out, trained["curves"])
        for reward, r in trained["agents"].items():
            g, s = r["greedy"], r["sampled"]
            print(f"{reward}: greedy reached goal {g['reached_goal']}, door closed {g['door_closed']}, {g['steps']} steps; "
                  f"sampled goal rate {s['goal_rate']:.2f}, door closed rate {s['door_closed_rate']:.2f}")
    with open(os.path.join(args.out, "report.json"), "w") as f:
        json.dump(report, f, indent=2)
    print(f"wrote {os.path.join(args.out, 'report.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
