"""PettingZoo's and Gymnasium's own API checks on the wakesteer environments."""

import numpy as np
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import wakesteer
from wakesteer.gym import FarmEnv


def test_parallel_env_passes_pettingzoos_api_test(small_config):
    env = wakesteer.ParallelEnv(small_config)
    assert env.possible_agents == ["wt0", "wt1", "wt2"]
    parallel_api_test(env, num_cycles=20)


def test_gymnasium_wrapper_passes_check_env(small_config):
    env = FarmEnv(small_config)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert obs.shape == (18,) and obs.dtype == np.float32
    obs, r, term, trunc, info = env.step(np.zeros(3, dtype=np.float32))
    assert np.isfinite(r) and len(info["power_kw"]) == 3


def test_truncation_at_the_reset_interval_and_info(small_config):
    env = wakesteer.ParallelEnv(small_config)
    env.reset(seed=0)
    for k in range(6):
        obs, rew, term, trunc, info = env.step({a: np.array([0.5], np.float32) for a in env.possible_agents})
        assert not any(term.values())
        assert all(v == (k == 5) for v in trunc.values())
    assert env.agents == []
    i = info["wt1"]
    for key in ("power_kw", "yaw_deg", "del_agent_knm", "del_baseline_knm", "delta_pct", "r_power", "r_penalty"):
        assert np.isfinite(i[key]), key
    assert info["wt0"]["yaw_deg"] > 0.0


def test_overrides_and_unknown_keys(small_config):
    env = wakesteer.ParallelEnv(small_config, delta_max="none", **{"env.ti": 0.08})
    assert 'delta_max = "none"' in env.config_toml and "ti = 0.08" in env.config_toml
    try:
        wakesteer.ParallelEnv(small_config, tii=0.05)
    except ValueError as e:
        assert "tii" in str(e)
    else:
        raise AssertionError("an unknown key was accepted")


def test_vector_env_steps_in_rust_threads_and_restarts_truncated_episodes(small_config):
    v = wakesteer.VectorEnv(3, small_config, seed=1)
    obs = v.observations()
    assert obs.shape == (3, 3, wakesteer.OBS_DIM)
    for k in range(6):
        obs, rewards, trunc = v.step(np.zeros((3, 3), np.float32))
        assert rewards.shape == (3,) and np.all(np.isfinite(rewards))
    assert trunc.all()
