"""Stable-Baselines3 SAC on wakesteer, per turbine: ``wakesteer.sb3.TurbineVecEnv`` makes
each turbine of one farm an SB3 environment (its own observation and action, the shared
reward), so one SAC learns an actor that every turbine runs on its own observation
(parameters shared across turbines). The actor is exported with ``wakesteer.sb3.export_sb3``,
loaded back with ``wakesteer.Policy`` and evaluated with the runtime controllers in the loop;
the runtime's raw actions are compared with SB3's deterministic actions.

    python examples/python/sb3_sac.py --config configs/quick.toml --steps 8000
    python examples/python/sb3_sac.py --config python/tests/small.toml --steps 300 \\
        --learning-starts 100 --hidden 32 --out /tmp/sb3     # smoke run
"""

import argparse
import os
import tomllib

import numpy as np
import torch
from stable_baselines3 import SAC

import wakesteer
from wakesteer.sb3 import TurbineVecEnv, export_sb3


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--config", default="configs/quick.toml")
    p.add_argument("--steps", type=int, default=8000, help="farm steps (each gives one transition per turbine)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--learning-starts", type=int, default=1000)
    p.add_argument("--hidden", type=int, default=256)
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--eval-seed", type=int, default=1000)
    p.add_argument("--out", default="out/sb3-py")
    p.add_argument("--max-action-gap", type=float, default=None)
    a = p.parse_args()
    torch.set_num_threads(1)
    env = TurbineVecEnv(a.config)
    n = env.num_envs
    model = SAC("MlpPolicy", env, seed=a.seed, learning_starts=a.learning_starts * n, batch_size=a.batch_size,
                policy_kwargs={"net_arch": [a.hidden, a.hidden]}, verbose=0)
    model.learn(total_timesteps=a.steps * n)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "policy.bin")
    export_sb3(model, a.config, path, seed=a.seed, train_steps=a.steps)
    policy = wakesteer.Policy.from_file(path)
    farm = wakesteer.ParallelEnv(a.config)
    obs, _ = farm.reset(seed=a.eval_seed)
    ctrls = [policy.controller(i) for i in range(n)]
    gains, gap, ok = [], 0.0, 0
    for _ in range(tomllib.loads(farm.config_toml)["env"]["reset_interval"]):
        prev = obs
        obs, _, _, _, infos = farm.step_policy(ctrls)
        gains.append(infos["wt0"]["r_power"])
        for name in farm.possible_agents:
            if infos[name]["status"] == "ok":
                mine = float(model.predict(prev[name], deterministic=True)[0][0])
                gap = max(gap, abs(mine - infos[name]["action"]))
                ok += 1
    print(f"SB3 SAC per turbine, {a.steps} farm steps: evaluated through the runtime (seed {a.eval_seed}): "
          f"power gain {100 * np.mean(gains):+.3f} %; runtime vs SB3 action max |diff| {gap:.2e} over {ok} steps")
    if a.max_action_gap is not None and not (ok > 0 and gap <= a.max_action_gap):
        raise SystemExit(f"runtime and SB3 actions differ by {gap:.2e} or no ok steps")


if __name__ == "__main__":
    main()
