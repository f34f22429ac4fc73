#!/usr/bin/env bash
# The Python API reference, generated from the package's docstrings with
# pdoc into target/python-api/ (open index.html). Uses the virtual
# environment ./test.sh makes; builds and installs the package into it
# first.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/py-venv
python=${RLSP_PYTHON:-python3}
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r crates/rlsp-py/requirements-test.txt
rm -rf target/wheels
"$venv/bin/maturin" build --release --locked --quiet -m crates/rlsp-py/Cargo.toml -o target/wheels -i "$venv/bin/python"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/rlsp-*.whl
rm -rf target/python-api
"$venv/bin/pdoc" --docformat google -o target/python-api rlsp
test -s target/python-api/rlsp.html
echo "wrote target/python-api/index.html"
