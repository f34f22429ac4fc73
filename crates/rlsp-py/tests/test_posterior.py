"""Problem.nuts, Problem.laplace and Problem.conflicts: the library's NUTS,
Laplace approximation and conflict report, with the command line's numbers
and errors."""

import numpy as np
import pytest
import rlsp

from test_validation import raises_invalid


def test_nuts_converges_on_room():
    p = rlsp.Problem.by_name("room/default")
    s = p.nuts()
    assert s.draws.shape == (4, 1000, 4)
    assert s.quantiles.shape == (4, 3)
    assert s.tree_depths.shape == (4, 1000)
    assert np.all(s.rhat < 1.01)
    assert np.all(s.ess_bulk >= 400)
    assert np.allclose(s.mean, s.draws.reshape(-1, 4).mean(axis=0))
    assert np.all(s.quantiles[:, 0] < s.quantiles[:, 2])
    assert len(s.divergences) == 4
    assert s.gradient_evaluations > 8000


def test_nuts_is_seeded():
    p = rlsp.Problem.by_name("room/default")
    a = p.nuts(draws=100, tune=100, seed=3)
    b = p.nuts(draws=100, tune=100, seed=3)
    c = p.nuts(draws=100, tune=100, seed=4)
    assert np.array_equal(a.draws, b.draws)
    assert not np.array_equal(a.draws, c.draws)


def test_laplace_mean_is_the_map():
    p = rlsp.Problem.by_name("room/default")
    a = p.laplace(init="zero", steps=5000, tolerance=1e-9)
    mode = p.infer(init="zero", steps=5000, tolerance=1e-9).theta
    assert np.array_equal(a.mean, mode)
    assert np.allclose(-a.hessian @ a.covariance, np.eye(4), atol=1e-9)
    assert np.allclose(np.diag(a.correlations), 1.0)
    assert a.log_evidence < 0


def test_conflicts_report():
    p = rlsp.Problem.by_name("room/default")
    r = p.conflicts(method="laplace")
    assert r["confidence"] == 0.9
    names = [f["feature"] for f in r["features"]]
    assert names == p.feature_names
    for f, spec in zip(r["features"], p.theta_spec):
        assert (f["p_opposite"] is None) == (spec == 0)
        assert f["verdict"] in ("conflict", "agrees", "learned", "uncertain")
        assert f["lower"] < f["mean"] < f["upper"]
    assert 0.0 <= r["plan"]["stays_optimal"] <= 1.0
    assert r["plan"]["expected_regret"] >= 0.0


def test_bad_input_raises_typed_errors():
    p = rlsp.Problem.by_name("room/default")
    raises_invalid(r"draws= must be a whole number between 1 and 10000000, got 0", p.nuts, draws=0)
    raises_invalid(r"chains= must be a whole number between 1 and 256, got 0", p.nuts, chains=0)
    raises_invalid(r"chains= must be a whole number between 1 and 256, got 257", p.nuts, chains=257)
    for c in (0.5, 1.0, 0.3):
        raises_invalid(r"confidence= must be strictly between 0.5 and 1", p.conflicts, confidence=c)
    raises_invalid(r'method= must be one of nuts, laplace, sampling, got "mh"', p.conflicts, method="mh")



def test_conflicts_is_a_typed_result_that_pickles():
    import pickle

    p = rlsp.Problem.by_name("room/default")
    r = p.conflicts(method="laplace")
    assert isinstance(r, rlsp.ConflictReport)
    assert all(isinstance(f, rlsp.FeatureConflict) for f in r.features)
    assert isinstance(r.plan, rlsp.PlanCheck)
    assert [f.feature for f in r.features] == p.feature_names
    # The typed fields and the dict of `rlsp conflicts --json` agree.
    d = r.to_dict()
    assert d["plan"]["stays_optimal"] == r.plan.stays_optimal
    assert [f["verdict"] for f in d["features"]] == [f.verdict for f in r.features]
    back = pickle.loads(pickle.dumps(r))
    assert back.to_dict() == d
    with pytest.raises(KeyError):
        r["no such key"]
