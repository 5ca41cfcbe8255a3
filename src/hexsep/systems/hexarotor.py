"""The hexarotor plant: MultibodyPlant + SceneGraph + Drake ``Propeller`` + rotors + wall.

A small Diagram. The free rigid body B carries the visual model (hub, arms,
six tilted rotor discs, end-effector rod and tip) and one collision
geometry, the compliant pad whose front face is at the tip E. Drake's ``Propeller`` turns the
rotors' u = |w| w into thrust k_f u along each rotor frame's z and drag moment
+-k_m u about it; when the loop has spatial-force disturbances (the airspeed model's wrench,
the tether), an ``ExternallyAppliedSpatialForceMultiplexer`` merges those forces with the
propellers' before they reach the plant. A force at the body origin (the thesis wind) enters
through the plant's applied generalized-force input instead: for the free body that vector is
[torque about Bo; force] in W, the order of its velocities [w_WB_W; v_WB_W].
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    Box,
    Cylinder,
    ProximityProperties,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    ExternallyAppliedSpatialForceMultiplexer,
    MultibodyPlantConfig,
    Propeller,
    PropellerInfo,
)
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.framework import Diagram, DiagramBuilder

from hexsep.params import HexarotorParams, WallParams
from hexsep.physics.allocation import (
    NUM_ROTORS,
    hover_rotor_speeds,
    rotor_azimuths,
    rotor_positions,
    rotor_tilts,
)
from hexsep.systems.rotors import Rotors
from hexsep.systems.wall import AddWall, HydroelasticFromKelvinVoigt

_GREY = np.array([0.3, 0.3, 0.35, 1.0])
_RED = np.array([0.8, 0.15, 0.1, 1.0])
_BLUE = np.array([0.15, 0.3, 0.8, 0.6])
_GREEN = np.array([0.1, 0.7, 0.2, 0.6])


def _add_visuals(plant, body, params: HexarotorParams, X_BP: list[RigidTransform]) -> None:
    plant.RegisterVisualGeometry(body, RigidTransform(), Cylinder(0.08, 0.04), "hub", _GREY)
    for i, X in enumerate(X_BP):
        p = X.translation()
        azimuth = np.arctan2(p[1], p[0])
        X_arm = RigidTransform(RotationMatrix.MakeZRotation(azimuth), p / 2)
        plant.RegisterVisualGeometry(
            body, X_arm, Box(params.arm_length, 0.02, 0.015), f"arm_{i}", _GREY
        )
        color = _RED if i in (0, 1) else _BLUE  # the front pair (toward +x) is red
        plant.RegisterVisualGeometry(body, X, Cylinder(0.1, 0.005), f"rotor_{i}", color)
    p_BE = params.p_BE
    X_rod = RigidTransform(RotationMatrix.MakeXRotation(-np.pi / 2), p_BE / 2)
    plant.RegisterVisualGeometry(body, X_rod, Cylinder(0.01, params.rod_length), "rod", _GREY)


def RegisterTipCollision(plant, body, params: HexarotorParams, wall: WallParams) -> None:
    """Registers the compliant tip pad (hydroelastic, Hunt-Crossley, Coulomb) on ``body``.

    The pad's front face is at the tip E, facing body +y.
    """
    modulus, dissipation, _ = HydroelasticFromKelvinVoigt(
        stiffness=wall.stiffness,
        damping=wall.damping,
        width=params.tip_pad_width,
        thickness=params.tip_pad_thickness,
        nominal_force=wall.nominal_force,
    )
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(params.tip_pad_width, modulus, props)
    props.AddProperty("material", "hunt_crossley_dissipation", dissipation)
    props.AddProperty("material", "coulomb_friction", CoulombFriction(wall.friction, wall.friction))
    X_BPad = RigidTransform(params.p_BE - np.array([0.0, params.tip_pad_thickness / 2, 0.0]))
    pad = Box(params.tip_pad_width, params.tip_pad_thickness, params.tip_pad_width)
    plant.RegisterCollisionGeometry(body, X_BPad, pad, "tip", props)
    plant.RegisterVisualGeometry(body, X_BPad, pad, "tip_visual", _GREEN)


def AddHexarotorBody(plant, params: HexarotorParams, wall: WallParams):
    """Adds the free body "hexarotor" (inertia, visuals, tip pad) and the wall; returns the body.

    The plant is left unfinalised.
    """
    inertia = SpatialInertia(
        params.mass, np.zeros(3), UnitInertia(*(np.asarray(params.inertia) / params.mass))
    )
    body = plant.AddRigidBody("hexarotor", inertia)
    X_BP = rotor_poses(params.arm_length, np.deg2rad(params.tilt_deg))
    _add_visuals(plant, body, params, X_BP)
    RegisterTipCollision(plant, body, params, wall)
    AddWall(plant, wall)
    return body


def MakePropeller(body, params: HexarotorParams) -> Propeller:
    """Drake's ``Propeller``, one ``PropellerInfo`` per rotor (tilt in X_BP, spin alternating)."""
    X_BP = rotor_poses(params.arm_length, np.deg2rad(params.tilt_deg))
    spin = [1.0, -1.0] * (NUM_ROTORS // 2)
    infos = [
        PropellerInfo(body.index(), X, params.thrust_ratio, s * params.moment_ratio)
        for X, s in zip(X_BP, spin, strict=True)
    ]
    return Propeller(infos)


class HexarotorPlant(Diagram):
    """Hexarotor, rotors, propellers and the wall, in one Diagram.

    .. pydrake_system::
        name: HexarotorPlant
        input_ports:
        - rotor_speed_command
        - external_spatial_force (only with ``external_spatial_force``)
        - external_generalized_force (optional)
        output_ports:
        - state
        - rotor_speeds
        - contact_results
        - contact_wrench_W
        - query_object
        - body_poses
        - body_spatial_velocities
        - body_spatial_accelerations

    ``body_*`` are the plant's own ports (what Drake's ``Accelerometer`` and ``Gyroscope``
    read; the accelerations are the last step's, (v_n+1 - v_n) / h, with Drake's sampled
    output ports). ``state`` is the free body's [q (quaternion w,x,y,z; p_WB), v (w_WB_W,
    v_WB_W)], 13.
    ``external_generalized_force`` (6) and ``contact_wrench_W`` (6, the plant's generalized
    contact forces of the vehicle, computed in C++ with the step) are [tau about Bo [N m];
    F [N]] in W. ``external_spatial_force`` exists only when built with
    ``external_spatial_force=True`` (otherwise the propellers feed the plant directly).
    """

    def __init__(
        self,
        *,
        params: HexarotorParams,
        wall: WallParams,
        plant_config: MultibodyPlantConfig,
        control_period: float,
        external_spatial_force: bool = True,
    ):
        super().__init__()
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(plant_config, builder)
        plant.set_name("plant")
        scene_graph.set_name("scene_graph")
        body = AddHexarotorBody(plant, params, wall)
        plant.Finalize()

        w_hover = hover_rotor_speeds(params, -plant.gravity_field().gravity_vector()[2])
        rotors = builder.AddNamedSystem(
            "rotors",
            Rotors(
                period=control_period,
                time_constant=params.motor_time_constant,
                w_min=params.rotor_speed_min,
                w_max=params.rotor_speed_max,
                w_initial=w_hover,
            ),
        )
        propeller = builder.AddNamedSystem("propeller", MakePropeller(body, params))
        builder.Connect(
            rotors.GetOutputPort("propeller_command"), propeller.get_command_input_port()
        )
        builder.Connect(plant.get_body_poses_output_port(), propeller.get_body_poses_input_port())
        builder.ExportInput(rotors.GetInputPort("rotor_speed_command"), "rotor_speed_command")
        if external_spatial_force:
            mux = builder.AddNamedSystem(
                "force_mux", ExternallyAppliedSpatialForceMultiplexer(2))
            builder.Connect(propeller.get_spatial_forces_output_port(), mux.get_input_port(0))
            builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())
            builder.ExportInput(mux.get_input_port(1), "external_spatial_force")
        else:
            builder.Connect(propeller.get_spatial_forces_output_port(),
                            plant.get_applied_spatial_force_input_port())
        builder.ExportInput(plant.get_applied_generalized_force_input_port(),
                            "external_generalized_force")
        builder.ExportOutput(plant.get_state_output_port(), "state")
        builder.ExportOutput(rotors.GetOutputPort("rotor_speeds"), "rotor_speeds")
        builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
        builder.ExportOutput(
            plant.get_generalized_contact_forces_output_port(body.model_instance()),
            "contact_wrench_W")
        builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
        builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
        builder.ExportOutput(plant.get_body_spatial_velocities_output_port(),
                             "body_spatial_velocities")
        builder.ExportOutput(plant.get_body_spatial_accelerations_output_port(),
                             "body_spatial_accelerations")
        builder.BuildInto(self)

        self._plant = plant
        self._scene_graph = scene_graph
        self._rotors = rotors
        self._body = body
        self._w_hover = w_hover
        inspector = scene_graph.model_inspector()
        self._tip_geometry = plant.GetCollisionGeometriesForBody(body)[0]
        assert inspector.GetName(self._tip_geometry).endswith("tip")

    def plant(self):
        return self._plant

    def scene_graph(self):
        return self._scene_graph

    def body(self):
        return self._body

    def tip_geometry_id(self):
        """GeometryId of the tip pad, the only collision geometry on the hexarotor."""
        return self._tip_geometry

    def hover_speeds(self) -> np.ndarray:
        """Rotor speeds [rad/s] that hold the nominal plant in level hover."""
        return self._w_hover.copy()


def rotor_poses(arm_length: float, tilt_rad: float) -> list[RigidTransform]:
    """Poses X_BP_i of the rotor frames (z = thrust axis), for Drake's ``PropellerInfo``."""
    phi = rotor_azimuths()
    beta = rotor_tilts(tilt_rad)
    positions = rotor_positions(arm_length)
    poses = []
    for i in range(NUM_ROTORS):
        arm_axis = np.array([np.cos(phi[i]), np.sin(phi[i]), 0.0])
        R_BP = RotationMatrix(AngleAxis(beta[i], arm_axis))
        poses.append(RigidTransform(R_BP, positions[i]))
    return poses
