"""Problem.horizon_evidence: one pass gives log p(s_0 | theta, H) for every H,
equal to separate log_likelihood calls."""

import numpy as np
import pytest
import rlsp

from test_validation import raises_invalid


@pytest.mark.parametrize("name", ["room/default", "train/default", "batteries/easy"])
@pytest.mark.parametrize("start", [None, "uniform"])
def test_evidence_equals_one_run_per_horizon(name, start):
    p = rlsp.Problem.by_name(name)
    e = p.horizon_evidence("true", 15, start=start)
    assert e.shape == (16,)
    for h, x in enumerate(e):
        try:
            y = p.log_likelihood("true", start=start, horizon=h)
        except rlsp.InferenceError:
            y = -np.inf
        assert x == pytest.approx(y, rel=1e-9, abs=1e-9) if np.isfinite(y) else x == -np.inf, (h, x, y)


def test_bad_horizons_raise():
    p = rlsp.Problem.by_name("room/default")
    err = raises_invalid(r"max_horizon= must be a non-negative whole number at most 100000, got -1", p.horizon_evidence, "true", -1)
    assert err.option == "max_horizon"
