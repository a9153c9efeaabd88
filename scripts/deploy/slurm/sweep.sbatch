#!/bin/bash
# gearsweep on a Slurm cluster: one job-array task per shard of one sweep.
#
# Submit (64 shards, all writing into one dataset directory OUT; use absolute paths):
#   sbatch --array=0-63 --export=ALL,SPEC=/abs/sweeps/study.toml,OUT=/abs/out/study,SHARDS=64 \
#       scripts/deploy/slurm/sweep.sbatch
#   Add GEARSWEEP=/abs/path/to/gearsweep to --export if the binary is not on PATH.
#   Command-line options override the #SBATCH defaults below, e.g. --cpus-per-task=16,
#   --time=12:00:00, --partition=..., --output=logs/%x-%A_%a.out (the log directory must exist).
#
# Check (done/failed/missing jobs per shard; exit 0 when complete, 1 while incomplete):
#   gearsweep status /abs/out/study
#
# Resubmit only the failed or missing shards, e.g. 3 and 17:
#   sbatch --array=3,17 --export=ALL,SPEC=...,OUT=...,SHARDS=64 scripts/deploy/slurm/sweep.sbatch
#   SHARDS stays 64: the task id is the shard index and task ids need not be contiguous.
#   Each task runs with --resume, so a shard that was killed half-way skips its finished jobs.
#
# Environment (passed with sbatch --export):
#   SPEC       the sweep spec (TOML)                                 required
#   OUT        the dataset directory, shared by all shards           required
#   SHARDS     the total shard count N (--shard TASK_ID/N)           required
#   GEARSWEEP  the gearsweep binary                                  default: gearsweep on PATH
#
#SBATCH --job-name=gearsweep
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --output=gearsweep-%A_%a.out

set -euo pipefail

die() {
    echo "sweep.sbatch: error: $*" >&2
    exit 2
}

GEARSWEEP=${GEARSWEEP:-gearsweep}
[[ -n ${SPEC:-} ]] || die "SPEC is not set (sbatch --export=ALL,SPEC=...,OUT=...,SHARDS=N)"
[[ -n ${OUT:-} ]] || die "OUT is not set (sbatch --export=ALL,SPEC=...,OUT=...,SHARDS=N)"
[[ -n ${SHARDS:-} ]] || die "SHARDS is not set (sbatch --export=ALL,SPEC=...,OUT=...,SHARDS=N)"
[[ $SHARDS =~ ^[1-9][0-9]*$ ]] || die "SHARDS must be a positive integer, got '$SHARDS'"
[[ -n ${SLURM_ARRAY_TASK_ID:-} ]] || die "not an array task: submit with sbatch --array=0-$((SHARDS - 1))"
((SLURM_ARRAY_TASK_ID < SHARDS)) \
    || die "array task id $SLURM_ARRAY_TASK_ID is not a shard of $SHARDS (use --array=0-$((SHARDS - 1)))"
command -v "$GEARSWEEP" >/dev/null || die "gearsweep binary '$GEARSWEEP' not found (set GEARSWEEP=...)"
[[ -f $SPEC ]] || die "spec '$SPEC' not found (relative paths are relative to $(pwd))"

echo "sweep.sbatch: job ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID} on $(hostname):" \
    "shard ${SLURM_ARRAY_TASK_ID}/${SHARDS} of $SPEC into $OUT, ${SLURM_CPUS_PER_TASK:-1} thread(s)"

exec "$GEARSWEEP" run "$SPEC" --out "$OUT" --shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}" --resume \
    --threads "${SLURM_CPUS_PER_TASK:-1}"
