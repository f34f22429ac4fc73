"""Environments whose state is their instance attributes, enumerated with
no adapter code (rlsp.simulators.AttributeAdapter), and the checks every
adapter passes through (a restore that does nothing, an unhashable
snapshot, a step returning Gymnasium's 5-tuple, a stochastic simulator
taken as deterministic)."""

import copy
import enum
import pickle
from collections import deque

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import rlsp
from rlsp.simulators import AttributeAdapter
from rlsp.simulators.attributes import freeze, matches, thaw
from rlsp.simulators._snapshot import checker


class Light(enum.Enum):
    OFF = 0
    ON = 1


class PlainGrid(gym.Env):
    """A 4 x 3 room written as a third party would: the agent's position a
    numpy array moved in place, a switch that, once stepped on in the light,
    stays on (a bool), a lamp toggled by action 4 (an enum), the goal ending
    the episode once the switch is on. Constants: a dict of directions, a set of walls,
    a name, the spaces."""

    metadata = {"render_modes": []}

    def __init__(self):
        self.observation_space = spaces.Box(0, 3, (4,), np.int64)
        self.action_space = spaces.Discrete(5)
        self.directions = {0: np.array([1, 0]), 1: np.array([-1, 0]), 2: np.array([0, 1]), 3: np.array([0, -1])}
        self.walls = {(1, 1), (2, 1)}
        self.size = (4, 3)
        self.name = "plain"
        self.switch, self.goal = (3, 0), (3, 2)
        self.pos = None
        self.switched = False
        self.light = Light.OFF

    def _obs(self):
        return np.array([self.pos[0], self.pos[1], int(self.switched), self.light.value])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = np.array([0, 0])
        self.switched = False
        self.light = Light.OFF
        return self._obs(), {}

    def step(self, action):
        if action == 4:
            self.light = Light.ON if self.light is Light.OFF else Light.OFF
        else:
            nxt = self.pos + self.directions[int(action)]
            inside = 0 <= nxt[0] < self.size[0] and 0 <= nxt[1] < self.size[1]
            if inside and tuple(nxt) not in self.walls:
                self.pos += self.directions[int(action)]  # in place
        if tuple(self.pos) == self.switch and self.light is Light.ON:
            self.switched = True
        terminated = tuple(self.pos) == self.goal and self.switched
        return self._obs(), float(terminated), terminated, False, {}


def key(env):
    u = env.unwrapped
    return (tuple(int(v) for v in u.pos), bool(u.switched), u.light)


def independent_count(env, key_of=key):
    """Breadth-first over deep copies, keyed by hand (``key_of``): no rlsp
    code."""
    start = copy.deepcopy(env)
    seen = {key_of(start)}
    queue = deque([(start, False)])
    while queue:
        e, ended = queue.popleft()
        if ended:
            continue
        for a in range(5):
            nxt = copy.deepcopy(e)
            _, _, terminated, _, _ = nxt.unwrapped.step(a)
            if key_of(nxt) not in seen:
                seen.add(key_of(nxt))
                queue.append((nxt, terminated))
    return len(seen)


def features(env):
    u = env.unwrapped
    return [float(tuple(u.pos) == u.goal), float(u.switched), float(u.light is Light.ON)]


def reset_grid(seed=0):
    env = PlainGrid()
    env.reset(seed=seed)
    return env


def test_an_attribute_environment_enumerates_with_no_adapter_to_the_independent_count():
    env = reset_grid()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    n = independent_count(reset_grid())
    # By hand: 12 cells less 2 walls = 10; the switch off on the 9 cells
    # other than the switch cell with the lamp either way, and on the switch
    # cell in the dark: 19; on, on all 10 cells with the lamp either way:
    # 20; 39 in all.
    assert mdp.n_states == n == 39
    assert isinstance(mdp.simulator.adapter, AttributeAdapter)
    assert mdp.simulator.adapter.attributes == ["directions", "walls", "size", "name", "switch", "goal", "pos",
                                               "switched", "light"]
    # the environment is left where it was
    assert key(env) == key(reset_grid())


class ShiftingGrid(PlainGrid):
    """PlainGrid whose constants change in place in one cell, and nothing
    else with them: there the lamp's action also flips the east step
    between one and two cells (an array inside the dict of directions,
    written in place) and opens or closes the wall at (2, 1) (the set of
    walls, changed in place)."""

    def step(self, action):
        if action == 4 and tuple(self.pos) == (0, 2):
            self.directions[0][0] = 3 - self.directions[0][0]
            if (2, 1) in self.walls:
                self.walls.discard((2, 1))
            else:
                self.walls.add((2, 1))
        return super().step(action)


def test_constants_changed_in_place_are_state_to_the_independent_count():
    # Save checks a constant against its reset value fast (arrays by their
    # bytes, sets item by item): a change in place must still make a state.
    def shifting_key(env):
        u = env.unwrapped
        return key(env) + (int(u.directions[0][0]), frozenset(u.walls))

    start = ShiftingGrid()
    start.reset(seed=0)
    independent = independent_count(start, shifting_key)
    env = ShiftingGrid()
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    # More than PlainGrid's 39: the flipped step and the opened wall are
    # states of their own.
    assert mdp.n_states == independent > 39
    # and each state restores to its own constants
    for i in range(mdp.n_states):
        mdp.restore(env, i)
        assert mdp.state_index(env) == i


def test_an_adapter_used_again_keeps_each_calls_own_s0():
    adapter = AttributeAdapter()
    moved = reset_grid()
    moved.step(0)  # s_0 one cell east of the reset cell
    first = rlsp.Problem.from_gymnasium(moved, features, adapter=adapter, horizon=1, theta_spec=[0, 0, 0])
    again = rlsp.Problem.from_gymnasium(reset_grid(), features, adapter=adapter, horizon=1, theta_spec=[0, 0, 0])
    probe = reset_grid()
    first.mdp.restore(probe, first.observed_state)
    assert tuple(probe.unwrapped.pos) == (1, 0)
    again.mdp.restore(probe, again.observed_state)
    assert key(probe) == key(reset_grid())


def test_the_mdp_replays_the_real_environment_step_for_step():
    env = reset_grid()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    P = mdp.transitions.tocsr()
    rng = np.random.default_rng(3)
    probe = reset_grid()
    for episode in range(40):
        real = reset_grid()
        s = mdp.state_index(real)
        ended = False
        for t in range(20):
            a = int(rng.integers(5))
            row = P[s * mdp.n_actions + a]
            assert row.nnz == 1
            nxt = int(row.indices[0])
            if ended:
                assert nxt == s  # absorbing
                continue
            _, _, ended, _, _ = real.step(a)
            assert mdp.state_index(real) == nxt
            mdp.restore(probe, nxt)
            assert key(probe) == key(real)
            np.testing.assert_array_equal(mdp.features[nxt], features(real))
            s = nxt


def test_snapshots_are_copies_never_aliases():
    env = reset_grid()
    adapter = AttributeAdapter()
    before = adapter.save(env)
    env.step(0)  # moves self.pos in place
    assert adapter.save(env) != before
    adapter.restore(env, before)
    assert key(env) == ((0, 0), False, Light.OFF)
    first = env.unwrapped.pos
    env.step(0)
    adapter.restore(env, before)
    # a fresh array each time: stepping never wrote into the snapshot
    assert env.unwrapped.pos is not first
    assert key(env) == ((0, 0), False, Light.OFF)
    # equal states give equal, hashable snapshots, from another instance too
    assert adapter.save(copy.deepcopy(env)) == before
    assert hash(adapter.save(reset_grid())) == hash(before)


def test_constants_are_one_marker_and_left_alone():
    env = reset_grid()
    adapter = AttributeAdapter()
    snap = adapter.save(env)
    names = adapter.attributes
    # np_random and the spaces are not attributes of the snapshot
    assert "np_random" not in names and "_np_random" not in names and "action_space" not in names
    # the constants are the shared marker
    markers = {n for n, v in zip(names, snap) if v is rlsp.simulators.attributes.SAME}
    assert {"directions", "walls", "size", "name", "switch", "goal"} <= markers
    directions = env.unwrapped.directions
    env.step(0)
    adapter.restore(env, snap)
    assert env.unwrapped.directions is directions  # not rebuilt


def test_named_attributes_and_their_refusals():
    env = reset_grid()
    adapter = AttributeAdapter(attributes=["pos", "switched", "light"])
    mdp = rlsp.TabularMdp.from_gymnasium(env, features, adapter=adapter)
    assert mdp.n_states == 39
    assert adapter.attributes == ["pos", "switched", "light"]
    with pytest.raises(rlsp.InvalidInputError, match="PlainGrid has no attribute 'where' after reset"):
        rlsp.TabularMdp.from_gymnasium(reset_grid(), features, adapter=AttributeAdapter(attributes=["where"]))
    with pytest.raises(rlsp.InvalidInputError, match="attributes must be a list of attribute names"):
        AttributeAdapter(attributes="pos")
    with pytest.raises(rlsp.InvalidInputError, match="attributes is empty"):
        AttributeAdapter(attributes=[])


class Widget:
    """An object AttributeAdapter has no way to compare."""


def test_an_attribute_it_cannot_snapshot_is_named():
    env = reset_grid()
    env.unwrapped.helper = Widget()
    with pytest.raises(
        rlsp.InvalidInputError,
        match=r"AttributeAdapter cannot snapshot PlainGrid.helper \(a Widget: .*name the state attributes without it, "
        r"AttributeAdapter\(attributes=\[...\]\), or write an adapter",
    ):
        rlsp.TabularMdp.from_gymnasium(env, features)
    # nested: the path inside the attribute is named
    env = reset_grid()
    env.unwrapped.extras = {"w": [1, Widget()]}
    with pytest.raises(rlsp.InvalidInputError, match=r"PlainGrid.extras\['w'\]\[1\] \(a Widget"):
        rlsp.TabularMdp.from_gymnasium(env, features)
    # naming the state leaves it out
    mdp = rlsp.TabularMdp.from_gymnasium(env, features, adapter=AttributeAdapter(attributes=["pos", "switched", "light"]))
    assert mdp.n_states == 39


def test_a_pickled_mdp_maps_a_fresh_environment():
    env = reset_grid()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    m = pickle.loads(pickle.dumps(mdp))
    fresh = reset_grid()
    for _ in range(3):
        fresh.step(0)
    assert m.state_index(fresh) == mdp.state_index(fresh)
    m.restore(fresh, 5)
    assert m.state_index(fresh) == 5


def test_a_state_outside_the_mdp_is_named():
    env = reset_grid()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    env.unwrapped.pos = np.array([1, 1])  # a wall
    with pytest.raises(rlsp.simulators.UnknownStateError, match=r"state \(.*pos=array\(\[1, 1\]\).*\) is not among the 39"):
        mdp.state_index(env)


def test_an_environment_of_another_class_is_refused():
    env = reset_grid()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    lake = gym.make("FrozenLake-v1")
    lake.reset(seed=0)
    with pytest.raises(rlsp.InvalidInputError, match="the MDP was made from a PlainGrid, not a FrozenLakeEnv"):
        mdp.state_index(lake)
    with pytest.raises(rlsp.InvalidInputError, match="the MDP was made from a PlainGrid, not a FrozenLakeEnv"):
        mdp.restore(lake, 0)


# Checks of every adapter.


class Forgetful:
    """Saves the grid's state but its restore does nothing."""

    def save(self, env):
        return key(env)

    def restore(self, env, snapshot):
        pass

    def actions(self, env):
        return list(range(5))

    def step(self, env, action):
        _, _, terminated, _, _ = env.unwrapped.step(action)
        return terminated


class ArraySnapshot(Forgetful):
    def save(self, env):
        return (env.unwrapped.pos.copy(), env.unwrapped.switched)


class FiveTuple(Forgetful):
    def restore(self, env, snapshot):
        u = env.unwrapped
        u.pos, u.switched, u.light = np.array(snapshot[0]), snapshot[1], snapshot[2]

    def step(self, env, action):
        return env.unwrapped.step(action)


class NoActions(FiveTuple):
    def actions(self, env):
        return []


class LeavesOutTheLamp(FiveTuple):
    """Saves where the agent is and the switch, not the lamp: whether
    stepping onto the switch turns it on depends on how the last steps left
    the lamp."""

    def save(self, env):
        return (tuple(int(v) for v in env.unwrapped.pos), env.unwrapped.switched)

    def restore(self, env, snapshot):
        env.unwrapped.pos = np.array(snapshot[0])
        env.unwrapped.switched = snapshot[1]

    def step(self, env, action):
        _, _, terminated, _, _ = env.unwrapped.step(action)
        return terminated


@pytest.mark.parametrize(
    "adapter,message",
    [
        (Forgetful(), r"the adapter does not restore: save\(\) after restore\(snapshot\) gave another snapshot"),
        (ArraySnapshot(), "save returned a snapshot holding a ndarray, which cannot be hashed; a snapshot must be hashable"),
        (FiveTuple(), "the adapter's step must return a bool .*, got a tuple; return terminated, not the 5-tuple"),
        (NoActions(), r"the adapter's actions\(env\) is empty"),
        (LeavesOutTheLamp(), "twice gave two different outcomes: the environment is stochastic, or the adapter's "
                               "snapshot leaves out part of the state"),
    ],
)
def test_an_adapter_that_lies_is_refused(adapter, message):
    env = reset_grid()
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.TabularMdp.from_gymnasium(env, features, adapter=adapter)


def test_a_stochastic_simulator_is_not_taken_as_deterministic():
    env = gym.make("FrozenLake-v1", is_slippery=True)
    env.reset(seed=0)
    feats = lambda e: [float(e.unwrapped.s)]  # noqa: E731
    with pytest.raises(rlsp.InvalidInputError, match="pass samples_per_pair=k .or, where it publishes env.unwrapped.P"):
        rlsp.TabularMdp.from_gymnasium(env, feats, adapter=rlsp.simulators.ToyTextAdapter())
    # the user's promise skips the check (and gets one sample per pair)
    mdp = rlsp.TabularMdp.from_gymnasium(env, feats, adapter=rlsp.simulators.ToyTextAdapter(), deterministic=True)
    assert mdp.simulator.samples_per_pair == 1
    # sampling, and the exact table, are as before
    assert rlsp.TabularMdp.from_gymnasium(env, feats, adapter=rlsp.simulators.ToyTextAdapter(),
                                          samples_per_pair=20).n_states == 16
    assert rlsp.TabularMdp.from_gymnasium(env, feats).simulator.source == "published table"


class CountingSteps(AttributeAdapter):
    def __init__(self):
        super().__init__()
        self.steps = 0

    def step(self, env, action):
        self.steps += 1
        return super().step(env, action)


def test_deterministic_gives_the_same_mdp_with_half_the_steps():
    counted = [CountingSteps(), CountingSteps()]
    checked = rlsp.TabularMdp.from_gymnasium(reset_grid(), features, adapter=counted[0])
    promised = rlsp.TabularMdp.from_gymnasium(reset_grid(), features, adapter=counted[1], deterministic=True)
    # each pair stepped once when promised, twice (the check) otherwise
    assert counted[1].steps == promised.simulator.n_samples > 0
    assert counted[0].steps == 2 * counted[1].steps
    assert (checked.transitions != promised.transitions).nnz == 0
    np.testing.assert_array_equal(checked.features, promised.features)


def test_the_lamp_left_out_gives_a_wrong_mdp_only_when_promised_deterministic():
    # What the check protects against: without it, one silent, wrong MDP.
    wrong = rlsp.TabularMdp.from_gymnasium(reset_grid(), lambda e: [0.0], adapter=LeavesOutTheLamp(), deterministic=True)
    # Its snapshots tell apart at most the 10 cells with the switch on or
    # off: 20 states at most, where the world has 39.
    assert wrong.n_states <= 20


class Pantry(gym.Env):
    """Two actions, each putting one item in a dict (in the order taken):
    "a" then "b" and "b" then "a" fill the same dict in different orders."""

    metadata = {"render_modes": []}

    def __init__(self):
        self.observation_space = spaces.Discrete(4)
        self.action_space = spaces.Discrete(2)
        self.items = {}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.items = {}
        return 0, {}

    def step(self, action):
        self.items.setdefault("ab"[int(action)], True)
        return len(self.items), 0.0, False, False, {}


def test_a_dict_filled_in_two_orders_is_one_state():
    env = Pantry()
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, lambda e: [float(len(e.unwrapped.items))])
    # {}, {a}, {b}, {a, b}: not a fifth for {b, a}
    assert mdp.n_states == 4
    both = {i for i in range(4) if mdp.features[i, 0] == 2.0}
    assert len(both) == 1
    P = mdp.transitions.toarray().reshape(4, 2, 4)
    after_a = int(np.argmax(P[int(np.argmax(P[0, 0])), 1]))
    after_b = int(np.argmax(P[int(np.argmax(P[0, 1])), 0]))
    assert after_a == after_b == next(iter(both))


class Ticks(gym.Env):
    """A counter under a renderer's name (``self.clock``, state), counting
    up to 3, and a ``window`` that is None until rendered (not state)."""

    metadata = {"render_modes": []}

    def __init__(self):
        self.observation_space = spaces.Discrete(4)
        self.action_space = spaces.Discrete(1)
        self.clock = 0
        self.window = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.clock = 0
        return 0, {}

    def step(self, action):
        self.clock = min(self.clock + 1, 3)
        return self.clock, 0.0, False, False, {}


def test_a_renderers_name_holding_state_is_state():
    env = Ticks()
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env)
    assert mdp.n_states == 4
    assert mdp.simulator.adapter.attributes == ["clock"]


class LateAttribute(Ticks):
    """``last`` set by the first step, never by reset."""

    def step(self, action):
        self.last = self.clock
        return super().step(action)


def test_an_attribute_appearing_after_the_reset_is_refused_by_name():
    env = LateAttribute()
    env.reset(seed=0)
    with pytest.raises(rlsp.InvalidInputError, match=r"LateAttribute\.last appeared after the reset.*set it in reset\(\)"):
        rlsp.TabularMdp.from_gymnasium(env)
    # named, the state is what was named
    env = LateAttribute()
    env.reset(seed=0)
    assert rlsp.TabularMdp.from_gymnasium(env, adapter=AttributeAdapter(attributes=["clock"])).n_states == 4


def test_the_attributes_and_their_reference_are_the_first_resets():
    env = reset_grid()
    env.step(4)  # the light on: s_0 is not the reset state
    env.step(0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    sim = mdp.simulator
    (start,) = sim.reset_states
    # the reset state is the one whose every attribute is as at the reset
    assert sim.describe(sim.snapshots[start]) == "every attribute as at the first reset"
    observed = mdp.state_index(env)
    assert observed != start
    assert "light=<Light.ON: 1>" in sim.describe(sim.snapshots[observed])
    # and the environment is back in s_0
    assert tuple(env.pos) == (1, 0) and env.light is Light.ON


class Reversed(gym.ActionWrapper):
    def action(self, action):
        return 4 - int(action)


def test_obs_features_replay_the_enumerations_step_and_leave_the_wrappers_as_they_were():
    def of_obs(obs):
        return np.asarray(obs, dtype=np.float64)

    bare = rlsp.TabularMdp.from_gymnasium(reset_grid(), obs_features=of_obs)
    env = gym.wrappers.TimeLimit(Reversed(PlainGrid()), max_episode_steps=4)
    env.reset(seed=0)
    env.step(3)  # through Reversed: action 1, a wall; one step of the four
    mdp = rlsp.TabularMdp.from_gymnasium(env, obs_features=of_obs)
    assert mdp.n_states == bare.n_states == 39
    assert (mdp.transitions != bare.transitions).nnz == 0
    np.testing.assert_array_equal(mdp.features, bare.features)
    # TimeLimit counts on from its one step: three more before truncation
    truncated = [env.step(3)[3] for _ in range(3)]
    assert truncated == [False, False, True]


class BadReset(PlainGrid):
    def __init__(self, returns):
        super().__init__()
        self.returns = returns

    def reset(self, *, seed=None, options=None):
        out = super().reset(seed=seed)
        if self.returns == "raise":
            raise RuntimeError("no reset today")
        return out[0] if self.returns == "obs" else out


@pytest.mark.parametrize("returns,message", [
    ("raise", r"could not reset the environment with seed 0: RuntimeError: no reset today"),
    ("obs", r"env.reset\(seed=0\) returned ndarray .*not \(observation, info\)"),
])
def test_a_failing_or_odd_reset_is_one_invalid_input_error(returns, message):
    env = BadReset("pair")
    env.reset(seed=0)
    env.returns = returns
    with pytest.raises(rlsp.InvalidInputError, match=message):
        rlsp.TabularMdp.from_gymnasium(env, features)


@pytest.mark.parametrize("actions,message", [
    ([0, 1.5], r"each of actions must be an integer .*got 1.5"),
    ([0, "up"], r"each of actions must be an integer .*got 'up'"),
    ([True], r"each of actions must be an integer .*got True"),
    ([0, 0], r"actions must be distinct"),
    ("01", r"actions must be a list"),
])
def test_attribute_adapter_actions_are_checked(actions, message):
    with pytest.raises(rlsp.InvalidInputError, match=message):
        AttributeAdapter(actions=actions)


def test_attributes_given_as_a_generator_are_read_once():
    adapter = AttributeAdapter(attributes=(n for n in ["pos", "switched", "light"]))
    mdp = rlsp.TabularMdp.from_gymnasium(reset_grid(), features, adapter=adapter)
    assert adapter.attributes == ["pos", "switched", "light"] and mdp.n_states == 39
    with pytest.raises(rlsp.InvalidInputError, match="attributes must be a list of attribute names, got a int"):
        AttributeAdapter(attributes=3)


def test_structured_arrays_keep_their_field_names():
    a = np.zeros(2, dtype=[("x", "i4"), ("y", "f8")])
    b = a.astype([("u", "i4"), ("v", "f8")])
    assert a.tobytes() == b.tobytes()
    fa, fb = freeze(a), freeze(b)
    assert fa != fb
    assert thaw(fa).dtype.names == ("x", "y") and thaw(fb).dtype.names == ("u", "v")
    assert matches(a, fa) and not matches(a, fb)


def test_true_one_and_one_point_oh_are_three_states():
    assert len({freeze(v) for v in (True, 1, 1.0, np.int64(1), np.float64(1.0), np.bool_(True))}) == 6
    assert type(thaw(freeze(True))) is bool and type(thaw(freeze(1.0))) is float
    assert freeze((1, 2)) != freeze((True, 2)) != freeze((1.0, 2.0))
    assert freeze({1: 0}) != freeze({True: 0})
    assert not matches(True, freeze(1)) and not matches(1, freeze(True)) and not matches(1.0, freeze(1))


hypothesis = pytest.importorskip("hypothesis")
from hypothesis import example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402


ATOMS = st.one_of(st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(allow_nan=True),
                  st.text(max_size=3), st.binary(max_size=3), st.sampled_from(list(Light)),
                  # numpy scalars, equal in Python to the ints and floats above
                  st.integers(-3, 3).map(np.int64), st.floats(allow_nan=True).map(np.float64),
                  st.sampled_from([0.0, 1.0, -1.0, 2.0]), st.sampled_from([0, 1, -1, 2]))
ARRAYS = hnp.arrays(st.sampled_from([np.int64, np.float64, np.bool_, np.uint8]), hnp.array_shapes(min_dims=0, max_dims=2, max_side=3))
VALUES = st.recursive(
    st.one_of(ATOMS, ARRAYS),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3),
        st.lists(inner, max_size=3).map(tuple),
        st.dictionaries(st.one_of(st.text(max_size=2), st.integers(-3, 3)), inner, max_size=3),
        st.sets(st.one_of(st.integers(-3, 3), st.tuples(st.integers(-3, 3), st.integers(-3, 3))), max_size=4),
        st.frozensets(st.text(max_size=2), max_size=3),
    ),
    max_leaves=8,
)


def same_value(a, b):
    """Equal by value and kind, NaN equal to NaN, arrays by dtype, shape and bytes."""
    if type(a) is not type(b):
        return False
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        # In any order (a dict filled in another order is the same state),
        # each key of its own type.
        keys = {(type(k), k) for k in a}
        return keys == {(type(k), k) for k in b} and all(same_value(a[k], b[k]) for k in a)
    if isinstance(a, float) and a != a:
        return b != b
    return a == b


@settings(max_examples=300, derandomize=True, database=None, deadline=None)
@given(VALUES, VALUES)
# Values Python calls equal across types (True == 1 == 1.0 == np.int64(1)),
# which must freeze apart, and dicts filled in different orders, which must
# freeze equal: explicitly, as random values rarely meet them.
@example(True, 1)
@example(1, 1.0)
@example(True, 1.0)
@example(np.int64(1), 1)
@example(np.float64(2.0), 2.0)
@example((1, 2), (True, 2))
@example((1.0, 2.0), (1, 2))
@example([1.0], [1])
@example({1: "a"}, {True: "a"})
@example({"a": 1, "b": 2}, {"b": 2, "a": 1})
@example({0: None, "": None}, {"": None, 0: None})
@example(float("nan"), np.float64("nan"))
def test_freeze_thaw_round_trip(value, other):
    f = freeze(value)
    hash(f)
    copy_ = thaw(f)
    assert same_value(copy_, value)
    assert freeze(copy_) == f
    assert matches(value, f)
    # two values freeze equal exactly when they are the same value
    assert (freeze(other) == f) == same_value(other, value)
    # a thawed copy shares no mutable part with the snapshot's next thaw
    if isinstance(copy_, (list, dict, set, np.ndarray)):
        assert thaw(f) is not copy_



def _candidates(value, other):
    """Values to hold against ``value``'s fast check: ``other``, a shallow
    copy (sharing ``value``'s items, as an environment's attribute does),
    and that copy with one item replaced by ``other`` (a change in place)."""
    out = [other, copy.copy(value)]
    changed = copy.copy(value)
    if isinstance(changed, list) and changed:
        changed[0] = other
        out.append(changed)
    elif isinstance(changed, dict) and changed:
        changed[next(iter(changed))] = other
        out.append(changed)
    elif isinstance(changed, set):
        try:
            changed.add(other)
        except TypeError:
            pass
        out.append(changed)
    return out


@settings(max_examples=300, derandomize=True, database=None, deadline=None)
@given(VALUES, VALUES)
# Equal in Python, apart frozen: a fast check must not take one for the other.
@example({1, 2}, {True, 2})
@example({(1, 2), (3, 4)}, {(True, 2), (3, 4)})
@example({0: np.zeros(2)}, {False: np.zeros(2)})
@example({0: np.zeros(2)}, {0: np.zeros((2, 1))})
@example([np.zeros(2, np.int64)], [np.zeros(2, np.float64)])
@example((1, 2), (True, 2))
@example(0.0, -0.0)
@example(float("nan"), float("nan"))
def test_a_fast_check_never_takes_another_value_for_the_reset_value(value, other):
    check = checker(value)
    if check is None:
        return
    f = freeze(value)
    # The value itself, and a copy sharing its items, pass (a constant is
    # settled fast on every save) ...
    assert check(value)
    assert check(copy.copy(value))
    # ... and whatever passes freezes to the same snapshot.
    for candidate in _candidates(value, other):
        if check(candidate):
            assert freeze(candidate) == f, (value, candidate)

def test_worker_processes_give_the_same_mdp(monkeypatch):
    # Snapshots (their markers and tags) cross to spawned workers and back.
    from rlsp.simulators import _enumerate

    monkeypatch.setattr(_enumerate, "_PARALLEL_LEVEL", 1)
    one = rlsp.TabularMdp.from_gymnasium(reset_grid(), features)
    two = rlsp.TabularMdp.from_gymnasium(reset_grid(), features, workers=2)
    assert two.n_states == one.n_states == 39
    assert (one.transitions != two.transitions).nnz == 0
    np.testing.assert_array_equal(one.features, two.features)
    assert two.simulator.snapshots == one.simulator.snapshots
