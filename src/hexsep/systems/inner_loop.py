"""The autopilot's inner loop between the outer controller's command and the rotors.

Reads the rotor speeds the outer controller commands, turns them into the wrench with the
controller's M, lags the torque (or the whole wrench) by a first-order loop of bandwidth
omega_c and sends the rotor speeds of the lagged wrench (:mod:`hexsep.physics.inner_loop`).

The output is computed from the command it reads (direct feedthrough): over the control
period [t_k, t_k+1) the rotors get

    W_k = inner_loop_step(W_k-1, W_cmd,k)     (the torque's lag step; the force passes through)

with W_cmd,k the controller's command issued at t_k, so a command reaches the rotors in the
period it is issued. Discrete state: the lagged wrench W_k-1 (tau, F) in B of the period
before, advanced at t_k+1 (offset one period) with the command of [t_k, t_k+1), which is the
input's value just before the controller's own update at that instant.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from hexsep.physics.allocation import allocation_inverse
from hexsep.physics.inner_loop import (
    first_order_alpha,
    inner_loop_step,
    speeds_from_wrench,
    wrench_from_speeds,
)


class InnerLoop(LeafSystem):
    """First-order autopilot loop on the commanded wrench.

    .. pydrake_system::
        name: InnerLoop
        input_ports:
        - rotor_speed_command
        output_ports:
        - rotor_speed_command
    """

    def __init__(self, *, M_model: np.ndarray, bandwidth: float, channels: str, period: float,
                 w_min: float, w_max: float, w_initial):
        super().__init__()
        self._M = np.asarray(M_model, float)
        self._M_inv = allocation_inverse(self._M)
        self._alpha = first_order_alpha(bandwidth, period)
        self._channels = channels
        self._limits = (w_min, w_max)
        self._command = self.DeclareVectorInputPort("rotor_speed_command", 6)
        w0 = np.asarray(w_initial, float)
        self._wrench = self.DeclareDiscreteState(wrench_from_speeds(self._M, w0))
        self.DeclarePeriodicDiscreteUpdateEvent(period, period, self._update)
        self.DeclareVectorOutputPort(
            "rotor_speed_command", 6, self._calc_speeds,
            prerequisites_of_calc={self.xd_ticket(), self._command.ticket()})

    def _lagged(self, context) -> np.ndarray:
        """W_k: the lag step from the state's W_k-1 towards the command read now."""
        target = wrench_from_speeds(self._M, self._command.Eval(context))
        return inner_loop_step(context.get_discrete_state(self._wrench).get_value(), target,
                               self._alpha, self._channels)

    def _update(self, context, discrete_state):
        discrete_state.set_value(self._wrench, self._lagged(context))

    def _calc_speeds(self, context, output):
        output.SetFromVector(speeds_from_wrench(self._M_inv, self._lagged(context),
                                                *self._limits))
