"""Frame conversions for the free body's state, as pure functions.

The two called at the control rate (``rotation_from_quaternion``, ``rotation_vector``) do
their arithmetic on Python floats: on 3-vectors numpy's per-call overhead would dominate.

Drake's free-body state is x = [q_WB (w, x, y, z), p_WB, w_WB_W, v_WB_W]:
quaternion, position, angular and translational velocity both expressed in W.
"""

from __future__ import annotations

import math

import numpy as np

GRAVITY_W = np.array([0.0, 0.0, -9.81])  # [m/s^2], Drake's default gravity field, in W


def rotation_from_quaternion(q: np.ndarray) -> np.ndarray:
    """R_WB (3x3) of the quaternion q = (w, x, y, z); q need not be normalised."""
    w, x, y, z = q.tolist()
    n = 2.0 / (w * w + x * x + y * y + z * z)
    return np.array([
        [1 - n * (y * y + z * z), n * (x * y - w * z), n * (x * z + w * y)],
        [n * (x * y + w * z), 1 - n * (x * x + z * z), n * (y * z - w * x)],
        [n * (x * z - w * y), n * (y * z + w * x), 1 - n * (x * x + y * y)],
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
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    angle = math.acos(min(max(0.5 * (r00 + r11 + r22 - 1.0), -1.0), 1.0))
    scale = 0.5 if angle < 1e-8 else 0.5 * angle / math.sin(angle)
    return np.array([scale * (r21 - r12), scale * (r02 - r20), scale * (r10 - r01)])


def express_in_body(R_WB: np.ndarray, v_W: np.ndarray) -> np.ndarray:
    """v_B = R_WB^T v_W for a stack of rotations (n, 3, 3) and vectors (n, 3)."""
    return np.einsum("nji,nj->ni", R_WB, v_W)


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hamilton product a b of quaternions (w, x, y, z): R(a b) = R(a) R(b)."""
    aw, ax, ay, az = np.asarray(a, dtype=float).tolist()
    bw, bx, by, bz = np.asarray(b, dtype=float).tolist()
    return np.array([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ])


def rotation_quaternion(r: np.ndarray) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of the rotation by |r| [rad] about r / |r|
    (the exponential map of the rotation vector r; :func:`rotation_vector` is its log)."""
    r = np.asarray(r, dtype=float)
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return np.array([1.0, 0.5 * r[0], 0.5 * r[1], 0.5 * r[2]])
    return np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) / angle * r])
