#!/usr/bin/env bash
# Runs every subcommand with --format json on the bundled scenarios and writes each command's
# stdout (and the CSV, HTML and SVG files it writes) into one folder, so that two builds can be
# compared byte for byte (a refactor must not change any output).
#
#   tools/check-outputs-unchanged.sh run BIN DIR      # record the outputs of binary BIN in DIR
#   tools/check-outputs-unchanged.sh diff BASE NEW    # compare two recorded folders
#
# Typical use: build main, `run main-binary /tmp/base`; build the branch, `run target/release/
# stratotether /tmp/new`; then `diff /tmp/base /tmp/new` (exit 0 when identical). MCAP files are
# not compared byte for byte (their chunk layout may legitimately change); their presence is.
# Not run in CI (it needs a baseline binary from before the change).
set -uo pipefail
cd "$(dirname "$0")/.."

record() {
    local bin=$1 final=$2
    # Every run writes into the same folder, so that output paths echoed in the JSON agree.
    local out="${TMPDIR:-/tmp}/check-outputs-unchanged.work"
    rm -rf "$out" "$final" && mkdir -p "$out"
    local n=0
    # name, then the arguments; stdout → name.json, stderr → name.stderr, exit code → name.rc
    c() {
        local name=$1
        shift
        "$bin" --quiet --format json "$@" >"$out/$name.json" 2>"$out/$name.stderr"
        echo $? >"$out/$name.rc"
        n=$((n + 1))
    }
    for s in s1 s2 t1 t2 s1-design s2-design t1-design t2-design; do
        c "solve-$s" solve "scenarios/$s.toml"
    done
    for level in p90 p80 p70 0.85; do
        c "solve-t1-$level" solve scenarios/t1.toml --envelope "$level"
    done
    c solve-t1-profile solve scenarios/t1.toml --profile-csv "$out/solve-t1-profile.csv"
    for s in s1-design s2-design t1-design t2-design; do
        c "design-$s" design "scenarios/$s.toml"
        c "design-$s-max-ksf" design "scenarios/$s.toml" --max-ksf
    done
    c design-t1-ksf2.5 design scenarios/t1-design.toml --ksf 2.5
    c design-t1-p90 design scenarios/t1-design.toml --envelope p90
    c compare compare
    c replay-t1 replay scenarios/t1.toml -o "$out/replay-t1.mcap" --csv "$out/replay-t1.csv"
    c replay-t1-noleak replay scenarios/t1.toml -o "$out/replay-t1-noleak.mcap" --no-leak
    c replay-t2-range replay scenarios/t2.toml -o "$out/replay-t2.mcap" \
        --from 2019-07-10T00:00Z --to 2019-07-15T00:00Z
    c launch-t1 launch scenarios/t1.toml --csv "$out/launch-t1.csv" --mcap "$out/launch-t1.mcap"
    c launch-t1-detail launch scenarios/t1.toml --detail 2019-07-10T00:00Z --step-m 250
    c launch-t2 launch scenarios/t2.toml --design-ksf 2.5
    for p in diameter ksf cn cbd cbl altitude; do
        c "sweep-design-$p" sweep scenarios/t1.toml --param "$p" --csv "$out/sweep-design-$p.csv"
    done
    for p in cn cbd cbl; do
        c "sweep-flight-$p" sweep scenarios/t1.toml --param "$p" --stage flight
    done
    c sweep-ksf-grid sweep scenarios/t1.toml --param ksf --diameters 6,8
    c sweep-constant-dir sweep scenarios/t1.toml --param cn --direction constant:90
    c sweep-values sweep scenarios/t1.toml --param altitude --values 28000,30000,32000
    c replay-ensemble replay scenarios/euroc.toml --wind tests/data/era5/euroc-ensemble.nc --members all \
        -o "$out/replay-ensemble.mcap" --csv "$out/replay-ensemble.csv"
    c launch-ensemble launch scenarios/euroc.toml --wind tests/data/era5/euroc-ensemble.nc --members all
    c launch-member launch scenarios/euroc.toml --wind tests/data/era5/euroc-ensemble.nc --member 1
    c launch-dynamic launch scenarios/t1.toml --dynamic --from 2019-07-03T12:00Z --to 2019-07-04T00:00Z
    c simulate-gust simulate scenarios/t1.toml --duration-s 60 --gust 10,20,12000,14000 --segments 40 \
        --csv "$out/simulate-gust.csv"
    c replay-err-theta replay scenarios/t1.toml --theta-warning-deg 95 -o "$out/never.mcap"
    c launch-err-factors launch scenarios/t1.toml --safe-factor 2 --marginal-factor 1.5
    c launch-err-nodetail launch scenarios/t1.toml --detail 2019-08-01T00:00Z --to 2019-07-01T12:00Z
    c table4 table4
    c report-t1 report scenarios/t1.toml -o "$out/report-t1.html" --svg-dir "$out/report-t1-svg"
    c wind-info wind info scenarios/wind/siziwangqi-2019-07-synthetic.csv
    c wind-synth wind synth scenarios/wind/siziwangqi-2019-07-envelope.csv \
        --start 2019-07-01T00:00Z --count 8 -o "$out/wind-synth.csv"
    # error paths: the message and the exit code must not change either
    c err-missing solve scenarios/does-not-exist.toml
    c err-level solve scenarios/t1.toml --envelope p42
    c err-sweep sweep scenarios/t1.toml --param cn --values 1,x
    mv "$out" "$final"
    echo "recorded $n commands of $bin in $final"
}

compare() {
    local base=$1 new=$2 status=0
    # MCAP files: same set of files, not compared byte for byte
    if ! diff <(cd "$base" && find . -name '*.mcap' | sort) <(cd "$new" && find . -name '*.mcap' | sort); then
        status=1
    fi
    if diff -r -x '*.mcap' "$base" "$new"; then
        echo "identical: $(find "$base" -type f ! -name '*.mcap' | wc -l) files"
    else
        status=1
    fi
    return $status
}

case "${1:-}" in
run) record "$2" "$3" ;;
diff) compare "$2" "$3" ;;
*)
    sed -n '2,13p' "$0"
    exit 2
    ;;
esac
