"""Gymnasium and MiniGrid environments as MDPs (rlsp.simulators): exact
conversion of published tables, enumeration through the simulator's own
step, empirical dynamics, the map back to the simulator, bad input."""

import copy
import pickle
from collections import deque

import gymnasium as gym
import numpy as np
import pytest

import rlsp
from rlsp.simulators import _enumerate

minigrid = pytest.importorskip("minigrid")

from minigrid.core.world_object import Box  # noqa: E402

from rlsp.simulators.minigrid import ACTION_NAMES  # noqa: E402
from rlsp.experiments.rooms import DOOR, ROOMS  # noqa: E402
from rlsp.simulators.minigrid import map_room  # noqa: E402


def toy_features(env):
    u = env.unwrapped
    s = int(u.s)
    n = u.observation_space.n
    # A position code and two fixed nonlinear functions of it: enough
    # features to make the gradient check see every part of the state.
    x = s / max(n - 1, 1)
    return [x, np.sin(3.0 * x), 1.0 if s % 2 else 0.0]


TOY = [
    ("FrozenLake-v1", {"is_slippery": False}),
    ("FrozenLake-v1", {"is_slippery": True}),
    ("CliffWalking-v1", {}),
    ("Taxi-v4", {}),
]


def published_dense(env):
    u = env.unwrapped
    n, na = u.observation_space.n, u.action_space.n
    P = np.zeros((n, na, n))
    for s in range(n):
        for a in range(na):
            for p, nxt, _, _ in u.P[s][a]:
                P[s, a, nxt] += p
    return P


def entered_only_by_ending(env):
    """The states that, from those reachable from the start distribution,
    only a "done" step enters (and no episode starts in): an independent
    reading of the table, the states whose rows become self-loops."""
    u = env.unwrapped
    plain = set(np.flatnonzero(u.initial_state_distrib).tolist())
    ended, queue = set(), deque(sorted(plain))
    while queue:
        s = queue.popleft()
        for a in u.P[s]:
            for p, nxt, _, done in u.P[s][a]:
                if p > 0 and done:
                    ended.add(nxt)
                elif p > 0 and nxt not in plain:
                    plain.add(nxt)
                    queue.append(nxt)
    assert not ended & plain  # none of these tables needs an absorbing copy
    return sorted(ended)


@pytest.mark.parametrize("name,kwargs", TOY)
def test_toy_text_converts_to_the_published_table(name, kwargs):
    env = gym.make(name, **kwargs)
    env.reset(seed=3)
    mdp = rlsp.TabularMdp.from_gymnasium(env, toy_features)
    n, na = mdp.n_states, mdp.n_actions
    ours = mdp.transitions.toarray().reshape(n, na, n)
    expected = published_dense(env)
    absorbing = entered_only_by_ending(env)
    for s in absorbing:
        # Termination is a property of the step: a state only a "done"
        # step enters absorbs, whatever the table lets it do.
        expected[s] = np.eye(n)[s]
    np.testing.assert_array_equal(ours, expected)
    np.testing.assert_array_equal(np.flatnonzero(mdp.simulator.terminal), absorbing)
    assert mdp.simulator.source == "published table"
    assert mdp.simulator.samples_per_pair is None
    # Where this changed the MDP (it converted the table's rows as they
    # were): CliffWalking's goal (47) could be left, Taxi's 4 states after
    # a drop-off could be driven on from; FrozenLake's holes and goal
    # already looped.
    changed = [s for s in absorbing if not np.array_equal(published_dense(env)[s], np.eye(n)[[s] * na])]
    assert len(changed) == {"FrozenLake-v1": 0, "CliffWalking-v1": 1, "Taxi-v4": 4}[name]


@pytest.mark.parametrize("name,kwargs", TOY)
def test_toy_text_gradient_equals_central_differences(name, kwargs):
    env = gym.make(name, **kwargs)
    env.reset(seed=0)
    for _ in range(3):
        env.unwrapped.step(1)
    p = rlsp.Problem.from_gymnasium(env, toy_features, horizon=4, theta_spec=[0.0, 0.0, 0.0], start="uniform")
    theta = np.array([0.4, -0.3, 0.2])
    _, grad = p.log_likelihood_gradient(theta)
    eps = 1e-6
    for f in range(3):
        e = np.zeros(3)
        e[f] = eps
        fd = (p.log_likelihood(theta + e) - p.log_likelihood(theta - e)) / (2 * eps)
        assert abs(fd - grad[f]) < 1e-6 * (1 + abs(fd))
    # s_0 is the environment's own state, and it is left there.
    assert p.observed_state == int(env.unwrapped.s)
    assert p.mdp.state_index(env) == p.observed_state


def test_reset_start_of_a_published_table_is_its_initial_distribution():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    p = rlsp.Problem.from_gymnasium(env, toy_features, horizon=3, theta_spec={"f0": 1.0})
    np.testing.assert_array_equal(p.start, env.unwrapped.initial_state_distrib)
    np.testing.assert_array_equal(p.theta_spec, [1.0, 0.0, 0.0])


# MiniGrid: enumeration through step.

SMALL = """
    # # # # #
    # > X K #
    # . d 0 #
    # # # # #
"""
#: SMALL in the compact form, one character per cell (G the goal, B the box).
SMALL_COMPACT = [
    "#####",
    "#>BK#",
    "#.dG#",
    "#####",
]


def small_room():
    # A key and a box the agent can pick up, carry and drop; a door.
    env = map_room(SMALL)
    env.reset(seed=0)
    return env


def built(rows):
    """A room's grid as MiniGrid encodes it, its size and the agent's start."""
    env = map_room(rows)
    env.reset(seed=0)
    u = env.unwrapped
    return u.grid.encode().tobytes(), (u.width, u.height), tuple(int(v) for v in u.agent_pos), int(u.agent_dir)


def test_a_room_map_in_tokens_builds_the_room_its_compact_form_does():
    assert built(SMALL) == built(SMALL_COMPACT)
    assert built(SMALL.splitlines()) == built(SMALL)
    for room in ROOMS:
        tokens = [" ".join({"G": "0", "B": "X"}.get(c, c) for c in row) for row in room.rows]
        assert built(tokens) == built(room.rows), room.name
    # every facing, and a token stacking the agent on what it can stand on
    for arrow, facing in zip("> v < ^".split(), range(4)):
        assert built(f"# # # #\n# {arrow} 0 #\n# # # #")[3] == facing
    env = map_room("# # # #\n# >0 d #\n# # # #")
    env.reset(seed=0)
    assert env.unwrapped.agent_pos == (1, 1) and env.unwrapped.grid.get(1, 1).type == "goal"
    assert built("# # #\n# <L #\n# # #")[2:] == ((1, 1), 2)


@pytest.mark.parametrize(
    "rows, message",
    [
        ("# # #\n# > G\n# # #", "room map row 2, column 5: unknown map character 'G' for a MiniGrid room "
         "(expected one of: . # 0 X D d K L ^ v > <); G and B are the compact form's goal and box"),
        (["###", "#>Z", "###"], "room map row 2, column 3: unknown map character 'Z' in a compact MiniGrid map, "
         "one character per cell (expected one of: # . G B D d K L > v < ^)"),
        ("\n\n  # # #\n  # . #\n", "room map row 1, column 1: the room map has no agent"),
        ("# # #\n# >K #", "room map row 2, column 3: the agent at (1,1) stands on a key"),
        ("# # #\n# > #\n# #", "room map row 3, column 1: ragged map: row 3 of the room map has 2 cells but row 1 has 3"),
        ("# > < #", "room map row 1, column 5: second agent in the room map at (2,0)"),
        ("# 0X #", "room map row 1, column 4: 'X' cannot share cell (1,0) with '0': a cell holds at most one object"),
        ("", "room map row 1, column 1: the room map is empty"),
        (["#>#", 3], "a room's map is a string or a list of strings"),
    ],
)
def test_a_bad_room_map_names_its_row_and_column(rows, message):
    with pytest.raises(rlsp.InvalidInputError) as e:
        map_room(rows)
    assert str(e.value).startswith(message), str(e.value)
    assert "\n" not in str(e.value)


def independent_key(env):
    u = env.unwrapped
    carried = None if u.carrying is None else (u.carrying.type, u.carrying.color)
    return (tuple(int(v) for v in u.agent_pos), int(u.agent_dir), carried, u.grid.encode().tobytes())


def independent_count(env, actions):
    """Breadth-first over deep copies of the environment, keyed by
    MiniGrid's own encoding: no rlsp code involved."""
    start = copy.deepcopy(env)
    seen = {independent_key(start): start}
    queue = deque([(start, False)])
    while queue:
        e, ended = queue.popleft()
        if ended:
            continue
        for a in actions:
            nxt = copy.deepcopy(e)
            nxt.unwrapped.step_count = 0
            _, _, terminated, _, _ = nxt.unwrapped.step(a)
            k = independent_key(nxt)
            if k not in seen:
                seen[k] = nxt
                queue.append((nxt, terminated))
    return len(seen)


def test_minigrid_count_equals_an_independent_breadth_first_count():
    env = small_room()
    adapter = rlsp.simulators.MiniGridAdapter()
    start = adapter.save(env)
    snapshots, counts, terminal, steps, _ = _enumerate.breadth_first(
        env, adapter, [start], max_states=100_000, samples_per_pair=1, seed=0, workers=1, progress=False
    )
    adapter.restore(env, start)
    assert len(snapshots) == independent_count(env, list(range(7)))
    assert len(snapshots) > 600
    assert steps == 7 * int((~terminal).sum())


def test_minigrid_transitions_replay_the_real_environment():
    room = DOOR
    env, p = room.problem()
    mdp = p.mdp
    actions = mdp.simulator.action_values
    P = mdp.transitions.tocsr()
    rng = np.random.default_rng(7)
    for episode in range(30):
        real = room.env()
        real.reset(seed=0)
        s = mdp.state_index(real)
        ended = False
        for t in range(25):
            a = int(rng.integers(len(actions)))
            row = P[s * mdp.n_actions + a]
            assert row.nnz == 1
            nxt = int(row.indices[0])
            if ended:
                assert nxt == s  # absorbing
                continue
            real.unwrapped.step_count = 0
            _, _, ended, _, _ = real.unwrapped.step(actions[a])
            assert mdp.state_index(real) == nxt
            # and the state the MDP restores is the real one, by MiniGrid's
            # own encoding
            mdp.restore(env, nxt)
            assert independent_key(env) == independent_key(real)
            s = nxt


def test_minigrid_default_features_and_noop():
    env, p = DOOR.problem()
    assert p.feature_names == ["door_yellow_open", "door_yellow_locked", "on_goal", "on_lava"]
    assert p.mdp.noop == DOOR.actions.index("done")
    np.testing.assert_array_equal(p.features[p.observed_state], [0, 0, 0, 0])
    # the environment is left in s_0
    assert independent_key(env) == independent_key(DOOR.env())


def test_carrying_and_boxes_restore_by_value():
    env = small_room()
    adapter = rlsp.simulators.MiniGridAdapter()
    a = adapter.save(env)
    # pick up the box in front of the agent
    env.unwrapped.step(ACTION_NAMES.index("pickup"))
    held = adapter.save(env)
    assert env.unwrapped.carrying is not None and env.unwrapped.carrying.type == "box"
    adapter.restore(env, a)
    assert env.unwrapped.carrying is None and env.unwrapped.grid.get(2, 1).type == "box"
    adapter.restore(env, held)
    assert env.unwrapped.carrying.type == "box" and env.unwrapped.grid.get(2, 1) is None
    # breaking the box (toggle) empties its cell; the snapshot before it
    # brings it back
    adapter.restore(env, a)
    env.unwrapped.step(ACTION_NAMES.index("toggle"))
    assert env.unwrapped.grid.get(2, 1) is None and env.unwrapped.carrying is None
    adapter.restore(env, a)
    assert env.unwrapped.grid.get(2, 1).type == "box"
    adapter.restore(env, held)
    # Two fresh copies of one state save to equal snapshots.
    assert adapter.save(copy.deepcopy(env)) == held


def test_workers_give_the_same_mdp(monkeypatch):
    import concurrent.futures

    monkeypatch.setattr(_enumerate, "_PARALLEL_LEVEL", 1)
    submitted = []

    class Counting(concurrent.futures.ProcessPoolExecutor):
        def submit(self, *args, **kwargs):
            submitted.append(1)
            return super().submit(*args, **kwargs)

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", Counting)
    env = DOOR.env()
    one = rlsp.TabularMdp.from_gymnasium(env, actions=DOOR.actions)
    two = rlsp.TabularMdp.from_gymnasium(env, actions=DOOR.actions, workers=2)
    assert submitted  # the worker processes did the expanding
    assert (one.transitions != two.transitions).nnz == 0
    np.testing.assert_array_equal(one.features, two.features)


def test_pickled_mdp_keeps_the_map_to_the_simulator():
    env, p = DOOR.problem()
    q = pickle.loads(pickle.dumps(p))
    assert q.mdp.state_index(env) == p.observed_state
    fresh = DOOR.env()
    assert q.mdp.state_index(fresh) == p.observed_state
    m = pickle.loads(pickle.dumps(p.mdp))
    m.restore(fresh, 0)
    assert m.state_index(fresh) == 0


def test_rollouts_in_the_simulator_agree_with_the_evaluation():
    env, p = DOOR.problem()
    e = p.evaluate("rlsp", robot_horizon=DOOR.robot_horizon)
    mean, se = rlsp.simulators.rollout_return(env, p, e, episodes=20)
    # The robot's plan is deterministic, and so is MiniGrid: every rollout
    # is the evaluation's trajectory.
    assert se == 0.0
    assert abs(mean - e.achieved) < 1e-9


# Stochastic simulators: empirical dynamics.


def test_empirical_dynamics_approach_the_exact_table():
    exact_env = gym.make("FrozenLake-v1", is_slippery=True)
    exact_env.reset(seed=0)
    for _ in range(2):
        exact_env.unwrapped.step(2)
    exact = rlsp.Problem.from_gymnasium(exact_env, toy_features, horizon=5, theta_spec=[0, 0, 0], start="uniform")
    theta_exact = exact.infer().theta
    errors, ses = [], []
    for k in (10, 100, 1000):
        env = gym.make("FrozenLake-v1", is_slippery=True)
        env.reset(seed=0)
        for _ in range(2):
            env.unwrapped.step(2)
        env.unwrapped.s = exact_env.unwrapped.s
        p = rlsp.Problem.from_gymnasium(
            env, toy_features, horizon=5, theta_spec=[0, 0, 0], start="uniform", samples_per_pair=k, seed=1
        )
        sim = p.mdp.simulator
        assert sim.samples_per_pair == k
        assert sim.n_samples == k * p.mdp.n_states * p.mdp.n_actions - k * int(sim.terminal.sum()) * p.mdp.n_actions
        # toy-text states are the env's own integers: compare entry by entry
        order = np.array(sim.snapshots)
        dense = p.mdp.transitions.toarray().reshape(len(order), 4, len(order))
        ours = np.zeros((16, 4, 16))
        ours[np.ix_(order, range(4), order)] = dense
        assert np.abs(ours - published_dense(env)).max() < 6 * sim.max_standard_error + 1e-12
        errors.append(np.abs(p.infer().theta - theta_exact).max())
        ses.append(sim.max_standard_error)
    assert ses[0] > ses[1] > ses[2]
    assert errors[2] < errors[0]
    assert errors[2] < 0.05


# Bad input.


class NoState(gym.Env):
    """An environment rlsp knows no way to save."""

    observation_space = gym.spaces.Discrete(2)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, action):
        return 0, 0.0, False, False, {}


def test_an_environment_that_cannot_be_restored_is_refused():
    with pytest.raises(rlsp.InvalidInputError, match="NoState keeps no state in its attributes that rlsp can save and restore; pass adapter="):
        rlsp.TabularMdp.from_gymnasium(NoState(), lambda e: [0.0])


class BrokenRestore:
    """An adapter whose restore fails, as a simulator that cannot go back."""

    def save(self, env):
        return int(env.unwrapped.s)

    def restore(self, env, snapshot):
        raise RuntimeError("this simulator cannot go back")

    def actions(self, env):
        return [0, 1]

    def step(self, env, action):
        return False


def test_a_failing_adapter_is_one_error_of_the_package():
    env = gym.make("FrozenLake-v1")
    env.reset(seed=0)
    with pytest.raises(rlsp.InvalidInputError, match="the simulator failed restoring state 0 .RuntimeError: this simulator cannot go back"):
        rlsp.TabularMdp.from_gymnasium(env, toy_features, adapter=BrokenRestore())
    with pytest.raises(rlsp.InvalidInputError, match=r"features\(env\) failed in state 0 \(KeyError"):
        rlsp.TabularMdp.from_gymnasium(env, lambda e: {}["x"])


def test_max_states_exceeded_is_one_error_and_nothing_partial():
    env = DOOR.env()
    with pytest.raises(rlsp.InvalidInputError, match="more than max_states = 20 states"):
        rlsp.TabularMdp.from_gymnasium(env, actions=DOOR.actions, max_states=20)
    # the environment is back in s_0
    assert independent_key(env) == independent_key(DOOR.env())


@pytest.mark.parametrize(
    "features,message",
    [
        (lambda e: [1.0, 2.0] if e.unwrapped.agent_dir == 0 else [1.0], "every state needs the same features"),
        (lambda e: [float("nan")], "must be finite"),
        (lambda e: [[1.0]], "must return a vector"),
        (lambda e: ["x"], "did not return numbers"),
        (lambda e: [], "empty vector"),
    ],
)
def test_bad_features_are_refused(features, message):
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.TabularMdp.from_gymnasium(DOOR.env(), features, actions=DOOR.actions)


def test_an_observed_state_outside_the_enumeration_is_refused():
    env = DOOR.env()
    # A box where the room has none: no state reachable from the reset.
    env.unwrapped.grid.set(1, 3, Box("green"))
    with pytest.raises(rlsp.InvalidInputError, match="not among the 144 states reachable"):
        rlsp.TabularMdp.from_gymnasium(env, actions=DOOR.actions)
    env, p = DOOR.problem()
    env.unwrapped.grid.set(1, 3, Box("green"))
    with pytest.raises(rlsp.InvalidInputError, match="not among the 144 states of the MDP"):
        p.mdp.state_index(env)


@pytest.mark.parametrize(
    "options,message",
    [
        ({"max_states": 0}, r"max_states must be an integer in 1\.\.9223372036854775807, got 0"),
        ({"max_states": 2**70}, r"max_states must be an integer in 1\.\.9223372036854775807, got 1180591620717411303424"),
        ({"max_states": "9"}, r"max_states must be an integer in 1\.\.9223372036854775807, got '9'"),
        ({"samples_per_pair": 0}, r"samples_per_pair must be an integer in 1\.\.1000000, got 0"),
        ({"samples_per_pair": 2**70}, r"samples_per_pair must be an integer in 1\.\.1000000, got 1180591620717411303424"),
        ({"workers": 0}, r"workers must be an integer in 1\.\.1024, got 0"),
        ({"workers": 2**70}, r"workers must be an integer in 1\.\.1024"),
        ({"noop": -1}, r"noop must be an integer >= 0, got -1"),
        ({"noop": 2**70}, r"noop must be an integer in 0\.\.6, got 1180591620717411303424"),
        ({"reset_seeds": 5}, "reset_seeds must be a list of seeds"),
        ({"reset_seeds": [-1]}, r"each of reset_seeds must be an integer in 0\.\.18446744073709551615, got -1"),
        ({"reset_seeds": [0, 2**70]}, r"each of reset_seeds must be an integer in 0\.\.18446744073709551615, got 1180591620717411303424"),
        ({"reset_seeds": [0.5]}, r"each of reset_seeds must be an integer in 0\.\.18446744073709551615, got 0.5"),
        ({"feature_names": 3}, r"feature_names must be a list of strings, one per feature, got 3"),
        ({"feature_names": "ab"}, r"feature_names must be a list of strings, one per feature, got 'ab'"),
        ({"feature_names": ["a", 2]}, r"feature_names must be a list of strings, one per feature, got 2 in it"),
        ({"seed": -1}, "seed must be an integer"),
        ({"deterministic": "yes"}, "deterministic must be True or False"),
        ({"deterministic": True, "samples_per_pair": 3}, "deterministic=True and samples_per_pair=3 contradict"),
        ({"actions": ["jump"]}, "MiniGrid has no action 'jump'"),
        ({"reset_seeds": []}, "reset_seeds is empty"),
    ],
)
def test_bad_options_are_refused(options, message):
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.TabularMdp.from_gymnasium(DOOR.env(), **options)


def test_an_mdp_without_a_simulator_has_no_map():
    mdp = rlsp.Problem.by_name("room/default").mdp
    assert mdp.simulator is None
    with pytest.raises(rlsp.InvalidInputError, match="not made from a simulator"):
        mdp.state_index(DOOR.env())


def test_rollouts_of_a_stochastic_simulator_agree_within_their_error():
    env = gym.make("FrozenLake-v1", is_slippery=True)
    env.reset(seed=0)
    features = lambda e: [e.unwrapped.s // 4 / 3, e.unwrapped.s % 4 / 3]  # noqa: E731
    p = rlsp.Problem.from_gymnasium(env, features, horizon=4, theta_spec=[1, 1], theta_true=[1, 1])
    e = p.evaluate("spec", robot_horizon=8)
    mean, se = rlsp.simulators.rollout_return(env, p, e, episodes=3000, seed=5)
    assert se > 0
    assert abs(mean - e.achieved) < 4 * se


def test_environments_that_hold_their_own_objects_are_refused():
    env = gym.make("MiniGrid-Unlock-v0")
    env.reset(seed=0)
    with pytest.raises(rlsp.InvalidInputError, match=r"UnlockEnv keeps its own references to grid objects \(self.door\)"):
        rlsp.TabularMdp.from_gymnasium(env)


def test_the_environment_is_left_in_s0_when_enumeration_is_refused():
    from test_termination import Chain

    env = gym.make("FrozenLake-v1")
    env.reset(seed=0)
    env.unwrapped.s = 2
    with pytest.raises(rlsp.InvalidInputError, match="must be finite"):
        rlsp.TabularMdp.from_gymnasium(env, lambda e: [float("nan")], adapter=Chain())
    assert env.unwrapped.s == 2


def test_an_environment_without_a_state_is_refused():
    never_reset = gym.make("FrozenLake-v1")
    mdp = rlsp.TabularMdp.from_gymnasium(never_reset, toy_features)
    with pytest.raises(rlsp.InvalidInputError, match="no state yet; call env.reset"):
        mdp.state_index(never_reset)
    # so a problem needs an observed state: refused, not a state made up
    with pytest.raises(rlsp.InvalidInputError, match="no state yet; call env.reset"):
        rlsp.Problem.from_gymnasium(gym.make("FrozenLake-v1"), toy_features, horizon=2, theta_spec=[0, 0, 0])
    fresh = map_room(SMALL)  # not reset: no grid
    with pytest.raises(rlsp.InvalidInputError, match="call env.reset"):
        rlsp.TabularMdp.from_gymnasium(fresh)


def test_the_older_home_of_the_rooms_still_imports():
    import rlsp.experiments.rooms as rooms
    import rlsp.simulators.minigrid as minigrid
    import rlsp.simulators.rooms as old

    assert old.DOOR is rooms.DOOR and old.ROOMS is rooms.ROOMS and old.Room is rooms.Room
    assert old.map_room is minigrid.map_room


def test_a_gymnasium_problem_renders_through_its_own_environment():
    env = gym.make("FrozenLake-v1", is_slippery=False, render_mode="ansi")
    env.reset(seed=0)
    p = rlsp.Problem.from_gymnasium(
        env, lambda e: [e.unwrapped.s // 4, e.unwrapped.s % 4], horizon=2, theta_spec=[0, 0]
    )
    here = p.mdp.state_index(env)
    other = (here + 5) % p.mdp.n_states
    picture = p.render(other, env=env)
    # The same as restoring the state by hand and asking the environment.
    p.mdp.restore(env, other)
    expected = env.render()
    p.mdp.restore(env, here)
    assert picture == expected
    assert picture != p.render(here, env=env)
    # The environment is put back where it was.
    assert p.mdp.state_index(env) == here
    with pytest.raises(rlsp.InvalidInputError, match=r"pass env="):
        p.render(other)
    with pytest.raises(rlsp.InvalidInputError):
        p.render(p.mdp.n_states, env=env)
