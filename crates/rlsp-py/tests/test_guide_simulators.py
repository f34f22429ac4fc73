"""The Python guide's simulator section runs as written: its code blocks,
in order, in one namespace (docs/guide/python.md, "Simulators"), each
block's own result checked right after it ran (a later block rebinds
``mdp``)."""

import re

import numpy as np
import pytest

from conftest import ROOT

pytest.importorskip("minigrid")
pytest.importorskip("seals")


def _blocks():
    text = (ROOT / "docs" / "guide" / "python.md").read_text()
    section = text.split("## Simulators: Gymnasium and MiniGrid", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def _tables_and_minigrid(ns):
    assert ns["mdp"].simulator.source == "published table"
    assert ns["mdp"].n_features == 2
    assert "on_goal" in ns["p"].feature_names
    assert ns["p"].mdp.simulator.action_names == ["left", "right", "forward", "toggle", "done"]
    ns["room"].reset(seed=0)
    assert ns["room"].unwrapped.grid.get(3, 1).type == "box" and ns["room"].unwrapped.grid.get(4, 1).type == "goal"


def _attribute_world(ns):
    assert ns["mdp"].n_states == 10  # the corridor: five cells, the lamp on or off
    assert ns["mdp"].simulator.adapter.attributes == ["moves", "pos", "lamp"]


def _an_adapter(ns):
    assert type(ns["mdp"].simulator.adapter).__name__ == "CorridorAdapter"
    assert ns["mdp"].n_states == 10


def _reward_wrapper(ns):
    assert ns["info"]["rlsp_state"] == 1
    assert ns["p"].mdp.n_states == 16


def _seals(ns):
    assert type(ns["pomdp"]).__name__ == "TabularModelPOMDP"
    np.testing.assert_array_equal(ns["pomdp"].initial_state_dist, ns["p"].start)


CHECKS = [_tables_and_minigrid, _attribute_world, _an_adapter, _reward_wrapper, _seals]


def test_the_guides_simulator_examples_run():
    blocks = _blocks()
    assert len(blocks) == len(CHECKS)  # tables and MiniGrid, the attribute world, an adapter, RewardWrapper, seals
    namespace = {"__name__": "guide"}
    for block, check in zip(blocks, CHECKS):
        exec(compile(block, "docs/guide/python.md", "exec"), namespace)  # noqa: S102 - the guide's own code
        check(namespace)
