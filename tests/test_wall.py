"""Hydroelastic wall: the mapping from Kelvin-Voigt K, B and a static push of known force."""

import numpy as np
import pytest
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
from hexsep.systems.wall import (
    AddWall,
    HydroelasticFromKelvinVoigt,
    pad_contact_force,
    pad_contact_stiffness,
)

HEX = HexarotorParams()
WALL = WallParams()


def test_mapping_matches_K_and_B_at_nominal_force():
    E, d, delta_0 = HydroelasticFromKelvinVoigt(
        stiffness=2260.0, damping=123.0, width=0.04, thickness=0.02, nominal_force=5.0
    )
    geometry = dict(modulus=E, width=0.04, thickness=0.02)
    assert pad_contact_force(delta_0, **geometry) == pytest.approx(5.0, rel=1e-9)
    assert pad_contact_stiffness(delta_0, **geometry) == pytest.approx(2260.0, rel=1e-9)
    assert d * 5.0 == pytest.approx(123.0)


def test_pad_force_is_kelvin_voigt_for_small_depth():
    geometry = dict(modulus=1.0e5, width=0.04, thickness=0.02)
    delta = 1e-7
    k0 = 2 * 1.0e5 * 0.04**2 / 0.02  # E A / (t / 2)
    assert pad_contact_force(delta, **geometry) == pytest.approx(k0 * delta, rel=1e-4)


def _static_push(force: float, *, tangential: float = 0.0, duration: float = 2.0):
    """A free body carrying the tip pad, gravity off, pushed with a constant force into the wall.

    Returns (penetration [m] of the tip E, contact wrench on the body in W, body velocity).
    """
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    body = plant.AddRigidBody(
        "B", SpatialInertia(HEX.mass, np.zeros(3), UnitInertia(*np.array(HEX.inertia) / HEX.mass))
    )
    RegisterTipCollision(plant, body, HEX, WALL)
    AddWall(plant, WALL)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyContextFromRoot(context)
    applied = ExternallyAppliedSpatialForce()
    applied.body_index = body.index()
    applied.p_BoBq_B = HEX.p_BE  # push along the rod, through the tip: no moment
    applied.F_Bq_W = SpatialForce(np.zeros(3), [tangential, force, 0.0])
    plant.get_applied_spatial_force_input_port().FixValue(plant_context, [applied])
    plant.SetFreeBodyPose(
        plant_context, body, RigidTransform([0.0, WALL.position_y - HEX.rod_length, 1.0])
    )
    Simulator(diagram, context).AdvanceTo(duration)
    X_WB = plant.EvalBodyPoseInWorld(plant_context, body)
    results = plant.get_contact_results_output_port().Eval(plant_context)
    tip = plant.GetCollisionGeometriesForBody(body)[0]
    wrench = interaction_wrench_W(results, tip, body.index(), X_WB.translation())
    depth = X_WB.translation()[1] + HEX.rod_length - WALL.position_y
    v = plant.EvalBodySpatialVelocityInWorld(plant_context, body).translational()
    return depth, wrench, v


def test_effective_normal_stiffness_near_5N():
    depth_4, _, _ = _static_push(4.0)
    depth_6, _, _ = _static_push(6.0)
    stiffness = 2.0 / (depth_6 - depth_4)
    assert stiffness == pytest.approx(2260.0, rel=0.20)


@pytest.mark.parametrize("force", [2.0, 5.0, 8.0])
def test_contact_results_balance_the_push(force):
    depth, (tau, F), v = _static_push(force)
    assert depth > 0
    np.testing.assert_allclose(F, [0.0, -force, 0.0], atol=1e-2 * force)
    assert np.linalg.norm(v) < 1e-4


def test_coulomb_friction_holds_below_mu_N_and_slides_above():
    _, (_, F_stick), v_stick = _static_push(5.0, tangential=0.8 * WALL.friction * 5.0, duration=1.0)
    assert abs(v_stick[0]) < 1e-3
    assert F_stick[0] == pytest.approx(-0.8 * WALL.friction * 5.0, rel=0.02)
    _, (_, F_slide), v_slide = _static_push(5.0, tangential=2.0 * WALL.friction * 5.0, duration=1.0)
    assert v_slide[0] > 0.1
    assert -F_slide[0] / -F_slide[1] == pytest.approx(WALL.friction, rel=0.02)
