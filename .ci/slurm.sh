#!/usr/bin/env bash
# Installs Slurm and munge (Debian: slurm-wlm, munge) for the Slurm integration test
# (arena/cli/tests/it/slurm.rs), which starts its own single-node cluster in a temporary
# directory; this script only installs the packages. Fails loudly when it cannot.
set -euo pipefail

if command -v slurmctld >/dev/null 2>&1 && command -v slurmd >/dev/null 2>&1 \
    && command -v munged >/dev/null 2>&1 && command -v sbatch >/dev/null 2>&1; then
    echo "slurm present: $(slurmctld -V)"
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "no Slurm and no apt-get: install slurm-wlm and munge (slurmctld, slurmd, sbatch, munged)" >&2
    exit 1
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo -n"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq slurm-wlm munge >/dev/null
for p in slurmctld slurmd munged sbatch scontrol sinfo; do
    if ! command -v "$p" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$p" ]; then
        echo "slurm-wlm/munge installed, but $p is missing" >&2
        exit 1
    fi
done
echo "slurm installed: $(slurmctld -V)"
