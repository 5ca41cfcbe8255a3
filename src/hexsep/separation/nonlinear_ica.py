"""``nonlinear_ica``: ICA on quadratic force features, for modelling error (§6.4, rec. 3).

The thesis suggests nonlinear ICA for disturbances that do not mix linearly, such as the
modelling error. The formulation tried here is the simplest nonlinear one: a linear ICA in
a feature space (as kernel ICA does, with an explicit degree-2 polynomial map),

    phi(F) = (F_x, F_y, F_z, F_x^2, F_y^2, F_z^2, F_x F_y, F_y F_z, F_x F_z),

so a source that enters the observed force through a quadratic (e.g. a force-dependent
error of the allocation model) can take an IC of its own. FastICA on phi over calibration
(9 ICs), "other" ICs by hover power ratio, F_inte_hat from the force rows of the mixing
matrix with the kept ICs and the hover-baseline offset (:mod:`hexsep.separation.ica_features`).

Assumes: the observed force is a degree-2 polynomial of independent sources; otherwise as
``wrench6``. Whether it helps is measured in docs/compare/REPORT.md and docs/methods.md.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hexsep.separation.calibration_fit import CalibrationFitEstimator
from hexsep.separation.ica_features import FeatureICAFit, fit_feature_ica, remix_forces
from hexsep.separation.stream import SampleRecord, register_estimator


def quadratic_features(F: NDArray[np.float64]) -> NDArray[np.float64]:
    """phi(F) of (..., 3) forces [N]: (..., 9), the forces then their degree-2 monomials."""
    F = np.asarray(F, dtype=float)
    x, y, z = F[..., 0], F[..., 1], F[..., 2]
    return np.stack([x, y, z, x * x, y * y, z * z, x * y, y * z, x * z], axis=-1)


MAX_ITER = 1000
"""FastICA's iteration cap for the 9 features: at sklearn's 200 a 9-component fit of 1000
samples often stops unconverged, and an unconverged answer is one of the floating point (it
moved with OpenBLAS's kernel in the tests); 1000 lets it reach its tolerance."""


@register_estimator("nonlinear_ica")
class NonlinearICAEstimator(CalibrationFitEstimator):
    """FastICA on phi(F_obse); "other" ICs by hover power; force rows re-mixed."""

    def fit(self, prio, cali) -> FeatureICAFit:
        return fit_feature_ica(quadratic_features(prio), quadratic_features(cali), prio,
                               rows=(0, 1, 2), seed=self.seed, max_iter=MAX_ITER)

    def estimate(self, fit: FeatureICAFit, record: SampleRecord):
        F_inte_hat = remix_forces(fit, quadratic_features(record.F))
        return F_inte_hat, np.asarray(record.F, dtype=float) - F_inte_hat
