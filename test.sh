#!/usr/bin/env bash
# Every test of the project: the Rust suite, then the Python package's,
# built into a virtual environment under target/ with the versions pinned in
# crates/rlsp-py/requirements-test.txt. Needs a Rust toolchain and Python 3.
#
#   ./test.sh          everything (what CI runs)
#   ./test.sh --quick  the fast loop (about 3 minutes less): skips the slow tests (the Rust tests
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
# --release`) builds, with debug assertions on in the project's own crates:
# the checks docs/model.md states (every q_t a distribution, every nu_t
# summing to 0, the posterior ending on s_0) run on every gradient of the
# suite. Only those crates are compiled again; the dependencies the main
# command compiled are reused. (Also builds target/release/rlsp, which the
# Python tests drive.) RLSP_SUITE makes a test check the assertions are on.
checked=()
for crate in rlsp-core rlsp rlsp-figures rlsp-lab rlsp-cli; do
    checked+=(--config "profile.release.package.$crate.debug-assertions=true")
done
# The default members and the lab (not a default member: it has a binary
# of its own, and `cargo run` must find one).
packages=(-p rlsp-core -p rlsp -p rlsp-figures -p rlsp-cli -p rlsp-lab -p rlsp-serve)
export RLSP_SUITE=1
if $quick; then
    cargo test --release --locked "${checked[@]}" "${packages[@]}"
else
    cargo test --release --locked "${checked[@]}" "${packages[@]}" -- --include-ignored
fi

# The Python environment and the package, built into the same target/
# (crates/rlsp-py/install-dev.sh).
crates/rlsp-py/install-dev.sh
venv=target/py-venv

# The browser test's Playwright and axe-core (quick when present); chromium
# is the system's.
if [ -x /usr/bin/chromium ]; then
    crates/rlsp-py/tests/browser-deps.sh
else
    echo "test.sh: no /usr/bin/chromium, so the browser test (test_browser_page.py) is skipped (apt-get install chromium)"
fi

if $quick; then
    RLSP_FUZZ_EXAMPLES=100 "$venv/bin/python" -m pytest -q -m "not slow" crates/rlsp-py/tests
else
    "$venv/bin/python" -m pytest -q crates/rlsp-py/tests
fi
