"""Time, units, CSV dialects and frames of real logs (docs/logs.md "Conventions"): each log
is written by hand in a foreign convention and must give what the plain log gives, or be
refused in one line naming the fix."""

import json
import math
from decimal import Decimal

import numpy as np
import pytest

from hexsep.cli import main
from hexsep.logs.bag_writer import BagWriter
from tests.test_logs import EPOCH, flight

T = np.arange(0.0, 40.0, 0.05)  # 20 Hz, on the separation grid
F = flight(T)


def write(path, header, rows, *, sep=",", fmt=lambda v: repr(float(v)), bom=False):
    lines = [sep.join(header)] + [sep.join(fmt(v) if not isinstance(v, str) else v
                                           for v in row) for row in rows]
    path.write_text(("\ufeff" if bom else "") + "\n".join(lines) + "\n", encoding="utf-8")
    return path


def separate(log, out, *extra):
    return main(["separate", str(log), "--out", str(out), "--quiet", "--no-plots",
                 "--method", "hover_baseline", "lever_arm", *map(str, extra)])


def read_out(out):
    """(t as exact decimals, F_obse columns) of separated.csv, parsed by hand."""
    lines = (out / "separated.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    t = [Decimal(r[0]) for r in rows]
    cols = [header.index(f"F_obse_{a} [N]") for a in "xyz"]
    return t, np.array([[float(r[c]) for c in cols] for r in rows]), json.loads(
        (out / "summary.json").read_text())


def one_error(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: "), err
    return err


def assert_plain(out):
    """The separated grid holds the log's own samples at t = k * 50 ms, exactly."""
    t, F_out, summary = read_out(out)
    assert t == [Decimal(k) * Decimal("0.05") for k in range(len(T))]
    np.testing.assert_array_equal(F_out, F)
    return summary


# --- time ---------------------------------------------------------------------------------
@pytest.mark.parametrize("unit, scale", [("ms", 1000), ("us", 10**6), ("ns", 10**9)])
def test_epoch_times_are_exact_integer_nanoseconds(tmp_path, unit, scale, capsys):
    start = 1_700_000_000 * scale + 123 * scale // 1000  # an epoch with a fraction of a second
    stamps = [start + k * scale // 20 for k in range(len(T))]
    log = write(tmp_path / "epoch.csv", [f"time [{unit}]", "fx", "fy", "fz"],
                [[str(s), *f] for s, f in zip(stamps, F, strict=True)])
    assert separate(log, tmp_path / "out", "--map", "t=time", "--map", "F_obse=fx,fy,fz") == 0
    summary = assert_plain(tmp_path / "out")
    assert summary["time_zero_ns"] == start * (10**9 // scale)


def test_epoch_seconds_with_decimals_are_exact(tmp_path):
    rows = [[f"{1700000000 + k * 50 // 1000}.{k * 50 % 1000:03d}", *f] for k, f in enumerate(F)]
    log = write(tmp_path / "e.csv", ["t [s]", "F_obse_x [N]", "F_obse_y [N]", "F_obse_z [N]"],
                rows)
    assert separate(log, tmp_path / "out") == 0
    assert assert_plain(tmp_path / "out")["time_zero_ns"] == 1_700_000_000 * 10**9


def test_integer_times_without_a_unit_are_refused_naming_the_fix(tmp_path, capsys):
    rows = [[str(1_700_000_000_000_000 + k * 50_000), *f] for k, f in enumerate(F)]
    log = write(tmp_path / "us.csv", ["t", "F_obse_x", "F_obse_y", "F_obse_z"], rows)
    assert separate(log, tmp_path / "out") == 2
    line = one_error(capsys)
    assert "no unit" in line and "--time-unit" in line
    assert separate(log, tmp_path / "out", "--time-unit", "us") == 0
    assert_plain(tmp_path / "out")


def test_microseconds_read_as_seconds_are_refused_not_allocated(tmp_path, capsys):
    rows = [[f"{1e9 + k * 50_000:.1f}", *f] for k, f in enumerate(F)]  # us since boot, as s
    log = write(tmp_path / "boot.csv", ["t [s]", "F_obse_x", "F_obse_y", "F_obse_z"], rows)
    assert separate(log, tmp_path / "out") == 2
    assert "more than the week allowed" in one_error(capsys)


def test_out_of_order_rows_are_sorted_with_sort(tmp_path, capsys):
    rows = [[repr(float(t)), *f] for t, f in zip(T, F, strict=True)]
    rows[100], rows[101] = rows[101], rows[100]
    rows.insert(300, list(rows[299]))  # a repeated row
    log = write(tmp_path / "o.csv", ["t [s]", "F_obse_x", "F_obse_y", "F_obse_z"], rows)
    assert separate(log, tmp_path / "out") == 2
    assert "--sort" in one_error(capsys)
    assert separate(log, tmp_path / "out", "--sort") == 0
    summary = assert_plain(tmp_path / "out")
    assert summary["notes"] == ["--sort: 2 rows moved into time order, 1 rows with a repeated "
                                "time dropped (the first kept)"]


# --- dialects -----------------------------------------------------------------------------
def test_px4_array_headers_quotes_and_a_bom(tmp_path):
    log = write(tmp_path / "px4.csv", ['"timestamp [us]"', '"force[0]"', '"force[1]"',
                                       '"force[2]"'],
                [[str(k * 50_000), *f] for k, f in enumerate(F)], bom=True)
    assert separate(log, tmp_path / "out", "--map", "t=timestamp", "--map", "F_obse=force") == 0
    assert_plain(tmp_path / "out")


def test_semicolons_and_decimal_commas(tmp_path, capsys):
    def comma(v):
        return repr(float(v)).replace(".", ",")

    log = write(tmp_path / "de.csv", ["t [s]", "F_obse_x [N]", "F_obse_y [N]", "F_obse_z [N]"],
                [[comma(t), *map(comma, f)] for t, f in zip(T, F, strict=True)], sep=";")
    assert separate(log, tmp_path / "out") == 2
    assert "--delimiter ';'" in one_error(capsys)
    assert separate(log, tmp_path / "out", "--delimiter", ";") == 2
    assert "--decimal ','" in one_error(capsys)
    assert separate(log, tmp_path / "out", "--delimiter", ";", "--decimal", ",") == 0
    assert_plain(tmp_path / "out")


def test_tab_separated(tmp_path):
    log = write(tmp_path / "tab.csv", ["t [s]", "F_obse_x [N]", "F_obse_y [N]", "F_obse_z [N]"],
                [[repr(float(t)), *f] for t, f in zip(T, F, strict=True)], sep="\t")
    assert separate(log, tmp_path / "out", "--delimiter", "tab") == 0
    assert_plain(tmp_path / "out")


# --- frames -------------------------------------------------------------------------------
def test_frd_forces_are_converted_to_flu(tmp_path):
    frd = F * np.array([1.0, -1.0, -1.0])  # the same forces in PX4's FRD body frame
    log = write(tmp_path / "frd.csv", ["t [s]", "F_obse_x [N]", "F_obse_y [N]", "F_obse_z [N]"],
                [[repr(float(t)), *f] for t, f in zip(T, frd, strict=True)])
    assert separate(log, tmp_path / "out", "--frame", "frd") == 0
    assert_plain(tmp_path / "out")


def _bag(path, frame_ids=("base_link", "world"), pose=(1.0, 2.0, 3.0), zero_from=None):
    with BagWriter(path) as bag:
        for k, f in enumerate(F):
            stamp = EPOCH + k * 50_000_000
            header = 0 if zero_from is not None and k >= zero_from else stamp
            t = bag.store.types
            V = t["geometry_msgs/msg/Vector3"]
            bag.write("/hexsep/wrench_obse", stamp, t["geometry_msgs/msg/WrenchStamped"](
                header=bag.header(header, frame_ids[0]), wrench=t["geometry_msgs/msg/Wrench"](
                    force=V(*map(float, f)), torque=V(0.0, 0.0, 0.0))))
            bag.pose("/hexsep/pose", stamp, pose, (1.0, 0.0, 0.0, 0.0), frame_id=frame_ids[1])
    return path


def test_a_bag_in_px4_frames_is_refused_unless_converted(tmp_path, capsys):
    bag = _bag(tmp_path / "px4", frame_ids=("base_link_frd", "odom_ned"))
    assert separate(bag, tmp_path / "out") == 2
    assert "--frame frd" in one_error(capsys)
    assert separate(bag, tmp_path / "out", "--frame", "frd") == 2
    assert "--world ned" in one_error(capsys)
    assert separate(bag, tmp_path / "out", "--frame", "frd", "--world", "ned") == 0
    lines = (tmp_path / "out" / "separated.csv").read_text().splitlines()
    header = lines[0].split(",")
    row = dict(zip(header, lines[1].split(","), strict=True))
    # NED (1, 2, 3) is ENU (2, 1, -3); the identity attitude NED-FRD is ENU-FLU yaw 90 deg.
    assert [float(row[f"p_WB_{a} [m]"]) for a in "xyz"] == [2.0, 1.0, -3.0]
    assert [float(row[f"rpy_WB_{a} [rad]"]) for a in ("roll", "pitch", "yaw")] == \
        pytest.approx([0.0, 0.0, np.pi / 2], abs=1e-12)
    assert float(row["F_obse_y [N]"]) == -F[0, 1]


def test_a_zero_header_stamp_falls_back_to_the_record_time(tmp_path):
    bag = _bag(tmp_path / "zero", zero_from=400)
    assert separate(bag, tmp_path / "out") == 0
    summary = assert_plain(tmp_path / "out")
    assert summary["notes"] == [f"topic /hexsep/wrench_obse: {len(F) - 400} messages with a "
                                "zero header stamp took their record time"]


def test_px4_vehicle_odometry_in_a_ros2_bag(tmp_path):
    path = tmp_path / "px4odom"
    with BagWriter(path) as bag:
        t = bag.store.types
        V = t["geometry_msgs/msg/Vector3"]
        for k, f in enumerate(F):
            stamp = EPOCH + k * 50_000_000
            bag.write("/hexsep/wrench_obse", stamp, t["geometry_msgs/msg/WrenchStamped"](
                header=bag.header(stamp, "base_link_frd"), wrench=t["geometry_msgs/msg/Wrench"](
                    force=V(*map(float, f * [1, -1, -1])), torque=V(0.0, 0.0, 0.0))))
            bag.write("/fmu/out/vehicle_odometry", stamp, t["px4_msgs/msg/VehicleOdometry"](
                timestamp=k * 50_000, timestamp_sample=k * 50_000, pose_frame=1,
                position=np.array([1.0, 2.0, 3.0], np.float32),
                q=np.array([1.0, 0.0, 0.0, 0.0], np.float32), velocity_frame=3,
                velocity=np.array([1.0, 2.0, 3.0], np.float32),
                angular_velocity=np.array([0.5, 0.25, 0.125], np.float32),
                position_variance=np.zeros(3, np.float32),
                orientation_variance=np.zeros(3, np.float32),
                velocity_variance=np.zeros(3, np.float32), reset_counter=0, quality=0))
    assert separate(path, tmp_path / "out", "--frame", "frd", "--map",
                    "pose=/fmu/out/vehicle_odometry", "--map",
                    "twist=/fmu/out/vehicle_odometry") == 0
    assert_plain(tmp_path / "out")  # the FRD wrench back in FLU
    lines = (tmp_path / "out" / "separated.csv").read_text().splitlines()
    row = dict(zip(lines[0].split(","), lines[5].split(","), strict=True))
    def get(name, parts="xyz"):
        return [float(row[f"{name}_{a} [{u}]"]) for a, u in parts]
    assert get("p_WB", [(a, "m") for a in "xyz"]) == [2.0, 1.0, -3.0]  # NED -> ENU
    assert get("v_B", [(a, "m/s") for a in "xyz"]) == [1.0, -2.0, -3.0]  # FRD -> FLU, once
    assert get("w_B", [(a, "rad/s") for a in "xyz"]) == [0.5, -0.25, -0.125]
    assert get("rpy_WB", [(a, "rad") for a in ("roll", "pitch", "yaw")]) == pytest.approx(
        [0.0, 0.0, np.pi / 2], abs=1e-12)


def test_a_ulog_is_recognised_and_not_read_as_csv(tmp_path, capsys):
    from hexsep.logs.ulog_log import ULogWriter

    writer = ULogWriter(tmp_path / "flight.ulg")
    topic = writer.add_topic("hexsep_wrench_obse", [("double[3]", "force")])
    writer.add(topic, np.arange(len(T)) * 50_000, {"force": F * [1, -1, -1]})  # FRD
    writer.close()
    assert separate(tmp_path / "flight.ulg", tmp_path / "out") == 0
    assert_plain(tmp_path / "out")
    assert separate(tmp_path / "flight.ulg", tmp_path / "out2", "--format", "csv") == 2
    assert "a PX4 ULog file, not a CSV; give --format ulog" in one_error(capsys)


def test_a_bag_with_messages_out_of_order_is_sorted_with_sort(tmp_path, capsys):
    order = list(range(len(F)))
    order[200], order[201] = 201, 200  # recorded in the wrong order
    with BagWriter(tmp_path / "o") as bag:
        t = bag.store.types
        V = t["geometry_msgs/msg/Vector3"]
        for j, k in enumerate(order):
            stamp = EPOCH + k * 50_000_000
            bag.write("/hexsep/wrench_obse", EPOCH + j * 50_000_000, t[
                "geometry_msgs/msg/WrenchStamped"](header=bag.header(stamp, "base_link"),
                                                   wrench=t["geometry_msgs/msg/Wrench"](
                    force=V(*map(float, F[k])), torque=V(0.0, 0.0, 0.0))))
    assert separate(tmp_path / "o", tmp_path / "out") == 2
    assert "--sort" in one_error(capsys)
    assert separate(tmp_path / "o", tmp_path / "out", "--sort") == 0
    summary = assert_plain(tmp_path / "out")
    assert summary["notes"] == [f"--sort: {name} (topic /hexsep/wrench_obse): 2 messages "
                                "moved into time order, 0 with a repeated stamp dropped"
                                for name in ("F_obse", "tau_obse")]


def test_a_px4_ulog_with_esc_status_attitude_and_local_position(tmp_path):
    from hexsep.logs.ulog_log import ULogWriter

    us = np.arange(len(T)) * 50_000 + 5_000_000  # PX4's boot clock
    writer = ULogWriter(tmp_path / "px4.ulg")
    wrench = writer.add_topic("my_wrench", [("float[3]", "f")])
    writer.add(wrench, us, {"f": F * [1, -1, -1]})
    writer.add_type("esc_report", [("int32_t", "esc_rpm"), ("float", "esc_voltage")])
    esc = writer.add_topic("esc_status", [("uint8_t", "esc_count"), ("esc_report[8]", "esc")])
    reports = np.zeros((len(T), 8), dtype=[("esc_rpm", "<i4"), ("esc_voltage", "<f4")])
    reports["esc_rpm"] = 6000
    writer.add(esc, us, {"esc_count": 6, "esc": reports})
    # PX4's attitude: heading east (yaw +90 deg about NED down), nose 30 deg up (pitch about
    # FRD y): q = q_z(90 deg) q_y(30 deg), the Hamilton product written out by hand.
    c45, s45 = math.cos(math.pi / 4), math.sin(math.pi / 4)
    c15, s15 = math.cos(math.pi / 12), math.sin(math.pi / 12)
    attitude = writer.add_topic("vehicle_attitude", [("float[4]", "q")])
    writer.add(attitude, us, {"q": (c45 * c15, -s45 * s15, c45 * s15, s45 * c15)})
    position = writer.add_topic("vehicle_local_position", [
        ("float", "x"), ("float", "y"), ("float", "z"), ("float", "vx"), ("float", "vy"),
        ("float", "vz")])
    writer.add(position, us, {"x": 1.0, "y": 2.0, "z": -3.0, "vx": 0.5, "vy": 1.0, "vz": 0.0})
    writer.close()
    assert separate(tmp_path / "px4.ulg", tmp_path / "out", "--map", "F_obse=my_wrench.f") == 0
    t, F_out, summary = read_out(tmp_path / "out")
    np.testing.assert_allclose(F_out, F.astype(np.float32).astype(float), rtol=0, atol=0)
    lines = (tmp_path / "out" / "separated.csv").read_text().splitlines()
    row = dict(zip(lines[0].split(","), lines[3].split(","), strict=True))
    # 6000 rpm is 200 pi rad/s; NED (1, 2, -3) is ENU (2, 1, 3).
    assert float(row["rotor_speeds_1 [rad/s]"]) == pytest.approx(200 * np.pi, rel=1e-12)
    assert [float(row[f"p_WB_{a} [m]"]) for a in "xyz"] == [2.0, 1.0, 3.0]
    # The body's axes in NED, by hand: forward (0, cos 30, -sin 30) (east and up), right
    # (-1, 0, 0) (south), down (0, sin 30, cos 30). The NED velocity (0.5, 1, 0) is then
    # (0.866, -0.5, 0.5) FRD, i.e. (0.866, 0.5, -0.5) FLU; in ENU/FLU the body heads east
    # (yaw 0) with its nose up (pitch -30 deg: a positive pitch about FLU y lowers the nose).
    np.testing.assert_allclose([float(row[f"v_B_{a} [m/s]"]) for a in "xyz"],
                               [math.cos(math.pi / 6), 0.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(
        [float(row[f"rpy_WB_{a} [rad]"]) for a in ("roll", "pitch", "yaw")],
        [0.0, -math.pi / 6, 0.0], atol=1e-6)
    assert summary["signals"]["rotor_speeds"]["source"] == "esc_status.esc[i].esc_rpm"


def test_time_order_sorts_stably_and_keeps_the_first_of_a_repeated_stamp():
    from hexsep.logs.resample import time_order

    stamps = np.array([30, 10, 20, 10, 40, 40])
    keep, moved, dropped = time_order(stamps)
    # By hand: sorted stably 10 (index 1), 10 (3), 20 (2), 30 (0), 40 (4), 40 (5); the first
    # of each repeated stamp kept.
    assert keep.tolist() == [1, 2, 0, 4]
    assert (moved, dropped) == (3, 2)  # positions 0, 1 and 3 of the order are not their own
