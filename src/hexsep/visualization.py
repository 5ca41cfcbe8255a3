"""Meshcat: Drake's MeshcatVisualizer and ContactVisualizer plus force arrows, and recordings."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import (
    Box,
    Cylinder,
    MeshcatCone,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.systems.framework import LeafSystem

from hexsep.physics.kinematics import unpack_state

ARROW_SCALE = 0.4  # [m/N] arrow length per newton
VELOCITY_SCALE = 0.25  # [m/(m/s)] arrow length per m/s of wind velocity
ARROWS = {  # name -> (colour, shaft radius [m]); each arrow starts at the body origin
    "wind": (Rgba(0.1, 0.5, 1.0, 1.0), 0.03),  # thick, so the observed arrow shows inside it
    "observed": (Rgba(1.0, 0.5, 0.0, 1.0), 0.015),
    "wind_velocity": (Rgba(0.7, 0.95, 1.0, 0.7), 0.008),  # v_wind_W (zero in the thesis model)
}


def arrow_pose(p_WB: np.ndarray, F_W: np.ndarray,
               scale: float = ARROW_SCALE) -> tuple[RigidTransform, float]:
    """(X_WA, length [m]): a frame at p_WB whose +z points along F_W, and the arrow length
    (``scale`` per unit of F_W)."""
    magnitude = float(np.linalg.norm(F_W))
    if magnitude < 1e-9:
        return RigidTransform(p_WB), 0.0
    z = F_W / magnitude
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    R = RotationMatrix(np.column_stack([x, np.cross(z, x), z]))
    return RigidTransform(R, p_WB), scale * magnitude


class ForceArrows(LeafSystem):
    """Draws the wind force, the observed force and the wind velocity as arrows at the body.

    Publishes every ``period``; while Meshcat records, the arrows are recorded too.

    .. pydrake_system::
        name: ForceArrows
        input_ports:
        - plant_state
        - F_aero_W
        - F_obse_B
        - v_wind_W
    """

    def __init__(self, meshcat, *, period: float = 1 / 30, prefix: str = "/hexsep/forces"):
        super().__init__()
        self._meshcat = meshcat
        self._prefix = prefix
        self._state = self.DeclareVectorInputPort("plant_state", 13)
        self._wind = self.DeclareVectorInputPort("F_aero_W", 3)
        self._observed = self.DeclareVectorInputPort("F_obse_B", 3)
        self._velocity = self.DeclareVectorInputPort("v_wind_W", 3)
        for name, (color, radius) in ARROWS.items():
            path = f"{prefix}/{name}/scaled"
            meshcat.SetObject(f"{path}/shaft", Cylinder(radius, 1.0), color)
            meshcat.SetTransform(f"{path}/shaft", RigidTransform([0.0, 0.0, 0.5]))
            head = MeshcatCone(0.08, 2 * radius, 2 * radius)
            meshcat.SetObject(f"{prefix}/{name}/head", head, color)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)

    def _publish(self, context):
        R_WB, p_WB, _, _ = unpack_state(self._state.Eval(context))
        forces = {"wind": self._wind.Eval(context), "observed": R_WB @ self._observed.Eval(context),
                  "wind_velocity": self._velocity.Eval(context)}
        t = context.get_time()
        for name, F_W in forces.items():
            X_WA, length = arrow_pose(
                p_WB, F_W, VELOCITY_SCALE if name == "wind_velocity" else ARROW_SCALE)
            base = f"{self._prefix}/{name}"
            self._meshcat.SetTransform(base, X_WA, t)
            self._meshcat.SetProperty(f"{base}/scaled", "scale", [1.0, 1.0, max(length, 1e-4)], t)
            head = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, length + 0.08])
            self._meshcat.SetTransform(f"{base}/head", head, t)
            self._meshcat.SetProperty(base, "visible", length > 1e-3, t)


PLATE_SIZE = (0.30, 0.01, 0.30)  # [m] the sensor plate (thesis Fig. 5.2), x, y, z
SCREEN_SIZE = (1.80, 0.02, 1.20)  # [m] the whiteboard behind it
FAN_DEPTH = 0.15  # [m] of the drawn fan


def DrawExperimentScene(meshcat, scenario, prefix: str = "/hexsep/scene") -> list[str]:
    """Draws the sensor plate at the push point, the screen behind it (when the wall's air is
    on) and the fan (when on); returns the Meshcat paths drawn. Pictures only: the contact is
    the wall's half-space, the air the models of ``hexsep.physics``."""
    wall_y, z = scenario.wall.position_y, scenario.trajectory.hover_height
    drawn = []
    plate = f"{prefix}/plate"
    meshcat.SetObject(plate, Box(*PLATE_SIZE), Rgba(0.85, 0.85, 0.9, 0.9))
    meshcat.SetTransform(plate, RigidTransform([0.0, wall_y + PLATE_SIZE[1] / 2, z]))
    drawn.append(plate)
    if scenario.wall_air.enabled:
        screen = f"{prefix}/screen"
        meshcat.SetObject(screen, Box(*SCREEN_SIZE), Rgba(1.0, 1.0, 1.0, 0.6))
        meshcat.SetTransform(screen, RigidTransform(
            [0.0, wall_y + PLATE_SIZE[1] + 0.05 + SCREEN_SIZE[1] / 2, z]))
        drawn.append(screen)
    fan = scenario.fan
    if fan.enabled:
        path = f"{prefix}/fan"
        meshcat.SetObject(path, Cylinder(fan.diameter / 2, FAN_DEPTH), Rgba(0.3, 0.3, 0.35, 1.0))
        direction = np.asarray(fan.direction, float)
        X, _ = arrow_pose(np.asarray(fan.position, float) - 0.5 * FAN_DEPTH * direction
                          / np.linalg.norm(direction), direction, 1.0)
        meshcat.SetTransform(path, X)
        stand = f"{prefix}/fan_stand"
        height = fan.position[2]
        meshcat.SetObject(stand, Cylinder(0.02, height), Rgba(0.3, 0.3, 0.35, 1.0))
        meshcat.SetTransform(stand, RigidTransform(
            [fan.position[0], fan.position[1], height / 2]))
        drawn += [path, stand]
    return drawn


CAMERA_OFFSET = np.array([-1.5, -1.9, 0.9])
"""[m] the camera from its target, W: behind the vehicle (from the take-off side), to its
left and above, 2.6 m away, so the vehicle (1 m across the rotors) and the part of the wall
it slides along (the square's +-0.6 m) fill a 1280x800 view."""

DEFAULT_TARGET = np.array([0.0, 4.75, 1.0])
"""[m] the camera's target without a scenario: the default push point's neighbourhood."""


def camera_pose(scenario=None) -> tuple[np.ndarray, np.ndarray]:
    """(camera, target) in W [m]: the target half way between the vehicle at the wall
    (body at the wall minus its tool's reach, at the hover height) and the wall."""
    if scenario is None:
        target = DEFAULT_TARGET.copy()
    else:
        reach = abs(float(scenario.hexarotor.p_BE[1]))
        target = np.array([0.0, scenario.wall.position_y - reach / 2,
                           scenario.trajectory.hover_height])
    return target + CAMERA_OFFSET, target


def AddVisualization(builder, hexarotor, *, meshcat, scenario=None) -> list:
    """Adds MeshcatVisualizer, ContactVisualizer and ForceArrows; returns them. With a
    ``scenario`` of the experiments (a fan, the wall's air or the experiment path), draws
    their scene (:func:`DrawExperimentScene`)."""
    if scenario is not None and (scenario.fan.enabled or scenario.wall_air.enabled
                                 or scenario.trajectory.kind == "experiment"):
        DrawExperimentScene(meshcat, scenario)
    query = hexarotor.GetOutputPort("query_object")
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, query, meshcat, MeshcatVisualizerParams(publish_period=1 / 30)
    )
    contact = ContactVisualizer.AddToBuilder(
        builder,
        hexarotor.GetOutputPort("contact_results"),
        query,
        meshcat,
        ContactVisualizerParams(publish_period=1 / 30, newtons_per_meter=20.0),
    )
    arrows = builder.AddNamedSystem("force_arrows", ForceArrows(meshcat))
    builder.Connect(hexarotor.GetOutputPort("state"), arrows.GetInputPort("plant_state"))
    builder.Connect(
        builder.GetSubsystemByName("wind").GetOutputPort("F_aero_W"),
        arrows.GetInputPort("F_aero_W"),
    )
    builder.Connect(
        builder.GetSubsystemByName("observer").GetOutputPort("force_hat"),
        arrows.GetInputPort("F_obse_B"),
    )
    builder.Connect(
        builder.GetSubsystemByName("wind").GetOutputPort("v_wind_W"),
        arrows.GetInputPort("v_wind_W"),
    )
    meshcat.SetCameraPose(*camera_pose(scenario))  # the vehicle at the wall, and the wall
    return [visualizer, contact, arrows]
