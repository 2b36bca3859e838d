"""PettingZoo's and Gymnasium's own API checks on the wakesteer environments."""

import numpy as np
import pytest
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


def test_vector_env_is_a_gymnasium_vector_env_with_the_final_observation(small_config):
    v = wakesteer.VectorEnv(3, small_config, seed=1)
    assert v.threads >= 1 and v.observations().shape == (3, 3, wakesteer.OBS_DIM)
    assert v.single_observation_space.shape == (18,) and v.action_space.shape == (3, 3)
    obs, infos = v.reset(seed=4)
    assert obs.shape == (3, 18) and obs.dtype == np.float32 and obs.flags.writeable
    # Environment i of reset(seed=s) is a ParallelEnv reset with seed s + i, bit for bit,
    # and the final observation at truncation is the episode's last.
    ref = wakesteer.ParallelEnv(small_config)
    ref_obs, _ = ref.reset(seed=5)
    assert np.array_equal(obs[1], np.concatenate([ref_obs[a] for a in ref.possible_agents]))
    rng = np.random.default_rng(0)
    for k in range(6):
        a = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        obs, rewards, terms, trunc, infos = v.step(a)
        ref_obs, ref_r, *_ = ref.step({n: a[1, i : i + 1] for i, n in enumerate(ref.possible_agents)})
        assert rewards.shape == (3,) and np.all(np.isfinite(rewards)) and not terms.any()
        assert rewards[1] == ref_r["wt0"]
    assert trunc.all() and infos["_final_obs"].all()
    assert np.array_equal(infos["final_obs"][1], np.concatenate([ref_obs[a] for a in ref.possible_agents]))
    # The new episodes started on the next seeds' boxes.
    assert list(infos["box"]) == [ref._env.box_for_seed(s) for s in (7, 8, 9)]
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        v.step(np.zeros(3))
    with pytest.raises(ValueError, match="environment 2: .*agent 0 .*NaN"):
        v.step(np.array([[0, 0, 0], [0, 0, 0], [np.nan, 0, 0]]))


def test_vector_env_steps_on_persistent_worker_threads(small_config):
    import os
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("counts /proc/self/task")

    def names():
        return sorted(open(f"/proc/self/task/{t}/comm").read().strip() for t in os.listdir("/proc/self/task"))

    import time

    v = wakesteer.VectorEnv(3, small_config, threads=2)
    for _ in range(100):  # the worker names itself when it starts
        if "wakesteer-vec-1" in names():
            break
        time.sleep(0.01)
    assert v.threads == 2 and names().count("wakesteer-vec-1") == 1
    before = names()
    for _ in range(8):  # across an autoreset too
        v.step(np.zeros((3, 3)))
    assert names() == before, "no thread per step"
    del v
    import gc

    gc.collect()
    assert "wakesteer-vec-1" not in names(), "the worker ends with its VectorEnv"
