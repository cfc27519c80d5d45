#!/usr/bin/env bash
# One task of a Slurm array job: shard $SLURM_ARRAY_TASK_ID of a tournament. Submitted by
# submit-tournament.sh (which passes the arguments and ARENA_CLUSTER_DIR); see docs/cluster.md.
#
#   sbatch --array=0-$((N-1)) tournament-shard.sbatch CONFIG OUT_ROOT N
#
#SBATCH --job-name=arena-shard
#SBATCH --cpus-per-task=1
#SBATCH --requeue
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=0-(N-1)}"
: "${ARENA_CLUSTER_DIR:?set ARENA_CLUSTER_DIR to the directory holding run-shard.sh}"
# One thread per allocated CPU.
export ARENA_JOBS=${ARENA_JOBS:-${SLURM_CPUS_PER_TASK:-1}}
exec "$ARENA_CLUSTER_DIR/run-shard.sh" "$1" "$2" "$3" "$SLURM_ARRAY_TASK_ID"
