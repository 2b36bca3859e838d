"""A wakesteer policy as the wind-farm controller of ROSCO turbines, over ROSCO's ZeroMQ
interface.

Why: ROSCO (NREL's reference turbine controller) can hand the wind-farm level to an outside
program. With ``ZMQ_Mode = 1`` in its ``DISCON.IN`` every turbine's DISCON sends 17
measurements each ``ZMQ_UpdatePeriod`` seconds to a ZeroMQ server at ``ZMQ_CommAddress`` and
waits for 8 setpoints back; ROSCO's Python toolbox serves them with ``wfc_zmq_server``, which
calls a farm controller's ``update_setpoints(id, current_time, measurements)``. With yaw
control on (``Y_ControlMode = 1``) ROSCO's yaw controller then steers the nacelle to the wind
direction plus ``ZMQ_YawOffset``. :class:`FarmController` is that farm controller for a
wakesteer policy blob: each turbine's setpoint comes from the same runtime code that runs on
the turbine's Cortex-M4F (``wakesteer.Policy``), so a policy tried on ROSCO turbines is the
policy that would be flashed.

What one call does (ROSCO's ``ZMQ_ID`` ``id`` at ROSCO time ``current_time``, s):

- remembers the turbine's measurements: ``HorWindV`` (hub-height wind speed, m/s),
  ``NacHeading`` (nacelle heading, deg) and ``NacVane`` (wind direction relative to the
  nacelle, deg; ROSCO's DISCON converts OpenFAST's radians to degrees before sending);
- at the policy's control instants (multiples of its ``control_interval_s`` on ROSCO's clock;
  the first call of each turbine is one) builds the runtime's SCADA sample and steps that
  turbine's runtime controller once; between instants it holds the last command;
- returns ROSCO's setpoint dict: ``ZMQ_YawOffset`` (deg) the held command, every other
  setpoint at ROSCO's neutral default (no torque or pitch offset, ratings 1).

The SCADA sample is what the policy was trained on (``trainer/src/env.rs``): the farm's mean
hub-height wind speed (m/s), the farm's wrap-safe mean wind direction (meteorological:
where the wind comes from, clockwise from north, deg) and this turbine's yaw offset from
that direction (deg, positive counter-clockwise seen from above, the sign that deflects the
wake to the right looking downwind). The farm means are over the turbines heard from whose
latest measurements are valid and no older than ``stale_after_s`` on ROSCO's clock. A
turbine whose own wind speed, heading or vane is missing, not finite (or, for the wind
speed, outside the policy's validity range) gets NaN in that field, which the runtime
treats as a sensor fault (the command returns toward 0 deg at the
rate limit, status ``"sensorfault"``); nothing a turbine sends makes this object raise
inside ROSCO's server loop (an unexpected error is reported and the last command held).

Angles. ROSCO's angles are its host's. OpenFAST and FAST.Farm measure them counter-clockwise
seen from above (``angles="counterclockwise"``, the default; ROSCO's simple simulation has
no geometry and is used the same way in ``wakesteer.rosco_sim``): the wind's flow direction
``NacHeading + NacVane`` is the heading of an aligned nacelle, the yaw offset is ``NacHeading
- flow direction`` and ``ZMQ_YawOffset`` is the offset itself, because ROSCO steers the
heading to flow direction + ``ZMQ_YawOffset``. ``x_axis_from_deg`` is the policy's wind
direction for a flow along the host's +x axis (270: the policy's row along +x, as the trained
row lies west to east). For a host with compass headings (clockwise from north,
``angles="compass"``) ``NacHeading + NacVane`` is already where the wind comes from, the yaw
offset is ``flow - NacHeading`` and ``ZMQ_YawOffset`` is its negative.

:func:`serve` runs ROSCO's own ``wfc_zmq_server`` with this controller, and sends the
setpoints as round-trip decimal text, so the double that ROSCO's C client parses is the
runtime's float exactly (ROSCO's own server prints 5 decimals). ``python -m wakesteer.rosco
--policy policy.bin --address tcp://*:5555 --turbines 3`` starts it. ``docs/rosco.md`` is the
guide.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import struct
import sys
from dataclasses import dataclass, field

from ._native import Policy

# ROSCO's ZeroMQ messages (its rosco/controller/rosco_registry/wfc_interface.yaml, version
# 2.10): the measurements each DISCON sends, in order, and the setpoints it reads back, in
# order, with the value that changes nothing. Only the names are used here; the server
# reads ROSCO's own file, and the tests check these against it.
ROSCO_MEASUREMENTS = (
    "ZMQ_ID", "iStatus", "Time", "VS_MechGenPwr", "VS_GenPwr", "GenSpeed", "RotSpeed",
    "GenTqMeas", "NacHeading", "NacVane", "HorWindV", "rootMOOP(1)", "rootMOOP(2)",
    "rootMOOP(3)", "FA_Acc_TT", "NacIMU_FA_RAcc", "Azimuth",
)
ROSCO_SETPOINT_DEFAULTS = {
    "ZMQ_TorqueOffset": 0.0, "ZMQ_YawOffset": 0.0, "ZMQ_PitOffset(1)": 0.0,
    "ZMQ_PitOffset(2)": 0.0, "ZMQ_PitOffset(3)": 0.0, "ZMQ_R_Speed": 1.0,
    "ZMQ_R_Torque": 1.0, "ZMQ_R_Pitch": 1.0,
}
ANGLES = ("counterclockwise", "compass")
# ROSCO's C client (zmq_client.c) receives at most 17 x 21 bytes of setpoint text.
ROSCO_REPLY_BYTES = 17 * 21
# A time this close below a control instant counts as the instant (ROSCO's clock is
# n x DT in double precision and crosses the wire as 7 significant digits).
_INSTANT_TOL_S = 1e-6


def wrap_180(x_deg: float) -> float:
    """An angle in [-180, 180), deg."""
    return (x_deg + 180.0) % 360.0 - 180.0


def _as_float(x) -> float:
    """``x`` as a float; NaN when it is not a number."""
    try:
        return float(x)
    except (TypeError, ValueError, OverflowError):
        return math.nan


def _number(measurements: dict, key: str) -> float:
    """A measurement as a float; NaN when it is missing or not a number."""
    return _as_float(measurements.get(key))


def _f32(x: float) -> float:
    """``x`` rounded to float32 as the runtime's ``step`` receives it: NaN stays NaN, a
    finite value beyond float32's range becomes an infinity (a sensor fault either way)."""
    if not math.isfinite(x):
        return x
    try:
        return struct.unpack("<f", struct.pack("<f", x))[0]
    except OverflowError:
        return math.copysign(math.inf, x)


def turbine_map(turbines, policy: Policy | None = None) -> dict:
    """``{zmq_id: policy turbine}`` from a count ``n`` (ZMQ_IDs 1..n are turbines 0..n-1,
    FAST.Farm's and ROSCO's examples' numbering) or a dict; ``ValueError`` for anything
    else, and for a turbine ``policy`` has no actor for."""
    if isinstance(turbines, bool) or turbines is None:
        raise ValueError(f"turbines={turbines!r}: expected a count n >= 1 or a dict {{zmq_id: turbine}}")
    if isinstance(turbines, int):
        if turbines < 1:
            raise ValueError(f"turbines={turbines}: the farm needs at least one turbine")
        mapping = {k + 1: k for k in range(turbines)}
    elif isinstance(turbines, dict):
        if not turbines:
            raise ValueError("turbines={}: map at least one ZMQ_ID to a policy turbine")
        mapping = {}
        for zid, t in turbines.items():
            if isinstance(zid, bool) or not isinstance(zid, int) or isinstance(t, bool) or not isinstance(t, int):
                raise ValueError(f"turbines: {zid!r}: {t!r}: ZMQ_IDs and policy turbines are integers")
            if t < 0:
                raise ValueError(f"turbines: ZMQ_ID {zid} -> turbine {t}: policy turbines are 0, 1, ...")
            mapping[zid] = t
        seen = {}
        for zid, t in mapping.items():
            if t in seen:
                raise ValueError(f"turbines: ZMQ_IDs {seen[t]} and {zid} both map to policy turbine {t}: "
                                 "each turbine's controller keeps its own state, one ZMQ_ID each")
            seen[t] = zid
    else:
        raise ValueError(f"turbines={turbines!r}: expected a count n >= 1 or a dict {{zmq_id: turbine}}")
    if policy is not None:
        have = set(policy.turbines)
        missing = {zid: t for zid, t in mapping.items() if t not in have}
        if missing:
            n = policy.header["n_turbines"]
            which = ", ".join(f"ZMQ_ID {z} -> turbine {t}" for z, t in sorted(missing.items()))
            raise ValueError(
                f"the farm has {len(mapping)} turbine(s) (ZMQ_IDs {sorted(mapping)}) but the policy "
                f"has actors for turbine(s) {sorted(have)} only (a {n}-turbine policy): {which} has "
                "none. Use a policy trained for this farm, or map only the turbines it steers "
                "({zmq_id: turbine}); ZMQ_IDs left out get no yaw offset")
    return mapping


def _load_policy(policy) -> Policy:
    if isinstance(policy, Policy):
        return policy
    if isinstance(policy, (bytes, bytearray, memoryview)):
        return Policy.from_bytes(bytes(policy))
    if isinstance(policy, (str, os.PathLike)):
        return Policy.from_file(os.fspath(policy))
    raise ValueError(f"policy={policy!r}: expected a wakesteer.Policy, blob bytes or a path")


@dataclass
class StepRecord:
    """One runtime step: the SCADA sample as the runtime received it (float32 values, NaN
    for a fault input) and its command."""

    zmq_id: int
    turbine: int
    time_s: float
    wind_speed_ms: float
    wind_direction_deg: float
    yaw_offset_deg: float
    command_deg: float
    status: str
    action: float


@dataclass
class _Turbine:
    """What the farm controller knows of one ZMQ_ID."""

    zmq_id: int
    turbine: int | None
    controller: object = None
    time_s: float = math.nan
    wind_speed_ms: float = math.nan
    flow_dir_deg: float = math.nan
    heading_deg: float = math.nan
    next_instant_s: float = -math.inf
    command_deg: float = 0.0
    status: str = "waiting"
    control_steps: int = 0
    calls: int = 0
    finished: bool = False
    warned: set = field(default_factory=set)


class FarmController:
    """The farm controller ROSCO's ``wfc_zmq_server`` calls (``update_setpoints``), built
    from a policy (a ``wakesteer.Policy``, blob bytes or a path) and the farm's turbines: a
    count ``n`` (ROSCO's ZMQ_IDs 1..n are the policy's turbines 0..n-1) or a dict
    ``{zmq_id: policy turbine}``. ``ValueError`` at construction when a mapped turbine has
    no actor in the policy (a policy for fewer turbines than the farm, say).

    ``angles`` and ``x_axis_from_deg`` say how ROSCO's host measures angles (module
    docstring). ``stale_after_s`` (default three control intervals, ROSCO time): a turbine
    whose latest measurement is older is left out of the farm means. ``record=True`` keeps
    every runtime step in ``self.steps`` (:class:`StepRecord`). Messages (an unknown ZMQ_ID,
    a fault, a silent turbine) go to ``messages`` (and to ``stream``, default stderr, unless
    None), each kind once per turbine."""

    def __init__(self, policy, turbines, *, angles: str = "counterclockwise",
                 x_axis_from_deg: float = 270.0, stale_after_s: float | None = None,
                 record: bool = False, stream=sys.stderr):
        self.policy = _load_policy(policy)
        header = self.policy.header
        if header["kind"] != "yaw_policy":
            raise ValueError(f"the blob is a {header['kind']}, not a yaw policy")
        self.mapping = turbine_map(turbines, self.policy)
        if angles not in ANGLES:
            raise ValueError(f"angles={angles!r}: expected one of {ANGLES}")
        x_axis_from_deg = float(x_axis_from_deg)
        if not math.isfinite(x_axis_from_deg):
            raise ValueError(f"x_axis_from_deg={x_axis_from_deg}: expected a finite direction, deg")
        self.angles = angles
        self.x_axis_from_deg = x_axis_from_deg
        self.control_interval_s = float(header["control_interval_s"])
        self.ws_valid_min_ms = float(header["ws_valid_min_ms"])
        self.ws_valid_max_ms = float(header["ws_valid_max_ms"])
        if stale_after_s is None:
            stale_after_s = 3.0 * self.control_interval_s
        stale_after_s = float(stale_after_s)
        if not stale_after_s > 0.0:
            raise ValueError(f"stale_after_s={stale_after_s}: expected a time > 0 s")
        self.stale_after_s = stale_after_s
        self.record = record
        self.steps: list[StepRecord] = []
        self.messages: list[str] = []
        self.stream = stream
        self.turbines: dict[int, _Turbine] = {}
        for zid, t in self.mapping.items():
            self.turbines[zid] = _Turbine(zid, t, self.policy.controller(t))

    # -- what ROSCO's server calls -------------------------------------------------------

    def update_setpoints(self, id, current_time, measurements) -> dict:
        """ROSCO's setpoints for turbine ``id`` at ROSCO time ``current_time`` (s) from its
        ``measurements`` (ROSCO's names, ``ROSCO_MEASUREMENTS``): ``ZMQ_YawOffset`` in deg,
        the rest neutral. Never raises."""
        try:
            return self._update(id, current_time, measurements)
        except Exception as e:  # noqa: BLE001 - ROSCO's loop must go on (module docstring)
            tb = self.turbines.get(id) if isinstance(id, int) else None
            held = tb.command_deg if tb is not None else 0.0
            self._say(("error", repr(id)), f"ZMQ_ID {id!r} at t = {current_time!r} s: {type(e).__name__}: {e} "
                      f"(the farm controller holds the last offset, {held} deg)")
            return self._setpoints(held)

    def _update(self, id, current_time, measurements) -> dict:
        zid = self._zmq_id(id)
        tb = self.turbines.get(zid) if zid is not None else None
        if tb is None:
            self._say(("unknown", repr(id)),
                      f"ZMQ_ID {id!r} is not one of the farm's {sorted(self.mapping)}: it gets no yaw "
                      "offset (ROSCO's neutral setpoints); check ZMQ_ID in its DISCON.IN")
            return self._setpoints(0.0)
        if not isinstance(measurements, dict):
            measurements = {}
        t = _as_float(current_time)
        if not math.isfinite(t):
            t = _number(measurements, "Time")
        tb.calls += 1
        if math.isfinite(t) and math.isfinite(tb.time_s) and t < tb.time_s - self.control_interval_s:
            # A restarted simulation reuses its ZMQ_ID: start that turbine's controller afresh.
            self.messages.append(f"ZMQ_ID {zid}: ROSCO time went back from {tb.time_s} s to {t} s "
                                 "(a restarted turbine): its controller starts afresh")
            if self.stream is not None:
                print(f"wakesteer.rosco: {self.messages[-1]}", file=self.stream, flush=True)
            tb.controller = self.policy.controller(tb.turbine)
            tb.next_instant_s, tb.command_deg, tb.finished = -math.inf, 0.0, False
        tb.wind_speed_ms = _number(measurements, "HorWindV")
        heading = _number(measurements, "NacHeading")
        vane = _number(measurements, "NacVane")
        tb.heading_deg = heading
        tb.flow_dir_deg = heading + vane  # NaN if either is
        if _number(measurements, "iStatus") == -1.0:
            tb.finished = True
        if not math.isfinite(t):
            self._say(("time", zid), f"ZMQ_ID {zid}: ROSCO time {current_time!r} is not a number: "
                      f"the offset is held at {tb.command_deg} deg until it is")
            return self._setpoints(self._offset_out(tb.command_deg))
        tb.time_s = t
        if t >= tb.next_instant_s - _INSTANT_TOL_S:
            self._step(tb, t)
            k = math.floor(t / self.control_interval_s + _INSTANT_TOL_S)
            tb.next_instant_s = (k + 1) * self.control_interval_s
        return self._setpoints(self._offset_out(tb.command_deg))

    # -- the SCADA sample and the step ---------------------------------------------------

    def sample(self, zmq_id: int) -> tuple[float, float, float]:
        """Turbine ``zmq_id``'s SCADA sample now, (wind speed m/s, wind direction deg, yaw
        offset deg) as float32 values, NaN for a fault input."""
        tb = self.turbines[zmq_id]
        fresh = [o for o in self.turbines.values()
                 if math.isfinite(o.time_s) and o.time_s >= tb.time_s - self.stale_after_s]
        for o in self.turbines.values():
            if o is not tb and math.isfinite(o.time_s) and o not in fresh and not o.finished:
                self._say(("stale", o.zmq_id),
                          f"ZMQ_ID {o.zmq_id}: its latest measurement (t = {o.time_s} s) is more than "
                          f"{self.stale_after_s} s behind ZMQ_ID {zmq_id} (t = {tb.time_s} s): left out "
                          "of the farm means")
        speeds = [o.wind_speed_ms for o in fresh if self._ws_valid(o.wind_speed_ms)]
        dirs = [o.flow_dir_deg for o in fresh if math.isfinite(o.flow_dir_deg)]
        ws = math.nan
        if self._ws_valid(tb.wind_speed_ms) and speeds:
            ws = sum(speeds) / len(speeds)
        wd = yaw = math.nan
        if math.isfinite(tb.flow_dir_deg) and dirs:
            # Wrap-safe mean, as the trainer's FarmEnv::global_wind: around the first turbine.
            ref = dirs[0]
            flow = ref + sum(wrap_180(d - ref) for d in dirs) / len(dirs)
            if self.angles == "counterclockwise":
                wd = (self.x_axis_from_deg - flow) % 360.0
                yaw = wrap_180(tb.heading_deg - flow)
            else:
                wd = flow % 360.0
                yaw = wrap_180(flow - tb.heading_deg)
        return _f32(ws), _f32(wd), _f32(yaw)

    def _step(self, tb: _Turbine, t: float) -> None:
        ws, wd, yaw = self.sample(tb.zmq_id)
        cmd, status, action = tb.controller.step(ws, wd, yaw)
        tb.command_deg = cmd
        tb.status = status
        tb.control_steps += 1
        if status in ("sensorfault", "networkfault"):
            self._say((status, tb.zmq_id),
                      f"ZMQ_ID {tb.zmq_id} at t = {t} s: {status} (sample ws {ws} m/s, wd {wd} deg, "
                      f"yaw {yaw} deg): the runtime returns the offset toward 0 deg")
        if self.record:
            self.steps.append(StepRecord(tb.zmq_id, tb.turbine, t, ws, wd, yaw, cmd, status, action))

    # -- helpers -------------------------------------------------------------------------

    def _ws_valid(self, ws_ms: float) -> bool:
        """A turbine's wind speed inside the policy's validity range (False for NaN)."""
        return self.ws_valid_min_ms <= ws_ms <= self.ws_valid_max_ms

    def _zmq_id(self, id):
        try:
            v = float(id)
        except (TypeError, ValueError):
            return None
        if not math.isfinite(v) or v != int(v):
            return None
        return int(v)

    def _offset_out(self, command_deg: float) -> float:
        """The runtime's yaw-offset command as ROSCO's ZMQ_YawOffset, deg."""
        return command_deg if self.angles == "counterclockwise" else -command_deg

    def _setpoints(self, yaw_offset_deg: float) -> dict:
        s = dict(ROSCO_SETPOINT_DEFAULTS)
        s["ZMQ_YawOffset"] = float(yaw_offset_deg)
        return s

    def _say(self, key, message: str) -> None:
        zid = key[1] if len(key) > 1 else None
        tb = self.turbines.get(zid) if isinstance(zid, int) else None
        seen = tb.warned if tb is not None else self.__dict__.setdefault("_warned", set())
        if key in seen:
            return
        seen.add(key)
        self.messages.append(message)
        if self.stream is not None:
            print(f"wakesteer.rosco: {message}", file=self.stream, flush=True)

    def summary(self) -> str:
        """One line per turbine: steps, last status and offset, whether it finished."""
        lines = []
        for zid, tb in sorted(self.turbines.items()):
            state = "finished" if tb.finished else ("never heard from" if tb.calls == 0 else
                                                    f"last heard at t = {tb.time_s} s")
            lines.append(f"ZMQ_ID {zid} -> turbine {tb.turbine}: {tb.control_steps} control steps, "
                         f"status {tb.status}, yaw offset {tb.command_deg} deg, {state}")
        return "\n".join(lines)


def format_setpoint(value: float) -> str:
    """Decimal text that parses back (C's ``atof``, Python's ``float``) to exactly ``value``."""
    return repr(float(value))


class FarmTimeout(RuntimeError):
    """ROSCO's server heard nothing for its time-out: a turbine stopped sending."""


def _server_class():
    """ROSCO's ``wfc_zmq_server`` with exact setpoint text (imported here: rosco's toolbox
    takes seconds to import and is only needed to serve)."""
    from rosco.toolbox import control_interface as ci

    class WakesteerServer(ci.wfc_zmq_server):
        """ROSCO's server; setpoints go out as round-trip decimal text ended by a NUL (ROSCO's
        C client parses up to it; its own server sends 5 decimals, unterminated). ``wire``,
        if given, is called with (zmq_id, measurements, reply bytes) for every exchange."""

        def __init__(self, *args, wire=None, **kwargs):
            # ROSCO keeps its connected-turbine table on the class: start each server afresh.
            ci.wfc_zmq_connections.connected.clear()
            super().__init__(*args, **kwargs)
            self.wire = wire

        def _send_setpoints(self, id):
            text = ",".join(format_setpoint(v) for v in self.connections.setpoints[id].values())
            reply = text.encode("ascii") + b"\x00"
            if len(reply) > ROSCO_REPLY_BYTES:
                raise ValueError(f"setpoint reply of {len(reply)} bytes exceeds ROSCO's {ROSCO_REPLY_BYTES}")
            if self.wire is not None:
                self.wire(id, self.connections.measurements[id], reply)
            self.socket.send(reply)

    return WakesteerServer


def serve(controller: FarmController, address: str = "tcp://*:5555", timeout_s: float = 60.0,
          wire=None, ready=None):
    """Serve ``controller`` with ROSCO's ``wfc_zmq_server`` at ``address`` until every
    turbine that connected has sent its last message (ROSCO's ``iStatus = -1``). Raises
    :class:`FarmTimeout`, naming the silent turbines, when no message comes for
    ``timeout_s`` seconds (a turbine stopped sending, or none ever started); the socket is
    closed either way. ``wire(zmq_id, measurements, reply)`` sees every exchange; ``ready()``
    is called once the socket is bound."""
    server = _server_class()(address, timeout=timeout_s, wire=wire)
    server.wfc_controller = controller
    if ready is not None:
        ready()
    try:
        server.runserver()
    except OSError as e:
        silent = [tb for tb in controller.turbines.values() if not tb.finished]
        who = "; ".join(
            f"ZMQ_ID {tb.zmq_id} " + ("never connected" if tb.calls == 0 else
                                      f"sent its last at t = {tb.time_s} s without ROSCO's end "
                                      "signal (iStatus -1)") for tb in silent) or "none"
        done = [tb.zmq_id for tb in controller.turbines.values() if tb.finished]
        raise FarmTimeout(f"no measurement for {timeout_s} s ({e}): {who}; finished: "
                          f"{done or 'none'}. The farm controller stopped") from None
    finally:
        server.socket.close(linger=0)  # a no-op when ROSCO closed it on a clean finish
        server.context.term()
    return controller


def main(argv=None) -> int:
    """``python -m wakesteer.rosco``: serve a policy to ROSCO turbines."""
    ap = argparse.ArgumentParser(
        prog="python -m wakesteer.rosco",
        description="Serve a wakesteer policy blob as the wind-farm controller of ROSCO turbines "
                    "(ZMQ_Mode = 1): ZMQ_IDs 1..N are the policy's turbines 0..N-1.")
    ap.add_argument("--policy", required=True, help="policy blob (trainer export, wakesteer.export)")
    ap.add_argument("--address", default="tcp://*:5555",
                    help="ZeroMQ address to bind; the turbines' ZMQ_CommAddress connects to it")
    group = ap.add_mutually_exclusive_group(required=True)
    group.add_argument("--turbines", type=int, help="farm size N: ZMQ_IDs 1..N -> turbines 0..N-1")
    group.add_argument("--map", help="explicit ZMQ_ID:turbine pairs, e.g. 1:0,2:1,5:2")
    ap.add_argument("--timeout", type=float, default=60.0,
                    help="seconds without any message before the server stops (default 60)")
    ap.add_argument("--angles", choices=ANGLES, default="counterclockwise",
                    help="how the host measures NacHeading/NacVane (OpenFAST: counterclockwise)")
    ap.add_argument("--x-axis-from-deg", type=float, default=270.0,
                    help="the policy's wind direction for a flow along the host's +x axis (270)")
    ap.add_argument("--record", help="write every exchange and control step to this JSON-lines file")
    ap.add_argument("--quiet", action="store_true", help="no start and summary lines")
    a = ap.parse_args(argv)
    try:
        turbines = a.turbines
        if a.map is not None:
            turbines = {}
            for pair in a.map.split(","):
                z, _, t = pair.partition(":")
                try:
                    turbines[int(z)] = int(t)
                except ValueError:
                    raise ValueError(f"--map {a.map!r}: expected ZMQ_ID:turbine pairs, e.g. 1:0,2:1") from None
        controller = FarmController(a.policy, turbines, angles=a.angles,
                                    x_axis_from_deg=a.x_axis_from_deg, record=a.record is not None)
    except ValueError as e:
        print(f"wakesteer.rosco: {e}", file=sys.stderr)
        return 2
    try:
        import zmq

        _server_class()
    except ImportError as e:
        print(f"wakesteer.rosco: serving needs ROSCO's toolbox and pyzmq ({e}): "
              "pip install 'wakesteer[rosco]' (docs/rosco.md)", file=sys.stderr)
        return 2
    try:
        record = open(a.record, "w") if a.record else None
    except OSError as e:
        print(f"wakesteer.rosco: --record: {e}", file=sys.stderr)
        return 2

    def ready():
        if not a.quiet:
            pairs = ", ".join(f"{z}->{t}" for z, t in sorted(controller.mapping.items()))
            print(f"wakesteer.rosco: serving {a.policy} (control interval {controller.control_interval_s} s) "
                  f"at {a.address} for ZMQ_IDs {pairs}", flush=True)

    def write_record(zid, measurements, reply):
        """The control steps since the last exchange, then the exchange, as JSON lines."""
        for s in controller.steps:
            record.write(json.dumps({"step": s.__dict__}) + "\n")
        controller.steps.clear()
        record.write(json.dumps({"zmq_id": zid, "measurements": measurements,
                                 "reply": reply.decode("ascii")}) + "\n")

    code = 0
    try:
        serve(controller, a.address, a.timeout, wire=write_record if record else None, ready=ready)
    except FarmTimeout as e:
        print(f"wakesteer.rosco: {e}", file=sys.stderr, flush=True)
        code = 3
    except zmq.ZMQError as e:
        print(f"wakesteer.rosco: cannot serve at {a.address}: {e}", file=sys.stderr, flush=True)
        code = 2
    except KeyboardInterrupt:
        print("wakesteer.rosco: interrupted", file=sys.stderr, flush=True)
        code = 130
    except Exception as e:  # noqa: BLE001 - ROSCO's own loop (a message it cannot parse, say)
        print(f"wakesteer.rosco: ROSCO's server loop stopped: {type(e).__name__}: {e}", file=sys.stderr, flush=True)
        code = 1
    finally:
        if record is not None:
            record.close()
    if not a.quiet:
        print(controller.summary(), flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
