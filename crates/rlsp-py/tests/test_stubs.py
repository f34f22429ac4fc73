"""The type stubs (``rlsp/_rlsp.pyi``) describe the native module as it is:
mypy's stubtest compares every class, function, signature and default with
the module at runtime."""

import os
import subprocess
import sys


def test_the_stubs_match_the_module(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "rlsp._rlsp"],
        capture_output=True,
        text=True,
        timeout=600,
        # mypy's cache goes to the test's directory, not the checkout.
        env={**os.environ, "MYPY_CACHE_DIR": str(tmp_path / "mypy-cache")},
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_the_python_modules_type_check(tmp_path):
    # rlsp.torch is checked only where PyTorch is installed (mypy follows
    # its imports).
    modules = ["-p", "rlsp.simulators", "-p", "rlsp.experiments", "-m", "rlsp.jax"]
    try:
        import torch  # noqa: F401

        modules += ["-m", "rlsp.torch"]
    except ImportError:
        pass
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--ignore-missing-imports", *modules],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "MYPY_CACHE_DIR": str(tmp_path / "mypy-cache")},
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout + out.stderr
