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

# The Python environment and the package, built into the same target/
# (crates/rlsp-py/install-dev.sh).
crates/rlsp-py/install-dev.sh
venv=target/py-venv

if $quick; then
    RLSP_FUZZ_EXAMPLES=100 "$venv/bin/python" -m pytest -q -m "not slow" crates/rlsp-py/tests
else
    "$venv/bin/python" -m pytest -q crates/rlsp-py/tests
fi
