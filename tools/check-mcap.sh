#!/usr/bin/env bash
# Checks MCAP files with the pure-Python `pymcap-cli doctor` (PyPI), installing it into a
# private virtual environment on first use. Usage: tools/check-mcap.sh FILE.mcap [FILE…]
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 FILE.mcap [FILE...]" >&2; exit 2; }
venv="${STRATOTETHER_MCAP_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/stratotether/pymcap-venv}"
if [ ! -x "$venv/bin/pymcap-cli" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet pymcap-cli
fi
status=0
for file in "$@"; do
  "$venv/bin/pymcap-cli" doctor "$file" || status=1
done
exit $status
