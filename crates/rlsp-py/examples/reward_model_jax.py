"""Fit a small neural reward model r = g_w(phi(s)) by RLSP, through the
JAX bridge, and score the robot that plans with it.

    target/py-venv/bin/python crates/rlsp-py/examples/reward_model_jax.py [problem]

The objective is the log posterior log p(s_0 | g_w) + log N(w; 0, 3^2 I);
its gradient in w is the adjoint pass's d log p / d r (rlsp.jax) by the
chain rule. The robot plans with theta_spec . f(s) + g_w(phi(s)), as
additive RLSP does with a linear reward, and is scored as Table 1 scores.
"""

import sys

import jax
import jax.numpy as jnp
import numpy as np

import rlsp
import rlsp.jax

jax.config.update("jax_enable_x64", True)

name = sys.argv[1] if len(sys.argv) > 1 else "room/default"
p = rlsp.Problem.by_name(name)
log_p = rlsp.jax.log_likelihood(p)
phi = jnp.asarray(p.features)
hidden, std, steps, lr = 8, 3.0, 300, 0.05


def model(w):
    return jnp.tanh(phi @ w["a"] + w["c"]) @ w["b"]


def objective(w):
    return log_p(model(w)) - sum(jnp.sum(x**2) for x in jax.tree_util.tree_leaves(w)) / (2 * std**2)


keys = jax.random.split(jax.random.PRNGKey(0), 3)
w = {
    "a": jax.random.normal(keys[0], (phi.shape[1], hidden)),
    "c": jax.random.normal(keys[1], (hidden,)),
    "b": 0.1 * jax.random.normal(keys[2], (hidden,)),
}
step = jax.jit(jax.value_and_grad(objective))
for i in range(steps):
    value, grad = step(w)
    w = jax.tree_util.tree_map(lambda x, g: x + lr * g, w, grad)
    if i % 100 == 0 or i == steps - 1:
        print(f"step {i:4d}: log posterior {float(value):.4f}")

reward = np.asarray(model(w))
robot = p.features @ p.theta_spec + reward
print(f"{name}: reward model {p.evaluate(reward=robot).score:.3f}, "
      f"linear RLSP {p.evaluate('rlsp').score:.3f}, spec {p.evaluate('spec').score:.3f}")
