#!/usr/bin/env bash
# The Python API reference, generated from the package's docstrings with
# pdoc into target/python-api/ (open index.html), in the virtual
# environment ./test.sh uses (crates/rlsp-py/install-dev.sh builds and
# installs the package there first).
set -euo pipefail
cd "$(dirname "$0")/.."
crates/rlsp-py/install-dev.sh
venv=target/py-venv
rm -rf target/python-api
"$venv/bin/pdoc" --docformat google -o target/python-api rlsp
test -s target/python-api/rlsp.html
echo "wrote target/python-api/index.html"
