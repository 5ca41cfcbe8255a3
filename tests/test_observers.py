"""The acceleration-based and hybrid wrench observers, and the oracle's stages for each kind.

References are independent of the blocks: Newton's law on a body with known forces, the
first-order recursion written out by hand, and Drake's own Accelerometer reading.
"""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from pydrake.systems.sensors import Accelerometer, Gyroscope

from hexsep.params import HexarotorParams
from hexsep.physics.allocation import hexarotor_allocation, hover_rotor_speeds
from hexsep.systems.acceleration_observer import (
    AccelerationObserver,
    acceleration_force,
    rate_torque,
)
from hexsep.systems.observer_oracle import OracleFilter, observer_force_stages
from hexsep.systems.wrench_observer import WrenchObserver

G = 9.81


def test_a_hovering_vehicle_has_no_external_force():
    """Level hover at the hover speeds: the accelerometer reads +g up, the rotors carry m g."""
    h = HexarotorParams()
    M = hexarotor_allocation(h)
    w = hover_rotor_speeds(h, G)
    F = acceleration_force(np.array([0.0, 0.0, G]), np.zeros(3), w, R_BS=np.eye(3),
                           p_BS=np.zeros(3), M=M, mass=h.mass)
    np.testing.assert_allclose(F, 0.0, atol=1e-9)


def test_an_imu_off_the_centre_on_a_spinning_body_is_corrected():
    """Spinning at w about z with the IMU at r along x, the IMU's point accelerates towards
    the axis (-w^2 r along x): the specific force it reads has that term, and the estimate
    takes it out (an IMU at B would read none)."""
    h = HexarotorParams()
    M = hexarotor_allocation(h)
    w_rotors = hover_rotor_speeds(h, G)
    spin, r = 3.0, 0.1
    f_S = np.array([-spin**2 * r, 0.0, G])
    F = acceleration_force(f_S, np.array([0.0, 0.0, spin]), w_rotors, R_BS=np.eye(3),
                           p_BS=np.array([r, 0.0, 0.0]), M=M, mass=h.mass)
    np.testing.assert_allclose(F, 0.0, atol=1e-9)
    # A rotated mounting: S yawed 90 deg in B; the reading in S is R_SB of the one in B.
    R_BS = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    F = acceleration_force(R_BS.T @ f_S, np.array([0.0, 0.0, spin]), w_rotors, R_BS=R_BS,
                           p_BS=np.array([r, 0.0, 0.0]), M=M, mass=h.mass)
    np.testing.assert_allclose(F, 0.0, atol=1e-9)


def test_the_rate_torque_is_eulers_equation():
    """A body with I = diag(1, 2, 3) spinning at w = (1, 0, 1) gains dw = (0, 0.1, 0) in 0.1 s
    with no rotors: the external torque is I dw/dt + w x (I w) = (0, 2, 0) + (0, -2, 0) + ..."""
    inertia = np.diag([1.0, 2.0, 3.0])
    w0, w1 = np.array([1.0, 0.0, 1.0]), np.array([1.0, 0.1, 1.0])
    tau = rate_torque(w1, w0, np.zeros(6), inertia=inertia, M=np.zeros((6, 6)), dt=0.1)
    # I dw/dt = (0, 2, 0); w1 x (I w1) = (1, .1, 1) x (1, .2, 3) = (0.1, -2, 0.1)
    np.testing.assert_allclose(tau, [0.1, 0.0, 0.1], atol=1e-12)


def _free_body(*, period: float, force, torque, kind: str, gain_a: float, gain_0: float):
    """A free body (gravity on, no rotors) pushed by a constant external wrench from t = 0,
    read by Drake's Accelerometer and Gyroscope and observed by ``kind``."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=period), builder)
    mass, inertia = 2.0, np.diag([0.05, 0.06, 0.09])
    body = plant.AddRigidBody("B", SpatialInertia(mass, np.zeros(3), UnitInertia(
        *(np.diag(inertia) / mass))))
    plant.Finalize()
    wrench = builder.AddSystem(ConstantVectorSource(np.r_[torque, force]))
    builder.Connect(wrench.get_output_port(), plant.get_applied_generalized_force_input_port())
    accel = builder.AddSystem(Accelerometer(body, RigidTransform(),
                                            plant.gravity_field().gravity_vector()))
    gyro = builder.AddSystem(Gyroscope(body, RigidTransform()))
    for sensor in (accel, gyro):
        builder.Connect(plant.get_body_poses_output_port(), sensor.get_body_poses_input_port())
        builder.Connect(plant.get_body_spatial_velocities_output_port(),
                        sensor.get_body_velocities_input_port())
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    accel.get_body_accelerations_input_port())
    speeds = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    M = np.zeros((6, 6))  # no rotors: W_p = 0
    if kind == "momentum":
        observer = builder.AddSystem(WrenchObserver(
            M_model=M, mass=mass, inertia=inertia, gain=[gain_0] * 6, period=period))
    else:
        observer = builder.AddSystem(AccelerationObserver(
            kind=kind, M_model=M, mass=mass, inertia=inertia, acceleration_gain=gain_a,
            momentum_gain=[gain_0] * 6, period=period))
        builder.Connect(accel.get_measurement_output_port(), observer.GetInputPort("accel"))
        builder.Connect(gyro.get_measurement_output_port(), observer.GetInputPort("gyro"))
    builder.Connect(plant.get_state_output_port(), observer.GetInputPort("plant_state"))
    builder.Connect(speeds.get_output_port(), observer.GetInputPort("rotor_speeds"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    return simulator, diagram, observer, simulator.get_mutable_context()


@pytest.mark.parametrize("kind", ["acceleration", "hybrid"])
def test_an_acceleration_observer_follows_a_step_force_as_its_filter_says(kind):
    """A step force F from t = 0: after the updates at 0, T, ..., n T the estimate is
    F (1 - (1 - T K_a)^(n+1)): the accelerometer reads the step's own acceleration, with no
    delay; the momentum observer at K_0 lags as (1 - T K_0)^(n+1). With K_a = 50 and K_0 = 15
    1/s, after 0.1 s the first is within 0.6 % of F and the second short by 21 %."""
    T, K_a, K_0 = 0.0025, 50.0, 15.0
    F = np.array([1.0, -2.0, 2.0 * G + 3.0])  # N in W; with no rotors, all of it external
    simulator, diagram, observer, context = _free_body(
        period=T, force=F, torque=np.zeros(3), kind=kind, gain_a=K_a, gain_0=K_0)
    port = observer.GetOutputPort("force_hat")
    for n in (8, 40):  # mid-rise (0.61 F; 0.52 F at K_a = 40), then settled
        simulator.AdvanceTo(n * T + 1e-9)
        estimate = port.Eval(observer.GetMyContextFromRoot(context))
        # The body does not rotate (no torque): B stays W.
        np.testing.assert_allclose(estimate, F * (1.0 - (1.0 - T * K_a) ** (n + 1)), rtol=1e-6)
    assert np.linalg.norm(estimate - F) < 0.01 * np.linalg.norm(F)


def test_the_momentum_observer_lags_the_same_step():
    """The thesis's observer on the same step: along x and y, where its model rate is 0, the
    estimate is (1 - T K_0) (1 - (1 - T K_0)^(n+1)) F. The recursion's (1 - T K_0)^(n+1) lag,
    and a shortfall of T K_0 times the momentum's rate: its update reads the momentum after
    the plant's step of the same instant (hexsep.systems.acceleration_observer explains)."""
    T, K_0 = 0.0025, 15.0
    F = np.array([1.0, -2.0, 2.0 * G + 3.0])
    simulator, diagram, observer, context = _free_body(
        period=T, force=F, torque=np.zeros(3), kind="momentum", gain_a=50.0, gain_0=K_0)
    n = 40
    simulator.AdvanceTo(n * T + 1e-9)
    estimate = observer.GetOutputPort("force_hat").Eval(observer.GetMyContextFromRoot(context))
    a = T * K_0
    np.testing.assert_allclose(estimate[:2], (1 - a) * (1 - (1 - a) ** (n + 1)) * F[:2],
                               rtol=1e-6)
    assert 1.0 - estimate[0] / F[0] > 0.2  # still short by a fifth after 0.1 s


@pytest.mark.parametrize("kind", ["acceleration", "hybrid"])
def test_a_step_torque_is_estimated(kind):
    """A step torque about x on a body at rest: the hybrid's torque follows the momentum
    recursion, tau (1 - (1 - T K_0)^(n+1)), without the thesis observer's shortfall; the
    acceleration kind's follows K_a."""
    T, K_a, K_0 = 0.0025, 50.0, 15.0
    tau = np.array([0.02, 0.0, 0.0])
    F = np.array([0.0, 0.0, 2.0 * G])  # holds the body against gravity
    simulator, diagram, observer, context = _free_body(
        period=T, force=F, torque=tau, kind=kind, gain_a=K_a, gain_0=K_0)
    n = 60
    simulator.AdvanceTo(n * T + 1e-9)
    wrench = observer.GetOutputPort("wrench_hat").Eval(observer.GetMyContextFromRoot(context))
    gain = K_0 if kind == "hybrid" else K_a
    expected = tau[0] * (1.0 - (1.0 - T * gain) ** (n + 1))
    assert wrench[0] == pytest.approx(expected, rel=1e-4)
    np.testing.assert_allclose(wrench[1:3], 0.0, atol=2e-4)
    # The force holding the body up, in B: its size is m g whichever way B has turned.
    assert np.linalg.norm(wrench[3:]) == pytest.approx(2.0 * G, rel=0.01)


def test_the_oracle_runs_each_kinds_stages_in_cascade():
    """Two stages of gains k1, k2 on a constant input u from 0: the first stage is
    u (1 - (1 - T k1)^n); the second, the convolution of the two first-order responses,
    written out here as its own recursion on the first stage's values."""
    T = 0.0025
    stages = observer_force_stages(kind="hybrid", momentum_gain=[15.0] * 6,
                                   acceleration_gain=50.0, imu_cutoff_hz=30.0, period=T)
    k1 = (1 - math.exp(-2 * math.pi * 30.0 * T)) / T
    assert stages == [(k1,) * 3, (50.0,) * 3]
    assert observer_force_stages(kind="momentum", momentum_gain=[1, 2, 3, 4, 5, 6],
                                 acceleration_gain=50.0, imu_cutoff_hz=30.0,
                                 period=T) == [(4.0, 5.0, 6.0)]
    assert observer_force_stages(kind="acceleration", momentum_gain=[15.0] * 6,
                                 acceleration_gain=40.0, imu_cutoff_hz=None,
                                 period=T) == [(40.0,) * 3]
    oracle = OracleFilter(stages=stages, period=T)
    context = oracle.CreateDefaultContext()
    u = np.zeros(OracleFilter.SIZE)
    u[0] = 1.0  # identity quaternion: B = W
    u[16:19] = [1.0, 2.0, -1.0]  # contact force in W
    u[19:22] = [0.5, 0.0, 0.0]  # air force in W
    oracle.get_input_port().FixValue(context, u)
    simulator = Simulator(oracle, context)
    n = 30
    simulator.AdvanceTo(n * T - 1e-9)  # n updates, at 0, T, ..., (n - 1) T
    y1, y2 = np.zeros(3), np.zeros(3)
    for _ in range(n):
        y1_next = y1 + T * k1 * (u[16:19] - y1)
        y2 = y2 + T * 50.0 * (y1_next - y2)
        y1 = y1_next
    inte = oracle.GetOutputPort("F_inte_filt").Eval(context)
    dist = oracle.GetOutputPort("F_dist_filt").Eval(context)
    np.testing.assert_allclose(inte, y2, rtol=1e-12)
    np.testing.assert_allclose(dist, y2 * (u[16:19] + u[19:22]) / u[16:19], rtol=1e-12)


@pytest.mark.parametrize("kind", ["acceleration", "hybrid"])
def test_the_blocks_update_is_the_pure_functions_composed(kind):
    """One update of the block (Python floats) against acceleration_force,
    momentum_torque_step / rate_torque and first_order_step (numpy) on random inputs."""
    from hexsep.physics.kinematics import rotation_from_quaternion
    from hexsep.systems.acceleration_observer import first_order_step, momentum_torque_step

    rng = np.random.default_rng(7)
    h = HexarotorParams()
    M = hexarotor_allocation(h)
    R_BS = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    R_BS *= np.sign(np.linalg.det(R_BS))
    p_BS = rng.normal(size=3) * 0.05
    inertia = np.diag(h.inertia)
    observer = AccelerationObserver(kind=kind, M_model=M, mass=h.mass, inertia=inertia,
                                    acceleration_gain=50.0, momentum_gain=[15.0] * 6,
                                    period=0.0025, R_BS=R_BS, p_BS=p_BS)
    context = observer.CreateDefaultContext()
    q = rng.normal(size=4)
    x = np.r_[q, rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)]
    speeds, f_S = rng.uniform(600, 900, size=6), rng.normal(size=3) + [0, 0, G]
    xd = rng.normal(size=9)
    observer.GetInputPort("plant_state").FixValue(context, x)
    observer.GetInputPort("rotor_speeds").FixValue(context, speeds)
    observer.GetInputPort("accel").FixValue(context, f_S)
    observer.GetInputPort("gyro").FixValue(context, np.zeros(3))
    context.SetDiscreteState(xd)
    new = observer.EvalUniquePeriodicDiscreteUpdate(context).value()
    w_B = rotation_from_quaternion(q).T @ x[7:10]
    F = acceleration_force(f_S, w_B, speeds, R_BS=R_BS, p_BS=p_BS, M=M, mass=h.mass)
    expected = first_order_step(xd[:3], F, 50.0, 0.0025)
    if kind == "hybrid":
        torque = momentum_torque_step(xd[3:6], xd[6:9], speeds, inertia=inertia, M=M,
                                      K_0=np.full(3, 15.0), dt=0.0025)
    else:
        torque = first_order_step(xd[3:6], rate_torque(w_B, xd[6:9], speeds, inertia=inertia,
                                                       M=M, dt=0.0025), 50.0, 0.0025)
    np.testing.assert_allclose(new, np.r_[expected, torque, w_B], rtol=1e-12, atol=1e-12)


@pytest.fixture(scope="module")
def flights_by_kind():
    """wind_45 to 30 s (first contact near 19.7 s) with ideal sensors, once per observer."""
    from hexsep.scenario import LoadScenario
    from hexsep.simulate import Simulate

    runs = {}
    for kind in ("momentum", "hybrid", "acceleration"):
        s = LoadScenario("wind_45", overrides=[f"{{observer: {{kind: {kind}}}}}",
                                               "{duration: 30.0}"])
        runs[kind] = Simulate(s, plots=False, replay_methods=False).series
    return runs


@pytest.mark.parametrize("kind", ["momentum", "hybrid", "acceleration"])
def test_the_oracle_runs_each_observers_own_dynamics_in_the_loop(flights_by_kind, kind):
    """With ideal sensors and the plant's own tilt, an observer's own error against the
    oracle's F_dist_filt is what its model and rates leave (below 0.1 N RMS from the first
    contact on), while the oracles of two kinds differ by more than that: an oracle running
    another kind's dynamics would fail this."""
    series = flights_by_kind[kind]
    contact = series["t"] >= 19.5
    own = series["F_obse"][contact] - series["F_dist_filt"][contact]
    assert np.sqrt(np.mean(np.sum(own**2, axis=1))) < 0.1
    other = "hybrid" if kind == "momentum" else "momentum"
    gap = series["F_dist_filt"][contact] - flights_by_kind[other]["F_dist_filt"][contact]
    assert np.sqrt(np.mean(np.sum(gap**2, axis=1))) > 0.15
