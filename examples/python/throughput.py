"""Environment steps per second of wakesteer's Python environments on a config (default:
the paper's case), measured in one run: a single ParallelEnv, and VectorEnv(n) stepping n
environments in Rust threads. One environment step is one 10 s control interval of the
agents' farm and the greedy baseline farm (ten 1 s flow steps each, sensors, DEL surrogate).

    python examples/python/throughput.py [--config configs/paper.toml] [--steps 400] [--n 4]

DYNAMIKS is not installed on this machine, so no side-by-side figure for it is printed
(it would need WindGym-style stepping of the same case; see issue 12)."""

import argparse
import time

import numpy as np

import wakesteer


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--config", default="configs/paper.toml")
    p.add_argument("--steps", type=int, default=400)
    p.add_argument("--n", type=int, default=4)
    a = p.parse_args()
    env = wakesteer.ParallelEnv(a.config)
    env.reset(seed=0)  # spin-up of the developed flow, not timed
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    for _ in range(a.steps):
        if not env.agents:
            env.reset(seed=0)
        env.step({ag: rng.uniform(-1, 1, 1).astype(np.float32) for ag in env.possible_agents})
    single = a.steps / (time.perf_counter() - t0)
    v = wakesteer.VectorEnv(a.n, a.config, seed=0)
    t0 = time.perf_counter()
    k = max(1, a.steps // a.n)
    for _ in range(k):
        v.step(rng.uniform(-1, 1, (a.n, v.n_agents)).astype(np.float32))
    vec = k * a.n / (time.perf_counter() - t0)
    print(f"{a.config}: ParallelEnv {single:.0f} env steps/s; VectorEnv({a.n}) {vec:.0f} env steps/s")
    try:
        import dynamiks  # noqa: F401
        print("DYNAMIKS is installed, but the side-by-side loop is not written yet")
    except ImportError:
        print("DYNAMIKS not installed: no side-by-side figure")


if __name__ == "__main__":
    main()
