"""Fit a tiny policy in numpy, export it, and play it with the `mlp` plugin.

Behaviour cloning of a simple rule: "full speed towards the goal slot" (the goal slot of the
observation holds the nearest enemy in the team's intel). The script collects observations
from matches against `rush`, labels them with the rule, fits an 85→32→2 ReLU network by
full-batch gradient descent (numpy only, a few seconds), exports it and prints the command that
plays it in the arena:

    python behaviour_cloning.py OUT_DIR [--plugin-dir DIR]
    arena match --blue mlp --blue-config 'model = "OUT_DIR/policy.safetensors"' --red rush
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import swarm_arena

GOAL = swarm_arena.obs_layout()["goal"]


def rule(obs: np.ndarray) -> np.ndarray:
    """The teacher: u0 = 1 (full speed), u1 = bearing of the goal slot / π (turn towards it)."""
    bearing = np.arctan2(obs[..., GOAL + 1], obs[..., GOAL]) / np.pi
    return np.stack([np.ones_like(bearing), bearing], axis=-1).astype(np.float32)


def collect(plugin_dir, matches=3, scale=5, seed=0, noise=0.3):
    """Observations of the learner's agents over a few matches, acting by the rule plus noise."""
    rng = np.random.default_rng(seed)
    env = swarm_arena.parallel_env(scale=scale, opponent="rush", seed=seed, plugin_dir=plugin_dir)
    xs = []
    for _ in range(matches):
        obs, _ = env.reset()
        while env.agents:
            xs.extend(obs.values())
            actions = {
                a: np.clip(rule(o) + rng.normal(0, noise, 2), -1, 1).astype(np.float32)
                for a, o in obs.items()
            }
            obs, *_ = env.step(actions)
    return np.stack(xs)


def fit(x: np.ndarray, y: np.ndarray, hidden=32, steps=400, lr=0.05, seed=0):
    """Least squares on a one-hidden-layer ReLU network, full-batch gradient descent with Adam."""
    rng = np.random.default_rng(seed)
    params = [
        rng.normal(0, np.sqrt(2 / x.shape[1]), (hidden, x.shape[1])),
        np.zeros(hidden),
        rng.normal(0, np.sqrt(1 / hidden), (y.shape[1], hidden)),
        np.zeros(y.shape[1]),
    ]
    m = [np.zeros_like(p) for p in params]
    v = [np.zeros_like(p) for p in params]
    losses = []
    for t in range(1, steps + 1):
        w1, b1, w2, b2 = params
        z = x @ w1.T + b1
        h = np.maximum(z, 0)
        out = h @ w2.T + b2
        err = out - y
        losses.append(float((err**2).mean()))
        g_out = 2 * err / err.size
        g_w2 = g_out.T @ h
        g_b2 = g_out.sum(0)
        g_h = g_out @ w2 * (z > 0)
        g_w1 = g_h.T @ x
        g_b1 = g_h.sum(0)
        for i, g in enumerate([g_w1, g_b1, g_w2, g_b2]):
            m[i] = 0.9 * m[i] + 0.1 * g
            v[i] = 0.999 * v[i] + 0.001 * g * g
            params[i] -= lr * (m[i] / (1 - 0.9**t)) / (np.sqrt(v[i] / (1 - 0.999**t)) + 1e-8)
    w1, b1, w2, b2 = params
    return [(w1, b1), (w2, b2)], losses


def main(out_dir: str, plugin_dir=None, steps=400):
    os.makedirs(out_dir, exist_ok=True)
    x = collect(plugin_dir)
    y = rule(x)
    layers, losses = fit(x, y, steps=steps)
    path = os.path.join(out_dir, "policy.safetensors")
    # Identity output: the plugin clamps u to [-1, 1], like the environment.
    swarm_arena.export_mlp(path, layers, activation="relu", output_activation="identity")
    print(f"{len(x)} samples, loss {losses[0]:.4f} -> {losses[-1]:.4f}; wrote {path}")
    print(f"play it: arena match --blue mlp --blue-config 'model = \"{path}\"' --red rush")
    return path, losses


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out_dir")
    p.add_argument("--plugin-dir", default=None)
    p.add_argument("--steps", type=int, default=400)
    a = p.parse_args()
    main(a.out_dir, a.plugin_dir, a.steps)
