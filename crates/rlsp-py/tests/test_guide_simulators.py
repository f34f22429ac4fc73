"""The Python guide's simulator section runs as written: its code blocks,
in order, in one namespace (docs/guide/python.md, "Simulators")."""

import re

import pytest

from conftest import ROOT

pytest.importorskip("minigrid")
pytest.importorskip("seals")


def test_the_guides_simulator_examples_run():
    text = (ROOT / "docs" / "guide" / "python.md").read_text()
    section = text.split("## Simulators: Gymnasium and MiniGrid", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) >= 5  # tables and MiniGrid, the attribute world, an adapter, RewardWrapper, seals
    namespace = {"__name__": "guide"}
    for block in blocks:
        exec(compile(block, "docs/guide/python.md", "exec"), namespace)  # noqa: S102 - the guide's own code
    # what the guide says the examples give
    assert namespace["mdp"].n_states == 10  # the corridor: five cells, the lamp on or off
    assert namespace["info"]["rlsp_state"] == 1
