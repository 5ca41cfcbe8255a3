"""The wall: a rigid hydroelastic half-space at y = y_w, pressed by a compliant tip sphere.

Mapping of the thesis's Kelvin-Voigt K, B (eq. 4.2) onto Drake (README, "Wall contact").
The wall is a rigid half-space and the tip a compliant sphere of radius r and
hydroelastic modulus E, whose pressure field is p = E (1 - s / r) at distance s
from its centre. Pressed by delta into the plane (q = r - delta), the contact is
the disc where the plane cuts the sphere, and

    F_n(delta) = 2 pi E (r^2 / 6 - q^2 / 2 + q^3 / (3 r))
    k(delta)   = dF_n/d delta = 2 pi E delta (1 - delta / r)

(F_n ~ pi E delta^2 for delta << r: Hunt-Crossley's x^n with n = 2, eq. 2.9).
K is matched as the tangent stiffness at the nominal push F_0: delta_0 solves
F_n / k = F_0 / K (E cancels), then E = K / (2 pi delta_0 (1 - delta_0 / r)).
Drake's dissipation is Hunt-Crossley, F_n = F_e (1 + d delta_dot), so the
effective damping is d F_e; matching B at F_0 gives d = B / F_0.

The wall is the rigid side so that every contact normal is the wall normal:
sliding along the wall then feels Coulomb friction only. (A rigid curved tip in
a compliant wall would feel a large Hunt-Crossley "ploughing" drag, d v F_e, at
the thesis's B.)
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import (
    AddRigidHydroelasticProperties,
    Box,
    HalfSpace,
    ProximityProperties,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant

from hexsep.params import WallParams


def sphere_contact_force(delta: float, *, modulus: float, radius: float) -> float:
    """Normal force [N] of a compliant sphere pressed ``delta`` [m] into a rigid plane."""
    q = radius - delta
    return 2 * np.pi * modulus * (radius**2 / 6 - q**2 / 2 + q**3 / (3 * radius))


def sphere_contact_stiffness(delta: float, *, modulus: float, radius: float) -> float:
    """Tangent normal stiffness dF_n/d delta [N/m] at penetration ``delta`` [m]."""
    return 2 * np.pi * modulus * delta * (1 - delta / radius)


def HydroelasticFromKelvinVoigt(
    *, stiffness: float, damping: float, tip_radius: float, nominal_force: float
) -> tuple[float, float, float]:
    """(modulus E [Pa], Hunt-Crossley dissipation d [s/m], depth delta_0 [m]) matching K, B.

    The compliant sphere of radius r then has tangent stiffness K [N/m] and
    damping B [N s/m] at the push force F_0 [N], reached at depth delta_0.
    """
    ratio = nominal_force / stiffness  # F_n / k at delta_0, independent of E
    lo, hi = 0.0, 2.0 * tip_radius / 3.0  # F/k grows monotonically on (0, 2r/3)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        f_over_k = sphere_contact_force(mid, modulus=1.0, radius=tip_radius) / (
            sphere_contact_stiffness(mid, modulus=1.0, radius=tip_radius)
        )
        lo, hi = (mid, hi) if f_over_k < ratio else (lo, mid)
    delta_0 = 0.5 * (lo + hi)
    modulus = stiffness / sphere_contact_stiffness(delta_0, modulus=1.0, radius=tip_radius)
    return modulus, damping / nominal_force, delta_0


def X_WWall(wall: WallParams) -> RigidTransform:
    """Pose of the half-space frame: origin on the wall plane, +z along the face normal (-y)."""
    return RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2), [0.0, wall.position_y, 0.0])


def AddWall(plant: MultibodyPlant, wall: WallParams) -> None:
    """Registers the wall on the world body: rigid hydroelastic half-space + a visual panel."""
    props = ProximityProperties()
    AddRigidHydroelasticProperties(props)
    props.AddProperty("material", "coulomb_friction", CoulombFriction(wall.friction, wall.friction))
    world = plant.world_body()
    plant.RegisterCollisionGeometry(world, X_WWall(wall), HalfSpace(), "wall", props)
    panel = RigidTransform([0.0, wall.position_y + 0.05, 1.5])
    plant.RegisterVisualGeometry(
        world, panel, Box(6.0, 0.1, 3.0), "wall_visual", np.array([0.75, 0.7, 0.6, 0.5])
    )
