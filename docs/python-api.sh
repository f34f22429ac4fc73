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
# The package and its submodules; rlsp.torch where PyTorch is installed.
modules=(rlsp rlsp.simulators rlsp.simulators.minigrid rlsp.simulators.toy_text rlsp.simulators.enumeration
         rlsp.simulators.attributes rlsp.simulators.reward rlsp.simulators.export
         rlsp.jax rlsp.widgets rlsp.experiments.rooms rlsp.experiments.minigrid rlsp.experiments.nonlinear)
if "$venv/bin/python" -c "import torch" 2>/dev/null; then
    modules+=(rlsp.torch)
fi
"$venv/bin/pdoc" --docformat google -o target/python-api "${modules[@]}"
test -s target/python-api/rlsp.html
test -s target/python-api/rlsp/simulators.html
echo "wrote target/python-api/index.html"
