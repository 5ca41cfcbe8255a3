"""The plots of ``hexsep simulate`` that a log's data allow, drawn by :mod:`hexsep.plots`.

A long log is drawn from at most ``MAX_POINTS`` points per curve, so that drawing takes the
same memory and time for an hour as for a minute: time plots show the min-max envelope of
each bucket of samples (peaks stay visible), the IC plot every k-th sample.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from hexsep.plots import AXES, plot_axes, plot_components, plot_estimate, plot_spectra, save_figure

MAX_POINTS = 4000  # per curve


def envelope(series: dict, max_points: int = MAX_POINTS) -> dict:
    """``series`` with every (n, ...) array cut into buckets of samples, each drawn as two
    points (its first and last time; the min and the max of each column)."""
    n = len(series["t"])
    size = -(-2 * n // max_points)  # samples per bucket
    if size <= 1:
        return series
    starts = np.arange(0, n, size)
    ends = np.minimum(starts + size, n) - 1
    out = {}
    for name, values in series.items():
        values = np.asarray(values)
        if values.ndim == 0 or len(values) != n:
            out[name] = values
        elif name in ("t", "phase"):
            out[name] = np.column_stack([values[starts], values[ends]]).reshape(-1)
        else:
            low = np.minimum.reduceat(values, starts, axis=0)
            high = np.maximum.reduceat(values, starts, axis=0)
            out[name] = np.stack([low, high], axis=1).reshape(-1, *values.shape[1:])
    return out


def _every(series: dict, max_points: int = MAX_POINTS) -> dict:
    n = len(series["t"])
    step = max(1, -(-n // max_points))
    return {k: (np.asarray(v)[::step] if np.ndim(v) and len(v) == n else v)
            for k, v in series.items()}


def plot_log_position(series: dict, path: Path) -> Path:
    """Body position per axis from the log's pose (Fig. 4.6 without the set point)."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(series["t"], series["p_WB"][:, i], label="p_WB (body)")
        ax.set_ylabel(f"{AXES[i]} [m]")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title("Position per axis (from the log's pose)")
    axes[-1].set_xlabel("t [s]")
    return save_figure(fig, path)


def plot_log(series: dict, replays: dict, primary: str, windows, sample_period: float,
             out: Path) -> list[Path]:
    """Writes the plots under ``out``; returns their paths.

    ``series`` holds the log's signals with ``phase`` and the primary method's F_inte_hat;
    ``replays`` every method's result; ``windows`` the (F_prio, F_cali) the methods fitted on.
    """
    files = []
    truth = "F_inte" in series
    full = series
    series = envelope({**series, **{f"_method_{m}": r.F_inte_hat for m, r in replays.items()
                                    if r.F_inte_hat is not None}})
    if "p_WB" in series:
        files.append(plot_log_position(series, out / "position.png"))
    curves = [(series["F_obse"], "C1", "observed F_obse")]
    if truth:
        curves.insert(0, (series["F_inte"], "k", "ground truth F_inte (force sensor)"))
    files.append(plot_axes(series, curves, "Observed force, body frame", out / "observer.png",
                            marks=True))
    # The ICA's components and spectra, of the first method that has them (the primary,
    # hexsep's default method, is not an ICA: lever_arm has no unmixing W).
    ica = [r.diagnostics for r in (replays[primary], *replays.values())
           if r.diagnostics is not None and "W" in r.diagnostics]
    if ica:
        diagnostics = ica[0]
        everywhere = _every({**full, "flight_phase": np.ones(len(full["t"]))})
        files.append(plot_components(everywhere, diagnostics, out / "components.png"))
        files.append(plot_spectra(*windows, diagnostics, sample_period, out / "spectra.png"))
    fitted = [m for m, r in replays.items() if r.F_inte_hat is not None]
    separated = [(series[f"_method_{m}"], f"C{i + 2}", f"F_inte_hat, {m}")
                 for i, m in enumerate(fitted)]
    files.append(plot_axes(series, [*curves, *separated], "Separated interaction force per "
                            "method, body frame", out / "separated.png", marks=True))
    if truth:
        files.append(plot_estimate(series, out / "interaction.png"))
        files.append(plot_estimate(series, out / "interaction_error.png", error=True))
    return files
