"""``wrench6``: ICA on the 6-D observed wrench (tau, F) (§6.4, recs. 2 and 6).

The thesis separates the 3-D force only, so three sources at most fit; with Coulomb
friction, the normal force, the wind and the model error there are more. The torque channels
add information: the contact acts at the tip, p_BE = (0, 0.5, 0) m, so its torque
p_BE x F_contact is a fixed linear image of its force, while the wind acts at the centre of
mass and adds (almost) no torque. ICA on the 6-D wrench has six components to spread the
sources over. The "other" ICs are those present in hover (hover power ratio rho >= 0.5), and
F_inte_hat re-mixes the kept ICs through the force rows of A, with the hover-baseline
offset (:mod:`hexsep.separation.ica_features`).

Assumes: an instantaneous, stationary linear mixture in (tau, F) over calibration and
interaction; non-Gaussian, independent sources; an "other" disturbance present in hover
with the power it has in calibration; the interaction absent in hover.
"""

from __future__ import annotations

import numpy as np

from hexsep.separation.calibration_fit import CalibrationFitEstimator
from hexsep.separation.ica_features import FeatureICAFit, fit_feature_ica, remix_forces
from hexsep.separation.stream import SampleRecord, register_estimator

FORCE_ROWS = (3, 4, 5)  # F_x, F_y, F_z in the wrench (tau, F)


@register_estimator("wrench6")
class Wrench6Estimator(CalibrationFitEstimator):
    """FastICA on the (tau, F) windows; "other" ICs by hover power; force rows re-mixed."""

    channels = "wrench"
    reads = ("F", "tau")

    def fit(self, prio, cali) -> FeatureICAFit:
        return fit_feature_ica(prio, cali, prio[:, 3:], rows=FORCE_ROWS, seed=self.seed)

    def estimate(self, fit: FeatureICAFit, record: SampleRecord):
        F = np.asarray(record.F, dtype=float)
        F_inte_hat = remix_forces(fit, record.wrench)
        return F_inte_hat, F - F_inte_hat
