"""``kalman``: a linear Kalman filter over the 6-D observed wrench.

State x = (dF_a, F_c) (6) [N] in B: the air's deviation from its hover mean and the
interaction force. Measurement z = (dtau, dF), the wrench's deviations from the hover means
(:mod:`hexsep.separation.physics`), with the lever-arm relation in H:

    z = H x + v,  H = [[ [p_BA]x, [p_BE]x ], [ I, I ]],  v ~ N(0, R),  R = diag(R_tau, r_F I)
    dF_a,k+1 = phi dF_a,k + w_a,  Q_a = (1 - phi^2) Sigma_F     (Gauss-Markov air)
    in contact: F_c,k+1 = F_c,k + w_c, Q_c = q_c I               (free)
    free:       F_c = 0 (mean and covariance reset)

**Covariances, derived from the hover window's noise figures, never tuned per scenario**:
Sigma_F = s^2 I from the hover force spread (the air's fluctuation and the observer's force noise),
R_tau the hover torque residual after the aerodynamic lever arm, phi the lag-1
autocorrelation of the hover force deviations (clipped to [0, PHI_MAX]: the air's memory),
r_F = FORCE_FLOOR^2 (the force noise is already in Sigma_F), q_c = CONTACT_ON^2 per sample
(a contact may change by the detection threshold in one sample: "free"). The unobservable
direction (F_c along p_BE - p_BA) takes the air's prediction there: with q_c >> Q_a the
change along it goes to F_c, the air decays to its hover mean at the rate phi.

Contact detector (:func:`physics.contact_step`): free -> contact when the force innovation
with F_c = 0 exceeds on = max(1 N, 4 sigma_max); contact -> free after RELEASE_SAMPLES
samples with |F_c_hat| < on / 2. It starts in contact (the separator's trigger has fired).
The normalised innovation squared nu^T S^-1 nu is summed in the state (diagnostics: mean NIS,
chi-square with 6 degrees of freedom on a matched model).

Assumes: what ``lever_arm`` assumes, plus a first-order Gauss-Markov air (its correlation
time from the hover) and Gaussian noise. Source: the augmented-state filter of Touch the
Wind (Tagliabue et al., ICRA 2020) without airflow sensors, s-CAFE's lever arm (notes §1, §3).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from hexsep.separation.calibration_fit import CalibrationFitEstimator
from hexsep.separation.lever_arm import check_point
from hexsep.separation.physics import (
    CONTACT_ON,
    FORCE_FLOOR,
    DetectorState,
    HoverFigures,
    contact_step,
    hover_figures,
    skew,
)
from hexsep.separation.stream import SampleRecord, register_estimator

PHI_MAX = 0.999
"""Largest air memory phi per sample (a correlation time of 50 s at T_s = 50 ms)."""

CONTACT_PRIOR_STD = 10.0
"""[N] standard deviation of F_c when a contact starts (nothing known of its size)."""


def kalman_step(x: NDArray[np.float64], P: NDArray[np.float64], z: NDArray[np.float64],
                A: NDArray[np.float64], Q: NDArray[np.float64], H: NDArray[np.float64],
                R: NDArray[np.float64]):
    """(x, P, nis, innovation) after predicting with (A, Q) and updating with z = H x + v."""
    x = A @ x
    P = A @ P @ A.T + Q
    nu = z - H @ x
    S = H @ P @ H.T + R
    K = np.linalg.solve(S, H @ P).T  # P H^T S^-1 (S, P symmetric)
    nis = float(nu @ np.linalg.solve(S, nu))
    I_KH = np.eye(len(x)) - K @ H
    P = I_KH @ P @ I_KH.T + K @ R @ K.T  # Joseph form: stays symmetric positive definite
    return x + K @ nu, P, nis, nu


@dataclass(frozen=True, eq=False)
class KalmanFit:
    """The model (fixed at the first interaction sample) and the filter's moving state."""

    hover: HoverFigures
    H: NDArray[np.float64]
    R: NDArray[np.float64]
    phi: float
    x: NDArray[np.float64]
    P: NDArray[np.float64]
    detector: DetectorState
    on: float
    nis_sum: float = 0.0
    samples: int = 0
    contact_samples: int = 0

    def to_dict(self) -> dict:
        return {**self.hover.to_dict(), "phi": self.phi, "on": self.on,
                "mean_nis": self.nis_sum / self.samples if self.samples else None,
                "samples": self.samples, "contact_samples": self.contact_samples,
                "x_final": self.x.tolist()}


def air_memory(dF: NDArray[np.float64]) -> float:
    """phi: lag-1 autocorrelation of the rows of dF (trace form), clipped to [0, PHI_MAX]."""
    num = float(np.sum(dF[1:] * dF[:-1]))
    den = float(np.sum(dF * dF))
    return float(np.clip(num / den, 0.0, PHI_MAX)) if den > 0 else 0.0


@register_estimator("kalman")
class KalmanEstimator(CalibrationFitEstimator):
    """Linear KF on (dtau, dF) with the air and the contact force in the state."""

    channels = "wrench"
    reads = ("F", "tau")

    def __init__(self, *, seed: int = 0, model=None) -> None:
        super().__init__(seed=seed, model=model)
        # The believed model's tool tip and centre of pressure (the estimator section).
        self.p_BE = check_point("estimator.p_BE (the contact point)", self.model.p_BE)
        self.p_BCp = check_point("estimator.p_BCp (the centre of pressure)", self.model.p_BCp)

    def fit(self, prio, cali) -> KalmanFit:
        hover = hover_figures(prio, self.p_BCp)
        dF = prio[:, 3:] - hover.F0
        H = np.block([[skew(hover.p_BA), skew(self.p_BE)], [np.eye(3), np.eye(3)]])
        R = np.zeros((6, 6))
        R[:3, :3] = hover.R_tau
        R[3:, 3:] = FORCE_FLOOR**2 * np.eye(3)
        P = np.zeros((6, 6))
        P[:3, :3] = hover.Sigma_F
        P[3:, 3:] = CONTACT_PRIOR_STD**2 * np.eye(3)
        on = max(CONTACT_ON, 4.0 * float(np.sqrt(np.linalg.eigvalsh(hover.Sigma_F)[-1])))
        return KalmanFit(hover, H, R, air_memory(dF), np.zeros(6), P, DetectorState(True), on)

    def estimate(self, fit: KalmanFit, record: SampleRecord):
        return self.advance_fit(fit, record)[1:]

    def step_model(self, fit: KalmanFit, contact: bool):
        """(A, Q) of one step, for the air alone or the air and a free contact force."""
        A = np.zeros((6, 6))
        A[:3, :3] = fit.phi * np.eye(3)
        Q = np.zeros((6, 6))
        Q[:3, :3] = (1.0 - fit.phi**2) * fit.hover.Sigma_F
        if contact:
            A[3:, 3:] = np.eye(3)
            Q[3:, 3:] = CONTACT_ON**2 * np.eye(3)
        else:
            Q[3:, 3:] = FORCE_FLOOR**2 * np.eye(3)
        return A, Q

    def advance_fit(self, fit: KalmanFit, record: SampleRecord):
        F = np.asarray(record.F, dtype=float)
        z = np.concatenate([np.asarray(record.tau, float) - fit.hover.tau0, F - fit.hover.F0])
        x, P, detector = fit.x, fit.P, fit.detector
        if not detector.contact:  # onset: the force the predicted air does not explain
            jump = float(np.linalg.norm(z[3:] - fit.phi * x[:3]))
            detector = contact_step(detector, jump, fit.on, 0.5 * fit.on)
            if detector.contact:
                P = P.copy()
                P[3:, :] = 0.0
                P[:, 3:] = 0.0
                P[3:, 3:] = CONTACT_PRIOR_STD**2 * np.eye(3)
        A, Q = self.step_model(fit, detector.contact)
        x, P, nis, _ = kalman_step(x, P, z, A, Q, fit.H, fit.R)
        if detector.contact:
            detector = contact_step(detector, float(np.linalg.norm(x[3:])), fit.on,
                                    0.5 * fit.on)
        F_inte_hat = x[3:].copy() if detector.contact else np.zeros(3)
        fit = replace(fit, x=x, P=P, detector=detector, nis_sum=fit.nis_sum + nis,
                      samples=fit.samples + 1,
                      contact_samples=fit.contact_samples + int(detector.contact))
        return fit, F_inte_hat, F - F_inte_hat
