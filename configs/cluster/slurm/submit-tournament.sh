#!/usr/bin/env bash
# Submits a tournament to Slurm as N shards (an array job) and a dependent merge + report job.
#
#   submit-tournament.sh CONFIG OUT_ROOT N [sbatch options for the shards...]
#
# e.g. submit-tournament.sh configs/table1.toml /shared/runs/table1 16 --cpus-per-task=4 --time=02:00:00
#
# OUT_ROOT must be on a file system every node sees. The arena binary is $ARENA (default:
# `arena` on PATH) and plugins are searched in $ARENA_PLUGIN_DIR first; both are passed to the
# jobs in their environment. Prints the two job ids as ARRAY_JOB=… and MERGE_JOB=…; the merged
# tournament is OUT_ROOT/merged (see docs/cluster.md).
set -euo pipefail

if [ "$#" -lt 3 ]; then
    echo "usage: $0 CONFIG OUT_ROOT N [sbatch options for the shards...]" >&2
    exit 2
fi
config=$(realpath "$1")
out_root=$(realpath -m "$2")
n=$3
shift 3
case "$n" in
    ''|*[!0-9]*|0) echo "$0: N must be a positive number of shards, not '$n'" >&2; exit 2 ;;
esac
here=$(cd "$(dirname "$0")" && pwd)
export ARENA_CLUSTER_DIR=${ARENA_CLUSTER_DIR:-$(dirname "$here")}
if [ -n "${ARENA:-}" ]; then export ARENA; fi
if [ -n "${ARENA_PLUGIN_DIR:-}" ]; then export ARENA_PLUGIN_DIR; fi
mkdir -p "$out_root/logs"

array=$(sbatch --parsable --array="0-$((n - 1))" \
    --output="$out_root/logs/shard-%a.out" "$@" \
    "$here/tournament-shard.sbatch" "$config" "$out_root" "$n")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" \
    --output="$out_root/logs/merge.out" \
    "$here/merge.sbatch" "$out_root" "$n")
merge=${merge%%;*}
echo "ARRAY_JOB=$array"
echo "MERGE_JOB=$merge"
