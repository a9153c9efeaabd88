#!/usr/bin/env bash
# The whole test suite: formatting, lints, the Rust tests, and the Python loading checks
# (pandas and polars read a result dataset with the contract's dtypes; the polars +
# matplotlib figure example runs; the numpy + pyarrow peer of the sweep bench writes the same
# line table; sensitivity indices equal SALib's, summaries numpy's), scripts/nightly.sh on simulated nights, and a sharded
# sweep as Slurm job arrays on a private
# single-node cluster (scripts/slurm-local-test.sh; installs slurm-wlm and munge with apt-get
# when missing). Installs what it needs: Python packages into a local venv (.venv), Debian
# packages (python3-venv, slurm-wlm, munge) with apt-get only when they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --check

echo "== cargo clippy --all-targets -- -D warnings"
cargo clippy --release --all-targets --quiet -- -D warnings

echo "== cargo test --release"
cargo test --release

echo "== python loading checks (pandas, polars)"
if [ ! -x .venv/bin/python ]; then
    if ! python3 -m venv .venv 2>/dev/null; then
        # Debian's python3 needs the venv package.
        apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
        python3 -m venv .venv
    fi
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r scripts/requirements.txt
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
target/release/gearsweep run sweeps/ring-spacing-stiffness.toml --out "$work/study" --quiet
.venv/bin/python scripts/check_dataset.py "$work/study" 80
target/release/gearsweep run sweeps/feki2017.toml --out "$work/feki2017" --quiet
.venv/bin/python scripts/check_dataset.py "$work/feki2017" 2
target/release/gearsweep run sweeps/faults.toml --out "$work/faults" --quiet
.venv/bin/python scripts/check_dataset.py "$work/faults" 24
.venv/bin/python scripts/load_results.py "$work/feki2017" > "$work/example.txt"
echo "scripts/load_results.py ran ($(wc -l < "$work/example.txt") lines of output)"
MPLBACKEND=Agg .venv/bin/python scripts/plot_example.py "$work/feki2017" "$work/figures"

echo "== statistics against SALib and numpy: Sobol' indices, tolerance draws, summaries"
.venv/bin/python scripts/check_statistics.py target/release/gearsweep "$work/statistics"

echo "== the numpy + pyarrow peer of scripts/bench-sweep.sh writes gearsweep's line table"
cat > "$work/peer-stiffness.toml" <<'SPEC'
name = "peer-stiffness"
base = "feki2017-case1"
models = ["phenomenological"]
design = "grid"
[[axis]]
param = "stage1.ring_mesh_stiffness"
range = { from = 1.0e8, to = 5.0e8, steps = 6 }
[[axis]]
param = "stage1.sun_mesh_stiffness"
range = { from = 2.0e8, to = 8.0e8, steps = 5 }
[output]
harmonics = 3
sidebands = 6
intermod = 3
SPEC
cat > "$work/peer-geometry.toml" <<'SPEC'
name = "peer-geometry"
base = "feki2017-case1"
models = ["phenomenological"]
design = "grid"
[gearbox]
assembly = "warn"
[[axis]]
param = "stage1.ring_teeth"
range = { from = 147, to = 162, steps = 16 }
[[axis]]
param = "stage1.spacing_deg"
values = [[0, 120, 240], [0, 118.5, 243.25], [0, 115, 235], [0, 120, 236]]
[output]
harmonics = 4
sidebands = 9
intermod = 2
SPEC
for spec in peer-stiffness peer-geometry; do
    target/release/gearsweep run "$work/$spec.toml" --out "$work/$spec" --quiet
    .venv/bin/python scripts/peer_numpy.py "$work/$spec.toml" "$work/$spec.parquet" \
        --check "$work/$spec"
done

echo "== nightly script: four simulated nights (baseline, equal, result change, regression)"
bash scripts/nightly-selftest.sh

echo "== Slurm: a sharded sweep as job arrays on a private local cluster"
PYTHON=.venv/bin/python GEARSWEEP=target/release/gearsweep bash scripts/slurm-local-test.sh
