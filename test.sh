#!/usr/bin/env bash
# Every test of the project: the Rust suite, then the Python package's,
# built into a virtual environment under target/ with the versions pinned in
# crates/rlsp-py/requirements-test.txt. Needs a Rust toolchain and Python 3.
#
#   ./test.sh          everything (what CI runs)
#   ./test.sh --quick  the fast loop: skips the slow tests (the Rust tests
#                      marked #[ignore]: the claims run, the H = 1000 checks,
#                      the smoke reproductions; pytest's `slow` marker) and
#                      fuzzes the Python boundary with 100 examples per test
set -euo pipefail
cd "$(dirname "$0")"

quick=false
case "${1:-}" in
    --quick) quick=true ;;
    "") ;;
    *) echo "usage: ./test.sh [--quick]" >&2; exit 2 ;;
esac

# The Rust suite, in the release profile the main command (`cargo run
# --release`) builds: the dependencies it compiled are reused, none is
# compiled again. (Also builds target/release/rlsp, which the Python tests
# compare with.)
if $quick; then
    cargo test --release --locked
else
    cargo test --release --locked -- --include-ignored
fi

venv=target/py-venv
python=${RLSP_PYTHON:-python3}
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r crates/rlsp-py/requirements-test.txt

# Build the wheel as `pip install ./crates/rlsp-py` would, and install it.
# maturin builds into the same target/ directory with the same features of
# the shared crates (crates/workspace-hack), so only pyo3, numpy and the
# bindings themselves are compiled here.
rm -rf target/wheels
"$venv/bin/maturin" build --release --locked --quiet -m crates/rlsp-py/Cargo.toml -o target/wheels -i "$venv/bin/python"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/rlsp-*.whl

if $quick; then
    RLSP_FUZZ_EXAMPLES=100 "$venv/bin/python" -m pytest -q -m "not slow" crates/rlsp-py/tests
else
    "$venv/bin/python" -m pytest -q crates/rlsp-py/tests
fi
