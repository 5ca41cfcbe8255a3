"""Flight logs: resampling, phases, CSV and bag readers through --map, and every bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RollPitchYaw

from hexsep.cli import main
from hexsep.errors import ConfigError
from hexsep.logs import BagWriter, read_bag_log, read_csv_log, separate_log
from hexsep.logs.bag_writer import quaternion_from_rpy
from hexsep.logs.phases import auto_phases, first_contact, given_phases
from hexsep.logs.resample import NS, StreamingHold, grid_bounds, zero_order_hold
from hexsep.separation.phases import contact_detected

EPOCH = 1_700_000_000 * NS  # a wall-clock origin, as in a real bag


def latest_at_or_before(stamps, values, instant):
    """The hand rule, one instant at a time."""
    best = None
    for s, v in zip(stamps, values, strict=True):
        if s <= instant:
            best = v
    return best


def flight(t: np.ndarray, contact: float = 12.0, seed: int = 1) -> np.ndarray:
    """Observed force (n, 3) [N] of a synthetic flight: wind in hover, a 5 N push from
    ``contact`` on, with friction along x while sliding."""
    rng = np.random.default_rng(seed)
    wind = 2.0 + 0.1 * np.sin(2 * np.pi * 3.0 * t) + 0.1 * rng.standard_normal(len(t))
    push = np.where(t >= contact, 5.0, 0.0)
    friction = np.where(t >= contact, 1.5 * np.sign(np.sin(2 * np.pi * 0.2 * (t - contact))),
                        0.0)
    F = np.column_stack([0.7 * wind + friction, 0.7 * wind + push,
                         0.05 * rng.standard_normal(len(t))])
    return F


def write_csv(path, t, F, *, header=("t [s]", "F_obse_x [N]", "F_obse_y [N]", "F_obse_z [N]"),
              extra=None):
    table = np.column_stack([t, F] + ([] if extra is None else [extra]))
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        np.savetxt(f, table, delimiter=",", fmt="%.12g")
    return path


# --- resampling ---------------------------------------------------------------------------

def test_zero_order_hold_matches_the_hand_rule():
    rng = np.random.default_rng(0)
    stamps = np.cumsum(rng.integers(1, 40, size=200)) * 1_000_000  # irregular, ns
    values = rng.standard_normal((200, 2))
    grid = np.arange(stamps[0] - 5_000_000, stamps[-1] + 20_000_000, 7_000_000)
    held = zero_order_hold(stamps, values, grid)
    for g, row in zip(grid, held, strict=True):
        expected = latest_at_or_before(stamps, values, g)
        if expected is None:
            assert np.all(np.isnan(row))
        else:
            np.testing.assert_array_equal(row, expected)


def test_streaming_hold_equals_the_hand_rule_and_grows():
    rng = np.random.default_rng(3)
    stamps = EPOCH + np.cumsum(rng.integers(1, 30, size=500)) * 1_000_000
    values = rng.standard_normal((500, 3))
    period = 50_000_000
    hold = StreamingHold("x", 3, origin=int(stamps[0]), period=period, capacity=2)
    cuts = np.sort(rng.choice(np.arange(6, 499), size=40, replace=False))
    for k in range(5):  # one at a time, then in chunks of random sizes
        hold.push(int(stamps[k]), values[k])
    for chunk_stamps, chunk_values in zip(np.split(stamps[5:], cuts - 5),
                                          np.split(values[5:], cuts - 5), strict=True):
        hold.push_many(chunk_stamps, chunk_values)
    k0, n = grid_bounds(int(stamps[0]), int(stamps[0]), int(stamps[-1]), period)
    rows = hold.rows(k0, n)
    for k in range(n):
        g = int(stamps[0]) + (k0 + k) * period
        np.testing.assert_array_equal(rows[k], latest_at_or_before(stamps, values, g))
    assert hold.max_gap == np.diff(stamps).max() and hold.count == 500


def test_grid_bounds_cover_the_overlap():
    # origin 0, signals overlap over [120, 990] ns, period 100: instants 200 ... 900.
    assert grid_bounds(0, 120, 990, 100) == (2, 8)
    assert grid_bounds(0, 200, 900, 100) == (2, 8)
    assert grid_bounds(1000, 120, 990, 100)[0] == -8


@pytest.mark.parametrize("rpy", [(0.1, -0.2, 0.3), (1.2, 0.5, -2.9), (-0.4, 1.3, 3.0)])
def test_quaternion_from_rpy_is_drakes(rpy):
    q = RollPitchYaw(*rpy).ToQuaternion()
    expected = np.array([q.w(), q.x(), q.y(), q.z()])
    got = quaternion_from_rpy(np.array(rpy))[0]
    np.testing.assert_allclose(got * np.sign(got[0] * expected[0]), expected, atol=1e-14)


def test_rpy_from_quaternions_is_drakes():
    from pydrake.common.eigen_geometry import Quaternion

    from hexsep.logs.rosbag_log import rpy_from_quaternions

    rng = np.random.default_rng(2)
    q = rng.standard_normal((20, 4))
    expected = [RollPitchYaw(Quaternion(v / np.linalg.norm(v))).vector() for v in q]
    np.testing.assert_allclose(rpy_from_quaternions(q * 3.0), expected, atol=1e-12)


# --- phases -------------------------------------------------------------------------------

def test_first_contact_is_where_the_blocks_test_first_fires():
    t = np.arange(0, 30, 0.05)
    F = flight(t)
    hover = 40
    k = first_contact(F, hover, 1.0)
    fired = [j for j in range(hover + 1, len(t)) if contact_detected(F[j], F[hover:j], 1.0)]
    assert k == fired[0] and abs(t[k] - 12.0) < 1e-9


def test_auto_and_given_phases_agree_and_follow_the_loops_convention():
    t = np.arange(0, 40, 0.05)
    F = flight(t)
    auto = auto_phases(t, F, hover_start=2.0, calibration_duration=15.0, sample_period=0.05,
                       contact_threshold=1.0)
    assert (auto.hover, auto.calibration, auto.interaction) == (40, 240, 540)
    given = given_phases(t, (2.0, 12.0, 27.0), 0.05)
    assert (given.hover, given.calibration, given.interaction) == (40, 240, 540)
    phase = auto.phase_column(len(t))
    # The switching sample is logged with the state before its update.
    assert phase[240] == 0 and phase[241] == 1 and phase[539] == 1 and phase[540] == 2


# --- CSV ----------------------------------------------------------------------------------

def test_csv_with_other_names_and_units_through_map(tmp_path):
    t = np.arange(0.0, 3.0, 0.01)  # 100 Hz, milliseconds in the file
    F = flight(t)
    rpm = np.column_stack([np.full_like(t, 6000.0), np.full_like(t, 3000.0)])
    path = write_csv(tmp_path / "log.csv", t * 1e3, F,
                     header=("time [ms]", "fx [N]", "fy [N]", "fz [N]", "m1 [rpm]", "m2 [rpm]"),
                     extra=rpm)
    signals = read_csv_log(path, mapping={"t": "time", "F_obse": "fx,fy,fz",
                                          "rotor_speeds": "m1,m2"},
                           sample_period=0.05, max_gap=0.5)
    s = signals.series
    np.testing.assert_allclose(s["t"], np.arange(0.0, 2.99, 0.05), atol=1e-12)
    for k in (0, 7, 59):  # every 5th raw sample falls on the grid
        np.testing.assert_allclose(s["F_obse"][k], F[5 * k], rtol=1e-11)
    np.testing.assert_allclose(s["rotor_speeds"][0], [6000 * 2 * np.pi / 60, 100 * np.pi])
    assert "F_inte" not in s and signals.sources["F_obse"]["source"] == ["fx", "fy", "fz"]


# --- bags ---------------------------------------------------------------------------------

def _odometry(bag, stamp, position, twist):
    t = bag.store.types
    pose = t["geometry_msgs/msg/Pose"](
        position=t["geometry_msgs/msg/Point"](*position),
        orientation=t["geometry_msgs/msg/Quaternion"](0.0, 0.0, np.sin(0.2), np.cos(0.2)))
    cov = np.zeros(36)
    V = t["geometry_msgs/msg/Vector3"]
    return t["nav_msgs/msg/Odometry"](
        header=bag.header(stamp, "odom"), child_frame_id="fcu",
        pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
        twist=t["geometry_msgs/msg/TwistWithCovariance"](
            twist=t["geometry_msgs/msg/Twist"](linear=V(*twist), angular=V(0.0, 0.0, 0.1)),
            covariance=cov))


def write_layout_bag(path, *, ros1=False, mcap=False, duration=40.0):
    """A bag in another layout: wrench 200 Hz with jitter, F/T sensor 100 Hz from 0.33 s,
    odometry 30 Hz, joint-state rotor speeds 50 Hz, battery 10 Hz, stamps on an epoch."""
    rng = np.random.default_rng(7)
    streams = {}
    n = int(duration * 200)
    stamps = EPOCH + np.arange(n) * 5_000_000 + rng.integers(-400_000, 400_000, n)
    streams["/uav/wrench"] = (stamps, flight((stamps - EPOCH) / NS))
    ft = EPOCH + 330_000_000 + np.arange(int(duration * 100) - 40) * 10_000_000
    streams["/ati/ft"] = (ft, flight((ft - EPOCH) / NS, seed=2) * 0.5)
    odom = EPOCH + np.arange(int(duration * 30)) * 33_333_333
    streams["/mavros/odom"] = (odom, np.column_stack([np.arange(len(odom)) * 1e-3,
                                                      np.ones(len(odom)), np.zeros(len(odom))]))
    motors = EPOCH + 2_000_000 + np.arange(int(duration * 50)) * 20_000_000
    streams["/motors"] = (motors, 700.0 + np.arange(len(motors))[:, None] * np.ones((1, 4)))
    battery = EPOCH + np.arange(int(duration * 10)) * 100_000_000
    streams["/battery"] = (battery, 16.0 + 1e-3 * np.arange(len(battery)))
    events = sorted((int(s), topic, k) for topic, (st, _) in streams.items()
                    for k, s in enumerate(st))
    with BagWriter(path, ros1=ros1, mcap=mcap) as bag:
        t = bag.store.types
        for stamp, topic, k in events:
            value = streams[topic][1][k]
            if topic in ("/uav/wrench", "/ati/ft"):
                bag.wrench(topic, stamp, value, frame_id="fcu")
            elif topic == "/mavros/odom":
                bag.write(topic, stamp, _odometry(bag, stamp, value, 2 * value))
            elif topic == "/motors":
                bag.write(topic, stamp, t["sensor_msgs/msg/JointState"](
                    header=bag.header(stamp, ""), name=[], position=np.zeros(0),
                    velocity=np.asarray(value, float), effort=np.zeros(0)))
            else:
                message = t["sensor_msgs/msg/BatteryState"](
                    header=bag.header(stamp, ""), voltage=float(value), temperature=20.0,
                    current=-10.0, charge=0.0, capacity=0.0, design_capacity=0.0,
                    percentage=0.5, power_supply_status=2, power_supply_health=1,
                    power_supply_technology=3, present=True, cell_voltage=np.zeros(0),
                    cell_temperature=np.zeros(0), location="", serial_number="")
                bag.write(topic, stamp, message)
    return streams


LAYOUT_MAP = {"F_obse": "/uav/wrench", "F_inte": "/ati/ft", "pose": "/mavros/odom",
              "twist": "/mavros/odom", "rotor_speeds": "/motors", "power": "/battery"}


@pytest.mark.parametrize("ros1, mcap", [(False, False), (False, True), (True, False)],
                         ids=["ros2-sqlite3", "ros2-mcap", "ros1"])
def test_bag_with_another_layout_through_map(tmp_path, ros1, mcap):
    path = tmp_path / ("flight.bag" if ros1 else "flight")
    streams = write_layout_bag(path, ros1=ros1, mcap=mcap, duration=6.0)
    signals = read_bag_log(path, mapping=LAYOUT_MAP, sample_period=0.05, max_gap=0.5)
    s = signals.series
    origin = int(streams["/uav/wrench"][0][0])
    assert signals.time_zero == origin
    # The grid starts at the first origin + k T_s at or after the latest first stamp (F/T).
    latest_first = max(int(st[0]) for st, _ in streams.values())
    assert signals.grid_start - 50_000_000 < latest_first <= signals.grid_start
    assert (signals.grid_start - origin) % 50_000_000 == 0
    stamps = signals.stamps
    for k in (0, 1, 17, len(stamps) - 1):
        g = int(stamps[k])
        np.testing.assert_array_equal(
            s["F_obse"][k], latest_at_or_before(*streams["/uav/wrench"], g))
        np.testing.assert_array_equal(s["F_inte"][k], latest_at_or_before(*streams["/ati/ft"], g))
        odom = latest_at_or_before(*streams["/mavros/odom"], g)
        np.testing.assert_array_equal(s["p_WB"][k], odom)
        np.testing.assert_array_equal(s["v_B"][k], 2 * odom)
        np.testing.assert_array_equal(s["rotor_speeds"][k],
                                      latest_at_or_before(*streams["/motors"], g))
        np.testing.assert_allclose(s["power"][k],
                                   [10.0 * latest_at_or_before(*streams["/battery"], g)])
    np.testing.assert_allclose(s["rpy_WB"], np.tile([0.0, 0.0, 0.4], (len(stamps), 1)),
                               atol=1e-12)
    np.testing.assert_allclose(s["t"], (stamps - origin) / NS)
    assert signals.sources["F_obse"]["msgtype"] == "geometry_msgs/msg/WrenchStamped"
    assert abs(signals.sources["F_obse"]["rate"] - 200.0) < 1.0


def test_separate_a_bag_layout_end_to_end(tmp_path):
    path = tmp_path / "flight"
    write_layout_bag(path, duration=40.0)
    result = separate_log(path, out=tmp_path / "out", mapping=LAYOUT_MAP, hover_start=1.0,
                          write_bag=True, plots=True)
    p = result.summary["phases"]
    assert abs(p["calibration_start"] - 12.0) <= 0.05 and p["samples_cali"] == 300
    files = {f.name for f in result.files}
    assert {"separated.csv", "summary.json", "separated_bag", "observer.png", "position.png",
            "interaction.png", "spectra.png", "components.png"} <= files
    # The separated bag holds the estimates as WrenchStamped topics on the same grid.
    back = read_bag_log(tmp_path / "out" / "separated_bag",
                        mapping={"F_obse": "/hexsep/separated/hover_baseline/F_inte_hat"},
                        sample_period=0.05, max_gap=0.5)
    np.testing.assert_allclose(back.series["F_obse"],
                               result.replays["hover_baseline"].F_inte_hat, atol=1e-12)
    methods = result.summary["methods"]
    for name in ("thesis", "centred", "hover_baseline", "windowed"):  # need the force only
        assert methods[name]["error"] is None
        assert methods[name]["rmse"]["samples"] == p["samples_interaction"]
    # A method this log cannot serve (nonlinear_ica's 9 features on three synthetic tones)
    # is reported with its reason, and does not stop the others.
    for record in methods.values():
        assert (record["error"] is None) != (record["rmse"] is None)


# --- bad input: one line, exit code 2, nothing in --out -----------------------------------

def run_refused(args, out, capsys):
    code = main(["separate", *map(str, args), "--out", str(out), "--quiet", "--no-plots"])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("error: ")
    assert not out.exists() or (out / "old.txt").exists()
    assert not list(out.parent.glob(f".{out.name}.tmp-*"))
    return err


@pytest.fixture
def good_csv(tmp_path):
    t = np.arange(0.0, 40.0, 0.05)
    return t, flight(t)


def test_missing_column(tmp_path, good_csv, capsys):
    t, F = good_csv
    path = write_csv(tmp_path / "a.csv", t, F[:, :2], header=("t [s]", "F_obse_x [N]",
                                                               "F_obse_z [N]"))
    err = run_refused([path], tmp_path / "out", capsys)
    assert "F_obse_y" in err and "missing" in err


def test_missing_mapped_column(tmp_path, good_csv, capsys):
    path = write_csv(tmp_path / "a.csv", *good_csv)
    err = run_refused([path, "--map", "F_inte=ft"], tmp_path / "out", capsys)
    assert "F_inte" in err and "'ft'" in err


def test_wrong_unit(tmp_path, good_csv, capsys):
    path = write_csv(tmp_path / "a.csv", *good_csv,
                     header=("t [s]", "F_obse_x [lbf]", "F_obse_y [N]", "F_obse_z [N]"))
    err = run_refused([path], tmp_path / "out", capsys)
    assert "F_obse_x" in err and "[lbf]" in err and "[N]" in err


@pytest.mark.parametrize("what", ["non-monotonic", "duplicate"])
def test_bad_timestamps_csv(tmp_path, good_csv, capsys, what):
    t, F = good_csv
    t = t.copy()
    t[100] = t[99] if what == "duplicate" else t[98]
    err = run_refused([write_csv(tmp_path / "a.csv", t, F)], tmp_path / "out", capsys)
    assert what in err and "t = 4.95" in err


def test_nan_gap_csv(tmp_path, good_csv, capsys):
    t, F = good_csv
    F = F.copy()
    F[200:210, 1] = np.nan
    err = run_refused([write_csv(tmp_path / "a.csv", t, F)], tmp_path / "out", capsys)
    assert "F_obse" in err and "NaN" in err and "t = 10" in err


def test_time_gap_csv(tmp_path, good_csv, capsys):
    t, F = good_csv
    keep = (t < 10.0) | (t > 11.0)
    err = run_refused([write_csv(tmp_path / "a.csv", t[keep], F[keep])], tmp_path / "out",
                      capsys)
    assert "gap of 1.100 s" in err and "t = 11.050 s" in err and "--max-gap" in err


def test_log_too_short_for_calibration(tmp_path, good_csv, capsys):
    t, F = good_csv
    keep = t < 20.0  # contact at 12 s, calibration needs 15 s
    err = run_refused([write_csv(tmp_path / "a.csv", t[keep], F[keep])], tmp_path / "out",
                      capsys)
    assert "too short for the calibration window" in err and "27.000" in err


@pytest.mark.parametrize("phases", ["1,12,50", "-3,12,27"])
def test_phase_times_outside_the_log(tmp_path, good_csv, capsys, phases):
    path = write_csv(tmp_path / "a.csv", *good_csv)
    err = run_refused([path, f"--phases={phases}"], tmp_path / "out", capsys)
    assert "outside the log" in err and "[0.000, 39.950]" in err


def test_bad_phases_and_method(tmp_path, good_csv, capsys):
    path = write_csv(tmp_path / "a.csv", *good_csv)
    assert "T_HOVER < T_CALIB" in run_refused([path, "--phases", "12,2,27"], tmp_path / "o",
                                              capsys)
    assert "unknown" in run_refused([path, "--method", "magic"], tmp_path / "o", capsys)
    assert "unknown field" in run_refused([path, "--map", "wind=w"], tmp_path / "o", capsys)


def test_no_contact(tmp_path, capsys):
    t = np.arange(0.0, 40.0, 0.05)
    path = write_csv(tmp_path / "a.csv", t, flight(t, contact=100.0))
    assert "no contact found" in run_refused([path], tmp_path / "out", capsys)


def test_failed_log_leaves_an_earlier_result_alone(tmp_path, good_csv, capsys):
    t, F = good_csv
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("earlier result")
    keep = t < 20.0
    run_refused([write_csv(tmp_path / "a.csv", t[keep], F[keep])], out, capsys)
    assert (out / "old.txt").read_text() == "earlier result"
    assert sorted(p.name for p in out.iterdir()) == ["old.txt"]


@pytest.fixture(scope="module")
def layout_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "flight"
    write_layout_bag(path, duration=3.0)
    return path


def test_missing_topic(layout_bag, tmp_path, capsys):
    err = run_refused([layout_bag], tmp_path / "out", capsys)
    assert "/hexsep/wrench_obse" in err and "not in the bag" in err and "/uav/wrench" in err


def test_wrong_message_type(layout_bag, tmp_path, capsys):
    err = run_refused([layout_bag, "--map", "F_obse=/mavros/odom"], tmp_path / "out", capsys)
    assert "nav_msgs/msg/Odometry" in err and "WrenchStamped" in err


def _bag_with_stamps(path, stamps, values):
    with BagWriter(path) as bag:
        for k, (s, v) in enumerate(zip(stamps, values, strict=True)):
            # Record times increase; the header stamps are what the reader checks.
            bag.write("/hexsep/wrench_obse", EPOCH + k * 5_000_000, bag.store.types[
                "geometry_msgs/msg/WrenchStamped"](header=bag.header(int(s), "base_link"),
                                                   wrench=_wrench(bag, v)))
    return path


def _wrench(bag, v):
    t = bag.store.types
    V = t["geometry_msgs/msg/Vector3"]
    return t["geometry_msgs/msg/Wrench"](force=V(*map(float, v)), torque=V(0.0, 0.0, 0.0))


@pytest.mark.parametrize("what", ["non-monotonic", "duplicate", "NaN"])
def test_bad_bag_samples(tmp_path, capsys, what):
    stamps = EPOCH + np.arange(400) * 5_000_000
    values = flight(np.arange(400) * 0.005)
    if what == "duplicate":
        stamps[300] = stamps[299]
    elif what == "non-monotonic":
        stamps[300] = stamps[290]
    else:
        values[300, 0] = np.nan
    path = _bag_with_stamps(tmp_path / "b", stamps, values)
    err = run_refused([path], tmp_path / "out", capsys)
    assert what in err and "wrench_obse" in err and "t = " in err


def test_not_a_bag(tmp_path, good_csv, capsys):
    path = write_csv(tmp_path / "a.csv", *good_csv)
    err = run_refused([path, "--format", "rosbag"], tmp_path / "out", capsys)
    assert "not a readable ROS bag" in err


def test_config_error_from_the_api(tmp_path):
    with pytest.raises(ConfigError, match="cannot tell its format"):
        separate_log(tmp_path / "log.xyz", out=tmp_path / "out")
    with pytest.raises(ConfigError, match="--bag-out writes a bag for a bag input only"):
        separate_log(tmp_path / "log.csv", out=tmp_path / "out", write_bag=True)


def test_fast_decoding_equals_the_librarys(tmp_path):
    """Chunks of fixed-layout messages are decoded with numpy; rosbags' own deserializer is
    the reference, message by message."""
    from rosbags.highlevel import AnyReader

    from hexsep.logs.rosbag_log import _decode_fast, _decode_generic, typestore

    rng = np.random.default_rng(5)
    path = tmp_path / "b"
    with BagWriter(path) as bag:
        t = bag.store.types
        V = t["geometry_msgs/msg/Vector3"]
        for k in range(50):
            stamp = EPOCH + k * 7_000_001
            a, b = rng.standard_normal(3), rng.standard_normal(3)
            bag.wrench("/w", stamp, a, b, frame_id="sensor_frame")
            bag.pose("/p", stamp, a, b.tolist() + [0.5])
            bag.array("/a", stamp, rng.standard_normal(4))
            bag.write("/tw", stamp, t["geometry_msgs/msg/TwistStamped"](
                header=bag.header(stamp, "fcu"),
                twist=t["geometry_msgs/msg/Twist"](linear=V(*a), angular=V(*b))))
            bag.write("/od", stamp, _odometry(bag, stamp, a, b))
    fields = {"/w": [("F_obse", "geometry_msgs/msg/WrenchStamped"),
                     ("F_inte", "geometry_msgs/msg/WrenchStamped")],
              "/p": [("pose", "geometry_msgs/msg/PoseStamped")],
              "/a": [("rotor_speeds", "std_msgs/msg/Float64MultiArray")],
              "/tw": [("twist", "geometry_msgs/msg/TwistStamped")],
              "/od": [("twist", "nav_msgs/msg/Odometry")]}
    with AnyReader([path], default_typestore=typestore()) as reader:
        chunks = {}
        for connection, record_time, raw in reader.messages():
            times, raws = chunks.setdefault(connection.topic, ([], []))
            times.append(record_time)
            raws.append(bytes(raw))
        for topic, (times, raws) in chunks.items():
            msgtype = fields[topic][0][1]
            generic = _decode_generic(reader, msgtype, fields[topic], times, raws)
            fast = _decode_fast(msgtype, fields[topic], times, raws, generic)
            assert fast is not None, topic
            np.testing.assert_array_equal(fast[0], generic[0])
            assert fast[1].keys() == generic[1].keys()
            for name in generic[1]:
                np.testing.assert_array_equal(fast[1][name], generic[1][name], err_msg=name)


def test_slow_telemetry_is_held_not_refused(tmp_path, good_csv):
    """Power at 1 Hz next to a 20 Hz wrench: held between its samples, its gap reported."""
    _, F = good_csv
    path = tmp_path / "b"
    with BagWriter(path) as bag:
        for k, stamp in enumerate((EPOCH + np.arange(200) * 50_000_000).tolist()):
            bag.wrench("/hexsep/wrench_obse", stamp, F[k])
            if k % 20 == 0:
                bag.array("/hexsep/power", stamp, [100.0 + k])
    s = read_bag_log(path, sample_period=0.05, max_gap=0.5)
    assert s.sources["power"]["max_gap"] == pytest.approx(1.0)
    assert s.sources["F_obse"]["max_gap"] == pytest.approx(0.05)
    np.testing.assert_array_equal(s.series["power"][:, 0],
                                  100.0 + 20 * (np.arange(len(s.series["t"])) // 20))


def test_a_signal_that_stops_early_shortens_the_grid_unless_left_out(tmp_path, capsys):
    t = np.arange(0.0, 40.0, 0.05)
    F = flight(t)
    path = tmp_path / "b"
    with BagWriter(path) as bag:
        for k, stamp in enumerate((EPOCH + np.round(t * NS).astype(np.int64)).tolist()):
            bag.wrench("/hexsep/wrench_obse", stamp, F[k])
            if t[k] < 30.0:
                bag.pose("/hexsep/pose", stamp, (0.0, 4.5, 1.0), (1.0, 0.0, 0.0, 0.0))
    assert main(["separate", str(path), "--out", str(tmp_path / "o1"), "--quiet", "--no-plots",
                 "--method", "hover_baseline"]) == 0
    printed = capsys.readouterr().out
    assert "note: the signals overlap over [0.00, 29.95] s" in printed and "pose" in printed
    shortened = json.loads((tmp_path / "o1" / "summary.json").read_text())
    assert shortened["t_end"] == pytest.approx(29.95)
    assert main(["separate", str(path), "--out", str(tmp_path / "o2"), "--quiet", "--no-plots",
                 "--method", "hover_baseline", "--map", "pose=-"]) == 0
    assert "note:" not in capsys.readouterr().out
    summary = json.loads((tmp_path / "o2" / "summary.json").read_text())
    assert summary["t_end"] == pytest.approx(39.95) and "pose" not in summary["signals"]


# --- logs read whole or refused -------------------------------------------------------------

def _hexsep_csv(path, t, F, last="%.12g"):
    """Rows ``t,F_x,F_y,F_z`` each ending in a newline, as a writer leaves them."""
    lines = ["t [s],F_obse_x [N],F_obse_y [N],F_obse_z [N]"]
    lines += [",".join(f"{v:.12g}" for v in (tk, *Fk)) for tk, Fk in zip(t, F, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_csv_cut_inside_its_last_row_is_read_without_that_row_and_says_so(tmp_path):
    t = np.arange(0.0, 40.0, 0.05)
    F = flight(t)
    F[-1, 2] = 6.5e-06
    whole = _hexsep_csv(tmp_path / "whole.csv", t, F)
    text = whole.read_text()
    assert text.endswith("6.5e-06\n")
    cut = tmp_path / "cut.csv"
    cut.write_text(text[: -len("e-06\n")])  # the writer stopped inside the last cell: "6.5"
    log = read_csv_log(cut, sample_period=0.05, max_gap=0.5)
    # By hand: every row but the cut one, the last value read is the row before's.
    assert log.sources["F_obse"]["samples"] == len(t) - 1
    assert float(np.max(np.abs(log.series["F_obse"][:, 2]))) < 1.0  # never 6.5 N
    assert log.series["F_obse"][-1].tolist() == pytest.approx(F[-2].tolist(), abs=1e-11)
    assert len(log.notes) == 1 and "does not end in a newline" in log.notes[0]
    assert "dropped" in log.notes[0] and f"row {len(t) + 1}" in log.notes[0]
    assert read_csv_log(whole, sample_period=0.05, max_gap=0.5).notes == []


@pytest.mark.parametrize("cell, said", [("inf", "an infinite value (inf)"),
                                        ("-inf", "an infinite value (-inf)"),
                                        ("nan", "a NaN or empty value")])
def test_a_non_finite_cell_is_named_as_what_it_is_with_its_column(tmp_path, cell, said):
    t = np.arange(0.0, 40.0, 0.05)
    path = _hexsep_csv(tmp_path / "f.csv", t, flight(t))
    lines = path.read_text().splitlines()
    cells = lines[700].split(",")
    cells[2] = cell  # row 701 of the file (the header is row 1), column F_obse_y
    lines[700] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as e:
        read_csv_log(path, sample_period=0.05, max_gap=0.5)
    assert said in str(e.value) and "row 701" in str(e.value)
    assert "column 'F_obse_y'" in str(e.value)


def test_a_text_cell_is_named_by_its_column_and_the_row_the_nan_message_counts(tmp_path):
    t = np.arange(0.0, 40.0, 0.05)
    path = _hexsep_csv(tmp_path / "f.csv", t, flight(t))
    lines = path.read_text().splitlines()
    cells = lines[700].split(",")
    cells[3] = "abc"
    lines[700] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as e:
        read_csv_log(path, sample_period=0.05, max_gap=0.5)
    assert "'abc' at row 701, column 'F_obse_z'" in str(e.value)


def test_list_valued_cells_are_read_as_arrays(tmp_path):
    t = np.arange(0.0, 40.0, 0.05)
    F = flight(t)
    truth = F + 1.0
    rows = ["t,F_obse,F_inte"] + [
        f'{tk:.12g},"[{Fk[0]:.12g}, {Fk[1]:.12g}, {Fk[2]:.12g}]",'
        f'"[{Gk[0]:.12g}, {Gk[1]:.12g}, {Gk[2]:.12g}]"' for tk, Fk, Gk in zip(t, F, truth,
                                                                            strict=True)]
    (tmp_path / "lists.csv").write_text("\n".join(rows) + "\n")
    log = read_csv_log(tmp_path / "lists.csv", sample_period=0.05, max_gap=0.5)
    # By hand: the grid is the rows' own times, so each sample is its row's list.
    np.testing.assert_allclose(log.series["F_obse"], F, rtol=0, atol=1e-11)
    np.testing.assert_allclose(log.series["F_inte"], truth, rtol=0, atol=1e-11)
    assert log.sources["F_obse"]["source"] == ["F_obse[0]", "F_obse[1]", "F_obse[2]"]


def _small_ulog(path, topics=("hexsep_wrench_obse",), messages=True):
    from hexsep.logs.ulog_log import ULogWriter

    t = np.arange(0.0, 40.0, 0.05)
    writer = ULogWriter(path)
    for name in topics:
        topic = writer.add_topic(name, [("double[3]", "force")])
        if messages:
            writer.add(topic, np.arange(len(t)) * 50_000, {"force": flight(t) * [1, -1, -1]})
    writer.close()
    return path


def test_a_ulog_cut_inside_a_message_is_noted_with_how_much(tmp_path):
    from hexsep.logs.ulog_log import read_ulog

    whole = _small_ulog(tmp_path / "whole.ulg")
    data = whole.read_bytes()
    message = 3 + 2 + 8 + 24  # header, msg_id, timestamp, three doubles
    (tmp_path / "cut.ulg").write_bytes(data[: len(data) - 10])  # 10 bytes of the last one
    log = read_ulog(tmp_path / "cut.ulg", sample_period=0.05, max_gap=0.5)
    assert log.sources["F_obse"]["samples"] == 799  # the last, cut message is not read
    assert len(log.notes) == 1 and "ends inside a message" in log.notes[0]
    assert f"at byte {len(data) - message}, 10 bytes short" in log.notes[0]
    assert read_ulog(whole, sample_period=0.05, max_gap=0.5).notes == []


def test_a_ulog_topic_without_messages_says_so(tmp_path):
    from hexsep.logs.ulog_log import read_ulog

    path = _small_ulog(tmp_path / "empty.ulg", messages=False)
    with pytest.raises(ConfigError, match="'hexsep_wrench_obse' is declared in the log "
                                          "empty.ulg but has no messages"):
        read_ulog(path, sample_period=0.05, max_gap=0.5)


def test_a_px4_log_without_an_observer_says_px4_logs_no_wrench_estimate(tmp_path):
    from hexsep.logs.ulog_log import read_ulog

    px4 = Path("/work/shared/data/px4/sample.ulg")
    path = px4 if px4.is_file() else _small_ulog(tmp_path / "px4.ulg",
                                                 topics=("vehicle_attitude",))
    with pytest.raises(ConfigError) as e:
        read_ulog(path, sample_period=0.05, max_gap=0.5)
    message = str(e.value)
    assert "PX4 logs no external-wrench estimate" in message
    assert "F_obse" in message and "--map F_obse=TOPIC.FIELD" in message


def test_a_log_is_separated_with_the_loops_default_method_first():
    """What `hexsep separate` prints first is what a scenario naming no method runs in the
    loop (the thesis's method was first, though no default scenario runs it)."""
    from hexsep.logs import default_methods
    from hexsep.scenario import Scenario

    methods = default_methods()
    assert methods[0] == Scenario().separation.method != "thesis"
    assert methods[-1] == "hover_baseline" and len(set(methods)) == len(methods)
