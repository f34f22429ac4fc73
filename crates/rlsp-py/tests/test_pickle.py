"""TabularMdp and Problem pickle (so multiprocessing, Dask and Ray can ship
them) and compute the same numbers after the round trip."""

import pickle

import numpy as np
import pytest
import rlsp

from conftest import ROOT, random_dense


def same_numbers(a, b, theta, **kwargs):
    la, ga = a.log_likelihood_gradient(theta, **kwargs)
    lb, gb = b.log_likelihood_gradient(theta, **kwargs)
    assert la == lb
    np.testing.assert_array_equal(ga, gb)


def test_mdp_round_trips(rng):
    p, features = random_dense(rng, 6, 3, 2)
    for noop in (None, 1):
        mdp = rlsp.TabularMdp(p, features, feature_names=["u", "v"], noop=noop)
        back = pickle.loads(pickle.dumps(mdp))
        assert (back.transitions != mdp.transitions).nnz == 0
        np.testing.assert_array_equal(back.features, mdp.features)
        assert (back.feature_names, back.noop, back.n_actions) == (["u", "v"], noop, 3)


@pytest.mark.parametrize("start", ["known", "uniform", "distribution"])
def test_custom_problems_round_trip(rng, start):
    p, features = random_dense(rng, 6, 2, 2)
    mdp = rlsp.TabularMdp(p, features, noop=0)
    initial = {"known": 4, "uniform": None, "distribution": np.full(6, 1 / 6)}[start]
    problem = rlsp.Problem(mdp, 2, 3, np.array([0.5, 0.0]), theta_true=np.array([1.0, -1.0]),
                           initial_state=initial, temperature=0.8, name="mine")
    back = pickle.loads(pickle.dumps(problem))
    assert (back.name, back.horizon, back.temperature, back.initial_state) == ("mine", 3, 0.8, problem.initial_state)
    np.testing.assert_array_equal(back.start, problem.start)
    np.testing.assert_array_equal(back.theta_true, problem.theta_true)
    same_numbers(problem, back, np.array([0.2, -0.4]))
    assert back.evaluate(method="spec").score == problem.evaluate(method="spec").score


def test_built_in_and_file_problems_round_trip(tmp_path):
    named = rlsp.Problem.by_name("train/default")
    text = (ROOT / "problems" / "two-vases.toml").read_text()
    path = tmp_path / "copy.toml"
    path.write_text(text)
    from_file = rlsp.Problem.from_file(path)
    data = pickle.dumps(from_file)
    path.unlink()  # the pickle carries the file's text, not its path
    for a, b in ((named, pickle.loads(pickle.dumps(named))), (from_file, pickle.loads(data))):
        assert a.name == b.name
        same_numbers(a, b, a.theta_true)


def test_a_results_count_is_a_count_not_the_option_of_its_name():
    # A result's `steps` is how many steps ran (0 is a run), not the
    # `steps=` option (at least 1): rebuilding takes any count and refuses
    # only what is no count.
    r = rlsp.Problem.by_name("room/default").infer()
    cls, fields = r.__reduce__()
    rebuilt = cls(fields[0], fields[1], 0, *fields[3:])
    assert rebuilt.steps == 0
    assert pickle.loads(pickle.dumps(rebuilt)).steps == 0
    for bad in (-1, 2**64, "many"):
        with pytest.raises(rlsp.InvalidInputError, match="steps"):
            cls(fields[0], fields[1], bad, *fields[3:])
