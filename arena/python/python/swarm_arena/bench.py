"""Environment steps per second through Python: the PettingZoo env (1 match), the vector env (n
matches stepped in Rust) and, when the ``mpe2`` package is installed, MPE2's ``simple_tag`` at
the same team size. One env step = one decision round of every agent in one match.

    python -m swarm_arena.bench [--scales 5 9 20] [--n 64] [--seconds 3] [--opponent rush]

Prints a Markdown table. Actions are drawn uniformly at random ahead of the timed loop, so the
numbers measure the environments, not the policy.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import swarm_arena


def _timed(step, reset, seconds: float) -> float:
    """Steps per second of ``step()`` over about ``seconds`` (``step`` returns True when done)."""
    reset()
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(100):
            if step():
                reset()
            n += 1
        dt = time.perf_counter() - t0
        if dt >= seconds:
            return n / dt


def bench_parallel(scale: int, opponent, seconds: float, plugin_dir=None) -> float:
    env = swarm_arena.parallel_env(scale=scale, opponent=opponent, seed=0, plugin_dir=plugin_dir)
    rng = np.random.default_rng(0)
    pool = rng.uniform(-1, 1, (256, len(env.possible_agents), 2)).astype(np.float32)
    slot = {a: i for i, a in enumerate(env.possible_agents)}
    k = [0]

    def step():
        u = pool[k[0] % 256]
        k[0] += 1
        env.step({a: u[slot[a]] for a in env.agents})
        return not env.agents

    return _timed(step, lambda: env.reset(), seconds)


def bench_vector(n: int, scale: int, opponent, seconds: float, plugin_dir=None) -> float:
    venv = swarm_arena.vector_env(n, scale=scale, opponent=opponent, seed=0, plugin_dir=plugin_dir)
    rng = np.random.default_rng(0)
    pool = rng.uniform(-1, 1, (16, n, venv.num_agents, 2)).astype(np.float32)
    k = [0]

    def step():
        venv.step(pool[k[0] % 16])
        k[0] += 1
        return False

    return n * _timed(step, lambda: venv.reset(), seconds)


def bench_mpe(scale: int, seconds: float) -> float | None:
    try:
        from mpe2 import simple_tag_v4 as simple_tag
    except ImportError:
        return None
    env = simple_tag.parallel_env(
        num_good=scale, num_adversaries=scale, num_obstacles=2, max_cycles=1000,
        continuous_actions=True,
    )
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    spaces = {a: env.action_space(a) for a in env.possible_agents}
    pool = [
        {a: rng.uniform(s.low, s.high).astype(np.float32) for a, s in spaces.items()}
        for _ in range(64)
    ]
    k = [0]

    def step():
        acts = pool[k[0] % 64]
        k[0] += 1
        env.step({a: acts[a] for a in env.agents})
        return not env.agents

    return _timed(step, lambda: env.reset(seed=0), seconds)


def main(argv=None):
    p = argparse.ArgumentParser(description="Swarm Arena environment steps/s through Python")
    p.add_argument("--scales", type=int, nargs="+", default=[5, 9, 20])
    p.add_argument("--n", type=int, default=64, help="matches in the vector env")
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument(
        "--opponent", default=None,
        help="opponent plugin (default: none, both teams from Python, as in MPE)",
    )
    p.add_argument("--plugin-dir", default=None)
    a = p.parse_args(argv)
    who = a.opponent or "both teams from Python"
    print(f"| scale | swarm_arena env, 1 match ({who}) | swarm_arena vector env, {a.n} matches | MPE2 simple_tag ({'N vs N'}) |")
    print("|---|---|---|---|")
    for s in a.scales:
        one = bench_parallel(s, a.opponent, a.seconds, a.plugin_dir)
        vec = bench_vector(a.n, s, a.opponent, a.seconds, a.plugin_dir)
        mpe = bench_mpe(s, a.seconds)
        mpe_s = "not installed" if mpe is None else f"{mpe:,.0f}"
        print(f"| V{s} | {one:,.0f} | {vec:,.0f} | {mpe_s} |", flush=True)


if __name__ == "__main__":
    main()
