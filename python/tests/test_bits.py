"""The same seed and actions give the same observations and rewards, bit for bit, in Python
and in the Rust trainer's environment (`trainer rollout`)."""

import numpy as np

import wakesteer
from conftest import run


def test_python_env_equals_trainer_rollout_bit_for_bit(small_config, trainer, tmp_path):
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, size=(12, 3)).astype(np.float32)
    path = tmp_path / "actions.csv"
    path.write_text("\n".join(",".join(repr(float(x)) for x in row) for row in actions) + "\n")
    out = tmp_path / "rollout.csv"
    run([trainer, "rollout", "--config", small_config, "--seed", "9", "--actions", str(path), "--out", str(out)])
    lines = out.read_text().splitlines()[1:]

    env = wakesteer.ParallelEnv(small_config)
    obs, _ = env.reset(seed=9)
    hexes = lambda o: " ".join(f"{v:08x}" for a in env.possible_agents for v in o[a].view(np.uint32))
    assert lines[0].split(",")[1] == hexes(obs)
    for k, row in enumerate(actions):
        if not env.agents:
            obs, _ = env.reset(seed=9)  # the trainer's rollout goes on past truncation
        obs, rew, _, trunc, _ = env.step({a: row[i : i + 1] for i, a in enumerate(env.possible_agents)})
        _, obs_bits, rew_bits, _, trunc_flag = lines[k + 1].split(",")
        assert obs_bits == hexes(obs), f"observations differ at step {k + 1}"
        assert rew_bits == f"{np.float64(rew['wt0']).view(np.uint64):016x}", f"reward differs at step {k + 1}"
        assert trunc_flag == str(int(trunc["wt0"]))
