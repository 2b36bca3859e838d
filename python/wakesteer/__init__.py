"""wakesteer for Python: the wake-steering farm environment at Rust speed.

- ``wakesteer.ParallelEnv``: a PettingZoo ``ParallelEnv``, one agent per turbine.
- ``wakesteer.gym.FarmEnv``: a Gymnasium single-agent wrapper (the joint action), registered
  as ``gym.make("wakesteer/Farm-v0", config=...)``.
- ``wakesteer.VectorEnv``: a Gymnasium vector environment stepped in Rust worker threads.
- ``wakesteer.Policy``: a policy blob evaluated by the turbine's own runtime code.
- ``wakesteer.export``: write a blob from NumPy weights; ``wakesteer.export_torch`` from
  PyTorch modules or state dicts.
- ``wakesteer.rosco``: a blob as the wind-farm controller of ROSCO turbines over ROSCO's
  ZeroMQ interface (``python -m wakesteer.rosco``); ``wakesteer.rosco_sim`` runs ROSCO
  turbines in ROSCO's simple simulation as its clients (``docs/rosco.md``).

The environment is the ``wakesteer-env`` crate's (``env/src/env.rs``), the one the trainer
steps: the same config files, reward, episodes, bits and action rules
(``env/src/actions.rs``; ``trainer rollout`` writes the reference the tests compare
against).
"""

from gymnasium.envs.registration import register as _register
from gymnasium.envs.registration import registry as _registry

from ._native import OBS_DIM, Controller, Policy
from .env import ParallelEnv
from .export import export, export_torch, torch_layers
from .vector import VectorEnv

if "wakesteer/Farm-v0" not in _registry:
    _register(id="wakesteer/Farm-v0", entry_point="wakesteer.gym:FarmEnv",
              vector_entry_point="wakesteer.vector:VectorEnv")

__all__ = ["OBS_DIM", "Controller", "Policy", "ParallelEnv", "VectorEnv", "export", "export_torch",
           "torch_layers"]
