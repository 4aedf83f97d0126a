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
    # the plans of solve, design, sweep, table4, compare, report, simulate and wind: more
    # options, the table form of each, and the error path of every check they make
    t() {
        local name=$1
        shift
        "$bin" "$@" >"$out/$name.txt" 2>"$out/$name.stderr"
        echo $? >"$out/$name.rc"
        n=$((n + 1))
    }
    local env=scenarios/wind/siziwangqi-2019-07-envelope.csv syn=scenarios/wind/siziwangqi-2019-07-synthetic.csv
    local nc=tests/data/era5/euroc-2022-10-new-cds.nc site=(--lat 39.389 --lon -8.288 --ground-altitude-m 100)
    printf 'altitude_m,max_speed_m_s,direction_deg\n0,1,270\n25000,2,270\n' >"$out/low-envelope.csv"
    sed -e "s|\"wind/|\"$PWD/scenarios/wind/|" -e '/^envelope = /d' scenarios/t1.toml >"$out/t1-no-envelope.toml"
    sed -e "s|\"wind/|\"$PWD/scenarios/wind/|" -e '/^design_safety_factor/d' scenarios/t1.toml >"$out/t1-no-dsf.toml"
    sed -e "s|\"wind/|\"$PWD/scenarios/wind/|" -e 's|^density = .*||' -e '/^\[wind\]/a density = "profile"' \
        scenarios/t1.toml >"$out/t1-profile-density.toml"
    c solve-t1-elastic solve scenarios/t1.toml --elastic
    c solve-t1-envfile solve scenarios/t1.toml --wind-envelope "$env" --envelope p80
    c solve-euroc solve scenarios/euroc.toml --envelope 0.5
    t solve-t1-table solve scenarios/t1.toml --elastic
    t solve-s2-table solve scenarios/s2.toml
    t solve-t1-design-table solve scenarios/t1-design.toml --envelope p90
    c solve-err-scale solve scenarios/t1.toml --envelope 0
    c solve-err-envfile solve scenarios/t1.toml --wind-envelope does-not-exist.csv
    c solve-err-low solve scenarios/t1.toml --wind-envelope "$out/low-envelope.csv"
    c solve-err-noenv solve "$out/t1-no-envelope.toml"
    c solve-err-density solve "$out/t1-profile-density.toml"
    c solve-err-nothing solve scenarios/does-not-exist/t1.toml
    t design-t1-table design scenarios/t1-design.toml
    t design-t1-max-table design scenarios/t1-design.toml --max-ksf
    t design-s1-table design scenarios/s1-design.toml --ksf 3.5
    c design-t1-infeasible design scenarios/t1-design.toml --ksf 8
    t design-t1-infeasible-table design scenarios/t1-design.toml --ksf 8
    c design-err-ksf design scenarios/t1-design.toml --ksf 0.9
    c design-err-ksf-nan design scenarios/t1-design.toml --ksf nan
    c design-err-nodesign design scenarios/s1.toml
    c design-err-level design scenarios/t1-design.toml --envelope p42
    c design-envfile design scenarios/t1-design.toml --wind-envelope "$env" --envelope 0.9
    c sweep-range sweep scenarios/t1.toml --param ksf --range 2:3:0.5 --csv "$out/sweep-range.csv"
    c sweep-flight-csv sweep scenarios/t1.toml --param cbl --stage flight --values 0,0.1 --csv "$out/sweep-flight.csv"
    c sweep-grid-csv sweep scenarios/t1.toml --param ksf --values 3,3.5 --diameters 6,10 --csv "$out/sweep-grid.csv"
    t sweep-design-table sweep scenarios/t1.toml --param altitude --values 24000,30000
    t sweep-flight-table sweep scenarios/t1.toml --param cn --stage flight --values 1,1.2
    t sweep-infeasible-table sweep scenarios/t1.toml --param ksf --values 1.05,3
    c sweep-err-range sweep scenarios/t1.toml --param ksf --range 3:2:1
    c sweep-err-range-form sweep scenarios/t1.toml --param ksf --range 1:2
    c sweep-err-range-big sweep scenarios/t1.toml --param ksf --range 1:100000:1
    c sweep-err-outside sweep scenarios/t1.toml --param ksf --values 0.5
    c sweep-err-outside-alt sweep scenarios/t1.toml --param altitude --values 60000
    c sweep-err-direction sweep scenarios/t1.toml --param cn --direction north
    c sweep-err-direction-deg sweep scenarios/t1.toml --param cn --direction constant:x
    c sweep-err-diameters sweep scenarios/t1.toml --param cn --diameters 6
    c sweep-err-diameters-list sweep scenarios/t1.toml --param ksf --diameters 6,y
    c sweep-err-cable sweep scenarios/t1.toml --param ksf --values 3 --diameters 7
    c sweep-err-unsupported sweep scenarios/t1.toml --param diameter --stage flight
    c sweep-err-noflight sweep scenarios/t1-design.toml --param cn --stage flight
    c sweep-err-nodesign sweep scenarios/s1.toml --param cn
    c sweep-err-grid-nodesign sweep scenarios/s1.toml --param ksf --diameters 6
    c sweep-err-envfile sweep scenarios/t1.toml --param cn --wind-envelope does-not-exist.csv
    c table4-err-noflight table4 scenarios/t1-design.toml
    c table4-err-missing table4 scenarios/does-not-exist.toml
    t compare-table compare
    c compare-envfile compare --wind-envelope "$env"
    c compare-err-dir compare --scenario-dir does-not-exist
    c report-png report scenarios/t1.toml -o "$out/report-png.html" --png-dir "$out/report-png" \
        --ascent 2019-07-10T00:00Z
    c report-euroc report scenarios/euroc.toml -o "$out/report-euroc.html"
    c report-wind report scenarios/t1.toml --wind "$syn" -o "$out/report-wind.html"
    t report-table report scenarios/t1.toml -o "$out/report-table.html"
    c report-err-ascent report scenarios/t1.toml -o "$out/never.html" --ascent 2019-08-01T00:00Z
    c report-err-ascent-text report scenarios/t1.toml -o "$out/never.html" --ascent soon
    c report-err-nodsf report "$out/t1-no-dsf.toml" -o "$out/never.html"
    c report-err-noenv report "$out/t1-no-envelope.toml" -o "$out/never.html"
    c report-err-design report scenarios/t1-design.toml -o "$out/never.html"
    c report-err-same report scenarios/t1.toml -o scenarios/t1.toml
    c simulate-envelope simulate scenarios/t1.toml --duration-s 30 --to-envelope p90 --change-at-s 5 \
        --change-over-s 10 --segments 30 --csv "$out/simulate-envelope.csv" --mcap "$out/simulate-envelope.mcap"
    c simulate-step simulate scenarios/t1.toml --duration-s 20 --to-envelope 0.5 --change-over-s 0 --segments 24 \
        --every-s 0.5 --csv "$out/simulate-step.csv"
    c simulate-wind simulate scenarios/t1.toml --wind "$syn" --at 2019-07-10T00:00Z --to-at 2019-07-10T06:00Z \
        --duration-s 20 --segments 30
    c simulate-wind-nc simulate scenarios/euroc.toml --wind "$nc" --at 2022-10-13T10:00Z --duration-s 10 --segments 30
    c simulate-payout simulate scenarios/t1.toml --duration-s 20 --segments 30 --payout-m -50 --winch-rate-m-s 1 \
        --winch-acceleration-m-s2 0.2 --time-step-s 0.01
    c simulate-gust-dir simulate scenarios/t1.toml --duration-s 20 --segments 30 --gust 8,10,18000,21000,2,45 \
        --mcap "$out/simulate-gust-dir.mcap" --mcap-rate-hz 2
    c simulate-design simulate scenarios/t1-design.toml --duration-s 10 --segments 30
    t simulate-table simulate scenarios/t1.toml --duration-s 20 --segments 30 --to-envelope p90 --gust 5,10,12000,14000
    t simulate-single-table simulate scenarios/s1.toml --duration-s 10 --segments 20
    c simulate-err-duration simulate scenarios/t1.toml --duration-s 0
    c simulate-err-every simulate scenarios/t1.toml --every-s 0
    c simulate-err-winch simulate scenarios/t1.toml --winch-rate-m-s=-1
    c simulate-err-acceleration simulate scenarios/t1.toml --winch-acceleration-m-s2 0
    c simulate-err-rate simulate scenarios/t1.toml --mcap-rate-hz 0
    c simulate-err-change-at simulate scenarios/t1.toml --change-at-s=-1
    c simulate-err-change-over simulate scenarios/t1.toml --change-over-s nan
    c simulate-err-payout simulate scenarios/t1.toml --payout-m inf
    c simulate-err-gust-count simulate scenarios/t1.toml --gust 1,2,3
    c simulate-err-gust-number simulate scenarios/t1.toml --gust a,2,3,4
    c simulate-err-gust-band simulate scenarios/t1.toml --gust 10,20,14000,12000
    c simulate-err-gust-start simulate scenarios/t1.toml --gust 10,20,12000,14000,nan
    c simulate-err-at simulate scenarios/t1.toml --wind "$syn" --at 2019-08-01T00:00Z
    c simulate-err-to-at simulate scenarios/t1.toml --wind "$syn" --at 2019-07-10T00:00Z --to-at tomorrow
    c simulate-err-wind simulate scenarios/t1.toml --wind does-not-exist.csv --at 2019-07-10T00:00Z
    c simulate-err-level simulate scenarios/t1.toml --to-envelope p42
    c simulate-err-segments simulate scenarios/t1.toml --segments 1 --duration-s 5
    c simulate-err-time-step simulate scenarios/t1.toml --time-step-s 0 --duration-s 5
    c simulate-err-low simulate scenarios/t1.toml --wind-envelope "$out/low-envelope.csv"
    c simulate-err-noenv simulate "$out/t1-no-envelope.toml"
    c simulate-err-same simulate scenarios/t1.toml --csv scenarios/t1.toml
    c wind-info-nc wind info "$nc" --scenario scenarios/euroc.toml
    c wind-info-grib wind info tests/data/era5/euroc-sample.grib2 "${site[@]}"
    c wind-info-member wind info tests/data/era5/euroc-ensemble.nc --scenario scenarios/euroc.toml --member 1
    c wind-info-scenario wind info "$syn" --scenario scenarios/t1.toml
    t wind-info-table wind info "$syn"
    t wind-info-nc-table wind info "$nc" --scenario scenarios/euroc.toml --nearest
    c wind-info-err-site wind info tests/data/era5/euroc-sample.grib2
    c wind-info-err-lat wind info "$nc" --lat 100 --lon 0 --ground-altitude-m 0
    c wind-info-err-partial wind info "$nc" --lat 10
    c wind-info-err-scenario-site wind info "$nc" --scenario scenarios/t1.toml
    c wind-info-err-member wind info tests/data/era5/euroc-ensemble.nc --scenario scenarios/euroc.toml
    c wind-info-err-missing wind info does-not-exist.csv
    c wind-convert wind convert "$nc" --scenario scenarios/euroc.toml -o "$out/wind-convert.csv"
    c wind-convert-grib wind convert tests/data/era5/euroc-sample.grib1 "${site[@]}" -o "$out/wind-convert-grib.csv"
    c wind-convert-nearest wind convert "$nc" "${site[@]}" --nearest -o "$out/wind-convert-nearest.csv"
    c wind-convert-noz wind convert tests/data/era5/euroc-no-z.nc "${site[@]}" --altitude-from-pressure \
        -o "$out/wind-convert-noz.csv"
    t wind-convert-table wind convert "$nc" "${site[@]}" -o "$out/wind-convert-table.csv"
    c wind-convert-err-csv wind convert "$syn" "${site[@]}" -o "$out/never.csv"
    c wind-convert-err-nosite wind convert "$nc" -o "$out/never.csv"
    c wind-convert-err-noz wind convert tests/data/era5/euroc-no-z.nc "${site[@]}" -o "$out/never.csv"
    c wind-convert-err-same wind convert "$nc" "${site[@]}" -o "$nc"
    t wind-synth-table wind synth "$env" --start 2019-07-01T00:00Z --count 4 --every 1h --seed 7 \
        -o "$out/wind-synth-table.csv"
    c wind-synth-err-count wind synth "$env" --start 2019-07-01T00:00Z --count 1 -o "$out/never.csv"
    c wind-synth-err-year wind synth "$env" --start 9999-12-01T00:00Z --count 1000 --every 1d -o "$out/never.csv"
    c wind-synth-err-start wind synth "$env" --start garbage -o "$out/never.csv"
    c wind-synth-err-every wind synth "$env" --start 2019-07-01T00:00Z --every 0h -o "$out/never.csv"
    c wind-synth-err-envelope wind synth does-not-exist.csv --start 2019-07-01T00:00Z -o "$out/never.csv"
    rm -f "$out/never.html" "$out/never.csv"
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
