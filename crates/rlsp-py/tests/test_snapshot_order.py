"""Orders in AttributeAdapter's snapshots: a restored dict keeps the order
the environment had, frozensets (whose iteration order follows the
process's salted string hashes) never decide an order or a message, and
adapters pickled before their newer attributes existed still load and
work."""

import os
import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import rlsp
from rlsp.simulators import AttributeAdapter
from rlsp.simulators.attributes import freeze, thaw
from test_attribute_adapter import Pantry, features, reset_grid


def test_a_thawed_dict_keeps_its_order():
    d = {"b": 1, "a": [2], 3: None}
    f = freeze(d)
    assert list(thaw(f)) == ["b", "a", 3]
    # filled in another order: the same frozen value, thawed in its own order
    g = freeze({3: None, "a": [2], "b": 1})
    assert g == f and hash(g) == hash(f)
    assert list(thaw(g)) == [3, "a", "b"]
    # the order survives pickling (snapshots cross to worker processes)
    assert list(thaw(pickle.loads(pickle.dumps(f)))) == ["b", "a", 3]


def test_a_snapshot_of_the_canonical_order_pickled_before_the_order_was_kept_is_equal():
    from rlsp.simulators._snapshot import _DICT

    new = freeze({"b": 1, "a": 2})  # filled out of canonical order
    # A frozen dict as it was: its entries a plain tuple in canonical order.
    old = (_DICT, (("a", 2), ("b", 1)))
    assert old == new and hash(old) == hash(new)
    assert list(thaw(old)) == ["a", "b"]


def test_restore_puts_a_dict_back_in_the_order_it_was_saved_in():
    env = Pantry()
    env.reset(seed=0)
    env.step(1)
    env.step(0)  # items == {"b": True, "a": True}
    adapter = AttributeAdapter()
    adapter.prepare(env)
    snap = adapter.save(env)
    env.reset(seed=0)
    adapter.restore(env, snap)
    assert list(env.unwrapped.items) == ["b", "a"]
    # and the state is the one of the other fill order
    other = Pantry()
    other.reset(seed=0)
    other.step(0)
    other.step(1)
    assert adapter.save(other) == snap


def test_equal_frozensets_iterating_in_different_orders_freeze_equal():
    # Equal frozensets built in different orders iterate (and print) in
    # different orders: 1 and 9 share a slot of an 8-slot table.
    one_nine, nine_one = frozenset([1, 9]), frozenset([9, 1])
    assert one_nine == nine_one and repr(one_nine) != repr(nine_one)
    a = {one_nine: "x", frozenset([5]): "y"}
    b = {nine_one: "x", frozenset([5]): "y"}
    assert freeze(a) == freeze(b) and hash(freeze(a)) == hash(freeze(b))
    # as dict keys inside a tuple key too
    assert freeze({(0, one_nine): 1, (0, frozenset([5])): 2}) == freeze({(0, nine_one): 1, (0, frozenset([5])): 2})


_IN_ANOTHER_PROCESS = """
import sys
from rlsp.simulators.attributes import AttributeAdapter, freeze
d = {frozenset({"apple", "pear", "fig", "kiwi"}): 1, frozenset({"plum", "lime"}): 2, "z": 3}
# which key comes where: each frozen key's items, sorted here
order = [sorted(map(str, k[2])) if type(k) is tuple else k for k, _ in freeze(d)[1]]
adapter = AttributeAdapter()
adapter._names = ("basket",)
sys.stdout.write(repr(order) + "\\n" + adapter.describe((freeze({"b", "a", "c", "d"}),)) + "\\n")
"""


def test_frozen_dict_order_and_messages_are_the_same_under_every_hash_seed():
    outputs = set()
    for seed in ("0", "1", "2", "3"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        run = subprocess.run([sys.executable, "-c", _IN_ANOTHER_PROCESS], env=env, capture_output=True, text=True,
                             check=True)
        outputs.add(run.stdout)
    assert len(outputs) == 1
    (out,) = outputs
    assert out.splitlines()[1] == "basket={'a', 'b', 'c', 'd'}"


class Basket(gym.Env):
    """A set of strings as the state: action a adds fruit a."""

    metadata = {"render_modes": []}
    FRUIT = ("pear", "apple", "fig")

    def __init__(self):
        self.observation_space = spaces.Discrete(8)
        self.action_space = spaces.Discrete(3)
        self.basket = set()

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.basket = set()
        return 0, {}

    def step(self, action):
        self.basket.add(self.FRUIT[int(action)])
        return len(self.basket), 0.0, False, False, {}


def test_a_state_outside_the_mdp_names_its_set_sorted():
    env = Basket()
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, lambda e: [float(len(e.unwrapped.basket))])
    assert mdp.n_states == 8  # every subset of the three fruit
    env.unwrapped.basket = {"plum", "pear", "kiwi", "apple"}
    with pytest.raises(rlsp.simulators.UnknownStateError,
                       match=r"state \(basket=\{'apple', 'kiwi', 'pear', 'plum'\}\) is not among the 8 states"):
        mdp.state_index(env)


# Adapters pickled before their newer attributes existed.

_NEWER = ("_reference_sets", "_provisional", "_before", "_known")


def _as_pickled_before(adapter):
    """The adapter as an older version pickled it: without the attributes
    added since (pickled without them, unpickled now)."""
    state = dict(vars(adapter))
    for name in _NEWER:
        state.pop(name)
    old = AttributeAdapter.__new__(AttributeAdapter)
    vars(old).update(state)
    return pickle.loads(pickle.dumps(old))


def test_an_attribute_adapter_pickled_before_its_newer_attributes_still_saves_and_restores():
    env = reset_grid()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    old = _as_pickled_before(mdp.simulator.adapter)
    # the defaults of what it lacked: the attributes known those it saves
    assert old._known == frozenset(mdp.simulator.adapter.attributes) and old._before is None
    probe = reset_grid()
    for i in (0, 7, mdp.n_states - 1):
        old.restore(probe, mdp.simulator.snapshots[i])
        assert old.save(probe) == mdp.simulator.snapshots[i]
        assert mdp.state_index(probe) == i
    # an attribute appearing after the reset is still refused by name
    probe.unwrapped.extra = 1
    with pytest.raises(rlsp.InvalidInputError, match=r"PlainGrid\.extra appeared after the reset"):
        old.save(probe)


def test_an_mdp_whose_adapter_was_pickled_before_maps_a_fresh_environment():
    env = reset_grid()
    mdp = rlsp.TabularMdp.from_gymnasium(env, features)
    sim = mdp.simulator
    sim.adapter = _as_pickled_before(sim.adapter)
    again = pickle.loads(pickle.dumps(mdp))
    fresh = reset_grid()
    fresh.step(4)
    fresh.step(0)
    assert again.state_index(fresh) == mdp.state_index(fresh)
    again.restore(fresh, 3)
    assert again.state_index(fresh) == 3
    assert isinstance(again.simulator.adapter._known, frozenset)
    np.testing.assert_array_equal(again.features, mdp.features)
