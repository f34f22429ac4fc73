#!/usr/bin/env bash
# Times the README's two commands on a fresh clone of this repository's
# HEAD, as BENCHMARKS.md reports them: `cargo run --release -- table1`, then
# `./test.sh`, each under /usr/bin/time, in an empty directory with an empty
# pip cache (cargo's download cache is kept). Not run by CI: it takes about
# ten minutes of both cores. Usage: .ci/fresh-clone.sh [DIR] (default
# /tmp/rlsp-fresh; removed first).
set -uo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-/tmp/rlsp-fresh}
rm -rf "$dir"
git clone -q "$repo" "$dir"
cd "$dir"
export PIP_CACHE_DIR="$dir/.pip-cache"
/usr/bin/time -f "cargo run --release -- table1: %e s wall, %U s user" cargo run --release -- table1 > main.log 2>&1
tail -1 main.log
/usr/bin/time -f "./test.sh: %e s wall, %U s user" ./test.sh > test.log 2>&1
tail -1 test.log
echo "crates ./test.sh compiled (none should be a dependency the first command built):"
grep "Compiling" test.log
