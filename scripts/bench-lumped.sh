#!/usr/bin/env bash
# Lumped-model figures (issue 4): time per Newmark step, fast against plain (criterion), the
# time of one whole case-1 job, and the speed-up of a lumped sweep on 2 threads over 1.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "== one case-1 lumped job"
/usr/bin/env time -f "%e s wall" target/release/gearsweep spectrum --preset feki2017-case1 --model lumped --csv > /dev/null 2> "$work/t" || true
tail -n 1 "$work/t"
for t in 1 2; do
    echo "== sweeps/bench-lumped.toml on $t thread(s)"
    target/release/gearsweep run sweeps/bench-lumped.toml --out "$work/o$t" --threads "$t" 2>&1 | tail -n 1
done
echo "== Newmark step (criterion)"
cargo bench --quiet --bench newmark 2>&1 | grep -E "newmark/|time:"
