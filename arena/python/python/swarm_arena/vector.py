"""``n`` arena matches stepped together in Rust, with batched numpy arrays in and out."""

from __future__ import annotations

import os
from typing import Any, Mapping

import numpy as np
from gymnasium.spaces import Box

from ._core import ACTION_DIM, OBS_DIM, Batch
from ._params import REASONS, params_toml
from .env import action_box, observation_box


class SwarmArenaVectorEnv:
    """``n`` matches of one configuration; arrays are ``(n, agents, …)`` with ``agents`` = the
    teams played from Python × N (blue then red when both are).

    ``step`` takes ``actions`` of shape ``(n, agents, 2)`` and returns ``obs (n, agents, OBS_DIM)``,
    ``reward``, ``terminated``, ``truncated`` (each ``(n, agents)``) and an ``info`` dict of
    arrays: ``alive``, ``kills``, ``collided``, ``r_l`` ``(n, agents)``, ``r_env`` ``(n, teams)``,
    ``done``, ``result`` (+1 the first team won, −1 lost, 0 draw), ``steps``, ``reason``
    ``(n,)``. A match that ends is reset at once on the next seed: that step's rewards and flags
    are the ended match's, its ``obs`` and ``alive`` already the new match's. A dead agent's
    observation is zeros, its action ignored.
    """

    reasons = REASONS

    def __init__(
        self,
        n: int,
        scale: int = 9,
        opponent: str | None = "expert",
        params: Mapping[str, Any] | None = None,
        seed: int | None = None,
        side: str = "blue",
        opponent_config: str = "",
        plugin_dir: str | os.PathLike | None = None,
    ):
        self.num_envs = int(n)
        self.scale = int(scale)
        self._core = Batch(
            self.num_envs,
            self.scale,
            opponent,
            opponent_config,
            params_toml(params),
            None if plugin_dir is None else os.fspath(plugin_dir),
            side,
            False,
            True,
        )
        self.teams = list(self._core.teams)
        self.num_agents = len(self.teams) * self.scale
        self.single_observation_space = observation_box()
        self.single_action_space = action_box()
        self.observation_space = Box(
            -np.inf, np.inf, (self.num_envs, self.num_agents, OBS_DIM), np.float32
        )
        self.action_space = Box(-1.0, 1.0, (self.num_envs, self.num_agents, ACTION_DIM), np.float32)
        self._first_seed = 0 if seed is None else int(seed)

    def _shape(self, a: np.ndarray, last: int | None = None) -> np.ndarray:
        shape = (self.num_envs, self.num_agents) + ((last,) if last else ())
        return a.reshape(shape)

    def reset(self, seed: int | None = None):
        """Match i starts on seed ``seed + i`` (the constructor's seed if None); later matches
        take the following seeds in the order they end. Returns ``(obs, {"alive": …})``."""
        base = self._first_seed if seed is None else int(seed)
        d = self._core.reset(base)
        return self._shape(d["obs"], OBS_DIM), {"alive": self._shape(d["alive"])}

    def step(self, actions: np.ndarray):
        a = np.ascontiguousarray(actions, dtype=np.float32).reshape(
            self.num_envs, len(self.teams), self.scale, ACTION_DIM
        )
        d = self._core.step(a)
        info = {
            "alive": self._shape(d["alive"]),
            "kills": self._shape(d["kills"]),
            "collided": self._shape(d["collided"]),
            "r_l": self._shape(d["r_l"]),
            "r_env": d["r_env"],
            "done": d["done"],
            "result": d["result"],
            "steps": d["steps"],
            "reason": d["reason"],
        }
        return (
            self._shape(d["obs"], OBS_DIM),
            self._shape(d["reward"]),
            self._shape(d["terminated"]),
            self._shape(d["truncated"]),
            info,
        )

    def close(self):
        pass


def vector_env(n: int, scale: int = 9, opponent: str | None = "expert", **kwargs: Any):
    """``n`` matches stepped together in Rust (see :class:`SwarmArenaVectorEnv`); keywords as
    :func:`swarm_arena.parallel_env` (``params``, ``seed``, ``side``, ``opponent_config``,
    ``plugin_dir``)."""
    return SwarmArenaVectorEnv(n, scale=scale, opponent=opponent, **kwargs)
