"""The PettingZoo ``ParallelEnv`` over one arena match (a :class:`swarm_arena._core.Batch` of 1)."""

from __future__ import annotations

import os
import warnings
from typing import Any, Mapping

import numpy as np
from gymnasium.spaces import Box
from pettingzoo import ParallelEnv

from ._core import ACTION_DIM, OBS_DIM, Batch
from ._params import REASONS, params_toml


def observation_box() -> Box:
    """The space of one agent's observation: ``OBS_DIM`` float32 (features of order one)."""
    return Box(low=-np.inf, high=np.inf, shape=(OBS_DIM,), dtype=np.float32)


def action_box() -> Box:
    """The space of one agent's action: ``u = (u0, u1)`` in [-1, 1]² (speed, relative heading)."""
    return Box(low=-1.0, high=1.0, shape=(ACTION_DIM,), dtype=np.float32)


class SwarmArenaEnv(ParallelEnv):
    """One swarm-confrontation match at a time, as a PettingZoo ``ParallelEnv``.

    Agents are ``"{side}_{id}"`` (``blue_0`` …). Against an ``opponent`` plugin only the
    learner's ``side`` is played from Python; with ``opponent=None`` both teams are (blue, then
    red). Rewards, terminations, truncations and infos: see ``docs/python.md``.
    """

    metadata = {"name": "swarm_arena_v0", "render_modes": ["replay"], "is_parallelizable": True}

    def __init__(
        self,
        scale: int = 9,
        opponent: str | None = "expert",
        params: Mapping[str, Any] | None = None,
        seed: int | None = None,
        side: str = "blue",
        opponent_config: str = "",
        plugin_dir: str | os.PathLike | None = None,
        render_mode: str | None = None,
        replay_path: str | os.PathLike = "swarm_arena_replay.jsonl",
        max_cycles: int | None = None,
    ):
        if render_mode not in (None, "replay"):
            raise ValueError(f'render_mode must be None or "replay", not {render_mode!r}')
        self.scale = int(scale)
        self.render_mode = render_mode
        self.replay_path = os.fspath(replay_path)
        self.max_cycles = max_cycles
        self._core = Batch(
            1,
            self.scale,
            opponent,
            opponent_config,
            params_toml(params),
            None if plugin_dir is None else os.fspath(plugin_dir),
            side,
            render_mode == "replay",
            False,
        )
        self.teams = list(self._core.teams)
        self.possible_agents = [f"{t}_{i}" for t in self.teams for i in range(self.scale)]
        self._slot = {a: k for k, a in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        self.observation_spaces = {a: observation_box() for a in self.possible_agents}
        self.action_spaces = {a: action_box() for a in self.possible_agents}
        self._first_seed = 0 if seed is None else int(seed)
        self._seed: int | None = None
        self._steps = 0
        self._actions = np.zeros((1, len(self.teams), self.scale, ACTION_DIM), dtype=np.float32)

    def observation_space(self, agent: str) -> Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> Box:
        return self.action_spaces[agent]

    @property
    def seed_in_play(self) -> int | None:
        """The match seed of the current episode (``arena match --seed`` plays the same one)."""
        return self._seed

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Starts a match: on ``seed`` if given, else the constructor's seed the first time and
        the previous match's seed + 1 after that."""
        if seed is not None:
            self._seed = int(seed)
        elif self._seed is None:
            self._seed = self._first_seed
        else:
            self._seed += 1
        d = self._core.reset(self._seed)
        self._steps = 0
        obs = d["obs"].reshape(-1, OBS_DIM)
        alive = d["alive"].reshape(-1)
        self.agents = [a for a in self.possible_agents if alive[self._slot[a]]]
        observations = {a: obs[self._slot[a]] for a in self.agents}
        infos = {a: {} for a in self.agents}
        return observations, infos

    def step(self, actions: Mapping[str, Any]):
        flat = self._actions.reshape(-1, ACTION_DIM)
        flat.fill(0.0)
        for agent, u in actions.items():
            flat[self._slot[agent]] = u
        d = self._core.step(self._actions)
        self._steps += 1
        obs = d["obs"].reshape(-1, OBS_DIM)
        alive = d["alive"].reshape(-1)
        reward = d["reward"].reshape(-1)
        term = d["terminated"].reshape(-1)
        trunc = d["truncated"].reshape(-1)
        kills = d["kills"].reshape(-1)
        collided = d["collided"].reshape(-1)
        r_l = d["r_l"].reshape(-1)
        r_env = d["r_env"].reshape(-1)
        done = bool(d["done"][0])
        cut = (
            not done and self.max_cycles is not None and self._steps >= int(self.max_cycles)
        )
        outcome = None
        if done:
            result = int(d["result"][0])
            winner = (
                "draw"
                if result == 0
                else self.teams[0]
                if result > 0
                else ("red" if self.teams[0] == "blue" else "blue")
            )
            outcome = {
                "winner": winner,
                "reason": REASONS[int(d["reason"][0])],
                "steps": int(d["steps"][0]),
                "seed": self._seed,
            }
        observations, rewards, terminations, truncations, infos = {}, {}, {}, {}, {}
        n = self.scale
        for a in self.agents:
            k = self._slot[a]
            observations[a] = obs[k]
            rewards[a] = float(reward[k])
            terminations[a] = bool(term[k])
            truncations[a] = bool(trunc[k]) or cut
            info = {
                "kills": int(kills[k]),
                "collided": bool(collided[k]),
                "eliminated": not bool(alive[k]),
                "r_l": float(r_l[k]),
                "r_env": float(r_env[k // n]),
            }
            if outcome is not None:
                info["outcome"] = outcome
            infos[a] = info
        self.agents = [a for a in self.agents if not (terminations[a] or truncations[a])]
        return observations, rewards, terminations, truncations, infos

    def render(self):
        """With ``render_mode="replay"``: writes the match so far as an arena replay
        (``replay_path``; ``arena replay`` turns it into the HTML viewer) and returns its path."""
        if self.render_mode is None:
            warnings.warn(
                'render() needs render_mode="replay" (it writes the arena replay file)',
                stacklevel=2,
            )
            return None
        self._core.write_replay(0, self.replay_path)
        return self.replay_path

    def close(self):
        pass


def parallel_env(
    scale: int = 9,
    opponent: str | None = "expert",
    params: Mapping[str, Any] | None = None,
    seed: int | None = None,
    **kwargs: Any,
) -> SwarmArenaEnv:
    """A PettingZoo ``ParallelEnv``: the learner's team at scale ``scale`` (V``scale``) against
    the strategy plugin ``opponent`` (any installed plugin: ``expert``, ``rush``, ``drl``, …; found
    in ``plugin_dir``, then ``ARENA_PLUGIN_PATH``), or both teams from Python with
    ``opponent=None``. ``params`` overrides scenario parameters (``docs/rules.md``); ``seed`` is
    the first match's seed. Other keywords: ``side``, ``opponent_config``, ``plugin_dir``,
    ``render_mode`` (``"replay"``), ``replay_path``, ``max_cycles``."""
    return SwarmArenaEnv(scale=scale, opponent=opponent, params=params, seed=seed, **kwargs)
