#!/usr/bin/env bash
# The Python side of the test suite, on a built release binary and the venv of
# scripts/ci/install.sh: pandas and polars read result datasets with the contract's dtypes;
# the polars + matplotlib examples run; sensitivity indices equal SALib's and summaries
# numpy's; the numpy + pyarrow peer of scripts/bench/sweep.sh writes gearsweep's line table.
set -euo pipefail
cd "$(dirname "$0")/../.."
py=.venv/bin/python
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== python loading checks (pandas, polars)"
target/release/gearsweep run sweeps/ring-spacing-stiffness.toml --out "$work/study" --quiet
$py scripts/ci/check_dataset.py "$work/study" 80
target/release/gearsweep run sweeps/feki2017.toml --out "$work/feki2017" --quiet
$py scripts/ci/check_dataset.py "$work/feki2017" 2
target/release/gearsweep run sweeps/faults.toml --out "$work/faults" --quiet
$py scripts/ci/check_dataset.py "$work/faults" 24
$py scripts/examples/load_results.py "$work/feki2017" > "$work/example.txt"
echo "scripts/examples/load_results.py ran ($(wc -l < "$work/example.txt") lines of output)"
MPLBACKEND=Agg $py scripts/examples/plot_example.py "$work/feki2017" "$work/figures"

echo "== statistics against SALib and numpy: Sobol' indices, tolerance draws, summaries"
$py scripts/ci/check_statistics.py target/release/gearsweep "$work/statistics"

echo "== the numpy + pyarrow peer of scripts/bench/sweep.sh writes gearsweep's line table"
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
    $py scripts/bench/peer_numpy.py "$work/$spec.toml" "$work/$spec.parquet" \
        --check "$work/$spec"
done

