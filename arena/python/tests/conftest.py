"""Where the tests find the arena's plugins and binary: ``ARENA_PLUGIN_PATH`` (the directory of
``libstrategy_rush.so``, ``libstrategy_expert.so``, ``libstrategy_mlp.so``) and ``ARENA_BIN`` (the
``arena`` executable). ``.ci/python.sh`` sets both; a missing one fails the run, it never skips."""

import os
import pathlib

import pytest


def _need(var: str) -> str:
    value = os.environ.get(var)
    if not value:
        pytest.fail(
            f"{var} is not set: run the tests through .ci/python.sh, or build the plugins and the "
            f"arena binary (cargo build -p arena-cli -p strategy-rush -p strategy-expert "
            f"-p strategy-mlp) and set ARENA_PLUGIN_PATH=target/debug ARENA_BIN=target/debug/arena",
            pytrace=False,
        )
    return value


@pytest.fixture(scope="session")
def plugin_dir() -> str:
    d = _need("ARENA_PLUGIN_PATH").split(os.pathsep)[0]
    for name in ("rush", "expert", "mlp"):
        lib = pathlib.Path(d) / f"libstrategy_{name}.so"
        if not lib.is_file():
            pytest.fail(f"{lib} is missing: cargo build -p strategy-{name}", pytrace=False)
    return d


@pytest.fixture(scope="session")
def arena_bin() -> str:
    b = _need("ARENA_BIN")
    if not os.access(b, os.X_OK):
        pytest.fail(f"ARENA_BIN={b} is not an executable: cargo build -p arena-cli", pytrace=False)
    return b
