"""The inferred reward back in the environment (rlsp.simulators.RewardWrapper):
both modes, the map back through the wrapper, vector environments,
pickling, a state outside the MDP, refusals."""

import pickle

import gymnasium as gym
import numpy as np
import pytest

import rlsp
from rlsp.simulators import RewardWrapper, UnknownStateError


def lake_features(env):
    row, col = divmod(int(env.unwrapped.s), 4)
    return [row / 3.0, col / 3.0]


def lake():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    return env


@pytest.fixture(scope="module")
def lake_mdp():
    return rlsp.TabularMdp.from_gymnasium(lake(), lake_features)


# FrozenLake's actions: 0 left, 1 down, 2 right, 3 up. From the start
# (0, 0): right -> (0, 1), down -> (1, 1) is a hole (ends the episode).
MOVES = [(2, 1), (1, 5)]


def test_replace_gives_theta_dot_phi_of_the_state_entered(lake_mdp):
    theta = np.array([2.0, -1.0])
    env = RewardWrapper(lake(), lake_mdp, theta=theta)
    _, info = env.reset(seed=0)
    assert info["rlsp_state"] == 0
    for action, cell in MOVES:
        _, r, terminated, _, info = env.step(action)
        row, col = divmod(cell, 4)
        # theta . phi by hand: 2 * row / 3 - col / 3
        assert r == pytest.approx(2.0 * row / 3 - col / 3)
        assert info["rlsp_state"] == lake_mdp.state_index(env) == cell
        assert info["env_reward"] == 0.0
    assert terminated  # the hole at 5


def test_add_adds_the_environments_own_reward(lake_mdp):
    reward = np.arange(16, dtype=float) / 10
    env = RewardWrapper(lake(), lake_mdp, reward=reward, mode="add")
    env.reset(seed=0)
    # right, right, down, down, down, right: to the goal (15), reward 1
    total = []
    for a in [2, 2, 1, 1, 1, 2]:
        _, r, terminated, _, info = env.step(a)
        total.append((r, info["env_reward"], info["rlsp_state"]))
    assert terminated
    r, own, s = total[-1]
    assert s == 15 and own == 1.0 and r == pytest.approx(1.0 + 1.5)
    assert [t[2] for t in total] == [1, 2, 6, 10, 14, 15]


def test_theta_by_name_and_the_map_through_the_wrapper(lake_mdp):
    env = RewardWrapper(lake(), lake_mdp, theta={"f1": 3.0})
    env.reset(seed=0)
    _, r, _, _, _ = env.step(2)
    assert r == pytest.approx(1.0)  # 3 * col / 3 at column 1
    lake_mdp.restore(env, 14)
    assert lake_mdp.state_index(env) == 14 and env.unwrapped.s == 14


def make_wrapped(mdp):
    return lambda: RewardWrapper(gym.make("FrozenLake-v1", is_slippery=False), mdp, reward=np.arange(16.0))


@pytest.mark.parametrize("vector", ["sync", "async"])
def test_in_a_vector_environment(lake_mdp, vector):
    fns = [make_wrapped(lake_mdp) for _ in range(2)]
    # Spawned, not forked: the test process runs threads (rayon's).
    envs = gym.vector.SyncVectorEnv(fns) if vector == "sync" else gym.vector.AsyncVectorEnv(fns, context="spawn")
    try:
        envs.reset(seed=[0, 1])
        # env 0 right (state 1), env 1 down (state 4)
        _, r, _, _, info = envs.step(np.array([2, 1]))
        np.testing.assert_array_equal(r, [1.0, 4.0])
        np.testing.assert_array_equal(info["rlsp_state"], [1, 4])
    finally:
        envs.close()


def test_it_pickles(lake_mdp):
    env = RewardWrapper(lake(), lake_mdp, theta=[1.0, 1.0], mode="add")
    env.reset(seed=0)
    env.step(2)
    copy = pickle.loads(pickle.dumps(env))
    assert copy.mode == "add"
    np.testing.assert_array_equal(copy.state_reward, env.state_reward)
    _, r, _, _, info = copy.step(2)
    assert info["rlsp_state"] == 2 and r == pytest.approx(2 / 3)


def test_a_wrapper_pickled_before_actions_were_checked_still_loads_and_checks_them():
    # The MDP holds down and right (1, 2); the wrapper as pickled before
    # restrict_actions existed: without it and the actions it checks.
    some = rlsp.TabularMdp.from_gymnasium(lake(), lake_features, adapter=rlsp.simulators.ToyTextAdapter([1, 2]))
    env = RewardWrapper(lake(), some, theta=[1.0, 1.0])
    for name in ("restrict_actions", "_action_values", "_allowed"):
        del env.__dict__[name]
    old = pickle.loads(pickle.dumps(env))
    assert old.restrict_actions is False and old._action_values == [1, 2]
    old.reset(seed=0)
    _, r, _, _, info = old.step(2)  # right: cell 1
    assert info["rlsp_state"] == some.state_index(old) and r == pytest.approx(1.0 / 3.0)
    with pytest.raises(rlsp.InvalidInputError, match=r"action 0 is not one of the MDP's actions \[1, 2\]"):
        old.step(0)


def test_a_state_outside_the_mdp_is_one_typed_error_naming_it():
    from test_attribute_adapter import PlainGrid, features  # noqa: PLC0415 - the attribute world of its tests

    env = PlainGrid()
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    wrapped = RewardWrapper(env, mdp, theta=[1.0, 0.0, 0.0])
    wrapped.reset(seed=0)
    env.unwrapped.pos[:] = [1, 1]  # moved by hand into a wall
    with pytest.raises(UnknownStateError, match=r"state \(pos=array\(\[1, 1\]\), light=<Light.ON: 1>\) is not among the 39 states") as e:
        wrapped.step(4)  # the lamp on
    assert isinstance(e.value, rlsp.InvalidInputError)
    # the state it names is the adapter's snapshot of the environment
    assert e.value.state == mdp.simulator.adapter.save(env)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({}, "give theta .feature weights. or reward .one value per state., one of the two"),
        ({"theta": [1.0, 2.0], "reward": np.zeros(16)}, "one of the two"),
        ({"theta": [1.0]}, r"theta must be 2 numbers \(one weight per feature\), got shape \(1,\)"),
        ({"theta": [[1.0, 2.0]]}, r"theta must be 2 numbers"),
        ({"theta": ["a", "b"]}, r"theta must be 2 numbers"),
        ({"theta": [np.nan, 0.0]}, "theta must be finite, got nan"),
        ({"theta": {"f9": 1.0}}, "theta names 'f9', not a feature; the features are f0, f1"),
        ({"reward": np.zeros(15)}, r"reward must be 16 numbers \(one value per state of the MDP\), got shape \(15,\)"),
        ({"reward": 2**70}, r"reward must be 16 numbers"),
        ({"reward": [np.inf] * 16}, "reward must be finite, got inf"),
        ({"theta": [1.0, 0.0], "mode": "multiply"}, "mode must be one of replace, add, got 'multiply'"),
        ({"theta": [1.0, 0.0], "mode": 1}, "mode must be one of replace, add, got 1"),
    ],
)
def test_bad_arguments_are_refused(lake_mdp, kwargs, message):
    with pytest.raises(rlsp.InvalidInputError, match=message):
        RewardWrapper(lake(), lake_mdp, **kwargs)


def test_the_wrong_environment_or_mdp_is_refused(lake_mdp):
    with pytest.raises(rlsp.InvalidInputError, match="the MDP was made from a FrozenLakeEnv, not a CliffWalkingEnv"):
        RewardWrapper(gym.make("CliffWalking-v1"), lake_mdp, theta=[1.0, 0.0])
    with pytest.raises(rlsp.InvalidInputError, match="env must be a Gymnasium environment, got str"):
        RewardWrapper("FrozenLake-v1", lake_mdp, theta=[1.0, 0.0])
    room = rlsp.Problem.by_name("room/default").mdp
    with pytest.raises(rlsp.InvalidInputError, match="this one was not made from a simulator"):
        RewardWrapper(lake(), room, theta=np.zeros(room.n_features))
    with pytest.raises(rlsp.InvalidInputError, match="mdp must be a rlsp.TabularMdp .*, got int"):
        RewardWrapper(lake(), 3, theta=[1.0, 0.0])


def test_an_mdp_of_some_actions_refuses_the_others_or_restricts_the_space():
    # down and right only: the MDP's actions 0 and 1 are the lake's 1 and 2
    mdp = rlsp.TabularMdp.from_gymnasium(lake(), lake_features, adapter=rlsp.simulators.ToyTextAdapter([1, 2]))
    assert mdp.simulator.action_values == [1, 2]
    env = RewardWrapper(lake(), mdp, theta=[1.0, 1.0])
    assert env.action_space == gym.spaces.Discrete(4)
    env.reset(seed=0)
    with pytest.raises(rlsp.InvalidInputError, match=r"action 0 is not one of the MDP's actions \[1, 2\].*restrict_actions=True"):
        env.step(0)
    assert env.step(2)[4]["rlsp_state"] == mdp.state_index(env)
    restricted = RewardWrapper(lake(), mdp, theta=[1.0, 1.0], restrict_actions=True)
    assert restricted.action_space == gym.spaces.Discrete(2)
    restricted.reset(seed=0)
    _, r, _, _, info = restricted.step(1)  # the MDP's action 1: right
    assert restricted.unwrapped.s == 1 and r == pytest.approx(1.0 / 3.0)
    for bad in (2, -1, 0.5, "x"):
        with pytest.raises(rlsp.InvalidInputError, match=r"the action must be an integer"):
            restricted.step(bad)
    with pytest.raises(rlsp.InvalidInputError, match="restrict_actions must be True or False"):
        RewardWrapper(lake(), mdp, theta=[1.0, 1.0], restrict_actions="yes")
