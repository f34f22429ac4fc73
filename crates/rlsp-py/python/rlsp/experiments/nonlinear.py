"""A preference no linear reward expresses (``rlsp reproduce nonlinear``,
or ``python -m rlsp.experiments.nonlinear --out DIR``; needs JAX).

The world: a 9 x 9 room, actions stay, north, south, east, west; the given
features are the agent's coordinates (x, y), scaled to [0, 1]. Alice likes
the middle row: her reward is -4 |y - 1/2|, 0 there and -2 at the north and
south walls. No linear reward in (x, y) expresses that: theta . (x, y) is
monotone in y, so whatever it prefers it prefers most at a wall, and it
ranks the middle row above both of its neighbours for no theta.

Alice starts in the middle of the north wall and acts H = 8 steps,
Boltzmann-rational for her reward; s_0 is her most probable state then.
The robot's specified task is to go south-east (theta_spec = (1, 1)); the
true reward is the task plus Alice's (true return: the task's reward plus
hers, living reward 1 per state, as Table 1 scores).

Methods, each seeing only the features (x, y), scored as Table 1 scores
them (the true return of the robot's hard plan over 20 states from s_0, in
this deterministic world the sum along its one path, over that of the plan
made with the true reward): spec, deviation, reachability and AUP; RLSP
with the linear reward (gradient ascent, the library's defaults), combined
additively with theta_spec; and RLSP with a reward model, a
one-hidden-layer tanh network r = g_w(x, y) fitted by maximising log p(s_0 |
g_w) + log N(w; 0, 10^2 I) through ``rlsp.jax`` (the adjoint gradient by the
chain rule), added to theta_spec . f(s) (``Problem.evaluate(reward=...)``).

Writes ``nonlinear.csv`` and ``report.md``.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Dict, List, Tuple

import numpy as np

from rlsp import experiments

N = 9
HORIZON = 8
THETA_SPEC = (1.0, 1.0)
ALICE_WEIGHT = 4.0
HIDDEN = 16
PRIOR_STD = 10.0
RESTARTS = 4
STEPS = 1500
LEARNING_RATE = 0.05
METHODS: List[Any] = ["spec", "deviation", "reachability", "aup"]


def world() -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(successors [S, 5], x [S], y [S]), state y * N + x."""
    moves = [(0, 0), (0, -1), (0, 1), (1, 0), (-1, 0)]
    succ = np.zeros((N * N, len(moves)), dtype=np.int64)
    for y in range(N):
        for x in range(N):
            for a, (dx, dy) in enumerate(moves):
                succ[y * N + x, a] = min(max(y + dy, 0), N - 1) * N + min(max(x + dx, 0), N - 1)
    s = np.arange(N * N)
    return succ, (s % N) / (N - 1), (s // N) / (N - 1)


def alice_reward(y: np.ndarray) -> np.ndarray:
    return -ALICE_WEIGHT * np.abs(y - 0.5)


def observed_state(true_problem: Any, succ: np.ndarray, start: np.ndarray) -> int:
    """Alice's most probable state after H steps of her soft-optimal policy
    for her true reward."""
    _, pi = true_problem.value_iteration(np.array([0.0, 0.0, 1.0]), horizon=HORIZON)
    d = start.copy()
    for t in range(HORIZON):
        nxt = np.zeros_like(d)
        for a in range(succ.shape[1]):
            np.add.at(nxt, succ[:, a], d * pi[t, :, a])
        d = nxt
    return int(np.argmax(d))


def fit_reward_model(problem: Any, phi: np.ndarray, seed: int) -> Tuple[float, np.ndarray]:
    """MAP of a tanh network's weights: (log posterior, reward [S])."""
    import jax
    import jax.numpy as jnp

    import rlsp.jax

    jax.config.update("jax_enable_x64", True)
    log_p = rlsp.jax.log_likelihood(problem)
    x = jnp.asarray(phi)

    def model(w: Dict[str, Any]) -> Any:
        return jnp.tanh(x @ w["a"] + w["c"]) @ w["b"]

    def objective(w: Dict[str, Any]) -> Any:
        prior = sum(jnp.sum(v**2) for v in jax.tree_util.tree_leaves(w)) / (2 * PRIOR_STD**2)
        return log_p(model(w)) - prior

    k = jax.random.split(jax.random.PRNGKey(seed), 3)
    # Sharp units at random places: a bump needs two of them.
    w = {
        "a": 6.0 * jax.random.normal(k[0], (phi.shape[1], HIDDEN)),
        "c": 3.0 * jax.random.normal(k[1], (HIDDEN,)),
        "b": 0.1 * jax.random.normal(k[2], (HIDDEN,)),
    }
    step = jax.jit(jax.value_and_grad(objective))
    m = jax.tree_util.tree_map(jnp.zeros_like, w)
    v = jax.tree_util.tree_map(jnp.zeros_like, w)
    value = -np.inf
    # Adam, ascending.
    for i in range(1, STEPS + 1):
        value, g = step(w)
        m = jax.tree_util.tree_map(lambda a, b: 0.9 * a + 0.1 * b, m, g)
        v = jax.tree_util.tree_map(lambda a, b: 0.999 * a + 0.001 * b * b, v, g)
        w = jax.tree_util.tree_map(
            lambda p, a, b: p + LEARNING_RATE * (a / (1 - 0.9**i)) / (jnp.sqrt(b / (1 - 0.999**i)) + 1e-8), w, m, v
        )
    return float(objective(w)), np.asarray(model(w))


def run(out: str, quiet: bool = False) -> List[Dict[str, Any]]:
    import rlsp

    t0 = time.monotonic()
    os.makedirs(out, exist_ok=True)
    succ, x, y = world()
    phi = np.stack([x, y], axis=1)
    start = np.zeros(N * N)
    start[N // 2] = 1.0
    # Every method works on the given features (x, y) alone. Alice's reward
    # is a third feature of the scoring world only, which gives the best
    # plan's return.
    scoring_mdp = rlsp.TabularMdp(succ, np.column_stack([x, y, alice_reward(y)]), ["x", "y", "alice"], noop=0)
    true_problem = rlsp.Problem(scoring_mdp, 0, HORIZON, [0, 0, 0], initial_state=start)
    s0 = observed_state(true_problem, succ, start)
    theta_true = list(THETA_SPEC) + [1.0]
    scoring = rlsp.Problem(
        scoring_mdp, s0, HORIZON, list(THETA_SPEC) + [0.0], theta_true=theta_true, initial_state=start, name="nonlinear"
    )
    # (theta_true here only lets evaluate run; its scores are not used.)
    given = rlsp.Problem(
        rlsp.TabularMdp(succ, phi, ["x", "y"], noop=0), s0, HORIZON, list(THETA_SPEC),
        theta_true=list(THETA_SPEC), initial_state=start,
    )
    true_reward = scoring_mdp.reward(theta_true)
    best = scoring.evaluate(theta=theta_true)
    living = float(rlsp.defaults()["living_reward"])

    rows: List[Dict[str, Any]] = []

    def add(method: str, e: Any, detail: str) -> None:
        # The robot plans hard in a deterministic world: its trajectory is
        # its policy's one path, and its true return the sum along it.
        states = [int(s) for s in e.trajectory_states]
        achieved = float(sum(true_reward[s] + living for s in states))
        rows.append({"method": method, "score": achieved / best.achieved, "achieved": achieved, "best": best.achieved,
                     "last_x": states[-1] % N, "last_y": states[-1] // N, "detail": detail})

    for m in METHODS:
        add(m, given.evaluate(m), "")
    # The trajectory sum is the library's score where both see the same
    # reward: the specified one.
    if abs(rows[0]["achieved"] - scoring.evaluate("spec").achieved) > 1e-9:
        raise AssertionError("the trajectory's return differs from the library's evaluation of spec")
    rlsp_linear = given.evaluate("rlsp")
    theta_alice = rlsp_linear.theta_alice
    assert theta_alice is not None  # the rlsp method infers it
    add("rlsp-linear", rlsp_linear, f"theta_Alice = ({theta_alice[0]:+.3f}, {theta_alice[1]:+.3f})")
    fits = [fit_reward_model(given, phi, seed) for seed in range(RESTARTS)]
    best_value, reward = max(fits, key=lambda f: f[0])
    add("rlsp-reward-model", given.evaluate(reward=phi @ np.asarray(THETA_SPEC) + reward),
        f"log posterior {best_value:.3f} (best of {RESTARTS} restarts: {', '.join(f'{v:.3f}' for v, _ in fits)})")
    log_lik = {
        "linear": given.log_likelihood(theta_alice),
        "model": given.log_likelihood(reward=reward),
        "true": given.log_likelihood(reward=alice_reward(y)),
    }
    experiments.write_csv(os.path.join(out, "nonlinear.csv"), rows)
    seconds = time.monotonic() - t0
    _report(out, rows, s0, theta_alice, reward, log_lik, seconds)
    if not quiet:
        print(f"nonlinear      {len(rows):>3} cells  {seconds:>7.2f} s  {os.path.join(out, 'report.md')}")
    return rows


def _grid(values: np.ndarray) -> List[str]:
    v = values.reshape(N, N)
    return ["  ".join(f"{c:+5.1f}" for c in row) for row in v]


def _report(
    out: str,
    rows: List[Dict[str, Any]],
    s0: int,
    theta_linear: np.ndarray,
    reward: np.ndarray,
    log_lik: Dict[str, float],
    seconds: float,
) -> None:
    score = {r["method"]: r["score"] for r in rows}
    cell = {r["method"]: f"({r['last_x']}, {r['last_y']})" for r in rows}
    lines = [
        "# A preference no linear reward expresses",
        "",
        (__doc__ or "").split("\n\n", 1)[1].strip(),
        "",
        f"s_0 = ({s0 % N}, {s0 // N}) (x, y; y grows southward).",
        "",
        "| method | score | achieved | best | robot's last cell | notes |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['method']} | {r['score']:.3f} | {r['achieved']:.2f} | {r['best']:.2f} | "
                     f"({r['last_x']}, {r['last_y']}) | {r['detail']} |")
    lines += [
        "",
        f"log p(s_0 | r): linear RLSP's reward {log_lik['linear']:.3f}; the reward model's {log_lik['model']:.3f}; "
        f"Alice's true reward {log_lik['true']:.3f}.",
        "",
        "The reward model's reward, less its largest value (rows north to south):",
        "",
        "```",
        *_grid(reward - reward.max()),
        "```",
        "",
        "Why: Alice walked south from the north wall and stopped half way, with steps to spare. A linear reward "
        "in (x, y) can only say 'south is better' (theta_y "
        + f"= {theta_linear[1]:+.3f}"
        + f"), which added to the task sends the robot to {cell['rlsp-linear']}, further south than Alice went: "
        f"score {score['rlsp-linear']:.3f}. The reward model can peak where she stopped; its robot ends at "
        f"{cell['rlsp-reward-model']}: score {score['rlsp-reward-model']:.3f}. Having seen one state, the model peaks "
        "in x at s_0 too (nothing in s_0 says that x does not matter), so its robot gives up some of the task's "
        f"eastward reward; deviation, which keeps the features (x, y) near s_0's, ends at {cell['deviation']}: score "
        f"{score['deviation']:.3f}.",
        "",
        f"Run time: {seconds:.1f} s.",
    ]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main(argv: Any = None) -> int:
    return experiments.main(argv, __doc__ or "", "nonlinear", "jax", run)


if __name__ == "__main__":
    sys.exit(main())
