#!/usr/bin/env bash
# One task of a Slurm array job over training seeds: `arena-train` with learner seed
# SEED0 + $SLURM_ARRAY_TASK_ID, writing OUT_ROOT/seed-<seed>/ (drl.safetensors, or the hrl.* stem). Submitted by submit-train.sh; the
# task resumes from its checkpoint when it is requeued. See docs/cluster.md.
#
#   sbatch --array=0-(S-1) train-seeds.sbatch OUT_ROOT SEED0 TRAINER [arena-train options...]
#
# TRAINER is `drl` or `hrl`; the options are the trainer's (e.g. --scale 9 --episodes 2000).
#SBATCH --job-name=arena-train
#SBATCH --cpus-per-task=1
#SBATCH --requeue
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=0-(S-1)}"
out_root=$1 seed0=$2 trainer=$3
shift 3
seed=$((seed0 + SLURM_ARRAY_TASK_ID))
dir="$out_root/seed-$seed"
mkdir -p "$dir"
# drl writes OUT (weights) and OUT-without-extension.checkpoint/; hrl takes a stem.
case "$trainer" in
    drl) out="$dir/drl.safetensors" ;;
    hrl) out="$dir/hrl" ;;
    *) echo "$0: TRAINER must be drl or hrl, not '$trainer'" >&2; exit 2 ;;
esac
resume=()
if [ -d "$dir/$trainer.checkpoint" ]; then resume+=(--resume); fi
exec "${ARENA_TRAIN:-arena-train}" "$trainer" --seed "$seed" --out "$out" --quiet \
    "${resume[@]}" "$@"
