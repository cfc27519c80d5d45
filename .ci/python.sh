#!/usr/bin/env bash
# The Python front (arena/python, docs/python.md): build the swarm_arena wheel with maturin, install
# it in a fresh venv, and run its pytest suite (PettingZoo's parallel_api_test and seed test, the
# mlp plugin round trip). Called by .ci/run before `cargo test --workspace`; the debug builds it
# makes (plugins, the arena binary, the shared dependencies) are the ones cargo test reuses.
# Fails loudly: any missing tool, failed install, build or test exits non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
work="$CARGO_TARGET_DIR/python-ci"
py="${PYTHON:-python3}"

echo "== python: interpreter and a fresh venv ($work/venv)"
if ! command -v "$py" >/dev/null 2>&1 || ! "$py" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    if ! command -v apt-get >/dev/null 2>&1; then
        echo "no usable $py (with venv and ensurepip) and no apt-get: install Python 3.9+ with venv" >&2
        exit 1
    fi
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo -n"; fi
    export DEBIAN_FRONTEND=noninteractive
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq python3 python3-venv python3-pip >/dev/null
    py=python3
fi
"$py" --version
rm -rf "$work"
mkdir -p "$work/wheels"
"$py" -m venv "$work/venv"
vpy="$work/venv/bin/python"
"$vpy" -m pip install -q --upgrade pip
"$vpy" -m pip install -q maturin pettingzoo gymnasium numpy pytest
"$vpy" -m pip list 2>/dev/null | grep -i -E '^(maturin|pettingzoo|gymnasium|numpy|pytest) '

echo "== python: plugins and the arena binary the tests play (debug)"
cargo build -p arena-cli -p strategy-rush -p strategy-expert -p strategy-mlp

echo "== python: maturin build (dev profile) and pip install of the wheel"
"$work/venv/bin/maturin" build --profile dev -m arena/python/Cargo.toml --out "$work/wheels"
wheel=$(ls "$work"/wheels/swarm_arena-*.whl)
"$vpy" -m pip install -q "$wheel"

echo "== python: pytest arena/python/tests"
# Run from outside the source tree so the installed wheel, not the sources, is imported.
cd "$work"
ARENA_PLUGIN_PATH="$CARGO_TARGET_DIR/debug" ARENA_BIN="$CARGO_TARGET_DIR/debug/arena" \
    "$vpy" -m pytest -q "$root/arena/python/tests"
