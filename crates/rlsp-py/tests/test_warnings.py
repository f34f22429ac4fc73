"""Unconverged answers carry the command line's warnings."""

import rlsp


def test_a_stuck_chain_and_a_short_ascent_are_flagged():
    p = rlsp.Problem.by_name("room/default")
    stuck = p.sample(samples=500, burn_in=10, step_size=1e9)
    assert len(stuck.warnings) == 2
    assert stuck.warnings[0].startswith("effective sample size below 100 for 4 of 4 features")
    assert stuck.warnings[1].startswith("acceptance rate 0.0000 is below 0.1")
    short = p.infer(steps=2)
    assert len(short.warnings) == 1 and "step limit (2 steps)" in short.warnings[0]
    assert p.infer().warnings == []
