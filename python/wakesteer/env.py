"""PettingZoo ``ParallelEnv`` and a vectorised environment over the Rust farm environment."""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv as _PzParallelEnv

from . import _native


def _obs(buf: bytes, shape: tuple) -> np.ndarray:
    # A read-only view of the bytes Rust wrote (no copy).
    return np.frombuffer(buf, dtype="<f4").reshape(shape)


class ParallelEnv(_PzParallelEnv):
    """One agent per turbine (``wt0``, ``wt1``, ...), the shared reward, the greedy baseline
    farm in lock-step, truncation at the config's reset interval.

    ``config`` is a trainer TOML file (``configs/paper.toml``); keyword arguments override
    its keys (``delta_max=20``, ``n_env`` is ignored here, ``"env.ti": 0.08``). Actions are
    in [-1, 1] (the yaw-offset setpoint over the yaw range); observations are the six scaled
    sliding means the turbine's runtime computes. ``reset(seed=s)`` starts on the pool box
    that ``trainer rollout --seed s`` uses; ``options={"box": k}`` picks box k.
    """

    metadata = {"name": "wakesteer_farm_v0", "render_modes": []}

    def __init__(self, config: str | None = None, **overrides):
        self._env = _native.Env(config, overrides or None)
        n = self._env.n_agents
        self.possible_agents = [f"wt{i}" for i in range(n)]
        self.agents = []
        self._rng = np.random.default_rng()
        self.render_mode = None

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return spaces.Box(-1.0, 1.0, shape=(self._env.obs_dim,), dtype=np.float32)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    @property
    def config_toml(self) -> str:
        """The resolved config."""
        return self._env.config_toml

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            k = self._env.box_for_seed(int(seed))
        else:
            k = int(self._rng.integers(self._env.pool_len))
        if options and "box" in options:
            k = int(options["box"])
        obs = _obs(self._env.reset(k), (self._env.n_agents, self._env.obs_dim))
        self.agents = list(self.possible_agents)
        return (
            {a: obs[i] for i, a in enumerate(self.agents)},
            {a: {"box": k} for a in self.agents},
        )

    def step(self, actions):
        acts = [float(np.asarray(actions[a], dtype=np.float32).reshape(-1)[0]) for a in self.possible_agents]
        buf, reward, truncated, info = self._env.step(acts)
        obs = _obs(buf, (self._env.n_agents, self._env.obs_dim))
        names = self.possible_agents
        observations = {a: obs[i] for i, a in enumerate(names)}
        rewards = {a: float(reward) for a in names}
        terminations = {a: False for a in names}
        truncations = {a: bool(truncated) for a in names}
        infos = {}
        for i, a in enumerate(names):
            infos[a] = {
                "power_kw": info["power_kw"][i],
                "yaw_deg": info["yaw_deg"][i],
                "del_agent_knm": info["del_agent_knm"][i],
                "del_baseline_knm": info["del_baseline_knm"][i],
                "farm_power_kw": info["farm_power_kw"],
                "baseline_power_kw": info["baseline_power_kw"],
                "r_power": info["r_power"],
                "r_penalty": info["r_penalty"],
                "delta_pct": info["delta_pct"],
            }
        if truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def close(self):
        pass


class VectorEnv:
    """``n`` environments of one config, stepped together in Rust threads with the GIL
    released. ``step(actions)`` takes an array (n, n_agents) and returns observations
    (n, n_agents, obs_dim), rewards (n,) and truncations (n,); a truncated environment
    starts its next episode at once (the returned observation is the new episode's)."""

    def __init__(self, n: int, config: str | None = None, seed: int = 0, **overrides):
        self._v = _native.VectorEnv(n, config, overrides or None, seed)
        self.num_envs = self._v.num_envs
        self.n_agents = self._v.n_agents
        self._shape = (self.num_envs, self.n_agents, _native.OBS_DIM)

    def observations(self) -> np.ndarray:
        return _obs(self._v.observations(), self._shape)

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float32).reshape(self.num_envs * self.n_agents)
        buf, rewards, truncated = self._v.step(a.tolist())
        return _obs(buf, self._shape), np.asarray(rewards), np.asarray(truncated)
