#!/usr/bin/env bash
# Times the criterion case `t1_flight_solve_max_wind` of two or more builds in alternated rounds
# and prints each round's ratio of the first build to the last, then the minimum and median of
# every build (docs/performance.md's solve row: this VM's speed drifts by 20–30 % within minutes, so only
# ratios taken within one round are comparable).
#
#   tools/time-solve-rounds.sh ROUNDS BENCH_BIN BENCH_BIN …
#
# BENCH_BIN is a built `benches/solver.rs` binary (`cargo bench --bench solver --no-run` prints
# its path; copy it away before building another commit, in its own checkout: it reads the
# scenarios of the checkout it was built in). Each run: `--warm-up-time 0.5
# --measurement-time 1`.
# Not run in CI (it needs baseline builds and minutes).
set -euo pipefail
rounds=$1
shift
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for ((i = 0; i < rounds; i++)); do
    for n in $(seq 1 $#); do
        "${!n}" --bench 't1_flight_solve_max_wind$' --warm-up-time 0.5 --measurement-time 1 --noplot 2>&1 |
            awk '/time:/ { print $4 }' >>"$work/$n.txt"
    done
done
echo "| round | $(for n in $(seq 1 $#); do printf 'build %s µs | ' "$n"; done)first / last |"
echo "|---|$(for _ in $(seq 1 $#); do printf -- '---|'; done)---|"
paste $(for n in $(seq 1 $#); do echo "$work/$n.txt"; done) |
    awk '{ printf "| %d |", NR; for (i = 1; i <= NF; i++) printf " %s |", $i; printf " %.2f× |\n", $1 / $NF }'
for n in $(seq 1 $#); do
    sort -g "$work/$n.txt" | awk -v b="${!n}" '{ v[NR] = $1 } END {
        printf "build %s: min %s µs, median %s µs\n", b, v[1], (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
done
