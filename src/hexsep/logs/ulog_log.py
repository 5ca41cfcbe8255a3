"""PX4 ULog flight logs (``.ulg``): read with ``pyulog`` (the PX4 project's own parser),
written by :class:`ULogWriter` (a small writer of ULog's definitions and data messages,
tested against pyulog's reader).

PX4 logs in NED (world) and FRD (body); the reader converts to hexsep's ENU and FLU
(:mod:`hexsep.logs.frames`), so the tool, along FLU +y, is along FRD -y. Times are the
messages' ``timestamp`` [us], kept as integer nanoseconds; t = 0 is the first observed-wrench
message.

Fields (``--map FIELD=TOPIC.FIELD``; a field prefix ``force`` means ``force[0..2]``):

============= ================================== =========================================
field         default                            gives
============= ================================== =========================================
F_obse        ``hexsep_wrench_obse.force``       F_obse (FRD) [N]; required
tau_obse      ``<F_obse topic>.torque``          tau_obse (FRD) [N m], where present
F_inte        ``hexsep_ft_sensor.force``         ground truth (FRD) [N]
rotor_speeds  ``hexsep_rotor_speeds.speed``      [rad/s]; else ``esc_status`` esc[i].esc_rpm
odometry      ``vehicle_odometry``               p_WB, attitude, v_B, w_B (NED/FRD); else
                                                 ``vehicle_attitude`` + ``vehicle_local_position``
power         ``hexsep_rotor_power.power``       per-rotor power [W]
============= ================================== =========================================
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hexsep.errors import ConfigError
from hexsep.logs.frames import FRD_TO_FLU, NED_TO_ENU, rpy_from_rotation
from hexsep.logs.resample import (
    StreamingHold,
    check_stamps,
    common_grid,
    time_order,
    to_ns,
)
from hexsep.logs.signals import LogSignals, check_gaps, check_length

MAGIC = b"ULog\x01\x12\x35"
US = 1_000  # ns per microsecond
RPM = 2.0 * np.pi / 60.0


@dataclass(frozen=True)
class ULogField:
    default: str | None
    width: int | None
    required: bool = False


ULOG_FIELDS: dict[str, ULogField] = {
    "F_obse": ULogField("hexsep_wrench_obse.force", 3, required=True),
    "tau_obse": ULogField(None, 3),
    "F_inte": ULogField("hexsep_ft_sensor.force", 3),
    "rotor_speeds": ULogField("hexsep_rotor_speeds.speed", None),
    "odometry": ULogField("vehicle_odometry", None),
    "power": ULogField("hexsep_rotor_power.power", None),
}
"""ULog fields: default ``topic.field`` sources (see module)."""

_TYPES = {"int8_t": "i1", "uint8_t": "u1", "int16_t": "<i2", "uint16_t": "<u2",
          "int32_t": "<i4", "uint32_t": "<u4", "int64_t": "<i8", "uint64_t": "<u8",
          "float": "<f4", "double": "<f8", "bool": "u1", "char": "S1"}


# Writing -----------------------------------------------------------------------------------
class ULogWriter:
    """Writes a ULog file: formats, subscriptions, then data messages in time order.

    ``add_topic(name, fields)`` with fields ``[(type, name)]`` (``("double[3]", "force")``,
    the ``uint64_t timestamp`` first is added) returns a topic id; ``add(topic, timestamps
    [us] (n,), {field: values (n,) or (n, k)})`` queues messages; ``close`` writes them all,
    merged in time order.
    """

    def __init__(self, path: str | Path, *, start_us: int = 0):
        self.path = Path(path)
        self.start_us = int(start_us)
        self._formats: list[tuple[str, list[tuple[str, str]]]] = []
        self._nested: dict[str, list[tuple[str, str]]] = {}
        self._queued: list[tuple[np.ndarray, np.ndarray]] = []

    def add_type(self, name: str, fields: list[tuple[str, str]]) -> None:
        """A nested type (PX4's ``esc_report``), usable as a field type of a topic."""
        self._nested[name] = list(fields)

    def add_topic(self, name: str, fields: list[tuple[str, str]]) -> int:
        self._formats.append((name, [("uint64_t", "timestamp"), *fields]))
        return len(self._formats) - 1

    def _dtype(self, fields) -> np.dtype:
        parts = []
        for kind, name in fields:
            base, _, count = kind.partition("[")
            shape = (int(count.rstrip("]")),) if count else ()
            kind_dtype = self._dtype(self._nested[base]) if base in self._nested else _TYPES[base]
            parts.append((name, kind_dtype, shape) if shape else (name, kind_dtype))
        return np.dtype(parts)

    def add(self, topic: int, timestamps, values: dict) -> None:
        name, fields = self._formats[topic]
        dtype = self._dtype(fields)
        timestamps = np.asarray(timestamps, dtype=np.uint64)
        rows = np.zeros(len(timestamps), dtype=dtype)
        rows["timestamp"] = timestamps
        for field, data in values.items():
            rows[field] = data
        size = dtype.itemsize + 2  # msg_id then the payload
        header = struct.pack("<HBH", size, ord("D"), topic)
        framed = np.empty((len(rows), 5 + dtype.itemsize), dtype=np.uint8)
        framed[:, :5] = np.frombuffer(header, dtype=np.uint8)
        framed[:, 5:] = rows.view(np.uint8).reshape(len(rows), dtype.itemsize)
        self._queued.append((timestamps, framed))

    @staticmethod
    def _message(kind: str, payload: bytes) -> bytes:
        return struct.pack("<HB", len(payload), ord(kind)) + payload

    def close(self) -> Path:
        out = bytearray(MAGIC + b"\x01" + struct.pack("<Q", self.start_us))
        out += self._message("B", bytes(16) + bytes(24))  # flag bits: none set
        for name, fields in [*self._nested.items(), *self._formats]:
            text = f"{name}:" + "".join(f"{kind} {field};" for kind, field in fields)
            out += self._message("F", text.encode())
        for topic, (name, _) in enumerate(self._formats):
            out += self._message("A", struct.pack("<BH", 0, topic) + name.encode())
        with open(self.path, "wb") as f:
            f.write(out)
            if self._queued:
                stamps = np.concatenate([t for t, _ in self._queued])
                order = np.argsort(stamps, kind="stable")
                blocks = [b for _, b in self._queued]
                offsets = np.cumsum([0] + [len(b) for b in blocks])
                for start in range(0, len(order), 65536):
                    chunk = order[start:start + 65536]
                    which = np.searchsorted(offsets, chunk, side="right") - 1
                    f.write(b"".join(blocks[w][i - offsets[w]].tobytes()
                                     for w, i in zip(which.tolist(), chunk.tolist(),
                                                     strict=True)))
        return self.path


def write_run_ulog(series: dict, path: str | Path, *, start_us: int = 0) -> Path:
    """A run's time series (``timeseries.csv`` / ``RunResult.series``) as a PX4-style ULog:
    hexsep's wrench, truth, rotor speed and power topics plus ``vehicle_odometry``, all in
    PX4's frames (FRD body, NED world), stamped ``start_us`` + t [us]."""
    from hexsep.logs.frames import rotation_from_rpy

    t_us = start_us + np.round(np.asarray(series["t"]) * 1e6).astype(np.int64)
    R = rotation_from_rpy(np.asarray(series["rpy_WB"], dtype=float))
    R_ned_frd = NED_TO_ENU.T @ R @ FRD_TO_FLU  # R_ENU_FLU = T_w R_NED_FRD T_b^T
    q = _quaternions(R_ned_frd)
    writer = ULogWriter(path, start_us=start_us)
    frd = np.asarray(FRD_TO_FLU)  # its own inverse
    wrench = writer.add_topic("hexsep_wrench_obse", [("double[3]", "force"),
                                                     ("double[3]", "torque")])
    writer.add(wrench, t_us, {"force": series["F_obse"] @ frd, "torque": series["tau_obse"] @ frd})
    truth = writer.add_topic("hexsep_ft_sensor", [("double[3]", "force")])
    writer.add(truth, t_us, {"force": series["F_inte"] @ frd})
    speeds = np.asarray(series["rotor_speeds"], dtype=float)
    rotors = writer.add_topic("hexsep_rotor_speeds", [(f"double[{speeds.shape[1]}]", "speed")])
    writer.add(rotors, t_us, {"speed": speeds})
    if "rotor_power" in series:
        power = np.asarray(series["rotor_power"], dtype=float)
        topic = writer.add_topic("hexsep_rotor_power", [(f"double[{power.shape[1]}]", "power")])
        writer.add(topic, t_us, {"power": power})
    twist = "v_B" in series and "w_B" in series
    odometry = writer.add_topic("vehicle_odometry", [
        ("uint64_t", "timestamp_sample"), ("uint8_t", "pose_frame"), ("double[3]", "position"),
        ("double[4]", "q"), ("uint8_t", "velocity_frame"),
        *([("double[3]", "velocity"), ("double[3]", "angular_velocity")] if twist else [])])
    values = {"timestamp_sample": t_us, "pose_frame": 1, "velocity_frame": 3,
              "position": np.asarray(series["p_WB"], dtype=float) @ NED_TO_ENU, "q": q}
    if "v_B" in series and "w_B" in series:
        values["velocity"] = np.asarray(series["v_B"], dtype=float) @ frd
        values["angular_velocity"] = np.asarray(series["w_B"], dtype=float) @ frd
    writer.add(odometry, t_us, values)
    return writer.close()


def _quaternions(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z) (n, 4) of rotation matrices (n, 3, 3), w >= 0."""
    w = np.sqrt(np.clip(1.0 + R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2], 0, None)) / 2
    x = np.sqrt(np.clip(1.0 + R[:, 0, 0] - R[:, 1, 1] - R[:, 2, 2], 0, None)) / 2
    y = np.sqrt(np.clip(1.0 - R[:, 0, 0] + R[:, 1, 1] - R[:, 2, 2], 0, None)) / 2
    z = np.sqrt(np.clip(1.0 - R[:, 0, 0] - R[:, 1, 1] + R[:, 2, 2], 0, None)) / 2
    x = np.copysign(x, R[:, 2, 1] - R[:, 1, 2])
    y = np.copysign(y, R[:, 0, 2] - R[:, 2, 0])
    z = np.copysign(z, R[:, 1, 0] - R[:, 0, 1])
    return np.column_stack([w, x, y, z])


def rotation_from_quaternions(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of quaternions (w, x, y, z) (n, 4), normalised."""
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)],
        axis=1)


# Reading -----------------------------------------------------------------------------------
def _split(source: str, field: str) -> tuple[str, str | None]:
    topic, dot, name = source.partition(".")
    if not topic:
        raise ConfigError(f"--map {field}={source}: expected TOPIC.FIELD (e.g. "
                          "my_wrench.force)")
    return topic, (name if dot else None)


def _columns(data: dict, prefix: str, width: int | None) -> list[str] | None:
    if prefix in data and width in (None, 1):
        return [prefix]
    names = []
    while f"{prefix}[{len(names)}]" in data:
        names.append(f"{prefix}[{len(names)}]")
    if not names:
        return None
    return names


PX4_TOPICS = ("vehicle_attitude", "vehicle_local_position", "vehicle_odometry", "esc_status",
              "sensor_combined")
"""Topics every PX4 flight log has: a log with them and no observed wrench is PX4's own."""

HEADER_SIZE = 16  # [bytes] the ULog file header: magic, version, timestamp


def cut_message(path: Path) -> tuple[int, int] | None:
    """(offset, missing bytes) of a last message the file ends inside, or None when the file
    ends at a message boundary. ULog's messages are framed by a 3-byte header (uint16 size,
    uint8 type): the frames are walked from the file header to the end."""
    import mmap

    with open(path, "rb") as f:
        size = f.seek(0, 2)
        if size <= HEADER_SIZE:
            return None
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as data:
            offset = HEADER_SIZE
            unpack = struct.Struct("<H").unpack_from
            while offset + 3 <= size:
                end = offset + 3 + unpack(data, offset)[0]
                if end > size:
                    return offset, end - size
                offset = end
            return (offset, offset + 3 - size) if offset < size else None


def _topic(ulog, name: str):
    found = [d for d in ulog.data_list if d.name == name]
    if not found:
        return None
    return min(found, key=lambda d: d.multi_id)


def read_ulog(
    path: str | Path, *, mapping: dict[str, str] | None = None, sample_period: float,
    max_gap: float, sort: bool = False,
) -> LogSignals:
    """Reads a PX4 ULog onto the grid t_0 + k T_s (zero-order hold), frames converted to
    FLU / ENU. Raises ConfigError for a file pyulog cannot read, a missing topic or field,
    samples out of time order (unless ``sort``), a NaN or a gap longer than ``max_gap``."""
    from pyulog import ULog

    path = Path(path)
    mapping = dict(mapping or {})
    unknown = [f for f in mapping if f not in ULOG_FIELDS]
    if unknown:
        raise ConfigError(f"--map {unknown[0]}: not a field of a ULog log; known: "
                          f"{', '.join(ULOG_FIELDS)}")
    if not path.is_file():
        raise ConfigError(f"log {path}: no such file")
    try:
        ulog = ULog(str(path))
    except Exception as e:  # pyulog raises its own and struct errors for a broken file
        raise ConfigError(f"log {path.name}: not a readable ULog file ({type(e).__name__}: "
                          f"{' '.join(str(e).split())})") from None
    topics = sorted({d.name for d in ulog.data_list})
    declared = set(getattr(ulog, "message_formats", {}) or {}) | {
        sub.name for sub in (getattr(ulog, "_subscriptions", {}) or {}).values()
        if hasattr(sub, "name")}
    raw: dict[str, tuple[np.ndarray, np.ndarray, str]] = {}  # name -> (stamps ns, values, src)
    notes = []
    cut = cut_message(path)
    if cut is not None:
        offset, missing = cut
        notes.append(f"log {path.name} ends inside a message (at byte {offset}, {missing} "
                     f"bytes short): the file was cut while written; read up to its last whole "
                     f"message, and what the logger wrote after it is missing")

    def take(field: str, width: int | None, default: str | None, *, required: bool = False,
             scale: float = 1.0):
        source = mapping.get(field, default)
        if source is None or source == "-":
            return None
        topic_name, prefix = _split(source, field)
        data = _topic(ulog, topic_name)
        if data is not None and len(data.data.get("timestamp", ())) == 0:
            data = None
            if required or field in mapping:
                raise ConfigError(f"{field}: topic {topic_name!r} is declared in the log "
                                  f"{path.name} but has no messages; name a topic with "
                                  f"messages with --map {field}=TOPIC.FIELD")
        if data is None:
            if required or field in mapping:
                if topic_name in declared:
                    raise ConfigError(f"{field}: topic {topic_name!r} is declared in the log "
                                      f"{path.name} but has no messages; name a topic with "
                                      f"messages with --map {field}=TOPIC.FIELD")
                shown = ", ".join(topics) if topics else "none: no topic has messages"
                why = ""
                if field == "F_obse" and any(t in topics for t in PX4_TOPICS):
                    why = ("; this is a PX4 flight log, and PX4 logs no external-wrench "
                           "estimate: the observed wrench the separation needs (F_obse, the "
                           "momentum observer's force) is missing; log one on a topic of your "
                           "own")
                raise ConfigError(f"{field}: topic {topic_name!r} not in the log {path.name} "
                                  f"(topics: {shown}){why}; name it with --map "
                                  f"{field}=TOPIC.FIELD")
            return None
        cols = _columns(data.data, prefix or "", width)
        if cols is None or (width is not None and len(cols) != width):
            if required or field in mapping:
                fields = ", ".join(sorted(data.data)[:12])
                raise ConfigError(f"{field}: topic {topic_name!r} has no field {prefix!r} of "
                                  f"{width or 'one or more'} values (fields: {fields})")
            return None
        stamps = data.data["timestamp"].astype(np.int64) * US
        values = np.column_stack([data.data[c].astype(float) for c in cols]) * scale
        raw[field] = (stamps, values, f"{topic_name}.{prefix}")
        return raw[field]

    wrench = take("F_obse", 3, ULOG_FIELDS["F_obse"].default, required=True)
    wrench_topic = wrench[2].split(".")[0]
    take("tau_obse", 3, f"{wrench_topic}.torque")
    take("F_inte", 3, ULOG_FIELDS["F_inte"].default)
    if take("rotor_speeds", None, ULOG_FIELDS["rotor_speeds"].default) is None and (
            "rotor_speeds" not in mapping):
        esc = _topic(ulog, "esc_status")
        if esc is not None:
            cols = []
            while f"esc[{len(cols)}].esc_rpm" in esc.data:
                cols.append(f"esc[{len(cols)}].esc_rpm")
            count = esc.data.get("esc_count")
            if count is not None and len(count):
                cols = cols[:int(count.max())]
            if cols:
                raw["rotor_speeds"] = (esc.data["timestamp"].astype(np.int64) * US,
                                       np.column_stack([esc.data[c].astype(float)
                                                        for c in cols]) * RPM,
                                       "esc_status.esc[i].esc_rpm")
    take("power", None, ULOG_FIELDS["power"].default)
    _odometry(ulog, mapping, raw, path)
    for name, (stamps, values, source) in list(raw.items()):
        if not sort:
            try:
                check_stamps(f"{name} ({source}, times since boot)", stamps)
            except ConfigError as e:
                raise ConfigError(f"{e}; --sort puts them in time order") from None
        elif np.any(np.diff(stamps) <= 0):
            keep, moved, dropped = time_order(stamps)
            notes.append(f"--sort: {name} ({source}): {moved} messages moved into time "
                         f"order, {dropped} with a repeated stamp dropped")
            raw[name] = (stamps[keep], values[keep], source)
    origin = int(raw["F_obse"][0][0])
    period = to_ns(sample_period)
    holds = {}
    for name, (stamps, values, source) in raw.items():
        hold = StreamingHold(f"{name} ({source})", values.shape[1], origin=origin,
                             period=period, capacity=int((stamps[-1] - origin) / period) + 16)
        hold.push_many(stamps, values)
        holds[name] = hold
    k0, n, grid_t = common_grid(holds, origin, period)
    series = {"t": grid_t}
    sources = {}
    for name, hold in holds.items():
        rows = hold.rows(k0, n)
        if name == "pose":
            _pose_series(series, rows)
        else:
            series[name] = rows
        sources[name] = {"source": raw[name][2], **hold.figures()}
    for name in ("F_obse", "tau_obse", "F_inte", "v_B", "w_B"):  # FRD -> FLU
        if name in series:
            series[name] = series[name] @ FRD_TO_FLU
    check_gaps(sources, max_gap)
    check_length(series, f"log {path.name}")
    return LogSignals(path=str(path), format="ulog", sample_period=sample_period,
                      time_zero=origin, grid_start=origin + k0 * period, series=series,
                      sources=sources, notes=notes)


def _odometry(ulog, mapping: dict, raw: dict, path: Path) -> None:
    """Pose and twist: ``vehicle_odometry``, else ``vehicle_attitude`` +
    ``vehicle_local_position``: ``pose`` (p (3, NED), q (4)), ``v_B`` and ``w_B`` (FRD)."""
    source = mapping.get("odometry", "vehicle_odometry")
    if source == "-":
        return
    data = _topic(ulog, source)
    if data is not None:
        d = data.data
        needed = [f"position[{i}]" for i in range(3)] + [f"q[{i}]" for i in range(4)]
        missing = [c for c in needed if c not in d]
        if missing:
            raise ConfigError(f"odometry: topic {source!r} lacks {', '.join(missing)}")
        frame = int(d["pose_frame"][0]) if "pose_frame" in d else 1
        if frame != 1:
            raise ConfigError(f"odometry: topic {source!r} has pose_frame {frame}; only 1 "
                              "(NED) is converted")
        stamps = d["timestamp"].astype(np.int64) * US
        p = np.column_stack([d[f"position[{i}]"] for i in range(3)]).astype(float)
        q = np.column_stack([d[f"q[{i}]"] for i in range(4)]).astype(float)
        raw["pose"] = (stamps, np.hstack([p, q]), source)
        if "velocity[0]" in d:
            v = np.column_stack([d[f"velocity[{i}]"] for i in range(3)]).astype(float)
            velocity_frame = int(d["velocity_frame"][0]) if "velocity_frame" in d else 1
            if velocity_frame == 1:  # NED world velocity -> body FRD
                v = np.einsum("nji,nj->ni", rotation_from_quaternions(q), v)
            elif velocity_frame != 3:
                raise ConfigError(f"odometry: topic {source!r} has velocity_frame "
                                  f"{velocity_frame}; 1 (NED) and 3 (body FRD) are converted")
            raw["v_B"] = (stamps, v, f"{source}.velocity")
        if "angular_velocity[0]" in d:
            w = np.column_stack([d[f"angular_velocity[{i}]"] for i in range(3)]).astype(float)
            raw["w_B"] = (stamps, w, f"{source}.angular_velocity")
        return
    if "odometry" in mapping:
        raise ConfigError(f"odometry: topic {source!r} not in the log {path.name}")
    attitude = _topic(ulog, "vehicle_attitude")
    position = _topic(ulog, "vehicle_local_position")
    if attitude is None or position is None:
        return
    a, p = attitude.data, position.data
    stamps = a["timestamp"].astype(np.int64) * US
    q = np.column_stack([a[f"q[{i}]"] for i in range(4)]).astype(float)
    p_stamps = p["timestamp"].astype(np.int64) * US
    index = np.searchsorted(p_stamps, stamps, side="right") - 1
    after = index >= 0
    stamps, q, index = stamps[after], q[after], index[after]
    xyz = np.column_stack([p[k] for k in ("x", "y", "z")]).astype(float)[index]
    v_ned = np.column_stack([p[k] for k in ("vx", "vy", "vz")]).astype(float)[index]
    raw["pose"] = (stamps, np.hstack([xyz, q]), "vehicle_attitude + vehicle_local_position")
    raw["v_B"] = (stamps, np.einsum("nji,nj->ni", rotation_from_quaternions(q), v_ned),
                  "vehicle_local_position.v[xyz]")


def _pose_series(series: dict, rows: np.ndarray) -> None:
    p, q = rows[:, :3], rows[:, 3:7]
    series["p_WB"] = p @ NED_TO_ENU.T
    series["rpy_WB"] = rpy_from_rotation(NED_TO_ENU @ rotation_from_quaternions(q)
                                         @ FRD_TO_FLU.T)
