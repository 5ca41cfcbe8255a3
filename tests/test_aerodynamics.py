"""Airspeed aerodynamics: body and rotor drag, torques, frames, and the power telemetry."""

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix
from scipy.stats import chi2

from hexsep.params import AeroParams, HexarotorParams
from hexsep.physics.aerodynamics import aerodynamic_wrench, body_drag, make_aero_model, rotor_drag
from hexsep.physics.rotor_power import induced_velocity, profile_power_coefficient, rotor_power
from hexsep.systems.aerodynamics import AerodynamicWrench
from hexsep.systems.power_sensor import RotorPowerSensor

H = HexarotorParams()
K_D, K_Z = 1.85e-4, 3.6e-4


def _state(yaw: float = 0.0, v_W=(0, 0, 0), w_W=(0, 0, 0)) -> np.ndarray:
    q = RotationMatrix(RollPitchYaw(0.0, 0.0, yaw)).ToQuaternion()
    return np.concatenate([[q.w(), q.x(), q.y(), q.z()], [0, 0, 1.0], w_W, v_W])


def test_zero_airspeed_gives_zero_wrench():
    model = make_aero_model(AeroParams(), H)
    W = aerodynamic_wrench(model, np.zeros(3), np.zeros(3), np.full(6, 760.0))
    np.testing.assert_array_equal(W, np.zeros(6))


def test_one_rotor_hand_computed():
    # Rotor 0: hub p = (0.3, 0, 0), tilted +45 deg about its arm (x): n = (0, -1/sqrt2, 1/sqrt2).
    # Air (0, 2, 0) m/s, 800 rad/s: n.v = -sqrt2, so
    # F = 800 (k_d (0, 2, 0) + (k_z - k_d) n (-sqrt2)) = 800 (0, k_d + k_z, -(k_z - k_d))
    #   = (0, 0.436, -0.140) N;  tau = p x F = (0, -0.3 F_z, 0.3 F_y) = (0, 0.042, 0.1308) N m.
    F_hand = np.array([0.0, 800 * (K_D + K_Z), -800 * (K_Z - K_D)])
    tau_hand = np.array([0.0, -0.3 * F_hand[2], 0.3 * F_hand[1]])
    np.testing.assert_allclose(F_hand, [0.0, 0.436, -0.140], atol=1e-12)
    n0 = np.array([0.0, -1 / math.sqrt(2), 1 / math.sqrt(2)])
    np.testing.assert_allclose(rotor_drag([0, 2, 0], 800.0, n0, K_D, K_Z), F_hand, atol=1e-15)
    model = make_aero_model(AeroParams(drag_area=[0, 0, 0], rotor_drag=K_D,
                                       rotor_inflow_drag=K_Z), H)
    W = aerodynamic_wrench(model, np.array([0.0, 2.0, 0.0]), np.zeros(3),
                           np.array([800.0, 0, 0, 0, 0, 0]))
    np.testing.assert_allclose(W[3:], F_hand, atol=1e-14)
    np.testing.assert_allclose(W[:3], tau_hand, atol=1e-14)


def test_rotor_airspeed_includes_the_hub_velocity_from_rotation():
    # Yawing at 1 rad/s in still air, hub 0 at (0.3, 0, 0) moves at (0, 0.3, 0): its air is
    # (0, -0.3, 0) relative to it, the drag opposes the motion.
    model = make_aero_model(AeroParams(drag_area=[0, 0, 0]), H)
    W = aerodynamic_wrench(model, np.zeros(3), np.array([0.0, 0.0, 1.0]),
                           np.array([800.0, 0, 0, 0, 0, 0]))
    n0 = np.array([0.0, -1 / math.sqrt(2), 1 / math.sqrt(2)])
    F = rotor_drag([0, -0.3, 0], 800.0, n0, K_D, K_Z)
    np.testing.assert_allclose(W[3:], F, atol=1e-15)
    assert W[2] < 0  # yaw damping


def test_rotor_drag_flips_with_in_plane_airspeed_and_scales_with_speed():
    n = np.array([0.3, -0.4, math.sqrt(1 - 0.25)])
    v = np.array([1.0, 2.0, 0.5])
    v_plane = v - n * (n @ v)
    F = rotor_drag(v_plane, 600.0, n, K_D, K_Z)
    np.testing.assert_allclose(F, 600.0 * K_D * v_plane, rtol=1e-12)  # in-plane: k_d only
    np.testing.assert_allclose(rotor_drag(-v_plane, 600.0, n, K_D, K_Z), -F, rtol=1e-12)
    np.testing.assert_allclose(rotor_drag(v_plane, 1200.0, n, K_D, K_Z), 2 * F, rtol=1e-12)
    assert F @ v_plane > 0  # along the air's velocity: a wind pushes the rotor downwind


def test_body_drag_and_its_torque_at_the_centre_of_pressure():
    # rho/2 |v| CdA v: v = (3, 0, 4) m/s (|v| = 5), CdA = (0.02, 0.03, 0.05) m^2, rho 1.2.
    F = body_drag([3.0, 0.0, 4.0], 1.2, [0.02, 0.03, 0.05])
    np.testing.assert_allclose(F, [0.6 * 5 * 0.02 * 3, 0.0, 0.6 * 5 * 0.05 * 4])
    p_BCp = [0.0, 0.1, -0.05]
    model = make_aero_model(AeroParams(air_density=1.2, drag_area=[0.02, 0.03, 0.05],
                                       p_BCp=p_BCp, rotor_drag=0.0, rotor_inflow_drag=0.0), H)
    W = aerodynamic_wrench(model, np.array([3.0, 0.0, 4.0]), np.zeros(3), np.full(6, 700.0))
    np.testing.assert_allclose(W[3:], F, atol=1e-15)
    np.testing.assert_allclose(W[:3], np.cross(p_BCp, F), atol=1e-15)  # lever arm x force


def test_torque_is_lever_arm_times_force_for_every_rotor():
    model = make_aero_model(AeroParams(drag_area=[0, 0, 0]), H)
    from hexsep.physics.allocation import rotor_positions

    rng = np.random.default_rng(3)
    for i, p in enumerate(rotor_positions(H.arm_length)):
        speeds = np.zeros(6)
        speeds[i] = 700.0
        W = aerodynamic_wrench(model, rng.normal(size=3), np.zeros(3), speeds)
        np.testing.assert_allclose(W[:3], np.cross(p, W[3:]), atol=1e-15)


def test_wind_along_x_on_a_yawed_body_gives_the_right_force_in_B():
    # Yaw 90 deg: body x points along world +y, body y along world -x. A wind of 2 m/s along
    # world +x is (0, -2, 0) in B; body drag only, CdA_y = 0.04 m^2:
    # F_B = rho/2 * 2 * 0.04 * (0, -2, 0) = (0, -0.098, 0) N, F_W = (+0.098, 0, 0) N.
    aero = AeroParams(drag_area=[0.01, 0.04, 0.05], p_BCp=[0, 0, 0], rotor_drag=0.0,
                      rotor_inflow_drag=0.0)
    system = AerodynamicWrench(aero=aero, hexarotor=H)
    context = system.CreateDefaultContext()
    system.GetInputPort("plant_state").FixValue(context, _state(yaw=math.pi / 2))
    system.GetInputPort("rotor_speeds").FixValue(context, np.full(6, 760.0))
    system.GetInputPort("v_wind_W").FixValue(context, [2.0, 0.0, 0.0])
    F_B = system.GetOutputPort("F_aero_B").Eval(context)
    np.testing.assert_allclose(F_B, [0.0, -0.5 * 1.225 * 2 * 0.04 * 2, 0.0], atol=1e-14)
    np.testing.assert_allclose(system.GetOutputPort("F_aero_W").Eval(context),
                               [0.5 * 1.225 * 2 * 0.04 * 2, 0.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(system.GetOutputPort("v_wind_W").Eval(context), [2.0, 0, 0])
    # The plant's generalized force: [torque; force] in W at the body origin (Cp there: no
    # torque).
    np.testing.assert_allclose(system.GetOutputPort("generalized_force").Eval(context),
                               [0.0, 0.0, 0.0, 0.098, 0.0, 0.0], atol=1e-14)
    # Moving with the wind: no airspeed, no force.
    system.GetInputPort("plant_state").FixValue(context, _state(yaw=math.pi / 2, v_W=(2, 0, 0)))
    np.testing.assert_allclose(system.GetOutputPort("F_aero_W").Eval(context), 0.0, atol=1e-15)


def test_mean_force_of_the_scenarios_is_about_two_newtons():
    # The scenarios' 1.9 m/s at hover: rotor drag sum_i |w_h| K_i, horizontal part
    # (4.5 k_d + 1.5 k_z) |w_h| (six rotors tilted 45 deg), plus rho/2 CdA V^2.
    model = make_aero_model(AeroParams(), H)
    w_h = 760.30
    V = 1.9
    W = aerodynamic_wrench(model, np.array([V, 0.0, 0.0]), np.zeros(3), np.full(6, w_h))
    hand = (4.5 * K_D + 1.5 * K_Z) * w_h * V + 0.5 * 1.225 * 0.025 * V**2
    assert W[3] == pytest.approx(hand, rel=1e-4)
    assert W[3] == pytest.approx(2.04, abs=0.01)


def test_induced_velocity_classical_limits():
    v_h = 7.0
    assert induced_velocity(v_h, 0.0, 0.0) == pytest.approx(v_h)  # hover
    V_c = 3.0  # climb: v_z = -V_c, v_i = -V_c/2 + sqrt(V_c^2/4 + v_h^2)
    assert induced_velocity(v_h, -V_c, 0.0) == pytest.approx(-V_c / 2 + math.sqrt(V_c**2 / 4
                                                                                  + v_h**2))
    assert induced_velocity(v_h, 0.0, 200.0) == pytest.approx(v_h**2 / 200.0, rel=1e-3)  # Glauert


def test_hover_power_equals_the_shaft_power_of_the_moment_model():
    a = AeroParams()
    k_p = profile_power_coefficient(H.thrust_ratio, H.moment_ratio, a.air_density, a.rotor_radius)
    w = 760.0
    P = rotor_power(w, np.zeros(3), np.array([0, 0, 1.0]), thrust_ratio=H.thrust_ratio,
                    k_z=a.rotor_inflow_drag, air_density=a.air_density,
                    rotor_radius=a.rotor_radius, k_p=k_p)
    assert P == pytest.approx(H.moment_ratio * w**3, rel=1e-9)  # Q w = k_m w^3
    # climbing at 2 m/s into still air, no inflow thrust change: P = T (v_i + V_c) + k_p w^3
    T = H.thrust_ratio * w**2
    v_h = math.sqrt(T / (2 * a.air_density * math.pi * a.rotor_radius**2))
    v_i = -1.0 + math.sqrt(1.0 + v_h**2)
    P = rotor_power(w, np.array([0, 0, -2.0]), np.array([0, 0, 1.0]),
                    thrust_ratio=H.thrust_ratio, k_z=0.0, air_density=a.air_density,
                    rotor_radius=a.rotor_radius, k_p=k_p)
    assert P == pytest.approx(T * (v_i + 2.0) + k_p * w**3, rel=1e-9)


def test_power_sensor_sees_the_wind_along_six_axes_and_is_seeded():
    # Ideal momentum theory (kappa = 1, no motor and ESC losses): hover power is k_m w^3.
    a = AeroParams(power_noise=0.0, induced_power_factor=1.0, power_offset=[0.0] * 6)
    sensor = RotorPowerSensor(aero=a, hexarotor=H, seed=1)
    context = sensor.CreateDefaultContext()
    sensor.GetInputPort("plant_state").FixValue(context, _state())
    sensor.GetInputPort("rotor_speeds").FixValue(context, np.full(6, 760.0))
    sensor.GetInputPort("v_wind_W").FixValue(context, [0.0, 0.0, 0.0])
    still = sensor.GetOutputPort("rotor_power").Eval(context).copy()
    np.testing.assert_allclose(still, H.moment_ratio * 760.0**3, rtol=1e-9)
    sensor.GetInputPort("v_wind_W").FixValue(context, [2.0, 0.0, 0.0])
    windy = sensor.GetOutputPort("rotor_power").Eval(context)
    # In-plane inflow lowers every rotor's induced power; rotors 0 and 3 (arms along x) see
    # no axial inflow, the others +-1.22 m/s: the pattern repeats with the 180 deg symmetry.
    assert np.all(windy < still[0]) and np.ptp(windy) > 0.1
    np.testing.assert_allclose(windy[:3], windy[3:], rtol=1e-12)
    noisy = RotorPowerSensor(aero=AeroParams(power_noise=0.5, induced_power_factor=1.0,
                                             power_offset=[0.0] * 6), hexarotor=H, seed=1)
    c2 = noisy.CreateDefaultContext()
    for port, value in [("plant_state", _state()), ("rotor_speeds", np.full(6, 760.0)),
                        ("v_wind_W", [0.0, 0.0, 0.0])]:
        noisy.GetInputPort(port).FixValue(c2, value)
    n1 = noisy.GetOutputPort("rotor_power").Eval(c2) - still
    # The noise's spread is the configured 0.5 W: over 400 telemetry periods x 6 rotors
    # (n = 2400 draws), (n - 1) s^2 / sigma^2 is chi-square(n - 1) for Gaussian noise, so
    # s / sigma lies in [0.963, 1.038] with 99.9 % (computed below); the mean is 0 within
    # 3.3 sigma / sqrt(n) = 0.034 W. Inside a period the value is held. (Independence across
    # periods: test_telemetry_noise_of_consecutive_periods_is_independent.)
    n_periods, period = 400, AeroParams().power_sample_period
    draws = []
    for k in range(n_periods):
        c2.SetTime((k + 0.5) * period)
        draws.append(noisy.GetOutputPort("rotor_power").Eval(c2) - still)
        if k < 3:  # held from k T to (k + 1) T
            c2.SetTime(k * period + 1e-6)
            np.testing.assert_allclose(noisy.GetOutputPort("rotor_power").Eval(c2) - still,
                                       draws[-1], rtol=0, atol=1e-12)
    draws = np.array(draws).ravel()
    n = draws.size
    lo, hi = np.sqrt(chi2.ppf([0.0005, 0.9995], n - 1) / (n - 1))
    assert lo * 0.5 < np.std(draws, ddof=1) < hi * 0.5, (np.std(draws, ddof=1), lo, hi)
    assert abs(draws.mean()) < 3.3 * 0.5 / np.sqrt(n)
    c2.SetTime(0.0)
    c3 = noisy.CreateDefaultContext()
    for port, value in [("plant_state", _state()), ("rotor_speeds", np.full(6, 760.0)),
                        ("v_wind_W", [0.0, 0.0, 0.0])]:
        noisy.GetInputPort(port).FixValue(c3, value)
    np.testing.assert_array_equal(noisy.GetOutputPort("rotor_power").Eval(c3) - still, n1)


def test_telemetry_noise_of_consecutive_periods_is_independent():
    """Each (sample, rotor) is its own standard normal: no value repeats, and the lag-1
    correlation between any two rotors' series is within 4 / sqrt(n) of 0."""
    from hexsep.physics.noise import telemetry_noise

    draws = np.array([telemetry_noise(12345, k, 6) for k in range(400)])
    assert len(np.unique(draws)) == draws.size
    C = np.corrcoef(draws[1:].T, draws[:-1].T)[:6, 6:]  # corr(rotor i at k+1, rotor j at k)
    assert np.abs(C).max() < 4 / np.sqrt(399), np.abs(C).max()


# Wind that depends on position ------------------------------------------------------------
def _random_state(rng):
    from hexsep.physics.kinematics import rotation_from_quaternion  # noqa: F401

    x = np.zeros(13)
    q = rng.normal(size=4)
    x[0:4] = q / np.linalg.norm(q)
    x[4:7] = rng.normal(size=3)
    x[7:13] = rng.normal(size=6)
    return x


def test_seven_equal_winds_give_the_uniform_wind_wrench():
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.aerodynamics import (
        aerodynamic_wrench_points,
        aerodynamic_wrench_W,
        make_point_aero_model,
        point_airspeeds_B,
    )

    aero, hexarotor = AeroParams(), HexarotorParams()
    uniform, points = make_aero_model(aero, hexarotor), make_point_aero_model(aero, hexarotor)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, wind, speeds = _random_state(rng), rng.normal(size=3), rng.uniform(100, 1200, 6)
        _, expected_B = aerodynamic_wrench_W(uniform, x, wind, speeds)
        got = aerodynamic_wrench_points(points, point_airspeeds_B(points, x, np.tile(wind, 7)),
                                        speeds)
        np.testing.assert_allclose(got, expected_B, rtol=1e-10, atol=1e-12)


def test_wind_at_one_hub_drags_only_that_rotor():
    """Still air but 2 m/s along the thrust axis n_1 and 1 m/s across it at hub 1 of a level,
    resting body: F = |w_1| (k_z * 2 n_1 + k_d * 1 t), torque p_1 x F."""
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.aerodynamics import (
        aerodynamic_wrench_points,
        make_point_aero_model,
        point_airspeeds_B,
    )
    from hexsep.physics.allocation import rotor_axes, rotor_positions

    aero, hexarotor = AeroParams(), HexarotorParams()
    model = make_point_aero_model(aero, hexarotor)
    n = rotor_axes(np.radians(45.0))[1]
    t = np.cross(n, [0.0, 0.0, 1.0])
    t /= np.linalg.norm(t)
    x = np.zeros(13)
    x[0] = 1.0
    winds = np.zeros((7, 3))
    winds[2] = 2.0 * n + 1.0 * t
    speeds = np.full(6, 800.0)
    F = 800.0 * (aero.rotor_inflow_drag * 2.0 * n + aero.rotor_drag * 1.0 * t)
    tau = np.cross(rotor_positions(0.3)[1], F)
    got = aerodynamic_wrench_points(model, point_airspeeds_B(model, x, winds), speeds)
    np.testing.assert_allclose(got, np.concatenate([tau, F]), rtol=1e-12, atol=1e-15)
