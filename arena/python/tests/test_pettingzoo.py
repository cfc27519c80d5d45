"""PettingZoo's own checks on the environment, and what the API promises beyond them."""

import json

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

import swarm_arena


def test_parallel_api_against_a_plugin(plugin_dir):
    env = swarm_arena.parallel_env(scale=5, opponent="rush", seed=0, plugin_dir=plugin_dir)
    parallel_api_test(env, num_cycles=1000)


def test_parallel_api_both_teams_from_python():
    env = swarm_arena.parallel_env(scale=3, opponent=None, seed=1)
    assert env.possible_agents == [f"blue_{i}" for i in range(3)] + [f"red_{i}" for i in range(3)]
    parallel_api_test(env, num_cycles=1000)


def test_parallel_api_against_the_expert(plugin_dir):
    env = swarm_arena.parallel_env(scale=3, opponent="expert", seed=2, plugin_dir=plugin_dir)
    parallel_api_test(env, num_cycles=300)


@pytest.mark.parametrize("opponent", ["rush", None])
def test_parallel_seed(plugin_dir, opponent):
    parallel_seed_test(
        lambda: swarm_arena.parallel_env(scale=5, opponent=opponent, plugin_dir=plugin_dir),
        num_cycles=300,
    )


def test_seeds_fix_the_match_and_differ_from_each_other(plugin_dir):
    def first_obs(seed):
        env = swarm_arena.parallel_env(scale=5, opponent="rush", plugin_dir=plugin_dir)
        obs, _ = env.reset(seed=seed)
        return np.stack([obs[a] for a in env.agents])

    assert np.array_equal(first_obs(3), first_obs(3))
    assert not np.array_equal(first_obs(3), first_obs(4))
    env = swarm_arena.parallel_env(scale=5, opponent="rush", seed=7, plugin_dir=plugin_dir)
    env.reset()
    assert env.seed_in_play == 7
    env.reset()
    assert env.seed_in_play == 8


def test_spaces_layout_and_observations(plugin_dir):
    env = swarm_arena.parallel_env(scale=9, opponent="rush", plugin_dir=plugin_dir)
    obs, infos = env.reset(seed=0)
    layout = swarm_arena.obs_layout()
    assert layout["dim"] == swarm_arena.OBS_DIM == env.observation_space("blue_0").shape[0]
    assert env.action_space("blue_0").shape == (2,)
    for a in env.agents:
        o = obs[a]
        assert o.dtype == np.float32 and env.observation_space(a).contains(o)
        # Own heading block is a unit vector; the enemy count is 1 (all alive) at the start.
        assert abs(np.hypot(o[2], o[3]) - 1.0) < 1e-5
        assert o[layout["counts"] + 1] == 1.0


def test_rewards_are_r_env_plus_r_l_and_infos_report_the_step(plugin_dir):
    env = swarm_arena.parallel_env(scale=5, opponent="rush", seed=11, plugin_dir=plugin_dir)
    obs, _ = env.reset()
    kills, lost, r_env_sum = 0, 0, 0.0
    rng = np.random.default_rng(0)
    outcome = None
    while env.agents:
        actions = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(actions)
        for a, info in infos.items():
            assert rew[a] == pytest.approx(info["r_env"] + info["r_l"], abs=1e-5)
            assert info["r_l"] <= 0.0
            assert term[a] or not info["eliminated"]
            kills += info["kills"]
            lost += info["eliminated"]
        r_env_sum += next(iter(infos.values()))["r_env"]
        outcome = next(iter(infos.values())).get("outcome", outcome)
    assert outcome is not None and outcome["reason"] in ("elimination", "step_limit", "mutual_elimination")
    # r_env summed over the match = enemies eliminated − own agents eliminated.
    assert r_env_sum == pytest.approx(kills - lost)


def test_params_and_max_cycles_truncate(plugin_dir):
    env = swarm_arena.parallel_env(
        scale=3, opponent="rush", params={"max_steps": 20}, seed=0, plugin_dir=plugin_dir
    )
    env.reset()
    for _ in range(20):
        _, _, term, trunc, infos = env.step({a: np.array([-1.0, 0.0], np.float32) for a in env.agents})
    assert not env.agents
    assert all(trunc.values()) and not any(term.values())
    assert next(iter(infos.values()))["outcome"]["reason"] == "step_limit"
    env = swarm_arena.parallel_env(scale=3, opponent=None, max_cycles=5, seed=0)
    env.reset()
    for _ in range(5):
        _, _, _, trunc, _ = env.step({a: np.zeros(2, np.float32) for a in env.agents})
    assert all(trunc.values()) and not env.agents
    with pytest.raises(ValueError, match="max_steps"):
        swarm_arena.parallel_env(scale=3, opponent=None, params={"max_steps": 0})


def test_a_missing_plugin_names_the_fix(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        swarm_arena.parallel_env(scale=3, opponent="no_such_plugin", plugin_dir=tmp_path)
    msg = str(e.value)
    assert "libstrategy_no_such_plugin.so" in msg
    assert "plugin_dir=" in msg and "ARENA_PLUGIN_PATH" in msg


def test_render_writes_the_arena_replay(plugin_dir, tmp_path):
    path = tmp_path / "match.jsonl"
    env = swarm_arena.parallel_env(
        scale=3, opponent="rush", seed=5, plugin_dir=plugin_dir,
        render_mode="replay", replay_path=path,
    )
    env.reset()
    steps = 0
    while env.agents:
        env.step({a: np.array([1.0, 0.1], np.float32) for a in env.agents})
        steps += 1
    assert env.render() == str(path)
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert lines[0]["type"] == "header" and lines[0]["seed"] == 5
    assert lines[0]["blue"]["name"] == "python" and lines[0]["red"]["name"] == "rush"
    assert [l["type"] for l in lines[1:-1]] == ["frame"] * (steps + 1)
    assert lines[-1]["type"] == "end" and lines[-1]["steps"] == steps


def test_vector_env_matches_the_single_env(plugin_dir):
    n, scale = 3, 5
    venv = swarm_arena.vector_env(n, scale=scale, opponent="rush", seed=20, plugin_dir=plugin_dir)
    obs, info = venv.reset()
    assert obs.shape == (n, scale, swarm_arena.OBS_DIM) and info["alive"].all()
    single = swarm_arena.parallel_env(scale=scale, opponent="rush", plugin_dir=plugin_dir)
    sobs, _ = single.reset(seed=21)
    assert np.array_equal(obs[1], np.stack([sobs[f"blue_{i}"] for i in range(scale)]))
    rng = np.random.default_rng(1)
    for _ in range(50):
        actions = rng.uniform(-1, 1, (n, scale, 2)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(actions)
        sobs, srew, _, _, _ = single.step(
            {a: actions[1, int(a.split("_")[1])] for a in single.agents}
        )
        for a, o in sobs.items():
            i = int(a.split("_")[1])
            assert np.array_equal(obs[1, i], o) and rew[1, i] == np.float32(srew[a])
    assert rew.shape == term.shape == trunc.shape == (n, scale)
    with pytest.raises(ValueError):
        venv.step(np.zeros((n, scale, 3), np.float32))


def test_vector_env_resets_ended_matches(plugin_dir):
    venv = swarm_arena.vector_env(2, scale=3, opponent=None, params={"max_steps": 10}, seed=0)
    venv.reset()
    for step in range(10):
        obs, rew, term, trunc, info = venv.step(np.zeros((2, 6, 2), np.float32))
    assert info["done"].all() and (info["steps"] == 10).all()
    assert trunc.all() and info["alive"].all()
    assert venv.reasons[int(info["reason"][0])] == "step_limit"
