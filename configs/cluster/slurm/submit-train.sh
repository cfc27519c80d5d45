#!/usr/bin/env bash
# Submits S training runs of one trainer, one per learner seed, as a Slurm array job.
#
#   submit-train.sh OUT_ROOT SEED0 S TRAINER [arena-train options...]
#
# e.g. submit-train.sh /shared/train/drl-v9 1 8 drl --scale 9 --episodes 2000 --vs rush
#
# Seeds SEED0 … SEED0+S-1 each write OUT_ROOT/seed-<seed>/TRAINER.safetensors (with its manifest,
# curve and checkpoint beside it). Pass sbatch options in $SBATCH_OPTIONS (e.g.
# "--time=12:00:00 --cpus-per-task=2"). The trainer binary is $ARENA_TRAIN (default
# `arena-train` on PATH). Prints ARRAY_JOB=….
set -euo pipefail

if [ "$#" -lt 4 ]; then
    echo "usage: $0 OUT_ROOT SEED0 S TRAINER [arena-train options...]" >&2
    exit 2
fi
out_root=$(realpath -m "$1")
seed0=$2 s=$3 trainer=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
if [ -n "${ARENA_TRAIN:-}" ]; then export ARENA_TRAIN; fi
mkdir -p "$out_root/logs"
# shellcheck disable=SC2086 # SBATCH_OPTIONS is a list of options
array=$(sbatch --parsable --array="0-$((s - 1))" --output="$out_root/logs/seed-%a.out" \
    ${SBATCH_OPTIONS:-} "$here/train-seeds.sbatch" "$out_root" "$seed0" "$trainer" "$@")
echo "ARRAY_JOB=${array%%;*}"
