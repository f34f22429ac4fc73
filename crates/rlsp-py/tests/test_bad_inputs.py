"""Inputs that once crashed the interpreter, raised PanicException or were
taken silently: each now raises one exception of rlsp's hierarchy."""

import pickle

import numpy as np
import pytest
import rlsp


@pytest.fixture(scope="module")
def room():
    return rlsp.Problem.by_name("room/default")


def test_huge_robot_horizons_are_refused_before_allocating(room):
    # Once: "memory allocation of 232000000000 bytes failed", exit 134.
    with pytest.raises(rlsp.InvalidInputError, match=r"robot_horizon= must be a whole number between 1 and 100001") as info:
        room.evaluate(method="spec", robot_horizon=10**9)
    assert info.value.option == "robot_horizon"


def test_negative_penalty_weights_are_refused_as_the_cli_does(room):
    for method in ("deviation", "reachability", "aup"):
        with pytest.raises(rlsp.InvalidInputError, match="must be at least 0"):
            room.evaluate(method=method, weight=-1)
    # lambda of RLSP's additive combination may be negative.
    assert room.evaluate(method="rlsp", weight=-1, steps=2).score <= 1.0


def test_memory_budgets_must_be_sizes():
    before = rlsp.max_memory()
    for bad, match in ((0, "at least 1"), ("lots", "`lots` cannot be read"), ("0", "at least 1 byte"),
                       (True, "not a bool"), (-5, "give bytes")):
        with pytest.raises(rlsp.InvalidInputError, match=match):
            rlsp.set_max_memory(bad)
        with pytest.raises(rlsp.InvalidInputError):
            rlsp.memory_budget(bad)
    assert rlsp.max_memory() == before
    p = rlsp.Problem.by_name("room/default")
    with pytest.raises(rlsp.InvalidInputError, match="at least 1"):
        p.evaluate(method="spec", max_memory=0)


def test_theta_that_is_no_theta_says_so(room):
    # theta is optional now that reward= may replace it: None is "neither".
    with pytest.raises(rlsp.InvalidInputError, match=r"give theta \(reward weights \[F\]\) or reward="):
        room.log_likelihood(None)
    with pytest.raises(rlsp.InvalidInputError, match="`hello` is not a number"):
        room.log_likelihood("hello")


def test_complex_and_string_arrays_are_refused():
    p = np.zeros((3, 2, 3))
    p[:, :, 0] = 1.0
    with pytest.raises(rlsp.InvalidInputError, match="complex"):
        rlsp.TabularMdp(p.astype(complex), np.eye(3))
    with pytest.raises(rlsp.InvalidInputError, match="complex"):
        rlsp.TabularMdp(p, np.eye(3).astype(complex))
    with pytest.raises(rlsp.InvalidInputError, match="dtype"):
        rlsp.TabularMdp(p, np.eye(3).astype(str))


def test_duplicate_feature_names_are_refused():
    p = np.zeros((3, 2, 3))
    p[:, :, 0] = 1.0
    with pytest.raises(rlsp.InvalidInputError, match="features 0 and 1 are both `a`"):
        rlsp.TabularMdp(p, np.eye(3), feature_names=["a", "a", "b"])


def test_one_draw_per_chain_is_no_panic(room):
    s = room.nuts(draws=1, tune=20, chains=2)
    assert np.isnan(s.rhat).all()
    r = room.conflicts(draws=1, tune=20, chains=2)
    assert r["plan"]["samples"] == 2


def test_results_pickle(room):
    results = [
        room.infer(steps=3),
        room.sample(samples=50, burn_in=5),
        room.evaluate(method="spec"),
        room.evaluate(method="rlsp", steps=3),
        room.nuts(draws=20, tune=20, chains=2),
        room.laplace(),
    ]
    for r in results:
        back = pickle.loads(pickle.dumps(r))
        assert type(back) is type(r)
        assert repr(back) == repr(r)
        for name in dir(r):
            if name.startswith("_"):
                continue
            a, b = getattr(r, name), getattr(back, name)
            if isinstance(a, np.ndarray):
                np.testing.assert_array_equal(a, b)
            else:
                assert a == b, name


def test_progress_is_shown_on_stderr_when_asked(room, capfd):
    room.nuts(draws=50, tune=50, chains=2)
    assert capfd.readouterr().err == ""
    room.nuts(draws=50, tune=50, chains=2, progress=True)
    err = capfd.readouterr().err
    assert "nuts draws" in err and "200/200" in err, err
    room.conflicts(draws=20, tune=20, chains=2, progress=True)
    assert "plan check" in capfd.readouterr().err
    room.evaluate(method="rlsp", steps=5, progress=True)
    assert "gradient ascent" in capfd.readouterr().err


def test_signatures_show_their_defaults():
    import inspect

    sig = inspect.signature(rlsp.Problem)
    assert sig.parameters["name"].default == "custom", sig
    assert "Ellipsis" not in str(sig)
    assert inspect.signature(rlsp.Problem.from_toml).parameters["path"].default == "<toml>"


@pytest.mark.parametrize(
    "call, option",
    [
        (lambda p: p.infer(temperature=-1.0), "temperature"),
        (lambda p: p.infer(temperature=float("nan")), "temperature"),
        (lambda p: p.infer(seed=-1), "seed"),
        (lambda p: p.infer(seed=2**64), "seed"),
        (lambda p: p.infer(seed=-(2**200)), "seed"),
        (lambda p: p.infer(seed=10**5000), "seed"),
        (lambda p: p.infer(steps=2**70), "steps"),
        (lambda p: p.infer(steps="many"), "steps"),
        (lambda p: p.infer(steps=2.5), "steps"),
        (lambda p: p.nuts(draws=2**64), "draws"),
        (lambda p: p.nuts(chains=-3), "chains"),
        (lambda p: p.evaluate(method="aup", auxiliary_discount=1.0), "auxiliary_discount"),
        (lambda p: p.evaluate(method="aup", auxiliary_count=2**80), "auxiliary_count"),
        (lambda p: p.evaluate(robot_horizon=0), "robot_horizon"),
        (lambda p: p.evaluate(robot_horizon=-2**70), "robot_horizon"),
        (lambda p: p.evaluate(robot_temperature=-1.0), "robot_temperature"),
        (lambda p: p.evaluate(rollout_seed=2**64), "rollout_seed"),
        (lambda p: p.start_posterior("true", top=0), "top"),
        (lambda p: p.start_posterior("true", top=2**70), "top"),
        (lambda p: p.horizon_evidence("true", -1), "max_horizon"),
        (lambda p: rlsp.JointProblem([p]).infer(steps=2**70), "steps"),
        (lambda p: rlsp.JointProblem([p]).evaluate(seed=-1), "seed"),
    ],
)
def test_every_out_of_range_value_names_its_keyword(room, call, option):
    # Huge, negative and wrong-typed integers included: never a bare
    # OverflowError or TypeError, and err.option is the keyword to change.
    with pytest.raises(rlsp.InvalidInputError) as info:
        call(room)
    assert info.value.option == option, str(info.value)
    assert f"{option}=" in str(info.value)


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        (([1, 2],), {}, r"problems must be a list of rlsp.Problem; item 0 is int"),
        ((3,), {}, r"problems must be a list of rlsp.Problem"),
        (None, {"task_prior": 3}, r"task_prior= must be one of laplace, gaussian, shared, got 3 \(int\)"),
        (None, {"frame_prior_std": "wide"}, r"frame_prior_std must be a positive number, got 'wide' \(str\)"),
    ],
)
def test_a_joint_problem_of_the_wrong_types_is_invalid_input(room, args, kwargs, match):
    with pytest.raises(rlsp.InvalidInputError, match=match):
        rlsp.JointProblem(*(args or ([room],)), **kwargs)


def test_an_error_about_no_one_option_says_so():
    with pytest.raises(rlsp.InvalidInputError) as info:
        rlsp.JointProblem([1, 2])
    assert info.value.option is None
    with pytest.raises(rlsp.InvalidInputError, match=r"seed= must be a non-negative whole number below 2\*\*64, got -1606938") as info:
        rlsp.Problem.by_name("room/default").infer(seed=-(2**200))
    with pytest.raises(rlsp.InvalidInputError, match=r"seed= must be a non-negative whole number below 2\*\*64, got an int of 16610 bits"):
        rlsp.Problem.by_name("room/default").infer(seed=10**5000)
