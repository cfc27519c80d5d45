"""A policy fitted and exported in Python plays `arena match` through the `mlp` plugin, and the
match is the one the Python environment plays with the same policy: same observations, same
actions, same frames."""

import importlib.util
import json
import pathlib
import subprocess

import numpy as np

import swarm_arena

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "behaviour_cloning.py"


def _example():
    spec = importlib.util.spec_from_file_location("behaviour_cloning", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _frames(path):
    lines = [json.loads(line) for line in pathlib.Path(path).read_text().splitlines()]
    return [l for l in lines if l["type"] == "frame"], lines[-1]


def test_fitted_policy_plays_arena_match_exactly_as_in_python(plugin_dir, arena_bin, tmp_path):
    bc = _example()
    model, losses = bc.main(str(tmp_path / "bc"), plugin_dir, steps=150)
    assert losses[-1] < 0.5 * losses[0], "the fit learned something"
    policy = swarm_arena.load_mlp(model)

    seed, scale = 7, 5
    ours = tmp_path / "python.jsonl"
    env = swarm_arena.parallel_env(
        scale=scale, opponent="rush", seed=seed, plugin_dir=plugin_dir,
        render_mode="replay", replay_path=ours,
    )
    obs, _ = env.reset()
    while env.agents:
        names = list(obs)
        u = policy.exact(np.stack([obs[a] for a in names]))
        obs, *_ = env.step(dict(zip(names, u)))
    env.render()

    theirs = tmp_path / "arena.jsonl"
    run = subprocess.run(
        [
            arena_bin, "--plugin-dir", plugin_dir, "match",
            "--blue", "mlp", "--blue-config", f'model = "{model}"',
            "--red", "rush", "--scale", str(scale), "--seed", str(seed),
            "--replay", str(theirs), "--json",
        ],
        capture_output=True, text=True,
    )
    assert run.returncode == 0, run.stderr
    f_ours, end_ours = _frames(ours)
    f_theirs, end_theirs = _frames(theirs)
    assert len(f_ours) > 20
    assert f_ours == f_theirs, "the plugin's match differs from the Python one"
    for k in ("winner", "reason", "steps"):
        assert end_ours[k] == end_theirs[k]
    assert end_theirs["blue"]["strategy"]["name"] == "mlp"
    # The policy moved the agents (not a trivially constant policy).
    xs = [a["pos"] for a in f_ours[-1]["agents"] if a["side"] == "blue"]
    assert xs != [a["pos"] for a in f_ours[0]["agents"] if a["side"] == "blue"][: len(xs)]


def test_fast_and_exact_forward_agree(tmp_path):
    rng = np.random.default_rng(0)
    layers = [
        (rng.normal(size=(16, swarm_arena.OBS_DIM)), rng.normal(size=16)),
        (rng.normal(size=(2, 16)), rng.normal(size=2)),
    ]
    path = tmp_path / "p.safetensors"
    swarm_arena.export_mlp(path, layers, activation="tanh", output_activation="tanh")
    p = swarm_arena.load_mlp(path)
    x = rng.normal(size=(4, swarm_arena.OBS_DIM)).astype(np.float32)
    assert np.allclose(p(x), p.exact(x), atol=1e-5)


def test_the_plugin_refuses_a_missing_or_incompatible_model(plugin_dir, arena_bin, tmp_path):
    def play(config):
        return subprocess.run(
            [arena_bin, "--plugin-dir", plugin_dir, "match", "--blue", "mlp",
             "--blue-config", config, "--red", "rush", "--scale", "3"],
            capture_output=True, text=True,
        )

    r = play("")
    assert r.returncode != 0 or "model = " in r.stdout + r.stderr
    assert "model = " in r.stdout + r.stderr
    rng = np.random.default_rng(0)
    path = tmp_path / "p.safetensors"
    mpath = swarm_arena.export_mlp(
        path, [(rng.normal(size=(2, swarm_arena.OBS_DIM)), np.zeros(2))]
    )
    m = json.loads(pathlib.Path(mpath).read_text())
    m["obs_layout_version"] += 1
    pathlib.Path(mpath).write_text(json.dumps(m))
    r = play(f'model = "{path}"')
    assert "observation layout" in r.stdout + r.stderr
