"""Writing ROS bags with ``rosbags``: a run's signals as a flight log, and separated forces.

A run becomes the bag a real flight would give (frames: ``world`` for the pose, ``base_link``
for body-frame wrenches), with hexsep's default topics, so ``hexsep separate BAG`` needs no
``--map``:

=============================  ==============================  ==========================
topic                          type                            content
=============================  ==============================  ==========================
``/hexsep/wrench_obse``        geometry_msgs/msg/WrenchStamped observer (F_obse, tau_obse)
``/hexsep/ft_sensor``          geometry_msgs/msg/WrenchStamped ground truth F_inte (B)
``/hexsep/rotor_speeds``       std_msgs/msg/Float64MultiArray  rotor speeds [rad/s]
``/hexsep/pose``               geometry_msgs/msg/PoseStamped   p_WB, R_WB
``/hexsep/twist``              geometry_msgs/msg/TwistStamped  v_B, w_B (B), when logged
``/hexsep/power``              std_msgs/msg/Float64MultiArray  rotor power [W], when logged
``/hexsep/separator/f_inte_hat`` geometry_msgs/msg/WrenchStamped the loop's own F_inte_hat
=============================  ==============================  ==========================
"""

from __future__ import annotations

import contextlib
import errno
import sqlite3
from pathlib import Path

import numpy as np

from hexsep.logs.fields import WRENCH
from hexsep.logs.resample import NS
from hexsep.logs.rosbag_log import typestore

BODY_FRAME = "base_link"
WORLD_FRAME = "world"

RUN_TOPICS = {
    "wrench_obse": ("/hexsep/wrench_obse", WRENCH),
    "ft_sensor": ("/hexsep/ft_sensor", WRENCH),
    "rotor_speeds": ("/hexsep/rotor_speeds", "std_msgs/msg/Float64MultiArray"),
    "pose": ("/hexsep/pose", "geometry_msgs/msg/PoseStamped"),
    "twist": ("/hexsep/twist", "geometry_msgs/msg/TwistStamped"),  # v_B, w_B, when logged
    "power": ("/hexsep/power", "std_msgs/msg/Float64MultiArray"),  # rotor_power, when logged
    "f_inte_hat": ("/hexsep/separator/f_inte_hat", WRENCH),
}


def quaternion_from_rpy(rpy: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z), (n, 4), of roll-pitch-yaw angles (n, 3) [rad].

    Drake's convention: R = R_z(yaw) R_y(pitch) R_x(roll).
    """
    half = 0.5 * np.atleast_2d(rpy)
    cr, cp, cy = np.cos(half).T
    sr, sp, sy = np.sin(half).T
    return np.column_stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


@contextlib.contextmanager
def as_os_error(path: Path):
    """The storage's own errors as an OSError naming ``path`` (sqlite's "database or disk is
    full" as ENOSPC), so a full disk reads as one line like every other I/O error."""
    try:
        yield
    except sqlite3.Error as e:
        full = "full" in str(e).lower()
        raise OSError(errno.ENOSPC if full else errno.EIO,
                      f"No space left on device (the bag's database: {e})" if full
                      else f"the bag's database: {e}", str(path)) from e


class BagWriter:
    """A ROS 2 (sqlite3, or MCAP with ``mcap``) or ROS 1 bag being written; messages built
    from plain numbers."""

    def __init__(self, path: str | Path, *, ros1: bool = False, mcap: bool = False):
        self.path = Path(path)
        self.store = typestore()
        self.ros1 = ros1
        if ros1:
            from rosbags.rosbag1 import Writer

            self._writer = Writer(Path(path))
        else:
            from rosbags.rosbag2 import StoragePlugin, Writer

            storage = StoragePlugin.MCAP if mcap else StoragePlugin.SQLITE3
            self._writer = Writer(Path(path), version=9, storage_plugin=storage)
        self._connections: dict[str, object] = {}
        t = self.store.types
        self._Header, self._Time = t["std_msgs/msg/Header"], t["builtin_interfaces/msg/Time"]
        self._Vector3 = t["geometry_msgs/msg/Vector3"]

    def __enter__(self):
        with as_os_error(self.path):
            self._writer.open()
        return self

    def __exit__(self, *exc):
        with as_os_error(self.path):
            self._writer.close()

    def _connection(self, topic: str, msgtype: str):
        if topic not in self._connections:
            self._connections[topic] = self._writer.add_connection(topic, msgtype,
                                                                   typestore=self.store)
        return self._connections[topic]

    def header(self, stamp: int, frame_id: str):
        return self._Header(stamp=self._Time(sec=stamp // NS, nanosec=stamp % NS),
                            frame_id=frame_id)

    def write(self, topic: str, stamp: int, message) -> None:
        """Writes ``message`` on ``topic`` with record time ``stamp`` [ns]."""
        msgtype = message.__msgtype__
        connection = self._connection(topic, msgtype)
        if self.ros1:
            data = self.store.serialize_ros1(message, msgtype)
        else:
            data = self.store.serialize_cdr(message, msgtype)
        with as_os_error(self.path):
            self._writer.write(connection, stamp, data)

    def wrench(self, topic: str, stamp: int, force, torque=(0.0, 0.0, 0.0), *,
               frame_id: str = BODY_FRAME) -> None:
        t = self.store.types
        V = self._Vector3
        message = t[WRENCH](header=self.header(stamp, frame_id), wrench=t[
            "geometry_msgs/msg/Wrench"](force=V(*map(float, force)), torque=V(*map(float, torque))))
        self.write(topic, stamp, message)

    def array(self, topic: str, stamp: int, values) -> None:
        t = self.store.types
        layout = t["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        message = t["std_msgs/msg/Float64MultiArray"](
            layout=layout, data=np.ascontiguousarray(values, dtype=np.float64))
        self.write(topic, stamp, message)

    def pose(self, topic: str, stamp: int, position, quaternion_wxyz, *,
             frame_id: str = WORLD_FRAME) -> None:
        t = self.store.types
        w, x, y, z = map(float, quaternion_wxyz)
        pose = t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](
            *map(float, position)), orientation=t["geometry_msgs/msg/Quaternion"](x, y, z, w))
        self.write(topic, stamp, t["geometry_msgs/msg/PoseStamped"](
            header=self.header(stamp, frame_id), pose=pose))


    def twist(self, topic: str, stamp: int, linear, angular, *,
              frame_id: str = BODY_FRAME) -> None:
        t = self.store.types
        V = self._Vector3
        twist = t["geometry_msgs/msg/Twist"](linear=V(*map(float, linear)),
                                             angular=V(*map(float, angular)))
        self.write(topic, stamp, t["geometry_msgs/msg/TwistStamped"](
            header=self.header(stamp, frame_id), twist=twist))


def write_run_bag(series: dict, path: str | Path, *, start: int = 0) -> Path:
    """Writes a run's time series (``timeseries.csv`` / ``RunResult.series``) as a ROS 2 bag.

    One message per topic of :data:`RUN_TOPICS` per sample, stamped ``start`` [ns] + t; the
    twist (v_B, w_B in B) and the per-rotor power only where the series holds them.
    ``path`` (a bag directory) must not exist yet.
    """
    path = Path(path)
    stamps = start + np.round(np.asarray(series["t"]) * NS).astype(np.int64)
    quaternions = quaternion_from_rpy(series["rpy_WB"])
    topic = {key: name for key, (name, _) in RUN_TOPICS.items()}
    with BagWriter(path) as bag:
        for k, stamp in enumerate(stamps.tolist()):
            bag.wrench(topic["wrench_obse"], stamp, series["F_obse"][k], series["tau_obse"][k])
            bag.wrench(topic["ft_sensor"], stamp, series["F_inte"][k])
            bag.array(topic["rotor_speeds"], stamp, series["rotor_speeds"][k])
            bag.pose(topic["pose"], stamp, series["p_WB"][k], quaternions[k])
            if "v_B" in series and "w_B" in series:
                bag.twist(topic["twist"], stamp, series["v_B"][k], series["w_B"][k])
            if "rotor_power" in series:
                bag.array(topic["power"], stamp, series["rotor_power"][k])
            bag.wrench(topic["f_inte_hat"], stamp, series["F_inte_hat"][k])
    return path


def write_estimate_bag(path: str | Path, stamps: np.ndarray, estimates: dict[str, tuple]) -> Path:
    """Writes separated forces as WrenchStamped topics ``/<method>/F_inte_hat`` and
    ``/<method>/F_aero_hat`` (force only, in ``base_link``), one message per grid instant."""
    path = Path(path)
    with BagWriter(path) as bag:
        for k, stamp in enumerate(np.asarray(stamps).tolist()):
            for method, (F_inte_hat, F_aero_hat) in estimates.items():
                bag.wrench(f"/hexsep/separated/{method}/F_inte_hat", stamp, F_inte_hat[k])
                bag.wrench(f"/hexsep/separated/{method}/F_aero_hat", stamp, F_aero_hat[k])
    return path
