"""Force control along the wall normal: an admittance loop on the impedance set point.

The thesis's motivation (Fig. 1.3): the interaction force is the feedback of a force
controller. The impedance controller pushes with K_y (y_D - y_E); pressed on a wall of
stiffness K_w, the push is F = K_eff (y_D - y_w) with K_eff = K_y K_w / (K_y + K_w), nearly
static below the contact mode (~30 rad/s). The loop shifts the set point along the wall
normal n_W = +y by Delta:

    Delta_{k+1} = clip(Delta_k + T (omega / K_eff) (F_d - F_hat), Delta_min, Delta_max)

so that with ideal feedback F follows F_d with the first-order response of bandwidth omega
(dF/dt = omega (F_d - F)). F_hat, the push estimated by the feedback source, is
-n_W . (R_WB F_B) for a force estimate F_B on the body in B. Delta_max bounds the push into
the wall (anti-windup); Delta_min keeps the set point deep enough behind the wall that the
impedance alone still pushes ``min_force``, so a biased estimate cannot pull the tool off the
wall (it never forces a positive shift). A contact-loss detector stops
the loop when F_hat stays below a threshold for ``loss_time``: the shift returns to zero
(the plain impedance set point) and the loop re-arms once F_hat exceeds twice the threshold.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from hexsep.physics.kinematics import rotation_from_quaternion

WALL_NORMAL_W = (0.0, 1.0, 0.0)
"""Direction of the push in W: from the hexarotor into the wall (the wall is y >= y_w)."""


def effective_stiffness(stiffness_impedance: float, stiffness_wall: float) -> float:
    """K_eff [N/m] of the impedance spring in series with the wall: K_y K_w / (K_y + K_w)."""
    return stiffness_impedance * stiffness_wall / (stiffness_impedance + stiffness_wall)


def push_from_force(F_B, R_WB) -> float:
    """Push [N] of E on the wall for a force F_B [N] on the body in B: -n_W . (R_WB F_B)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_WB.tolist()
    fx, fy, fz = F_B
    nx, ny, nz = WALL_NORMAL_W
    return -(nx * (r00 * fx + r01 * fy + r02 * fz) + ny * (r10 * fx + r11 * fy + r12 * fz)
             + nz * (r20 * fx + r21 * fy + r22 * fz))


def admittance_step(
    offset: float, F_d: float, F_hat: float, *, gain: float, period: float, min_offset: float,
    max_offset: float,
) -> float:
    """Delta_{k+1} [m] = clip(Delta_k + T gain (F_d - F_hat), min, max); gain in m/(N s)."""
    value = offset + period * gain * (F_d - F_hat)
    return min(max(value, min_offset), max_offset)


def minimum_offset(min_force: float, stiffness: float, push_depth: float) -> float:
    """Delta_min [m] = min(0, min_force / K_eff - push_depth): the impedance keeps min_force."""
    return min(0.0, min_force / stiffness - push_depth)


def contact_loss_step(
    lost: bool, below: float, F_hat: float, *, threshold: float, loss_time: float,
    period: float,
) -> tuple[bool, float, bool]:
    """(lost, time below threshold [s], newly lost) after one sample of the push estimate.

    Lost once F_hat < threshold for loss_time; re-armed when F_hat >= 2 threshold.
    """
    if lost:
        return F_hat < 2.0 * threshold, 0.0, False
    below = below + period if F_hat < threshold else 0.0
    if below >= loss_time - 1e-12:
        return True, 0.0, True
    return False, below, False


class ForceController(LeafSystem):
    """Shifts the impedance set point along the wall normal to hold a commanded push.

    Active from ``t_on`` (start of sinus 1) when ``enabled``; before, the shift stays zero
    and only the estimate is reported. State: the set-point shift (3, in W, along n_W) and
    [lost, time below threshold, losses, F_hat, held], updated every ``period``. Disabled
    (feedback "none", ``enabled`` False) the block has no update: the shift is zero and
    ``force_loop`` is [0, 0, 0, F_hat, 0] with F_hat the feedback's push at the instant the
    output is read.

    .. pydrake_system::
        name: ForceController
        input_ports:
        - F_feedback
        - plant_state
        - F_push_d
        - feedback_valid
        output_ports:
        - p_WD_offset
        - force_loop
    """

    def __init__(
        self, *, enabled: bool, gain: float, period: float, t_on: float, max_force: float,
        min_offset: float, max_offset: float, loss_detection: bool, loss_threshold: float,
        loss_time: float,
    ):
        super().__init__()
        self._enabled = enabled
        self._gain = float(gain)
        self._period = float(period)
        self._t_on = float(t_on)
        self._max_force = float(max_force)
        self._min_offset = float(min_offset)
        self._max_offset = float(max_offset)
        self._loss_detection = loss_detection
        self._threshold = float(loss_threshold)
        self._loss_time = float(loss_time)
        self._feedback = self.DeclareVectorInputPort("F_feedback", 3)
        self._state = self.DeclareVectorInputPort("plant_state", 13)
        self._F_d = self.DeclareVectorInputPort("F_push_d", 1)
        # Optional: 0 while the feedback source has no estimate (the separator before its
        # first separated sample); the loop then holds its last action (before the first
        # estimate: no shift, the plain impedance) and counts the held time. Unconnected:
        # always valid.
        self._valid = self.DeclareVectorInputPort("feedback_valid", 1)
        offset = self.DeclareDiscreteState(3)
        loop = self.DeclareDiscreteState(5)
        self.DeclareStateOutputPort("p_WD_offset", offset)
        if enabled:
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
            self.DeclareStateOutputPort("force_loop", loop)
        else:
            # Off (feedback "none"): no update, nothing per step. The shift stays zero and
            # force_loop reports the feedback's push when it is read (by the 20 Hz log).
            self.DeclareVectorOutputPort(
                "force_loop", 5, self._report,
                prerequisites_of_calc={self._feedback.ticket(), self._state.ticket()})

    def _report(self, context, output):
        F_hat = push_from_force(self._feedback.Eval(context).tolist(),
                                rotation_from_quaternion(self._state.Eval(context)[0:4]))
        output.set_value([0.0, 0.0, 0.0, F_hat, 0.0])

    def _update(self, context, discrete_state):
        x = self._state.Eval(context)
        F_hat = push_from_force(self._feedback.Eval(context).tolist(),
                                rotation_from_quaternion(x[0:4]))
        lost, below, losses, _, held = context.get_discrete_state(1).value().tolist()
        offset = context.get_discrete_state(0).value()[1]
        valid = (not self._valid.HasValue(context)) or self._valid.Eval(context)[0] > 0.5
        active = self._enabled and context.get_time() >= self._t_on - 1e-9
        if active and not valid:
            held += self._period  # no estimate: hold the last action, do not read F_hat
        elif active:
            if self._loss_detection:
                lost, below, new = contact_loss_step(
                    bool(lost), below, F_hat, threshold=self._threshold,
                    loss_time=self._loss_time, period=self._period)
                losses += new
            if lost:
                offset = 0.0
            else:
                F_d = min(max(self._F_d.Eval(context)[0], 0.0), self._max_force)
                offset = admittance_step(offset, F_d, F_hat, gain=self._gain,
                                         period=self._period, min_offset=self._min_offset,
                                         max_offset=self._max_offset)
        nx, ny, nz = WALL_NORMAL_W
        discrete_state.set_value(0, np.array([nx * offset, ny * offset, nz * offset]))
        discrete_state.set_value(1, np.array([float(lost), below, losses, F_hat, held]))

    @staticmethod
    def unpack(force_loop: np.ndarray) -> dict:
        """The force_loop vector's parts: lost [-], below [s], losses [-], F_hat [N], held [s]
        (time the loop held for lack of an estimate)."""
        return dict(zip(("lost", "below", "losses", "F_hat", "held"),
                        np.asarray(force_loop).T, strict=True))

