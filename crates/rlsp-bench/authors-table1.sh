#!/usr/bin/env bash
# Table 1 side by side: the authors' published code (its 24 Table 1
# commands, one after the other, as its experiments.sh lists them) and
# `rlsp table1`, in one run on one machine. `rlsp table1` runs once after
# each of the authors' commands, so that both sample the same minutes of a
# machine whose speed drifts (here by up to 2x over minutes); the ratio is
# the authors' total over the median (and over the best) of those 24.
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
authors_s=0
ours=()
for c in "${commands[@]}"; do
    t0=$(now)
    (cd "$authors" && $python ${c#python } > /dev/null)
    authors_s=$(calc "$authors_s + $(now) - $t0")
    t0=$(now)
    "$rlsp" table1 > /dev/null
    ours+=("$(calc "$(now) - $t0")")
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
sorted=$(printf '%s\n' "${ours[@]}" | sort -g)
median=$(echo "$sorted" | awk '{ v[NR] = $1 } END { print (v[12] + v[13]) / 2 }')
best=$(echo "$sorted" | head -1)
printf "authors' code, 24 commands:     %.1f s\n" "$authors_s"
printf "rlsp table1, 24 runs between:   median %.3f s, best %.3f s, worst %.3f s\n" "$median" "$best" "$(echo "$sorted" | tail -1)"
printf "ratio:                          %.0fx (median), %.0fx (best)\n" "$(calc "$authors_s / $median")" "$(calc "$authors_s / $best")"
