"""Stable-Baselines3 adapters (``pip install stable-baselines3``; not a dependency of the
package).

- ``TurbineVecEnv(config)``: the turbines of one farm as SB3's vectorised environments:
  environment i is turbine i (its own observation (6,), its own action (1,), the shared
  reward), all truncated together at the reset interval with each one's last observation
  in ``infos[i]["terminal_observation"]``. ``SAC("MlpPolicy", TurbineVecEnv(...))`` then
  trains per-turbine actors that share one network (decentralised execution: each turbine's
  controller runs the actor on its own observation, as in the blob), with every turbine's
  transition in the replay buffer.
- ``FarmVecEnv(n, config)``: ``wakesteer.VectorEnv`` (joint action of each farm) as SB3's
  VecEnv, for SB3's algorithms on the Gymnasium view.
- ``actor_layers(model)`` / ``export_sb3(model, config, path)``: an SB3 SAC (or TD3/DDPG)
  actor as a blob: every turbine gets that actor (or pass ``{turbine: model}``).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .env import ParallelEnv
from .export import export, torch_layers
from .vector import VectorEnv


class _Base(VecEnv):
    def close(self):
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name, None) for _ in self._indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        setattr(self, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise AttributeError(f"{type(self).__name__} has no per-environment method {method_name!r}")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._indices(indices)]

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices

    def step_async(self, actions):
        self._actions = actions


class TurbineVecEnv(_Base):
    """One farm's turbines as SB3 environments (see the module's docs); keyword arguments
    override config keys as in ``wakesteer.ParallelEnv``."""

    render_mode = None

    def __init__(self, config: str | None = None, **overrides):
        self.farm = ParallelEnv(config, **overrides)
        self.names = self.farm.possible_agents
        super().__init__(len(self.names), self.farm.observation_space(self.names[0]),
                         self.farm.action_space(self.names[0]))

    def _stack(self, obs):
        return np.stack([obs[a] for a in self.names]).astype(np.float32)

    def reset(self):
        seed = self._seeds[0]
        obs, infos = self.farm.reset(seed=seed)
        self._reset_seeds()
        self.reset_infos = [infos[a] for a in self.names]
        return self._stack(obs)

    def step_wait(self):
        a = np.asarray(self._actions, dtype=np.float64)
        if a.shape not in ((self.num_envs, 1), (self.num_envs,)):
            raise ValueError(f"actions of shape {a.shape}: expected ({self.num_envs}, 1), one per turbine")
        obs, rew, _, trunc, infos = self.farm.step({n: a[i].reshape(1) for i, n in enumerate(self.names)})
        o = self._stack(obs)
        done = bool(trunc[self.names[0]])
        out_infos = []
        for i, n in enumerate(self.names):
            info = dict(infos[n])
            if done:
                info["terminal_observation"] = o[i].copy()
                info["TimeLimit.truncated"] = True
            out_infos.append(info)
        if done:
            o = self._stack(self.farm.reset()[0])
        return o, np.full(self.num_envs, rew[self.names[0]], np.float32), np.full(self.num_envs, done), out_infos


class FarmVecEnv(_Base):
    """``wakesteer.VectorEnv(n, config, ...)`` as SB3's VecEnv (observation (N x 6,), action
    (N,) per farm)."""

    render_mode = None

    def __init__(self, n: int, config: str | None = None, seed: int = 0, **kwargs):
        self.vec = VectorEnv(n, config, seed, **kwargs)
        super().__init__(self.vec.num_envs, self.vec.single_observation_space, self.vec.single_action_space)

    def reset(self):
        s = self._seeds[0]
        obs, _ = self.vec.reset(seed=s)
        self._reset_seeds()
        return obs

    def step_wait(self):
        obs, rew, _, trunc, infos = self.vec.step(self._actions)
        out = []
        for i in range(self.num_envs):
            info = {k: v[i] for k, v in infos.items() if not k.startswith("_") and k != "final_obs"}
            if trunc[i]:
                info["terminal_observation"] = infos["final_obs"][i]
                info["TimeLimit.truncated"] = True
            out.append(info)
        return obs, rew.astype(np.float32), trunc.copy(), out


def actor_layers(model):
    """The deterministic actor of an SB3 SAC, TD3 or DDPG model on a Box(-1, 1) action
    space, as ``export`` layers: SAC's ``latent_pi`` then ``tanh(mu(.))``; TD3/DDPG's
    ``actor.mu`` (Linear/ReLU ... Tanh)."""
    actor = model.actor
    if not isinstance(model.action_space, spaces.Box) or not (
        np.all(model.action_space.low == -1.0) and np.all(model.action_space.high == 1.0)
    ):
        raise ValueError("the blob's actor outputs an action in [-1, 1]: train on Box(-1, 1) actions")
    if hasattr(actor, "latent_pi"):  # SAC: squashed Gaussian, deterministic tanh(mu)
        layers = torch_layers(actor.latent_pi) if len(list(actor.latent_pi.children())) else []
        return list(layers) + [(actor.mu.weight.detach().cpu().numpy(), actor.mu.bias.detach().cpu().numpy(), "tanh")]
    return torch_layers(actor.mu)


def export_sb3(model, config: str | None = None, path: str | None = None, turbines=None, **kwargs) -> bytes:
    """A blob from SB3: ``model`` one model (its actor for every turbine in ``turbines``,
    default all of the config's) or ``{turbine: model}``; other arguments as ``export``."""
    if isinstance(model, dict):
        layers = {t: actor_layers(m) for t, m in model.items()}
    else:
        if turbines is None:
            overrides = {k: v for k, v in kwargs.items() if k not in ("seed", "train_steps", "layout")}
            turbines = range(len(ParallelEnv(config, **overrides).possible_agents))
        one = actor_layers(model)
        layers = {t: one for t in turbines}
    return export(layers, config, path, **kwargs)
