#!/usr/bin/env bash
# The solve, replay and launch criterion cases of two checkouts in alternated rounds: each
# checkout's bench binaries built once, then per round and case the BEFORE binary and the AFTER
# binary one after the other, with the load average before each run. Not run in CI: a measurement.
#
#   tools/time-bench-rounds.sh BEFORE_CHECKOUT AFTER_CHECKOUT [ROUNDS]
#
# Both checkouts may share one CARGO_TARGET_DIR (their crates hash apart); the figures are
# criterion's interval [low median high] of each run.
set -euo pipefail
before=$1 after=$2 rounds=${3:-3}
declare -A cases=([solver]=t1_flight_solve_max_wind [replay]=replay/t1_month_124_with_mcap [launch]=launch/screen_month_124_step_500m)
declare -A bins
for tree in "$before" "$after"; do
    for bench in solver replay launch; do
        bins[$tree/$bench]=$(cd "$tree" && cargo bench --bench "$bench" --no-run 2>&1 |
            sed -n 's/.*Executable .* (\(.*\))$/\1/p' | tail -n 1)
        [[ ${bins[$tree/$bench]} = /* ]] || bins[$tree/$bench]=$tree/${bins[$tree/$bench]}
    done
done
for round in $(seq "$rounds"); do
    for bench in solver replay launch; do
        for tree in "$before" "$after"; do
            load=$(cut -d' ' -f1 /proc/loadavg)
            figure=$(cd "$tree" && "${bins[$tree/$bench]}" --bench "${cases[$bench]}" --exact --warm-up-time 2 \
                --measurement-time 6 --noplot 2>&1 | awk '/time:/ && !done { sub(/.*time: */, ""); print; done = 1 }')
            echo "round $round  $bench  $tree  load $load  $figure"
        done
    done
done
