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
    with pytest.raises(ValueError, match=r"layer 1: weights of shape \(16, 5\)"):
        wakesteer.export({0: layers}, small_config)
    flat = small_actor(rng)
    flat[0] = (flat[0][0].reshape(-1), flat[0][1], "relu")
    with pytest.raises(ValueError, match="layer 0.*2-D"):
        wakesteer.export({0: flat}, small_config)
    nan = small_actor(rng)
    nan[2][0][0, 3] = np.nan
    with pytest.raises(ValueError, match="layer 2: parameter 3 is not finite"):
        wakesteer.export({0: nan}, small_config)
    with pytest.raises(ValueError, match="activation"):
        wakesteer.export({0: [(w, b, "gelu") for w, b, _ in small_actor(rng)]}, small_config)
    with pytest.raises(ValueError):
        wakesteer.Policy.from_bytes(b"WSPB" + b"\0" * 10)


def test_transposed_non_square_layers_are_refused_and_in_out_stores_are_explicit(small_config):
    """Weights stored (in, out), as Keras and JAX/flax store them: refused with a hint, and
    exported correctly with layout="in_out" (the same blob as the (out, in) store)."""
    rng = np.random.default_rng(4)
    # 6 -> 24 -> 16 -> 1: every layer non-square, so the transpose has the same element
    # count but not the same shape.
    torch_style = [
        (rng.normal(0, 0.3, (24, 6)).astype(np.float32), rng.normal(0, 0.1, 24).astype(np.float32), "relu"),
        (rng.normal(0, 0.3, (16, 24)).astype(np.float32), rng.normal(0, 0.1, 16).astype(np.float32), "relu"),
        (rng.normal(0, 0.3, (1, 16)).astype(np.float32), np.zeros(1, np.float32), "tanh"),
    ]
    keras_style = [(w.T.copy(), b, a) for w, b, a in torch_style]
    with pytest.raises(ValueError, match=r"layer 0: weights of shape \(6, 24\).*layout=\"in_out\""):
        wakesteer.export({0: keras_style}, small_config)
    # A square hidden layer would pass either way; the first non-square one is caught.
    with pytest.raises(ValueError, match="layout"):
        wakesteer.export({0: torch_style}, small_config, layout="in_out")
    a = wakesteer.export({0: torch_style}, small_config)
    b = wakesteer.export({0: keras_style}, small_config, layout="in_out")
    assert a == b
    with pytest.raises(ValueError, match="layout="):
        wakesteer.export({0: torch_style}, small_config, layout="row_major")


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def test_loading_a_blob_1000_times_keeps_the_memory_flat(small_config):
    """Policy.from_bytes and failed loads free their copy (about 0.8 MB for a paper-size
    blob: 3 actors of 6 -> 256 -> 256 -> 1)."""
    rng = np.random.default_rng(5)
    blob = wakesteer.export({t: small_actor(rng, hidden=256) for t in range(3)}, small_config)
    assert len(blob) > 700_000
    bad = blob[:-1] + bytes([blob[-1] ^ 0xFF])  # a CRC error, found after the copy
    for _ in range(20):  # warm up the allocator
        wakesteer.Policy.from_bytes(blob).controller(0)
    before = rss_bytes()
    for k in range(1000):
        p = wakesteer.Policy.from_bytes(blob)
        c = p.controller(k % 3)
        c.step(9.0, 270.0, 0.0)
        del p, c
        with pytest.raises(ValueError):
            wakesteer.Policy.from_bytes(bad)
    grown = rss_bytes() - before
    # A leak of one copy per load would be about 1.6 GB here.
    assert grown < 30e6, f"resident memory grew {grown / 1e6:.0f} MB over 1000 loads"
    # A controller keeps its blob alive after the policy is gone.
    c = wakesteer.Policy.from_bytes(blob).controller(1)
    assert [c.step(9.0, 270.0, 0.0)[1] for _ in range(40)][-1] == "ok"
