"""Gymnasium single-agent wrapper: the joint action of all turbines, the shared reward.
Registered as ``wakesteer/Farm-v0`` (``gym.make("wakesteer/Farm-v0", config=...)`` after
``import wakesteer``)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .env import ParallelEnv


class FarmEnv(gym.Env):
    """The farm as one agent: action Box(-1, 1, (n_turbines,)), observation the turbines'
    observations side by side (n_turbines x 6, flattened). Same config and keyword overrides
    as ``wakesteer.ParallelEnv``; an action of another shape, a non-finite value, a step
    before ``reset`` or after the truncation: ``ValueError``/``RuntimeError`` as there."""

    metadata = {"render_modes": []}

    def __init__(self, config: str | None = None, render_mode=None, **overrides):
        self._pz = ParallelEnv(config, **overrides)
        n = len(self._pz.possible_agents)
        d = self._pz.observation_space(self._pz.possible_agents[0]).shape[0]
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(n * d,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
        self.render_mode = render_mode

    @property
    def parallel_env(self) -> ParallelEnv:
        """The PettingZoo environment underneath."""
        return self._pz

    def _flat(self, obs):
        return np.concatenate([obs[a] for a in self._pz.possible_agents]).astype(np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(2**31))
        obs, infos = self._pz.reset(seed=seed, options=options)
        return self._flat(obs), infos[self._pz.possible_agents[0]]

    def step(self, action):
        n = len(self._pz.possible_agents)
        if action is None:
            raise ValueError(f"the action is None: expected an array of shape ({n},)")
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"the action {action!r} is not an array of numbers ({e})") from None
        if a.shape != (n,):
            raise ValueError(f"the action has shape {a.shape}: expected ({n},), one value per turbine")
        self._pz._env.check_step()
        obs, rewards, _, truncs, infos = self._pz.step_vector(a.tolist())
        first = self._pz.possible_agents[0]
        info = dict(infos[first])
        info["power_kw"] = [infos[k]["power_kw"] for k in self._pz.possible_agents]
        info["yaw_deg"] = [infos[k]["yaw_deg"] for k in self._pz.possible_agents]
        return self._flat(obs), rewards[first], False, truncs[first], info
