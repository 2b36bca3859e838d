"""PettingZoo ``ParallelEnv`` over the Rust farm environment."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv as _PzParallelEnv

from . import _native


def _obs(buf: bytearray, shape: tuple) -> np.ndarray:
    # A writable view of the bytearray Rust filled (no further copy).
    return np.frombuffer(buf, dtype="<f4").reshape(shape)


def _config_path(config):
    return None if config is None else os.path.abspath(os.fspath(config))


def agent_action(name, value) -> float:
    """One agent's action as a float: ``value`` of shape (1,) or () (a number); anything
    else is a ``ValueError`` naming the agent. Finiteness and clamping are the Rust side's
    (``env/src/actions.rs``)."""
    if value is None:
        raise ValueError(f"the action of {name} is None: expected a number or an array of shape (1,)")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"the action of {name} is {value!r}: not a number ({e})") from None
    if a.shape not in ((), (1,)):
        raise ValueError(f"the action of {name} has shape {a.shape}: expected (1,) (one yaw action per turbine)")
    return float(a.reshape(-1)[0])


class ParallelEnv(_PzParallelEnv):
    """One agent per turbine (``wt0``, ``wt1``, ...), the shared reward, the greedy baseline
    farm in lock-step, truncation at the config's reset interval.

    ``config`` is a trainer TOML file (``configs/paper.toml``); keyword arguments override
    its keys (``delta_max=20``, ``"env.ti": 0.08``, ``wake={"deficit": "..."}`` or
    ``"env.wake.deficit": "..."``; ``n_env`` is ignored here). Actions are in [-1, 1] (the
    yaw-offset setpoint over the yaw range; finite values outside are clamped), one per
    agent, of shape (1,); anything else is a ``ValueError`` (``docs/python.md`` has the
    table). Observations are the six scaled sliding means the turbine's runtime computes,
    writable float32 arrays. ``reset(seed=s)`` starts on the pool box that ``trainer rollout
    --seed s`` uses; ``options={"box": k}`` picks box k of the pool. Stepping before a reset
    or after the truncation is a ``RuntimeError``.

    Boxes are cached in ``env.box_cache``: the per-user folder (``~/.cache/wakesteer/boxes``
    or ``$WAKESTEER_BOX_CACHE``) unless the config gives an absolute path or ``box_cache=``
    is passed. Picklable (``deepcopy``, subprocess vector envs): rebuilt from the config and
    the episode so far (its box and actions, replayed: the same bits).
    """

    metadata = {"name": "wakesteer_farm_v0", "render_modes": []}

    def __init__(self, config: str | None = None, **overrides):
        self._config = _config_path(config)
        self._overrides = dict(overrides)
        self._build()
        self._rng = np.random.default_rng()
        self.agents = []
        self._box = None
        self._history = []

    def _build(self):
        self._env = _native.Env(self._config, self._overrides or None)
        n = self._env.n_agents
        self.possible_agents = [f"wt{i}" for i in range(n)]
        self.render_mode = None
        obs = spaces.Box(-1.0, 1.0, shape=(self._env.obs_dim,), dtype=np.float32)
        act = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_spaces = {a: obs for a in self.possible_agents}
        self.action_spaces = {a: act for a in self.possible_agents}

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    @property
    def config_toml(self) -> str:
        """The resolved config."""
        return self._env.config_toml

    @property
    def box_cache(self) -> str:
        """Where the turbulence boxes are cached."""
        return self._env.box_cache

    @property
    def pool_len(self) -> int:
        """Boxes in the config's pool."""
        return self._env.pool_len

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            k = self._env.box_for_seed(int(seed))
        else:
            k = int(self._rng.integers(self._env.pool_len))
        if options and "box" in options:  # other keys are ignored (PettingZoo's API test passes some)
            b = options["box"]
            if isinstance(b, bool) or not isinstance(b, (int, np.integer)) or b < 0:
                raise ValueError(
                    f"options['box'] = {b!r}: expected an integer box index 0..{self._env.pool_len - 1}"
                )
            k = int(b)
        obs = _obs(self._env.reset(k), (self._env.n_agents, self._env.obs_dim))
        self._box = k
        self._history = []
        self.agents = list(self.possible_agents)
        return (
            {a: obs[i] for i, a in enumerate(self.agents)},
            {a: {"box": k} for a in self.agents},
        )

    def actions_vector(self, actions) -> list:
        """The dict of actions as one float per agent, in agent order; a ``ValueError``
        for a missing or unknown agent or a bad action."""
        if not isinstance(actions, Mapping):
            raise ValueError(
                f"actions must be a dict {{agent: action}} for {self.possible_agents}, not {type(actions).__name__}"
            )
        names = self.possible_agents
        missing = [a for a in names if a not in actions]
        if missing:
            raise ValueError(f"no action for agent(s) {missing}: give one for each of {names}")
        unknown = [a for a in actions if a not in self.observation_spaces]
        if unknown:
            raise ValueError(f"unknown agent(s) {unknown}: the agents are {names}")
        return [agent_action(a, actions[a]) for a in names]

    def step(self, actions):
        self._env.check_step()
        return self.step_vector(self.actions_vector(actions))

    def step_policy(self, controllers):
        """One control interval with the turbines' runtime controllers in the loop
        (``[policy.controller(i) for i in range(n)]``, kept across steps: their sliding
        windows are the observation), as ``trainer eval`` drives them. Returns PettingZoo's
        five dicts; each info also has the controller's ``status`` and raw ``action``."""
        buf, reward, truncated, info, cmds = self._env.step_controllers(list(controllers))
        self._history = None  # not replayable from actions: pickling refuses this episode
        out = self._outputs(buf, reward, truncated, info)
        for (status, action), a in zip(cmds, self.possible_agents):
            out[4][a]["status"] = status
            out[4][a]["action"] = action
        return out

    def step_vector(self, acts):
        """Step with one float per agent (agent order): the joint-action path of
        ``wakesteer.gym.FarmEnv``. Returns PettingZoo's five dicts."""
        buf, reward, truncated, info = self._env.step(acts)
        if self._history is not None:
            self._history.append(list(acts))
        return self._outputs(buf, reward, truncated, info)

    def _outputs(self, buf, reward, truncated, info):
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
                "box": self._box,
            }
        if truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def close(self):
        pass

    # Pickling: the config and the episode so far; unpickling replays it (same bits).
    def __getstate__(self):
        if self._history is None:
            raise TypeError("an episode stepped by runtime controllers (step_policy) cannot be pickled; reset first")
        return {
            "config": self._config,
            "overrides": self._overrides,
            "rng": self._rng.bit_generator.state,
            "box": self._box,
            "history": [list(a) for a in self._history],
            "agents": list(self.agents),
        }

    def __setstate__(self, state):
        self._config = state["config"]
        self._overrides = state["overrides"]
        self._build()
        self._rng = np.random.default_rng()
        self._rng.bit_generator.state = state["rng"]
        self._box = state["box"]
        self._history = []
        self.agents = []
        if self._box is not None:
            self._env.reset(self._box)
            for a in state["history"]:
                self._env.step(a)
            self._history = state["history"]
            self.agents = state["agents"]

    def __deepcopy__(self, memo):
        import pickle

        return pickle.loads(pickle.dumps(self))
