#!/usr/bin/env bash
# Table 1 side by side: the authors' published code (its 24 Table 1
# commands, one after the other, as its experiments.sh lists them) and
# `rlsp table1` (best of three), in one run on one machine.
#
#   crates/rlsp-bench/authors-table1.sh AUTHORS_CHECKOUT [PYTHON] [RLSP]
#
# AUTHORS_CHECKOUT: a checkout of github.com/HumanCompatibleAI/rlsp (not
# part of this repository; its code is only run, never copied). PYTHON: an
# interpreter with numpy and scipy (measured with numpy 1.26.4, scipy
# 1.13.1). RLSP: the binary (default target/release/rlsp).
set -euo pipefail
authors=${1:?usage: authors-table1.sh AUTHORS_CHECKOUT [PYTHON] [RLSP]}
python=${2:-python3}
rlsp=$(realpath "${3:-target/release/rlsp}")
now() { date +%s.%N; }
calc() { awk "BEGIN { print $1 }"; }

# Section 5.2's commands: the lines before the "Section 5.3" header.
mapfile -t commands < <(sed -n '1,/Section 5.3/p' "$authors/experiments.sh" | grep '^python src/run.py')
[ "${#commands[@]}" -eq 24 ] || { echo "expected 24 Table 1 commands, found ${#commands[@]}" >&2; exit 2; }

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
start=$(now)
for c in "${commands[@]}"; do
    (cd "$authors" && $python ${c#python } > /dev/null)
done
authors_s=$(calc "$(now) - $start")

best=
for _ in 1 2 3; do
    t0=$(now)
    "$rlsp" table1 > /dev/null
    t=$(calc "$(now) - $t0")
    if [ -z "$best" ] || [ "$(calc "$t < $best")" -eq 1 ]; then best=$t; fi
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf "authors' code, 24 commands: %.1f s\n" "$authors_s"
printf "rlsp table1, best of 3:     %.3f s\n" "$best"
printf "ratio:                      %.0fx\n" "$(calc "$authors_s / $best")"
