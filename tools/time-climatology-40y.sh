#!/usr/bin/env bash
# The 40-year hourly climatology at one site (350,640 SYNTHETIC profiles, `wind synth` in two
# 20-year halves: it makes at most 200,000 profiles at a time), timed with /usr/bin/time -v (wall
# time, CPU, peak memory), then the climatology criterion benchmarks. Not run in CI: minutes of CPU.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
work=${WORK:-/tmp/clim40}
mkdir -p "$work"
bin=target/release/stratotether
envelope=scenarios/wind/siziwangqi-2019-07-envelope.csv
if [ ! -s "$work/wind-40y-synthetic.csv" ]; then
    $bin wind synth $envelope --start 1980-01-01T00:00Z --count 175320 --every 1h --seed 40 -o "$work/a.csv"
    $bin wind synth $envelope --start 2000-01-01T00:00Z --count 175320 --every 1h --seed 41 -o "$work/b.csv"
    (cat "$work/a.csv"; grep -v '^#' "$work/b.csv" | tail -n +2) > "$work/wind-40y-synthetic.csv"
    rm "$work/a.csv" "$work/b.csv"
fi
rm -rf "$work/agg.parquet" "$work/agg.parquet.parts"
/usr/bin/time -v $bin climatology scenarios/t1.toml --wind "$work/wind-40y-synthetic.csv" \
    -o "$work/agg.parquet" --quiet 2> "$work/run.time"
grep -E "Elapsed|Maximum resident|User time|System time" "$work/run.time"
# The same run again: every part is there, so only the survey of the file and the merge remain.
/usr/bin/time -v $bin climatology scenarios/t1.toml --wind "$work/wind-40y-synthetic.csv" \
    -o "$work/agg.parquet" --quiet 2> "$work/resume.time"
grep -E "Elapsed|Maximum resident" "$work/resume.time"
cargo bench --bench climatology
# Reading the 40-year series from a Zarr store (written by xarray; needs the venv of
# tools/climatology_zarr_fixtures.py).
if [ -x /tmp/clim-venv/bin/python ]; then
    (cd "$work" && rm -rf wind-40y-synthetic.zarr && /tmp/clim-venv/bin/python "$OLDPWD/tools/climatology_40y_zarr.py" >/dev/null)
    STRATOTETHER_ZARR_40Y="$work/wind-40y-synthetic.zarr" cargo bench --bench climatology -- "40-year Zarr"
fi
