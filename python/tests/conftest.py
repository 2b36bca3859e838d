import os
import pathlib
import subprocess

import pytest

HERE = pathlib.Path(__file__).parent
REPO = HERE.parent.parent


@pytest.fixture(scope="session")
def small_config(tmp_path_factory):
    """tests/small.toml with its box cache in a temporary folder."""
    d = tmp_path_factory.mktemp("wakesteer")
    text = (HERE / "small.toml").read_text()
    text = text.replace("[env]", f'[env]\nbox_cache = "{d / "boxes"}"', 1)
    p = d / "small.toml"
    p.write_text(text)
    return str(p)


@pytest.fixture(scope="session")
def trainer():
    """The trainer binary (WAKESTEER_TRAINER, or the workspace's release/debug build)."""
    exe = os.environ.get("WAKESTEER_TRAINER")
    if exe:
        return exe
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "trainer"
        if p.exists():
            return str(p)
    pytest.skip("no trainer binary (cargo build -p wakesteer-trainer, or set WAKESTEER_TRAINER)")


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=REPO, **kw)
