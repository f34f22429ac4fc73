"""Shared fixtures: the repository's paths and random MDPs built in numpy."""

import os
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def random_dense(rng, n_states, n_actions, n_features, max_successors=3):
    """A random stochastic MDP as dense arrays: P [S, A, S] with 1 to
    ``max_successors`` successors per pair, features uniform in [-1, 1]."""
    p = np.zeros((n_states, n_actions, n_states))
    for s in range(n_states):
        for a in range(n_actions):
            k = rng.integers(1, max_successors + 1)
            succ = rng.choice(n_states, size=k, replace=False)
            w = rng.random(k) + 0.1
            p[s, a, succ] = w / w.sum()
    features = rng.uniform(-1.0, 1.0, size=(n_states, n_features))
    return p, features


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture(scope="session")
def rlsp_binary():
    """The command-line tool built by `cargo build --release` (the test
    script builds it before running pytest)."""
    path = pathlib.Path(os.environ.get("RLSP_BIN", ROOT / "target" / "release" / "rlsp"))
    if not path.is_file():
        pytest.fail(f"the rlsp binary is not at {path}: run `cargo build --release` first or set RLSP_BIN")
    return path


def pytest_terminal_summary(terminalreporter):
    """How many cases the boundary fuzz (test_fuzz.py) tried, for CI's log
    and the README."""
    fuzz = __import__("sys").modules.get("test_fuzz")
    if fuzz is not None and fuzz.CASES["n"]:
        terminalreporter.write_line(f"fuzz: {fuzz.CASES['n']} cases at the Python boundary, no panic or crash")


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "slow: takes seconds (worker processes, long runs); `./test.sh --quick` skips it"
    )
