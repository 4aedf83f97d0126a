#!/usr/bin/env bash
# Writes every kind of MCAP log the binary makes (replay, with leakage off, a range, profiles every
# sixth instant, failed instants, burst risk, venting; the ensemble replay; the launch screen;
# simulate) with two builds and compares them message by message with tools/mcap_diff.py (topic,
# schema, log time, sequence, data bytes, metadata), so that a change of the log writers shows what
# it changed.
#
#   tools/check-mcap-unchanged.sh run BIN DIR            # record BIN's logs in DIR
#   tools/check-mcap-unchanged.sh diff BASE NEW [--fields]  # compare two recorded folders
#
# Needs the Python of tools/mcap_diff.py (PYTHON, default /tmp/mcap-venv/bin/python). Not run in CI
# (it needs a baseline binary from before the change).
set -uo pipefail
cd "$(dirname "$0")/.."

record() {
    local bin=$1 final=$2
    # One folder for both builds: the output paths are in the logs' metadata (simulate's command).
    local out="${TMPDIR:-/tmp}/check-mcap-unchanged.work"
    rm -rf "$out" "$final" && mkdir -p "$out"
    # ... and one path for both binaries: simulate's metadata records the command line.
    local same="${TMPDIR:-/tmp}/check-mcap-unchanged.bin"
    mkdir -p "$same" && ln -sf "$(realpath "$bin")" "$same/stratotether"
    local given=$bin
    bin="$same/stratotether"
    c() {
        local name=$1
        shift
        "$bin" --quiet --format json "$@" >"$out/$name.json" 2>"$out/$name.stderr"
        echo $? >"$out/$name.rc"
    }
    c replay-t1 replay scenarios/t1.toml -o "$out/replay-t1.mcap"
    c replay-t1-noleak replay scenarios/t1.toml -o "$out/replay-t1-noleak.mcap" --no-leak
    c replay-t2-range replay scenarios/t2.toml -o "$out/replay-t2.mcap" \
        --from 2019-07-10T00:00Z --to 2019-07-15T00:00Z
    c replay-t1-every6 replay scenarios/t1.toml -o "$out/replay-t1-every6.mcap" --profile-every 6
    c replay-undersized replay scenarios/t1-undersized.toml -o "$out/replay-undersized.mcap"
    c replay-superheat replay scenarios/t1-superheat.toml -o "$out/replay-superheat.mcap"
    c replay-zero-pressure replay scenarios/t1-zero-pressure-superheat.toml -o "$out/replay-zero-pressure.mcap"
    c replay-ensemble replay scenarios/euroc.toml --wind tests/data/era5/euroc-ensemble.nc --members all \
        -o "$out/replay-ensemble.mcap"
    c launch-t1 launch scenarios/t1.toml --mcap "$out/launch-t1.mcap"
    c launch-t2 launch scenarios/t2.toml --design-ksf 2.5 --mcap "$out/launch-t2.mcap"
    c simulate-t1 simulate scenarios/t1.toml --duration-s 30 --segments 40 --gust 5,10,8000,14000,2 \
        --mcap "$out/simulate-t1.mcap"
    c simulate-t1-series simulate scenarios/t1.toml --wind scenarios/wind/siziwangqi-2019-07-synthetic.csv \
        --at 2019-07-10T00:00Z --to-at 2019-07-10T06:00Z --duration-s 20 --segments 30 --mcap "$out/simulate-t1-series.mcap"
    mv "$out" "$final"
    echo "recorded $(find "$final" -name "*.mcap" | wc -l) MCAP files of $given in $final"
}

compare() {
    local base=$1 new=$2 status=0 py=${PYTHON:-/tmp/mcap-venv/bin/python}
    shift 2
    for f in "$base"/*.mcap; do
        local name
        name=$(basename "$f")
        printf '%s: ' "$name"
        "$py" tools/mcap_diff.py "$@" "$f" "$new/$name" || status=1
    done
    # The exit codes of the commands must not change either.
    diff <(cd "$base" && grep -H . ./*.rc) <(cd "$new" && grep -H . ./*.rc) || status=1
    return $status
}

case "${1:-}" in
run) record "$2" "$3" ;;
diff) compare "$2" "$3" "${@:4}" ;;
*)
    sed -n '2,13p' "$0"
    exit 2
    ;;
esac
