#!/usr/bin/env bash
# The main job: build gearsweep and reproduce the paper's two cases.
# Writes out/feki2017-case1.csv and out/feki2017-case2.csv (line tables of both stages).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
mkdir -p out
for case in feki2017-case1 feki2017-case2; do
    target/release/gearsweep spectrum --preset "$case" --csv > "out/$case.csv.tmp"
    mv "out/$case.csv.tmp" "out/$case.csv"
    target/release/gearsweep spectrum --preset "$case" --harmonics 1 --sidebands 6 --intermod 0
done
echo "wrote out/feki2017-case1.csv out/feki2017-case2.csv"
