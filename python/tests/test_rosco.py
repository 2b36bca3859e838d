"""wakesteer.rosco's farm controller on its own (no ROSCO needed): the SCADA sample it makes
from ROSCO's measurements, the control interval, the angle conventions, the exact setpoint
text, and every bad input giving a clear message or a sensor-fault status, never an
exception inside ROSCO's server loop."""

import ctypes
import math
import pathlib
import struct

import numpy as np
import pytest

import wakesteer
from wakesteer import rosco

REPO = pathlib.Path(__file__).resolve().parent.parent.parent
# The first study's unconstrained blob (format v1, no dead band): it steers every turbine
# within the few minutes simulated here, so the yaw path under test is exercised.
BLOB = REPO / "reports" / "paper-first-study" / "policies" / "dmax-none.bin"


def measurements(zmq_id, t, ws=10.0, heading=0.0, vane=0.0, status=1):
    m = {name: 0.0 for name in rosco.ROSCO_MEASUREMENTS}
    m.update({"ZMQ_ID": float(zmq_id), "iStatus": float(status), "Time": t, "HorWindV": ws,
              "NacHeading": heading, "NacVane": vane})
    return m


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def small_actor(rng, hidden=8):
    return [(rng.normal(0, 0.5, (hidden, 6)).astype(np.float32), np.zeros(hidden, np.float32), "relu"),
            (rng.normal(0, 0.5, (1, hidden)).astype(np.float32), np.zeros(1, np.float32), "tanh")]


def test_the_policy_header_is_exposed():
    h = wakesteer.Policy.from_file(str(BLOB)).header
    assert h["kind"] == "yaw_policy" and h["n_turbines"] == 3
    assert h["control_interval_s"] == 10.0 and h["yaw_rate_deg_s"] == 0.25
    assert (h["yaw_min_deg"], h["yaw_max_deg"]) == (-30.0, 30.0)


def test_steps_only_at_the_control_interval_and_matches_the_runtime_bit_for_bit():
    """ROSCO calls every second; the runtime steps at t = 0, 10, 20, ... with the farm's
    mean wind and the turbine's own yaw, and the setpoint between is the held command."""
    fc = rosco.FarmController(BLOB, 3, record=True, stream=None)
    policy = wakesteer.Policy.from_file(str(BLOB))
    reference = {z: policy.controller(z - 1) for z in (1, 2, 3)}
    speeds = {1: 10.0, 2: 7.5, 3: 7.0}
    yaw = {1: 0.0, 2: 0.0, 3: 0.0}  # the turbines' heading; flow along +x (direction 0)
    expected = {}
    for k in range(0, 61):
        t = float(k)
        for z in (1, 2, 3):
            s = fc.update_setpoints(z, t, measurements(z, t, speeds[z], yaw[z], -yaw[z]))
            assert set(s) == set(rosco.ROSCO_SETPOINT_DEFAULTS)
            assert {k_: v for k_, v in s.items() if k_ != "ZMQ_YawOffset"} == \
                {k_: v for k_, v in rosco.ROSCO_SETPOINT_DEFAULTS.items() if k_ != "ZMQ_YawOffset"}
            if k % 10 == 0:
                # the farm's mean over the turbines heard from (at t = 0: 1..z)
                heard = [speeds[j] for j in (1, 2, 3) if k > 0 or j <= z]
                ws = f32(sum(heard) / len(heard))
                cmd, status, _ = reference[z].step(ws, 270.0, f32(yaw[z]))
                expected[z] = cmd
            assert s["ZMQ_YawOffset"] == expected[z]
            # the turbine yaws half-way to its command each second
            yaw[z] += 0.5 * (s["ZMQ_YawOffset"] - yaw[z])
    assert [s.time_s for s in fc.steps if s.zmq_id == 2] == [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
    assert all(s.wind_direction_deg == 270.0 for s in fc.steps)
    assert any(s.command_deg != 0.0 for s in fc.steps)


def test_angle_conventions_and_units():
    """Counter-clockwise angles (OpenFAST): wind direction = x_axis_from_deg - flow, yaw =
    heading - flow, ZMQ_YawOffset = command. Compass: direction = flow, yaw = flow -
    heading, ZMQ_YawOffset = -command."""
    fc = rosco.FarmController(BLOB, {1: 0}, stream=None)
    fc.update_setpoints(1, 0.0, measurements(1, 0.0, 9.0, heading=25.0, vane=-20.0))  # flow 5
    assert fc.sample(1) == (9.0, 265.0, 20.0)
    cmd = fc.turbines[1].command_deg
    assert cmd != 0.0 and fc.update_setpoints(1, 1.0, measurements(1, 1.0))["ZMQ_YawOffset"] == cmd
    fc = rosco.FarmController(BLOB, {1: 0}, angles="compass", stream=None)
    fc.update_setpoints(1, 0.0, measurements(1, 0.0, 9.0, heading=250.0, vane=20.0))  # from 270
    assert fc.sample(1) == (9.0, 270.0, 20.0)
    cmd = fc.turbines[1].command_deg
    assert cmd != 0.0 and fc.update_setpoints(1, 1.0, measurements(1, 1.0, 9.0, 250.0, 20.0))["ZMQ_YawOffset"] == -cmd
    # The wrap-safe farm mean across north (359 and 1 deg -> 0), and +x at 90 deg.
    fc = rosco.FarmController(BLOB, 2, x_axis_from_deg=90.0, stream=None)
    fc.update_setpoints(1, 0.0, measurements(1, 0.0, 8.0, heading=359.0, vane=0.0))
    fc.update_setpoints(2, 0.0, measurements(2, 0.0, 10.0, heading=1.0, vane=0.0))
    ws, wd, yaw = fc.sample(2)
    assert ws == 9.0 and wd == pytest.approx(90.0, abs=1e-4) and yaw == pytest.approx(1.0, abs=1e-4)


def test_unknown_zmq_id_gets_neutral_setpoints_and_one_message():
    fc = rosco.FarmController(BLOB, 3, stream=None)
    for t in (0.0, 1.0, 2.0):
        s = fc.update_setpoints(7, t, measurements(7, t))
        assert s == rosco.ROSCO_SETPOINT_DEFAULTS
    for bad in (None, "three", 1.5, math.nan, -1):
        assert fc.update_setpoints(bad, 0.0, measurements(1, 0.0)) == rosco.ROSCO_SETPOINT_DEFAULTS
    unknown = [m for m in fc.messages if "is not one of the farm's [1, 2, 3]" in m]
    assert len(unknown) == 6 and "ZMQ_ID 7 is not one of" in unknown[0] and "DISCON.IN" in unknown[0]
    assert all(tb.calls == 0 for tb in fc.turbines.values())


@pytest.mark.parametrize("field,value", [("HorWindV", math.nan), ("HorWindV", math.inf),
                                         ("HorWindV", -3.0), ("NacVane", math.nan),
                                         ("NacHeading", "n/a"), ("HorWindV", None),
                                         ("HorWindV", 1e300), ("NacVane", "missing")])
def test_a_bad_measurement_is_a_sensor_fault_of_that_turbine_only(field, value):
    fc = rosco.FarmController(BLOB, 3, record=True, stream=None)
    for k in range(0, 31):  # three healthy control steps: offsets away from 0
        for z in (1, 2, 3):
            fc.update_setpoints(z, float(k), measurements(z, float(k)))
    held = {z: fc.turbines[z].command_deg for z in (1, 2, 3)}
    assert held[1] != 0.0
    m = measurements(1, 40.0)
    if value == "missing":
        del m[field]
    else:
        m[field] = value
    s = fc.update_setpoints(1, 40.0, m)  # no exception
    for z in (2, 3):
        fc.update_setpoints(z, 40.0, measurements(z, 40.0))
    last = {s_.zmq_id: s_ for s_ in fc.steps if s_.time_s == 40.0}
    assert last[1].status == "sensorfault"
    assert last[2].status in ("ok", "warmingup") and last[3].status in ("ok", "warmingup")
    # back toward 0 deg at the policy's rate limit (2.5 deg per interval)
    assert s["ZMQ_YawOffset"] == pytest.approx(held[1] - math.copysign(min(2.5, abs(held[1])), held[1]), abs=1e-5)
    assert any("ZMQ_ID 1 at t = 40.0 s: sensorfault" in m_ for m_ in fc.messages)


def test_a_nan_time_holds_the_offset_and_junk_never_raises():
    fc = rosco.FarmController(BLOB, 3, stream=None)
    first = fc.update_setpoints(1, 0.0, measurements(1, 0.0))["ZMQ_YawOffset"]
    assert fc.update_setpoints(1, math.nan, measurements(1, math.nan))["ZMQ_YawOffset"] == first
    assert any("ROSCO time nan is not a number" in m for m in fc.messages)
    after = fc.update_setpoints(1, 10.0, None)["ZMQ_YawOffset"]  # no measurements at all
    assert fc.turbines[1].status == "sensorfault"
    assert abs(after) == pytest.approx(max(0.0, abs(first) - 2.5), abs=1e-6)

    class Exploding(dict):
        def get(self, *a):
            raise RuntimeError("boom")

    s = fc.update_setpoints(2, 0.0, Exploding())
    assert s["ZMQ_YawOffset"] == 0.0
    assert any("RuntimeError: boom" in m and "holds the last offset" in m for m in fc.messages)


def test_a_policy_for_fewer_turbines_than_the_farm_is_refused_with_a_clear_message(tmp_path, capsys):
    rng = np.random.default_rng(3)
    blob = wakesteer.export({0: small_actor(rng), 1: small_actor(rng)}, n_turbines=2)
    with pytest.raises(ValueError) as e:
        rosco.FarmController(blob, 3)
    msg = str(e.value)
    assert "the farm has 3 turbine(s) (ZMQ_IDs [1, 2, 3])" in msg
    assert "turbine(s) [0, 1] only (a 2-turbine policy)" in msg and "ZMQ_ID 3 -> turbine 2" in msg
    # Mapping only the turbines it steers works; ZMQ_ID 3 then gets neutral setpoints.
    fc = rosco.FarmController(blob, {1: 0, 2: 1}, stream=None)
    assert fc.update_setpoints(3, 0.0, measurements(3, 0.0)) == rosco.ROSCO_SETPOINT_DEFAULTS
    assert fc.update_setpoints(2, 0.0, measurements(2, 0.0))["ZMQ_YawOffset"] != 0.0
    # The CLI says the same and exits 2, before binding anything.
    p = tmp_path / "two.bin"
    p.write_bytes(blob)
    capsys.readouterr()
    assert rosco.main(["--policy", str(p), "--turbines", "3", "--address", "tcp://127.0.0.1:1"]) == 2
    assert "but the policy has actors for turbine(s) [0, 1] only" in capsys.readouterr().err
    assert rosco.main(["--policy", str(p), "--map", "1-0", "--address", "tcp://127.0.0.1:1"]) == 2
    assert "--map '1-0': expected ZMQ_ID:turbine pairs" in capsys.readouterr().err
    assert rosco.main(["--policy", str(tmp_path / "none.bin"), "--turbines", "1"]) == 2
    assert "none.bin" in capsys.readouterr().err


@pytest.mark.parametrize("turbines,words", [
    (0, "at least one turbine"), (True, "expected a count"), ({}, "map at least one"),
    ({1: 0, 2: 0}, "both map to policy turbine 0"), ({1: -1}, "policy turbines are 0, 1"),
    ({1.5: 0}, "integers"), ("3", "expected a count"), ({1: 5}, "ZMQ_ID 1 -> turbine 5 has none")])
def test_bad_turbine_maps(turbines, words):
    with pytest.raises(ValueError) as e:
        rosco.FarmController(BLOB, turbines)
    assert words in str(e.value)


def test_bad_options():
    with pytest.raises(ValueError, match="angles='clockwise'"):
        rosco.FarmController(BLOB, 3, angles="clockwise")
    with pytest.raises(ValueError, match="x_axis_from_deg=nan"):
        rosco.FarmController(BLOB, 3, x_axis_from_deg=math.nan)
    with pytest.raises(ValueError, match="stale_after_s=0.0"):
        rosco.FarmController(BLOB, 3, stale_after_s=0.0)
    with pytest.raises(ValueError, match="not a yaw policy"):
        rosco.FarmController(REPO / "sim" / "data" / "del_surrogate.bin", 1)
    with pytest.raises(ValueError, match="expected a wakesteer.Policy"):
        rosco.FarmController(12, 3)


def test_a_stale_turbine_leaves_the_farm_means_with_a_message():
    fc = rosco.FarmController(BLOB, 2, record=True, stream=None)
    fc.update_setpoints(2, 0.0, measurements(2, 0.0, ws=4.0))
    for k in range(0, 41):
        fc.update_setpoints(1, float(k), measurements(1, float(k), ws=10.0))
    ws = [s.wind_speed_ms for s in fc.steps if s.zmq_id == 1]
    assert ws[:4] == [7.0, 7.0, 7.0, 7.0] and ws[4] == 10.0  # t = 40 s: 2 is 40 s behind
    assert any("ZMQ_ID 2: its latest measurement (t = 0.0 s) is more than 30.0 s behind" in m for m in fc.messages)


def test_setpoint_text_parses_back_exactly_in_c():
    """The server's text for a float32 command is the same double after C's atof (what
    ROSCO's zmq_client.c calls), for many values."""
    atof = ctypes.CDLL(None).atof
    atof.restype = ctypes.c_double
    atof.argtypes = [ctypes.c_char_p]
    rng = np.random.default_rng(5)
    values = np.concatenate([rng.uniform(-30, 30, 2000), rng.normal(0, 1e-3, 200),
                             [0.0, -0.0, 30.0, -30.0, 2.5, 1e-38, 1.0, 0.1]]).astype(np.float32)
    for v in values:
        text = rosco.format_setpoint(float(v))
        assert struct.pack("<d", atof(text.encode())) == struct.pack("<d", float(v)), text
    # ROSCO's own server's 5 decimals would not be.
    assert float(f"{float(np.float32(0.1)):016.5f}") != float(np.float32(0.1))


def test_a_restarted_turbine_starts_its_controller_afresh():
    fc = rosco.FarmController(BLOB, 1, record=True, stream=None)
    fresh = wakesteer.Policy.from_file(str(BLOB)).controller(0)
    for t in (0.0, 10.0, 20.0, 30.0, 0.0, 10.0):
        fc.update_setpoints(1, t, measurements(1, t))
    assert [s.time_s for s in fc.steps] == [0.0, 10.0, 20.0, 30.0, 0.0, 10.0]
    assert [s.command_deg for s in fc.steps[4:]] == [fresh.step(10.0, 270.0, 0.0)[0] for _ in range(2)]
    assert any("ROSCO time went back from 30.0 s to 0.0 s" in m for m in fc.messages)
