"""Problem.posterior_marginals and Problem.most_likely_past: what the
observation says about Alice's past."""

import numpy as np
import pytest
import rlsp

from test_validation import raises_invalid


def test_marginals_are_distributions_that_end_at_s0():
    p = rlsp.Problem.by_name("room/default")
    m = p.posterior_marginals("true")
    assert m.shape == (p.horizon + 1, p.mdp.n_states)
    np.testing.assert_allclose(m.sum(axis=1), 1.0, atol=1e-12)
    assert m[-1, p.observed_state] == pytest.approx(1.0, abs=1e-12)
    # With a known start, row 0 is the point mass on it.
    assert m[0, p.initial_state] == pytest.approx(1.0, abs=1e-12)
    uniform = p.posterior_marginals("true", start="uniform")
    assert (uniform[0] > 0).sum() > 1


def test_the_most_likely_past_walks_from_the_start_to_s0():
    p = rlsp.Problem.by_name("room/default")
    states, actions, log_p = p.most_likely_past("true")
    assert states.shape == (p.horizon + 1,) and actions.shape == (p.horizon,)
    assert states[0] == p.initial_state and states[-1] == p.observed_state
    # Its probability is at most the total probability of reaching s_0.
    assert log_p <= p.log_likelihood("true") + 1e-12


def test_the_start_posterior_is_row_0_of_the_marginals_sorted(rlsp_binary):
    import json
    import subprocess
    p = rlsp.Problem.by_name("apples/default")
    row = p.posterior_marginals("true", start="uniform")[0]
    states, probs = p.start_posterior("true", top=7, start="uniform")
    assert states.shape == probs.shape == (7,)
    np.testing.assert_allclose(probs, row[states], rtol=0, atol=0)
    assert np.all(np.diff(probs) <= 0)
    assert probs[0] == row.max()
    # The command line lists the same starts.
    out = subprocess.run([str(rlsp_binary), "explain", "apples/default", "--theta", "true",
                          "--start", "uniform", "--top", "7", "--json"],
                         check=True, capture_output=True, text=True)
    listed = json.loads(out.stdout)["start_posterior"]
    assert [e["state"] for e in listed] == states.tolist()
    raises_invalid(r"top= must be a whole number between 1 and 1048576", p.start_posterior, "true", top=0)


def test_an_unreachable_observation_raises():
    p = rlsp.Problem.by_name("room/default")
    with pytest.raises(rlsp.InferenceError):
        p.posterior_marginals("true", horizon=1)
    with pytest.raises(rlsp.InferenceError):
        p.most_likely_past("true", horizon=1)


@pytest.mark.parametrize("name", ["room/default", "apples/default", "batteries/hard"])
def test_feature_counts_add_up_to_the_gradient(name):
    p = rlsp.Problem.by_name(name)
    c = p.feature_counts("true", start="uniform")
    _, grad = p.log_likelihood_gradient("true", start="uniform")
    np.testing.assert_allclose(c["past"] - c["free"] + c["correction"], grad, rtol=1e-8, atol=1e-10)
    if p.mdp.is_deterministic:
        np.testing.assert_allclose(c["correction"], 0.0, atol=1e-10)


def test_choose_horizon_matches_the_command_line(rlsp_binary):
    import json
    import subprocess
    p = rlsp.Problem.by_name("batteries/hard")
    h, evidence = p.choose_horizon(20)
    assert evidence.shape == (20,)
    assert evidence[h - 1] == np.nanmax(evidence)
    out = subprocess.run([str(rlsp_binary), "infer", "batteries/hard", "--horizon", "auto", "--json"],
                         check=True, capture_output=True, text=True)
    assert json.loads(out.stdout)["settings"]["horizon"] == h
    raises_invalid(r"choosing the horizon needs the Gaussian prior", p.choose_horizon, 5, prior="none")


def test_choose_horizon_searches_as_the_command_line_by_default():
    # room/far-vase's H_A is 4: the search runs up to max(2 * 4, 20) = 20.
    p = rlsp.Problem.by_name("room/far-vase")
    h, evidence = p.choose_horizon()
    assert evidence.shape == (20,)
    assert (h, evidence[h - 1]) == (p.choose_horizon(20)[0], np.nanmax(evidence))
