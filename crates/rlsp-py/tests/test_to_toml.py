"""Problem.to_toml writes a problem file that builds exactly the same
problem, read back by Problem.from_file and Problem.from_toml."""

import numpy as np
import pytest
import rlsp

from conftest import ROOT

NAMES = list(rlsp.PROBLEM_NAMES) + ["room/grid-6-2", "apples/grid-4-2", "room/grid-5-1-onehot"]


def assert_same(a, b):
    assert a.kind == b.kind
    assert (a.transitions != b.transitions).nnz == 0
    np.testing.assert_array_equal(a.features, b.features)
    assert a.feature_names == b.feature_names
    assert (a.name, a.initial_state, a.observed_state, a.horizon, a.temperature) == (
        b.name, b.initial_state, b.observed_state, b.horizon, b.temperature)
    np.testing.assert_array_equal(a.theta_spec, b.theta_spec)
    np.testing.assert_array_equal(a.theta_true, b.theta_true)


@pytest.mark.parametrize("name", NAMES)
def test_to_toml_builds_the_same_problem(name, tmp_path):
    p = rlsp.Problem.by_name(name)
    text = p.to_toml()
    path = tmp_path / "written.toml"
    path.write_text(text)
    assert_same(rlsp.Problem.from_file(path), p)
    assert_same(rlsp.Problem.from_toml(text), p)
    assert rlsp.Problem.from_toml(text).to_toml() == text


def test_goal_names_are_kept():
    p = rlsp.Problem.from_file(ROOT / "problems" / "two-vases.toml")
    text = p.to_toml()
    assert 'goals = ["door", "window"]' in text
    assert_same(rlsp.Problem.from_toml(text), p)


def test_what_a_file_cannot_hold_raises():
    custom = rlsp.Problem(
        rlsp.Problem.by_name("room/default").mdp, observed_state=0, horizon=1,
        theta_spec=np.zeros(4), theta_true=np.zeros(4), initial_state=0)
    with pytest.raises(rlsp.InvalidInputError, match="cannot be written as a problem file: its world is a tabular MDP"):
        custom.to_toml()
    with pytest.raises(rlsp.ProblemFileError, match=r"^<toml>:1:8: "):
        rlsp.Problem.from_toml("kind = 3")
