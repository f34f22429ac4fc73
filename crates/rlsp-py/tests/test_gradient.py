"""The exact gradient against central finite differences computed here, in
Python, on random MDPs built in numpy."""

import numpy as np
import pytest
import rlsp

from conftest import random_dense


def central_differences(f, x, eps=1e-6):
    g = np.zeros_like(x)
    for i in range(len(x)):
        up, down = x.copy(), x.copy()
        up[i] += eps
        down[i] -= eps
        g[i] = (f(up) - f(down)) / (2 * eps)
    return g


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("start", ["known", "uniform", "distribution"])
def test_gradient_matches_finite_differences(seed, start):
    rng = np.random.default_rng(seed)
    n_states, n_actions, n_features = 9, 3, 4
    p, features = random_dense(rng, n_states, n_actions, n_features)
    mdp = rlsp.TabularMdp(p, features, noop=0)
    problem = rlsp.Problem(mdp, observed_state=int(rng.integers(n_states)), horizon=5,
                           theta_spec=np.zeros(n_features), initial_state=int(rng.integers(n_states)))
    kwargs = {}
    if start == "uniform":
        kwargs["start"] = "uniform"
    elif start == "distribution":
        d = rng.random(n_states)
        kwargs["start"] = d / d.sum()
    temperature = [0.5, 1.0, 2.0][seed % 3]
    theta = rng.normal(size=n_features)
    log_p, grad = problem.log_likelihood_gradient(theta, temperature=temperature, **kwargs)
    assert log_p == pytest.approx(problem.log_likelihood(theta, temperature=temperature, **kwargs), abs=1e-12)
    fd = central_differences(lambda t: problem.log_likelihood(t, temperature=temperature, **kwargs), theta)
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-7)
    # The paper's dynamic program agrees with the adjoint pass.
    log_p_dp, grad_dp = problem.log_likelihood_gradient(theta, temperature=temperature, algorithm="dp", **kwargs)
    assert log_p_dp == pytest.approx(log_p, abs=1e-10)
    np.testing.assert_allclose(grad_dp, grad, rtol=1e-9, atol=1e-12)


def test_likelihood_is_a_distribution_over_observed_states(rng):
    """Summed over every possible s_0, p(s_0 | theta) is 1."""
    p, features = random_dense(rng, 7, 2, 3)
    mdp = rlsp.TabularMdp(p, features)
    theta = rng.normal(size=3)
    total = 0.0
    for s0 in range(7):
        problem = rlsp.Problem(mdp, observed_state=s0, horizon=4, theta_spec=np.zeros(3), initial_state=1)
        try:
            total += np.exp(problem.log_likelihood(theta))
        except rlsp.InferenceError:
            pass
    assert total == pytest.approx(1.0, abs=1e-12)


def test_horizon_and_temperature_override_the_problem(rng):
    p, features = random_dense(rng, 6, 2, 2)
    mdp = rlsp.TabularMdp(p, features)
    a = rlsp.Problem(mdp, observed_state=3, horizon=4, theta_spec=np.zeros(2), temperature=0.7)
    b = rlsp.Problem(mdp, observed_state=3, horizon=2, theta_spec=np.zeros(2))
    theta = np.array([0.3, -0.2])
    assert a.log_likelihood(theta) == b.log_likelihood(theta, horizon=4, temperature=0.7)
    assert a.log_likelihood(theta, horizon=2, temperature=1.0) == b.log_likelihood(theta)
