"""A Gymnasium vector environment of ``n`` farms stepped in Rust worker threads."""

from __future__ import annotations

import os
import shutil

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector import VectorEnv as _GymVectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from .env import _config_path, _obs

# Resident memory per environment beyond the boxes (two farms, their sensor windows and
# the observation windows): 0.86 MB measured on configs/paper.toml (130 against 2
# environments on one box, 2026-12-15); twice that as the estimate's margin.
ENV_BYTES = 2 << 20


def _mem_available() -> int | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def _free_disk(path: str) -> int | None:
    p = os.path.abspath(path)
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            return None
        p = parent
    return shutil.disk_usage(p).free


def estimate(n: int, config: str | None = None, seed: int = 0, **overrides) -> dict:
    """What ``VectorEnv(n, config, seed, **overrides)`` needs before it is built: the boxes
    its first episodes open (``box_bytes`` each, memory-mapped and read whole), those not in
    the cache yet (generated and written there), and memory for the environments; with what
    this machine has available."""
    box_bytes, needed, missing, pool, cache = _native.box_plan(
        list(range(seed, seed + n)), _config_path(config), overrides or None
    )
    return {
        "box_bytes": box_bytes,
        "boxes": len(needed),
        "boxes_to_generate": len(missing),
        "pool": pool,
        "box_cache": cache,
        "memory_bytes": len(needed) * box_bytes + n * ENV_BYTES,
        "disk_bytes": len(missing) * box_bytes,
        "memory_available": _mem_available(),
        "disk_free": _free_disk(cache),
    }


class VectorEnv(_GymVectorEnv):
    """``n`` environments of one config (a Gymnasium vector environment of
    ``wakesteer.gym.FarmEnv``: observation (n, n_turbines x 6), action (n, n_turbines)),
    stepped together with the GIL released: the first slice on the calling thread, the rest
    on persistent worker threads (one per further core, or ``threads``).

    Autoreset in the same step (``AutoresetMode.SAME_STEP``): a truncated environment starts
    its next episode at once (the next seed's box); the returned observation is the new
    episode's, and ``infos["final_obs"][i]`` (mask ``infos["_final_obs"]``) the truncated
    episode's last, which off-policy bootstrapping needs. Reset seeds count up: ``reset(seed=s)``
    puts environment i on the box of seed ``s + i``, later episodes take ``s + n``, ...

    Before building, the boxes and memory are estimated (``wakesteer.vector.estimate``) and
    a ``ValueError`` says so if they exceed this machine's available memory or disk
    (``check_resources=False`` skips the check)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int, config: str | None = None, seed: int = 0, threads: int | None = None,
                 check_resources: bool = True, **overrides):
        n = num_envs
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"VectorEnv needs n >= 1 environments, not {n!r}")
        n = int(n)
        if check_resources:
            e = estimate(n, config, seed, **overrides)
            gib = 1 << 30
            if e["memory_available"] is not None and e["memory_bytes"] > e["memory_available"]:
                raise ValueError(
                    f"VectorEnv({n}) needs about {e['memory_bytes'] / gib:.1f} GiB ({e['boxes']} boxes of "
                    f"{e['box_bytes'] / gib:.2f} GiB and {n} environments) but "
                    f"{e['memory_available'] / gib:.1f} GiB is available; use fewer environments or "
                    "check_resources=False"
                )
            if e["disk_free"] is not None and e["disk_bytes"] > e["disk_free"]:
                raise ValueError(
                    f"VectorEnv({n}) would generate {e['boxes_to_generate']} boxes "
                    f"({e['disk_bytes'] / gib:.1f} GiB) in {e['box_cache']} but "
                    f"{e['disk_free'] / gib:.1f} GiB is free there"
                )
        self._config = _config_path(config)
        self._overrides = dict(overrides)
        self._seed = int(seed)
        self._threads = threads
        self._v = _native.VectorEnv(n, self._config, self._overrides or None, self._seed, threads)
        self.num_envs = self._v.num_envs
        self.n_agents = self._v.n_agents
        d = _native.OBS_DIM
        self._shape = (self.num_envs, self.n_agents * d)
        self.single_observation_space = spaces.Box(-1.0, 1.0, shape=(self.n_agents * d,), dtype=np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(self.n_agents,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self.closed = False

    @property
    def threads(self) -> int:
        """Threads stepping the environments (the calling one and the workers)."""
        return self._v.threads

    @property
    def config_toml(self) -> str:
        return self._v.config_toml

    def observations(self) -> np.ndarray:
        """The current observations, (num_envs, n_agents, obs_dim)."""
        return _obs(self._v.observations(), (self.num_envs, self.n_agents, _native.OBS_DIM))

    def reset(self, *, seed=None, options=None):
        if options:
            raise ValueError(f"VectorEnv.reset takes no options, got {sorted(options)}")
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise ValueError(f"VectorEnv.reset(seed={seed!r}): expected one integer (environment i gets seed + i)")
        buf = self._v.reset(None if seed is None else int(seed))
        return _obs(buf, self._shape), {"box": np.asarray(self._v.boxes)}

    def step(self, actions):
        try:
            a = np.asarray(actions, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"actions are not an array of numbers ({e})") from None
        if a.shape != (self.num_envs, self.n_agents):
            raise ValueError(
                f"actions of shape {a.shape}: expected ({self.num_envs}, {self.n_agents}), one row per environment"
            )
        buf, rewards, truncated, final, info = self._v.step(a.reshape(-1).tolist())
        obs = _obs(buf, self._shape)
        truncated = np.asarray(truncated, dtype=bool)
        infos = {k: np.asarray(v) for k, v in info.items()}
        if truncated.any():
            final = _obs(final, self._shape)
            fo = np.empty(self.num_envs, dtype=object)
            for i in np.flatnonzero(truncated):
                fo[i] = final[i].copy()
            infos["final_obs"] = fo
            infos["_final_obs"] = truncated.copy()
        return obs, np.asarray(rewards, dtype=np.float64), np.zeros(self.num_envs, dtype=bool), truncated, infos

    def close_extras(self, **kwargs):
        self._v = None

    def __getstate__(self):
        return {"n": self.num_envs, "config": self._config, "seed": self._seed,
                "threads": self._threads, "overrides": self._overrides}

    def __setstate__(self, s):
        self.__init__(s["n"], s["config"], s["seed"], s["threads"], False, **s["overrides"])
