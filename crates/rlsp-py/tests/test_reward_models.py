"""Rewards beyond linear features: d log p / d r per state, the JAX and
PyTorch bridges, and scoring a reward given per state."""

import json
import subprocess

import numpy as np
import pytest

import rlsp
from conftest import random_dense


def problems(rng):
    """A built-in problem (deterministic, known start) and a random
    stochastic MDP from a uniform start."""
    yield rlsp.Problem.by_name("room/default")
    p, f = random_dense(rng, 15, 3, 4)
    mdp = rlsp.TabularMdp(p, f)
    yield rlsp.Problem(mdp, 3, 4, np.zeros(4), initial_state="uniform", temperature=0.7)


def test_reward_gradient_equals_central_differences(rng):
    for p in problems(rng):
        n = p.mdp.n_states
        r = np.sin(np.arange(n) * 1.3)
        lp, g = p.log_likelihood_gradient(reward=r)
        assert g.shape == (n,)
        assert lp == pytest.approx(p.log_likelihood(reward=r), abs=1e-12)
        eps = 1e-6
        for s in range(n):
            e = np.zeros(n)
            e[s] = eps
            fd = (p.log_likelihood(reward=r + e) - p.log_likelihood(reward=r - e)) / (2 * eps)
            assert abs(fd - g[s]) < 1e-6 * (1 + abs(fd)), (s, fd, g[s])


def test_contracted_with_the_features_it_is_the_theta_gradient(rng):
    for p in problems(rng):
        theta = np.linspace(-0.5, 0.5, p.mdp.n_features)
        lp, g_theta = p.log_likelihood_gradient(theta)
        lp_r, g_r = p.log_likelihood_gradient(reward=p.features @ theta)
        assert lp_r == pytest.approx(lp, abs=1e-12)
        np.testing.assert_allclose(p.features.T @ g_r, g_theta, atol=1e-10)


def test_theta_or_reward_exactly_one():
    p = rlsp.Problem.by_name("room/default")
    n = p.mdp.n_states
    with pytest.raises(rlsp.InvalidInputError, match="not both"):
        p.log_likelihood(np.zeros(p.mdp.n_features), reward=np.zeros(n))
    with pytest.raises(rlsp.InvalidInputError, match="give theta"):
        p.log_likelihood_gradient()
    with pytest.raises(rlsp.InvalidInputError, match="one entry per state"):
        p.log_likelihood(reward=np.zeros(n + 1))
    with pytest.raises(rlsp.InvalidInputError, match="the reward must be finite"):
        p.log_likelihood_gradient(reward=np.full(n, np.nan))
    with pytest.raises(rlsp.InvalidInputError, match="differentiates in theta only"):
        p.log_likelihood_gradient(reward=np.zeros(n), algorithm="dp")


def test_the_command_line_gives_the_same_reward_gradient(tmp_path, rlsp_binary):
    p = rlsp.Problem.by_name("room/default")
    r = np.cos(np.arange(p.mdp.n_states))
    path = tmp_path / "r.txt"
    path.write_text("\n".join(repr(float(x)) for x in r))
    out = subprocess.run(
        [str(rlsp_binary), "gradient", "room/default", "--reward-file", str(path), "--json"],
        capture_output=True, text=True, check=True,
    )
    data = json.loads(out.stdout)
    lp, g = p.log_likelihood_gradient(reward=r)
    assert data["log_likelihood"] == lp
    assert data["reward_gradient"] == list(g)
    bad = subprocess.run(
        [str(rlsp_binary), "gradient", "room/default", "--reward-file", str(path), "--theta", "0,0,0,0"],
        capture_output=True, text=True,
    )
    assert bad.returncode == 2


def test_a_reward_per_state_is_scored_as_table1_scores(tmp_path, rlsp_binary):
    p = rlsp.Problem.by_name("room/default")
    spec = p.evaluate("spec")
    given = p.evaluate(reward=p.features @ p.theta_spec)
    assert given.method == "reward"
    assert given.score == spec.score
    np.testing.assert_array_equal(given.policy, spec.policy)
    # the command line agrees
    path = tmp_path / "r.json"
    path.write_text(json.dumps(list(p.features @ p.theta_spec)))
    out = subprocess.run(
        [str(rlsp_binary), "evaluate", "room/default", "--reward-file", str(path), "--json"],
        capture_output=True, text=True, check=True,
    )
    assert json.loads(out.stdout)["score"] == spec.score
    with pytest.raises(rlsp.InvalidInputError, match="method= applies to choosing a reward, not with reward="):
        p.evaluate("spec", reward=np.zeros(p.mdp.n_states))
    with pytest.raises(rlsp.InvalidInputError, match="one per state"):
        p.evaluate(reward=np.zeros(3))


# The JAX bridge (where JAX is installed: the test environment has it).


@pytest.fixture(scope="module")
def jax():
    return pytest.importorskip("jax")


@pytest.fixture(scope="module")
def x64(jax):
    jax.config.update("jax_enable_x64", True)
    yield
    jax.config.update("jax_enable_x64", False)


def test_jax_gradient_is_the_adjoint_gradient(jax, x64, rng):
    import jax.numpy as jnp

    import rlsp.jax

    for p in problems(rng):
        f = rlsp.jax.log_likelihood(p)
        r = jnp.asarray(np.sin(np.arange(p.mdp.n_states)))
        lp, g = p.log_likelihood_gradient(reward=np.asarray(r))
        assert float(f(r)) == pytest.approx(lp, abs=1e-12)
        np.testing.assert_allclose(np.asarray(jax.grad(f)(r)), g, atol=1e-12)
        np.testing.assert_allclose(np.asarray(jax.jit(jax.grad(f))(r)), g, atol=1e-12)


def test_jax_mlp_reward_trains_by_the_chain_rule(jax, x64):
    import jax.numpy as jnp

    import rlsp.jax

    p = rlsp.Problem.by_name("room/default")
    f = rlsp.jax.log_likelihood(p)
    phi = jnp.asarray(p.features)
    key = jax.random.PRNGKey(0)
    k1, k2 = jax.random.split(key)
    w = {"a": 0.3 * jax.random.normal(k1, (phi.shape[1], 6)), "b": 0.3 * jax.random.normal(k2, (6,))}

    def loss(w):
        return f(jnp.tanh(phi @ w["a"]) @ w["b"])

    grad = jax.grad(loss)(w)
    eps = 1e-6
    for name, i in [("a", (1, 2)), ("b", (3,))]:
        up = {k: v for k, v in w.items()}
        down = {k: v for k, v in w.items()}
        up[name] = up[name].at[i].add(eps)
        down[name] = down[name].at[i].add(-eps)
        fd = (float(loss(up)) - float(loss(down))) / (2 * eps)
        assert abs(fd - float(grad[name][i])) < 1e-6 * (1 + abs(fd))


def test_jax_bridge_refuses_a_wrong_shape(jax):
    import jax.numpy as jnp

    import rlsp.jax

    p = rlsp.Problem.by_name("room/default")
    with pytest.raises(rlsp.InvalidInputError, match="reward must be"):
        rlsp.jax.log_likelihood(p)(jnp.zeros(3))
    nan = jnp.full(p.mdp.n_states, jnp.nan)
    with pytest.raises(rlsp.InvalidInputError, match="the reward must be finite"):
        rlsp.jax.log_likelihood(p)(nan)
    with pytest.raises(rlsp.InvalidInputError, match="the reward must be finite"):
        jax.grad(rlsp.jax.log_likelihood(p))(nan)


# The PyTorch bridge, where PyTorch is installed (optional).


def test_torch_bridge_gradient_is_the_adjoint_gradient(rng):
    torch = pytest.importorskip("torch")
    import rlsp.torch

    for p in problems(rng):
        r = torch.tensor(np.sin(np.arange(p.mdp.n_states)), dtype=torch.float64, requires_grad=True)
        out = rlsp.torch.log_likelihood(p, r)
        out.backward()
        lp, g = p.log_likelihood_gradient(reward=r.detach().numpy())
        assert float(out.detach()) == pytest.approx(lp, abs=1e-12)
        np.testing.assert_allclose(r.grad.numpy(), g, atol=1e-12)


def test_torch_bridge_trains_a_network_and_refuses_a_wrong_shape():
    torch = pytest.importorskip("torch")
    import rlsp.torch

    p = rlsp.Problem.by_name("room/default")
    torch.manual_seed(0)
    net = torch.nn.Sequential(torch.nn.Linear(p.mdp.n_features, 6), torch.nn.Tanh(), torch.nn.Linear(6, 1)).double()
    phi = torch.as_tensor(p.features)
    loss = lambda: rlsp.torch.log_likelihood(p, net(phi).squeeze(-1))  # noqa: E731
    loss().backward()
    weight = net[0].weight
    analytic = float(weight.grad[1, 2])
    eps = 1e-6
    with torch.no_grad():
        weight[1, 2] += eps
        up = float(loss())
        weight[1, 2] -= 2 * eps
        down = float(loss())
        weight[1, 2] += eps
    fd = (up - down) / (2 * eps)
    assert abs(fd - analytic) < 1e-6 * (1 + abs(fd))
    with pytest.raises(rlsp.InvalidInputError, match="reward must be"):
        rlsp.torch.log_likelihood(p, torch.zeros(3, dtype=torch.float64))
