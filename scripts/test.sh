#!/usr/bin/env bash
# The whole test suite: formatting, lints, the Rust tests (release profile, so the binary the
# tests use is the one users run and dependencies are compiled once).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --check

echo "== cargo clippy --all-targets -- -D warnings"
cargo clippy --release --all-targets --quiet -- -D warnings

echo "== cargo test --release"
cargo test --release 2>&1 | tee target/test-output.txt
