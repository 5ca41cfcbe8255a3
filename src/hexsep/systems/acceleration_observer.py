"""Acceleration-based and hybrid wrench observers (SPEC §3.10; Tomic, Ott and Haddadin,
"External Wrench Estimation, Collision Detection, and Reflex Reaction for Flying Robots",
IEEE T-RO 2017).

Newton's law at the centre of mass B, in B: m a_B = m R_BW g + F_p + F_ext, and the
accelerometer at S reads the specific force f_S = R_SB (a_S - R_BW g), a_S = a_B + alpha x p_BS
+ w x (w x p_BS). So

    F_ext = m (R_BS f_S - w x (w x p_BS)) - F_p,     F_p = M_F (|w| w),

with the angular acceleration's term alpha x p_BS left out (zero for an IMU at B, the
default). It has no lag of its own: its noise is the accelerometer's, its bias the
thrust model's. The estimate is passed through a first-order filter of bandwidth K_a:

    F_hat_{k+1} = F_hat_k + dt K_a (F_ext,k - F_hat_k),

the momentum observer's own discrete form (:func:`hexsep.systems.wrench_observer.
observer_step`), so the oracle's reference for it is the same recursion with K_a.

The torque: "hybrid" takes it from the momentum observer (eq. 2.4-2.5 on the rotational
part, gain K_0[:3]): no angular-acceleration sensor is needed. "acceleration" takes it from
the gyroscope's rate of change, tau_ext = I (w_k - w_k-1) / dt + w x (I w) - tau_p, filtered
by K_a as the force is.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

ACCELERATION_KINDS = ("acceleration", "hybrid")


def acceleration_force(f_S: np.ndarray, w_B: np.ndarray, w: np.ndarray, *, R_BS: np.ndarray,
                       p_BS: np.ndarray, M: np.ndarray, mass: float) -> np.ndarray:
    """F_ext [N] in B from the accelerometer's specific force ``f_S`` [m/s^2] (in S), the
    body rate ``w_B`` [rad/s] and the rotor speeds ``w`` [rad/s]: m (R_BS f_S - w x (w x
    p_BS)) - M_F (|w| w)."""
    centripetal = np.cross(w_B, np.cross(w_B, p_BS))
    return mass * (R_BS @ f_S - centripetal) - M[3:] @ (np.abs(w) * w)


def rate_torque(w_B: np.ndarray, w_B_previous: np.ndarray, w: np.ndarray, *,
                inertia: np.ndarray, M: np.ndarray, dt: float) -> np.ndarray:
    """tau_ext [N m] in B from two body rates ``dt`` [s] apart and the rotor speeds:
    I (w_B - w_B_previous) / dt + w_B x (I w_B) - M_tau (|w| w)."""
    return (inertia @ (w_B - w_B_previous) / dt + np.cross(w_B, inertia @ w_B)
            - M[:3] @ (np.abs(w) * w))


def momentum_torque_step(delta: np.ndarray, w_B: np.ndarray, w: np.ndarray, *,
                         inertia: np.ndarray, M: np.ndarray, K_0: np.ndarray, dt: float
                         ) -> np.ndarray:
    """The rotational part of the momentum observer one step later (eq. 2.4-2.5):
    delta + dt (f + K_0 (P - delta)), P = I w_B, f = -w_B x (I w_B) + M_tau (|w| w)."""
    P = inertia @ w_B
    f = -np.cross(w_B, P) + M[:3] @ (np.abs(w) * w)
    return delta + dt * (f + K_0 * (P - delta))


def first_order_step(y: np.ndarray, u: np.ndarray, K: float, dt: float) -> np.ndarray:
    """y one step later: y + dt K (u - y), the first-order filter of bandwidth K [1/s]."""
    return y + dt * (K * (u - y))


class AccelerationObserver(LeafSystem):
    """Estimates the disturbance wrench W_hat = (tau, F) in B from the IMU, the state and
    the rotor speeds, every ``period``.

    State (9): [F_hat (3), torque channel (3), w_B of the last update (3)]:
    for "hybrid" the torque channel is the momentum observer's delta (tau_hat = K_0 (I w -
    delta)); for "acceleration" it is tau_hat itself. Outputs: W_hat and its force part.

    .. pydrake_system::
        name: AccelerationObserver
        input_ports:
        - plant_state
        - rotor_speeds
        - accel
        - gyro
        output_ports:
        - wrench_hat
        - force_hat

    ``plant_state`` is the sensed state (13, the plant's layout), ``accel`` and ``gyro`` the
    IMU's readings in S (:mod:`hexsep.systems.imu`); the body rate is the state's.

    Timing: Drake applies the plant's step before the discrete updates of the same instant,
    so the update at k T reads the momentum P_k+1 the step has just made. The hybrid's
    momentum recursion therefore uses the momentum read at the update before (P_k, kept in
    the state) and its output the one just read: delta_k+1 = delta_k + T (f + K_0 (P_k -
    delta_k)), tau_hat = K_0 (P_k+1 - delta_k+1), whose error obeys e_k+1 = (1 - T K_0) e_k
    and follows the true torque as the first-order recursion does. (The thesis's observer,
    :class:`WrenchObserver`, reads P_k+1 in its recursion: while a wrench keeps the momentum
    changing, its estimate falls short by T K_0 times the momentum's rate, 3.75 % of an
    unopposed wrench at the defaults; in a steady hover, where the momentum holds, it
    settles at the truth. tests/test_observers.py measures both.)
    """

    def __init__(self, *, kind: str, M_model: np.ndarray, mass: float, inertia: np.ndarray,
                 acceleration_gain: float, momentum_gain, period: float,
                 R_BS: np.ndarray | None = None, p_BS: np.ndarray | None = None,
                 w_B_initial: np.ndarray | None = None):
        super().__init__()
        if kind not in ACCELERATION_KINDS:
            raise ValueError(f"kind {kind!r}: allowed: {', '.join(ACCELERATION_KINDS)}")
        self._kind = kind
        self._M = np.asarray(M_model, dtype=float)
        self._mass = float(mass)
        self._inertia = np.asarray(inertia, dtype=float)
        self._K_a = float(acceleration_gain)
        self._K_0 = np.asarray(momentum_gain, dtype=float)[:3]
        self._dt = float(period)
        self._R_BS = np.eye(3) if R_BS is None else np.asarray(R_BS, dtype=float)
        self._p_BS = np.zeros(3) if p_BS is None else np.asarray(p_BS, dtype=float)
        self._p_BS_floats = tuple(self._p_BS.tolist())
        self._inertia_floats = tuple(tuple(row) for row in self._inertia.tolist())
        self._K_0_floats = tuple(self._K_0.tolist())
        self._state = self.DeclareVectorInputPort("plant_state", 13)
        self._speeds = self.DeclareVectorInputPort("rotor_speeds", 6)
        self._accel = self.DeclareVectorInputPort("accel", 3)
        self._gyro = self.DeclareVectorInputPort("gyro", 3)
        initial = np.zeros(9)
        if w_B_initial is not None:
            initial[6:9] = w_B_initial
        self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("wrench_hat", 6, self._calc_wrench,
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "force_hat", 3, lambda c, o: o.set_value(c.get_discrete_state_vector().value()[:3]),
            prerequisites_of_calc={self.xd_ticket()})

    def _torque(self, xd: np.ndarray) -> np.ndarray:
        if self._kind == "hybrid":  # tau_hat = K_0 (I w - delta), w from the last update
            return self._K_0 * (self._inertia @ xd[6:9] - xd[3:6])
        return xd[3:6]

    def _calc_wrench(self, context, output):
        xd = context.get_discrete_state_vector().value()
        output.set_value(np.concatenate([self._torque(xd), xd[:3]]))

    def _update(self, context, discrete_state):
        # observer_step's composition (acceleration_force, momentum_torque_step / rate_torque,
        # first_order_step) on Python floats: numpy's per-call overhead on 3-vectors would
        # dominate at the control rate (tests/test_observers.py checks them equal).
        xd = context.get_discrete_state_vector().value().tolist()
        x = self._state.Eval(context).tolist()
        qw, qx, qy, qz = x[0:4]
        n = 2.0 / (qw * qw + qx * qx + qy * qy + qz * qz)
        r00, r01 = 1 - n * (qy * qy + qz * qz), n * (qx * qy - qw * qz)
        r02, r10 = n * (qx * qz + qw * qy), n * (qx * qy + qw * qz)
        r11, r12 = 1 - n * (qx * qx + qz * qz), n * (qy * qz - qw * qx)
        r20, r21 = n * (qx * qz - qw * qy), n * (qy * qz + qw * qx)
        r22 = 1 - n * (qx * qx + qy * qy)
        ox, oy, oz = x[7:10]
        w_B = (r00 * ox + r10 * oy + r20 * oz, r01 * ox + r11 * oy + r21 * oz,
               r02 * ox + r12 * oy + r22 * oz)
        speeds = self._speeds.Eval(context)
        W_p = (self._M @ (speeds * speeds)).tolist()  # |w| w = w w: sensed speeds are >= 0
        f_B = (self._R_BS @ self._accel.Eval(context)).tolist()
        c = _cross(w_B, _cross(w_B, self._p_BS_floats))
        m, dt, K_a = self._mass, self._dt, self._K_a
        F = [m * (f_B[i] - c[i]) - W_p[3 + i] for i in range(3)]
        new = [xd[i] + dt * (K_a * (F[i] - xd[i])) for i in range(3)]
        inertia = self._inertia_floats
        if self._kind == "hybrid":  # the momentum of the last update: see the class doc
            w_prev = xd[6:9]
            P = [sum(inertia[i][j] * w_prev[j] for j in range(3)) for i in range(3)]
            gyro = _cross(w_prev, P)
            K_0 = self._K_0_floats
            new += [xd[3 + i] + dt * (-gyro[i] + W_p[i] + K_0[i] * (P[i] - xd[3 + i]))
                    for i in range(3)]
        else:
            Iw = [sum(inertia[i][j] * w_B[j] for j in range(3)) for i in range(3)]
            gyro = _cross(w_B, Iw)
            dw = [w_B[j] - xd[6 + j] for j in range(3)]
            tau = [sum(inertia[i][j] * dw[j] for j in range(3)) / dt + gyro[i] - W_p[i]
                   for i in range(3)]
            new += [xd[3 + i] + dt * (K_a * (tau[i] - xd[3 + i])) for i in range(3)]
        discrete_state.set_value(0, new + list(w_B))


def _cross(a, b) -> tuple[float, float, float]:
    """a x b of two 3-sequences, on Python floats."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
