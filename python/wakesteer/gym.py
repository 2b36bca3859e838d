"""Gymnasium single-agent wrapper: the joint action of all turbines, the shared reward."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .env import ParallelEnv


class FarmEnv(gym.Env):
    """The farm as one agent: action Box(-1, 1, (n_turbines,)), observation the turbines'
    observations side by side (n_turbines x 6, flattened). Same config and keyword overrides
    as ``wakesteer.ParallelEnv``."""

    metadata = {"render_modes": []}

    def __init__(self, config: str | None = None, **overrides):
        self._pz = ParallelEnv(config, **overrides)
        n = len(self._pz.possible_agents)
        d = self._pz.observation_space(self._pz.possible_agents[0]).shape[0]
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(n * d,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)

    def _flat(self, obs):
        return np.concatenate([obs[a] for a in self._pz.possible_agents]).astype(np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(2**31))
        obs, infos = self._pz.reset(seed=seed, options=options)
        return self._flat(obs), infos[self._pz.possible_agents[0]]

    def step(self, action):
        a = np.asarray(action, dtype=np.float32).reshape(-1)
        acts = {name: a[i : i + 1] for i, name in enumerate(self._pz.possible_agents)}
        obs, rewards, _, truncs, infos = self._pz.step(acts)
        first = self._pz.possible_agents[0]
        info = dict(infos[first])
        info["power_kw"] = [infos[n]["power_kw"] for n in self._pz.possible_agents]
        info["yaw_deg"] = [infos[n]["yaw_deg"] for n in self._pz.possible_agents]
        return self._flat(obs), rewards[first], False, truncs[first], info
