"""ICA disturbance separation core (thesis §1.4, §3.2), numpy and scikit-learn only.

Split the observed disturbance force in the body frame B [N] into an interaction part and an
"other" (wind, model error) part::

    separator = make_separator("thesis", seed=scenario_seed)
    diagnostics = separator.fit(F_prio, F_cali)      # (n1, 3), (n2, 3) at T_s = 50 ms
    F_inte_hat, F_aero_hat = separator.transform(F_obse)
"""

from hexsep.separation.centred import CentredSeparator
from hexsep.separation.core import (
    MIN_CALIBRATION_SAMPLES,
    MIN_PRIOR_SAMPLES,
    SAMPLE_PERIOD,
    SeparationDiagnostics,
    SeparationError,
    SeparationWarning,
    Separator,
    filtered_mixing,
    separate,
    similarity_coefficients,
    unmix,
    window_spectra,
)
from hexsep.separation.registry import SEPARATION_METHODS, make_separator, register_method
from hexsep.separation.thesis import ThesisSeparator

__all__ = [
    "CentredSeparator",
    "MIN_CALIBRATION_SAMPLES",
    "MIN_PRIOR_SAMPLES",
    "SAMPLE_PERIOD",
    "SEPARATION_METHODS",
    "SeparationDiagnostics",
    "SeparationError",
    "SeparationWarning",
    "Separator",
    "ThesisSeparator",
    "filtered_mixing",
    "make_separator",
    "register_method",
    "separate",
    "similarity_coefficients",
    "unmix",
    "window_spectra",
]
