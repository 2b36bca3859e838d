"""Blobs from Python weights: accepted by the runtime and by `trainer inspect`, and the
Python controller is the runtime's code."""

import numpy as np
import pytest

import wakesteer
from conftest import run


def small_actor(rng, hidden=16):
    w1 = rng.normal(0, 0.3, (hidden, 6)).astype(np.float32)
    w2 = rng.normal(0, 0.3, (hidden, hidden)).astype(np.float32)
    w3 = rng.normal(0, 0.3, (1, hidden)).astype(np.float32)
    return [
        (w1, np.zeros(hidden, np.float32), "relu"),
        (w2, np.zeros(hidden, np.float32), "relu"),
        (w3, np.zeros(1, np.float32), "tanh"),
    ]


def test_exported_blob_runs_in_the_runtime_and_passes_inspect(small_config, trainer, tmp_path):
    rng = np.random.default_rng(1)
    path = tmp_path / "py.bin"
    blob = wakesteer.export({t: small_actor(rng) for t in range(3)}, small_config, path=str(path))
    p = wakesteer.Policy.from_bytes(blob)
    assert p.turbines == [0, 1, 2]
    c = p.controller(1)
    cmds = [c.step(8.0 + 0.1 * k, 270.0, 0.0) for k in range(40)]
    assert cmds[0][1] == "warmingup"
    assert all(-30.0 <= y <= 30.0 for y, _, _ in cmds)
    assert cmds[-1][1] == "ok"
    out = run([trainer, "inspect", str(path)])
    assert "CRC ok" in out.stdout and "actor turbine 2" in out.stdout


def test_bad_weights_and_bad_blobs_are_value_errors(small_config):
    rng = np.random.default_rng(2)
    layers = small_actor(rng)
    layers[1] = (layers[1][0][:, :5], layers[1][1], "relu")
    with pytest.raises(ValueError, match="layer 1"):
        wakesteer.export({0: layers}, small_config)
    with pytest.raises(ValueError):
        wakesteer.Policy.from_bytes(b"WSPB" + b"\0" * 10)
