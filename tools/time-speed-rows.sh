#!/usr/bin/env bash
# Times the rows of the speed table (docs/performance.md) for two builds on one machine, before and after
# alternated so that both see the same load, and prints a Markdown table of medians.
#
#   tools/time-speed-rows.sh BEFORE_BIN AFTER_BIN [REPEATS]     # REPEATS: default 5
#
# BEFORE_DIR=DIR runs the before build in DIR (a checkout of its commit), for a build whose
# scenarios differ from this checkout's (an older scenario schema).
#
# Rows: instructions of one T1 solve (callgrind, independent of the load), the `launch` command
# on the bundled month, the `replay` command with MCAP on an hourly year and on an hourly decade
# (wall, user CPU, peak RSS from /usr/bin/time). The year and decade CSVs are made once by
# AFTER_BIN's `wind synth` (same seed: the same files from either build) in $WORK.
# SCALING=1 adds a second table: AFTER_BIN's replay with MCAP on the bundled month, the year and
# the decade at RAYON_NUM_THREADS=1 and 2 (time against instants and against threads).
# Not run in CI (it needs a baseline binary from before the change, valgrind and minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
before=$(realpath "$1") after=$(realpath "$2") repeats=${3:-5}
before_dir=$(realpath "${BEFORE_DIR:-.}") after_dir=$PWD
work=${WORK:-${TMPDIR:-/tmp}/time-speed-rows}
mkdir -p "$work"
envelope=scenarios/wind/siziwangqi-2019-07-envelope.csv
for spec in year:8760 decade:87600; do
    name=${spec%%:*} count=${spec##*:}
    [[ -s $work/$name.csv ]] || "$after" -q wind synth "$envelope" --start 2019-01-01T00:00Z \
        --count "$count" --every 1h --output "$work/$name.csv"
done

# Median of the numbers on stdin.
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# One timed run in folder DIR: appends "wall user rss_mb" to $work/$label.times.
timed() {
    local label=$1 dir=$2
    shift 2
    rm -f "$work"/out.mcap
    (cd "$dir" && /usr/bin/time -f "%e %U %M" -o "$work/time.txt" "$@" >/dev/null 2>"$work/stderr.txt") ||
        { cat "$work/stderr.txt" >&2; exit 1; }
    awk '{ printf "%s %s %.1f\n", $1, $2, $3 / 1024 }' "$work/time.txt" >>"$work/$label.times"
}

rows=(
    "launch screen of the bundled month (\`launch scenarios/t1.toml\`)|launch scenarios/t1.toml"
    "hourly year replay with MCAP (8,760 instants)|replay scenarios/t1.toml --wind $work/year.csv -o $work/out.mcap"
    "hourly decade replay with MCAP (87,600 instants)|replay scenarios/t1.toml --wind $work/decade.csv -o $work/out.mcap"
)
rm -f "$work"/*.times
for ((i = 0; i < repeats; i++)); do
    for r in "${!rows[@]}"; do
        read -ra args <<<"${rows[$r]#*|}"
        timed "before-$r" "$before_dir" "$before" -q "${args[@]}"
        timed "after-$r" "$after_dir" "$after" -q "${args[@]}"
    done
done

instructions() {
    cd "$2" && valgrind --tool=callgrind --callgrind-out-file="$work/callgrind.out" \
        --toggle-collect='*solve_equilibrium*' "$1" -q solve scenarios/t1.toml >/dev/null 2>&1
    awk '/^summary:/ { print $2 }' "$work/callgrind.out"
}

column() { awk -v c="$2" '{ print $c }' "$work/$1.times" | median; }
echo "| what | before: wall / user / peak RSS | after: wall / user / peak RSS | wall ratio |"
echo "|---|---|---|---|"
if command -v valgrind >/dev/null; then
    b=$(instructions "$before" "$before_dir") a=$(instructions "$after" "$after_dir")
    echo "| one T1 solve, instructions in \`solve_equilibrium\` (callgrind) | $b | $a | $(awk -v b="$b" -v a="$a" 'BEGIN { printf "%.2f×", b / a }') |"
fi
for r in "${!rows[@]}"; do
    bw=$(column "before-$r" 1) aw=$(column "after-$r" 1)
    printf '| %s | %s s / %s s / %s MB | %s s / %s s / %s MB | %s |\n' "${rows[$r]%%|*}" \
        "$bw" "$(column "before-$r" 2)" "$(column "before-$r" 3)" \
        "$aw" "$(column "after-$r" 2)" "$(column "after-$r" 3)" \
        "$(awk -v b="$bw" -v a="$aw" 'BEGIN { printf "%.2f×", b / a }')"
done
echo
echo "Medians of $repeats alternated runs; load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)."

[[ ${SCALING:-0} == 1 ]] || exit 0
echo
echo "| instants | threads | wall | user CPU | peak RSS |"
echo "|---|---|---|---|---|"
for spec in "124 (the bundled month)|replay scenarios/t1.toml -o $work/out.mcap" \
    "8,760 (hourly year)|replay scenarios/t1.toml --wind $work/year.csv -o $work/out.mcap" \
    "87,600 (hourly decade)|replay scenarios/t1.toml --wind $work/decade.csv -o $work/out.mcap"; do
    read -ra args <<<"${spec#*|}"
    for threads in 1 2; do
        rm -f "$work/scaling.times"
        for ((i = 0; i < repeats; i++)); do
            RAYON_NUM_THREADS=$threads timed scaling "$after_dir" "$after" -q "${args[@]}"
        done
        printf '| %s | %s | %s s | %s s | %s MB |\n' "${spec%%|*}" "$threads" "$(column scaling 1)" \
            "$(column scaling 2)" "$(column scaling 3)"
    done
done
