"""End to end with ROSCO itself: three ROSCO turbines (ROSCO's compiled DISCON with its
ZeroMQ client, the NREL 5-MW tuned by ROSCO's toolbox, ROSCO's simple simulation; each
ZMQ_Mode = 1 with yaw control on) in steady inflow, driven by wakesteer's farm controller
(``python -m wakesteer.rosco``, ROSCO's own ``wfc_zmq_server`` loop) with a trained policy.

What it proves: the offsets ROSCO's C client parses are bit for bit what a fresh
``wakesteer.Policy`` computes for the same samples (rebuilt here from the recorded
measurements), ROSCO's yaw controller used them (its debug output), each turbine's yaw
follows its commanded offset within ROSCO's dead band and at ROSCO's yaw rate, and a killed
server or a turbine that stops sending ends in bounded time with a clear message. ROSCO is
set up by ``scripts/setup-rosco.sh``; without it these tests skip, unless
``WAKESTEER_REQUIRE_ROSCO=1`` (``scripts/test-python.sh``) makes that a failure."""

import ctypes
import json
import math
import multiprocessing as mp
import os
import pathlib
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import wakesteer
from wakesteer import rosco as wrosco
from wakesteer import rosco_sim

REPO = pathlib.Path(__file__).resolve().parent.parent.parent
# The first study's unconstrained blob (format v1, no dead band): it steers every turbine
# within the few minutes simulated here, so the yaw path under test is exercised.
BLOB = REPO / "reports" / "paper-first-study" / "policies" / "dmax-none.bin"
DURATION_S = 240.0
STEPS = 24  # control instants 0, 10, ..., 230 s
DT_S = 0.05
DEADBAND_DEG = 2.0


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def c_atof():
    """C's atof, which ROSCO's zmq_client.c parses the setpoint text with."""
    f = ctypes.CDLL(None).atof
    f.restype = ctypes.c_double
    f.argtypes = [ctypes.c_char_p]
    return f


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def bits(x):
    return struct.pack("<d", x)


def need_rosco_toolbox():
    """pyzmq and ROSCO's toolbox (no DISCON build needed); skip or, where required, fail."""
    try:
        import zmq
        import rosco.toolbox.control_interface  # noqa: F401
    except ImportError as e:
        if os.environ.get("WAKESTEER_REQUIRE_ROSCO") == "1":
            pytest.fail(f"ROSCO is not set up: {e}; run scripts/setup-rosco.sh")
        pytest.skip(f"ROSCO is not set up ({e}); scripts/setup-rosco.sh installs it")
    return zmq


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    """The CLI server (started first: its rosco import overlaps ours), ROSCO's toolbox
    imported here once (the turbine processes fork from this one), the tuned model."""
    try:
        import rosco  # noqa: F401
        import zmq  # noqa: F401
        lib = rosco_sim.discon_library()
    except Exception as e:  # noqa: BLE001 - any missing piece
        if os.environ.get("WAKESTEER_REQUIRE_ROSCO") == "1":
            pytest.fail(f"ROSCO is not set up ({type(e).__name__}: {e}); run scripts/setup-rosco.sh")
        pytest.skip(f"ROSCO is not set up ({e}); scripts/setup-rosco.sh installs it")
    work = tmp_path_factory.mktemp("rosco")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    record = work / "record.jsonl"
    cli = subprocess.Popen(
        [sys.executable, "-m", "wakesteer.rosco", "--policy", str(BLOB), "--address", address,
         "--turbines", "3", "--record", str(record), "--timeout", "30"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
    lines, errors = [], []
    reader = threading.Thread(target=lambda: lines.extend(cli.stdout), daemon=True)
    reader.start()
    threading.Thread(target=lambda: errors.extend(cli.stderr), daemon=True).start()
    import rosco.toolbox.sim  # noqa: F401 - seconds (wisdem); inherited by the forks
    model = rosco_sim.prepare_model(work / "model", yaw_deadband_deg=DEADBAND_DEG)
    deadline = time.monotonic() + 90
    while not any("serving" in line for line in lines):
        assert cli.poll() is None, f"the server exited: {''.join(errors)}"
        assert time.monotonic() < deadline, "the server did not start in 90 s"
        time.sleep(0.05)
    yield dict(lib=lib, work=work, address=address, record=record, cli=cli, lines=lines,
               errors=errors, reader=reader, model=model)
    if cli.poll() is None:
        cli.kill()
        cli.wait()
    cli.stdout.close()
    cli.stderr.close()


@pytest.fixture(scope="module")
def farm(bed):
    """The three turbines' run against the CLI server, and what the server recorded."""
    t0 = time.monotonic()
    cases = [rosco_sim.TurbineCase(z, wind_speed_ms=10.0, flow_dir_deg=0.0) for z in (1, 2, 3)]
    runs = rosco_sim.run_farm(bed["address"], cases, bed["model"], bed["work"], DURATION_S, DT_S,
                              lib=bed["lib"], stall_timeout_s=20.0)
    cli = bed["cli"]
    cli.wait(30)
    bed["reader"].join(5)
    wall = time.monotonic() - t0
    exchanges, steps = [], []
    for line in bed["record"].read_text().splitlines():
        r = json.loads(line)
        (steps if "step" in r else exchanges).append(r.get("step", r))
    return dict(runs=runs, exchanges=exchanges, steps=steps, code=cli.returncode,
                stdout="".join(bed["lines"]), stderr="".join(bed["errors"]), wall=wall)


def test_rosco_names_are_rosco_s(bed):
    from rosco.toolbox.control_interface import wfc_zmq_server
    interface = wfc_zmq_server.wfc_interface
    assert tuple(interface["measurements"]) == wrosco.ROSCO_MEASUREMENTS
    assert list(interface["setpoints"]) == list(wrosco.ROSCO_SETPOINT_DEFAULTS)
    assert [float(v) for v in interface["setpoints_default"]] == list(wrosco.ROSCO_SETPOINT_DEFAULTS.values())


def test_the_farm_runs_to_the_end_and_the_server_stops_cleanly(farm):
    assert farm["code"] == 0, farm["stderr"]
    assert set(farm["runs"]) == {1, 2, 3}
    for z, run in farm["runs"].items():
        assert not run.stopped_early
        assert run.time_s[-1] == pytest.approx(DURATION_S - DT_S)
        assert f"ZMQ_ID {z} -> turbine {z - 1}: {STEPS} control steps" in farm["stdout"]
    assert farm["stdout"].count("finished") == 3
    assert farm["wall"] < 60, f"the farm took {farm['wall']:.0f} s"


def test_rosco_receives_the_runtime_s_offsets_bit_for_bit(farm):
    """Every reply, parsed as ROSCO's C client parses it (atof on each comma-separated
    field), carries exactly the float32 command of a fresh wakesteer.Policy stepped with
    samples rebuilt here from the measurements ROSCO sent: farm-mean wind speed and
    direction (270 deg for a flow along +x), own heading minus the farm's flow direction,
    stepped at t = 0, 10, 20, ... and held between."""
    atof = c_atof()
    policy = wakesteer.Policy.from_file(str(BLOB))
    controllers = {z: policy.controller(z - 1) for z in (1, 2, 3)}
    latest, next_instant, held = {}, {}, {1: 0.0, 2: 0.0, 3: 0.0}
    rebuilt = []
    for ex in farm["exchanges"]:
        z, m = ex["zmq_id"], ex["measurements"]
        t = m["Time"]
        latest[z] = (t, m["HorWindV"], m["NacHeading"] + m["NacVane"], m["NacHeading"])
        if t >= next_instant.get(z, -math.inf) - 1e-6:
            fresh = [latest[j] for j in sorted(latest) if latest[j][0] >= t - 30.0]
            ws = sum(f[1] for f in fresh) / len(fresh)
            ref = fresh[0][2]
            flow = ref + sum(((f[2] - ref + 180.0) % 360.0 - 180.0) for f in fresh) / len(fresh)
            wd = (270.0 - flow) % 360.0
            yaw = (latest[z][3] - flow + 180.0) % 360.0 - 180.0
            sample = (f32(ws), f32(wd), f32(yaw))
            held[z] = controllers[z].step(*sample)[0]
            rebuilt.append((z, t) + sample + (held[z],))
            next_instant[z] = (math.floor(t / 10.0 + 1e-6) + 1) * 10.0
        fields = ex["reply"].rstrip("\x00").split(",")
        assert ex["reply"].endswith("\x00") and len(fields) == 8
        parsed = [atof(f.encode()) for f in fields]
        assert bits(parsed[1]) == bits(held[z]), (z, t, parsed[1], held[z])
        assert parsed[:1] + parsed[2:] == [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
    # The server's own record of its steps is the same samples and commands.
    assert [(s["zmq_id"], s["time_s"], s["wind_speed_ms"], s["wind_direction_deg"], s["yaw_offset_deg"],
             s["command_deg"]) for s in farm["steps"]] == rebuilt
    assert len(rebuilt) == 3 * STEPS and all(r[3] == 270.0 and r[2] == 10.0 for r in rebuilt)
    commands = np.array([r[-1] for r in rebuilt])
    assert np.abs(commands).max() > 15.0  # the policy steers: the checks below are not trivial


def test_rosco_s_yaw_controller_used_the_offsets(farm):
    """ROSCO's debug output (6 significant digits) of the offset its yaw controller applied
    (NacVaneOffset) at every step is the latest reply's."""
    for z, run in farm["runs"].items():
        replies = [(ex["measurements"]["Time"], float(ex["reply"].split(",")[1]))
                   for ex in farm["exchanges"] if ex["zmq_id"] == z]
        times = np.array([r[0] for r in replies])
        offsets = np.array([r[1] for r in replies])
        d = run.debug()
        k = np.searchsorted(times, d["Time"] + 1e-9, side="right") - 1
        assert (k >= 0).all() and len(d["Time"]) > 3000
        np.testing.assert_allclose(d["NacVaneOffset"], offsets[k], rtol=1e-5, atol=1e-5)


def test_each_turbine_s_yaw_follows_its_offset_within_rosco_s_dead_band_and_rate(farm, bed):
    """The yaw rate ROSCO commands is 0 or +-Y_Rate (its yaw drive's rate, 0.5 deg/s);
    the yaw (heading minus wind direction) never leaves the range of the commands of the
    last 30 s (ROSCO's wind-direction filter, F_YawErr = 0.18 rad/s, has settled by then)
    widened by the dead band; and wherever the command has stayed within 0.5 deg for 30 s
    the yaw is within the dead band of it."""
    rate = bed["model"].yaw_rate_deg_s
    window = 30.0
    settled_samples = 0
    for z, run in farm["runs"].items():
        r = np.abs(run.yaw_rate_deg_s)
        assert np.all((r == 0.0) | (np.abs(r - rate) < 1e-4 * rate)), np.unique(r)
        assert (r > 0).any()
        steps = [(s["time_s"], s["command_deg"]) for s in farm["steps"] if s["zmq_id"] == z]
        st = np.array([s[0] for s in steps])
        sc = np.array([s[1] for s in steps])
        yaw = run.yaw_offset_deg
        for t, y in zip(run.time_s[::10], yaw[::10]):
            if t < window:
                continue
            recent = sc[(st > t - window) & (st <= t)]
            before = sc[st <= t - window]
            span = np.concatenate([recent, before[-1:]])  # the command in force at t - 30 s too
            lo, hi = span.min() - DEADBAND_DEG - 1e-3, span.max() + DEADBAND_DEG + 1e-3
            assert lo <= y <= hi, f"ZMQ_ID {z} at t = {t:.1f} s: yaw {y:.3f} outside [{lo:.3f}, {hi:.3f}]"
            if span.max() - span.min() <= 0.5:
                now = span[-1]
                assert abs(y - now) <= DEADBAND_DEG + 0.5 + 1e-3, (z, t, y, now)
                settled_samples += 1
    assert settled_samples > 50  # the settled check did apply (turbine 1 holds ~28 deg)


def _server_child(address, kill_at_s, timeout_s, conn):
    """A forked farm-controller server; ``kill_at_s``: it SIGKILLs itself at that ROSCO time
    (a crashed server); else it reports how serving ended through ``conn``."""

    class Dying(wrosco.FarmController):
        def update_setpoints(self, id, current_time, measurements):
            if kill_at_s is not None and current_time >= kill_at_s:
                os.kill(os.getpid(), signal.SIGKILL)
            return super().update_setpoints(id, current_time, measurements)

    fc = Dying(BLOB, 3, stream=None)
    try:
        wrosco.serve(fc, address, timeout_s)
        conn.send(("finished", fc.messages))
    except wrosco.FarmTimeout as e:
        conn.send((str(e), fc.messages))
    conn.close()
    os._exit(0)


def test_a_killed_server_stops_the_turbines_in_bounded_time_with_a_clear_message(bed, tmp_path):
    ctx = mp.get_context("fork")
    address = f"tcp://127.0.0.1:{free_port()}"
    parent, child = ctx.Pipe()
    server = ctx.Process(target=_server_child, args=(address, 20.0, 30.0, child), daemon=True)
    server.start()
    cases = [rosco_sim.TurbineCase(z) for z in (1, 2, 3)]
    t0 = time.monotonic()
    with pytest.raises(rosco_sim.TurbineStall) as e:
        rosco_sim.run_farm(address, cases, bed["model"], tmp_path, 100.0, DT_S, lib=bed["lib"],
                           stall_timeout_s=4.0, lockstep_timeout_s=1.0)
    elapsed = time.monotonic() - t0
    server.join(5)
    assert server.exitcode == -signal.SIGKILL
    msg = str(e.value)
    assert "made no progress for 4.0 s at t = 19" in msg or "made no progress for 4.0 s at t = 20" in msg, msg
    assert "waiting for the farm controller at " + address in msg and "Stopped every turbine" in msg
    assert elapsed < 30, f"{elapsed:.1f} s"
    assert not [p for p in mp.active_children() if p.name.startswith("rosco-turbine")]


def test_a_turbine_that_stops_sending_ends_the_server_cleanly(bed, tmp_path):
    ctx = mp.get_context("fork")
    address = f"tcp://127.0.0.1:{free_port()}"
    parent, child = ctx.Pipe()
    server = ctx.Process(target=_server_child, args=(address, None, 5.0, child), daemon=True)
    server.start()
    cases = [rosco_sim.TurbineCase(1), rosco_sim.TurbineCase(2), rosco_sim.TurbineCase(3, stop_at_s=30.0)]
    t0 = time.monotonic()
    runs = rosco_sim.run_farm(address, cases, bed["model"], tmp_path, 80.0, DT_S, lib=bed["lib"],
                              stall_timeout_s=10.0, lockstep_timeout_s=1.0)
    assert runs[3].stopped_early and runs[3].time_s[-1] < 30.0
    assert not runs[1].stopped_early and not runs[2].stopped_early
    assert parent.poll(20), "the server did not end"
    how, messages = parent.recv()
    server.join(5)
    assert server.exitcode == 0
    assert time.monotonic() - t0 < 40
    assert how.startswith("no measurement for 5.0 s")
    assert "ZMQ_ID 3 sent its last at t = 29.0 s without ROSCO's end signal (iStatus -1)" in how, how
    assert "finished: [1, 2]" in how
    assert any("ZMQ_ID 3: its latest measurement (t = 29.0 s) is more than 30.0 s behind" in m
               for m in messages), messages


def test_bad_messages_in_rosco_s_server_loop_get_answers_not_a_crash():
    """ROSCO's server loop with the farm controller, fed by a ZeroMQ client that sends what
    ROSCO's C client would (17 fields, %.6e): an unknown ZMQ_ID and a NaN wind speed are
    answered (neutral setpoints; a sensor-fault offset), and the loop ends normally when
    both turbines send ROSCO's end signal."""
    zmq = need_rosco_toolbox()
    address = f"tcp://127.0.0.1:{free_port()}"
    fc = wrosco.FarmController(BLOB, 3, stream=None)
    failure = []

    def run():
        try:
            wrosco.serve(fc, address, 10.0)
        except BaseException as e:  # noqa: BLE001 - reported below
            failure.append(e)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    ctx = zmq.Context()
    atof = c_atof()

    def exchange(zid, t, ws, status=1):
        values = {n: 0.0 for n in wrosco.ROSCO_MEASUREMENTS}
        values.update(ZMQ_ID=zid, iStatus=status, Time=t, HorWindV=ws)
        text = ",".join(f"{float(v):.6e}" for v in values.values())  # NaN prints as nan
        s = ctx.socket(zmq.REQ)
        s.setsockopt(zmq.RCVTIMEO, 5000)
        s.setsockopt(zmq.LINGER, 0)
        s.connect(address)
        s.send(text.encode())
        reply = s.recv()
        s.close()
        return [atof(f) for f in reply.rstrip(b"\x00").split(b",")]

    try:
        assert exchange(9, 0.0, 10.0)[1] == 0.0
        ok = exchange(1, 0.0, 10.0)[1]
        assert ok != 0.0
        faulted = exchange(1, 10.0, math.nan)[1]
        assert abs(faulted) == pytest.approx(max(0.0, abs(ok) - 2.5), abs=1e-6)
        exchange(9, 11.0, 10.0, status=-1)
        exchange(1, 11.0, 10.0, status=-1)
    finally:
        thread.join(15)
        ctx.term()
    assert not thread.is_alive() and not failure, failure
    assert any("ZMQ_ID 9 is not one of" in m for m in fc.messages)
    assert fc.turbines[1].status == "sensorfault" and fc.turbines[1].finished


def test_a_message_rosco_cannot_parse_stops_the_cli_with_its_error(capsys):
    """Not the farm controller's input: ROSCO's own parser refuses it; the CLI says so and
    exits 1 instead of a traceback."""
    zmq = need_rosco_toolbox()
    address = f"tcp://127.0.0.1:{free_port()}"
    result = []
    thread = threading.Thread(target=lambda: result.append(wrosco.main(
        ["--policy", str(BLOB), "--address", address, "--turbines", "3", "--timeout", "10", "--quiet"])),
        daemon=True)
    thread.start()
    ctx = zmq.Context()
    s = ctx.socket(zmq.REQ)
    s.setsockopt(zmq.LINGER, 0)
    s.connect(address)
    s.send(b"not,ROSCO's,measurements")
    thread.join(20)
    s.close()
    ctx.term()
    assert result == [1]
    assert "ROSCO's server loop stopped: ValueError" in capsys.readouterr().err
