#!/usr/bin/env bash
# The Python environment the tests and the API reference use: creates
# target/py-venv (Python 3 from RLSP_PYTHON, default python3) if missing,
# installs the versions pinned in crates/rlsp-py/requirements-test.txt, and
# builds the package with maturin into the workspace's target/ (as
# `pip install ./crates/rlsp-py` would) and installs it. maturin asks the
# same features of the shared crates as the command line's build
# (crates/workspace-hack), so it compiles only pyo3, numpy and the bindings.
set -euo pipefail
cd "$(dirname "$0")/../.."
venv=target/py-venv
python=${RLSP_PYTHON:-python3}
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r crates/rlsp-py/requirements-test.txt
rm -rf target/wheels
"$venv/bin/maturin" build --release --locked --quiet -m crates/rlsp-py/Cargo.toml -o target/wheels -i "$venv/bin/python"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/rlsp-*.whl
