"""Replays separation methods on a log's series: the one place a log meets the methods.

Today this calls :mod:`hexsep.offline` (each method fitted once on the hover and calibration
windows, then applied to the interaction samples), which is what the loop does. When the
streaming estimator interface exists (every method fed one sample record at a time), only the
body of :func:`replay_methods` changes.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from hexsep.logs.phases import PhasePlan
from hexsep.offline import BASELINE, reseparate, separation_windows
from hexsep.separation import SeparationWarning, make_separator

FIT_ERRORS = (ValueError, ArithmeticError, np.linalg.LinAlgError)


@dataclass
class MethodReplay:
    """One method's result on a log: F_inte_hat (n, 3) in B [N], its fit, or why it failed."""

    F_inte_hat: np.ndarray | None
    diagnostics: dict | None = None
    error: str | None = None


def replay_methods(
    series: dict, methods: list[str], *, seed: int, phases: PhasePlan
) -> dict[str, MethodReplay]:
    """Each method's F_inte_hat over the whole series, in the loop's phases.

    ``series`` has ``t`` [s], ``phase`` (the loop's convention, :meth:`PhasePlan.phase_column`)
    and ``F_obse`` (n, 3) [N, in B]. Before interaction F_inte_hat = F_obse, as in the loop. A
    method that cannot fit gets ``error`` instead of raising.
    """
    hover_start = float(series["t"][phases.hover])
    n_cali = phases.calibration_samples
    results = {}
    for method in methods:
        try:
            estimate = reseparate(series, method, seed=seed, hover_start=hover_start,
                                  calibration_samples=n_cali)
            diagnostics = None
            if method != BASELINE:
                F_prio, F_cali = separation_windows(series, hover_start, n_cali)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", SeparationWarning)
                    diagnostics = make_separator(method, seed=seed).fit(F_prio, F_cali).to_dict()
        except FIT_ERRORS as e:
            results[method] = MethodReplay(None, error=f"{type(e).__name__}: {e}")
            continue
        results[method] = MethodReplay(estimate, diagnostics)
    return results
