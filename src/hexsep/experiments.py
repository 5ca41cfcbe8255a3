"""Independent checks of the model, runnable outside the closed loop.

``static_push``: the tip pad on a free body, gravity off, pressed into the wall by a known
force; the tests and ``scripts/measure_block_figures.py`` read the wall's stiffness and
friction from it.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForce,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from hexsep.params import HexarotorParams, WallParams
from hexsep.systems.contact_sensor import interaction_wrench_W
from hexsep.systems.hexarotor import RegisterTipCollision
from hexsep.systems.wall import AddWall


def static_push(
    force: float,
    *,
    tangential: float = 0.0,
    duration: float = 2.0,
    hexarotor: HexarotorParams | None = None,
    wall: WallParams | None = None,
    plant_config: MultibodyPlantConfig | None = None,
):
    """A free body carrying the tip pad, gravity off, pushed with a constant force into the wall.

    The force acts at the tip E (so it makes no moment): ``force`` [N] along +y, into the
    wall, and ``tangential`` [N] along +x. Returns (penetration [m] of E, (tau, F) contact
    wrench on the body in W [N m, N], body velocity [m/s] in W) after ``duration`` [s].
    ``plant_config`` defaults to a 1 ms discrete plant (Drake's default contact solver).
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
    plant.SetFreeBodyPose(
        plant_context,
        body,
        RigidTransform([0.0, wall_params.position_y - hex_params.rod_length, 1.0]),
    )
    Simulator(diagram, context).AdvanceTo(duration)
    X_WB = plant.EvalBodyPoseInWorld(plant_context, body)
    results = plant.get_contact_results_output_port().Eval(plant_context)
    tip = plant.GetCollisionGeometriesForBody(body)[0]
    wrench = interaction_wrench_W(results, tip, body.index(), X_WB.translation())
    depth = X_WB.translation()[1] + hex_params.rod_length - wall_params.position_y
    v = plant.EvalBodySpatialVelocityInWorld(plant_context, body).translational()
    return depth, wrench, v
