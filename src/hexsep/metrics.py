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
    """Raw observer vs truth and separated vs truth RMSE over state-3 (phase == 2)."""
    interaction = series["phase"] == 2
    return {
        "rmse_raw": rmse(series["F_obse"], series["F_inte"], interaction),
        "rmse_separated": rmse(series["F_inte_hat"], series["F_inte"], interaction),
    }
