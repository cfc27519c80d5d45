#!/usr/bin/env bash
# Merges the shard directories of a tournament (written by run-shard.sh) into
# OUT_ROOT/merged and writes its report; the last step of a Slurm or Kubernetes run.
#
#   merge-shards.sh OUT_ROOT SHARDS [arena report options...]
#
# Environment: ARENA, ARENA_PLUGIN_DIR as for run-shard.sh.
set -euo pipefail

if [ "$#" -lt 2 ]; then
    echo "usage: $0 OUT_ROOT SHARDS [arena report options...]" >&2
    exit 2
fi
out_root=$1 shards=$2
shift 2
arena=${ARENA:-arena}
common=()
if [ -n "${ARENA_PLUGIN_DIR:-}" ]; then common+=(--plugin-dir "$ARENA_PLUGIN_DIR"); fi

dirs=()
for ((k = 0; k < shards; k++)); do
    d="$out_root/shard-$k-of-$shards"
    if [ -d "$d" ]; then
        dirs+=("$d")
    else
        echo "warning: $d is missing; its matches will be reported missing" >&2
    fi
done
if [ "${#dirs[@]}" -eq 0 ]; then
    echo "$0: no shard directory under $out_root" >&2
    exit 1
fi
"$arena" "${common[@]}" merge "$out_root/merged" "${dirs[@]}"
"$arena" "${common[@]}" report "$out_root/merged" "$@"
