"""Offline re-separation of a logged run: any registered method on the same samples.

The time-series logger samples F_obse at the instants the in-loop DisturbanceSeparator
does, and its phase column is the block's phase *before* that instant's update. So the
hover window (F_prio) and the calibration window (F_cali) the block fitted on can be cut
back out of a ``timeseries.csv``, and another method fitted on exactly the same data: this
is how the sweep measures improved methods against the thesis's on the same runs.
"""

from __future__ import annotations

import warnings

import numpy as np

from hexsep.metrics import rmse
from hexsep.separation import SeparationError, SeparationWarning, make_separator

BASELINE = "hover_baseline"
"""Name of the no-ICA reference: F_inte_hat = F_obse - mean(F_prio)."""


def separation_windows(
    series: dict, hover_start: float, calibration_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """(F_prio, F_cali) of a logged run, the samples the in-loop block fitted on [N, in B].

    ``hover_start`` is the trajectory's hover start [s]; ``calibration_samples`` the block's
    calibration length. Raises SeparationError if the run never reached calibration.
    """
    phase = np.asarray(series["phase"])
    if not np.any(phase == 1):
        raise SeparationError("the run never entered calibration (phase 1): nothing to fit")
    # The sample at which the block switched to calibration is logged with phase 0.
    start = int(np.argmax(phase == 1)) - 1
    t = np.asarray(series["t"])
    hover = (t >= hover_start - 1e-9) & (np.arange(len(t)) < start)
    F = np.asarray(series["F_obse"])
    return F[hover], F[start:start + calibration_samples]


def reseparate(
    series: dict, method: str, *, seed: int, hover_start: float, calibration_samples: int
) -> np.ndarray:
    """F_inte_hat over the whole run for ``method`` fitted on the run's own windows.

    Before the interaction phase (phase < 2) the estimate is F_obse, as in the loop.
    ``method`` is a registered separation method or ``BASELINE``.
    """
    F_prio, F_cali = separation_windows(series, hover_start, calibration_samples)
    F = np.asarray(series["F_obse"], dtype=float)
    interaction = np.asarray(series["phase"]) == 2
    estimate = F.copy()
    if method == BASELINE:
        estimate[interaction] = F[interaction] - F_prio.mean(axis=0)
        return estimate
    separator = make_separator(method, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeparationWarning)
        separator.fit(F_prio, F_cali)
    estimate[interaction] = separator.transform(F[interaction])[0]
    return estimate


def compare_methods(
    series: dict,
    methods: list[str],
    *,
    seed: int,
    hover_start: float,
    calibration_samples: int,
) -> dict:
    """RMSE over state-3 of each method re-fitted offline: {method: rmse dict or {"error"}}.

    A method that cannot fit gets {"error": message} instead of a crash.
    """
    interaction = np.asarray(series["phase"]) == 2
    results = {}
    for method in methods:
        try:
            estimate = reseparate(series, method, seed=seed, hover_start=hover_start,
                                  calibration_samples=calibration_samples)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as e:
            results[method] = {"error": f"{type(e).__name__}: {e}"}
            continue
        results[method] = rmse(estimate, series["F_inte"], interaction)
    return results
