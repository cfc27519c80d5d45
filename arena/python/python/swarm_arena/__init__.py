"""Swarm Arena as a Python environment: red-vs-blue swarm confrontation simulated in Rust.

- :func:`parallel_env` — a PettingZoo ``ParallelEnv`` for one match at a time.
- :func:`vector_env` — ``n`` matches stepped together in Rust, batched numpy arrays in and out.
- :func:`export_mlp` / :func:`load_mlp` — save a policy for the ``mlp`` strategy plugin.

Observations come from the arena's Rust encoder (``learning::obs``, the layout
:data:`OBS_LAYOUT_VERSION`, :data:`OBS_DIM` floats per agent), the same code the ``mlp`` plugin
runs, so a policy trained here sees identical observations in ``arena match``. See
``docs/python.md``.
"""

from ._core import ACTION_DIM, OBS_DIM, OBS_LAYOUT_VERSION, obs_layout
from .env import SwarmArenaEnv, parallel_env
from .export import MlpPolicy, export_mlp, load_mlp
from .vector import SwarmArenaVectorEnv, vector_env

__all__ = [
    "ACTION_DIM",
    "OBS_DIM",
    "OBS_LAYOUT_VERSION",
    "MlpPolicy",
    "SwarmArenaEnv",
    "SwarmArenaVectorEnv",
    "export_mlp",
    "load_mlp",
    "obs_layout",
    "parallel_env",
    "vector_env",
]
