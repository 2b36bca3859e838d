"""Stable-Baselines3: the per-turbine wrapper and the vector env as SB3 VecEnvs, SAC
exported from SB3 and run by the runtime with SB3's actions."""

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")

import wakesteer  # noqa: E402
from wakesteer.sb3 import FarmVecEnv, TurbineVecEnv, actor_layers, export_sb3  # noqa: E402


def test_turbine_vec_env_gives_each_turbine_its_transition_and_the_terminal_observation(small_config):
    env = TurbineVecEnv(small_config)
    env.seed(3)
    obs = env.reset()
    assert obs.shape == (3, 6) and env.reset_infos[0]["box"] == wakesteer.ParallelEnv(small_config)._env.box_for_seed(3)
    ref = wakesteer.ParallelEnv(small_config)
    ref_obs, _ = ref.reset(seed=3)
    assert np.array_equal(obs[2], ref_obs["wt2"])
    for k in range(6):
        env.step_async(np.full((3, 1), 0.4, np.float32))
        obs, rew, done, infos = env.step_wait()
        ref_obs, ref_r, *_ = ref.step({a: np.array([0.4]) for a in ref.possible_agents})
        assert np.all(rew == np.float32(ref_r["wt0"]))
    assert done.all() and np.array_equal(infos[1]["terminal_observation"], ref_obs["wt1"])
    with pytest.raises(ValueError, match="NaN"):
        env.step_async(np.array([[0.0], [np.nan], [0.0]]))
        env.step_wait()


def test_sb3_sac_on_both_wrappers_exports_a_blob_whose_actions_are_sb3s(small_config):
    model = sb3.SAC("MlpPolicy", TurbineVecEnv(small_config), learning_starts=12, batch_size=16, seed=0,
                    policy_kwargs={"net_arch": [16, 16]})
    model.learn(60)
    blob = export_sb3(model, small_config)
    c = wakesteer.Policy.from_bytes(blob).controller(2)
    layers = actor_layers(model)
    assert [w.shape for w, _, _ in layers] == [(16, 6), (16, 16), (1, 16)]
    farm = wakesteer.ParallelEnv(small_config)
    obs, _ = farm.reset(seed=1)
    ctrls = [wakesteer.Policy.from_bytes(blob).controller(i) for i in range(3)]
    checked = 0
    for _ in range(6):
        prev = obs
        obs, _, _, _, infos = farm.step_policy(ctrls)
        if infos["wt2"]["status"] == "ok":
            mine = float(model.predict(prev["wt2"], deterministic=True)[0][0])
            assert abs(mine - infos["wt2"]["action"]) < 1e-5
            checked += 1
    assert checked > 0 and c is not None
    # The joint-action vector env is an SB3 VecEnv too (terminal observations included).
    vec = FarmVecEnv(2, small_config, seed=0)
    m2 = sb3.SAC("MlpPolicy", vec, learning_starts=6, batch_size=8, policy_kwargs={"net_arch": [8]})
    m2.learn(16)
    vec.step_async(np.zeros((2, 3), np.float32))
    assert vec.step_wait()[0].shape == (2, 18)


def test_sb3_subproc_vec_env_builds_farm_envs_in_worker_processes(small_config):
    from stable_baselines3.common.vec_env import SubprocVecEnv

    import wakesteer.gym

    v = SubprocVecEnv([lambda: wakesteer.gym.FarmEnv(small_config)] * 2)
    try:
        v.seed(4)
        obs = v.reset()
        assert obs.shape == (2, 18)
        for _ in range(6):
            obs, rew, done, infos = v.step(np.zeros((2, 3), np.float32))
        assert done.all() and infos[0]["terminal_observation"].shape == (18,)
    finally:
        v.close()
