#!/usr/bin/env bash
# Times two builds of the dynamics in alternated rounds and prints each round's ratio of the first
# (before) to the second (after): this shared VM's speed drifts within minutes, so only ratios
# taken within one round are comparable. Two modes:
#
#   tools/time-dynamics-rounds.sh bench ROUNDS CASE BENCH_BIN_BEFORE BENCH_BIN_AFTER
#       a criterion case of `benches/dynamics.rs` (e.g. t1_liftoff_2019_07_03T12_segments_1000m),
#       each run `--warm-up-time 1 --measurement-time 5`, its middle estimate in ms;
#   tools/time-dynamics-rounds.sh month ROUNDS BIN_BEFORE BIN_AFTER
#       `/usr/bin/time BIN launch scenarios/t1.toml --dynamic -q` (the month's dynamic screen),
#       wall and CPU (user + system) seconds.
#
# A BENCH_BIN is a built `benches/dynamics.rs` binary (`cargo bench --bench dynamics --no-run`
# prints its path), built in its own checkout (it reads that checkout's scenarios); a BIN is a
# release `stratotether`, run from the current directory. Not run in CI (it needs two builds and
# minutes).
set -euo pipefail
mode=$1
rounds=$2
shift 2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
case "$mode" in
bench)
    case_name=$1
    shift
    for ((i = 0; i < rounds; i++)); do
        for n in 1 2; do
            "${!n}" --bench "dynamics/${case_name}\$" --warm-up-time 1 --measurement-time 5 --noplot 2>&1 |
                awk '/time:/ { v = $4; u = $5; gsub(/\]/, "", u);
                     if (u == "s") v *= 1000; else if (u == "µs" || u == "us") v /= 1000; else if (u == "ns") v /= 1e6;
                     print v }' >>"$work/$n.txt"
        done
    done
    echo "| round | before ms | after ms | before / after |"
    echo "|---|---|---|---|"
    paste "$work/1.txt" "$work/2.txt" | awk '{ printf "| %d | %.2f | %.2f | %.1f× |\n", NR, $1, $2, $1 / $2 }'
    ;;
month)
    for ((i = 0; i < rounds; i++)); do
        for n in 1 2; do
            /usr/bin/time -f '%e %U %S' -o "$work/t" "${!n}" launch scenarios/t1.toml --dynamic -q >/dev/null
            awk '{ print $1, $2 + $3 }' "$work/t" >>"$work/$n.txt"
        done
    done
    echo "| round | before wall s | before CPU s | after wall s | after CPU s | wall ratio | CPU ratio |"
    echo "|---|---|---|---|---|---|---|"
    paste "$work/1.txt" "$work/2.txt" |
        awk '{ printf "| %d | %.2f | %.2f | %.2f | %.2f | %.1f× | %.1f× |\n", NR, $1, $2, $3, $4, $1 / $3, $2 / $4 }'
    ;;
*)
    echo "mode must be bench or month" >&2
    exit 2
    ;;
esac
