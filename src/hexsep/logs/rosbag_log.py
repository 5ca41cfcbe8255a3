"""ROS 2 and ROS 1 bags, read with the pure-Python ``rosbags`` library (no ROS installation).

Each mapped topic is streamed once, message by message, in the bag's time order; every sample
goes straight into a :class:`StreamingHold` that keeps only the separation-rate grid rows. A
message's time is its ``header.stamp`` (the measurement time) when its type has a header,
else the bag's record time. Forces and twists are taken as expressed in the body frame B; a
pose's orientation becomes roll-pitch-yaw after resampling (the quaternion is held).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hexsep.errors import ConfigError
from hexsep.logs.fields import LEAVE_OUT, TOPIC_FIELDS, WRENCH, parse_map
from hexsep.logs.resample import NS, StreamingHold, common_grid, time_order, to_ns
from hexsep.logs.signals import LogSignals, check_gaps, check_length

PROGRESS_EVERY = 20_000  # messages between progress-bar updates
CHUNK = 4096  # messages of one topic decoded together


VEHICLE_ODOMETRY = "px4_msgs/msg/VehicleOdometry"
VEHICLE_ODOMETRY_MSG = """
uint64 timestamp
uint64 timestamp_sample
uint8 pose_frame
float32[3] position
float32[4] q
uint8 velocity_frame
float32[3] velocity
float32[3] angular_velocity
float32[3] position_variance
float32[3] orientation_variance
float32[3] velocity_variance
uint8 reset_counter
int8 quality
"""
"""PX4's ``VehicleOdometry`` (px4_msgs, PX4 v1.14+; constants left out), for bags that do not
carry its definition."""


def typestore():
    """The message definitions used when a bag does not carry its own (ROS 2 Humble's, and
    px4_msgs' VehicleOdometry)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(VEHICLE_ODOMETRY_MSG, VEHICLE_ODOMETRY))
    return store


def _px4_pose(m) -> tuple[float, ...]:
    """VehicleOdometry's pose (NED position, q NED<-FRD) as ENU position and FLU->ENU
    quaternion (w, x, y, z)."""
    from hexsep.logs.frames import FRD_TO_FLU, NED_TO_ENU, quaternion_from_rotation

    if m.pose_frame != 1:
        raise ConfigError(f"pose: {VEHICLE_ODOMETRY} with pose_frame {m.pose_frame}; only 1 "
                          "(NED) is converted")
    R = _rotation(np.asarray(m.q, dtype=float))
    q = quaternion_from_rotation(NED_TO_ENU @ R @ FRD_TO_FLU.T)
    return (*(NED_TO_ENU @ np.asarray(m.position, dtype=float)), *q)


def _rotation(q) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _px4_velocity(m) -> tuple[float, float, float]:
    """VehicleOdometry's velocity as v_B in FLU (NED world velocity rotated into the body)."""
    from hexsep.logs.frames import FRD_TO_FLU

    v = np.asarray(m.velocity, dtype=float)
    if m.velocity_frame == 1:
        v = _rotation(np.asarray(m.q, dtype=float)).T @ v
    elif m.velocity_frame != 3:
        raise ConfigError(f"twist: {VEHICLE_ODOMETRY} with velocity_frame {m.velocity_frame}; "
                          "1 (NED) and 3 (body FRD) are converted")
    return tuple(FRD_TO_FLU @ v)


def _px4_rate(m) -> tuple[float, float, float]:
    from hexsep.logs.frames import FRD_TO_FLU

    return tuple(FRD_TO_FLU @ np.asarray(m.angular_velocity, dtype=float))


CONVERTED_TYPES = {VEHICLE_ODOMETRY}
"""Message types whose frames are fixed by their definition (PX4's NED / FRD) and converted
to ENU / FLU by the reader; ``--frame`` / ``--world`` do not apply to them."""


def _vector(v) -> tuple[float, float, float]:
    return (v.x, v.y, v.z)


def _pose(p) -> tuple[float, ...]:
    o = p.orientation
    return (*_vector(p.position), o.w, o.x, o.y, o.z)


def _power(m) -> tuple[float]:
    # sensor_msgs/BatteryState: current is negative when discharging.
    return (abs(m.voltage * m.current),)


_EXTRACTORS = {
    # (field, msgtype) -> {series: (width or None, message -> values)}
    ("F_obse", WRENCH): {"F_obse": (3, lambda m: _vector(m.wrench.force)),
                         "tau_obse": (3, lambda m: _vector(m.wrench.torque))},
    ("F_inte", WRENCH): {"F_inte": (3, lambda m: _vector(m.wrench.force))},
    ("pose", "geometry_msgs/msg/PoseStamped"): {"pose": (7, lambda m: _pose(m.pose))},
    ("pose", "nav_msgs/msg/Odometry"): {"pose": (7, lambda m: _pose(m.pose.pose))},
    ("twist", "geometry_msgs/msg/TwistStamped"): {
        "v_B": (3, lambda m: _vector(m.twist.linear)),
        "w_B": (3, lambda m: _vector(m.twist.angular))},
    ("twist", "nav_msgs/msg/Odometry"): {
        "v_B": (3, lambda m: _vector(m.twist.twist.linear)),
        "w_B": (3, lambda m: _vector(m.twist.twist.angular))},
    ("power", "sensor_msgs/msg/BatteryState"): {"power": (1, _power)},
    ("pose", VEHICLE_ODOMETRY): {"pose": (7, _px4_pose)},
    ("twist", VEHICLE_ODOMETRY): {"v_B": (3, _px4_velocity), "w_B": (3, _px4_rate)},
}
for _field in ("rotor_speeds", "power"):
    for _type in ("std_msgs/msg/Float64MultiArray", "std_msgs/msg/Float32MultiArray"):
        _EXTRACTORS[(_field, _type)] = {_field: (None, lambda m: m.data)}
_EXTRACTORS[("rotor_speeds", "sensor_msgs/msg/JointState")] = {
    "rotor_speeds": (None, lambda m: m.velocity)}


PoseStamped, TwistStamped, Odometry = ("geometry_msgs/msg/PoseStamped",
                                      "geometry_msgs/msg/TwistStamped", "nav_msgs/msg/Odometry")
F64_ARRAY = "std_msgs/msg/Float64MultiArray"
_FAST = {
    # (field, msgtype) -> (float64 values at the message's end, or None: the array's length;
    #                      {series: their columns})
    ("F_obse", WRENCH): (6, {"F_obse": [0, 1, 2], "tau_obse": [3, 4, 5]}),
    ("F_inte", WRENCH): (6, {"F_inte": [0, 1, 2]}),
    ("pose", PoseStamped): (7, {"pose": [0, 1, 2, 6, 3, 4, 5]}),  # (x, y, z, w) quaternion
    ("twist", TwistStamped): (6, {"v_B": [0, 1, 2], "w_B": [3, 4, 5]}),
    ("twist", Odometry): (42, {"v_B": [0, 1, 2], "w_B": [3, 4, 5]}),  # then 36 covariances
    ("rotor_speeds", F64_ARRAY): (None, {"rotor_speeds": None}),
    ("power", F64_ARRAY): (None, {"power": None}),
}
"""Fixed layouts of little-endian CDR messages: the header stamp right after the 4-byte
encapsulation header, the float64 payload at the end. Used only for chunks of messages of
equal length, and checked against the library's own decoding of two messages per chunk."""


def _decode_generic(reader, msgtype: str, fields, record_times, raws):
    stamps, values = [], {}
    for record_time, raw in zip(record_times, raws, strict=True):
        message = reader.deserialize(raw, msgtype)
        stamps.append(_stamp(message, record_time))
        for field, _ in fields:
            for name, (_, extract) in _EXTRACTORS[(field, msgtype)].items():
                values.setdefault(name, []).append(extract(message))
    widths = {name: len(v[0]) for name, v in values.items()}
    for name, rows in values.items():
        if any(len(r) != widths[name] for r in rows):
            raise ConfigError(f"{name}: messages of different lengths on one topic")
    return (np.array(stamps, dtype=np.int64),
            {name: np.array(rows, dtype=float).reshape(len(stamps), -1)
             for name, rows in values.items()})


def _decode_fast(msgtype: str, fields, record_times, raws, reference):
    """The chunk decoded with numpy from the fixed layout, or None if it does not apply."""
    layouts = [_FAST.get((field, msgtype)) for field, _ in fields]
    length = len(raws[0])
    if None in layouts or len(set(map(len, raws))) != 1:
        return None
    table = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), length)
    if np.any(table[:, 0] != 0) or np.any(table[:, 1] != 1):  # not little-endian CDR
        return None
    if msgtype == F64_ARRAY:
        stamps = np.array(record_times, dtype=np.int64)
    else:
        words = np.ascontiguousarray(table[:, 4:12])
        stamps = (words[:, :4].copy().view("<i4")[:, 0].astype(np.int64) * NS
                  + words[:, 4:].copy().view("<u4")[:, 0])
        zero = stamps == 0
        if zero.any():  # a stamp never filled in: the record time, as _stamp
            stamps[zero] = np.asarray(record_times, dtype=np.int64)[zero]
    values = {}
    for (tail, columns) in layouts:
        count = tail if tail is not None else reference[1][next(iter(columns))].shape[1]
        if 8 * count + 12 > length:
            return None
        payload = np.ascontiguousarray(table[:, length - 8 * count:]).view("<f8")
        for name, cols in columns.items():
            values[name] = payload if cols is None else payload[:, cols]
    return stamps, values


def decode_chunk(reader, msgtype: str, fields, record_times: list, raws: list):
    """(stamps (n,) [ns], {series: values (n, width)}) of one topic's chunk of messages."""
    ends = [0, len(raws) - 1]
    reference = _decode_generic(reader, msgtype, fields, [record_times[k] for k in ends],
                                [raws[k] for k in ends])
    if reader.is2:
        fast = _decode_fast(msgtype, fields, record_times, raws, reference)
        if fast is not None and np.array_equal(fast[0][ends], reference[0]) and all(
                np.array_equal(fast[1][name][ends], rows) for name, rows in reference[1].items()):
            return fast
    return _decode_generic(reader, msgtype, fields, record_times, raws)


def _zero_header(msgtype: str, raws: list) -> np.ndarray:
    """Which messages of a chunk carry a zero header stamp (CDR: bytes 4..12 zero)."""
    if msgtype in (F64_ARRAY, "std_msgs/msg/Float32MultiArray"):
        return np.zeros(len(raws), dtype=bool)
    return np.array([len(r) >= 12 and not any(r[4:12]) for r in raws], dtype=bool)


def rpy_from_quaternions(q: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw [rad] (n, 3) of quaternions (w, x, y, z) (n, 4), not necessarily unit,
    as :func:`hexsep.physics.kinematics.rpy_from_rotation` of their rotation matrices."""
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.column_stack([
        np.arctan2(2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
        np.arcsin(np.clip(-2 * (x * z - w * y), -1.0, 1.0)),
        np.arctan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z)),
    ])


def _stamp(message, record_time: int) -> int:
    """The header stamp; the record time when the type has no header or the stamp is zero
    (a driver that never filled it in)."""
    header = getattr(message, "header", None)
    if header is None:
        return record_time
    stamp = header.stamp.sec * NS + header.stamp.nanosec
    return stamp if stamp != 0 else record_time


def _zero_stamps(message) -> bool:
    header = getattr(message, "header", None)
    return header is not None and header.stamp.sec == 0 and header.stamp.nanosec == 0


def _open(path: Path):
    from rosbags.highlevel import AnyReader

    if not path.exists():
        raise ConfigError(f"log {path}: no such file or directory")
    try:
        reader = AnyReader([path], default_typestore=typestore())
        reader.open()
    except Exception as e:  # rosbags raises its own error classes for unreadable bags
        raise ConfigError(f"log {path}: not a readable ROS bag ({type(e).__name__}: {e})"
                          ) from None
    return reader


def _topics(reader, path: Path, mapping: dict[str, str]) -> dict[str, list[tuple[str, str]]]:
    """{topic: [(field, msgtype)]} of the fields found; ConfigError for a bad mapping."""
    topics = reader.topics
    chosen: dict[str, list[tuple[str, str]]] = {}
    for field, spec in TOPIC_FIELDS.items():
        topic = mapping.get(field, spec.default_topic)
        if topic == LEAVE_OUT:
            continue
        if topic not in topics:
            if spec.required or field in mapping:
                raise ConfigError(f"{field}: topic {topic!r} not in the bag {path.name} "
                                  f"(topics: {', '.join(sorted(topics))}); "
                                  f"name it with --map {field}=TOPIC")
            continue
        msgtype = topics[topic].msgtype
        if msgtype not in spec.msgtypes:
            raise ConfigError(f"{field}: topic {topic!r} has message type {msgtype}, "
                              f"expected {' or '.join(spec.msgtypes)}")
        if topics[topic].msgcount == 0:
            raise ConfigError(f"{field}: topic {topic!r} has no messages")
        chosen.setdefault(topic, []).append((field, msgtype))
    return chosen


def _first_message(reader, connections):
    for connection, record_time, raw in reader.messages(connections=connections):
        return reader.deserialize(raw, connection.msgtype), record_time
    return None, None


def _first_stamp(reader, connections) -> int:
    for connection, record_time, raw in reader.messages(connections=connections):
        return _stamp(reader.deserialize(raw, connection.msgtype), record_time)
    raise ConfigError("F_obse: topic has no messages")


def read_bag_log(
    path: str | Path, *, mapping: dict[str, str] | None = None, sample_period: float,
    max_gap: float, progress: bool = False, sort: bool = False,
) -> LogSignals:
    """Streams a bag's mapped topics onto the grid t_0 + k T_s (zero-order hold).

    A header stamp of zero falls back to the record time (counted in ``notes``). With
    ``sort`` each topic's samples are collected, put in time order and repeated stamps dropped
    (counted in ``notes``) before the hold: memory then grows with the message count.

    ``mapping`` {field: topic} overrides the default topics (hexsep's own, ``/hexsep/...``);
    optional fields whose topic is neither mapped nor present are left out. Raises ConfigError
    for a missing topic, a wrong message type, non-increasing or duplicate stamps, a NaN or a
    gap longer than ``max_gap`` [s].
    """
    path = Path(path)
    mapping = dict(mapping or {})
    parse_map([f"{k}={v}" for k, v in mapping.items()], TOPIC_FIELDS)
    reader = _open(path)
    bar = None
    try:
        chosen = _topics(reader, path, mapping)
        connections = {c.topic: [] for c in reader.connections}
        for c in reader.connections:
            connections[c.topic].append(c)
        wrench_topic = mapping.get("F_obse", TOPIC_FIELDS["F_obse"].default_topic)
        origin = _first_stamp(reader, connections[wrench_topic])
        period = to_ns(sample_period)
        capacity = int((reader.end_time - reader.start_time) / period) + 16
        holds: dict[str, StreamingHold] = {}
        hold_topics: dict[str, str] = {}
        frame_ids, zero_stamps = {}, {}
        for topic in chosen:
            message, _ = _first_message(reader, connections[topic])
            header = getattr(message, "header", None)
            frame_ids[topic] = getattr(header, "frame_id", None)
            zero_stamps[topic] = 0
        collected: dict[str, list] = {}
        wanted = [c for topic in chosen for c in connections[topic]]
        chosen_types = {topic: fields[0][1] for topic, fields in chosen.items()}
        total = sum(reader.topics[topic].msgcount for topic in chosen)
        buffers: dict[str, tuple[list, list]] = {topic: ([], []) for topic in chosen}

        def flush(topic: str) -> None:
            record_times, raws = buffers[topic]
            if not raws:
                return
            stamps, values = decode_chunk(reader, chosen_types[topic], chosen[topic],
                                          record_times, raws)
            recorded = np.asarray(record_times, dtype=np.int64)
            zero_stamps[topic] += int(np.count_nonzero(  # a zero stamp at record time 0 is 0
                (stamps == recorded) & (recorded != 0) & _zero_header(chosen_types[topic], raws)))
            for name, rows in values.items():
                if sort:
                    collected.setdefault(name, []).append((topic, stamps, rows))
                    continue
                if name not in holds:
                    holds[name] = StreamingHold(f"{name} (topic {topic})", rows.shape[1],
                                                origin=origin, period=period,
                                                capacity=capacity)
                    hold_topics[name] = topic
                holds[name].push_many(stamps, rows)
            record_times.clear()
            raws.clear()

        if progress:
            from tqdm import tqdm

            bar = tqdm(total=total, unit="msg", unit_scale=True, desc=path.name)
        done = 0
        for connection, record_time, raw in reader.messages(connections=wanted):
            record_times, raws = buffers[connection.topic]
            record_times.append(record_time)
            raws.append(raw)
            if len(raws) >= CHUNK:
                flush(connection.topic)
            done += 1
            if bar is not None and done % PROGRESS_EVERY == 0:
                bar.update(PROGRESS_EVERY)
        for topic in chosen:
            flush(topic)
        if bar is not None:
            bar.update(done - bar.n)
        notes = []
        for name, parts in collected.items():
            topic = parts[0][0]
            stamps = np.concatenate([p[1] for p in parts])
            rows = np.concatenate([p[2] for p in parts])
            keep, moved, dropped = time_order(stamps)
            if moved or dropped:
                notes.append(f"--sort: {name} (topic {topic}): {moved} messages moved into "
                             f"time order, {dropped} with a repeated stamp dropped")
            holds[name] = StreamingHold(f"{name} (topic {topic})", rows.shape[1], origin=origin,
                                        period=period, capacity=capacity)
            hold_topics[name] = topic
            holds[name].push_many(stamps[keep], rows[keep])
        for topic, count in zero_stamps.items():
            if count:
                notes.append(f"topic {topic}: {count} messages with a zero header stamp "
                             "took their record time")
    finally:
        if bar is not None:
            bar.close()
        reader.close()
    k0, n, grid_t = common_grid(holds, origin, period)
    series = {"t": grid_t}
    sources = {}
    for name, hold in holds.items():
        rows = hold.rows(k0, n)
        if name == "pose":
            series["p_WB"] = rows[:, :3]
            series["rpy_WB"] = rpy_from_quaternions(rows[:, 3:])
        else:
            series[name] = rows
        topic = hold_topics[name]
        sources[name] = {"source": topic, "msgtype": chosen_types[topic], **hold.figures(),
                         "frame_id": frame_ids.get(topic),
                         "converted": chosen_types[topic] in CONVERTED_TYPES}
    check_gaps(sources, max_gap)
    check_length(series, f"bag {path.name}")
    return LogSignals(path=str(path), format="rosbag", sample_period=sample_period,
                      time_zero=origin, grid_start=origin + k0 * period, series=series,
                      sources=sources, notes=notes)
