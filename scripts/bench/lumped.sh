#!/usr/bin/env bash
# Lumped-model figures (issues 4 and 13): one case-1 job by each method (harmonic balance, the
# default, and Newmark at its default step) from one criterion run; scripts/bench/specs/lumped.toml by
# each method on 1 and 2 threads; 200 designs by harmonic balance on 1 and 2 threads (thread
# scaling); 10 000 designs by harmonic balance on 2 threads with peak RSS
# (skip with QUICK=1); the Newmark step (criterion).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin=target/release/gearsweep
echo "== one lumped job by each method (criterion, one run)"
cargo bench --quiet --bench lumped_job 2>&1 | grep -E "^lumped-job|time:"
for method in harmonic-balance newmark; do
    for t in 1 2; do
        echo "== scripts/bench/specs/lumped.toml, $method, $t thread(s)"
        { cat scripts/bench/specs/lumped.toml; printf '\n[gearbox]\nlumped.method = "%s"\n' "$method"; } \
            > "$work/$method.toml"
        "$bin" run "$work/$method.toml" --out "$work/$method-$t" --threads "$t" 2>&1 | tail -n 1
    done
done
for t in 1 2; do
    echo "== scripts/bench/specs/lumped-200.toml (harmonic balance), $t thread(s)"
    "$bin" run scripts/bench/specs/lumped-200.toml --out "$work/200-$t" --threads "$t" 2>&1 | tail -n 1
done
if [ "${QUICK:-0}" != 1 ]; then
    echo "== scripts/bench/specs/lumped-10k.toml (harmonic balance, 2 threads): wall time, peak RSS"
    /usr/bin/env time -f "%e s wall, %M KiB peak RSS" "$bin" run scripts/bench/specs/lumped-10k.toml \
        --out "$work/10k" --threads 2 --quiet 2>&1 | tail -n 1
fi
echo "== Newmark step (criterion)"
cargo bench --quiet --bench newmark 2>&1 | grep -E "newmark/|time:"
