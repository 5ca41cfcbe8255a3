"""The oracle references: the true forces through the wrench observer's own dynamics.

With an exact model, the momentum observer (eq. 2.4-2.5, forward Euler at the control rate)
responds to a true disturbance wrench W_k as the first-order discrete filter

    W_hat_{k+1} = W_hat_k + dt K_0 (W_k - W_hat_k),

which is :func:`hexsep.systems.wrench_observer.observer_step` with the state delta replaced
by W_hat, the momentum P by the true wrench and the model rate f by 0. Filtering the true
interaction force this way gives F_inte_filt, the true total disturbance F_dist_filt. They are
references, not bounds: the observer's own error F_obse - F_dist_filt (motion, model, rates)
is correlated with the contact, and a method can cancel part of it (lever_arm beat
F_inte_filt in 40 of 70 runs). The error budget (:func:`hexsep.metrics.error_budget`) splits
F_inte_hat - F_inte into the lag F_inte_filt - F_inte, the observer's own error
F_obse - F_dist_filt and the remainder, defined as what those two leave; the budget rests on
these two references, not on its sum.

Timing: Drake applies the plant's step (an unrestricted update) before the discrete updates
of the same instant, so the update at k T reads the plant after its step at k T and the
other blocks (rotors, wind field, air model) before their own update, as the wrench
observer does.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Multiplexer

from hexsep.physics.sensing import lowpass_decay
from hexsep.systems.wrench_observer import observer_step


def observer_response_step(y: np.ndarray, u: np.ndarray, K_0: np.ndarray, dt: float
                           ) -> np.ndarray:
    """y one control step later: y + dt K_0 (u - y), the observer's response to a true u.

    ``y`` and ``u`` in the same frame and unit (here N in B); ``K_0`` [1/s] per component;
    ``dt`` the observer's step [s]. Computed by the observer's own step with f = 0.
    """
    return observer_step(y, u, np.zeros_like(u), K_0, dt)


def observer_force_stages(*, kind: str, momentum_gain, acceleration_gain: float,
                          imu_cutoff_hz: float | None, period: float) -> list[tuple]:
    """The first-order stages [1/s] (3 force gains each) of an observer's nominal force
    dynamics, as :class:`OracleFilter` runs them at ``period`` [s]: the momentum observer's
    K_0 (its force part, ``momentum_gain[3:]``); for the IMU-based kinds, the accelerometer's
    low-pass of ``imu_cutoff_hz`` (None: an ideal IMU, no filter) as the exact discrete
    first-order stage (1 - exp(-2 pi f_c dt)) / dt, then their own ``acceleration_gain``.
    """
    if kind == "momentum":
        return [tuple(float(k) for k in list(momentum_gain)[3:])]
    stages = []
    if imu_cutoff_hz is not None:
        k = (1.0 - lowpass_decay(imu_cutoff_hz, period)) / period
        stages.append((k, k, k))
    return stages + [(float(acceleration_gain),) * 3]


class OracleFilter(LeafSystem):
    """The oracle's update: one input, the 25-vector [plant state (13), contact wrench
    [tau; F] in W (6), F_aero_W (3), F_tether_W (3)], read once a control period.

    ``gain`` is one stage's 3 force gains [1/s] or, as ``stages``, a list of them: a cascade
    of first-order stages, each :func:`observer_response_step` on the one before it (the
    IMU-based observers' nominal force dynamics are the IMU's low-pass, then their own
    filter: :func:`observer_force_stages`). State (6 per stage): [F_inte_filt, F_dist_filt]
    in B [N] of each stage; the outputs are the last stage's. The arithmetic is on Python
    floats (six components: numpy's per-call overhead would dominate).

    .. pydrake_system::
        name: OracleFilter
        input_ports:
        - true_forces
        output_ports:
        - F_inte_filt
        - F_dist_filt
    """

    SIZE = 13 + 6 + 3 + 3

    def __init__(self, *, gain=None, period: float, stages=None):
        super().__init__()
        stages = [gain] if stages is None else list(stages)
        self._K = [tuple(float(k) for k in list(g) * 2) for g in stages]
        self._dt = float(period)
        self._input = self.DeclareVectorInputPort("true_forces", self.SIZE)
        last = 6 * (len(stages) - 1)
        self.DeclareDiscreteState(6 * len(stages))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "F_inte_filt", 3,
            lambda c, o: o.set_value(c.get_discrete_state_vector().value()[last:last + 3]),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "F_dist_filt", 3,
            lambda c, o: o.set_value(c.get_discrete_state_vector().value()[last + 3:last + 6]),
            prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        f = self._input.Eval(context).tolist()
        qw, qx, qy, qz = f[0:4]
        fx, fy, fz = f[16:19]
        ax, ay, az = f[19], f[20], f[21]
        ax, ay, az = ax + f[22], ay + f[23], az + f[24]  # F_aero_W + F_tether_W
        n = 2.0 / (qw * qw + qx * qx + qy * qy + qz * qz)
        r00 = 1 - n * (qy * qy + qz * qz)
        r01, r02 = n * (qx * qy - qw * qz), n * (qx * qz + qw * qy)
        r10, r11 = n * (qx * qy + qw * qz), 1 - n * (qx * qx + qz * qz)
        r12, r20 = n * (qy * qz - qw * qx), n * (qx * qz - qw * qy)
        r21, r22 = n * (qy * qz + qw * qx), 1 - n * (qx * qx + qy * qy)
        # R_BW = R_WB^T: F_B = R_WB^T F_W.
        ix, iy, iz = (r00 * fx + r10 * fy + r20 * fz, r01 * fx + r11 * fy + r21 * fz,
                      r02 * fx + r12 * fy + r22 * fz)
        u = (ix, iy, iz,
             ix + (r00 * ax + r10 * ay + r20 * az), iy + (r01 * ax + r11 * ay + r21 * az),
             iz + (r02 * ax + r12 * ay + r22 * az))
        dt = self._dt
        state = context.get_discrete_state(0).value().tolist()
        new = []
        for s, K in enumerate(self._K):  # each stage filters the one before it
            y = state[6 * s:6 * s + 6]
            u = [yi + dt * (k * (ui - yi)) for yi, ui, k in zip(y, u, K, strict=True)]
            new += u
        discrete_state.set_value(0, new)


class ObserverOracle(Diagram):
    """The true interaction force and the true disturbance force, filtered by the observer.

    State (6, in :class:`OracleFilter`): [F_inte_filt, F_dist_filt] in B [N], zero at t = 0
    (the observer starts at rest with W_hat = 0), updated every ``period`` with
    :func:`observer_response_step` and the force gains ``gain`` [1/s] (3). F_inte is the
    plant's generalized contact force on the vehicle (C++, no ``ContactResults``); F_dist
    the sum of the true external forces: the interaction, the wind and the tether, in B. A
    ``Multiplexer`` gathers the inputs so that the Python update reads one port.

    .. pydrake_system::
        name: ObserverOracle
        input_ports:
        - plant_state
        - contact_wrench_W
        - F_aero_W
        - F_tether_W
        output_ports:
        - F_inte_filt
        - F_dist_filt
    """

    def __init__(self, *, gain=None, period: float, stages=None):
        super().__init__()
        builder = DiagramBuilder()
        mux = builder.AddNamedSystem("gather", Multiplexer([13, 6, 3, 3]))
        update = builder.AddNamedSystem(
            "oracle_filter", OracleFilter(gain=gain, period=period, stages=stages))
        builder.Connect(mux.get_output_port(), update.get_input_port())
        for i, name in enumerate(("plant_state", "contact_wrench_W", "F_aero_W", "F_tether_W")):
            builder.ExportInput(mux.get_input_port(i), name)
        for name in ("F_inte_filt", "F_dist_filt"):
            builder.ExportOutput(update.GetOutputPort(name), name)
        builder.BuildInto(self)
