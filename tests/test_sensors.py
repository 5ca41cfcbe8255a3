"""The vehicle's sensors: IMU, state estimate, ESC telemetry, against independent maths.

Readings are checked against rigid-body kinematics done here (specific force F/m, the lever
arm's centripetal term, the mounting rotation from scipy's Euler angles), the noise against
the integral of its spectrum, the vibration against a numerical solution of the low-pass ODE,
the DShot frames against hand-worked values. "Logged" values are what a log (a publish at t)
sees; "probed" values what a block updating at t sees (a controller): both must agree.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput
from scipy.integrate import quad, solve_ivp
from scipy.spatial.transform import Rotation

from hexsep.params import EscTelemetryParams, ImuParams, StateEstimateParams
from hexsep.physics.sensing import (
    dshot_decode,
    dshot_encode,
    dshot_period_us,
    dshot_speed,
    filtered_noise_std,
    lowpass_response,
)
from hexsep.systems.esc_telemetry import EscTelemetry
from hexsep.systems.imu import Imu, ImuReadout
from hexsep.systems.state_estimate import StateEstimate

H = 0.005  # [s] plant step
MASS = 2.0  # [kg]
GRAVITY = 9.81  # [m/s^2], Drake's default


class Probe(LeafSystem):
    """Stores, at its update every ``period``, the input it sees (as a controller would); its
    output shows the value stored at the last update."""

    def __init__(self, size: int, period: float = H):
        super().__init__()
        self._input = self.DeclareVectorInputPort("u", size)
        state = self.DeclareDiscreteState(size)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period, 0.0, lambda c, d: d.set_value(0, self._input.Eval(c)))
        self.DeclareStateOutputPort("y", state)


class Staircase(LeafSystem):
    """A discrete source (like the rotors' block): 700 + 3 k + i [rad/s] on output i after its
    k-th update, every ``period``."""

    def __init__(self, period: float):
        super().__init__()
        state = self.DeclareDiscreteState(700.0 + np.arange(6.0))
        self.DeclarePeriodicDiscreteUpdateEvent(
            period, 0.0, lambda c, d: d.set_value(0, c.get_discrete_state(0).value() + 3.0))
        self.DeclareStateOutputPort("y", state)


def rotation_BS(rpy_deg) -> np.ndarray:
    """R_BS of roll-pitch-yaw angles [deg]: fixed axes x, y, z (R = R_z R_y R_x), by scipy."""
    return Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix()


def rotation_WB(q_wxyz) -> np.ndarray:
    w, x, y, z = q_wxyz
    return Rotation.from_quat([x, y, z, w]).as_matrix()


def free_body_loop(*, force_W=(0.0, 0.0, MASS * GRAVITY), q0=(1.0, 0, 0, 0), w0=(0.0, 0, 0),
                   imu: ImuParams | None = None, ideal: bool = True, estimate=None,
                   speeds=(0.0,) * 6, seed: int = 3):
    """A sphere of MASS (discrete plant, step H) under the constant non-gravitational force
    ``force_W`` [N] in W, initial attitude ``q0`` and angular velocity ``w0`` [rad/s] in W,
    carrying an Imu (and a StateEstimate fed by its gyro when ``estimate`` is given). Returns
    (simulator, {name: (logged (n, k) array getter, probed getter)})."""
    imu = imu or ImuParams(sample_period=H)
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=H), builder)
    body = plant.AddRigidBody("ball", SpatialInertia(
        MASS, np.zeros(3), UnitInertia.SolidSphere(0.1)))
    plant.Finalize()
    force = builder.AddSystem(ConstantVectorSource(np.concatenate([np.zeros(3), force_W])))
    builder.Connect(force.get_output_port(), plant.get_applied_generalized_force_input_port())
    unit = builder.AddNamedSystem("imu", Imu(
        imu, body=body, hover_speed=700.0, tilt_deg=30.0, seed=seed, ideal=ideal))
    for name in ("body_poses", "body_spatial_velocities", "body_spatial_accelerations"):
        builder.Connect(plant.GetOutputPort(name), unit.GetInputPort(name))
    rotor = builder.AddSystem(ConstantVectorSource(np.asarray(speeds, dtype=float)))
    builder.Connect(rotor.get_output_port(), unit.GetInputPort("rotor_speeds"))
    signals = {"plant": plant.get_state_output_port(), "accel": unit.GetOutputPort("accel"),
               "gyro": unit.GetOutputPort("gyro")}
    if estimate is not None:
        est = builder.AddNamedSystem("estimate", StateEstimate(
            estimate, R_BS=unit.X_BS().rotation().matrix(), time_step=H, seed=seed))
        builder.Connect(plant.get_state_output_port(), est.GetInputPort("plant_state"))
        builder.Connect(unit.GetOutputPort("gyro"), est.GetInputPort("gyro"))
        signals["estimate"] = est.GetOutputPort("state")
    sinks = {}
    for name, port in signals.items():
        probe = builder.AddSystem(Probe(port.size()))
        builder.Connect(port, probe.get_input_port())
        sinks[name] = (LogVectorOutput(port, builder, H),
                       LogVectorOutput(probe.get_output_port(), builder, H))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetFreeBodyPose(context, body, _pose(q0))
    plant.SetFreeBodySpatialVelocity(context, body, _twist(w0))

    def logs(name):
        logged, probed = sinks[name]
        root = simulator.get_context()
        # Probe row k + 1 holds what the probe's update at t_k saw.
        return logged.FindLog(root).data().T, probed.FindLog(root).data().T[1:]

    return simulator, logs


def _pose(q) -> RigidTransform:
    return RigidTransform(Quaternion(np.asarray(q) / np.linalg.norm(q)), np.zeros(3))


def _twist(w) -> SpatialVelocity:
    return SpatialVelocity(np.asarray(w, dtype=float), np.zeros(3))


def readout_loop(params: ImuParams, *, accel_S=(0.0, 0.0, GRAVITY), gyro_S=(0.0, 0.0, 0.0),
                 speeds=(0.0,) * 6, seed: int = 0, R_SB=None, time_step: float = H):
    """An ImuReadout on constant inputs, its outputs logged every ``time_step``; returns
    (simulator, readout, accel log getter, gyro log getter)."""
    builder = DiagramBuilder()
    readout = builder.AddNamedSystem("readout", ImuReadout(
        params, R_SB=np.eye(3) if R_SB is None else R_SB, hover_speed=700.0, tilt_deg=30.0,
        seed=seed, time_step=time_step))
    for name, value in (("accel_S", accel_S), ("gyro_S", gyro_S), ("rotor_speeds", speeds)):
        source = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
        builder.Connect(source.get_output_port(), readout.GetInputPort(name))
    accel = LogVectorOutput(readout.GetOutputPort("accel"), builder, time_step)
    gyro = LogVectorOutput(readout.GetOutputPort("gyro"), builder, time_step)
    simulator = Simulator(builder.Build())
    return (simulator, readout, lambda: accel.FindLog(simulator.get_context()).data().T,
            lambda: gyro.FindLog(simulator.get_context()).data().T)


QUIET = dict(accel_noise_density=0.0, gyro_noise_density=0.0, accel_bias=0.0, gyro_bias=0.0,
             accel_bias_walk=0.0, gyro_bias_walk=0.0, vibration=0.0)


# Ports ------------------------------------------------------------------------------------


def test_port_names_and_sizes():
    simulator, _ = free_body_loop(estimate=StateEstimateParams())
    diagram = simulator.get_system()
    imu = diagram.GetSubsystemByName("imu")
    assert [imu.get_input_port(i).get_name() for i in range(imu.num_input_ports())] == [
        "body_poses", "body_spatial_velocities", "body_spatial_accelerations", "rotor_speeds"]
    assert imu.GetInputPort("rotor_speeds").size() == 6
    assert [(p.get_name(), p.size()) for p in
            (imu.get_output_port(i) for i in range(imu.num_output_ports()))] == [
        ("accel", 3), ("gyro", 3)]
    est = diagram.GetSubsystemByName("estimate")
    assert [(p.get_name(), p.size()) for p in
            (est.get_input_port(i) for i in range(est.num_input_ports()))] == [
        ("plant_state", 13), ("gyro", 3)]
    assert [(p.get_name(), p.size()) for p in
            (est.get_output_port(i) for i in range(est.num_output_ports()))] == [("state", 13)]
    esc = EscTelemetry(EscTelemetryParams(), seed=0)
    assert (esc.get_input_port(0).get_name(), esc.get_input_port(0).size()) == (
        "rotor_speeds", 6)
    assert (esc.get_output_port(0).get_name(), esc.get_output_port(0).size()) == (
        "rotor_speeds", 6)


@pytest.mark.parametrize("make, match", [
    (lambda: ImuReadout(ImuParams(sample_period=0.0075), R_SB=np.eye(3), hover_speed=700.0,
                        tilt_deg=30.0, seed=0, time_step=H), "imu.sample_period"),
    (lambda: ImuReadout(ImuParams(), R_SB=np.eye(3), hover_speed=700.0, tilt_deg=30.0,
                        seed=0, time_step=0.0), "time_step"),
    (lambda: StateEstimate(StateEstimateParams(latency=0.002), R_BS=np.eye(3), time_step=H,
                           seed=0), "state_estimate.latency"),
    (lambda: StateEstimate(StateEstimateParams(sample_period=0.0), R_BS=np.eye(3),
                           time_step=H, seed=0), "state_estimate.sample_period"),
    (lambda: EscTelemetry(EscTelemetryParams(sample_period=0.0), seed=0), "esc.sample_period"),
])
def test_bad_timing_is_refused_naming_the_field(make, match):
    with pytest.raises(ValueError, match=match):
        make()


# IMU: exact readings ----------------------------------------------------------------------


def test_ideal_imu_on_a_body_at_rest_reads_plus_g_and_no_rotation():
    simulator, logs = free_body_loop()  # the force m g holds the body: at rest
    simulator.AdvanceTo(0.2)
    for view in logs("accel"):
        np.testing.assert_allclose(view, np.tile([0.0, 0.0, GRAVITY], (len(view), 1)),
                                   rtol=0, atol=1e-12)
    for view in logs("gyro"):
        np.testing.assert_allclose(view, 0.0, atol=1e-12)


def test_ideal_imu_on_the_hovering_hexarotor_reads_plus_g():
    from hexsep.scenario import Scenario
    from hexsep.systems.hexarotor import HexarotorPlant

    s = Scenario()
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("hexarotor", HexarotorPlant(
        params=s.hexarotor, wall=s.wall, plant_config=s.plant,
        control_period=s.controller.period, external_spatial_force=False))
    unit = builder.AddNamedSystem("imu", Imu(
        s.sensors.imu, body=plant.body(), hover_speed=float(plant.hover_speeds()[0]),
        tilt_deg=s.hexarotor.tilt_deg, seed=0, ideal=True))
    for name in ("body_poses", "body_spatial_velocities", "body_spatial_accelerations",
                 "rotor_speeds"):
        builder.Connect(plant.GetOutputPort(name), unit.GetInputPort(name))
    command = builder.AddSystem(ConstantVectorSource(plant.hover_speeds()))
    builder.Connect(command.get_output_port(), plant.GetInputPort("rotor_speed_command"))
    builder.ExportOutput(unit.GetOutputPort("accel"), "accel")
    builder.ExportOutput(unit.GetOutputPort("gyro"), "gyro")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.1)
    context = simulator.get_context()
    # The hover speeds hold the plant level (thrust m g): the reading is gravity's reaction.
    np.testing.assert_allclose(diagram.GetOutputPort("accel").Eval(context),
                               [0.0, 0.0, GRAVITY], atol=1e-6)
    np.testing.assert_allclose(diagram.GetOutputPort("gyro").Eval(context), 0.0, atol=1e-8)


ATTITUDE = Rotation.from_euler("xyz", [20.0, -35.0, 50.0], degrees=True).as_quat()  # x,y,z,w
Q_TILTED = (ATTITUDE[3], *ATTITUDE[:3])


@pytest.mark.parametrize("rpy_BS_deg", [(0.0, 0.0, 0.0), (30.0, -20.0, 70.0), (180.0, 0, 90.0)])
@pytest.mark.parametrize("q0", [(1.0, 0, 0, 0), Q_TILTED])
def test_ideal_accelerometer_reads_the_applied_force_per_mass_in_S(rpy_BS_deg, q0):
    # Gravity is the only other force: the specific force is F / m = g z_W + (2, -1, 3).
    F_W = MASS * np.array([2.0, -1.0, GRAVITY + 3.0])
    imu = ImuParams(sample_period=H, rpy_BS_deg=list(rpy_BS_deg))
    simulator, logs = free_body_loop(force_W=F_W, q0=q0, imu=imu)
    simulator.AdvanceTo(0.1)
    R_SW = rotation_BS(rpy_BS_deg).T @ rotation_WB(q0).T  # no torque: the attitude stays
    logged, probed = logs("accel")
    expected = R_SW @ (F_W / MASS)
    # Row 0 is before the first step: the plant's acceleration starts at 0 (reads +g).
    np.testing.assert_allclose(logged[0], R_SW @ [0.0, 0.0, GRAVITY], atol=1e-12)
    np.testing.assert_allclose(logged[1:], np.tile(expected, (len(logged) - 1, 1)), atol=1e-9)
    np.testing.assert_allclose(probed, np.tile(expected, (len(probed), 1)), atol=1e-9)


def test_ideal_imu_off_the_centre_of_a_spinning_body_reads_the_centripetal_term():
    # A sphere spins at w_W about a fixed axis (no gyroscopic torque); S sits at p_BS.
    w_W = np.array([0.6, -0.4, 2.0])
    p_BS, rpy = np.array([0.1, -0.05, 0.03]), (10.0, 40.0, -60.0)
    imu = ImuParams(sample_period=H, p_BS=p_BS.tolist(), rpy_BS_deg=list(rpy))
    simulator, logs = free_body_loop(q0=Q_TILTED, w0=w_W, imu=imu)
    simulator.AdvanceTo(0.2)
    R_BS = rotation_BS(rpy)
    states, _ = logs("plant")
    accel, _ = logs("accel")
    gyro, _ = logs("gyro")
    for x, a_S, w_S in zip(states[1:], accel[1:], gyro[1:], strict=True):
        R_WB = rotation_WB(x[0:4])
        np.testing.assert_allclose(x[7:10], w_W, atol=1e-12)
        r_W = R_WB @ p_BS
        f_W = [0.0, 0.0, GRAVITY] + np.cross(w_W, np.cross(w_W, r_W))  # held: F / m = g z
        np.testing.assert_allclose(a_S, R_BS.T @ R_WB.T @ f_W, atol=1e-9)
        np.testing.assert_allclose(w_S, R_BS.T @ R_WB.T @ w_W, atol=1e-12)


# IMU: noise, bias, vibration --------------------------------------------------------------


@pytest.mark.parametrize("kind, density, cutoff", [("accel", 0.05, 30.0), ("gyro", 0.004, 40.0)])
def test_filtered_noise_std_and_correlation_match_its_spectrum(kind, density, cutoff):
    # T = 2 h: each sample held for two plant steps.
    T, n = 2 * H, 3000
    params = ImuParams(**{**QUIET, f"{kind}_noise_density": density,
                          f"{kind}_cutoff_hz": cutoff}, sample_period=T)
    simulator, _, accel, gyro = readout_loop(params, gyro_S=(0.1, -0.2, 0.3))
    simulator.AdvanceTo((2 * n - 1) * H)
    data = accel() if kind == "accel" else gyro()
    truth = [0.0, 0.0, GRAVITY] if kind == "accel" else [0.1, -0.2, 0.3]
    np.testing.assert_array_equal(data[0::2], data[1::2])  # held over the two steps
    noise = data[0::2] - truth
    # sigma^2 = int_0^inf N^2 |H(j 2 pi f)|^2 df for one-sided density N.
    variance, _ = quad(lambda f: density**2 / (1.0 + (f / cutoff) ** 2), 0.0, np.inf)
    e = math.exp(-2.0 * math.pi * cutoff * T)  # the sampled OU process's lag-1 correlation
    count = noise.size
    # Standard error of a sample std of an AR(1) sequence: sqrt((1 + e^2) / (1 - e^2) / 2N).
    std_error = math.sqrt((1 + e * e) / (1 - e * e) / (2 * count))
    assert np.std(noise) == pytest.approx(math.sqrt(variance), rel=5 * std_error)
    assert filtered_noise_std(density, cutoff) == pytest.approx(math.sqrt(variance), rel=1e-9)
    lag1 = np.mean([np.corrcoef(noise[:-1, i], noise[1:, i])[0, 1] for i in range(3)])
    assert lag1 == pytest.approx(e, abs=5 * math.sqrt((1 - e * e) / count))
    other = gyro() if kind == "accel" else accel()
    np.testing.assert_allclose(other - other[0], 0.0, atol=1e-15)  # the other has no noise


def test_bias_offsets_have_the_stated_std_across_seeds():
    params = ImuParams(**{**QUIET, "accel_bias": 0.02, "gyro_bias": 1e-3})
    offsets = []
    for seed in range(300):
        readout = ImuReadout(params, R_SB=np.eye(3), hover_speed=700.0, tilt_deg=30.0,
                             seed=seed, time_step=H)
        context = readout.CreateDefaultContext()
        for name, value in (("accel_S", [0, 0, GRAVITY]), ("gyro_S", [0, 0, 0]),
                            ("rotor_speeds", np.zeros(6))):
            readout.GetInputPort(name).FixValue(context, np.asarray(value, dtype=float))
        offsets.append(np.concatenate([
            readout.GetOutputPort("accel").Eval(context) - [0, 0, GRAVITY],
            readout.GetOutputPort("gyro").Eval(context)]))
    offsets = np.array(offsets)
    # 900 draws each: the std within 4 standard errors (1 / sqrt(2 * 900) relative).
    assert np.std(offsets[:, :3]) == pytest.approx(0.02, rel=4 / math.sqrt(1800))
    assert np.std(offsets[:, 3:]) == pytest.approx(1e-3, rel=4 / math.sqrt(1800))
    assert abs(np.corrcoef(offsets[:, 0], offsets[:, 3])[0, 1]) < 4 / math.sqrt(300)


def test_bias_walk_variance_grows_as_sigma_w_squared_t():
    walks = {"accel": 0.5, "gyro": 0.05}  # [unit/s/sqrt(Hz)]
    params = ImuParams(**{**QUIET, "accel_bias_walk": walks["accel"],
                          "gyro_bias_walk": walks["gyro"]}, sample_period=H)
    n, seeds = 2000, 16
    runs = {"accel": [], "gyro": []}
    for seed in range(seeds):
        simulator, _, accel, gyro = readout_loop(params, seed=seed)
        simulator.AdvanceTo((n - 1) * H)
        runs["accel"].append(accel() - [0, 0, GRAVITY])
        runs["gyro"].append(gyro())
    for kind, walk in walks.items():
        for lag in (1, 10, 100):
            # Non-overlapping increments b(t + tau) - b(t), independent: variance walk^2 tau.
            steps = np.concatenate([np.diff(b[::lag], axis=0).ravel() for b in runs[kind]])
            expected = walk**2 * lag * H
            assert np.mean(steps**2) == pytest.approx(
                expected, rel=4 * math.sqrt(2 / steps.size)), (kind, lag)


def test_vibration_after_the_low_pass_matches_the_filter_ode():
    A, cutoff, w_hover = 4.0, 30.0, 700.0
    w = 1.3 * w_hover  # rotor 0 alone (the others stopped): 145 Hz
    rpy = (10.0, 20.0, 30.0)
    R_SB = rotation_BS(rpy).T
    params = ImuParams(**{**QUIET, "vibration": A, "accel_cutoff_hz": cutoff},
                       sample_period=H)
    speeds = np.array([w, 0, 0, 0, 0, 0])
    simulator, readout, accel, gyro = readout_loop(params, speeds=speeds, R_SB=R_SB)
    # Rotor 0: arm along x, thrust axis x-tilted by +30 deg, drag moment +n: it spins about -n.
    tilt = math.radians(30.0)
    n0 = np.array([0.0, -math.sin(tilt), math.cos(tilt)])
    e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.cross(-n0, e1)
    amplitude = A * 1.3**2
    wc = 2.0 * math.pi * cutoff
    context = simulator.get_context()
    readout_context = readout.GetMyContextFromRoot(context)
    previous = None
    for k in (40, 41, 42, 97):
        simulator.AdvanceTo(k * H)
        theta = readout.rotor_phases(readout_context)[0]
        vibration_B = R_SB.T @ (readout.GetOutputPort("accel").Eval(readout_context)
                                - [0.0, 0.0, GRAVITY])

        def imbalance(t, theta=theta, k=k):  # the unfiltered vector, at time t <= k h
            angle = theta - w * (k * H - t)
            return amplitude * (math.cos(angle) * e1 + math.sin(angle) * e2)

        # dy/dt = w_c (a(t) - y) from rest, 0.3 s (57 time constants) before the sample.
        solution = solve_ivp(lambda t, y: wc * (imbalance(t) - y), (k * H - 0.3, k * H),
                             np.zeros(3), method="DOP853", rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(vibration_B, solution.y[:, -1], rtol=0, atol=1e-6 * A)
        gain, _ = lowpass_response(w / (2 * math.pi), cutoff)
        assert np.linalg.norm(vibration_B) == pytest.approx(amplitude * gain, rel=1e-12)
        if previous is not None and k == previous[0] + 1:
            advance = (theta - previous[1]) % (2 * math.pi)
            assert advance == pytest.approx((w * H) % (2 * math.pi), abs=1e-9)
        previous = (k, theta)
    np.testing.assert_allclose(gyro(), 0.0, atol=1e-15)  # the gyroscope does not vibrate


class DropAt(LeafSystem):
    """The generalized force [0; 0, 0, m g] in W until ``t_drop`` [s], then nothing."""

    def __init__(self, t_drop: float):
        super().__init__()
        self.DeclareVectorOutputPort("force", 6, lambda c, o: o.set_value(
            [0, 0, 0, 0, 0, MASS * GRAVITY if c.get_time() < t_drop - 1e-9 else 0.0]))


@pytest.mark.parametrize("steps_per_sample", [1, 2])
def test_accelerometer_low_pass_is_the_continuous_step_response_without_delay(
        steps_per_sample):
    # Held at rest, then dropped at t_s: the specific force falls from g to 0 in the plant's
    # step from t_s. The continuous low-pass of it reads g exp(-w_c (t - t_s)) at t >= t_s;
    # the readout, sampled every T and held, must give that at each sample instant.
    cutoff, s = 30.0, 10
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=H), builder)
    body = plant.AddRigidBody("ball", SpatialInertia(
        MASS, np.zeros(3), UnitInertia.SolidSphere(0.1)))
    plant.Finalize()
    drop = builder.AddSystem(DropAt(s * H))
    builder.Connect(drop.get_output_port(), plant.get_applied_generalized_force_input_port())
    params = ImuParams(**{**QUIET, "accel_cutoff_hz": cutoff},
                       sample_period=steps_per_sample * H)
    unit = builder.AddSystem(Imu(params, body=body, hover_speed=700.0, tilt_deg=30.0, seed=0,
                                 ideal=False))
    for name in ("body_poses", "body_spatial_velocities", "body_spatial_accelerations"):
        builder.Connect(plant.GetOutputPort(name), unit.GetInputPort(name))
    speeds = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(speeds.get_output_port(), unit.GetInputPort("rotor_speeds"))
    log = LogVectorOutput(unit.GetOutputPort("accel"), builder, H)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(40 * H)
    z = log.FindLog(simulator.get_context()).data()[2]
    t = H * steps_per_sample * (np.arange(len(z)) // steps_per_sample)  # the sample held
    expected = np.where(t < s * H, GRAVITY,
                        GRAVITY * np.exp(-2 * math.pi * cutoff * np.maximum(t - s * H, 0.0)))
    np.testing.assert_allclose(z, expected, rtol=1e-12, atol=1e-12)


def test_the_readout_is_reproducible_and_seeded():
    params = ImuParams(sample_period=H)
    runs = []
    for seed in (5, 5, 6):
        simulator, _, accel, gyro = readout_loop(params, seed=seed,
                                                 speeds=np.full(6, 650.0))
        simulator.AdvanceTo(0.3)
        runs.append(np.hstack([accel(), gyro()]))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.allclose(runs[0], runs[2])


def test_noisy_imu_on_a_plant_shows_one_sample_to_every_reader():
    # A log at t_k and a block updating at t_k - h both read the plant after its step k;
    # the probe's row k + 1 is what it saw at t_k, so logged row k + 1 equals probed row k.
    F_W = MASS * np.array([1.0, 0.5, GRAVITY])
    simulator, logs = free_body_loop(force_W=F_W, w0=(0.2, 0.1, -0.3), ideal=False,
                                     imu=ImuParams(sample_period=2 * H),
                                     speeds=np.full(6, 720.0))
    simulator.AdvanceTo(0.3)
    for name in ("accel", "gyro"):
        logged, probed = logs(name)
        np.testing.assert_array_equal(logged[1:], probed)


# State estimate ----------------------------------------------------------------------------

EXACT = dict(position_noise=0.0, attitude_noise_deg=0.0, velocity_noise=0.0)


def test_state_estimate_without_noise_or_latency_is_the_truth_to_every_reader():
    F_W = MASS * np.array([1.0, -2.0, GRAVITY + 0.5])
    estimate = StateEstimateParams(sample_period=H, latency=0.0, **EXACT)
    imu = ImuParams(sample_period=H, rpy_BS_deg=[15.0, -40.0, 120.0])
    simulator, logs = free_body_loop(force_W=F_W, q0=Q_TILTED, w0=(0.5, -0.3, 0.8),
                                     imu=imu, estimate=estimate)
    simulator.AdvanceTo(0.5)
    for truth, sensed in zip(logs("plant"), logs("estimate"), strict=True):
        assert np.ptp(truth[:, 4:7]) > 0.05  # it moved
        np.testing.assert_allclose(sensed, truth, rtol=0, atol=1e-12)


@pytest.mark.parametrize("steps_per_sample, latency_steps", [(1, 1), (2, 3), (3, 0), (1, 4)])
def test_state_estimate_is_held_and_late_by_the_latency(steps_per_sample, latency_steps):
    F_W = MASS * np.array([1.0, -2.0, GRAVITY + 0.5])
    estimate = StateEstimateParams(sample_period=steps_per_sample * H,
                                   latency=latency_steps * H, **EXACT)
    simulator, logs = free_body_loop(force_W=F_W, q0=Q_TILTED, w0=(0.5, -0.3, 0.8),
                                     estimate=estimate)
    simulator.AdvanceTo(0.3)
    truth, probed_truth = logs("plant")
    sensed, probed = logs("estimate")

    def source(P):  # the plant step shown at plant step P
        return max(steps_per_sample * (P // steps_per_sample) - latency_steps, 0)

    pose = np.r_[0:7, 10:13]
    for P in range(len(truth)):  # the log at t_P shows plant step P
        np.testing.assert_allclose(sensed[P, pose], truth[source(P), pose], atol=1e-12)
        R_est = rotation_WB(sensed[P, 0:4])
        # The gyro is current: w = R_WB,est R_WB(P)^T w_W(P).
        w_expected = R_est @ rotation_WB(truth[P, 0:4]).T @ truth[P, 7:10]
        np.testing.assert_allclose(sensed[P, 7:10], w_expected, atol=1e-12)
    for k in range(len(probed)):  # the update at t_k sees plant step k + 1
        np.testing.assert_allclose(probed_truth[k], truth[k + 1], atol=0)
        np.testing.assert_allclose(probed[k, pose], truth[source(k + 1), pose], atol=1e-12)


def constant_state_estimate(params: StateEstimateParams, *, seed: int, samples: int):
    """(x, rows): a StateEstimate fed one constant plant state x (and a zero gyro), its output
    logged once a sample period for ``samples`` periods (after the latency)."""
    x = np.concatenate([Q_TILTED, [1.0, 2.0, 3.0], [0.1, 0.2, -0.3], [0.5, -0.5, 0.25]])
    builder = DiagramBuilder()
    est = builder.AddSystem(StateEstimate(params, R_BS=np.eye(3), time_step=H, seed=seed))
    for name, value in (("plant_state", x), ("gyro", np.zeros(3))):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), est.GetInputPort(name))
    log = LogVectorOutput(est.get_output_port(), builder, params.sample_period)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo((samples - 1) * params.sample_period + params.latency)
    return x, log.FindLog(simulator.get_context()).data().T


def test_state_estimate_noise_has_the_stated_stds():
    params = StateEstimateParams(sample_period=H, latency=0.0, position_noise=3e-3,
                                 attitude_noise_deg=0.5, velocity_noise=0.02,
                                 velocity_noise_time=0.0)
    n = 3000
    x, data = constant_state_estimate(params, seed=11, samples=n)
    np.testing.assert_allclose(np.linalg.norm(data[:, 0:4], axis=1), 1.0, atol=1e-14)
    R_true = Rotation.from_quat([*x[1:4], x[0]])
    # The error rotation in B, R_WB^T R_WB,est, as a rotation vector [rad].
    attitude = (R_true.inv() * Rotation.from_quat(data[:, [1, 2, 3, 0]])).as_rotvec()
    tolerance = 4 / math.sqrt(2 * 3 * n)  # relative standard error of a std of 3n draws
    for error, std in ((data[:, 4:7] - x[4:7], 3e-3), (attitude, math.radians(0.5)),
                       (data[:, 10:13] - x[10:13], 0.02)):
        assert np.mean(error, axis=0) == pytest.approx(np.zeros(3), abs=4 * std / math.sqrt(n))
        assert np.std(error) == pytest.approx(std, rel=tolerance)
        lag1 = np.corrcoef(error[:-1, 0], error[1:, 0])[0, 1]
        assert abs(lag1) < 4 / math.sqrt(n)  # white: each sample draws anew


@pytest.mark.parametrize("steps_per_sample, latency_steps", [(1, 0), (2, 3)])
def test_state_estimate_velocity_error_is_gauss_markov(steps_per_sample, latency_steps):
    """With a correlation time tau the velocity error is a first-order Gauss-Markov process:
    stationary std sigma, correlation exp(-dt / tau) between samples dt apart (the samples'
    lag-1 correlation against exp(-T / tau) computed here), whatever the sample period and
    latency; the position noise stays white."""
    tau, sigma, T = 0.05, 0.02, steps_per_sample * H
    params = StateEstimateParams(sample_period=T, latency=latency_steps * H,
                                 position_noise=1e-3, attitude_noise_deg=0.0,
                                 velocity_noise=sigma, velocity_noise_time=tau)
    x, data = constant_state_estimate(params, seed=3, samples=6000)
    data = data[latency_steps + 1:]  # before the latency has passed: the first sample
    error = data[:, 10:13] - x[10:13]
    a = math.exp(-T / tau)
    lag1 = np.mean([np.corrcoef(error[:-1, i], error[1:, i])[0, 1] for i in range(3)])
    assert lag1 == pytest.approx(a, abs=4 * math.sqrt((1 - a * a) / (3 * len(error))))
    effective = 3 * len(error) * (1 - a) / (1 + a)  # independent draws in the correlated series
    assert np.std(error) == pytest.approx(sigma, rel=4 / math.sqrt(2 * effective))
    position = data[:, 4:7] - x[4:7]
    assert abs(np.corrcoef(position[:-1, 0], position[1:, 0])[0, 1]) < 4 / math.sqrt(len(data))


# ESC telemetry ------------------------------------------------------------------------------


def esc_loop(params: EscTelemetryParams, *, seed: int = 0, source_period: float = H):
    builder = DiagramBuilder()
    source = builder.AddSystem(Staircase(source_period))
    esc = builder.AddSystem(EscTelemetry(params, seed=seed))
    builder.Connect(source.get_output_port(), esc.get_input_port())
    views = []
    for port in (source.get_output_port(), esc.get_output_port()):
        probe = builder.AddSystem(Probe(6))
        builder.Connect(port, probe.get_input_port())
        views.append((LogVectorOutput(port, builder, H),
                      LogVectorOutput(probe.get_output_port(), builder, H)))
    simulator = Simulator(builder.Build())

    def logs(i):
        root = simulator.get_context()
        return views[i][0].FindLog(root).data().T, views[i][1].FindLog(root).data().T[1:]

    return simulator, logs


@pytest.mark.parametrize("pole_pairs", [0, 7])
def test_esc_telemetry_is_sampled_and_held_every_sample_period(pole_pairs):
    m = 3  # the sample period in plant steps; the source changes every step
    simulator, logs = esc_loop(EscTelemetryParams(sample_period=m * H, noise=0.0,
                                                  pole_pairs=pole_pairs))
    simulator.AdvanceTo(0.2)
    truth, probed_truth = logs(0)
    reported, probed = logs(1)
    assert np.all(np.diff(truth[:, 0]) == 3.0)  # the source did change every step
    for k in range(len(truth)):
        expected = truth[m * (k // m)]
        if pole_pairs == 0:
            np.testing.assert_array_equal(reported[k], expected)
        else:  # within the frame's resolution: a period of ~1100 us in steps of 4 us
            np.testing.assert_allclose(reported[k], expected, rtol=4.0 / 1100)
            assert not np.array_equal(reported[k], expected)
    for k in range(len(probed)):  # an update at t_k sees sample floor(k / m) too
        np.testing.assert_array_equal(probed[k], reported[k])
        np.testing.assert_array_equal(probed_truth[k], truth[k])


def test_esc_telemetry_noise_has_the_stated_std():
    simulator, logs = esc_loop(EscTelemetryParams(sample_period=H, noise=2.0, pole_pairs=0),
                               seed=4)
    n = 2000
    simulator.AdvanceTo((n - 1) * H)
    truth, _ = logs(0)
    reported, _ = logs(1)
    error = reported - truth
    assert np.std(error) == pytest.approx(2.0, rel=4 / math.sqrt(2 * 6 * n))
    assert abs(np.corrcoef(error[:-1, 0], error[1:, 0])[0, 1]) < 4 / math.sqrt(n)
    assert abs(np.corrcoef(error[:, 0], error[:, 5])[0, 1]) < 4 / math.sqrt(n)


# DShot quantiser ----------------------------------------------------------------------------


def rpm(speed: float) -> float:
    return speed * 60.0 / (2.0 * math.pi)


def rad_s(rpm_value: float) -> float:
    return rpm_value * 2.0 * math.pi / 60.0


@pytest.mark.parametrize("rpm_in, period, frame, rpm_out", [
    # 7260 rpm x 7 = 50820 eRPM: 60e6 / 50820 = 1180.64 -> 1181 us; 1181 / 2 = 590.5 rounds
    # to 591 > 511, 1181 / 4 = 295.25 -> 295: frame (295, 2), 1180 us, 60e6 / (7 1180) rpm.
    (7260.0, 1181, (295, 2), 7263.92),
    # 20000 rpm: 60e6 / 140000 = 428.57 -> 429 us, fits 9 bits: (429, 0), 19980.02 rpm.
    (20000.0, 429, (429, 0), 19980.02),
    # 1000 rpm: 8571.43 -> 8571 us; / 16 = 535.7 -> 536 > 511, / 32 = 267.8 -> 268:
    # (268, 5) = 8576 us, 60e6 / (7 8576) = 999.47 rpm.
    (1000.0, 8571, (268, 5), 999.47),
])
def test_dshot_frame_by_hand(rpm_in, period, frame, rpm_out):
    assert dshot_period_us(rad_s(rpm_in), 7) == period
    assert dshot_encode(period) == frame
    assert rpm(dshot_decode(*frame, 7)) == pytest.approx(rpm_out, abs=0.005)
    assert rpm(dshot_speed(rad_s(rpm_in), 7)) == pytest.approx(rpm_out, abs=0.005)


def test_dshot_edges():
    assert dshot_encode(511) == (511, 0)
    assert dshot_encode(512) == (256, 1)
    assert dshot_encode(1021) == (511, 1)  # 510.5 rounds up to 511: fits
    assert dshot_encode(1023) == (256, 2)  # 511.5 -> 512 does not; 255.75 -> 256
    assert dshot_speed(rad_s(100.0), 7) == 0.0  # 85714 us: longer than any frame, "stopped"
    assert dshot_speed(0.0, 7) == 0.0
    assert dshot_speed(-500.0, 7) == pytest.approx(dshot_speed(500.0, 7))  # no sign
    assert dshot_speed(512.3, 0) == 512.3


@given(st.integers(min_value=1, max_value=511 << 7))
def test_dshot_frame_is_the_nearest_with_the_smallest_exponent(period):
    m, e = dshot_encode(period)
    assert 1 <= m <= 511 and 0 <= e <= 7
    if (m, e) == (511, 7) and period > 511 << 7:
        return
    assert abs((m << e) - period) <= (1 << e) / 2  # half of 2^e us
    if e > 0:  # one exponent less would not fit 9 bits
        assert math.floor(period / 2 ** (e - 1) + 0.5) > 511


@given(st.floats(min_value=110.0, max_value=3000.0), st.integers(min_value=1, max_value=20))
def test_dshot_speed_error_is_within_the_frame_resolution(speed, pole_pairs):
    exact_period = 2 * math.pi * 1e6 / (pole_pairs * speed)  # [us], below 60000: a frame
    _, e = dshot_encode(dshot_period_us(speed, pole_pairs))
    reported_period = 2 * math.pi * 1e6 / (pole_pairs * dshot_speed(speed, pole_pairs))
    # Rounding to whole us, then to a multiple of 2^e us.
    assert abs(reported_period - exact_period) <= 0.5 + (1 << e) / 2 + 1e-6
