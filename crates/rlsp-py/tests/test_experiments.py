"""The experiments of the Python package (``rlsp reproduce minigrid``,
``rlsp reproduce nonlinear``) end to end: their files, and the results
their reports state."""

import csv
import subprocess

import pytest

pytest.importorskip("minigrid")
pytest.importorskip("jax")


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_minigrid_experiment_through_the_command_line(tmp_path, rlsp_binary):
    out = subprocess.run(
        [str(rlsp_binary), "reproduce", "minigrid", "--out", str(tmp_path), "--quiet"],
        capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stderr
    d = tmp_path / "minigrid"
    table = rows(d / "minigrid.csv")
    assert {(r["room"], r["method"]) for r in table} == {
        (room, m) for room in ("box", "door") for m in ("spec", "deviation", "reachability", "aup", "rlsp")
    }
    for room in ("box", "door"):
        assert (d / f"{room}-s0.png").stat().st_size > 0
        for m in ("spec", "rlsp"):
            assert (d / f"{room}-{m}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    score = {(r["room"], r["method"]): float(r["score"]) for r in table}
    # The door room: RLSP infers that Alice wants the door closed and beats
    # the specified reward, which leaves it open.
    assert score[("door", "rlsp")] > score[("door", "spec")] + 0.2
    door_rlsp = next(r for r in table if r["room"] == "door" and r["method"] == "rlsp")
    assert "door_yellow_open=0" in door_rlsp["final_features"]
    report = (d / "report.md").read_text()
    assert "door_yellow_open" in report and "![s_0](door-s0.png)" in report


@pytest.mark.slow
def test_nonlinear_experiment(tmp_path):
    from rlsp.experiments import nonlinear

    table = {r["method"]: r for r in nonlinear.run(str(tmp_path), quiet=True)}
    # Linear RLSP does no better than the specification; the reward model
    # keeps the robot in Alice's row.
    assert table["rlsp-linear"]["score"] <= table["spec"]["score"] + 1e-9
    assert table["rlsp-reward-model"]["score"] > table["rlsp-linear"]["score"] + 0.3
    assert table["rlsp-reward-model"]["last_y"] == 4
    # and it is the best of the methods
    assert table["rlsp-reward-model"]["score"] == max(r["score"] for r in table.values())
    assert (tmp_path / "report.md").read_text().count("|") > 20


def test_experiments_skip_without_their_package(tmp_path, rlsp_binary):
    out = subprocess.run(
        [str(rlsp_binary), "reproduce", "nonlinear", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=120, env={"RLSP_PYTHON": "/nonexistent/python", "PATH": "/usr/bin:/bin"},
    )
    assert out.returncode == 0
    assert "skipped" in out.stderr and "RLSP_PYTHON" in out.stderr
    assert not (tmp_path / "nonlinear" / "nonlinear.csv").exists()
