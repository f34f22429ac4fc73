"""One AttributeAdapter (an MDP's) serving other environments of its class
than the one it enumerated, as a RewardWrapper or a vector of copies does:
their constants are equal but other objects, and they map to the same
states; a constant changed in place (a set's item swapped, an array of a
table of directions) is still another state, in either environment."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import rlsp
from rlsp.simulators import AttributeAdapter, UnknownStateError


class Room(gym.Env):
    """A 4 x 3 room: a position moved in place, a lamp (int) toggled by
    action 4; constants a table of directions, a set of walls, a corner."""

    metadata = {"render_modes": []}

    def __init__(self):
        self.observation_space = spaces.Box(0, 4, (3,), np.int64)
        self.action_space = spaces.Discrete(5)
        self.directions = {0: np.array([1, 0]), 1: np.array([-1, 0]), 2: np.array([0, 1]), 3: np.array([0, -1])}
        self.walls = {(1, 1), (2, 1), (1, 2)}
        self.corner = (3, 2)
        self.pos = None
        self.lamp = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = np.array([0, 0])
        self.lamp = 0
        return np.array([0, 0, 0]), {}

    def step(self, action):
        if action == 4:
            self.lamp = 1 - self.lamp
        else:
            x, y = (int(v) for v in self.pos + self.directions[int(action)])
            if 0 <= x < 4 and 0 <= y < 3 and (x, y) not in self.walls:
                self.pos += self.directions[int(action)]
        return np.array([self.pos[0], self.pos[1], self.lamp]), 0.0, False, False, {}


def features(env):
    return [float(env.unwrapped.lamp)]


def fresh_room():
    env = Room()
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("attributes", [None, ["pos", "lamp", "walls", "directions"]])
def test_another_environment_maps_to_the_states_of_the_one_enumerated(attributes):
    adapter = None if attributes is None else AttributeAdapter(attributes=attributes)
    mdp = rlsp.TabularMdp.from_gymnasium(fresh_room(), features, deterministic=True, adapter=adapter)
    assert mdp.n_states == 2 * 9
    others = [fresh_room(), fresh_room()]
    for i in range(mdp.n_states):
        for other in others:
            mdp.restore(other, i)
            assert mdp.state_index(other) == i
    # stepped by themselves, by turns (each save sees another environment)
    rng = np.random.default_rng(0)
    walked = fresh_room()
    for a in rng.integers(0, 5, size=60):
        i = mdp.state_index(walked)
        for other in others:
            mdp.restore(other, i)
        walked.step(int(a))
        for other in others:
            other.step(int(a))
            assert mdp.state_index(other) == mdp.state_index(walked)


def test_a_set_changed_in_place_in_another_environment_is_another_state():
    mdp = rlsp.TabularMdp.from_gymnasium(fresh_room(), features, deterministic=True)
    other = fresh_room()
    assert mdp.state_index(other) == 0
    assert mdp.state_index(other) == 0  # its set's order remembered
    # as many walls, one other: the same set object, not its items
    other.walls.discard((1, 2))
    other.walls.add((2, 2))
    with pytest.raises(UnknownStateError, match="walls="):
        mdp.state_index(other)
    other.walls.discard((2, 2))
    other.walls.add((1, 2))
    assert mdp.state_index(other) == 0


def test_a_table_of_directions_changed_in_place_is_another_state():
    env = fresh_room()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features, deterministic=True)
    for e in (env, fresh_room()):
        assert mdp.state_index(e) == 0
        e.directions[2][1] = 2  # in place
        with pytest.raises(UnknownStateError, match="directions="):
            mdp.state_index(e)
        e.directions[2][1] = 1
        assert mdp.state_index(e) == 0
        e.directions[2] = np.array([0.0, 1.0])  # equal numbers, another dtype
        with pytest.raises(UnknownStateError, match="directions="):
            mdp.state_index(e)
        e.directions[2] = np.array([0, 1])
        assert mdp.state_index(e) == 0


def test_a_restore_copies_the_arrays_it_writes():
    env = fresh_room()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features, deterministic=True)
    moved = next(i for i in range(mdp.n_states) if mdp.state_index(env) != i)
    a, b = fresh_room(), fresh_room()
    for _ in range(3):
        mdp.restore(a, moved)
        mdp.restore(b, moved)
        assert a.pos is not b.pos and np.array_equal(a.pos, b.pos)
        a.pos += 1  # in place: b and the MDP's snapshot keep their value
        assert mdp.state_index(b) == moved


class Counter(gym.Env):
    """A counter 0..3 under an attribute name given (any string of
    ``__dict__``), and a constant under another."""

    metadata = {"render_modes": []}

    def __init__(self, name):
        self.observation_space = spaces.Discrete(4)
        self.action_space = spaces.Discrete(2)
        self.name = name
        self.other = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.__dict__[self.name] = 0
        return 0, {}

    def step(self, action):
        self.__dict__[self.name] = min(self.__dict__[self.name] + int(action), 3)
        return self.__dict__[self.name], 0.0, False, False, {}


def count(env):
    u = env.unwrapped
    return [float(u.__dict__[u.name])]


@pytest.mark.parametrize("name", ["two words", "quote's \"and\"\nnewline \\", "x']; raise SystemExit #", "\ud800", "1"])
def test_an_attribute_named_by_any_string_is_state(name):
    env = Counter(name)
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, count, deterministic=True)
    assert mdp.n_states == 4
    assert sorted(mdp.features[:, 0]) == [0.0, 1.0, 2.0, 3.0]
    for i in range(4):
        mdp.restore(env, i)
        assert mdp.state_index(env) == i


class Sly(str):
    """A name whose repr is not its own literal (the save and restore
    compiled for it must use the name itself, never its repr)."""

    def __repr__(self):
        return "'other'"


def test_a_named_attribute_of_a_str_subclass_is_looked_up_as_itself():
    env = Counter("pos")
    env.reset(seed=0)
    adapter = AttributeAdapter(attributes=[Sly("pos")])
    mdp = rlsp.TabularMdp.from_gymnasium(env, count, deterministic=True, adapter=adapter)
    assert mdp.n_states == 4
    for i in range(4):
        mdp.restore(env, i)
        assert env.unwrapped.other == 0
        assert mdp.state_index(env) == i


class Stretch(gym.Env):
    """An array moved in place and, by action 1, replaced with one of
    another shape (its bytes those of the old one, repeated)."""

    metadata = {"render_modes": []}

    def __init__(self):
        self.observation_space = spaces.Discrete(8)
        self.action_space = spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = np.array([0])
        return 0, {}

    def step(self, action):
        if action == 1 and self.pos.shape == (1,):
            self.pos = np.array([self.pos[0], self.pos[0]])
        elif self.pos[0] < 2:
            self.pos += 1
        return 0, 0.0, False, False, {}


def test_an_array_replaced_by_one_of_another_shape_is_another_state():
    env = Stretch()
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, lambda e: [float(e.unwrapped.pos.sum())], deterministic=True)
    assert mdp.n_states == 6  # [0], [1], [2], [0 0], [1 1], [2 2]
    shapes = []
    for i in range(mdp.n_states):
        mdp.restore(env, i)
        shapes.append(env.unwrapped.pos.shape)
        assert mdp.state_index(env) == i
    assert sorted(shapes) == [(1,)] * 3 + [(2,)] * 3


def test_a_key_added_to_a_table_of_directions_is_another_state():
    env = fresh_room()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features, deterministic=True)
    env.directions[4] = np.array([0, 0])
    with pytest.raises(UnknownStateError, match="directions="):
        mdp.state_index(env)
    del env.directions[4]
    assert mdp.state_index(env) == 0


def test_an_attribute_named_by_a_number_is_refused_by_name_or_left_out_when_the_state_is_named():
    env = fresh_room()
    env.unwrapped.__dict__[7] = "set through __dict__"
    with pytest.raises(rlsp.InvalidInputError, match=r"name is not a string \(7\).*attributes="):
        rlsp.TabularMdp.from_gymnasium(env, features, deterministic=True)
    mdp = rlsp.TabularMdp.from_gymnasium(
        env, features, deterministic=True, adapter=AttributeAdapter(attributes=["pos", "lamp"])
    )
    assert mdp.n_states == 2 * 9
    with pytest.raises(rlsp.InvalidInputError, match=r"no attribute 'gone'.*7"):
        rlsp.TabularMdp.from_gymnasium(env, features, deterministic=True, adapter=AttributeAdapter(attributes=["gone"]))
