#!/usr/bin/env bash
# What a Foxglove-family viewer makes of MCAP files with a layout: runs Lichtblick 1.10.8's own
# channel parser, message-path parser and plot extraction (../shared/tools/lichtblick-check, needs
# node and npm), fails on a dropped topic, a decode failure, an empty plot or an unknown config
# key, then runs `pymcap-cli doctor` (tools/check-mcap.sh) on every file. A development check,
# not part of CI; the whole app's screenshots are in docs/guide/foxglove.md. Usage:
#   tools/check-foxglove.sh tools/foxglove-layout.json t1.mcap [more.mcap ...]
#   tools/check-foxglove.sh tools/foxglove-launch-layout.json launch.mcap
# LICHTBLICK_CHECK (default ../shared/tools/lichtblick-check/run.sh) points at the checker.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 LAYOUT.json FILE.mcap [FILE.mcap...]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
checker=${LICHTBLICK_CHECK:-$here/../../shared/tools/lichtblick-check/run.sh}
[ -x "$checker" ] || checker=/work/shared/tools/lichtblick-check/run.sh
layout=$1; shift
report=$(mktemp); trap 'rm -f "$report"' EXIT
"$checker" "$layout" "$@" | tee "$report"
status=0
# The checker's own markers (see its run.sh); "[with [:]]" lines and an X path it slices itself
# (`xAxisPath /t.x[:]` for the layout's `/t.x`) are its variants, not the layout's.
if grep -v '\[with \[:\]\]' "$report" | grep -vE 'xAxisPath [^[ ]*\[:\]:' | grep -E 'ERROR Error in topic|DROPPED|DECODE FAIL|TOPIC ABSENT|-> 0 points|gives 0 plottable|not a TimestampMethod|not a Plot config key|does not parse' >&2; then
  echo "check-foxglove: the viewer would not show everything the layout promises (lines above)" >&2
  status=1
fi
"$here/check-mcap.sh" "$@" || status=1
[ $status -eq 0 ] && echo "check-foxglove: OK ($layout on $# file(s))"
exit $status
