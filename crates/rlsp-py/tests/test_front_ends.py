"""The command line and this package are two spellings of one library: every
method and inference the library names is reached from both with the same
result, both refuse the same options for each method, and no message a
Python user reads names a command-line flag."""

import inspect
import json
import os
import re
import subprocess

import numpy as np
import pytest
import rlsp

from conftest import ROOT

CLI = ROOT / "target" / "release" / "rlsp"


def cli(*args):
    """Runs the command line: (exit code, stdout, stderr)."""
    assert CLI.exists(), f"{CLI} is missing: build it with `cargo build --release` (./test.sh does)"
    out = subprocess.run([str(CLI), "--quiet", *args], capture_output=True, text=True, timeout=600)
    return out.returncode, out.stdout, out.stderr


def cli_json(*args):
    code, out, err = cli(*args, "--json")
    assert code == 0, err
    return json.loads(out)


def flag(name):
    """The command-line flag of a keyword argument (``rlsp::option``'s
    spelling there)."""
    return {"learning_rate": "--lr", "theta_alice": "--theta-file"}.get(name, "--" + name.replace("_", "-"))


# One valid value per option of ``evaluate``, as Python and as command-line
# text: enough to tell "refused" from "accepted" for every method.
VALUES = {
    "weight": (0.5, "0.5"),
    "combine": ("additive", "additive"),
    "inference": ("gradient-ascent", "gradient-ascent"),
    "start": ("uniform", "uniform"),
    "horizon": (5, "5"),
    "temperature": (1.0, "1"),
    "prior": ("gaussian", "gaussian"),
    "prior_std": (0.7, "0.7"),
    "learning_rate": (0.05, "0.05"),
    "steps": (20, "20"),
    "tolerance": (0.01, "0.01"),
    "init": ("random", "random"),
    "seed": (2, "2"),
    "samples": (300, "300"),
    "burn_in": (50, "50"),
    "step_size": (0.02, "0.02"),
    "draws": (30, "30"),
    "tune": (30, "30"),
    "chains": (2, "2"),
    "risk": ("cvar:0.1", "cvar:0.1"),
    "baseline": ("start", "start"),
    "auxiliary": ("random", "random"),
    "auxiliary_count": (3, "3"),
    "auxiliary_seed": (1, "1"),
    "auxiliary_discount": (0.9, "0.9"),
    "robot_temperature": (0.0, "0"),
    "robot_horizon": (12, "12"),
    "living_reward": (1.0, "1"),
    "rollout_seed": (4, "4"),
}


def test_every_method_is_reached_from_both_with_the_same_result():
    p = rlsp.Problem.by_name("room/default")
    methods = rlsp.choices()["method"]
    assert methods == ["spec", "deviation", "reachability", "aup", "rlsp"]
    for method in methods:
        e = p.evaluate(method)
        c = cli_json("evaluate", "room/default", "--method", method)
        assert c["method"] == e.method == method
        assert c["score"] == e.score, method
        assert c["theta"] == list(e.theta), method


def test_every_inference_is_reached_from_both_with_the_same_result():
    p = rlsp.Problem.by_name("room/default")
    small = {
        "sampling": {"samples": 400, "burn_in": 100},
        "nuts": {"draws": 40, "tune": 40, "chains": 2},
    }
    for inference in rlsp.choices()["inference"]:
        kwargs = small.get(inference, {})
        e = p.evaluate("rlsp", inference=inference, **kwargs)
        args = [x for k, v in kwargs.items() for x in (flag(k), str(v))]
        c = cli_json("evaluate", "room/default", "--method", "rlsp", "--inference", inference, *args)
        assert c["theta_alice"] == list(e.theta_alice), inference
        assert c["score"] == e.score, inference
        assert c["settings"]["inference"] == inference


def test_both_refuse_the_same_options_for_each_method():
    # Evaluate's keyword arguments are the options; each is given alone
    # with every method, and both front ends must agree on which they
    # refuse, naming the same option.
    p = rlsp.Problem.by_name("room/default")
    signature = inspect.signature(rlsp.Problem.evaluate)
    options = [n for n in signature.parameters if n in rlsp.defaults() and n != "method"]
    missing = set(options) - set(VALUES) - {"max_memory"}
    assert not missing, f"add a value for {missing}"
    disagreements = []
    refused_somewhere = 0
    for method in rlsp.choices()["method"]:
        for name in options:
            if name == "max_memory":
                continue
            value, text = VALUES[name]
            try:
                p.evaluate(method, **{name: value})
                python = None
            except rlsp.InvalidInputError as err:
                assert "--" not in str(err), str(err)
                python = err.option
            code, _, err = cli("evaluate", "room/default", "--method", method, flag(name), text)
            if code == 0:
                command_line = None
            else:
                assert code == 2, err
                named = re.match(r"error: (--[a-z-]+)", err)
                assert named, err
                command_line = named.group(1)
            refused_somewhere += python is not None
            if (python is None) != (command_line is None) or (python and flag(python) != command_line):
                disagreements.append((method, name, python, command_line))
    assert not disagreements, disagreements
    # The rules do refuse: RLSP's options on the penalties, the penalties'
    # on RLSP, and so on.
    assert refused_somewhere > 60, refused_somewhere


def test_the_old_divergences_are_gone():
    p = rlsp.Problem.by_name("room/default")
    # Once scored, ignoring both.
    with pytest.raises(rlsp.InvalidInputError, match=r"weight= applies to the penalties and rlsp") as info:
        p.evaluate(method="spec", weight=3, steps=999)
    assert info.value.option == "weight"
    # Once refused (Python knew only "gradient" and "sampling").
    for inference in ("nuts", "laplace"):
        e = p.evaluate(method="rlsp", inference=inference, **({"draws": 40, "tune": 40} if inference == "nuts" else {}))
        assert e.score > 0.9
    # A saved theta_Alice is reported back, as `--theta-file` is.
    alice = p.infer().theta
    e = p.evaluate(theta_alice=alice)
    assert list(e.theta_alice) == list(alice)
    # conflicts takes the inference under the name the others use.
    with pytest.raises(rlsp.InvalidInputError, match=r'draws= applies to NUTS, not with inference="laplace"'):
        p.conflicts(inference="laplace", draws=100)
    # Upper limits name their option too.
    with pytest.raises(rlsp.InvalidInputError, match=r"chains= must be a whole number between 1 and 256") as info:
        p.nuts(chains=300)
    assert info.value.option == "chains"
    # The old spelling still works.
    assert p.evaluate(inference="gradient").score == p.evaluate(inference="gradient-ascent").score


def test_library_advice_is_spelled_for_python():
    p = rlsp.Problem.by_name("room/default")
    with rlsp.memory_budget("1K"):
        with pytest.raises(rlsp.MemoryBudgetError) as info:
            p.evaluate(method="reachability")
    text = str(info.value)
    assert "--" not in text and "max_memory= (or rlsp.set_max_memory)" in text, text
    assert info.value.option == "max_memory"
    with pytest.raises(rlsp.InvalidInputError) as info:
        p.evaluate(horizon="auto", prior="laplace")
    assert "--" not in str(info.value) and 'prior="gaussian"' in str(info.value), str(info.value)


def documented_defaults(doc):
    """{argument: default} from a docstring's ``Args:`` entries that say
    ``(default: X)``; an entry naming several arguments gives one default
    each, in order."""
    entries, current = [], None
    for line in doc.splitlines():
        head = re.match(r"^\s{4}(\w+(?:, \w+)*):\s*(.*)$", line)
        if head:
            current = [head.group(1).split(", "), head.group(2)]
            entries.append(current)
        elif current and re.match(r"^\s{8}\S", line):
            current[1] += " " + line.strip()
        else:
            current = None
    stated, delegated = {}, set()
    for names, text in entries:
        if re.search(r"\bas ``\w+``", text):
            delegated.update(names)
        found = re.findall(r"\(default: ((?:[^()]|\([^()]*\))*)\)", text)
        if not found:
            continue
        values = found[-1].split(", ") if len(names) > 1 else [found[-1]]
        if len(values) == len(names):
            stated.update(zip(names, values))
    return stated, delegated


def test_the_docstrings_state_the_library_defaults():
    defaults = rlsp.defaults()
    checked = 0
    for name in ("evaluate", "infer", "sample", "nuts", "laplace", "conflicts"):
        method = getattr(rlsp.Problem, name)
        stated, delegated = documented_defaults(method.__doc__)
        # Every option the method takes has its default stated, or is
        # described "as ``infer``" (which states it).
        for parameter in inspect.signature(method).parameters:
            # conflicts' method (inference) is its own choice, default nuts.
            own = ("method", "inference") if name == "conflicts" else ("method",)
            if parameter in defaults and parameter not in ("max_memory", *own):
                assert parameter in stated or parameter in delegated, f"{name}: {parameter}"
        for option, text in stated.items():
            # conflicts' `method` is its inference, not the evaluation's.
            if option in defaults and (name, option) not in (("conflicts", "method"), ("conflicts", "inference")):
                # Python may qualify a default ("..., or the budget in
                # force"), never change it.
                d = defaults[option]
                assert text == d or text.startswith(d + ", or "), (name, option, text, d)
                checked += 1
    assert checked > 30, checked


def test_theta_alice_takes_what_theta_file_takes(tmp_path):
    # A saved inference (the JSON of `rlsp infer --json`, as a path or a
    # str), weights by feature name (a dict or text) or an array, as
    # `rlsp evaluate --theta-file` takes them.
    p = rlsp.Problem.by_name("room/default")
    named = p.evaluate(theta_alice={"broken_vases": -2.0})
    assert list(named.theta_alice) == [-2.0, 0.0, 0.0, 0.0]
    assert p.evaluate(theta_alice="broken_vases=-2").score == named.score
    assert p.evaluate(theta_alice=[-2.0, 0, 0, 0]).score == named.score
    saved = {"problem": "room/default", "feature_names": p.feature_names, "theta": [-2.0, 0, 0, 0]}
    path = tmp_path / "alice.json"
    path.write_text(json.dumps(saved))
    assert p.evaluate(theta_alice=path).score == named.score
    assert p.evaluate(theta_alice=str(path)).score == named.score
    with pytest.raises(rlsp.InvalidInputError, match=r"theta_alice= .*was written for room/default, not apples/default"):
        rlsp.Problem.by_name("apples/default").evaluate(theta_alice=path)
    with pytest.raises(rlsp.InvalidInputError, match=r"theta_alice= nowhere.json: no such file"):
        p.evaluate(theta_alice="nowhere.json")
    with pytest.raises(rlsp.InvalidInputError, match=r"theta has 2 entries"):
        p.evaluate(theta_alice=[1.0, 2.0])
