"""PNG plots of one run, after the thesis's figures (Fig. 4.6, 4.9, 4.10, 4.13-4.16)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hexsep.physics.trajectory import PHASE_NAMES  # noqa: E402
from hexsep.separation import unmix, window_spectra  # noqa: E402
from hexsep.separation.phases import CALIBRATION, HOVER, INTERACTION  # noqa: E402

AXES = ("x", "y", "z")
_PHASE_COLORS = ("#dddddd", "#cfe8ff", "#fff2c2", "#d9f2d0", "#f9d9d9", "#e6dcf5")


def _shade_phases(ax, series: dict) -> None:
    """Shades the trajectory phases (Fig. 4.2's dashed areas) behind a time plot."""
    t, phase = series["t"], series["flight_phase"]
    for k in range(len(PHASE_NAMES) - 1):
        idx = np.flatnonzero(phase == k)
        if len(idx):
            ax.axvspan(t[idx[0]], t[idx[-1]], color=_PHASE_COLORS[k], alpha=0.6, lw=0)


def _mark_separation(ax, series: dict) -> None:
    for phase, label in [(CALIBRATION, "calibration"), (INTERACTION, "interaction")]:
        hits = np.flatnonzero(series["phase"] >= phase)
        if len(hits):
            ax.axvline(series["t"][hits[0]], color="k", ls=":", lw=1)
            ax.text(series["t"][hits[0]], ax.get_ylim()[1], f" {label}", va="top", fontsize=7)


def save_figure(fig, path: Path) -> Path:
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)
    return path


def plot_position(series: dict, path: Path) -> Path:
    """Body position and end-effector set point per axis, phases shaded (Fig. 4.6)."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for i, ax in enumerate(axes):
        _shade_phases(ax, series)
        ax.plot(series["t"], series["p_WB"][:, i], label="p_WB (body)")
        ax.plot(series["t"], series["p_WD"][:, i], "--", label="p_WD (tip set point)")
        ax.set_ylabel(f"{AXES[i]} [m]")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title("Position per axis; shaded: " + ", ".join(PHASE_NAMES[:6]))
    axes[-1].set_xlabel("t [s]")
    return save_figure(fig, path)


def plot_axes(series: dict, curves: list, title: str, path: Path, *, marks: bool) -> Path:
    """One subplot per body axis; ``curves`` are (array (n, 3), style, label)."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for i, ax in enumerate(axes):
        for values, style, label in curves:
            ax.plot(series["t"], values[:, i], style, lw=1, label=label)
        ax.set_ylabel(f"F_{AXES[i]} [N]")
        if marks:
            _mark_separation(ax, series)
    axes[0].legend(loc="lower left", fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    return save_figure(fig, path)


def true_disturbance(series: dict) -> np.ndarray:
    """F_inte + F_aero + F_tether in B [N]: every external force but gravity and rotors."""
    return series["F_inte"] + series["F_aero"] + series["F_tether"]


def plot_disturbances(series: dict, path: Path) -> Path:
    """True disturbance force and its components, interaction and wind, in B (Fig. 4.9)."""
    curves = [(true_disturbance(series), "k", "F_dist = F_inte + F_aero (+ F_tether)"),
              (series["F_inte"], "C0", "F_inte (contact)"),
              (series["F_aero"], "C1", "F_aero (wind)")]
    if np.any(series["F_tether"]):
        curves.append((series["F_tether"], "C2", "F_tether"))
    return plot_axes(series, curves, "Disturbance force and its components, body frame", path,
                      marks=False)


def plot_observer(series: dict, path: Path) -> Path:
    """Wrench observer output against the true disturbance force, in B (Fig. 4.10)."""
    curves = [(true_disturbance(series), "k", "true F_dist"),
              (series["F_obse"], "C1", "observed F_obse")]
    return plot_axes(series, curves, "Wrench observer vs true disturbance, body frame", path,
                      marks=True)


def plot_components(series: dict, diagnostics: dict, path: Path) -> Path:
    """The independent components S = W (F_obse - mu) over the run (Fig. 4.13)."""
    S = unmix(series["F_obse"], np.array(diagnostics["W"]), np.array(diagnostics["mu"]))
    keep = series["phase"] >= HOVER
    hover = PHASE_NAMES.index("hover")
    keep &= series["t"] >= series["t"][np.flatnonzero(series["flight_phase"] >= hover)[0]]
    fig, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    for i, ax in enumerate(axes):
        chosen = " (chosen: other)" if i == diagnostics["chosen_ic"] else ""
        ax.plot(series["t"][keep], S[keep, i], lw=0.8)
        ax.set_ylabel(f"S_{i}{chosen}", fontsize=8)
        _mark_separation(ax, series)
    axes[0].set_title("Independent components of the observed force")
    axes[-1].set_xlabel("t [s]")
    return save_figure(fig, path)


def plot_spectra(prio: np.ndarray, cali: np.ndarray, diagnostics: dict, period: float,
                 path: Path) -> Path:
    """Hover vs calibration spectra of each IC, with similarity coefficients (Fig. 4.14)."""
    W, mu = np.array(diagnostics["W"]), np.array(diagnostics["mu"])
    spectrum_prio, spectrum_cali, n = window_spectra(unmix(prio, W, mu), unmix(cali, W, mu))
    frequency = np.arange(len(spectrum_prio)) / (n * period)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    for i, ax in enumerate(axes):
        ax.semilogy(frequency, spectrum_prio[:, i] + 1e-12, label="hover (state-1)")
        ax.semilogy(frequency, spectrum_cali[:, i] + 1e-12, label="calibration (state-2)")
        chosen = ", chosen" if i == diagnostics["chosen_ic"] else ""
        ax.set_ylabel(f"|S_{i}|", fontsize=8)
        ax.set_title(f"S_{i}: similarity {diagnostics['similarity'][i]:.3g}{chosen}", fontsize=9)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel(f"frequency [Hz] (window {n} samples)")
    return save_figure(fig, path)


def plot_estimate(series: dict, path: Path, *, error: bool = False, method: str = "",
                  others: tuple = ()) -> Path:
    """Estimated vs true interaction force (Fig. 4.15), or their errors (Fig. 4.16).

    ``method`` names the logged estimate's method; ``others`` are (label, F_inte_hat (n, 3))
    of further methods drawn beside it (a replay on the same samples)."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    mask = series["phase"] >= CALIBRATION
    t = series["t"][mask]
    name = f" ({method})" if method else ""
    for i, ax in enumerate(axes):
        truth = series["F_inte"][mask, i]
        raw = series["F_obse"][mask, i]
        separated = series["F_inte_hat"][mask, i]
        if error:
            ax.plot(t, raw - truth, "C1", lw=0.8, label="F_obse - F_inte (raw)")
            ax.plot(t, separated - truth, "C2", lw=0.8,
                    label=f"F_inte_hat - F_inte (separated{name})")
            for k, (label, estimate) in enumerate(others):
                ax.plot(t, estimate[mask, i] - truth, f"C{3 + k}", lw=0.8,
                        label=f"F_inte_hat - F_inte ({label})")
            ax.axhline(0.0, color="k", lw=0.5)
        else:
            ax.plot(t, truth, "k", lw=1, label="true F_inte")
            ax.plot(t, raw, "C1", lw=0.8, label="observed F_obse")
            ax.plot(t, separated, "C2", lw=0.8, label=f"separated F_inte_hat{name}")
            for k, (label, estimate) in enumerate(others):
                ax.plot(t, estimate[mask, i], f"C{3 + k}", lw=0.8, label=f"F_inte_hat ({label})")
        ax.set_ylabel(f"F_{AXES[i]} [N]")
        _mark_separation(ax, series)
    axes[0].legend(loc="lower left", fontsize=8)
    title = "Interaction force error" if error else "Estimated vs true interaction force"
    axes[0].set_title(title + ", body frame")
    axes[-1].set_xlabel("t [s]")
    return save_figure(fig, path)


def PlotRun(result, out_dir: Path) -> list[Path]:
    """Writes every plot of one run under ``out_dir``; returns the paths."""
    out = Path(out_dir)
    s = result.series
    files = [
        plot_position(s, out / "position.png"),
        plot_disturbances(s, out / "disturbances.png"),
        plot_observer(s, out / "observer.png"),
    ]
    separation = result.summary["separation"]
    diagnostics = separation["diagnostics"]
    if diagnostics is not None and "W" in diagnostics and result.loop is not None:
        state = result.separator_state
        files.append(plot_components(s, diagnostics, out / "components.png"))
        files.append(plot_spectra(state.F_prio, state.F_cali, diagnostics,
                                  result.scenario.separation.sample_period, out / "spectra.png"))
    if (s["phase"] >= CALIBRATION).any():
        loop, others = result.scenario.separation.method, []
        default = result.summary.get("default_method")
        if default != loop and default in result.estimates:
            others.append((f"{default}, the project's default, replayed",
                           result.estimates[default]))
        method = f"{loop}, in the loop"
        files.append(plot_estimate(s, out / "interaction.png", method=method, others=others))
        files.append(plot_estimate(s, out / "interaction_error.png", error=True, method=method,
                                   others=others))
    return files
