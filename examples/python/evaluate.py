"""Evaluate policy blobs with the turbines' runtime controllers in the loop, the same way
for every blob (wherever it came from: `trainer train`, `isac.py`, `sb3_sac.py`,
`wakesteer.export`): for each seed, one episode of the config from `reset(seed)`, the
controllers driving the farm (`ParallelEnv.step_policy`), the mean power gain over the
greedy baseline (`r_power`) and the mean DEL increase Delta.

    python examples/python/evaluate.py --config configs/quick.toml \\
        --policy runs/quick-s1/policy.bin out/isac-py/policy.bin --seeds 1000 1001 1002 1003
"""

import argparse
import tomllib

import numpy as np

import wakesteer


def evaluate(config, path, seeds):
    policy = wakesteer.Policy.from_file(path)
    env = wakesteer.ParallelEnv(config)
    steps = tomllib.loads(env.config_toml)["env"]["reset_interval"]
    gains, deltas = [], []
    for s in seeds:
        env.reset(seed=s)
        ctrls = [policy.controller(i) for i in range(len(env.possible_agents))]
        g, d = [], []
        for _ in range(steps):
            _, _, _, _, infos = env.step_policy(ctrls)
            g.append(infos["wt0"]["r_power"])
            d.append(infos["wt0"]["delta_pct"])
        gains.append(np.mean(g))
        deltas.append(np.mean(d))
    return np.array(gains), np.array(deltas)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--config", default="configs/quick.toml")
    p.add_argument("--policy", nargs="+", required=True)
    p.add_argument("--seeds", type=int, nargs="+", default=[1000, 1001, 1002, 1003])
    a = p.parse_args()
    for path in a.policy:
        g, d = evaluate(a.config, path, a.seeds)
        per = ", ".join(f"{100 * x:+.2f}" for x in g)
        print(f"{path}: power gain {100 * g.mean():+.3f} % (per seed {per}), mean Delta {d.mean():.2f} pp")


if __name__ == "__main__":
    main()
