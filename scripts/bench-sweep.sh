#!/usr/bin/env bash
# Sweep throughput and memory (issue 3): a 300 000-job and a 1 000 000-job phenomenological
# sweep of the two-stage case-1 design on 2 threads, end to end into Parquet. Prints jobs/s,
# rows/s and peak RSS of each (one process each, so peak RSS is per job count), then the
# end-to-end rate against the bare Parquet writer (cargo bench --bench sweep).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for spec in sweeps/bench-300k.toml sweeps/bench-1m.toml; do
    echo "== $spec"
    target/release/gearsweep run "$spec" --out "$work/out" --threads 2 2>&1 | tail -n 1
    rm -rf "$work/out"
done
echo "== end to end vs bare writer (300 000 jobs, 2 threads)"
cargo bench --quiet --bench sweep -- 300000 2
