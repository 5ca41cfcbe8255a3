"""The air each part of the vehicle sees: the background wind plus a fan's jet and the wash
a screen turns along the wall, at the centre of pressure and at each rotor hub.

    v_w(Q) = v_wind + v_jet(p_WQ, n(t)) + v_wall_jet(p_WQ, hubs, axes, rotor speeds)

for Q = Cp, P_1..P_6 (:mod:`hexsep.physics.jet`, :mod:`hexsep.physics.wall_air`). The jet's
fluctuation n(t) (3 unit-variance components, axial and two lateral) is a first-order
Gauss-Markov process of correlation time ``fan.turbulence_time``, run in Drake C++: a
``RandomSource`` every ``fan.sample_period`` into a discrete ``LinearSystem``
n_k = a n_{k-1} + sqrt(1 - a^2) e_k, a = exp(-T / tau), started in its stationary N(0, I).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LinearSystem, RandomSource

from hexsep.physics.aerodynamics import body_pose_W, make_point_aero_model
from hexsep.physics.jet import jet_velocity, lateral_axes
from hexsep.physics.wall_air import wall_jet_wash

JET_SEED_KEY = 0x3E7_0019
"""Mixed into the scenario seed for the jet's fluctuation."""


class LocalAirVelocity(LeafSystem):
    """Wind [m/s] in W at the centre of pressure and the six hubs, 21 = 7 x 3, row by row,
    computed when read (the aerodynamics samples it, ``aero.local_sample_period``).

    .. pydrake_system::
        name: LocalAirVelocity
        input_ports:
        - plant_state
        - rotor_speeds
        - v_wind_W
        - jet_noise
        output_ports:
        - v_wind_points_W
    """

    def __init__(self, *, fan, wall_air, aero, hexarotor, wall_y: float):
        super().__init__()
        self._model = make_point_aero_model(aero, hexarotor)
        self._fan = fan if fan.enabled else None
        self._reflection = wall_air.reflection if wall_air.enabled else 0.0
        self._wall_y = float(wall_y)
        self._aero = aero
        self._state = self.DeclareVectorInputPort("plant_state", 13)
        self._speeds = self.DeclareVectorInputPort("rotor_speeds", 6)
        self._wind = self.DeclareVectorInputPort("v_wind_W", 3)
        self._noise = self.DeclareVectorInputPort("jet_noise", 3)
        if self._fan is not None:
            d = np.asarray(fan.direction, float) / np.linalg.norm(fan.direction)
            self._jet_axes = (d, *lateral_axes(d))
            self._outlet = np.asarray(fan.position, float)
        self._points_B = self._model.points_B()
        self.DeclareVectorOutputPort(
            "v_wind_points_W", 21, lambda c, o: o.set_value(self.velocities(c).ravel()),
            prerequisites_of_calc={port.ticket() for port in
                                   (self._state, self._speeds, self._wind, self._noise)})

    def velocities(self, context) -> np.ndarray:
        """(7, 3) [m/s] in W."""
        R, p = body_pose_W(self._state.Eval(context))
        points = p + self._points_B @ R.T
        v = np.tile(self._wind.Eval(context), (7, 1))
        f = self._fan
        if f is not None:
            v += jet_velocity(points, self._noise.Eval(context), outlet_W=self._outlet,
                              direction_W=f.direction, u0=f.outlet_speed, diameter=f.diameter,
                              B=f.decay_constant, S=f.spread_rate, x0=f.virtual_origin,
                              intensity=f.turbulence_intensity, lateral_ratio=f.lateral_ratio,
                              axes=self._jet_axes)
        if self._reflection > 0.0:
            thrust = self._model.thrust_ratio * self._speeds.Eval(context) ** 2
            v += wall_jet_wash(points, points[1:], self._model.axes @ R.T, thrust,
                               wall_y=self._wall_y, air_density=self._aero.air_density,
                               rotor_radius=self._aero.rotor_radius,
                               reflection=self._reflection)
        return v


def jet_noise_filter(turbulence_time: float, period: float) -> tuple[float, float]:
    """(a, b) of n_k = a n_{k-1} + b e_k with unit stationary variance: a = exp(-T / tau),
    b = sqrt(1 - a^2)."""
    a = math.exp(-period / turbulence_time)
    return a, math.sqrt(1.0 - a * a)


class LocalAirField(Diagram):
    """The local air (``LocalAirVelocity``) with the jet's fluctuation in C++. Call
    :meth:`SeedContext` on every new context.

    .. pydrake_system::
        name: LocalAirField
        input_ports:
        - plant_state
        - rotor_speeds
        - v_wind_W
        output_ports:
        - v_wind_points_W
    """

    def __init__(self, *, fan, wall_air, aero, hexarotor, wall_y: float, seed: int):
        super().__init__()
        self._seed = int(seed)
        builder = DiagramBuilder()
        air = builder.AddNamedSystem("local_air_velocity", LocalAirVelocity(
            fan=fan, wall_air=wall_air, aero=aero, hexarotor=hexarotor, wall_y=wall_y))
        self._noise = None
        if fan.enabled and fan.turbulence_intensity > 0:
            a, b = jet_noise_filter(fan.turbulence_time, fan.sample_period)
            self._noise = builder.AddNamedSystem("jet_noise_source", RandomSource(
                RandomDistribution.kGaussian, 3, fan.sample_period))
            gm = builder.AddNamedSystem("jet_noise", LinearSystem(
                a * np.eye(3), b * np.eye(3), np.eye(3), np.zeros((3, 3)), fan.sample_period))
            key = (self._seed ^ JET_SEED_KEY) & (2**64 - 1)
            gm.configure_default_state(
                np.random.Generator(np.random.Philox(key=key)).standard_normal(3))
            builder.Connect(self._noise.get_output_port(), gm.get_input_port())
            noise = gm.get_output_port()
        else:
            noise = builder.AddNamedSystem(
                "no_jet_noise", ConstantVectorSource(np.zeros(3))).get_output_port()
        builder.Connect(noise, air.GetInputPort("jet_noise"))
        for name in ["plant_state", "rotor_speeds", "v_wind_W"]:
            builder.ExportInput(air.GetInputPort(name), name)
        builder.ExportOutput(air.GetOutputPort("v_wind_points_W"), "v_wind_points_W")
        builder.BuildInto(self)

    def SeedContext(self, root_context) -> None:
        """Seeds the jet's RandomSource in ``root_context`` from the scenario seed."""
        if self._noise is None:
            return
        generator = RandomGenerator((self._seed ^ JET_SEED_KEY) & 0xFFFFFFFF)
        self._noise.SetRandomContext(self._noise.GetMyMutableContextFromRoot(root_context),
                                     generator)
