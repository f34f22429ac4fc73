"""Keywords of from_gymnasium and Problem.from_gymnasium with a wrong type
or an out-of-range value, on a published table and an enumeration: one
InvalidInputError naming the keyword, the environment left where it was
(the MiniGrid options are in test_simulators.py)."""

import gymnasium as gym
import numpy as np
import pytest

import rlsp
import rlsp.simulators


def lake():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    env.unwrapped.s = 2
    return env


def cell(env):
    return [int(env.unwrapped.s) // 4, int(env.unwrapped.s) % 4]


PATHS = {"table": {}, "enumerated": {"adapter": rlsp.simulators.ToyTextAdapter()}}


@pytest.mark.parametrize("path", sorted(PATHS))
@pytest.mark.parametrize(
    "options,message",
    [
        ({"feature_names": 3}, r"feature_names must be a list of strings, one per feature, got 3"),
        ({"feature_names": "ab"}, r"feature_names must be a list of strings, one per feature, got 'ab'"),
        ({"feature_names": [b"a", "b"]}, r"feature_names must be a list of strings, one per feature, got b'a' in it"),
        ({"feature_names": ["a"]}, r"1 feature names for 2 features"),
        ({"max_states": 2**70}, r"max_states must be an integer in 1\.\.9223372036854775807, got 1180591620717411303424"),
        ({"max_states": -1}, r"max_states must be an integer in 1\.\.9223372036854775807, got -1"),
        ({"noop": -1}, r"noop must be an integer >= 0, got -1"),
        ({"noop": 2**70}, r"noop must be an integer in 0\.\.3, got 1180591620717411303424"),
        ({"workers": 2**70}, r"workers must be an integer in 1\.\.1024, got 1180591620717411303424"),
        ({"reset_seeds": 5}, r"reset_seeds must be a list of seeds \(integers >= 0\), got 5"),
        ({"reset_seeds": np.array(0)}, r"reset_seeds must be a list of seeds \(integers >= 0\), got array\(0\)"),
        ({"reset_seeds": [2**70]}, r"each of reset_seeds must be an integer in 0\.\.18446744073709551615, got 1180591620717411303424"),
        ({"seed": 2**70}, r"seed must be an integer in 0\.\.18446744073709551615, got 1180591620717411303424"),
        ({"seed": "0"}, r"seed must be an integer in 0\.\.18446744073709551615, got '0'"),
        ({"samples_per_pair": 2**70}, r"samples_per_pair must be an integer in 1\.\.1000000"),
    ],
)
def test_from_gymnasium_keywords_are_refused_by_name(path, options, message):
    env = lake()
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.TabularMdp.from_gymnasium(env, cell, **PATHS[path], **options)
    assert env.unwrapped.s == 2


@pytest.mark.parametrize(
    "actions,message",
    [
        (5, r"actions must be a list of the environment's action values, got 5"),
        ("ab", r"actions must be a list of the environment's action values, got 'ab'"),
        (np.array(0.0), r"actions must be a list of the environment's action values, got array\(0\.\)"),
        ([2**70], r"each of actions must be an integer \(the environment's action value\), got 1180591620717411303424"),
        ([1, 1], r"actions must be distinct and not empty, got \[1, 1\]"),
        # well-formed, but a published table has all its actions
        ([1, 2], r"actions= keeps some actions of an enumerated environment; a published table .* converts with all "
                 r"of them: pass adapter=rlsp.simulators.ToyTextAdapter\(\[...\]\)"),
    ],
)
def test_actions_are_checked_on_a_published_table_too(actions, message):
    # They were ignored there, junk included.
    env = lake()
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.TabularMdp.from_gymnasium(env, cell, actions=actions)
    # enumerated, the same actions keep only those
    assert rlsp.TabularMdp.from_gymnasium(env, cell, actions=[1, 2], samples_per_pair=1).simulator.action_values == [1, 2]


@pytest.mark.parametrize(
    "options,message",
    [
        ({"temperature": "x"}, r"temperature must be a positive number \(1/beta\), got 'x'"),
        ({"temperature": None}, r"temperature must be a positive number \(1/beta\), got None"),
        ({"temperature": 2**2000}, r"temperature must be a positive number \(1/beta\), got 1\d+"),
        ({"temperature": True}, r"temperature must be a positive number \(1/beta\), got True"),
        ({"theta_spec": [1.0]}, r"theta_spec must be 2 weights, one per feature \(f0, f1\), got shape \(1,\)"),
        ({"theta_spec": "ab"}, r"theta_spec must be 2 weights, one per feature \(f0, f1\), got a str"),
        ({"theta_spec": [float("nan"), 0.0]}, r"theta_spec must be finite, got nan"),
        ({"theta_spec": {"f0": "x"}}, r"theta_spec\['f0'\] must be a number, got 'x'"),
        ({"theta_true": [[1.0, 2.0]]}, r"theta_true must be 2 weights, one per feature \(f0, f1\), got shape \(1, 2\)"),
        ({"start": "everywhere"}, r'start must be "reset", "uniform", a state index or a distribution \[S\], got \'everywhere\''),
        ({"start": 2**70}, r"start must be a state index in 0\.\.15, got 1180591620717411303424"),
        ({"start": -1}, r"start must be a state index in 0\.\.15, got -1"),
        ({"start": [0.5, 0.5]}, r"start as a distribution must be \[S\] = \[16\], got shape \(2,\)"),
        ({"start": ["a"] * 16}, r"start must be .*a distribution \[S\] = \[16\] \(real numbers\)"),
        ({"name": 3}, r"name must be a string, got 3"),
    ],
)
def test_problem_keywords_are_refused_by_name(options, message):
    kwargs = {"horizon": 2, "theta_spec": [0.0, 1.0], **options}
    env = lake()
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.Problem.from_gymnasium(env, cell, **kwargs)
    assert env.unwrapped.s == 2
