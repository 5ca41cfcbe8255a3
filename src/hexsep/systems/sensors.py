"""What the vehicle senses (SPEC §3.10): one Diagram between the plant and everything that
reads it (controller, observer, force loop, separation).

    plant --body poses, velocities, accelerations; rotor speeds--> imu --accel, gyro-->
    plant --state--> state_estimate <--gyro--            --> state
    plant --rotor_speeds--> esc_telemetry                --> rotor_speeds

With ``ideal`` the plant's exact signals pass through (``state``, ``rotor_speeds``) and the
IMU, when asked for, reads exactly (Drake's ``Accelerometer`` and ``Gyroscope`` alone): the
reference beside the headline, as ``estimator: {exact: true}`` is for the model.
"""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import PassThrough

from hexsep.params import SensorParams
from hexsep.systems.esc_telemetry import EscTelemetry
from hexsep.systems.imu import Imu, MakeX_BS
from hexsep.systems.state_estimate import StateEstimate


class Sensors(Diagram):
    """The vehicle's sensors as one block.

    .. pydrake_system::
        name: Sensors
        input_ports:
        - plant_state
        - rotor_speeds
        - body_poses
        - body_spatial_velocities
        - body_spatial_accelerations
        output_ports:
        - state
        - rotor_speeds
        - accel (with ``imu`` or when not ideal)
        - gyro (with ``imu`` or when not ideal)

    ``state`` has the plant state's layout (13: quaternion, p_WB, w_WB_W, v_WB_W);
    ``accel`` is the specific force [m/s^2] and ``gyro`` the angular velocity [rad/s], in
    the IMU's frame S (:attr:`R_BS`).
    """

    def __init__(self, params: SensorParams, *, body, hover_speed: float, tilt_deg: float,
                 time_step: float, seed: int, imu: bool = False):
        super().__init__()
        self.R_BS = MakeX_BS(params.imu).rotation().matrix()
        self.ideal = params.ideal
        self.has_imu = imu or not params.ideal
        builder = DiagramBuilder()
        state_in = builder.AddNamedSystem("plant_state", PassThrough(13))
        speeds_in = builder.AddNamedSystem("rotor_speeds_in", PassThrough(6))
        builder.ExportInput(state_in.get_input_port(), "plant_state")
        builder.ExportInput(speeds_in.get_input_port(), "rotor_speeds")
        if self.has_imu:
            unit = builder.AddNamedSystem("imu", Imu(
                params.imu, body=body, hover_speed=hover_speed, tilt_deg=tilt_deg, seed=seed,
                ideal=params.ideal))
            for name in ("body_poses", "body_spatial_velocities", "body_spatial_accelerations"):
                builder.ExportInput(unit.GetInputPort(name), name)
            builder.Connect(speeds_in.get_output_port(), unit.GetInputPort("rotor_speeds"))
            builder.ExportOutput(unit.GetOutputPort("accel"), "accel")
            builder.ExportOutput(unit.GetOutputPort("gyro"), "gyro")
        if params.ideal:
            builder.ExportOutput(state_in.get_output_port(), "state")
            builder.ExportOutput(speeds_in.get_output_port(), "rotor_speeds")
        else:
            estimate = builder.AddNamedSystem("state_estimate", StateEstimate(
                params.state_estimate, R_BS=self.R_BS, time_step=time_step, seed=seed))
            builder.Connect(state_in.get_output_port(), estimate.GetInputPort("plant_state"))
            builder.Connect(unit.GetOutputPort("gyro"), estimate.GetInputPort("gyro"))
            builder.ExportOutput(estimate.GetOutputPort("state"), "state")
            esc = builder.AddNamedSystem("esc_telemetry", EscTelemetry(params.esc, seed=seed))
            builder.Connect(speeds_in.get_output_port(), esc.GetInputPort("rotor_speeds"))
            builder.ExportOutput(esc.GetOutputPort("rotor_speeds"), "rotor_speeds")
        builder.BuildInto(self)
