"""A wakesteer policy as the wind-farm controller of three ROSCO turbines, and the figure of
their yaw following it (docs/rosco.md, docs/figures/rosco_yaw.png).

Why: it shows, with ROSCO itself in the loop, what a policy's yaw-offset commands become
once ROSCO's yaw controller (its wind-direction filter, dead band and yaw rate) carries
them out. The farm controller (``wakesteer.rosco``, ROSCO's ``wfc_zmq_server``) runs in a
process of its own; the turbines are ROSCO's compiled DISCON with its ZeroMQ client (the
NREL 5-MW tuned by ROSCO's toolbox), each in ROSCO's simple simulation with steady inflow
(``wakesteer.rosco_sim``; there are no wakes). Needs ``scripts/setup-rosco.sh`` first.

    python examples/python/rosco_farm.py --policy reports/paper-first-study/policies/dmax-none.bin \\
        --out docs/figures/rosco_yaw.png
"""

import argparse
import multiprocessing as mp
import os
import pathlib
import socket
import tempfile
import time

import numpy as np

from wakesteer import rosco as wrosco
from wakesteer import rosco_sim


def serve(policy, address, n, conn):
    """The farm controller in its own process; its steps go back through ``conn``."""
    fc = wrosco.FarmController(policy, n, record=True)
    try:
        wrosco.serve(fc, address, timeout_s=30.0)
        how = "finished"
    except wrosco.FarmTimeout as e:
        how = str(e)
    conn.send((how, [s.__dict__ for s in fc.steps], fc.summary()))
    conn.close()
    os._exit(0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default="reports/paper-first-study/policies/dmax-none.bin")
    ap.add_argument("--turbines", type=int, default=3)
    ap.add_argument("--wind-speed", type=float, default=10.0, help="steady inflow of every turbine, m/s")
    ap.add_argument("--duration", type=float, default=300.0, help="simulated time, s")
    ap.add_argument("--dt", type=float, default=0.05, help="ROSCO's time step, s")
    ap.add_argument("--deadband", type=float, default=2.0, help="ROSCO's yaw dead band (Y_ErrThresh), deg")
    ap.add_argument("--out", default="docs/figures/rosco_yaw.png")
    ap.add_argument("--work", help="folder for ROSCO's files (default: a temporary one)")
    a = ap.parse_args()

    work = pathlib.Path(a.work or tempfile.mkdtemp(prefix="rosco-farm-"))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    import rosco.toolbox.sim  # noqa: F401 - once, before the turbine processes fork

    model = rosco_sim.prepare_model(work / "model", yaw_deadband_deg=a.deadband)
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe()
    server = ctx.Process(target=serve, args=(a.policy, address, a.turbines, child), daemon=True)
    server.start()
    t0 = time.monotonic()
    cases = [rosco_sim.TurbineCase(z, wind_speed_ms=a.wind_speed) for z in range(1, a.turbines + 1)]
    runs = rosco_sim.run_farm(address, cases, model, work, a.duration, a.dt)
    wall = time.monotonic() - t0
    how, steps, summary = parent.recv()
    server.join(10)
    print(summary)
    print(f"server: {how}; {a.turbines} turbines x {a.duration:.0f} s simulated in {wall:.1f} s wall; "
          f"ROSCO's files in {work}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(a.turbines, 1, figsize=(8, 2.3 * a.turbines), sharex=True)
    for ax, (z, run) in zip(np.atleast_1d(axes), sorted(runs.items())):
        st = np.array([s["time_s"] for s in steps if s["zmq_id"] == z])
        sc = np.array([s["command_deg"] for s in steps if s["zmq_id"] == z])
        d = run.debug()
        ax.step(np.append(st, run.time_s[-1]), np.append(sc, sc[-1]), where="post", color="tab:orange",
                label="policy's offset (ZMQ_YawOffset)")
        ax.plot(d["Time"], d["NacHeadingTarge"] - run.flow_dir_deg, color="tab:green", lw=0.8,
                label="ROSCO's filtered target")
        ax.plot(run.time_s, run.yaw_offset_deg, color="tab:blue", label="nacelle yaw offset")
        held = sc[np.searchsorted(st, run.time_s, side="right") - 1]
        settled = run.time_s >= 200.0
        err = np.abs(run.yaw_offset_deg - held)[settled]
        ax.set_ylabel(f"ZMQ_ID {z}\n(turbine {z - 1}), deg")
        ax.grid(alpha=0.3)
        if len(err):
            ax.text(0.99, 0.05, f"|yaw - offset| after 200 s: mean {err.mean():.2f}, max {err.max():.2f} deg",
                    transform=ax.transAxes, ha="right", va="bottom", fontsize=8)
            print(f"ZMQ_ID {z}: |yaw - offset| over t >= 200 s: mean {err.mean():.3f} deg, max {err.max():.3f} deg")
    axes = np.atleast_1d(axes)
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title(f"{pathlib.Path(a.policy).name} driving {a.turbines} ROSCO NREL 5-MW turbines over ZeroMQ\n"
                      f"(ROSCO's simple simulation, steady {a.wind_speed:g} m/s, dead band {a.deadband:g} deg, "
                      f"yaw rate {model.yaw_rate_deg_s:.2f} deg/s)", fontsize=9)
    axes[-1].set_xlabel("time, s")
    fig.tight_layout()
    pathlib.Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
