"""Every documented validation error raises the documented exception with a
one-line message naming what is wrong; no input reaches a Rust panic."""

import numpy as np
import pytest
import rlsp
import scipy.sparse as sp

from conftest import ROOT


def identity_mdp(n=3):
    p = np.zeros((n, 2, n))
    p[:, 0, :] = np.eye(n)
    p[:, 1, :] = np.roll(np.eye(n), 1, axis=1)
    return p


def negative_entry_mdp():
    # Row (0, 0) sums to 1 but holds a negative probability.
    p = identity_mdp()
    p[0, 0, :] = [1.5, -0.5, 0.0]
    return p


def raises_invalid(match, f, *args, **kwargs):
    with pytest.raises(rlsp.InvalidInputError, match=match) as info:
        f(*args, **kwargs)
    err = info.value
    assert isinstance(err, ValueError) and isinstance(err, rlsp.RlspError)
    assert "\n" not in str(err)
    return err


@pytest.mark.parametrize(
    "transitions, features, match",
    [
        (np.zeros((3, 2)), np.eye(3), r"dense transitions must be an \[S, A, S\] array .* got shape \[3, 2\]"),
        (np.ones((3, 2, 4)) / 4, np.eye(3), r"\[S, A, S\] with the same S twice"),
        (np.ones((3,)), np.eye(3), r"dense transitions must be an \[S, A, S\] array"),
        (identity_mdp() * 0.9, np.eye(3), r"P\(\. \| s = 0, a = 0\) sums to 0\.9"),
        (negative_entry_mdp(), np.eye(3), r"state 0 action 0 has probability -0\.5 for successor 1"),
        (np.where(identity_mdp() == 1, np.nan, 0.0), np.eye(3), r"probability NaN"),
        (identity_mdp(), np.eye(4), r"features must be an \[S, F\] array with S = 3"),
        (identity_mdp(), np.array([[np.inf], [0.0], [0.0]]), r"feature 0 of state 0 is inf"),
        (np.array([[0, 1], [1, 3], [2, 0]]), np.eye(3), r"state 1 action 1 leads to 3"),
        (np.array([[0, 1], [1, -1], [2, 0]]), np.eye(3), r"holds -1, which is not a state"),
        (sp.csr_matrix(np.ones((5, 3)) / 3), np.eye(3), r"sparse transitions must be \[S\*A, S\]"),
        (sp.csr_matrix(identity_mdp().reshape(6, 3) * 2), np.eye(3), r"sums to 2"),
        ("not an array", np.eye(3), r"transitions must be an array of numbers"),
    ],
)
def test_bad_mdps_raise_invalid_input(transitions, features, match):
    raises_invalid(match, rlsp.TabularMdp, transitions, features)


def test_other_array_kinds():
    # Fortran order, float32 and int32 are converted; uint64 beyond int64 is refused.
    p = identity_mdp()
    a = rlsp.TabularMdp(np.asfortranarray(p), np.asfortranarray(np.eye(3)))
    b = rlsp.TabularMdp(p.astype(np.float32), np.eye(3, dtype=np.float32))
    c = rlsp.TabularMdp(np.array([[0, 1], [1, 2], [2, 0]], dtype=np.int32), np.eye(3))
    assert (a.transitions != b.transitions).nnz == 0 and (a.transitions != c.transitions).nnz == 0
    raises_invalid(r"index 9223372036854775808 is far beyond any state",
                   rlsp.TabularMdp, np.array([[0, 1], [1, 2], [2, 2**63]], dtype=np.uint64), np.eye(3))
    raises_invalid(r"need at least one state and one action, got 0 states and 0 actions", rlsp.TabularMdp, np.zeros((0, 0, 0)), np.zeros((0, 0)))
    raises_invalid(r"from_seals needs a seals tabular environment", rlsp.TabularMdp.from_seals, 42)


def test_bad_noop_and_names():
    raises_invalid(r"no-op action 2 is not one of the 2 actions", rlsp.TabularMdp, identity_mdp(), np.eye(3), noop=2)
    raises_invalid(r"feature_names has 2 names but features has 3 columns",
                   rlsp.TabularMdp, identity_mdp(), np.eye(3), feature_names=["a", "b"])


def test_bad_problem_arguments():
    mdp = rlsp.TabularMdp(identity_mdp(), np.eye(3))
    raises_invalid(r"observed state 3 is not a state \(the MDP has 3 states\)",
                   rlsp.Problem, mdp, 3, 2, np.zeros(3))
    raises_invalid(r"initial state 5 is not a state", rlsp.Problem, mdp, 0, 2, np.zeros(3), initial_state=5)
    raises_invalid(r"theta has 2 entries but the problem has 3 features \(f0, f1, f2\)",
                   rlsp.Problem, mdp, 0, 2, np.zeros(2))
    raises_invalid(r"theta_spec must be a 1-D array", rlsp.Problem, mdp, 0, 2, np.zeros((3, 1)))
    raises_invalid(r"must be finite, got NaN", rlsp.Problem, mdp, 0, 2, np.array([0.0, np.nan, 0.0]))
    err = raises_invalid(r"temperature= must be positive", rlsp.Problem, mdp, 0, 2, np.zeros(3), temperature=0.0)
    assert err.option == "temperature"
    raises_invalid(r"initial distribution .* sums to 2", rlsp.Problem, mdp, 0, 2, np.zeros(3),
                   initial_state=np.array([1.0, 1.0, 0.0]))
    raises_invalid(r"entry -1 is not a probability", rlsp.Problem, mdp, 0, 2, np.zeros(3),
                   initial_state=np.array([2.0, -1.0, 0.0]))
    raises_invalid(r"observed_state must be a non-negative whole number, got -1", rlsp.Problem, mdp, -1, 2, np.zeros(3))
    raises_invalid(r"initial_state must be a non-negative whole number, got -2",
                   rlsp.Problem, mdp, 0, 2, np.zeros(3), initial_state=-2)
    raises_invalid(r"horizon= must be a non-negative whole number at most 100000, got -3", rlsp.Problem, mdp, 0, -3, np.zeros(3))
    raises_invalid(r"noop must be a non-negative whole number, got -1", rlsp.TabularMdp, identity_mdp(), np.eye(3), noop=-1)


def test_bad_computation_arguments():
    mdp = rlsp.TabularMdp(identity_mdp(), np.eye(3))
    problem = rlsp.Problem(mdp, 1, 2, np.zeros(3))
    raises_invalid(r"theta has 4 entries", problem.log_likelihood, np.zeros(4))
    raises_invalid(r"theta has 2 entries", problem.log_likelihood_gradient, np.zeros(2))
    raises_invalid(r"has no known initial state", problem.log_likelihood, np.zeros(3), start="known")
    raises_invalid(r'start= must be one of known, uniform, got "sometimes"', problem.log_likelihood, np.zeros(3), start="sometimes")
    raises_invalid(r"distribution over 3 states: it has 2 entries", problem.log_likelihood, np.zeros(3),
                   start=np.array([0.5, 0.5]))
    raises_invalid(r'algorithm must be "adjoint" or "dp"', problem.log_likelihood_gradient, np.zeros(3), algorithm="fd")
    raises_invalid(r"learning_rate= must be positive and finite, got -1", problem.infer, learning_rate=-1.0)
    raises_invalid(r'prior= must be one of gaussian, laplace, none, got "flat"', problem.infer, prior="flat")
    raises_invalid(r"burn_in= must be less than the samples \(10\) so that some are kept, got 10", problem.sample, samples=10, burn_in=10)
    raises_invalid(r'method= must be one of spec, deviation, reachability, aup, rlsp, got "mcmc"', problem.evaluate, method="mcmc")
    raises_invalid(r"has no true reward theta_true", problem.evaluate, method="spec")
    raises_invalid(r"is a tabular MDP and has no picture", problem.render, 0)
    raises_invalid(r"state 7 is not a state", problem.render, 7)
    raises_invalid(r"state must be a non-negative whole number, got -1", problem.render, -1)
    raises_invalid(r"steps= must be a whole number between 1 and 1000000, got -5", problem.infer, steps=-5)
    raises_invalid(r"steps= must be a whole number between 1 and 1000000, got 0", problem.infer, steps=0)
    raises_invalid(r"seed= must be a non-negative whole number below 2\*\*64, got -1", problem.sample, seed=-1)
    raises_invalid(r"horizon= must be a non-negative whole number at most 100000, got -1", problem.log_likelihood, np.zeros(3), horizon=-1)
    raises_invalid(r"horizon= must be a non-negative whole number at most 100000", problem.log_likelihood, np.zeros(3), horizon=10**9)
    raises_invalid(r"temperature must be positive for soft value iteration",
                   mdp.soft_value_iteration, np.zeros(3), 2, temperature=0.0)
    raises_invalid(r"reward must be \[S\] = \[3\]", mdp.hard_value_iteration, np.zeros(4), 2)


def test_methods_that_need_a_noop_say_so():
    mdp = rlsp.TabularMdp(identity_mdp(), np.eye(3))
    problem = rlsp.Problem(mdp, 1, 2, np.zeros(3), theta_true=np.array([0.0, 1.0, 0.0]), initial_state=0)
    raises_invalid(r"relative reachability compares with doing nothing, and this MDP has no no-op action",
                   problem.evaluate, method="reachability")
    # Deviation does not need one. Staying at s_0 = 1 is what the penalty
    # asks for and also the best the true reward allows.
    assert problem.evaluate(method="deviation").score == 1.0


def test_unreachable_observed_states_raise_inference_error():
    mdp = rlsp.TabularMdp(identity_mdp(), np.eye(3))
    problem = rlsp.Problem(mdp, 2, 1, np.zeros(3), initial_state=0)
    with pytest.raises(rlsp.InferenceError, match=r"s_0 is unreachable from the start distribution in 1 steps"):
        problem.log_likelihood(np.zeros(3))
    assert not isinstance(rlsp.InferenceError("x"), ValueError)


def test_unknown_problems_and_bad_files():
    raises_invalid(r"unknown problem `room/defualt` \(did you mean `room/default`\?\); valid names: room/default", rlsp.Problem.by_name, "room/defualt")
    with pytest.raises(rlsp.ProblemFileError, match=r"cannot read problem file .*missing\.toml: No such file"):
        rlsp.Problem.from_file(ROOT / "problems" / "missing.toml")


def test_problem_file_errors_name_the_line(tmp_path):
    text = (ROOT / "problems" / "room-default.toml").read_text().replace("horizon = 6", "horizon = -6")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    err = raises_invalid(r"bad\.toml:\d+:\d+: horizon must be a non-negative whole number, got -6",
                         rlsp.Problem.from_file, path)
    assert isinstance(err, rlsp.ProblemFileError)


def test_rows_that_only_look_deterministic_are_refused():
    p = np.zeros((2, 1, 2))
    p[0, 0, :] = 1.0  # row 0 sums to 2, row 1 is empty
    raises_invalid(r"sums to 2", rlsp.TabularMdp, p, np.eye(2))


def test_soft_policies_sum_to_one_at_tiny_temperatures():
    mdp = rlsp.TabularMdp(np.array([[0, 0]]), np.ones((1, 1)))
    _, policy = mdp.soft_value_iteration(np.array([100.0]), 1, temperature=1e-14)
    np.testing.assert_allclose(policy.sum(axis=2), 1.0, rtol=1e-12)
    raises_invalid(r"at least 1e-300", mdp.soft_value_iteration, np.array([1.0]), 1, temperature=1e-320)


def test_scores_need_a_positive_best_return():
    m = rlsp.TabularMdp(np.array([[1, 0], [2, 1], [2, 2]]), np.eye(3), noop=1)
    p = rlsp.Problem(m, 0, 2, np.array([0, 0, 1.0]), theta_true=np.array([-0.1, -0.1, -1.0]))
    raises_invalid(r"meaningful only when best > 0", p.evaluate, method="spec", living_reward=0, robot_horizon=5)
    # pi_spec walks 0 -> 1 -> 2 and stays: 5 - 0.1 - 0.1 - 3 = 1.8; staying
    # at 0 earns 5 (1 - 0.1) = 4.5.
    e = p.evaluate(method="spec", living_reward=1.0, robot_horizon=5)
    assert (e.achieved, e.best, e.score) == pytest.approx((1.8, 4.5, 0.4), abs=1e-12)


def test_unbounded_files_are_refused():
    with pytest.raises(rlsp.ProblemFileError, match=r"more than the limit of 1048576 bytes"):
        rlsp.Problem.from_file("/dev/zero")


def test_evaluate_checks_every_argument():
    p = rlsp.Problem.by_name("room/default")
    raises_invalid(r'inference= must be one of gradient-ascent, sampling, nuts, laplace, got "mcmc"', p.evaluate, method="spec", inference="mcmc")
    raises_invalid(r'prior= must be one of gaussian, laplace, none, got "flat"', p.evaluate, method="spec", prior="flat")
