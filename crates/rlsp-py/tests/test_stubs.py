"""The type stubs (``rlsp/_rlsp.pyi``) describe the native module as it is:
mypy's stubtest compares every class, function, signature and default with
the module at runtime."""

import os
import subprocess
import sys


def mypy(tmp_path, *args):
    """Runs ``python -m <args>`` from the test's directory, mypy's cache
    there too (not in the checkout); fails with mypy's output."""
    out = subprocess.run(
        [sys.executable, "-m", *args],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "MYPY_CACHE_DIR": str(tmp_path / "mypy-cache")},
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_the_stubs_match_the_module(tmp_path):
    mypy(tmp_path, "mypy.stubtest", "rlsp._rlsp")


def test_the_python_modules_type_check(tmp_path):
    # rlsp.torch is checked only where PyTorch is installed (mypy follows
    # its imports).
    modules = ["-p", "rlsp.simulators", "-p", "rlsp.experiments", "-m", "rlsp.jax", "-m", "rlsp.widgets"]
    try:
        import torch  # noqa: F401

        modules += ["-m", "rlsp.torch"]
    except ImportError:
        pass
    mypy(tmp_path, "mypy", "--ignore-missing-imports", *modules)
