"""Write a policy blob from NumPy weights, for policies trained in Python."""

from __future__ import annotations

import numpy as np

from . import _native


def export(actors, config: str | None = None, path: str | None = None, seed: int = 0,
           train_steps: int = 0, **overrides) -> bytes:
    """``actors``: ``{turbine: [(weight, bias, activation), ...]}`` with each ``weight`` an
    array (outputs, inputs) as ``torch.nn.Linear`` stores it, ``bias`` (outputs,), and
    ``activation`` one of "relu", "tanh", "identity" (the last layer of a wakesteer actor is
    "tanh": the action in [-1, 1]). The header (controller settings, observation scaling)
    comes from ``config`` as the trainer writes it. Returns the blob; writes it to ``path``
    if given. ``trainer inspect`` and the firmware accept the result."""
    items = []
    for turbine, layers in sorted(actors.items()):
        ls = []
        for w, b, act in layers:
            w = np.ascontiguousarray(np.asarray(w, dtype=np.float32))
            b = np.asarray(b, dtype=np.float32).reshape(-1)
            ls.append((w.reshape(-1).tolist(), b.tolist(), str(act)))
        items.append((int(turbine), ls))
    blob = _native.export_blob(items, config, overrides or None, seed, train_steps)
    if path is not None:
        with open(path, "wb") as f:
            f.write(blob)
    return blob
