"""Environments that behave like Python objects: pickling and deepcopy (rebuilt from the
config and the episode so far, the same bits), writable observations, gym.make, the
per-user box cache, the estimate before many environments."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import wakesteer
import wakesteer.gym  # noqa: F401
import wakesteer.vector  # noqa: F401


def flat(obs, env):
    return np.concatenate([obs[a] for a in env.possible_agents])


def test_pickle_and_deepcopy_mid_episode_continue_bit_for_bit(small_config):
    env = wakesteer.ParallelEnv(small_config, delta_max=15.0)
    env.reset(seed=3)
    rng = np.random.default_rng(1)
    acts = [{a: rng.uniform(-1, 1, 1) for a in env.possible_agents} for _ in range(5)]
    for a in acts[:2]:
        env.step(a)
    twins = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    assert all("delta_max = 15.0" in t.config_toml for t in twins)
    for a in acts[2:]:
        ref = env.step(a)
        for t in twins:
            got = t.step(a)
            assert np.array_equal(flat(got[0], t), flat(ref[0], env)) and got[1] == ref[1]
    # A fresh, unreset environment pickles too (what vector wrappers ship to workers).
    fresh = pickle.loads(pickle.dumps(wakesteer.ParallelEnv(small_config)))
    assert fresh.agents == []
    fresh.reset(seed=3)


def test_gymnasium_wrapper_pickles_and_runs_in_async_vector_env(small_config):
    g = wakesteer.gym.FarmEnv(small_config)
    g.reset(seed=2)
    g2 = pickle.loads(pickle.dumps(g))
    a = np.full(3, 0.3, np.float32)
    assert np.array_equal(g.step(a)[0], g2.step(a)[0])
    v = gym.vector.AsyncVectorEnv([lambda: wakesteer.gym.FarmEnv(small_config)] * 2)
    try:
        obs, _ = v.reset(seed=5)
        assert obs.shape == (2, 18)
        obs, r, term, trunc, _ = v.step(np.zeros((2, 3), np.float32))
        assert np.all(np.isfinite(r))
    finally:
        v.close()


def test_observations_are_writable_float32(small_config):
    env = wakesteer.ParallelEnv(small_config)
    obs, _ = env.reset(seed=0)
    o = obs["wt0"]
    assert o.dtype == np.float32 and o.flags.writeable
    o[0] = 5.0  # no warning, no error, and the environment is not affected
    obs2, *_ = env.step({a: np.zeros(1) for a in env.possible_agents})
    assert obs2["wt0"].flags.writeable and np.all(np.abs(obs2["wt0"]) <= 1.0)


def test_gym_make_registration(small_config):
    env = gym.make("wakesteer/Farm-v0", config=small_config)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (18,)
    env.step(env.action_space.sample())
    v = gym.make_vec("wakesteer/Farm-v0", num_envs=2, vectorization_mode="vector_entry_point",
                     config=small_config)
    obs, _ = v.reset(seed=1)
    assert obs.shape == (2, 18)


def test_the_box_cache_is_per_user_by_default_and_configurable(tmp_path, monkeypatch):
    monkeypatch.delenv("WAKESTEER_BOX_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    # configs/paper.toml says box_cache = "boxes" (the trainer's, relative to where it runs).
    paper = str(wakesteer_repo() / "configs" / "paper.toml")
    assert wakesteer.ParallelEnv(paper).box_cache == str(tmp_path / "xdg" / "wakesteer" / "boxes")
    monkeypatch.setenv("WAKESTEER_BOX_CACHE", str(tmp_path / "env"))
    assert wakesteer.ParallelEnv(paper).box_cache == str(tmp_path / "env")
    assert wakesteer.ParallelEnv(paper, box_cache=str(tmp_path / "kw")).box_cache == str(tmp_path / "kw")


def wakesteer_repo():
    import pathlib

    return pathlib.Path(__file__).resolve().parent.parent.parent


def test_many_environments_are_estimated_and_refused_before_they_are_built(tmp_path):
    paper = str(wakesteer_repo() / "configs" / "paper.toml")
    e = wakesteer.vector.estimate(10000, paper, box_cache=str(tmp_path))
    assert e["boxes"] == e["boxes_to_generate"] == 60 and e["box_bytes"] == 4096 * 64 * 64 * 12
    assert e["memory_bytes"] > 12e9
    # A million environments: about 2 TB, more than any machine here has.
    with pytest.raises(ValueError, match=r"VectorEnv\(1000000\) needs about"):
        wakesteer.VectorEnv(1_000_000, paper, box_cache=str(tmp_path))
    assert not any(tmp_path.iterdir()), "nothing was generated"
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="n >= 1"):
            wakesteer.VectorEnv(bad, paper)


def test_a_policy_pickles_as_its_blob(small_config):
    rng = np.random.default_rng(0)
    layers = [(rng.normal(0, 0.3, (8, 6)), np.zeros(8), "relu"), (rng.normal(0, 0.3, (1, 8)), np.zeros(1), "tanh")]
    blob = wakesteer.export({t: layers for t in range(3)}, small_config)
    p = pickle.loads(pickle.dumps(wakesteer.Policy.from_bytes(blob)))
    assert p.to_bytes() == blob and p.turbines == [0, 1, 2]


def test_supersuits_vector_wrappers_take_the_environment(small_config):
    ss = pytest.importorskip("supersuit")
    for cpus in (0, 2):  # in this process, and pickled into two worker processes
        v = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(wakesteer.ParallelEnv(small_config)), 2,
                                  num_cpus=cpus, base_class="gymnasium")
        try:
            obs, _ = v.reset(seed=1)
            assert obs.shape == (6, 6)  # 2 farms x 3 turbines
            for k in range(6):
                obs, r, term, trunc, _ = v.step(np.zeros((6, 1), np.float32))
            assert trunc.all() and np.all(np.isfinite(r))
        finally:
            v.close()
