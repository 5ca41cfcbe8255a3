"""Frame conversions against Drake's own RotationMatrix, RollPitchYaw and AngleAxis."""

import numpy as np
import pytest
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RollPitchYaw, RotationMatrix

from hexsep.physics.kinematics import (
    express_in_body,
    rotation_from_quaternion,
    rotation_vector,
    rpy_from_rotation,
    tilt_angle,
)

RNG = np.random.default_rng(7)
QUATERNIONS = [RNG.normal(size=4) for _ in range(50)]


@pytest.mark.parametrize("q", QUATERNIONS)
def test_rotation_from_quaternion_matches_drake_and_ignores_the_norm(q):
    expected = RotationMatrix(Quaternion(q / np.linalg.norm(q))).matrix()
    np.testing.assert_allclose(rotation_from_quaternion(q), expected, atol=1e-14)
    np.testing.assert_allclose(rotation_from_quaternion(3.7 * q), expected, atol=1e-14)


@pytest.mark.parametrize("q", QUATERNIONS)
def test_rotation_vector_is_drakes_angle_axis(q):
    R = RotationMatrix(Quaternion(q / np.linalg.norm(q)))
    angle_axis = R.ToAngleAxis()
    r = rotation_vector(R.matrix())
    if angle_axis.angle() < np.pi - 1e-3:  # near pi the axis sign is ambiguous
        np.testing.assert_allclose(r, angle_axis.angle() * angle_axis.axis(), atol=1e-9)
    assert np.linalg.norm(r) == pytest.approx(angle_axis.angle(), abs=1e-9)


def test_rotation_vector_of_small_and_zero_rotations():
    np.testing.assert_array_equal(rotation_vector(np.eye(3)), np.zeros(3))
    small = RollPitchYaw(1e-9, -2e-9, 3e-9).ToRotationMatrix().matrix()
    np.testing.assert_allclose(rotation_vector(small), [1e-9, -2e-9, 3e-9], atol=1e-16)


@pytest.mark.parametrize("q", QUATERNIONS[:10])
def test_rpy_and_tilt_match_drake(q):
    R = RotationMatrix(Quaternion(q / np.linalg.norm(q)))
    np.testing.assert_allclose(rpy_from_rotation(R.matrix()), RollPitchYaw(R).vector(),
                               atol=1e-12)
    z_B_W = R.matrix()[:, 2]
    assert tilt_angle(R.matrix()) == pytest.approx(np.arccos(z_B_W[2]), abs=1e-12)


def test_express_in_body_is_R_transpose_times_v_per_sample():
    R = np.array([rotation_from_quaternion(q) for q in QUATERNIONS])
    v = RNG.normal(size=(len(R), 3))
    expected = [Ri.T @ vi for Ri, vi in zip(R, v, strict=True)]
    np.testing.assert_allclose(express_in_body(R, v), expected, atol=1e-15)


def test_quaternion_product_and_exponential_map_against_drake():
    """R(a b) = R(a) R(b) and R(exp(r)) = Drake's rotation by |r| about r / |r|; the
    log map (rotation_vector) takes it back to r."""
    from pydrake.common.eigen_geometry import AngleAxis
    from pydrake.math import RotationMatrix

    from hexsep.physics.kinematics import (
        quaternion_product,
        rotation_from_quaternion,
        rotation_quaternion,
        rotation_vector,
    )

    rng = np.random.default_rng(4)
    for _ in range(20):
        a, b = rng.normal(size=4), rng.normal(size=4)
        a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
        np.testing.assert_allclose(rotation_from_quaternion(quaternion_product(a, b)),
                                   rotation_from_quaternion(a) @ rotation_from_quaternion(b),
                                   atol=1e-12)
        r = rng.normal(size=3)
        r *= rng.uniform(0.01, 3.0) / np.linalg.norm(r)
        R = RotationMatrix(AngleAxis(np.linalg.norm(r), r / np.linalg.norm(r))).matrix()
        np.testing.assert_allclose(rotation_from_quaternion(rotation_quaternion(r)), R,
                                   atol=1e-12)
        np.testing.assert_allclose(rotation_vector(R), r, atol=1e-9)
