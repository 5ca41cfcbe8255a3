"""Momentum-based wrench observer (§2.1, eq. 2.1-2.7, with eq. 2.5 corrected, SPEC §3.6)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from hexsep.kinematics import GRAVITY_W, rotation_from_quaternion
from hexsep.systems._cache import DeclareArrayCache


def body_twist(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(R_WB, w_B [rad/s], v_B [m/s]): the body-frame twist T = (w, v) of the free-body state.

    R_WB from the quaternion x[0:4] (normalised).
    """
    R_WB = rotation_from_quaternion(x[0:4])
    R_BW = R_WB.T
    return R_WB, R_BW @ x[7:10], R_BW @ x[10:13]


def generalized_momentum(w_B: np.ndarray, v_B: np.ndarray, mass: float, inertia: np.ndarray):
    """P = I_gen T = (I w_B, m v_B) in B [N m s, N s], I_gen = blkdiag(I, m 1_3)."""
    return np.concatenate([inertia @ w_B, mass * v_B])


def momentum_rate_model(
    R_WB: np.ndarray, w_B: np.ndarray, P: np.ndarray, W_p: np.ndarray, mass: float
) -> np.ndarray:
    """f(P, W_p) = ad_T^T P + W_g + W_p (eq. 2.2-2.3), body-frame Newton-Euler.

    ad_T^T P = (-w x (I w), -w x (m v)); W_g = (0, m R_WB^T g).
    """
    wx, wy, wz = w_B.tolist()
    ax, ay, az, bx, by, bz = P.tolist()
    rigid = np.array([
        wz * ay - wy * az, wx * az - wz * ax, wy * ax - wx * ay,  # -w x (I w)
        wz * by - wy * bz, wx * bz - wz * bx, wy * bx - wx * by,  # -w x (m v)
    ])
    rigid[3:] += mass * (GRAVITY_W @ R_WB)
    return rigid + W_p


def observer_step(
    delta: np.ndarray, P: np.ndarray, f: np.ndarray, K_0: np.ndarray, dt: float
) -> np.ndarray:
    """delta one step later: delta + dt (f + W_hat), W_hat = K_0 (P - delta) (eq. 2.4-2.5).

    The thesis prints the last term of eq. 2.5 as K_0 (P - delta_hat); it is W_hat.
    """
    return delta + dt * (f + K_0 * (P - delta))


class WrenchObserver(LeafSystem):
    """Estimates the disturbance wrench W_hat = (tau, F) in B from momentum and rotor speeds.

    State: the auxiliary variable delta (6), updated every ``period``.
    Outputs: W_hat = K_0 (P - delta) (eq. 2.4), and its force part F_hat.
    W_p = M_model (|w| w) from the measured rotor speeds.

    .. pydrake_system::
        name: WrenchObserver
        input_ports:
        - plant_state
        - rotor_speeds
        output_ports:
        - wrench_hat
        - force_hat
    """

    def __init__(
        self, *, M_model: np.ndarray, mass: float, inertia: np.ndarray, gain, period: float,
        delta_initial: np.ndarray | None = None,
    ):
        super().__init__()
        self._M = np.asarray(M_model, dtype=float)
        self._mass = mass
        self._inertia = np.asarray(inertia, dtype=float)
        self._K_0 = np.asarray(gain, dtype=float)
        self._dt = period
        self._plant_state = self.DeclareVectorInputPort("plant_state", 13)
        self._rotor_speeds = self.DeclareVectorInputPort("rotor_speeds", 6)
        initial = np.zeros(6) if delta_initial is None else np.asarray(delta_initial, float)
        self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        # The outputs are read at the logging and separation rate (20 Hz): W_hat is cached
        # there, while the update (at the controller rate) computes P itself.
        self._wrench_hat = DeclareArrayCache(
            self, "wrench_hat", 6, self._calc_wrench_hat,
            {self.xd_ticket(), self._plant_state.ticket()},
        )
        self.DeclareVectorOutputPort(
            "wrench_hat", 6, lambda c, o: o.set_value(self._wrench_hat.Eval(c)),
            prerequisites_of_calc={self._wrench_hat.ticket()},
        )
        self.DeclareVectorOutputPort(
            "force_hat", 3, lambda c, o: o.set_value(self._wrench_hat.Eval(c)[3:]),
            prerequisites_of_calc={self._wrench_hat.ticket()},
        )

    def _momentum(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        R_WB, w_B, v_B = body_twist(self._plant_state.Eval(context))
        return R_WB, w_B, generalized_momentum(w_B, v_B, self._mass, self._inertia)

    def _calc_wrench_hat(self, context) -> np.ndarray:
        _, _, P = self._momentum(context)
        return self._K_0 * (P - context.get_discrete_state_vector().value())

    def _update(self, context, discrete_state):
        R_WB, w_B, P = self._momentum(context)
        w = self._rotor_speeds.Eval(context)
        f = momentum_rate_model(R_WB, w_B, P, self._M @ (np.abs(w) * w), self._mass)
        delta = context.get_discrete_state(0).value()
        discrete_state.set_value(0, observer_step(delta, P, f, self._K_0, self._dt))
