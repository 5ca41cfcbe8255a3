"""Metrics of SPEC §5: RMSE per axis and total over the interaction window (state-3)."""

from __future__ import annotations

import numpy as np

from hexsep.physics.trajectory import PHASE_NAMES
from hexsep.separation.phases import INTERACTION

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
    """State-3 (interaction phase) RMSE: raw observer, separated (the *total* error), and its split.

    ``rmse_raw``: F_obse vs F_inte; ``rmse_separated``: F_inte_hat vs F_inte (total);
    ``rmse_observer``: F_inte_filt vs F_inte, the observer's lag (a reference, not a bound:
    see :func:`error_budget`); ``rmse_separation``: F_inte_hat vs F_inte_filt, the separation
    error (the budget's observer term plus its remainder). The last two need the oracle's
    F_inte_filt in the log; ``budget`` (with F_dist_filt too) :func:`error_budget`: lag,
    observer and remainder.
    """
    interaction = series["phase"] == INTERACTION
    metrics = {
        "rmse_raw": rmse(series["F_obse"], series["F_inte"], interaction),
        "rmse_separated": rmse(series["F_inte_hat"], series["F_inte"], interaction),
    }
    if "F_inte_filt" in series:
        metrics["rmse_observer"] = rmse(series["F_inte_filt"], series["F_inte"], interaction)
        metrics["rmse_separation"] = rmse(series["F_inte_hat"], series["F_inte_filt"],
                                          interaction)
    if "F_inte_filt" in series and "F_dist_filt" in series:
        metrics["budget"] = error_budget(series, series["F_inte_hat"], interaction)
    return metrics


CONTACT_FORCE = 0.05
"""[N] true push below which a sample counts as out of contact."""


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if len(values) else float("nan")


def _peak(values: np.ndarray) -> float:
    return float(np.max(np.abs(values))) if len(values) else float("nan")


def _intervals(flags: np.ndarray) -> int:
    """Number of runs of consecutive True in ``flags``."""
    flags = np.asarray(flags, dtype=bool)
    return int(np.count_nonzero(flags[1:] & ~flags[:-1]) + (1 if len(flags) and flags[0] else 0))


def _held_window(series: dict) -> dict:
    held = series.get("feedback_held")
    if held is None:
        return {}
    held = np.asarray(held, dtype=float)
    growing = np.flatnonzero(np.diff(held) > 0)
    if not len(growing):
        return {"feedback_held_time": 0.0, "feedback_held_from": None, "feedback_held_to": None}
    t = np.asarray(series["t"], dtype=float)
    return {"feedback_held_time": float(held[-1]), "feedback_held_from": float(t[growing[0]]),
            "feedback_held_to": float(t[growing[-1] + 1])}


def force_control_metrics(series: dict) -> dict:
    """Force-control figures of a run (thesis Fig. 1.3; docs/force_control.md).

    Over state-3 (the interaction phase): push error (true push - commanded F_push_d) RMS,
    peak and mean [N]; tangential tracking error of E (x and z of p_WE - p_WD) RMS [m];
    contact losses (runs of samples with true push < CONTACT_FORCE) and the detector's count.
    In free flight (hover, flight phase 1): RMS of |p_WE - p_WD| [m].
    """
    interaction = series["phase"] == INTERACTION
    hover = series["flight_phase"] == PHASE_NAMES.index("hover")
    push_error = (series["push"] - series["F_push_d"])[interaction]
    error_E = series["p_WE"] - series["p_WD"]
    tangential = np.hypot(error_E[:, 0], error_E[:, 2])[interaction]
    out_of_contact = series["push"][interaction] < CONTACT_FORCE
    return {
        "push_error_rms": _rms(push_error),
        "push_error_peak": _peak(push_error),
        "push_error_mean": float(np.mean(push_error)) if len(push_error) else float("nan"),
        "tangential_error_rms": _rms(tangential),
        "hover_position_error_rms": _rms(np.linalg.norm(error_E[hover], axis=1)),
        "contact_losses": _intervals(out_of_contact),
        "samples_out_of_contact": int(np.count_nonzero(out_of_contact)),
        "detector_losses": _intervals(series["contact_lost"] > 0.5),
        # the window the loop held its last action for lack of an estimate (separated
        # feedback before the method's first separated sample) [s], and when it ended
        **_held_window(series),
        "samples": int(np.count_nonzero(interaction)),
    }


BUDGET_TERMS = ("lag", "observer", "remainder")
"""The error budget's terms (SPEC §5); the last is defined as what the other two leave."""


def error_budget(series: dict, F_inte_hat: np.ndarray, mask: np.ndarray | None = None) -> dict:
    """The total error F_inte_hat - F_inte split into the observer's lag, its own error, and
    the remainder, defined as what those two leave:

        lag        = F_inte_filt - F_inte                    the observer's lag to the contact
        observer   = F_obse - F_dist_filt                    the observer's own error (motion,
                                                             model, rates), against the true
                                                             total disturbance through its
                                                             own first-order dynamics
        remainder  = F_inte_hat - F_inte_filt - observer     the rest
                   = (F_dist_filt - F_inte_filt) - (F_obse - F_inte_hat)

    The remainder is, equivalently, the air and tether forces through the observer's dynamics
    less what the method removes from F_obse. The three add up to the total by construction,
    whatever the oracle computes: what the budget rests on is the oracle's F_inte_filt and
    F_dist_filt (tested against the observer's recursion run by hand on the true forces).

    Over the rows where ``mask`` (default state-3): each term's RMS per axis and total [N],
    the total's, and the cross terms 2 <e_i, e_j> [N^2] so that
    total_ms = sum_i ms_i + sum_{i<j} cross_ij (mean squares summed over the axes).
    Neither lag nor observer is a bound by itself: a method can cancel part of the
    observer's error, which is correlated with the contact.
    """
    if mask is None:
        mask = np.asarray(series["phase"]) == INTERACTION
    F_inte = np.asarray(series["F_inte"], float)[mask]
    F_filt = np.asarray(series["F_inte_filt"], float)[mask]
    F_dist = np.asarray(series["F_dist_filt"], float)[mask]
    F_obse = np.asarray(series["F_obse"], float)[mask]
    total = np.asarray(F_inte_hat, float)[mask] - F_inte
    terms = {"lag": F_filt - F_inte, "observer": F_obse - F_dist}
    terms["remainder"] = np.asarray(F_inte_hat, float)[mask] - F_filt - terms["observer"]
    out = {"total": rmse(total, np.zeros_like(total))}
    for name in BUDGET_TERMS:
        out[name] = rmse(terms[name], np.zeros_like(total))
    n = max(len(total), 1)
    out["cross"] = {f"{a}*{b}": float(2.0 * np.sum(terms[a] * terms[b]) / n)
                    for i, a in enumerate(BUDGET_TERMS) for b in BUDGET_TERMS[i + 1:]}
    return out
