"""One semantics of termination, whichever way an environment is read: the
published table and stepping the same environment give the same MDP, and a
TimeLimit's truncation is never termination."""

import gymnasium as gym
import numpy as np
import pytest

import rlsp
from test_simulators import toy_features

class Chain:
    """States 0, 1, 2 on a line (an int in env.s); action 0 steps right,
    action 1 left, action 2 (when kept) jumps to 0. Stepping into 1 from 2
    ends the episode, from 0 it does not: termination decided by the step,
    not the state."""

    def __init__(self, n_actions=2):
        self.n_actions = n_actions

    def save(self, env):
        return env.unwrapped.s

    def restore(self, env, snapshot):
        env.unwrapped.s = snapshot

    def actions(self, env):
        return list(range(self.n_actions))

    def step(self, env, action):
        u = env.unwrapped
        before = u.s
        u.s = min(u.s + 1, 2) if action == 0 else max(u.s - 1, 0) if action == 1 else 0
        return before == 2 and u.s == 1


def keyed(mdp):
    """The MDP with its states named by (snapshot, absorbing): comparable
    whatever order the states were numbered in."""
    sim = mdp.simulator
    name = [(k, bool(t)) for k, t in zip(sim.snapshots, sim.terminal)]
    P = mdp.transitions.tocsr()
    out = {}
    for i in range(mdp.n_states):
        for a in range(mdp.n_actions):
            row = P[i * mdp.n_actions + a]
            out[(name[i], a)] = sorted((name[j], round(p, 12)) for j, p in zip(row.indices, row.data))
    return out


def test_a_step_that_ends_the_episode_leads_to_an_absorbing_copy_whatever_the_order():
    env = gym.make("FrozenLake-v1")
    env.reset(seed=0)  # s = 0
    mdp = rlsp.TabularMdp.from_gymnasium(env, lambda e: [float(e.unwrapped.s)], adapter=Chain())
    sim = mdp.simulator
    # 0, 1, 2, and 1's absorbing copy: entered from 2, the episode ends;
    # from 0 it goes on, so 1 keeps its own dynamics.
    assert sim.snapshots == [0, 1, 2, 1] and sim.terminal.tolist() == [False, False, False, True]
    P = mdp.transitions.toarray().reshape(4, 2, 4)
    np.testing.assert_array_equal(P[1], [[0, 0, 1, 0], [1, 0, 0, 0]])  # 1 moves on
    np.testing.assert_array_equal(P[2, 1], [0, 0, 0, 1])  # 2 -> the copy
    np.testing.assert_array_equal(P[3], [[0, 0, 0, 1]] * 2)  # which absorbs
    np.testing.assert_array_equal(mdp.features[3], mdp.features[1])  # with 1's features
    assert sim.n_samples == 2 * 3
    # the map: the state itself, or after a step that ended the episode,
    # its copy
    env.unwrapped.s = 1
    assert mdp.state_index(env) == 1 and sim.state_index(env, terminated=True) == 3
    # Found in the other order (from 2, the ending step first; 0 by the
    # jump): the same MDP.
    first = rlsp.TabularMdp.from_gymnasium(env, lambda e: [float(e.unwrapped.s)], adapter=Chain(3),
                                           reset_seeds=[0])
    env.reset(seed=0)
    env.unwrapped.s = 2
    late = rlsp.simulators.tabular_mdp(env, lambda e: [float(e.unwrapped.s)], adapter=_StartAt(Chain(3), 2))
    assert late.simulator.snapshots[:2] == [2, 1]  # the copy found before 1 itself
    assert keyed(first) == keyed(late)


class _StartAt:
    """An adapter whose reset states are all ``start`` (prepare moves there)."""

    def __init__(self, inner, start):
        self.inner, self.start = inner, start

    def prepare(self, env):
        env.unwrapped.s = self.start

    def __getattr__(self, name):
        return getattr(self.inner, name)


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
    one_hot = dict(obs_features=lambda obs: np.eye(free.observation_space.n)[int(obs)])
    for options in ({}, {"adapter": rlsp.simulators.ToyTextAdapter()},
                    {"adapter": rlsp.simulators.ToyTextAdapter(), **one_hot}):
        for env in (limited, free):
            env.reset(seed=0)
            # one step of the three, through the wrappers (action 0 never
            # ends an episode from the start of these three)
            assert not any(env.step(0)[2:4])
        features = {} if "obs_features" in options else {"features": toy_features}
        a = rlsp.TabularMdp.from_gymnasium(limited, **features, **options)
        b = rlsp.TabularMdp.from_gymnasium(free, **features, **options)
        assert keyed(a) == keyed(b)
        # the map works through the wrapper stack gym.make returns
        s0 = limited.unwrapped.s
        limited.unwrapped.s = free.unwrapped.s = b.simulator.snapshots[b.n_states // 2]
        assert a.state_index(limited) == b.state_index(free)
        a.restore(limited, 0)
        assert limited.unwrapped.s == a.simulator.snapshots[0]
        # The enumeration (its resets, the observations' replay) left the
        # TimeLimit counting from s_0's one step: two more, the second
        # truncated.
        limited.unwrapped.s = s0
        assert [limited.step(0)[3] for _ in range(2)] == [False, True]


def test_a_minigrid_environment_keeps_its_step_count_through_the_enumeration():
    pytest.importorskip("minigrid")
    env = gym.make("MiniGrid-Empty-5x5-v0", max_steps=4)
    env.reset(seed=0)
    env.step(0)
    env.step(0)  # two of its four steps
    rlsp.TabularMdp.from_gymnasium(env, obs_features=lambda obs: [float(obs["direction"])])
    assert env.unwrapped.step_count == 2
    assert [env.step(0)[3] for _ in range(2)] == [False, True]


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
    # two layouts, two reset states, each the state its reset leaves
    second = both.state_index(env)
    env.reset(seed=0)
    first = both.state_index(env)
    assert first != second and sorted([first, second]) == both.simulator.reset_states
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


def test_enumerating_leaves_the_environments_generator_as_it_found_it():
    # The resets reseed it and sampling reseeds it for each pair: the
    # generator the environment had comes back, its state untouched.
    env = gym.make("FrozenLake-v1", is_slippery=True)
    env.reset(seed=3)
    generator = env.unwrapped.np_random
    before = generator.bit_generator.state
    rlsp.TabularMdp.from_gymnasium(env, toy_features, adapter=rlsp.simulators.ToyTextAdapter(), samples_per_pair=5)
    assert env.unwrapped.np_random is generator and generator.bit_generator.state == before
