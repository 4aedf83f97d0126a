#!/usr/bin/env bash
# Every test of the project: the Rust suites (unit, integration, doc tests), then the Python
# package built from python/ into a fresh virtual environment and its pytest suite, which
# compares the package with the command line built here.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release --features test-hooks
# The CLI the Python tests compare with (the test build above does not link the binary's
# release profile artifacts on every platform, so build it explicitly).
cargo build --release --features test-hooks --bin stratotether
target="${CARGO_TARGET_DIR:-$PWD/target}"
venv="$target/python-venv"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "./python[test]"
STRATOTETHER_BIN="$target/release/stratotether" "$venv/bin/python" -m pytest -q python/tests
