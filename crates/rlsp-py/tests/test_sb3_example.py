"""The Stable-Baselines3 example (examples/sb3_door_room.py) runs as the
Python guide's section "From pip install to an agent trained on RLSP's
reward" gives it: the dry run always (it needs no torch), a short training
run only where stable_baselines3 imports."""

import csv
import importlib.util
import json
import re
import shlex
import subprocess
import sys

import pytest

from conftest import ROOT

pytest.importorskip("minigrid")

SCRIPT = "crates/rlsp-py/examples/sb3_door_room.py"
HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None and importlib.util.find_spec("torch") is not None


def _guide_commands():
    """The example's command lines in the guide's section, in order."""
    text = (ROOT / "docs" / "guide" / "python.md").read_text()
    section = text.split("## From pip install to an agent trained on RLSP's reward", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```sh\n(.*?)```", section, flags=re.S)
    lines = [line.split("#", 1)[0].strip() for block in blocks for line in block.splitlines()]
    return [shlex.split(line) for line in lines if line.startswith("python " + SCRIPT)]


def _run(args, out):
    """The command as written, its --out in ``out``, run by this Python."""
    args = list(args)
    args[args.index("--out") + 1] = str(out)
    return subprocess.run([sys.executable, *args[1:]], cwd=ROOT, capture_output=True, text=True, timeout=1800)


def test_the_guide_gives_a_dry_run_and_a_training_run():
    commands = _guide_commands()
    assert [("--dry-run" in c) for c in commands] == [True, False]
    text = (ROOT / "docs" / "guide" / "python.md").read_text()
    assert "pip install stable-baselines3" in text
    # The guide's excerpt of the script is the script's own code.
    section = text.split("## From pip install to an agent trained on RLSP's reward", 1)[1].split("\n## ", 1)[0]
    (excerpt,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    script = (ROOT / SCRIPT).read_text()
    for line in excerpt.strip().splitlines()[1:]:
        assert line.strip() in script, line


def test_the_dry_run_builds_infers_wraps_and_steps_the_real_room(tmp_path):
    dry = _guide_commands()[0]
    done = _run(dry, tmp_path)
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["room"] == "door" and report["states"] == 144
    # RLSP read Alice's closing of the door as a dislike of it open; the
    # combined reward keeps the specified goal.
    assert report["theta_alice"]["door_yellow_open"] < -0.3
    assert report["theta_rlsp"]["on_goal"] == pytest.approx(1.0, abs=1e-3)
    assert report["theta_spec"] == {"door_yellow_open": 0.0, "door_yellow_locked": 0.0, "on_goal": 1.0, "on_lava": 0.0}
    dry_run = report["dry_run"]
    for reward in ("spec", "rlsp"):
        steps = dry_run[reward]["steps"]
        assert len(steps) > 1
        assert all(0 <= s["rlsp_state"] < report["states"] for s in steps)
        assert dry_run[reward]["observation_shape"] == [135]  # MiniGrid's 9 x 5 grid, 3 channels, flattened
    # The planning robot's actions, replayed in MiniGrid through the
    # wrapper: the room itself says it opened the door, reached the goal
    # and left the door closed.
    planned = dry_run["planned"]
    assert planned["reached_goal"] and planned["door_opened"] and planned["door_closed"]
    # theta_true over the whole horizon: the goal from step 15 to 24 (10
    # states, the rest paid by PayTheRest), the door open for 5.
    assert planned["true_return"] == pytest.approx(5.0)
    assert planned["steps"] == 15
    assert "reached goal True, door closed True" in done.stdout
    with open(tmp_path / "curves.csv") as f:
        assert next(csv.reader(f))[:3] == ["reward", "timesteps", "goal_rate"]


@pytest.mark.skipif(HAS_SB3, reason="stable_baselines3 is installed: the message for its absence cannot show")
def test_training_without_stable_baselines3_is_one_clear_message(tmp_path):
    done = _run(_guide_commands()[1], tmp_path)
    assert done.returncode == 2
    assert "stable_baselines3" in done.stderr and "pip install stable-baselines3" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "report.json").exists()


@pytest.mark.skipif(not HAS_SB3, reason="needs stable_baselines3 and torch")
def test_a_short_training_run_scores_both_agents_in_the_real_room(tmp_path):
    args = _guide_commands()[1]
    args[args.index("--timesteps") + 1] = "2000"
    done = _run(args + ["--evals", "2", "--episodes", "2"], tmp_path)
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["timesteps"] == 2000
    for reward in ("spec", "rlsp"):
        agent = report["agents"][reward]
        assert set(agent["greedy"]) == {"reached_goal", "door_closed", "door_opened", "steps", "true_return"}
        assert 1 <= agent["greedy"]["steps"] <= 24
        assert 0.0 <= agent["sampled"]["goal_rate"] <= 1.0
    with open(tmp_path / "curves.csv") as f:
        rows = list(csv.DictReader(f))
    assert {r["reward"] for r in rows} == {"spec", "rlsp"}
    assert all(int(r["timesteps"]) <= 2000 for r in rows)
