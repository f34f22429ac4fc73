"""One semantics of termination, whichever way an environment is read: the
published table and stepping the same environment give the same MDP, and a
TimeLimit's truncation is never termination."""

import gymnasium as gym
import numpy as np
import pytest

import rlsp
from test_simulators import keyed, toy_features

DETERMINISTIC = [
    ("FrozenLake-v1", {"is_slippery": False}),
    ("CliffWalking-v1", {}),
    ("Taxi-v4", {}),
]


@pytest.mark.parametrize("name,kwargs", DETERMINISTIC)
def test_the_table_and_stepping_give_the_same_mdp(name, kwargs):
    env = gym.make(name, **kwargs)
    env.reset(seed=0)
    table = rlsp.TabularMdp.from_gymnasium(env, toy_features)
    stepped = rlsp.TabularMdp.from_gymnasium(env, toy_features, adapter=rlsp.simulators.ToyTextAdapter())
    assert table.simulator.source == "published table" and stepped.simulator.source == "enumerated"
    by_table, by_step = keyed(table), keyed(stepped)
    # Stepping reaches the states of one reset; the table holds them all:
    # every state stepping found has the table's row, absorbing or not.
    assert set(by_step) <= set(by_table)
    for pair, row in by_step.items():
        assert by_table[pair] == row, pair
    # and the features of each state agree
    index = {(k, bool(t)): i for i, (k, t) in enumerate(zip(table.simulator.snapshots, table.simulator.terminal))}
    for i, (k, t) in enumerate(zip(stepped.simulator.snapshots, stepped.simulator.terminal)):
        np.testing.assert_array_equal(stepped.features[i], table.features[index[(k, bool(t))]])


@pytest.mark.parametrize("name,kwargs", DETERMINISTIC)
def test_a_time_limit_is_never_termination(name, kwargs):
    limited = gym.make(name, max_episode_steps=3, **kwargs)
    free = gym.make(name, **kwargs)
    for options in ({}, {"adapter": rlsp.simulators.ToyTextAdapter()}):
        for env in (limited, free):
            env.reset(seed=0)
        a = rlsp.TabularMdp.from_gymnasium(limited, toy_features, **options)
        b = rlsp.TabularMdp.from_gymnasium(free, toy_features, **options)
        assert keyed(a) == keyed(b)
        # the map works through the wrapper stack gym.make returns
        limited.unwrapped.s = free.unwrapped.s = b.simulator.snapshots[b.n_states // 2]
        assert a.state_index(limited) == b.state_index(free)
        a.restore(limited, 0)
        assert limited.unwrapped.s == a.simulator.snapshots[0]


def test_a_minigrid_time_limit_is_never_termination():
    pytest.importorskip("minigrid")
    limited = gym.make("MiniGrid-Empty-5x5-v0", max_steps=2)
    free = gym.make("MiniGrid-Empty-5x5-v0")
    for env in (limited, free):
        env.reset(seed=0)
    a = rlsp.TabularMdp.from_gymnasium(limited)
    b = rlsp.TabularMdp.from_gymnasium(free)
    # By hand: 8 free cells x 4 directions, and the goal in the corner,
    # entered facing east or south (those 2 absorb): 34.
    assert a.n_states == b.n_states == 34
    assert (a.transitions != b.transitions).nnz == 0


def test_rollouts_enter_the_absorbing_copy():
    from test_simulators import Chain

    env = gym.make("FrozenLake-v1")
    env.reset(seed=0)
    env.unwrapped.s = 0
    p = rlsp.Problem.from_gymnasium(env, lambda e: [float(e.unwrapped.s == 1)], adapter=Chain(), horizon=3,
                                    theta_spec=[1.0], theta_true=[1.0])
    # right, right, left: 0 -> 1 -> 2 -> the copy of 1 (the episode ended);
    # from there it stays
    policy = np.zeros((4, 4, 2))
    policy[0, :, 0] = policy[1, :, 0] = 1.0
    policy[2, :, 1] = policy[3, :, 1] = 1.0
    mean, _ = rlsp.simulators.rollout_return(env, p, policy, episodes=2, living_reward=0.0)
    # reward 1 in state 1 (t = 1), in the copy (t = 3) and at t = 4 where it absorbs
    assert mean == pytest.approx(3.0)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"policy": "nan"}, "policy must be probabilities"),
        ({"policy": "half"}, r"policy\[0, 0\] sums to 0.5; each row of a policy must sum to 1"),
        ({"policy": "shape"}, r"policy must be \[H, S, A\] = \[H, 16, 4\], got shape \(2, 16, 3\)"),
        ({"policy": "text"}, "policy must be"),
        ({"episodes": 0}, r"episodes must be an integer in 1\.\.10000000, got 0"),
        ({"episodes": 2**70}, "episodes must be an integer in"),
        ({"episodes": 2.0}, "episodes must be an integer in"),
        ({"seed": -1}, r"seed must be an integer in 0\.\.2\*\*64-1, got -1"),
        ({"seed": 2**70}, "seed must be an integer in"),
        ({"living_reward": float("nan")}, "living_reward must be a finite number"),
        ({"living_reward": 2**2000}, "living_reward must be a finite number"),
        ({"theta": [1.0]}, "theta must be 2 finite weights"),
    ],
)
def test_rollout_refusals(kwargs, message):
    env = gym.make("FrozenLake-v1", is_slippery=True)
    env.reset(seed=0)
    p = rlsp.Problem.from_gymnasium(env, lambda e: [e.unwrapped.s / 15, 1.0],
                                    horizon=2, theta_spec=[0.0, 0.0], theta_true=[1.0, 0.0])
    policy = np.full((2, 16, 4), 0.25)
    which = kwargs.pop("policy", None)
    if which == "nan":
        policy[0, 0, 0] = np.nan
    elif which == "half":
        policy[0, 0] = 0.125
    elif which == "shape":
        policy = np.full((2, 16, 3), 1 / 3)
    elif which == "text":
        policy = "uniform"
    before = env.unwrapped.np_random.bit_generator.state
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.simulators.rollout_return(env, p, policy, **kwargs)
    assert env.unwrapped.np_random.bit_generator.state == before


def test_rollouts_leave_the_environments_generator_as_they_found_it():
    env = gym.make("FrozenLake-v1", is_slippery=True)
    env.reset(seed=0)
    p = rlsp.Problem.from_gymnasium(env, lambda e: [e.unwrapped.s / 15, 1.0], horizon=2, theta_spec=[0.0, 0.0],
                                    theta_true=[1.0, 0.0])
    generator = env.unwrapped.np_random
    before = generator.bit_generator.state
    rlsp.simulators.rollout_return(env, p, np.full((3, 16, 4), 0.25), episodes=20)
    assert env.unwrapped.np_random is generator and generator.bit_generator.state == before
    # and a wrong environment is refused
    with pytest.raises(rlsp.InvalidInputError, match="the MDP was made from a FrozenLakeEnv, not a CliffWalkingEnv"):
        rlsp.simulators.rollout_return(gym.make("CliffWalking-v1"), p, np.full((3, 16, 4), 0.25))


# Messages that misled, and what the enumeration now tells.


def test_a_minigrid_reset_with_another_seed_points_to_reset_seeds():
    pytest.importorskip("minigrid")
    env = gym.make("MiniGrid-DoorKey-5x5-v0")
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env)
    assert mdp.simulator.reset_seeds == [0]
    assert mdp.simulator.action_names == ["left", "right", "forward", "pickup", "drop", "toggle", "done"]
    env.reset(seed=1)  # another layout
    with pytest.raises(rlsp.simulators.UnknownStateError,
                       match=r"reachable from the reset states of reset_seeds=\[0\]; if it came from a reset with another seed, "
                             "build the MDP with that seed in reset_seeds"):
        mdp.state_index(env)
    # and with both seeds, both resets are states
    both = rlsp.TabularMdp.from_gymnasium(env, reset_seeds=[0, 1])
    assert both.state_index(env) >= 0
    # a FrozenLake environment on a MiniGrid MDP is named as such (it said
    # "no state yet; call env.reset()")
    lake = gym.make("FrozenLake-v1")
    lake.reset(seed=0)
    with pytest.raises(rlsp.InvalidInputError, match="the MDP was made from a DoorKeyEnv, not a FrozenLakeEnv"):
        mdp.state_index(lake)


def test_the_progress_bar_shows_states_found_and_the_frontier(monkeypatch, capsys):
    from rlsp.simulators import _enumerate

    monkeypatch.setattr(_enumerate, "_PROGRESS_AFTER_SECONDS", 0.0)
    monkeypatch.setitem(__import__("sys").modules, "tqdm", None)  # the text bar
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    rlsp.TabularMdp.from_gymnasium(env, toy_features, adapter=rlsp.simulators.ToyTextAdapter(), progress=True)
    err = capsys.readouterr().err
    assert "states expanded: 16" in err and "16 found, frontier 0" in err
    # by default, only on a terminal: not here
    rlsp.TabularMdp.from_gymnasium(env, toy_features, adapter=rlsp.simulators.ToyTextAdapter())
    assert capsys.readouterr().err == ""
    with pytest.raises(rlsp.InvalidInputError, match="progress must be True, False or None"):
        rlsp.TabularMdp.from_gymnasium(env, toy_features, progress="yes")


def test_problem_from_gymnasium_with_the_horizon_chosen_by_evidence():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    env.unwrapped.s = 10
    obs = lambda o: [o // 4 / 3, o % 4 / 3]  # noqa: E731
    p = rlsp.Problem.from_gymnasium(env, obs_features=obs, horizon="auto", theta_spec=[0.0, 0.0])
    # the same choice the problem's own search makes, from a horizon of 1
    one = rlsp.Problem.from_gymnasium(env, obs_features=obs, horizon=1, theta_spec=[0.0, 0.0])
    best, evidence = one.choose_horizon(20)
    assert p.horizon == best and best >= 4  # s_0 = 10 is 4 steps from the start (NaN below)
    assert np.isnan(evidence[:3]).all()
    with pytest.raises(rlsp.InvalidInputError):
        rlsp.Problem.from_gymnasium(env, obs_features=obs, horizon="automatic", theta_spec=[0.0, 0.0])
