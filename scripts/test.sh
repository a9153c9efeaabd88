#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run): formatting, lints, every Rust test (the
# slow tier included), the Python checks (scripts/ci/python-checks.sh), the nightly script on
# simulated nights, and a sharded sweep as Slurm job arrays on a private single-node cluster.
# Installs what it needs first (scripts/ci/install.sh: a local venv, Debian packages only
# when missing). A developer's quick run is `cargo test --release` (the fast tier).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each phase's start is printed with the seconds since the suite began.
phase() { echo "== [${SECONDS}s] $*"; }

phase "installing test dependencies (scripts/ci/install.sh)"
bash scripts/ci/install.sh

phase "cargo fmt --check"
cargo fmt --check

phase "cargo clippy --all-targets -- -D warnings"
cargo clippy --release --all-targets --quiet -- -D warnings

phase "cargo test --release -- --include-ignored (fast and slow tiers)"
cargo test --release -- --include-ignored

phase "python checks (scripts/ci/python-checks.sh)"
bash scripts/ci/python-checks.sh

phase "nightly script: four simulated nights (baseline, equal, result change, regression)"
bash scripts/ci/nightly-selftest.sh

phase "Slurm: a sharded sweep as job arrays on a private local cluster"
PYTHON=.venv/bin/python GEARSWEEP=target/release/gearsweep bash scripts/ci/slurm-local-test.sh
phase "done"
