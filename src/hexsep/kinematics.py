"""Frame conversions for the free body's state, as pure numpy functions.

Drake's free-body state is x = [q_WB (w, x, y, z), p_WB, w_WB_W, v_WB_W]:
quaternion, position, angular and translational velocity both expressed in W.
"""

from __future__ import annotations

import numpy as np

GRAVITY_W = np.array([0.0, 0.0, -9.81])  # [m/s^2], Drake's default gravity field, in W


def rotation_from_quaternion(q: np.ndarray) -> np.ndarray:
    """R_WB (3x3) of the quaternion q = (w, x, y, z); q need not be normalised."""
    w, x, y, z = q / np.sqrt(q @ q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def unpack_state(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(R_WB, p_WB [m], w_WB_W [rad/s], v_WB_W [m/s]) from the 13-vector free-body state."""
    return rotation_from_quaternion(x[0:4]), x[4:7], x[7:10], x[10:13]


def rpy_from_rotation(R: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw (x-y-z extrinsic) angles [rad] of R, as Drake's RollPitchYaw."""
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    roll = np.arctan2(R[2, 1], R[2, 2])
    yaw = np.arctan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def tilt_angle(R: np.ndarray) -> float:
    """Angle [rad] between body z and world z."""
    return float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """Axis * angle [rad] of R (the log map), angle in [0, pi)."""
    cos_angle = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos_angle)
    axis_sin = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-8:
        return axis_sin
    return axis_sin * (angle / np.sin(angle))
