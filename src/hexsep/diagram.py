"""MakeClosedLoop: the thesis's block diagram (Fig. 1.3, Fig. 3.3) wired as one Drake Diagram.

This is the only place where blocks are connected::

    trajectory --p_WD, v_WD--> controller --w_cmd--> hexarotor (plant, rotors, propellers, wall)
    thesis wind --generalized_force--> hexarotor
    hexarotor --state, rotor_speeds, body kinematics--> sensors --state, rotor_speeds (sensed);
        accel, gyro (IMU)--> controller, observer, force_controller, separator
    airspeed wind --generalized_force--> hexarotor
    tether (when enabled) --spatial_force--> hexarotor
    airspeed model: wind_field --v_wind_W--> wind (aerodynamics) <--state, rotor_speeds-- hexarotor
    wind --v_wind_W--> power_sensor <--state, rotor_speeds-- hexarotor
    sensors --> observer (momentum, acceleration or hybrid) --force_hat--> separator
        --F_aero_hat--> (feed-forward)
    hexarotor --contact_wrench_W, state; wind, tether --F_*_W--> oracle (C++ inputs, 400 Hz)
    hexarotor --contact_results--> interaction_sensor (truth F_inte; read only by its 20 Hz
        log and the `truth` force feedback)
    trajectory --F_push_d--> force_controller --p_WD_offset--> (+ p_WD) --> controller
    observer / separator / interaction_sensor --F_feedback--> force_controller

and :func:`MakeFloorLoop`, the speed benchmark's floor: the same plant and wall flown through
the same manoeuvre by Drake C++ primitives only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, EventStatus
from pydrake.systems.primitives import Adder, ConstantVectorSource, Multiplexer, VectorLogSink

from hexsep.params import HexarotorParams, WallParams
from hexsep.physics.allocation import hexarotor_allocation
from hexsep.physics.trajectory import phase_start_times
from hexsep.scenario import Scenario, believed_model
from hexsep.separation.phases import phase_config
from hexsep.systems.acceleration_observer import AccelerationObserver
from hexsep.systems.aerodynamics import AerodynamicWrench
from hexsep.systems.contact_sensor import InteractionSensor, interaction_wrench_W
from hexsep.systems.force_controller import ForceController, effective_stiffness, minimum_offset
from hexsep.systems.hexarotor import HexarotorPlant, RegisterTipCollision
from hexsep.systems.impedance_controller import ImpedanceController
from hexsep.systems.inner_loop import InnerLoop
from hexsep.systems.local_air import LocalAirField
from hexsep.systems.observer_oracle import ObserverOracle, observer_force_stages
from hexsep.systems.power_sensor import RotorPowerSensor
from hexsep.systems.sensors import Sensors
from hexsep.systems.separator import DisturbanceSeparator
from hexsep.systems.tether import TetherSource
from hexsep.systems.trajectory import TrajectorySource
from hexsep.systems.wall import AddWall
from hexsep.systems.wind import WindSource
from hexsep.systems.wind_field import WindField
from hexsep.systems.wrench_observer import WrenchObserver
from hexsep.validation import run_end

# Signals logged at the separation rate: name -> (subsystem, output port).
LOGGED_SIGNALS = {
    "state": ("hexarotor", "state"),
    "sensed_state": ("sensors", "state"),
    "sensed_rotor_speeds": ("sensors", "rotor_speeds"),
    "p_WD": ("trajectory", "p_WD"),
    "flight_phase": ("trajectory", "phase"),
    "wrench_obse": ("observer", "wrench_hat"),
    "wrench_inte": ("interaction_sensor", "interaction_wrench"),
    "F_aero_W": ("wind", "F_aero_W"),
    "tau_aero_B": ("wind", "tau_aero_B"),
    "v_wind_W": ("wind", "v_wind_W"),
    "rotor_power": ("power_sensor", "rotor_power"),
    "F_tether_W": ("tether", "F_tether_W"),
    "F_inte_hat": ("separator", "F_inte_hat"),
    "F_aero_hat": ("separator", "F_aero_hat"),
    "phase": ("separator", "phase"),
    "rotor_speeds": ("hexarotor", "rotor_speeds"),
    "F_inte_filt": ("oracle", "F_inte_filt"),
    "F_dist_filt": ("oracle", "F_dist_filt"),
    "F_push_d": ("trajectory", "F_push_d"),
    "force_loop": ("force_controller", "force_loop"),
    "p_WD_offset": ("force_controller", "p_WD_offset"),
}

# Where the force loop's feedback comes from: source -> (subsystem, output port), force in B.
FEEDBACK_PORTS = {
    "none": ("observer", "force_hat"),  # reported only; the loop is off
    "raw": ("observer", "force_hat"),
    "separated": ("separator", "F_inte_held"),  # held at T_s; no estimate: the loop holds
    "truth": ("interaction_sensor", "interaction_force"),
}


@dataclass
class ClosedLoop:
    """The built diagram and handles a run needs."""

    diagram: Diagram
    scenario: Scenario
    hexarotor: HexarotorPlant
    logger: VectorLogSink | None = None
    log_columns: dict[str, slice] = field(default_factory=dict)
    visualizers: list = field(default_factory=list)

    def logs(self, context) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(sample times [s], {signal: samples, one column per sample}) of the one logger."""
        log = self.logger.FindLog(context)
        data = log.data()
        return log.sample_times(), {name: data[rows] for name, rows in self.log_columns.items()}

    def subsystem(self, name: str):
        return self.diagram.GetSubsystemByName(name)

    def SeedContext(self, context) -> None:
        """Seeds the diagram's Drake ``RandomSource``s in ``context`` from the scenario seed (do
        it on every new context: bit-identical runs in any process)."""
        if self.diagram.HasSubsystemNamed("wind_field"):
            self.subsystem("wind_field").SeedContext(context)
        if self.diagram.HasSubsystemNamed("local_air"):
            self.subsystem("local_air").SeedContext(context)

    def end_time(self) -> float:
        """Simulated duration [s]: the scenario's, or the whole trajectory when it is 0."""
        return _end_time(self.scenario)


def _end_time(scenario: Scenario) -> float:
    """Simulated duration [s] of ``scenario``: its own, or the whole trajectory when it is 0."""
    return run_end(scenario)


def MakeClosedLoop(scenario: Scenario, *, meshcat=None) -> ClosedLoop:
    """Builds the closed loop of ``scenario``; adds Meshcat visualisation if ``meshcat`` is set."""
    s = scenario
    h = s.hexarotor
    period = s.controller.period
    airspeed = s.wind.enabled and s.wind.model == "airspeed"
    local = s.fan.enabled or (s.wall_air.enabled and s.wall_air.reflection > 0)
    aerodynamics = airspeed or s.fan.enabled or s.wall_air.enabled
    builder = DiagramBuilder()
    hexarotor = builder.AddNamedSystem(
        "hexarotor",
        HexarotorPlant(
            params=h,
            wall=s.wall,
            plant_config=s.plant,
            control_period=period,
            external_spatial_force=s.tether.enabled,
        ),
    )
    M_model = hexarotor_allocation(h, s.controller_tilt_deg)
    w_hover = hexarotor.hover_speeds()
    c = s.controller
    fc = s.force_control
    trajectory = builder.AddNamedSystem(
        "trajectory",
        TrajectorySource(
            s.trajectory,
            p_WE0=h.p_BE,
            wall_y=s.wall.position_y,
            force=fc,
            nominal_push=max(c.stiffness_translation[1] * s.trajectory.push_depth, 0.0),
        ),
    )
    # The experiments' air (a fan's jet, a screen's reflected wash) depends on position: the
    # aerodynamics then takes the wind at the centre of pressure and at each hub.
    if aerodynamics:
        if airspeed:
            wind_field = builder.AddNamedSystem("wind_field", WindField(s.wind, seed=s.seed))
        else:
            wind_field = builder.AddNamedSystem("still_air", ConstantVectorSource(np.zeros(3)))
        wind = builder.AddNamedSystem(
            "wind",
            AerodynamicWrench(aero=s.aero, hexarotor=h, local_air=local, wall_air=s.wall_air,
                              wall_y=s.wall.position_y, sample_period=s.aero.local_sample_period,
                              sample_offset=0.5 * s.plant.time_step),
        )
    else:
        wind = builder.AddNamedSystem(
            "wind",
            WindSource(s.wind, seed=s.seed, horizon=_end_time(s)),
        )
    power_sensor = builder.AddNamedSystem(
        "power_sensor", RotorPowerSensor(aero=s.aero, hexarotor=h, seed=s.seed,
                                         local_air=local))
    if local:
        local_air = builder.AddNamedSystem("local_air", LocalAirField(
            fan=s.fan, wall_air=s.wall_air, aero=s.aero, hexarotor=h,
            wall_y=s.wall.position_y, seed=s.seed))
    tether = builder.AddNamedSystem(
        "tether",
        TetherSource(
            s.tether,
            body_index=hexarotor.body().index(),
            num_states=hexarotor.GetOutputPort("state").size(),
        ),
    )
    controller = builder.AddNamedSystem(
        "controller",
        ImpedanceController(
            M_model=M_model,
            mass=h.mass,
            inertia=h.inertia_matrix,
            p_BE=h.p_BE,
            stiffness_translation=c.stiffness_translation,
            damping_translation=c.damping_translation,
            stiffness_rotation=c.stiffness_rotation,
            damping_rotation=c.damping_rotation,
            w_min=h.rotor_speed_min,
            w_max=h.rotor_speed_max,
            period=period,
            w_initial=w_hover,
        ),
    )
    sensors = builder.AddNamedSystem("sensors", Sensors(
        s.sensors, body=hexarotor.body(), hover_speed=float(np.mean(w_hover)),
        tilt_deg=h.tilt_deg, time_step=s.plant.time_step, seed=s.seed,
        imu=s.observer.kind != "momentum"))
    o = s.observer
    if o.kind == "momentum":
        observer = builder.AddNamedSystem("observer", WrenchObserver(
            M_model=M_model, mass=h.mass, inertia=h.inertia_matrix, gain=o.gain,
            period=period))
    else:
        observer = builder.AddNamedSystem("observer", AccelerationObserver(
            kind=o.kind, M_model=M_model, mass=h.mass, inertia=h.inertia_matrix,
            acceleration_gain=o.acceleration_gain, momentum_gain=o.gain, period=period,
            R_BS=sensors.R_BS, p_BS=np.asarray(s.sensors.imu.p_BS, dtype=float)))
    sp = s.separation
    separator = builder.AddNamedSystem(
        "separator", DisturbanceSeparator(method=sp.method, seed=s.seed, config=phase_config(s),
                                          model=believed_model(s)))
    oracle = builder.AddNamedSystem("oracle", ObserverOracle(stages=observer_force_stages(
        kind=o.kind, momentum_gain=o.gain, acceleration_gain=o.acceleration_gain,
        imu_cutoff_hz=None if s.sensors.ideal else s.sensors.imu.accel_cutoff_hz,
        period=period), period=period))
    sensor = builder.AddNamedSystem(
        "interaction_sensor",
        InteractionSensor(
            tip_geometry=hexarotor.tip_geometry_id(),
            body_index=hexarotor.body().index(),
        ),
    )

    starts = phase_start_times(s.trajectory)
    k_eff = effective_stiffness(c.stiffness_translation[1], s.wall.stiffness)
    force_controller = builder.AddNamedSystem(
        "force_controller",
        ForceController(
            enabled=fc.feedback != "none",
            gain=fc.bandwidth / k_eff,
            period=fc.period,
            t_on=float(starts[3]),
            max_force=fc.max_force,
            min_offset=minimum_offset(fc.min_force, k_eff, s.trajectory.push_depth),
            max_offset=fc.max_offset,
            loss_detection=fc.contact_loss_detection,
            loss_threshold=fc.loss_threshold,
            loss_time=fc.loss_time,
        ),
    )
    set_point = builder.AddNamedSystem("set_point", Adder(2, 3))

    connect = builder.Connect
    connect(trajectory.GetOutputPort("p_WD"), set_point.get_input_port(0))
    connect(force_controller.GetOutputPort("p_WD_offset"), set_point.get_input_port(1))
    connect(set_point.get_output_port(), controller.GetInputPort("p_WD"))
    feedback_system, feedback_port = FEEDBACK_PORTS[fc.feedback]
    connect(builder.GetSubsystemByName(feedback_system).GetOutputPort(feedback_port),
            force_controller.GetInputPort("F_feedback"))
    if fc.feedback == "separated":
        connect(separator.GetOutputPort("estimating"),
                force_controller.GetInputPort("feedback_valid"))
    # Everything the vehicle computes reads what it senses; the plant's own state goes only to
    # the physics (air, tether, power telemetry), the references and the log.
    connect(hexarotor.GetOutputPort("state"), sensors.GetInputPort("plant_state"))
    connect(hexarotor.GetOutputPort("rotor_speeds"), sensors.GetInputPort("rotor_speeds"))
    if sensors.has_imu:
        for name in ("body_poses", "body_spatial_velocities", "body_spatial_accelerations"):
            connect(hexarotor.GetOutputPort(name), sensors.GetInputPort(name))
    sensed_state = sensors.GetOutputPort("state")
    sensed_speeds = sensors.GetOutputPort("rotor_speeds")
    connect(sensed_state, force_controller.GetInputPort("plant_state"))
    connect(trajectory.GetOutputPort("F_push_d"), force_controller.GetInputPort("F_push_d"))
    connect(trajectory.GetOutputPort("v_WD"), controller.GetInputPort("v_WD"))
    connect(sensed_state, controller.GetInputPort("plant_state"))
    if s.inner_loop.enabled:
        # The autopilot's loop sits between the command and the rotors; the observer, as on
        # BetaX, computes its wrench from the command and so does not model it.
        inner_loop = builder.AddNamedSystem("inner_loop", InnerLoop(
            M_model=M_model, bandwidth=s.inner_loop.bandwidth, channels=s.inner_loop.channels,
            period=period, w_min=h.rotor_speed_min, w_max=h.rotor_speed_max,
            w_initial=w_hover))
        connect(controller.GetOutputPort("rotor_speed_command"),
                inner_loop.GetInputPort("rotor_speed_command"))
        connect(inner_loop.GetOutputPort("rotor_speed_command"),
                hexarotor.GetInputPort("rotor_speed_command"))
        observer_speeds = controller.GetOutputPort("rotor_speed_command")
    else:
        connect(
            controller.GetOutputPort("rotor_speed_command"),
            hexarotor.GetInputPort("rotor_speed_command"),
        )
        observer_speeds = sensed_speeds
    # Every wind enters as the free body's generalized force ([torque; force] in W at the
    # body origin); the tether, when enabled, as a spatial force at its attachment.
    connect(wind.GetOutputPort("generalized_force"),
            hexarotor.GetInputPort("external_generalized_force"))
    if s.tether.enabled:
        connect(tether.GetOutputPort("spatial_force"),
                hexarotor.GetInputPort("external_spatial_force"))
    if aerodynamics:
        background = wind_field.GetOutputPort("v_wind_W") if airspeed else \
            wind_field.get_output_port()
        if local:
            connect(background, local_air.GetInputPort("v_wind_W"))
            connect(hexarotor.GetOutputPort("state"), local_air.GetInputPort("plant_state"))
            connect(hexarotor.GetOutputPort("rotor_speeds"),
                    local_air.GetInputPort("rotor_speeds"))
            connect(local_air.GetOutputPort("v_wind_points_W"),
                    wind.GetInputPort("v_wind_points_W"))
        else:
            connect(background, wind.GetInputPort("v_wind_W"))
        connect(hexarotor.GetOutputPort("state"), wind.GetInputPort("plant_state"))
        connect(hexarotor.GetOutputPort("rotor_speeds"), wind.GetInputPort("rotor_speeds"))
    connect(hexarotor.GetOutputPort("state"), power_sensor.GetInputPort("plant_state"))
    connect(hexarotor.GetOutputPort("rotor_speeds"), power_sensor.GetInputPort("rotor_speeds"))
    if local:
        connect(local_air.GetOutputPort("v_wind_points_W"),
                power_sensor.GetInputPort("v_wind_points_W"))
    else:
        connect(wind.GetOutputPort("v_wind_W"), power_sensor.GetInputPort("v_wind_W"))
    connect(hexarotor.GetOutputPort("state"), tether.GetInputPort("plant_state"))
    connect(sensed_state, observer.GetInputPort("plant_state"))
    connect(observer_speeds, observer.GetInputPort("rotor_speeds"))
    if s.observer.kind != "momentum":
        connect(sensors.GetOutputPort("accel"), observer.GetInputPort("accel"))
        connect(sensors.GetOutputPort("gyro"), observer.GetInputPort("gyro"))
    connect(observer.GetOutputPort("wrench_hat"), separator.GetInputPort("wrench_hat"))
    connect(sensed_speeds, separator.GetInputPort("rotor_speeds"))
    connect(sensed_state, separator.GetInputPort("plant_state"))
    connect(builder.GetSubsystemByName("power_sensor").GetOutputPort("rotor_power"),
            separator.GetInputPort("rotor_power"))  # per-rotor power telemetry (ESC)
    connect(hexarotor.GetOutputPort("contact_wrench_W"), oracle.GetInputPort("contact_wrench_W"))
    connect(wind.GetOutputPort("F_aero_W"), oracle.GetInputPort("F_aero_W"))
    connect(tether.GetOutputPort("F_tether_W"), oracle.GetInputPort("F_tether_W"))
    connect(hexarotor.GetOutputPort("state"), oracle.GetInputPort("plant_state"))
    connect(hexarotor.GetOutputPort("contact_results"), sensor.GetInputPort("contact_results"))
    connect(hexarotor.GetOutputPort("state"), sensor.GetInputPort("plant_state"))
    if c.feedforward:
        zero_torque = builder.AddNamedSystem("zero_torque", ConstantVectorSource(np.zeros(3)))
        feedforward = builder.AddNamedSystem("feedforward_mux", Multiplexer([3, 3]))
        connect(zero_torque.get_output_port(), feedforward.get_input_port(0))
        connect(separator.GetOutputPort("F_aero_hat"), feedforward.get_input_port(1))
        connect(feedforward.get_output_port(), controller.GetInputPort("feedforward_wrench"))

    # One VectorLogSink behind one Multiplexer: every logger is a periodic event Drake
    # schedules at every step, so nineteen of them cost 15 % of the loop; one costs 1/19.
    ports = [builder.GetSubsystemByName(system_name).GetOutputPort(port_name)
             for system_name, port_name in LOGGED_SIGNALS.values()]
    sizes = [port.size() for port in ports]
    signals = builder.AddNamedSystem("log_signals", Multiplexer(sizes))
    for i, port in enumerate(ports):
        connect(port, signals.get_input_port(i))
    logger = builder.AddNamedSystem(
        "log", VectorLogSink(sum(sizes), publish_period=sp.sample_period))
    connect(signals.get_output_port(), logger.get_input_port())
    ends = np.cumsum(sizes).tolist()
    log_columns = {name: slice(end - size, end)
                   for name, size, end in zip(LOGGED_SIGNALS, sizes, ends, strict=True)}

    visualizers = []
    if meshcat is not None:
        from hexsep.visualization import AddVisualization

        visualizers = AddVisualization(builder, hexarotor, meshcat=meshcat, scenario=s)
    diagram = builder.Build()
    diagram.set_name("hexsep_closed_loop")
    return ClosedLoop(diagram, scenario, hexarotor, logger, log_columns, visualizers)


def static_push(
    force: float,
    *,
    tangential: float = 0.0,
    duration: float = 2.0,
    hexarotor: HexarotorParams | None = None,
    wall: WallParams | None = None,
    plant_config: MultibodyPlantConfig | None = None,
    flat: bool = False,
    monitor=None,
):
    """A body carrying the tip pad, gravity off, pushed with a constant force into the wall.

    The force acts at the tip E (so it makes no moment): ``force`` [N] along +y, into the
    wall, and ``tangential`` [N] along +x. Returns (penetration [m] of E, (tau, F) contact
    wrench on the body in W [N m, N], body velocity [m/s] in W) after ``duration`` [s].
    ``plant_config`` defaults to a 1 ms discrete plant (Drake's default contact solver).

    The body is free by default. The friction then acts at the pad's face, off the line of
    the push, and its moment spins the body about z once it slides. With ``flat=True`` the
    body is held from rotating: three PrismaticJoints (x, then y, then z, through two
    massless carriages) attach it to the world, so it translates freely with the pad face
    parallel to the wall (Drake has no single translation-only joint; a PlanarJoint would
    leave the spin about z free). ``monitor``, if given, is called after every step of the
    simulator with (t, depth, (tau, F), v), the same quantities at that time.
    """
    hex_params = hexarotor or HexarotorParams()
    wall_params = wall or WallParams()
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(plant_config or MultibodyPlantConfig(time_step=1e-3), builder)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    body = plant.AddRigidBody(
        "B",
        SpatialInertia(
            hex_params.mass,
            np.zeros(3),
            UnitInertia(*np.array(hex_params.inertia) / hex_params.mass),
        ),
    )
    p_W0 = np.array([0.0, wall_params.position_y - hex_params.rod_length, 1.0])
    joints = []
    if flat:
        parent = plant.world_body()
        for name, axis in (("x", [1.0, 0, 0]), ("y", [0, 1.0, 0]), ("z", [0, 0, 1.0])):
            child = body if name == "z" else plant.AddRigidBody(
                f"carriage_{name}", SpatialInertia.Zero())
            joints.append(plant.AddJoint(PrismaticJoint(
                f"slide_{name}", parent.body_frame(), child.body_frame(), axis)))
            parent = child
    RegisterTipCollision(plant, body, hex_params, wall_params)
    AddWall(plant, wall_params)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyContextFromRoot(context)
    applied = ExternallyAppliedSpatialForce()
    applied.body_index = body.index()
    applied.p_BoBq_B = hex_params.p_BE  # push along the rod, through the tip: no moment
    applied.F_Bq_W = SpatialForce(np.zeros(3), [tangential, force, 0.0])
    plant.get_applied_spatial_force_input_port().FixValue(plant_context, [applied])
    if flat:
        for joint, p in zip(joints, p_W0, strict=True):
            joint.set_translation(plant_context, p)
    else:
        plant.SetFreeBodyPose(plant_context, body, RigidTransform(p_W0))
    tip = plant.GetCollisionGeometriesForBody(body)[0]

    def read():
        X_WB = plant.EvalBodyPoseInWorld(plant_context, body)
        results = plant.get_contact_results_output_port().Eval(plant_context)
        wrench = interaction_wrench_W(results, tip, body.index(), X_WB.translation())
        depth = X_WB.translation()[1] + hex_params.rod_length - wall_params.position_y
        v = plant.EvalBodySpatialVelocityInWorld(plant_context, body).translational()
        return depth, wrench, v

    simulator = Simulator(diagram, context)
    if monitor is not None:
        def _monitor(root_context):
            monitor(root_context.get_time(), *read())
            return EventStatus.Succeeded()

        simulator.set_monitor(_monitor)
    simulator.AdvanceTo(duration)
    return read()


# ----------------------------------------------------------------------------- the floor
def floor_wrench_gains(scenario) -> tuple[np.ndarray, np.ndarray]:
    """(D, y0) of the floor's linear impedance: W = D [x; p_WD; v_WD] + y0, (tau, F) in B.

    The impedance law of :func:`hexsep.systems.impedance_controller.impedance_wrench`
    linearised about level hover (R_WB = I, rotation vector = 2 q_xyz, no gyroscopic term):
    F_E = K_p (p_WD - p_WB - p_BE) + D_p (v_WD - v_WB + p_BE x w), tau = -2 K_R q_xyz - D_R w
    + p_BE x F_E, F = F_E + m g e_z.
    """
    h, c = scenario.hexarotor, scenario.controller
    K_p, D_p = np.diag(c.stiffness_translation), np.diag(c.damping_translation)
    K_R, D_R = np.diag(c.stiffness_rotation), np.diag(c.damping_rotation)
    p = h.p_BE
    S = np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])  # p_BE x
    # F_E = G [q (4), p (3), w (3), v (3), p_WD (3), v_WD (3)] + g
    G = np.zeros((3, 19))
    G[:, 4:7] = -K_p
    G[:, 7:10] = D_p @ S
    G[:, 10:13] = -D_p
    G[:, 13:16] = K_p
    G[:, 16:19] = D_p
    g = -K_p @ p
    D = np.zeros((6, 19))
    D[:3] = S @ G
    D[:3, 1:4] += -2.0 * K_R
    D[:3, 7:10] += -D_R
    D[3:] = G
    y0 = np.concatenate([S @ g, g + [0.0, 0.0, h.mass * 9.81]])
    return D, y0


def floor_set_points(scenario, knot_period: float = 0.01):
    """The trajectory's [p_WD; v_WD] as a first-order-hold PiecewisePolynomial (knots 10 ms)."""
    from pydrake.trajectories import PiecewisePolynomial

    from hexsep.physics.trajectory import desired_state, phase_start_times

    starts = phase_start_times(scenario.trajectory)
    end = float(starts[-1]) + 1.0
    times = np.arange(0.0, end + knot_period, knot_period)
    values = np.array([
        np.concatenate(desired_state(
            t, scenario.trajectory, p_WE0=scenario.hexarotor.p_BE,
            wall_y=scenario.wall.position_y, starts=starts)[:2])
        for t in times
    ]).T
    return PiecewisePolynomial.FirstOrderHold(times, values)


def MakeFloorLoop(scenario):
    """The scenario's plant and wall flown by Drake C++ primitives only (no Python system).

    Same MultibodyPlant (config, body, tip pad, wall) and Drake ``Propeller``; the set point
    is a ``TrajectorySource``; the impedance is its linearisation (:func:`floor_wrench_gains`)
    as an ``AffineSystem`` with the inverse model allocation folded in, so it outputs the
    propeller command u = |w| w directly; the motors are a first-order discrete
    ``LinearSystem`` on u at the controller period; the wind (mean + 3 Hz sine + Gaussian noise
    held 10 ms, ``Sine``, ``RandomSource``) enters the plant's generalised force port at the
    body origin. Returns (diagram, plant, body).
    """
    from pydrake.common import RandomDistribution
    from pydrake.multibody.plant import AddMultibodyPlant
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import (
        Adder,
        AffineSystem,
        ConstantVectorSource,
        LinearSystem,
        MatrixGain,
        Multiplexer,
        RandomSource,
        Sine,
        TrajectorySource,
    )

    from hexsep.physics.allocation import allocation_inverse, hexarotor_allocation
    from hexsep.physics.wind import wind_direction
    from hexsep.systems.hexarotor import AddHexarotorBody, MakePropeller
    from hexsep.systems.rotors import rotor_decay

    s, h = scenario, scenario.hexarotor
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(s.plant, builder)
    body = AddHexarotorBody(plant, h, s.wall)
    plant.Finalize()
    period = s.controller.period
    set_point = builder.AddNamedSystem("set_point", TrajectorySource(floor_set_points(s)))
    mux = builder.AddNamedSystem("mux", Multiplexer([13, 6]))
    D, y0 = floor_wrench_gains(s)
    M_inv = allocation_inverse(hexarotor_allocation(h, s.controller_tilt_deg))
    impedance = builder.AddNamedSystem("impedance", AffineSystem(
        A=np.zeros((0, 0)), B=np.zeros((0, 19)), f0=np.zeros(0), C=np.zeros((6, 0)),
        D=M_inv @ D, y0=M_inv @ y0))
    decay = rotor_decay(period, h.motor_time_constant)
    motors = builder.AddNamedSystem("motors", LinearSystem(
        A=decay * np.eye(6), B=(1.0 - decay) * np.eye(6), C=np.eye(6), D=np.zeros((6, 6)),
        time_period=period))
    propeller = builder.AddNamedSystem("propeller", MakePropeller(body, h))
    connect = builder.Connect
    connect(plant.get_state_output_port(), mux.get_input_port(0))
    connect(set_point.get_output_port(), mux.get_input_port(1))
    connect(mux.get_output_port(), impedance.get_input_port())
    connect(impedance.get_output_port(), motors.get_input_port())
    connect(motors.get_output_port(), propeller.get_command_input_port())
    connect(plant.get_body_poses_output_port(), propeller.get_body_poses_input_port())
    connect(propeller.get_spatial_forces_output_port(),
            plant.get_applied_spatial_force_input_port())

    w = s.wind
    direction = np.concatenate([np.zeros(3), wind_direction(w.angle_deg)]).reshape(6, 1)
    if not w.enabled:
        direction[:] = 0.0
    mean = builder.AddNamedSystem("wind_mean", ConstantVectorSource([w.constant]))
    sine = builder.AddNamedSystem("wind_sine", Sine(
        amplitude=w.sine_amplitude, frequency=2 * np.pi * w.sine_frequency, phase=0.0, size=1))
    noise = builder.AddNamedSystem("wind_noise", RandomSource(
        RandomDistribution.kGaussian, 1, w.noise_period))
    noise_gain = builder.AddNamedSystem("wind_noise_gain", MatrixGain([[w.noise_amplitude]]))
    magnitude = builder.AddNamedSystem("wind_magnitude", Adder(3, 1))
    generalized = builder.AddNamedSystem("wind_force", MatrixGain(direction))
    connect(mean.get_output_port(), magnitude.get_input_port(0))
    connect(sine.get_output_port(0), magnitude.get_input_port(1))
    connect(noise.get_output_port(), noise_gain.get_input_port())
    connect(noise_gain.get_output_port(), magnitude.get_input_port(2))
    connect(magnitude.get_output_port(), generalized.get_input_port())
    connect(generalized.get_output_port(), plant.get_applied_generalized_force_input_port())
    diagram = builder.Build()
    diagram.set_name("hexsep_floor")
    return diagram, plant, body


def FloorInitialState(diagram, plant, scenario, context) -> None:
    """Motors at hover speed (u = |w| w of the nominal hover), as in the full loop."""
    from hexsep.physics.allocation import hexarotor_allocation

    h = scenario.hexarotor
    u = np.linalg.solve(hexarotor_allocation(h), [0, 0, 0, 0, 0, h.mass * 9.81])
    motors = diagram.GetSubsystemByName("motors")
    motors.GetMyMutableContextFromRoot(context).SetDiscreteState(u)


def FloorSimulator(scenario):
    """A Simulator of :func:`MakeFloorLoop`, motors at hover; returns (simulator, plant, body)."""
    from pydrake.systems.analysis import Simulator

    diagram, plant, body = MakeFloorLoop(scenario)
    simulator = Simulator(diagram)
    FloorInitialState(diagram, plant, scenario, simulator.get_mutable_context())
    simulator.Initialize()
    return simulator, plant, body
