"""wakesteer for Python: the wake-steering farm environment at Rust speed.

- ``wakesteer.ParallelEnv``: a PettingZoo ``ParallelEnv``, one agent per turbine.
- ``wakesteer.gym.FarmEnv``: a Gymnasium single-agent wrapper (the joint action).
- ``wakesteer.VectorEnv``: several environments stepped in Rust threads.
- ``wakesteer.Policy``: a policy blob evaluated by the turbine's own runtime code.
- ``wakesteer.export``: write a blob from NumPy weights (e.g. a PyTorch state_dict).

The environment is the trainer's (``trainer/src/env.rs``): the same config files, reward,
episodes and bits (``trainer rollout`` writes the reference the tests compare against).
"""

from ._native import OBS_DIM, Controller, Policy
from .env import ParallelEnv, VectorEnv
from .export import export

__all__ = ["OBS_DIM", "Controller", "Policy", "ParallelEnv", "VectorEnv", "export"]
