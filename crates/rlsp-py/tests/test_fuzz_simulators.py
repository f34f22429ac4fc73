"""Fuzzing the simulator boundary: every keyword of
``from_gymnasium``, ``RewardWrapper`` and ``TabularMdp.to_seals`` and the
map between environment and MDP, thrown junk of every kind (wrong types,
NaN, negative and huge integers). Stricter than test_fuzz.py: nothing may
raise but the package's own errors, not even ``TypeError`` or
``OverflowError``. Derandomised; ``RLSP_FUZZ_EXAMPLES`` sets the examples
per test, as for test_fuzz.py (its cases counted in the same summary).
Four tests, so at most 4 x RLSP_FUZZ_EXAMPLES generated examples (6,800 at
CI's 1,700); the summary's "cases" counts calls into rlsp, about two per
example."""

import gymnasium as gym
import numpy as np
import pytest

import rlsp
from test_fuzz import ANYTHING, CASES, FUZZ, NASTY_FLOATS, NASTY_INTS

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from test_attribute_adapter import features as grid_features  # noqa: E402
from test_attribute_adapter import reset_grid  # noqa: E402
from test_wrapper_stacks import Reversed  # noqa: E402


def strict(f, *args, **kwargs):
    """Calls f; returns its result or None when it raised one of rlsp's
    errors; any other exception fails the case."""
    CASES["n"] += 1
    try:
        return f(*args, **kwargs)
    except rlsp.RlspError as e:
        assert str(e), f"{type(e).__name__} without a message"
        return None


def lake():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    return env


LAKE = lake()
LAKE_MDP = rlsp.TabularMdp.from_gymnasium(LAKE, lambda e: [e.unwrapped.s / 15.0, 1.0])
GRID = reset_grid()
GRID_MDP = rlsp.TabularMdp.from_gymnasium(GRID, grid_features, deterministic=True)

# Counts that would make a valid call long (samples, workers) stay small or
# invalid.
SMALL = st.one_of(st.integers(-2, 2), st.sampled_from([2**63, 2**70, 10**30, 1_000_001, 1025]),
                  st.text(max_size=2), st.none(), NASTY_FLOATS, st.booleans())
OPTIONS = {
    "obs_features": st.one_of(st.just(lambda o: [float(np.sum(o))]), ANYTHING),
    "feature_names": st.one_of(st.lists(st.sampled_from(["a", "b", ""]), max_size=3), ANYTHING),
    "adapter": st.one_of(st.none(), st.just(rlsp.simulators.AttributeAdapter()), ANYTHING),
    "actions": st.one_of(st.lists(NASTY_INTS, max_size=3), ANYTHING),
    "noop": st.one_of(NASTY_INTS, ANYTHING),
    "reset_seeds": st.one_of(st.lists(NASTY_INTS, max_size=2), ANYTHING),
    "max_states": st.one_of(NASTY_INTS, ANYTHING),
    "samples_per_pair": SMALL,
    "deterministic": st.one_of(st.booleans(), ANYTHING),
    "seed": st.one_of(NASTY_INTS, ANYTHING),
    "workers": SMALL,
    "progress": st.one_of(st.booleans(), ANYTHING),
}


def options(data):
    out = {}
    for k, strategy in OPTIONS.items():
        if data.draw(st.booleans()):
            out[k] = data.draw(strategy)
    return out


@FUZZ
@given(st.data())
def test_from_gymnasium_keywords(data):
    which = data.draw(st.sampled_from(["lake", "grid"]))
    env = lake() if which == "lake" else reset_grid()
    valid = (lambda e: [float(e.unwrapped.s)]) if which == "lake" else grid_features
    features = data.draw(st.one_of(st.just(valid), st.none(), ANYTHING))
    kw = options(data)
    if "obs_features" in kw and features is not None:
        del kw["obs_features"]
    if data.draw(st.booleans()):
        strict(rlsp.TabularMdp.from_gymnasium, env, features, **kw)
    else:
        kw["horizon"] = data.draw(st.one_of(st.integers(-1, 4), ANYTHING))
        kw["theta_spec"] = data.draw(st.one_of(st.just([0.0]), ANYTHING))
        kw["start"] = data.draw(st.one_of(st.sampled_from(["reset", "uniform", 0, 2**70, -1]), ANYTHING))
        for k, strategy in {
            "temperature": st.one_of(NASTY_FLOATS, NASTY_INTS, ANYTHING),
            "theta_true": st.one_of(st.just([0.0]), ANYTHING),
            "name": st.one_of(st.text(max_size=3), ANYTHING),
        }.items():
            if data.draw(st.booleans()):
                kw[k] = data.draw(strategy)
        strict(rlsp.Problem.from_gymnasium, env, features, **kw)
    strict(rlsp.TabularMdp.from_gymnasium, data.draw(ANYTHING))


@FUZZ
@given(st.data())
def test_reward_wrapper_and_the_map(data):
    which = data.draw(st.sampled_from(["lake", "grid"]))
    env, mdp = (lake(), LAKE_MDP) if which == "lake" else (reset_grid(), GRID_MDP)
    arg = lambda valid: data.draw(st.one_of(st.just(valid), ANYTHING))  # noqa: E731
    use_theta = data.draw(st.booleans())
    wrapped = strict(
        rlsp.simulators.RewardWrapper,
        data.draw(st.one_of(st.just(env), ANYTHING)),
        data.draw(st.one_of(st.just(mdp), st.just(GRID_MDP), st.just(LAKE_MDP), ANYTHING)),
        theta=arg(np.ones(mdp.n_features)) if use_theta else None,
        reward=None if use_theta else arg(np.zeros(mdp.n_states)),
        mode=data.draw(st.one_of(st.sampled_from(["replace", "add"]), ANYTHING)),
        restrict_actions=data.draw(st.one_of(st.booleans(), ANYTHING)),
    )
    if wrapped is not None:
        strict(wrapped.reset, seed=0)
        strict(mdp.state_index, wrapped)
        if wrapped.restrict_actions:
            # The wrapper checks the action itself only here (otherwise a
            # junk action is the environment's to refuse, in its own way).
            strict(wrapped.step, data.draw(st.one_of(st.integers(0, 4), NASTY_INTS, ANYTHING)))
    strict(mdp.state_index, data.draw(ANYTHING))
    strict(mdp.restore, env, data.draw(st.one_of(NASTY_INTS, ANYTHING)))
    strict(mdp.restore, data.draw(ANYTHING), 0)


@FUZZ
@given(st.data())
def test_to_seals(data):
    mdp = data.draw(st.sampled_from([LAKE_MDP, GRID_MDP]))
    n, na = mdp.n_states, mdp.n_actions
    reward = data.draw(st.one_of(st.just(np.zeros(n)), st.just(np.zeros((n, na))), ANYTHING))
    horizon = data.draw(st.one_of(st.integers(-1, 9), st.none(), NASTY_INTS, ANYTHING))
    start = data.draw(st.one_of(st.none(), st.just(np.eye(n)[0]), ANYTHING))
    strict(mdp.to_seals, reward, horizon, start)


LAKE_PROBLEM = rlsp.Problem.from_gymnasium(lake(), lambda e: [e.unwrapped.s / 15.0, 1.0], horizon=2,
                                           theta_spec=[0.0, 0.0], theta_true=[1.0, 0.0])


@FUZZ
@given(st.data())
def test_rollout_return(data):
    policy = data.draw(st.one_of(st.just(np.full((2, 16, 4), 0.25)), ANYTHING))
    kw = {}
    for k, strategy in {
        "theta": st.one_of(st.just([1.0, 0.0]), ANYTHING),
        "episodes": st.one_of(st.integers(-1, 3), st.sampled_from([2**63, 2**70, 10**30]), ANYTHING),
        "seed": st.one_of(NASTY_INTS, ANYTHING),
        "living_reward": st.one_of(NASTY_FLOATS, NASTY_INTS, ANYTHING),
    }.items():
        if data.draw(st.booleans()):
            kw[k] = data.draw(strategy)
    # stepped through wrappers too (an ActionWrapper remapping actions)
    env = data.draw(st.one_of(st.just(lake()), st.just(reset_grid()), st.builds(lambda: Reversed(lake())), ANYTHING))
    strict(rlsp.simulators.rollout_return, env, LAKE_PROBLEM, policy, **kw)
