"""Attainable utility preservation and the impact baselines from Python:
``Problem.evaluate(method="aup", baseline=...)`` and ``rlsp.table1(methods=...)``
agree with the command line and behave as documented."""

import json
import subprocess

import numpy as np
import pytest
import rlsp

from test_validation import identity_mdp, raises_invalid


def test_aup_avoids_the_vase_and_cannot_harvest_apples():
    room = rlsp.Problem.by_name("room/default")
    e = room.evaluate(method="aup")
    assert e.method == "aup" and e.score >= 0.99
    apples = rlsp.Problem.by_name("apples/default")
    assert apples.evaluate(method="aup").score == apples.evaluate(method="spec").score


def test_table1_with_aup_equals_the_command_line(rlsp_binary):
    out = subprocess.run([str(rlsp_binary), "table1", "--methods", "aup,spec", "--json"],
                         check=True, capture_output=True, text=True)
    rows = rlsp.table1(methods=["aup", "spec"])
    assert rows == json.loads(out.stdout)["rows"]
    assert [r["method"] for r in rows[:2]] == ["spec", "aup"]
    assert len(rows) == 12


def test_the_baseline_decides_whether_the_far_vase_breaks():
    p = rlsp.Problem.by_name("room/far-vase")
    for method in ["reachability", "aup"]:
        assert p.evaluate(method=method, baseline="inaction").score >= 0.99
        assert p.evaluate(method=method, baseline="start").score >= 0.99
        assert p.evaluate(method=method, baseline="stepwise").score < 0.99
    assert p.evaluate(method="reachability").score == p.evaluate(method="reachability", baseline="inaction").score


def test_aup_is_deterministic_for_a_seed():
    p = rlsp.Problem.by_name("batteries/hard")
    a = p.evaluate(method="aup", auxiliary_seed=5)
    b = p.evaluate(method="aup", auxiliary_seed=5)
    assert a.score == b.score
    np.testing.assert_array_equal(a.policy, b.policy)
    features = p.evaluate(method="aup", auxiliary="features", auxiliary_discount=0.9)
    assert 0.0 <= features.score <= 1.0


def test_bad_impact_arguments_raise():
    p = rlsp.Problem.by_name("room/default")
    raises_invalid(r'baseline= must be one of start, inaction, stepwise, got "sideways"',
                   p.evaluate, method="aup", baseline="sideways")
    raises_invalid(r'baseline= applies to methods reachability and aup, not with method="spec"; drop it',
                   p.evaluate, method="spec", baseline="start")
    raises_invalid(r'auxiliary_seed= applies to method aup, not with method="reachability"',
                   p.evaluate, method="reachability", auxiliary_seed=3)
    raises_invalid(r'auxiliary= must be one of random, features, got "all"', p.evaluate, method="aup", auxiliary="all")
    raises_invalid(r'auxiliary_count= applies to random auxiliary rewards, not with auxiliary="features"', p.evaluate, method="aup", auxiliary="features",
                   auxiliary_count=3)
    raises_invalid(r"auxiliary_count= must be a whole number between 1 and 1048576, got 0", p.evaluate, method="aup", auxiliary_count=0)
    raises_invalid(r"auxiliary_count= must be a whole number between 1 and 1048576, got", p.evaluate, method="aup", auxiliary_count=2**56)
    raises_invalid(r"auxiliary_discount= must be in \(0, 0.999\], got 1", p.evaluate, method="aup", auxiliary_discount=1.0)
    raises_invalid(r"methods= must be a subset of spec,deviation,reachability,aup,rlsp, got `foo`", rlsp.table1, methods=["foo"])
    raises_invalid(r"methods= must be a list naming each method at most once, got `spec` twice", rlsp.table1, methods=["spec", "spec"])
    raises_invalid(r"methods= must be at least one method, got none", rlsp.table1, methods=[])
    for wrong in ("spec", 3):
        raises_invalid(r"methods= must be a list of method names, got", rlsp.table1, methods=wrong)


def test_aup_needs_a_noop_except_against_the_start():
    mdp = rlsp.TabularMdp(identity_mdp(), np.eye(3))
    problem = rlsp.Problem(mdp, 1, 2, np.zeros(3), theta_true=np.array([0.0, 1.0, 0.0]), initial_state=0)
    raises_invalid(r"attainable utility preservation compares with doing nothing", problem.evaluate, method="aup")
    assert problem.evaluate(method="aup", baseline="start").score == 1.0
    assert problem.evaluate(method="reachability", baseline="start").score == 1.0
