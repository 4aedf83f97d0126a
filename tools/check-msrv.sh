#!/usr/bin/env bash
# The minimum Rust version we state (Cargo.toml `rust-version`, and the README's set-up line) must
# be at least the largest `rust-version` any locked dependency declares (`cargo metadata`: every
# package of Cargo.lock), and at least the floor of our own code (safe `#[target_feature]`
# functions: Rust 1.86). Only one toolchain can be installed here, so this is the check that the
# stated version is not a promise the lock breaks. Exit 1 with what to change.
set -euo pipefail
cd "$(dirname "$0")/.."
CODE_FLOOR="1.86"

declared=$(sed -n 's/^rust-version = "\([0-9.]*\)"$/\1/p' Cargo.toml)
[ -n "$declared" ] || { echo "check-msrv: Cargo.toml has no rust-version" >&2; exit 1; }

# Every package's rust_version, with the package that declares it, largest last.
needs=$(cargo metadata --format-version 1 --locked --offline 2>/dev/null || cargo metadata --format-version 1 --locked)
largest=$(printf '%s' "$needs" | grep -o '"name":"[^"]*","version":"[^"]*"\|"rust_version":"[^"]*"' \
    | awk -F'"' '/"name"/ { package = $4 " " $8 } /"rust_version"/ { print $4, package }' \
    | sort -V | tail -1)
[ -n "$largest" ] || { echo "check-msrv: cargo metadata lists no rust_version" >&2; exit 1; }
dependency_version=${largest%% *}
required=$(printf '%s\n%s\n' "$dependency_version" "$CODE_FLOOR" | sort -V | tail -1)

# Versions compared on their numbers: 1.89 and 1.89.0 are one version.
normal() { printf '%s' "$1" | awk -F. '{ printf "%d.%d.%d", $1, $2, $3 }'; }
if [ "$(printf '%s\n%s\n' "$(normal "$declared")" "$(normal "$required")" | sort -V | head -1)" != "$(normal "$required")" ]; then
    echo "check-msrv: Cargo.toml says rust-version = \"$declared\", but ${largest#* } needs Rust $dependency_version" \
        "(our own code needs $CODE_FLOOR): set rust-version = \"$required\" and the README's set-up line" >&2
    exit 1
fi
if ! grep -q "Rust (stable, $declared or newer" README.md; then
    echo "check-msrv: README.md's set-up line does not say \"Rust (stable, $declared or newer\"" >&2
    exit 1
fi
echo "check-msrv: rust-version $declared ≥ $required (largest of the lock: ${largest#* } needs $dependency_version)"
