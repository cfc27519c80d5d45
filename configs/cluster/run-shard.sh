#!/usr/bin/env bash
# Plays one shard of a tournament, starting it or resuming it: the one command behind the Slurm
# array job (slurm/tournament-shard.sbatch) and the Kubernetes Indexed Job
# (kubernetes/tournament-job.yaml). See docs/cluster.md.
#
#   run-shard.sh CONFIG OUT_ROOT SHARDS INDEX [extra arena tournament options...]
#
# Writes OUT_ROOT/shard-INDEX-of-SHARDS. A shard directory that already has a manifest (a task
# that was preempted, requeued or killed) is resumed, so running a task twice is harmless.
# Environment: ARENA (the arena binary, default `arena` on PATH), ARENA_PLUGIN_DIR (searched
# for plugins first), ARENA_JOBS (threads, default all CPUs).
set -euo pipefail

if [ "$#" -lt 4 ]; then
    echo "usage: $0 CONFIG OUT_ROOT SHARDS INDEX [arena tournament options...]" >&2
    exit 2
fi
config=$1 out_root=$2 shards=$3 index=$4
shift 4
case "$index" in
    ''|*[!0-9]*) echo "$0: shard index '$index' is not a number (is the array index variable set?)" >&2; exit 2 ;;
esac
arena=${ARENA:-arena}
common=()
if [ -n "${ARENA_PLUGIN_DIR:-}" ]; then common+=(--plugin-dir "$ARENA_PLUGIN_DIR"); fi
jobs=()
if [ -n "${ARENA_JOBS:-}" ]; then jobs+=(--jobs "$ARENA_JOBS"); fi

dir="$out_root/shard-$index-of-$shards"
mkdir -p "$out_root"
if [ -f "$dir/manifest.json" ] && [ -f "$dir/tournament.toml" ]; then
    echo "resuming shard $index/$shards in $dir"
    exec "$arena" "${common[@]}" tournament --resume "$dir" "${jobs[@]}" --no-report "$@"
else
    echo "starting shard $index/$shards of $config in $dir"
    exec "$arena" "${common[@]}" tournament "$config" --shard "$index/$shards" --out "$dir" \
        "${jobs[@]}" --no-report --yes "$@"
fi
