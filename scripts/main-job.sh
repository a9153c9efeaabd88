#!/usr/bin/env bash
# The main job: build gearsweep and run sweeps/feki2017.toml, the paper's two cases with every
# model available, into out/feki2017 (a Parquet dataset), then print the stage-1 mesh lines
# of both cases and draw their spectra. Then a real exploration (sweeps/explore.toml: a
# Saltelli design over ring teeth x planet spacing x ring mesh stiffness, both models) with
# its Sobol' indices and its ring teeth x spacing map, and a tolerance study of case 1
# (sweeps/tolerance-case1.toml) with the spread of the lines the errors bring back, and the
# tooth-fault dataset (sweeps/faults.toml) with a healthy and a faulty spectrum and signal.
# About a minute on 2 cores after the build. Re-running resumes (and does nothing once
# complete); a dataset of an older format is computed again.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
# Resume a dataset of this build's format; one written by an older format (gearsweep refuses
# to resume it) is computed again from scratch.
resume_or_redo() {
    local dir=$1 spec=${2:-} hash=""
    if [ -n "$spec" ]; then
        hash=$(target/release/gearsweep plan "$spec" | sed -n 's/.*spec hash \([0-9a-f]*\).*/\1/p')
    fi
    if [ -f "$dir/manifest.json" ] && ! grep -q '"format_version": *3\b' "$dir/manifest.json"; then
        echo "$dir: an older dataset format; computing it again" >&2
        echo --overwrite
    elif [ -n "$hash" ] && [ -f "$dir/manifest.json" ] && ! grep -q "\"$hash\"" "$dir/manifest.json"; then
        echo "$dir: written by another version of $spec; computing it again" >&2
        echo --overwrite
    else
        echo --resume
    fi
}

# Runs a sweep into its dataset, resuming it; a dataset whose parts an older gearsweep wrote
# with another schema (refused on resume, exit 2) is computed again from scratch.
run_sweep() {
    local spec=$1 dir=$2 log rc=0
    log=$(mktemp)
    target/release/gearsweep run "$spec" --out "$dir" "$(resume_or_redo "$dir" "$spec")" 2>"$log" || rc=$?
    cat "$log" >&2
    if [ "$rc" -eq 2 ] && grep -q "parts were written with another .* schema" "$log"; then
        echo "$dir: parts of an older gearsweep's schema; computing it again" >&2
        rc=0
        target/release/gearsweep run "$spec" --out "$dir" --overwrite || rc=$?
    fi
    rm -f "$log"
    return "$rc"
}
target/release/gearsweep plan sweeps/feki2017.toml
run_sweep sweeps/feki2017.toml out/feki2017
for case in feki2017-case1 feki2017-case2; do
    target/release/gearsweep spectrum --preset "$case" --harmonics 1 --sidebands 6 --intermod 0
done
# Figures of both cases from the dataset, both models overlaid (like the paper's Figs. 3-6).
for job in 0 1; do
    target/release/gearsweep plot spectrum --dataset out/feki2017 --job "$job" --model both \
        -o "out/feki2017-job$job.png"
done
echo "dataset: out/feki2017 (load it with: python scripts/examples/load_results.py out/feki2017)"
echo "figures: out/feki2017-job0.png (case 1), out/feki2017-job1.png (case 2)"

# The exploration: which design choice drives the first carrier sideband of the stage-1 mesh
# line, (k, q, l) = (1, 1, 0), which equal spacing cancels for Zr1 = 150 (group A)?
gs=target/release/gearsweep
run_sweep sweeps/explore.toml out/explore
$gs plot map --dataset out/explore --x stage1.ring_teeth --y stage1.spacing_deg \
    --line 1,1,0 --db -o out/explore-map.png
for model in phenomenological lumped; do
    $gs sensitivity out/explore --line 1,1,0 --model "$model" --metric db \
        | tee "out/explore-sensitivity-$model.txt"
    $gs sensitivity out/explore --line 1,1,0 --model "$model" --metric db --json \
        > "out/explore-sensitivity-$model.json"
    $gs plot sensitivity --dataset out/explore --line 1,1,0 --model "$model" --metric db \
        -o "out/explore-sensitivity-$model.png"
done

# The tolerance study: case 1 and an unequally spaced variant with planet position, load
# share and stiffness errors.
run_sweep sweeps/tolerance-case1.toml out/tolerance-case1
for model in phenomenological lumped; do
    $gs summary out/tolerance-case1 --line 1,1,0 --model "$model" --by stage1_nominal_group \
        | tee "out/tolerance-case1-summary-$model.txt"
    $gs plot dist --dataset out/tolerance-case1 --line 1,1,0 --model "$model" --db \
        --by stage1_nominal_group -o "out/tolerance-case1-$model.png"
done
echo "exploration: out/explore (map out/explore-map.png, indices out/explore-sensitivity-*)"
echo "tolerances: out/tolerance-case1 (spread out/tolerance-case1-summary-*.txt, box plots out/tolerance-case1-*.png)"

# Tooth faults: a labelled dataset (fault member x depth x a group A and a group B design),
# a healthy and a sun-faulty spectrum of case 1's stage-1 mesh line, and the faulty signal.
run_sweep sweeps/faults.toml out/faults
$gs plot spectrum --preset feki2017-case1 --stage 1 --harmonic 1 --db -o out/case1-healthy-stage1.png
$gs plot spectrum --preset feki2017-case1 --set 'stage1.fault_member="sun"' \
    --set stage1.fault_depth=0.5 --faults 3 --stage 1 --harmonic 1 --db \
    -o out/case1-sun-fault-stage1.png
$gs signal --preset feki2017-case1 --set 'stage1.fault_member="sun"' --set stage1.fault_depth=0.5 \
    --rate 20000 --seconds 10 --noise-snr-db 10 --seed 1 -o out/case1-sun-fault.wav
echo "faults: out/faults (labels in its jobs table), out/case1-healthy-stage1.png and out/case1-sun-fault-stage1.png, signal out/case1-sun-fault.wav"
