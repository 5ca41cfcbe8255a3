"""Impedance controller on the end-effector E, with gravity compensation (§2.1, SPEC §3.5)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from hexsep.kinematics import GRAVITY_W, rotation_vector, unpack_state


def impedance_wrench(
    x: np.ndarray,
    p_WD: np.ndarray,
    v_WD: np.ndarray,
    *,
    mass: float,
    inertia: np.ndarray,
    p_BE: np.ndarray,
    K_p: np.ndarray,
    D_p: np.ndarray,
    K_R: np.ndarray,
    D_R: np.ndarray,
) -> np.ndarray:
    """Commanded wrench W_ctrl = (tau [N m], F [N]) in B for the plant state x.

    Translation, a spring-damper between E and D in W applied at E:
        F_E_W = K_p (p_WD - p_WE) + D_p (v_WD - v_WE).
    Rotation, toward level with yaw 0 (R_WD = I), plus gyroscopic compensation:
        tau = K_R log(R_BD) - D_R w_B + w_B x (I w_B).
    Gravity compensation at the CoM: F_g = -m g. In B:
        W_ctrl = (tau + p_BE x F_E_B, F_E_B + F_g_B).
    """
    R_WB, p_WB, w_W, v_W = unpack_state(x)
    R_BW = R_WB.T
    p_BE_W = R_WB @ p_BE
    p_WE = p_WB + p_BE_W
    v_WE = v_W + np.cross(w_W, p_BE_W)
    F_E_B = R_BW @ (K_p * (p_WD - p_WE) + D_p * (v_WD - v_WE))
    w_B = R_BW @ w_W
    tau = K_R * rotation_vector(R_BW) - D_R * w_B + np.cross(w_B, inertia @ w_B)
    F_g_B = R_BW @ (-mass * GRAVITY_W)
    return np.concatenate([tau + np.cross(p_BE, F_E_B), F_E_B + F_g_B])


def rotor_speeds_from_wrench(
    W: np.ndarray, M_inv: np.ndarray, w_min: float, w_max: float
) -> np.ndarray:
    """Rotor speeds [rad/s]: |w| w = M^-1 W (eq. 4.7), w = sign(.) sqrt(|.|), saturated."""
    u = M_inv @ W
    return np.clip(np.sign(u) * np.sqrt(np.abs(u)), w_min, w_max)


class ImpedanceController(LeafSystem):
    """Impedance control of E toward the set point D, rotor speed commands out.

    State: rotor speed command (6) [rad/s] and W_ctrl (6) in B, updated every ``period``.
    The optional ``feedforward_wrench`` (tau, F) in B is subtracted from W_ctrl.

    .. pydrake_system::
        name: ImpedanceController
        input_ports:
        - p_WD
        - v_WD
        - plant_state
        - feedforward_wrench (optional)
        output_ports:
        - rotor_speed_command
        - control_wrench
    """

    def __init__(
        self,
        *,
        M_model: np.ndarray,
        mass: float,
        inertia: np.ndarray,
        p_BE: np.ndarray,
        stiffness_translation,
        damping_translation,
        stiffness_rotation,
        damping_rotation,
        w_min: float,
        w_max: float,
        period: float,
        w_initial: np.ndarray,
    ):
        super().__init__()
        self._M_inv = np.linalg.inv(M_model)
        self._gains = dict(
            mass=mass,
            inertia=np.asarray(inertia, dtype=float),
            p_BE=np.asarray(p_BE, float),
            K_p=np.asarray(stiffness_translation, float),
            D_p=np.asarray(damping_translation, float),
            K_R=np.asarray(stiffness_rotation, float),
            D_R=np.asarray(damping_rotation, float),
        )
        self._w_min = w_min
        self._w_max = w_max
        self._p_WD = self.DeclareVectorInputPort("p_WD", 3)
        self._v_WD = self.DeclareVectorInputPort("v_WD", 3)
        self._state = self.DeclareVectorInputPort("plant_state", 13)
        self._feedforward = self.DeclareVectorInputPort("feedforward_wrench", 6)
        W_initial = M_model @ (np.abs(w_initial) * w_initial)
        command = self.DeclareDiscreteState(np.asarray(w_initial, dtype=float))
        wrench = self.DeclareDiscreteState(W_initial)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("rotor_speed_command", command)
        self.DeclareStateOutputPort("control_wrench", wrench)

    def _update(self, context, discrete_state):
        W = impedance_wrench(
            self._state.Eval(context),
            self._p_WD.Eval(context),
            self._v_WD.Eval(context),
            **self._gains,
        )
        if self._feedforward.HasValue(context):
            W = W - self._feedforward.Eval(context)
        w_cmd = rotor_speeds_from_wrench(W, self._M_inv, self._w_min, self._w_max)
        discrete_state.get_mutable_vector(0).set_value(w_cmd)
        discrete_state.get_mutable_vector(1).set_value(W)
