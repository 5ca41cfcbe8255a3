"""``lever_arm``: the interaction force from the torque it must make at the tip.

The contact acts at the tip E (p_BE, the estimator section's believed tool tip, by default
(0, 0.5, 0) m), the air at its point of action A (the believed centre of pressure p_BCp,
refined on the hover window). On deviations from the hover means
(:mod:`hexsep.separation.physics`):

    dF = F_c + dF_a,    dtau = p_BE x F_c + p_BA x dF_a + n,    n ~ N(0, R_tau)
    => y = dtau - p_BA x dF = [p_BE - p_BA]x F_c + n.

The torque gives F_c across r = p_BE - p_BA; the **unobservable direction** (F_c along r,
nearly the wall normal) is closed by the prior dF_a ~ N(0, Sigma_F): the air deviates from
its hover mean as much as it did in hover. The MAP estimate of each sample is linear,
F_c_hat = L (dtau, dF) (:func:`physics.lever_arm_gain`), with L fixed at the first
interaction sample; along r it is the hover baseline, across r it weighs the torque
(R_tau, the hover torque residual) against the force (Sigma_F, the hover force spread).
F_inte_hat = F_c_hat, F_aero_hat = F_obse - F_inte_hat.

Assumes: a point contact at E and an aerodynamic force at one point A (rotor H-forces act at
the hubs: A is their and the body drag's effective point, which the hover fit finds); the
hover means hold through the interaction along r; torque residuals of the observer that do
not change between hover and interaction. Source: s-CAFE (Tomić et al., IJRR; notes §1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexsep.separation.calibration_fit import CalibrationFitEstimator
from hexsep.separation.physics import (
    POINT_PRIOR_STD,
    HoverFigures,
    hover_figures,
    lever_arm_gain,
)
from hexsep.separation.stream import SampleRecord, register_estimator


@dataclass(frozen=True, eq=False)
class LeverArmFit:
    """The hover figures and the gain L (3, 6) of F_c_hat = L (dtau, dF)."""

    hover: HoverFigures
    L: NDArray[np.float64]
    p_BE: NDArray[np.float64]

    def to_dict(self) -> dict:
        return {**self.hover.to_dict(), "p_BE": self.p_BE.tolist(), "L": self.L.tolist()}


def check_point(name: str, value) -> NDArray[np.float64]:
    """A point in B [m] as a (3,) array, or a ValueError naming ``name`` and the value."""
    p = np.asarray(value, dtype=float) if value is not None else None
    if p is None or p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be 3 finite coordinates in B [m], got {value!r}")
    return p


@register_estimator("lever_arm")
class LeverArmEstimator(CalibrationFitEstimator):
    """MAP split of each sample's (dtau, dF) with the contact at E and the air at A."""

    channels = "wrench"
    reads = ("F", "tau")

    def __init__(self, *, seed: int = 0, model=None,
                 point_prior_std: float = POINT_PRIOR_STD) -> None:
        super().__init__(seed=seed, model=model)
        # The believed model's tool tip and centre of pressure (the estimator section).
        self.p_BE = check_point("estimator.p_BE (the contact point)", self.model.p_BE)
        self.p_BCp = check_point("estimator.p_BCp (the centre of pressure)", self.model.p_BCp)
        if not (np.isfinite(point_prior_std) and point_prior_std > 0):
            raise ValueError(f"point_prior_std must be a positive number [m], "
                             f"got {point_prior_std!r}")
        self.point_prior_std = float(point_prior_std)

    def fit(self, prio, cali) -> LeverArmFit:
        hover = hover_figures(prio, self.p_BCp, self.point_prior_std)
        return LeverArmFit(hover, lever_arm_gain(self.p_BE, hover.p_BA, hover.Sigma_F,
                                                 hover.R_tau), self.p_BE)

    def estimate(self, fit: LeverArmFit, record: SampleRecord):
        F = np.asarray(record.F, dtype=float)
        d = np.concatenate([np.asarray(record.tau, float) - fit.hover.tau0, F - fit.hover.F0])
        F_inte_hat = fit.L @ d
        return F_inte_hat, F - F_inte_hat
