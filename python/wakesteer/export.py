"""Write a policy blob from weights trained in Python: NumPy arrays, PyTorch modules or
state dicts, Keras/JAX-style (in, out) stores."""

from __future__ import annotations

import numpy as np

from . import _native

ACTIVATIONS = ("relu", "tanh", "identity", "linear")


def export(actors, config: str | None = None, path: str | None = None, seed: int = 0,
           train_steps: int = 0, layout: str = "out_in", **overrides) -> bytes:
    """Write a blob: ``actors`` is ``{turbine: [(weight, bias, activation), ...]}``, each
    ``weight`` a 2-D array, ``bias`` 1-D, ``activation`` one of "relu", "tanh", "identity"
    (the last layer of a wakesteer actor is "tanh": the action in [-1, 1]).

    ``layout`` says how the weights are stored: ``"out_in"`` (default), shape (outputs,
    inputs) as ``torch.nn.Linear`` stores it; ``"in_out"``, shape (inputs, outputs) as Keras
    (``Dense.kernel``) and JAX/flax (``Dense`` ``kernel``) store it, transposed here. Every
    layer's shape is checked against the layer before (the first takes the 6 observation
    inputs) and its bias: a ``ValueError`` names the turbine and layer otherwise, so a
    transposed store cannot pass as a valid-looking, wrong policy.

    The header (controller settings, observation scaling) comes from ``config`` as the
    trainer writes it. Returns the blob; writes it to ``path`` if given. ``trainer inspect``
    and the firmware accept the result."""
    if layout not in ("out_in", "in_out"):
        raise ValueError(f"layout={layout!r}: expected 'out_in' (PyTorch) or 'in_out' (Keras, JAX/flax)")
    items = []
    for turbine, layers in sorted(actors.items()):
        ls = []
        for k, layer in enumerate(layers):
            if len(layer) != 3:
                raise ValueError(f"turbine {turbine}, layer {k}: expected (weight, bias, activation)")
            w, b, act = layer
            w = np.asarray(w, dtype=np.float32)
            b = np.asarray(b, dtype=np.float32)
            if w.ndim != 2:
                raise ValueError(
                    f"turbine {turbine}, layer {k}: weights of shape {w.shape}; expected a 2-D array "
                    f"({'outputs, inputs' if layout == 'out_in' else 'inputs, outputs'})"
                )
            if b.ndim != 1:
                raise ValueError(f"turbine {turbine}, layer {k}: bias of shape {b.shape}; expected 1-D (outputs,)")
            if layout == "in_out":
                w = w.T
            w = np.ascontiguousarray(w)
            ls.append((w.reshape(-1).tolist(), (int(w.shape[0]), int(w.shape[1])), b.tolist(), str(act)))
        items.append((int(turbine), ls))
    blob = _native.export_blob(items, _path(config), overrides or None, seed, train_steps)
    if path is not None:
        with open(path, "wb") as f:
            f.write(blob)
    return blob


def _path(config):
    import os

    return None if config is None else os.path.abspath(os.fspath(config))


def _numpy(t):
    if hasattr(t, "detach"):
        t = t.detach().cpu()
    return np.asarray(t, dtype=np.float32)


_ACT_MODULES = {"ReLU": "relu", "Tanh": "tanh", "Identity": "identity"}


def torch_layers(actor, names=None, activations=None):
    """The layers of a PyTorch actor for ``export``, in its own (out, in) layout, so no one
    orders weights by hand. ``actor`` is an ``nn.Module`` or a state dict:

    - an ``nn.Sequential`` of ``nn.Linear`` and ``nn.ReLU``/``nn.Tanh``/``nn.Identity``
      (a Linear not followed by one of these is "identity"), with ``names`` left out;
    - any module or state dict with ``names``: the Linear layers' prefixes in order
      (``["fc1", "fc2", "fc_mean"]`` for CleanRL's SAC actor, whose deterministic action is
      ``tanh(fc_mean(...))``), and ``activations`` (default "relu" for all but the last,
      "tanh" for the last). Without ``names``, a state dict's ``*.weight`` keys in order.
    """
    if names is None and hasattr(actor, "children") and not isinstance(actor, dict):
        mods = list(actor.children())
        if mods and all(type(m).__name__ in ("Linear", *_ACT_MODULES) for m in mods):
            layers = []
            for m in mods:
                kind = type(m).__name__
                if kind == "Linear":
                    if m.bias is None:
                        raise ValueError("a Linear layer without bias: the blob needs one per layer")
                    layers.append([_numpy(m.weight), _numpy(m.bias), "identity"])
                elif layers and layers[-1][2] == "identity":
                    layers[-1][2] = _ACT_MODULES[kind]
                else:
                    raise ValueError(f"{kind} does not follow a Linear layer")
            if activations is not None:
                layers = [[w, b, a] for (w, b, _), a in zip(layers, _check_acts(activations, len(layers)))]
            return [tuple(x) for x in layers]
    state = actor.state_dict() if hasattr(actor, "state_dict") else actor
    if names is None:
        names = [k[: -len(".weight")] for k in state if k.endswith(".weight")]
        if not names:
            raise ValueError("no '<name>.weight' entries: pass names=[...] (the Linear layers in order)")
    acts = _check_acts(activations, len(names)) if activations is not None else \
        ["relu"] * (len(names) - 1) + ["tanh"]
    out = []
    for n, a in zip(names, acts):
        for key in (f"{n}.weight", f"{n}.bias"):
            if key not in state:
                raise ValueError(f"{key!r} is not in the state dict (keys: {list(state)})")
        out.append((_numpy(state[f"{n}.weight"]), _numpy(state[f"{n}.bias"]), a))
    return out


def _check_acts(activations, n):
    acts = list(activations)
    if len(acts) != n:
        raise ValueError(f"{len(acts)} activations for {n} layers")
    for a in acts:
        if a not in ACTIVATIONS:
            raise ValueError(f"activation {a!r}: expected one of {ACTIVATIONS}")
    return acts


def export_torch(actors, config: str | None = None, path: str | None = None, names=None,
                 activations=None, **kwargs) -> bytes:
    """``export`` from PyTorch: ``actors`` is ``{turbine: module or state dict}`` (or a
    list, turbine i at index i); ``names``/``activations`` as in ``torch_layers``; other
    keyword arguments as ``export``."""
    if not isinstance(actors, dict):
        actors = dict(enumerate(actors))
    layers = {t: torch_layers(m, names, activations) for t, m in actors.items()}
    return export(layers, config, path, **kwargs)
