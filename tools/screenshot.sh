#!/usr/bin/env bash
# Renders a report in headless Chromium for a look: tools/screenshot.sh report.html [out.png]
# Needs Debian's chromium (apt-get install chromium); not run in CI.
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 REPORT.html [OUT.png]" >&2; exit 2; }
report="$(realpath "$1")"
out="${2:-${report%.html}.png}"
profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$profile" --hide-scrollbars --window-size=900,6000 \
  --screenshot="$out" "file://$report"
echo "wrote $out"
