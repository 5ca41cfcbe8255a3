"""Rotor dynamics: first-order motor lag with speed limits, output u = |w| w."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from hexsep.allocation import NUM_ROTORS


def rotor_decay(dt: float, time_constant: float) -> float:
    """exp(-dt / tau): the fraction of the speed error left after one step of ``dt``."""
    return float(np.exp(-dt / time_constant))


def rotor_step(
    w: np.ndarray, w_cmd: np.ndarray, *, decay: float, w_min: float, w_max: float
) -> np.ndarray:
    """Rotor speeds [rad/s] one step later, first-order lag toward ``w_cmd``, clamped.

    The lag tau dw/dt = w_cmd - w is integrated exactly over a zero-order-hold
    step: w+ = w_cmd + (w - w_cmd) * decay, decay = :func:`rotor_decay`. The
    command is clamped to [w_min, w_max] first, so the speed never leaves them.
    """
    target = np.clip(w_cmd, w_min, w_max)
    return target + (w - target) * decay


def signed_square(w: np.ndarray) -> np.ndarray:
    """u = |w| w, the propeller command of eq. 4.6."""
    return np.abs(w) * w


class Rotors(LeafSystem):
    """Six motors: commanded speeds in, actual speeds and propeller commands out.

    State: the six rotor speeds w [rad/s] (discrete, updated every ``period``).

    .. pydrake_system::
        name: Rotors
        input_ports:
        - rotor_speed_command
        output_ports:
        - rotor_speeds
        - propeller_command
    """

    def __init__(
        self, *, period: float, time_constant: float, w_min: float, w_max: float,
        w_initial: np.ndarray,
    ):
        super().__init__()
        self._period = period
        self._decay = rotor_decay(period, time_constant)
        self._w_min = w_min
        self._w_max = w_max
        self._command = self.DeclareVectorInputPort("rotor_speed_command", NUM_ROTORS)
        state = self.DeclareDiscreteState(np.asarray(w_initial, dtype=float))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("rotor_speeds", state)
        self.DeclareVectorOutputPort(
            "propeller_command", BasicVector(NUM_ROTORS), self._calc_u,
            prerequisites_of_calc={self.xd_ticket()},
        )

    def _update(self, context, discrete_state):
        w = context.get_discrete_state_vector().get_value()
        discrete_state.get_mutable_vector().set_value(
            rotor_step(w, self._command.Eval(context), decay=self._decay,
                       w_min=self._w_min, w_max=self._w_max)
        )

    def _calc_u(self, context, output):
        w = context.get_discrete_state_vector().get_value()
        output.set_value(np.abs(w) * w)
