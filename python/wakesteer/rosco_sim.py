"""ROSCO turbines in ROSCO's own simple simulation, each a ZeroMQ client of a farm
controller: the test bed of ``wakesteer.rosco`` without OpenFAST.

Why: the farm controller must be tried against ROSCO itself, not against a model of ROSCO's
messages. Here every turbine is ROSCO's compiled DISCON (``libdiscon.so`` built with its
ZeroMQ client, ``scripts/setup-rosco.sh``), tuned by ROSCO's toolbox for one of the turbine
models its wheel ships (the NREL 5-MW), stepped by ROSCO's ``rosco.toolbox.sim.Sim`` (a
one-degree-of-freedom rotor and an integrated nacelle heading) in its own process, with
``ZMQ_Mode = 1`` and yaw control on (``Y_ControlMode = 1``). The turbines do not interact:
there are no wakes, each sees the steady inflow it is given.

Two things of ROSCO's simple simulation (rosco 2.10) are corrected in the controller
interface, because the yaw loop cannot work without them: ``Sim.sim_ws_wd_series`` hands the
DISCON the heading it started with at every step (``nac_yaw[i]`` before it is updated) and in
degrees where the DISCON reads radians (``avrSWAP(37)``), and the yaw error one step late.
:class:`_Turbine` passes the heading the simulation has reached (integrated from the yaw
rates the DISCON returned, as ``Sim`` integrates them) and the wind direction minus it, in
radians, so ROSCO's ``NacHeading + NacVane`` is the wind direction.

The turbines step in lock-step at each ZeroMQ exchange (as FAST.Farm steps its turbines
together), so the farm controller's farm means mix no times; a turbine that stops breaks
the lock-step (after ``lockstep_timeout_s``) and the others go on unsynchronised. A turbine
process that makes no progress for ``stall_timeout_s`` of wall time (ROSCO's ZeroMQ client
waits for its reply without a time-out: a dead server means a DISCON blocked for good) is
killed, and :func:`run_farm` raises :class:`TurbineStall` saying so.
"""

from __future__ import annotations

import ctypes
import math
import multiprocessing as mp
import os
import pathlib
import re
import shutil
import signal
import sys
import threading
import time as _time
from dataclasses import dataclass

import numpy as np

ROSCO_VERSION_RANGE = ">=2.10.6,<2.11"
# The ROSCO turbine models this bed tunes: the toolbox's tuning file in the wheel's
# Examples/Tune_Cases (its OpenFAST deck and rotor-performance table are in Test_Cases).
MODELS = {"NREL5MW": "NREL5MW.yaml"}


class TurbineStall(RuntimeError):
    """A ROSCO turbine made no progress: its DISCON waits for a farm controller that does
    not answer."""


def rosco_version() -> str:
    """The installed rosco package's version."""
    from importlib.metadata import version
    return version("rosco")


def cache_dir() -> pathlib.Path:
    """Where ``scripts/setup-rosco.sh`` builds ROSCO (outside the repository):
    ``$WAKESTEER_ROSCO_CACHE``, else ``$XDG_CACHE_HOME/wakesteer/rosco-<version>``, else
    ``~/.cache/wakesteer/rosco-<version>``."""
    if os.environ.get("WAKESTEER_ROSCO_CACHE"):
        return pathlib.Path(os.environ["WAKESTEER_ROSCO_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return pathlib.Path(base) / "wakesteer" / f"rosco-{rosco_version()}"


def discon_library(path=None) -> str:
    """The ZeroMQ-enabled ``libdiscon.so``: ``path``, else ``$WAKESTEER_ROSCO_LIB``, else
    :func:`cache_dir`'s. ``FileNotFoundError`` if it is missing, ``RuntimeError`` if it was
    built without ROSCO's ZeroMQ client (the wheel's prebuilt library is)."""
    p = path or os.environ.get("WAKESTEER_ROSCO_LIB") or str(cache_dir() / "libdiscon.so")
    if not os.path.exists(p):
        raise FileNotFoundError(f"{p}: no ROSCO library; scripts/setup-rosco.sh builds it (with "
                                "its ZeroMQ client) from the rosco wheel's controller sources")
    if not hasattr(ctypes.CDLL(p), "zmq_client"):
        raise RuntimeError(f"{p} has no ZeroMQ client (zmq_client): ROSCO's CMake did not find "
                           "libzmq (libzmq3-dev, pkg-config); rebuild with scripts/setup-rosco.sh")
    return p


def examples_dir() -> pathlib.Path:
    """The Examples folder the rosco wheel installs beside its package."""
    import rosco
    d = pathlib.Path(rosco.__file__).resolve().parent.parent / "Examples"
    if not (d / "Tune_Cases").is_dir():
        raise FileNotFoundError(f"{d}: the rosco wheel's Examples (Tune_Cases, Test_Cases) are missing")
    return d


def set_discon(path, **values) -> None:
    """Set keys of a DISCON.IN (``value ! KEY - description`` lines) in place: each value
    replaces the text before the ``!`` of the line naming its key; ``KeyError`` for a key
    the file lacks."""
    path = pathlib.Path(path)
    lines = path.read_text().splitlines(keepends=True)
    for key, value in values.items():
        pattern = re.compile(r"!\s*" + re.escape(key) + r"(\s|$)")
        for i, line in enumerate(lines):
            if "!" in line and pattern.search(line[line.index("!"):]):
                lines[i] = f"{value!s:<20}{line[line.index('!'):]}"
                break
        else:
            raise KeyError(f"{path}: no DISCON key {key}")
    path.write_text("".join(lines))


def read_discon(path, key: str) -> str:
    """The value text of ``key`` in a DISCON.IN."""
    pattern = re.compile(r"!\s*" + re.escape(key) + r"(\s|$)")
    for line in pathlib.Path(path).read_text().splitlines():
        if "!" in line and pattern.search(line[line.index("!"):]):
            return line[:line.index("!")].strip()
    raise KeyError(f"{path}: no DISCON key {key}")


def read_debug(path) -> dict:
    """ROSCO's ``.RO.dbg`` debug output as ``{column: numpy array}`` (first row the names,
    second the units, then one row per controller call)."""
    names = None
    rows = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if names is None:
                if parts and parts[0] == "Time":
                    names = parts
                    next(f)  # units
                continue
            if len(parts) == len(names):
                rows.append([float(x) for x in parts])
    if names is None:
        raise ValueError(f"{path}: no 'Time' header row: not a ROSCO debug file")
    a = np.array(rows, dtype=float).reshape(-1, len(names))
    return {n: a[:, k] for k, n in enumerate(names)}


@dataclass
class Model:
    """A tuned ROSCO turbine: its DISCON.IN (ZeroMQ and yaw control on) and the toolbox's
    turbine model (pickled), with the yaw settings written into the DISCON."""

    discon_in: pathlib.Path
    turbine_pickle: pathlib.Path
    yaw_deadband_deg: float
    yaw_rate_deg_s: float
    update_period_s: float
    yaw_filter_rad_s: float


def prepare_model(work_dir, model: str = "NREL5MW", yaw_deadband_deg: float = 2.0,
                  yaw_rate_deg_s: float | None = None, update_period_s: float = 1.0) -> Model:
    """Tune ROSCO for ``model`` with its toolbox (as ROSCO's examples do) and write
    ``work_dir/DISCON.IN`` with ``ZMQ_Mode = 1``, ``Y_ControlMode = 1``, the ZeroMQ update
    period (s), a yaw dead band ``yaw_deadband_deg`` (deg, both of ROSCO's ``Y_ErrThresh``;
    ROSCO's NREL 5-MW file has 8) and yaw rate (deg/s; default the model's, 0.5 for the
    NREL 5-MW; ROSCO's file stores rad/s)."""
    from rosco.toolbox import controller as rosco_controller
    from rosco.toolbox import turbine as rosco_turbine
    from rosco.toolbox.inputs.validation import load_rosco_yaml
    from rosco.toolbox.utilities import write_DISCON

    if model not in MODELS:
        raise ValueError(f"model={model!r}: expected one of {sorted(MODELS)}")
    work = pathlib.Path(work_dir)
    work.mkdir(parents=True, exist_ok=True)
    tune = examples_dir() / "Tune_Cases"
    inputs = load_rosco_yaml(str(tune / MODELS[model]))
    paths, turbine_params, params = inputs["path_params"], inputs["turbine_params"], inputs["controller_params"]
    params["Y_ControlMode"] = 1
    params["ZMQ_Mode"] = 1
    params["ZMQ_UpdatePeriod"] = update_period_s
    params["LoggingLevel"] = 1
    turbine = rosco_turbine.Turbine(turbine_params)
    performance = str((tune / paths["rotor_performance_filename"]).resolve())
    turbine.load_from_fast(paths["FAST_InputFile"], str((tune / paths["FAST_directory"]).resolve()),
                           rot_source="txt", txt_filename=performance)
    controller = rosco_controller.Controller(params)
    controller.tune_controller(turbine)
    discon = work / "DISCON.IN"
    write_DISCON(turbine, controller, param_file=str(discon), txt_filename=performance)
    if yaw_rate_deg_s is None:
        yaw_rate_deg_s = math.degrees(float(read_discon(discon, "Y_Rate")))
    set_discon(discon, Y_uSwitch="0.0", Y_ErrThresh=f"{yaw_deadband_deg} {yaw_deadband_deg}",
               Y_Rate=repr(math.radians(yaw_rate_deg_s)))
    pickle = work / "turbine.p"
    with open(pickle, "wb") as f:
        import pickle as _pickle
        _pickle.dump(turbine, f)
    return Model(discon, pickle, float(yaw_deadband_deg), float(yaw_rate_deg_s), float(update_period_s),
                 float(read_discon(discon, "F_YawErr")))


@dataclass
class TurbineCase:
    """One ROSCO turbine of the farm: its ``ZMQ_ID``, steady inflow (hub-height wind speed
    m/s; flow direction deg in the simulation's angles, which ROSCO's ``NacHeading +
    NacVane`` reports), and optionally a time (s) at which its process dies without ROSCO's
    end message (a turbine that stops sending)."""

    zmq_id: int
    wind_speed_ms: float = 10.0
    flow_dir_deg: float = 0.0
    stop_at_s: float | None = None


@dataclass
class TurbineRun:
    """One turbine's simulated series: time (s), nacelle heading (deg), the yaw rate the
    DISCON commanded (deg/s) at each call; its folder (DISCON.IN, ``sim.RO.dbg``, the
    console log); whether it stopped early as asked."""

    zmq_id: int
    time_s: np.ndarray
    heading_deg: np.ndarray
    yaw_rate_deg_s: np.ndarray
    flow_dir_deg: float
    folder: pathlib.Path
    stopped_early: bool

    @property
    def yaw_offset_deg(self) -> np.ndarray:
        """Heading minus flow direction, deg (counter-clockwise angles)."""
        return (self.heading_deg - self.flow_dir_deg + 180.0) % 360.0 - 180.0

    def debug(self) -> dict:
        """ROSCO's own debug output of this turbine (:func:`read_debug`)."""
        return read_debug(self.folder / "sim.RO.dbg")


class _Stop(Exception):
    """The turbine's process ends here, as asked (no end message to the server)."""


def _turbine_main(case: TurbineCase, model: Model, lib: str, address: str, duration_s: float,
                  dt_s: float, folder: str, progress, barrier, lockstep_timeout_s: float) -> None:
    """One turbine's process: ROSCO's Sim with the DISCON as a ZeroMQ client of ``address``."""
    from rosco.toolbox import control_interface as rosco_ci
    from rosco.toolbox import sim as rosco_sim

    folder = pathlib.Path(folder)
    log = os.open(folder / "console.log", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(log, 1)
    os.dup2(log, 2)
    discon = folder / "DISCON.IN"
    shutil.copyfile(model.discon_in, discon)
    set_discon(discon, ZMQ_ID=str(case.zmq_id), ZMQ_CommAddress=f'"{address}"')
    with open(model.turbine_pickle, "rb") as f:
        import pickle
        turbine = pickle.load(f)

    t = np.arange(0.0, duration_s, dt_s)
    exchange_every = max(1, round(model.update_period_s / dt_s))
    rad2deg = np.rad2deg(1)
    deg2rad = np.deg2rad(1)
    times, headings, rates = [], [], []

    class _Turbine(rosco_ci.ControllerInterface):
        """ROSCO's controller interface, with the heading and yaw error the DISCON should
        see (module docstring), progress, lock-step and the asked-for stop."""

        def __init__(self, *args, **kwargs):
            self.heading_deg = case.flow_dir_deg  # Sim starts aligned with the first wind direction
            self.calls = 0
            self.lockstep = barrier is not None
            super().__init__(*args, **kwargs)  # makes the initialising call

        def call_discon(self):
            if self.avrSWAP[0] == 0:  # the initialising call, from ControllerInterface.__init__
                self.avrSWAP[36] = self.heading_deg * deg2rad
                self.avrSWAP[23] = (case.flow_dir_deg - self.heading_deg) * deg2rad
                self.avrSWAP[26] = case.wind_speed_ms
            super().call_discon()
            if self.aviFAIL.value < 0:  # ROSCO's own error (ControllerInterface ignores it)
                raise RuntimeError(f"ROSCO (ZMQ_ID {case.zmq_id}) failed at t = {self.avrSWAP[1]} s: "
                                   + self.avcMSG.value.decode(errors="replace").strip())

        def call_controller(self, turbine_state, end=False):
            now = float(turbine_state["t"])
            if case.stop_at_s is not None and now >= case.stop_at_s:
                raise _Stop()
            self.calls += 1
            if self.lockstep and self.calls % exchange_every == 0:
                try:
                    barrier.wait(lockstep_timeout_s)
                except threading.BrokenBarrierError:  # a turbine stopped: go on alone
                    self.lockstep = False
            turbine_state = dict(turbine_state)
            turbine_state["Yaw_fromNorth"] = self.heading_deg * deg2rad
            turbine_state["Y_MeasErr"] = (case.flow_dir_deg - self.heading_deg) * deg2rad
            out = super().call_controller(turbine_state, end)
            rate = out[2]
            times.append(now)
            headings.append(self.heading_deg)
            rates.append(float(rate) * rad2deg)
            self.heading_deg = self.heading_deg + rate * rad2deg * dt_s  # as Sim integrates it
            progress.value = now
            return out

    stopped = False
    try:
        ci = _Turbine(lib, param_filename=str(discon), sim_name=str(folder / "sim"), DT=dt_s)
        sim = rosco_sim.Sim(turbine, ci)
        sim.sim_ws_wd_series(t, np.full_like(t, case.wind_speed_ms), np.full_like(t, case.flow_dir_deg),
                             rotor_rpm_init=10, make_plots=False)
    except _Stop:
        stopped = True
    np.savez(folder / "run.npz", time_s=np.array(times), heading_deg=np.array(headings),
             yaw_rate_deg_s=np.array(rates), stopped=stopped)
    if barrier is not None and stopped:
        barrier.abort()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)  # no interpreter shutdown: ROSCO's library stays loaded, no end message


def run_farm(address: str, cases: list[TurbineCase], model: Model, work_dir, duration_s: float = 200.0,
             dt_s: float = 0.05, lib=None, stall_timeout_s: float = 15.0, lockstep: bool = True,
             lockstep_timeout_s: float = 3.0) -> dict:
    """Run the turbines ``cases`` (each its own process, forked from this one, which
    imports ROSCO's toolbox once) for ``duration_s`` s of steps of ``dt_s`` s, as ZeroMQ
    clients of the farm controller at ``address`` (``tcp://127.0.0.1:5555``, say). Returns
    ``{zmq_id: TurbineRun}``; raises :class:`TurbineStall` (after killing every turbine
    process) when one makes no progress for ``stall_timeout_s`` s of wall time, and
    ``RuntimeError`` when one fails (its console log's end quoted)."""
    import rosco.toolbox.sim  # noqa: F401 - imported once here, inherited by the forks

    lib = discon_library(lib)
    work = pathlib.Path(work_dir)
    ctx = mp.get_context("fork")
    barrier = ctx.Barrier(len(cases)) if lockstep and len(cases) > 1 else None
    procs = {}
    for case in cases:
        folder = work / f"turbine{case.zmq_id}"
        folder.mkdir(parents=True, exist_ok=True)
        progress = ctx.Value("d", -1.0, lock=False)
        p = ctx.Process(target=_turbine_main, name=f"rosco-turbine-{case.zmq_id}",
                        args=(case, model, lib, address, duration_s, dt_s, str(folder), progress,
                              barrier, lockstep_timeout_s))
        p.start()
        procs[case.zmq_id] = (p, progress, folder)
    last = {z: (-1.0, _time.monotonic()) for z in procs}
    try:
        while any(p.is_alive() for p, _, _ in procs.values()):
            _time.sleep(0.05)
            now = _time.monotonic()
            for z, (p, progress, _) in procs.items():
                if not p.is_alive():
                    continue
                value = progress.value
                if value != last[z][0]:
                    last[z] = (value, now)
                elif now - last[z][1] > stall_timeout_s:
                    at = "before its first step" if value < 0 else f"at t = {value:.2f} s"
                    raise TurbineStall(
                        f"ROSCO turbine ZMQ_ID {z} made no progress for {stall_timeout_s} s {at}: its "
                        f"DISCON is waiting for the farm controller at {address}, which does not "
                        "answer (ROSCO's ZeroMQ client has no time-out). Stopped every turbine")
    finally:
        for p, _, _ in procs.values():
            if p.is_alive():
                os.kill(p.pid, signal.SIGKILL)
            p.join(5)
    runs = {}
    for z, (p, _, folder) in procs.items():
        case = next(c for c in cases if c.zmq_id == z)
        npz = folder / "run.npz"
        if p.exitcode != 0 or not npz.exists():
            tail = (folder / "console.log").read_text(errors="replace")[-2000:]
            raise RuntimeError(f"ROSCO turbine ZMQ_ID {z} failed (exit code {p.exitcode}); its log ends:\n{tail}")
        d = np.load(npz)
        runs[z] = TurbineRun(z, d["time_s"], d["heading_deg"], d["yaw_rate_deg_s"], case.flow_dir_deg,
                             folder, bool(d["stopped"]))
    return runs
