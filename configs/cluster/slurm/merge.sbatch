#!/usr/bin/env bash
# The job after a tournament's array job (--dependency=afterok:<array job>): merges the
# shards into OUT_ROOT/merged and writes its report. Submitted by submit-tournament.sh.
#
#   sbatch --dependency=afterok:ARRAY_JOB merge.sbatch OUT_ROOT N
#
#SBATCH --job-name=arena-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${ARENA_CLUSTER_DIR:?set ARENA_CLUSTER_DIR to the directory holding merge-shards.sh}"
exec "$ARENA_CLUSTER_DIR/merge-shards.sh" "$1" "$2"
