"""Rewards as people write them, from Python: dicts by feature name, the
command line's text, and evaluate(theta=...)."""

import numpy as np
import pytest
import rlsp

from test_validation import raises_invalid


def test_theta_by_name_text_and_array_agree():
    p = rlsp.Problem.by_name("room/default")
    array = p.log_likelihood_gradient(np.array([-1.0, 0.0, 1.0, 0.0]))
    for theta in [{"broken_vases": -1, "at_goal(0,1)": 1}, "broken_vases=-1,at_goal(0,1)=1", "-1,0,1,0", "true"]:
        ll, grad = p.log_likelihood_gradient(theta)
        assert ll == array[0]
        np.testing.assert_array_equal(grad, array[1])
    np.testing.assert_array_equal(p.log_likelihood_gradient("spec")[1],
                                  p.log_likelihood_gradient(p.theta_spec)[1])


@pytest.mark.parametrize("name", rlsp.PROBLEM_NAMES)
def test_the_true_reward_scores_one(name):
    p = rlsp.Problem.by_name(name)
    e = p.evaluate(theta="true")
    assert e.method == "theta" and e.score == 1.0


def test_a_saved_theta_alice_scores_as_rlsp():
    p = rlsp.Problem.by_name("room/default")
    alice = p.infer().theta
    live = p.evaluate(method="rlsp")
    given = p.evaluate(theta=p.theta_spec + alice)
    assert given.score == live.score
    np.testing.assert_array_equal(given.theta, live.theta)


def test_bad_thetas_raise():
    p = rlsp.Problem.by_name("room/default")
    raises_invalid(r"theta `broken_vase` is not a feature \(did you mean `broken_vases`\?\)",
                   p.log_likelihood, {"broken_vase": 1.0})
    raises_invalid(r"theta: the dict is empty", p.log_likelihood, {})
    raises_invalid(r"theta: the value of `broken_vases` must be a number", p.log_likelihood, {"broken_vases": "x"})
    raises_invalid(r"theta is empty", p.log_likelihood, "")
    raises_invalid(r"method= applies to choosing a reward, not with theta=; drop it", p.evaluate, method="spec", theta="true")
    raises_invalid(r'method="theta" scores a given reward: pass theta=', p.evaluate, method="theta")
