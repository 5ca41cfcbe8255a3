"""The airspeed aerodynamics block: body drag at the centre of pressure and each rotor's
H-force at its hub (SPEC §3.8), as one generalized force (the wrench at the body origin) for
the plant.

The maths (the air's velocity at a body point, the quadratic body drag, the rotor drag linear
in the rotor speed, and why the inflow's thrust change enters the plant here) is in
:mod:`hexsep.physics.aerodynamics`; this block evaluates it once per change of its inputs
(the control rate: the rotor speeds move every control step) from the plant's state, the
rotor speeds and the wind (uniform, or at the centre of pressure and each
hub where the experiments' air depends on position).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from hexsep.physics.aerodynamics import (
    aerodynamic_wrench_points,
    aerodynamic_wrench_W,
    make_aero_model,
    make_point_aero_model,
    point_airspeeds_B,
    rotation_rows,
    wall_air_wrench,
)
from hexsep.systems.caching import DeclareArrayCache


class AerodynamicWrench(LeafSystem):
    """Drag of the wind on the body and rotors, as a generalized force for the plant.

    ``generalized_force`` (6): [torque about the body origin (the CoM); force] in W, the free
    body's applied generalized force. ``F_aero_W`` [N], ``F_aero_B`` [N] and ``tau_aero_B``
    [N m] are the same wrench for the oracle and the log; ``v_wind_W`` [m/s] passes the
    wind through. One cache entry holds the wrench for all of them.

    With ``local_air`` the wind input is ``v_wind_points_W`` (21): the wind at the centre of
    pressure and at each hub (``hexsep.systems.local_air``), and ``v_wind_W`` is the one at
    the centre of pressure. With ``wall_air`` (``WallAirParams``, enabled) the wrench adds
    the wall's suction and thrust change on the rotors (wall plane y = ``wall_y``). Either
    way the wrench is then sampled into the Context every ``sample_period``
    (``aero.local_sample_period``, 20 ms) at ``sample_offset`` (half a plant step, where the
    discrete plant's state is already the one its next step uses) and held: the air changes
    far slower than 50 Hz at the vehicle, and the position-dependent air costs ten times
    the uniform wind's per evaluation (docs/experiments.md, the bench).

    .. pydrake_system::
        name: AerodynamicWrench
        input_ports:
        - plant_state
        - rotor_speeds
        - v_wind_W
        output_ports:
        - generalized_force
        - F_aero_W
        - F_aero_B
        - tau_aero_B
        - v_wind_W
    """

    def __init__(self, *, aero, hexarotor, local_air: bool = False,
                 wall_air=None, wall_y: float = 0.0, sample_period: float = 0.005,
                 sample_offset: float = 0.0025):
        super().__init__()
        self._model = make_aero_model(aero, hexarotor)
        self._points = local_air or (wall_air is not None and wall_air.enabled)
        self._point_model = make_point_aero_model(aero, hexarotor)
        self._wall_air = wall_air if wall_air is not None and wall_air.enabled else None
        self._wall_y = float(wall_y)
        self._radius = float(aero.rotor_radius)
        self._local = local_air
        self._state = self.DeclareVectorInputPort("plant_state", 13)
        self._speeds = self.DeclareVectorInputPort("rotor_speeds", 6)
        self._wind = (self.DeclareVectorInputPort("v_wind_points_W", 21) if local_air
                      else self.DeclareVectorInputPort("v_wind_W", 3))
        inputs = {self._state.ticket(), self._speeds.ticket(), self._wind.ticket()}
        if self._points:
            self._held = self.DeclareDiscreteState(12)
            self.DeclarePeriodicDiscreteUpdateEvent(sample_period, sample_offset, self._sample)
            self.DeclareInitializationDiscreteUpdateEvent(self._sample)
            inputs = {self.discrete_state_ticket(self._held)}
        # [tau_W, F_W, tau_B, F_B], computed once per change of the inputs: the plant reads it
        # at its steps, the oracle (F_aero_W) at the control rate, the log at 20 Hz.
        self._wrench = DeclareArrayCache(self, "wrench", 12, self._calc_wrench, inputs)
        cached = {self._wrench.ticket()}
        # The plant's applied generalized force of the free body is [torque about Bo; force]
        # in W (the floating joint's velocities are [w_WB; v_WBo] in W): the wrench at the
        # body origin, as a vector (no ExternallyAppliedSpatialForce list to build).
        self.DeclareVectorOutputPort(
            "generalized_force", 6, lambda c, o: o.set_value(self._wrench.Eval(c)[:6]),
            prerequisites_of_calc=cached)
        for name, part in [("F_aero_W", slice(3, 6)), ("F_aero_B", slice(9, 12)),
                           ("tau_aero_B", slice(6, 9))]:
            self.DeclareVectorOutputPort(
                name, 3, lambda c, o, part=part: o.set_value(self._wrench.Eval(c)[part]),
                prerequisites_of_calc=cached)
        self.DeclareVectorOutputPort(
            "v_wind_W", 3, lambda c, o: o.set_value(self._wind.Eval(c)[:3]),
            prerequisites_of_calc={self._wind.ticket()})

    def _calc_wrench(self, context) -> np.ndarray:
        if self._points:
            return context.get_discrete_state(self._held).get_value().copy()
        wrench_W, wrench_B = aerodynamic_wrench_W(
            self._model, self._state.Eval(context), self._wind.Eval(context),
            self._speeds.Eval(context))
        return np.array(wrench_W + wrench_B)

    def _sample(self, context, discrete_state):
        wrench_W, wrench_B = self._point_wrenches(context)
        discrete_state.set_value(self._held, np.concatenate([wrench_W, wrench_B]))

    def _point_wrenches(self, context):
        """((tau_W, F_W), (tau_B, F_B)) with the wind at each point and the wall's air."""
        x = self._state.Eval(context)
        speeds = self._speeds.Eval(context)
        wind = self._wind.Eval(context)
        v_points = wind.reshape(7, 3) if self._local else np.tile(wind, (7, 1))
        wrench_B = aerodynamic_wrench_points(
            self._point_model, point_airspeeds_B(self._point_model, x, v_points), speeds)
        if self._wall_air is not None:
            wrench_B = wrench_B + wall_air_wrench(self._point_model, x, speeds, self._wall_air,
                                                  wall_y=self._wall_y,
                                                  rotor_radius=self._radius)
        R = np.array(rotation_rows(x)).reshape(3, 3)
        wrench_W = np.concatenate([R @ wrench_B[:3], R @ wrench_B[3:]])
        return wrench_W.tolist(), wrench_B.tolist()
