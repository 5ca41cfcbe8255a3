"""Metrics of SPEC §5: RMSE per axis and total over the interaction window (state-3)."""

from __future__ import annotations

import numpy as np

AXES = ("x", "y", "z")


def rmse(estimate: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None) -> dict:
    """RMSE per axis and total = sqrt(sum of per-axis MSE) [N], over the rows where ``mask``.

    ``estimate`` and ``truth`` are (n, 3); returns {"x", "y", "z", "total", "samples"}.
    """
    estimate = np.asarray(estimate, dtype=float)
    truth = np.asarray(truth, dtype=float)
    if mask is not None:
        estimate, truth = estimate[mask], truth[mask]
    if len(truth) == 0:
        return {**{a: float("nan") for a in AXES}, "total": float("nan"), "samples": 0}
    mse = np.mean((estimate - truth) ** 2, axis=0)
    return {**{a: float(np.sqrt(m)) for a, m in zip(AXES, mse, strict=False)},
            "total": float(np.sqrt(mse.sum())), "samples": int(len(truth))}


def separation_metrics(series: dict) -> dict:
    """State-3 (phase == 2) RMSE: raw observer, separated (the *total* error), and its split.

    ``rmse_raw``: F_obse vs F_inte; ``rmse_separated``: F_inte_hat vs F_inte (total);
    ``rmse_observer``: F_inte_filt vs F_inte, the observer's lag that no separation can
    remove; ``rmse_separation``: F_inte_hat vs F_inte_filt, the separation's own error. The
    last two need the oracle's F_inte_filt in the log.
    """
    interaction = series["phase"] == 2
    metrics = {
        "rmse_raw": rmse(series["F_obse"], series["F_inte"], interaction),
        "rmse_separated": rmse(series["F_inte_hat"], series["F_inte"], interaction),
    }
    if "F_inte_filt" in series:
        metrics["rmse_observer"] = rmse(series["F_inte_filt"], series["F_inte"], interaction)
        metrics["rmse_separation"] = rmse(series["F_inte_hat"], series["F_inte_filt"],
                                          interaction)
    return metrics
