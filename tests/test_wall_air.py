"""The wall's air: suction of a rotor towards a wall, thrust change, the screen's wash.

The suction is checked against the image-sink picture it comes from, computed here from its
pieces (momentum theory's inflow, the image's velocity, Lagally's force), at three distances;
the thrust change against Cheeseman and Bennett's formula at known points; the screen's
wash against the radial wall jet's momentum balance, integrated here by quadrature.
"""

import math

import numpy as np
import pytest

from hexsep.params import WallAirParams
from hexsep.physics.wall_air import (
    suction_force,
    wall_jet_wash,
    wall_thrust_ratio,
)

R, RHO, T = 0.116, 1.225, 5.8


def image_sink_force(thrust, d):
    """rho Q u: a sink of flux Q = pi R^2 v_h in the velocity Q / (4 pi (2d)^2) of its image."""
    v_h = math.sqrt(thrust / (2 * RHO * math.pi * R**2))
    Q = math.pi * R**2 * v_h
    return RHO * Q * Q / (4 * math.pi * (2 * d) ** 2)


@pytest.mark.parametrize("d", [0.15, 0.3, 0.6])
def test_suction_is_the_image_sink_force_at_three_distances(d):
    got = suction_force(T, d, rotor_radius=R, min_distance=R, cutoff=1.5)
    assert got == pytest.approx(image_sink_force(T, d), rel=1e-9)


def test_suction_falls_as_the_inverse_square_and_grows_with_thrust():
    f = [suction_force(T, d, rotor_radius=R, min_distance=R, cutoff=1.5) for d in (0.2, 0.4)]
    assert f[0] / f[1] == pytest.approx(4.0)
    assert suction_force(2 * T, 0.2, rotor_radius=R, min_distance=R, cutoff=1.5) == \
        pytest.approx(2 * f[0])


def test_suction_is_zero_far_from_the_wall_and_held_below_its_validity():
    assert suction_force(T, 1.5, rotor_radius=R, min_distance=R, cutoff=1.5) == 0.0
    assert suction_force(T, 3.0, rotor_radius=R, min_distance=R, cutoff=1.5) == 0.0
    taper = [suction_force(T, d, rotor_radius=R, min_distance=R, cutoff=1.5)
             for d in np.linspace(1.0, 1.5, 11)]
    assert all(a >= b for a, b in zip(taper, taper[1:], strict=False))
    near = suction_force(T, 0.05, rotor_radius=R, min_distance=R, cutoff=1.5)
    assert near == pytest.approx(T / 32.0)  # held at d = R: T R^2 / (32 R^2)


@pytest.mark.parametrize("z_over_r, expected", [(0.5, 1.0 / (1 - 1 / 4)), (1.0, 16 / 15),
                                                (2.0, 64 / 63)])
def test_thrust_ratio_is_cheeseman_bennett_for_a_wake_normal_to_the_wall(z_over_r, expected):
    assert wall_thrust_ratio(z_over_r * R, 1.0, rotor_radius=R, min_distance=0.1 * R) == \
        pytest.approx(expected)


def test_thrust_ratio_uses_the_distance_along_an_oblique_wake_and_ignores_wakes_away():
    c = math.cos(math.radians(60.0))
    assert wall_thrust_ratio(0.5 * R, c, rotor_radius=R, min_distance=0.1 * R) == \
        pytest.approx(wall_thrust_ratio(R, 1.0, rotor_radius=R, min_distance=0.1 * R))
    assert wall_thrust_ratio(0.2, -0.5, rotor_radius=R, min_distance=R) == 1.0


WALL_Y = 5.0


def normal_rotor(d):
    """A rotor blowing straight at the wall (axis -y, wake +y), hub d from it."""
    return np.array([0.0, WALL_Y - d, 1.0]), np.array([0.0, -1.0, 0.0])


def wash(points, hub, axis, reflection=1.0):
    return wall_jet_wash(np.atleast_2d(points), hub[None], axis[None], [T], wall_y=WALL_Y,
                         air_density=RHO, rotor_radius=R, reflection=reflection)


def test_an_impinging_wake_does_not_blow_back_along_its_axis():
    """A rotor 0.3 m from the wall, straight at it: on its own axis, 0.1 and 0.3 m in front of
    the wall, the wash is no jet coming back (a mirror-image jet gives 0.2 x 5.8 u_0 D / 1.3
    m/s there); off the axis it is the wall jet, along the wall (zero along y) and away
    from the impingement point."""
    hub, axis = normal_rotor(0.3)
    v = wash([[0.0, WALL_Y - 0.1, 1.0], [0.0, WALL_Y - 0.3, 1.0]], hub, axis)
    assert np.abs(v).max() < 1e-12  # on the axis the radial direction is undefined: zero
    v = wash([[0.2, WALL_Y - 0.02, 1.0], [0.0, WALL_Y - 0.05, 0.7]], hub, axis)
    assert np.all(np.abs(v[:, 1]) < 1e-15)  # along the wall
    np.testing.assert_allclose(v[0] / np.linalg.norm(v[0]), [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(v[1] / np.linalg.norm(v[1]), [0, 0, -1], atol=1e-12)


@pytest.mark.parametrize("r", [0.4, 0.8, 1.6])
def test_the_wall_jet_carries_the_arriving_wake_s_momentum_through_every_cylinder(r):
    """Momentum flux rho int_0^inf u^2 dh times 2 pi r, by quadrature over h, equals the
    arriving jet's rho pi u_s^2 b_s^2 / (2 ln 2), with u_s, b_s the round-jet law at the wall
    (outlet 2 v_h, diameter sqrt 2 R, 0.3 m: still in the potential core, u_s = 2 v_h)."""
    hub, axis = normal_rotor(0.3)
    v_h = math.sqrt(T / (2 * RHO * math.pi * R**2))
    u_s, b_s = 2 * v_h, math.sqrt(2) * R / 2
    arriving = math.pi * u_s**2 * b_s**2 / (2 * math.log(2))
    h = np.linspace(0.0, 3.0 * r, 20001)
    points = np.column_stack([np.full_like(h, r), WALL_Y - h, np.full_like(h, 1.0)])
    u = np.linalg.norm(wash(points, hub, axis), axis=1)
    through = 2 * math.pi * r * np.trapezoid(u * u, h)
    assert through == pytest.approx(arriving, rel=1e-3)
    # the layer's half-thickness: 0.09 r, not thinner than the arriving jet's half-width
    peak = u[0]
    half = h[np.argmin(np.abs(u - 0.5 * peak))]
    assert half == pytest.approx(max(0.09 * r, b_s), rel=2e-3)
    if 0.09 * r > b_s:  # self-similar far field: the peak falls as 1 / r
        far = np.linalg.norm(wash([[2 * r, WALL_Y, 1.0]], hub, axis))
        assert far == pytest.approx(0.5 * peak, rel=1e-9)


def test_an_oblique_wake_spreads_from_where_its_axis_meets_the_wall():
    """A wake at 45 deg, blowing at the wall and down, from 0.5 m: the wall jet starts at
    the point 0.5 m below the hub on the wall (z = d / cos phi = 0.707 m along the wake), and
    the wash is zero on that point's wall normal and away from the wall; no screen, no wash;
    a wake pointing away from the wall makes none."""
    c = math.sqrt(0.5)
    hub, axis = np.array([0.0, WALL_Y - 0.5, 1.0]), np.array([0.0, -c, c])
    v = wash([[0.0, WALL_Y - 0.05, 0.5], [0.3, WALL_Y - 0.01, 0.5]], hub, axis)
    assert np.abs(v[0]).max() < 1e-12
    np.testing.assert_allclose(v[1] / np.linalg.norm(v[1]), [1, 0, 0], atol=1e-12)
    assert not wash([[0.3, WALL_Y - 0.01, 0.5]], hub, axis, reflection=0.0).any()
    assert not wash([[0.3, WALL_Y - 0.01, 0.5]], hub, -axis).any()


def test_the_screen_s_wash_misses_the_pushing_vehicle_s_aerodynamic_points():
    """The experiments' push (level body, tip at the wall, hover rotor speeds): the two wakes
    that blow at the wall meet it 0.5 m below their hubs and run along it in a layer about
    0.09 x 0.5 = 0.05 m thick; the centre of pressure and the hubs are 0.24-0.76 m from the
    wall, so the wash there is under 0.03 m/s for the whole wake (reflection 1), whose
    rotor drag (k_d |w| v) is a few mN. The layer's own speed at the nearest hub's tangential
    distance is about 2 m/s: the points, not the law, make it small."""
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.aerodynamics import make_point_aero_model
    from hexsep.physics.allocation import hover_rotor_speeds

    hexarotor, aero = HexarotorParams(), AeroParams()
    model = make_point_aero_model(aero, hexarotor)
    points = np.array([0.0, WALL_Y - hexarotor.rod_length, 1.0]) + model.points_B()
    thrust = hexarotor.thrust_ratio * hover_rotor_speeds(hexarotor) ** 2
    v = wall_jet_wash(points, points[1:], model.axes, thrust, wall_y=WALL_Y,
                      air_density=aero.air_density, rotor_radius=aero.rotor_radius,
                      reflection=1.0)
    speeds = np.linalg.norm(v, axis=1)
    assert speeds.max() < 0.03
    on_wall = points.copy()
    on_wall[:, 1] = WALL_Y
    layer = wall_jet_wash(on_wall, points[1:], model.axes, thrust, wall_y=WALL_Y,
                          air_density=aero.air_density, rotor_radius=aero.rotor_radius,
                          reflection=1.0)
    assert np.linalg.norm(layer, axis=1).max() > 1.0


def test_wall_wrench_of_the_hexarotor_is_the_sum_over_its_rotors():
    """Level hexarotor 0.4 m from the wall: force and torque are the per-rotor suctions and
    thrust changes summed by hand (np.cross), nothing far from the wall."""
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.aerodynamics import make_point_aero_model, wall_air_wrench
    from hexsep.physics.allocation import rotor_axes, rotor_positions

    hexarotor, aero = HexarotorParams(), AeroParams()
    model = make_point_aero_model(aero, hexarotor)
    air = WallAirParams(enabled=True, min_distance=R, cutoff=1.5)
    speeds = np.array([700.0, 720.0, 740.0, 760.0, 780.0, 800.0])
    x = np.zeros(13)
    x[0], x[4:7] = 1.0, [0.0, 4.6, 1.0]
    p, n = rotor_positions(0.3), rotor_axes(math.radians(45.0))
    tau, F = np.zeros(3), np.zeros(3)
    for i in range(6):
        thrust = 1e-5 * speeds[i] ** 2
        d = 5.0 - (4.6 + p[i, 1])
        f = image_sink_force(thrust, d) * np.array([0.0, 1.0, 0.0])
        cos = -n[i, 1]
        if cos > 0:
            z = max(d / cos, R)
            f = f + (1 / (1 - (R / (4 * z)) ** 2) - 1) * thrust * n[i]
        F += f
        tau += np.cross(p[i], f)
    got = wall_air_wrench(model, x, speeds, air, wall_y=5.0, rotor_radius=R)
    np.testing.assert_allclose(got, np.concatenate([tau, F]), rtol=1e-9, atol=1e-12)
    x[5] = 2.0  # 3 m from the wall
    np.testing.assert_allclose(wall_air_wrench(model, x, speeds, air, wall_y=5.0,
                                               rotor_radius=R), 0.0, atol=1e-15)
