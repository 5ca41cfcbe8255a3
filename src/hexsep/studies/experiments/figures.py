"""Figures of the experiments study, drawn from experiments.json (never recomputed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _bars(ax, groups, series, values, errors, ylabel):
    width = 0.8 / len(series)
    x = np.arange(len(groups))
    for k, label in enumerate(series):
        ax.bar(x + (k - (len(series) - 1) / 2) * width, values[k], width, yerr=errors[k],
               capsize=2, label=label)
    ax.set_xticks(x, groups)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=min(len(series), 4))


def _mean_err(interval):
    if not interval or interval.get("mean") is None:
        return np.nan, np.array([[0.0], [0.0]])
    m = interval["mean"]
    return m, np.array([[m - interval["low"]], [interval["high"] - m]])


def _intervals(rows):
    """(values, errors) for _bars from rows of 95 % intervals (one row per series)."""
    pairs = [[_mean_err(interval) for interval in row] for row in rows]
    return ([[p[0] for p in row] for row in pairs],
            [np.hstack([p[1] for p in row]) for row in pairs])


def _bar_figure(path: Path, groups, series, values, errors, *, ylabel: str, title: str,
                figsize, zero_line: bool = False) -> Path:
    """One grouped bar chart (_bars) written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=figsize)
    _bars(ax, groups, series, values, errors, ylabel)
    if zero_line:
        ax.axhline(0.0, color="k", lw=0.6)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def observer_rmse_figure(result: dict, path: Path) -> Path:
    """Figure 5.6's analogue: the raw observer's RMSE against the contact force per experiment
    and axis, with the 95 % interval over seeds."""
    names = list(result["experiments"])
    # the axes as stored (x, y, z, total): the figure reads the result, never the runner
    axes = list(result["experiments"][names[0]]["raw"]) if names else []
    values, errors = _intervals([[result["experiments"][n]["raw"][axis] for n in names]
                                 for axis in axes])
    return _bar_figure(path, names, axes, values, errors,
                       ylabel="RMSE F_obse vs F_inte [N]",
                       title="Observer RMSE against the contact force (Fig. 5.6 analogue)",
                       figsize=(7, 3.5))


def method_figure(result: dict, path: Path, methods: list[str]) -> Path:
    """Each method's total error per experiment (95 % intervals), the raw observer first."""
    names = list(result["experiments"])
    series = ["raw", *methods]
    values, errors = _intervals([
        [result["experiments"][n]["raw"]["total"] if m == "raw"
         else result["experiments"][n]["methods"].get(m) for n in names] for m in series])
    return _bar_figure(path, names, series, values, errors,
                       ylabel="total RMSE of F_inte estimate [N]",
                       title="Every method on exp1..exp5", figsize=(9, 3.8))


def effect_figure(result: dict, path: Path, methods: list[str]) -> Path:
    """What each effect costs each method: total error with the effect minus without."""
    effects = [e for e in result["effects"] if e != "none"]
    base = result["effects"]["none"]
    series = ["raw", *methods]

    def mean(entry, m):
        interval = entry["raw"] if m == "raw" else entry["methods"].get(m)
        return None if not interval else interval["mean"]

    values = []
    for m in series:
        row = []
        for e in effects:
            a, b = mean(result["effects"][e], m), mean(base, m)
            row.append(a - b if a is not None and b is not None else np.nan)
        values.append(row)
    return _bar_figure(path, effects, series, values, [None] * len(series),
                       ylabel="added total RMSE [N] (effect on - none)",
                       title="What each physical effect costs each method "
                             "(one effect on at a time)",
                       figsize=(9, 3.8), zero_line=True)


SHOWN_METHODS = ("thesis", "hover_baseline", "lever_arm", "kalman", "aero_model", "online_ica")


def write_figures(result: dict, out_dir: Path) -> list[str]:
    """Writes the figures under ``out_dir/figures``; returns their paths relative to it."""
    folder = Path(out_dir) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    methods = [m for m in SHOWN_METHODS if m in result["methods"]]
    paths = [observer_rmse_figure(result, folder / "observer_rmse.png"),
             method_figure(result, folder / "methods.png", methods)]
    if result.get("effects") and "none" in result["effects"]:
        paths.append(effect_figure(result, folder / "effects.png", methods))
    return [str(p.relative_to(out_dir)) for p in paths]
