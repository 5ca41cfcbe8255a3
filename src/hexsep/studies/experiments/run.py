"""``hexsep experiments``: exp1..exp5 over seeds, then one physical effect at a time.

Two parts, both through the separation benchmark (:func:`hexsep.studies.compare.run.run_compare`,
which runs, reuses and replays every method on each (scenario, seed)):

1. exp1..exp5 as Table 5.1, ``seeds`` seeds each (under ``<out>/compare``). From the runs'
   ``summary.json`` the raw observer's RMSE against the contact force per axis (Figure 5.6's
   analogue), and from their ``timeseries.csv`` the true air and cable forces in the hover
   and in the interaction (the measured reason for what Figure 5.6 shows).
2. The effects, one at a time (under ``<out>/effects/<effect>``): exp1's push with nothing
   else (``none``: no cable, no inner loop), then the same with only the fan, only the
   screen (the wall's air), only the cable, only the inner loop, or only the slide.

``<out>/experiments.json`` keeps the aggregates (no per-run records); the report and the
figures are drawn from it (:mod:`hexsep.studies.experiments.report`, ``figures``).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hexsep.results import write_text
from hexsep.studies.stats import mean_interval

EXPERIMENTS = ("exp1", "exp2", "exp3", "exp4", "exp5")

BARE = "{tether: {enabled: false}, inner_loop: {enabled: false}}"
"""exp1 without the cable and the inner loop: a push with no disturbance but the contact."""

EFFECTS = {
    "none": (),
    "fan": ("{fan: {enabled: true}}",),
    "screen": ("{wall_air: {enabled: true, reflection: 1.0}}",),
    "cable": ("{tether: {enabled: true}}",),
    "inner_loop": ("{inner_loop: {enabled: true}}",),
    "slide": ("{trajectory: {slide_amplitude: 0.3}}",),
}
"""Effect -> overrides on exp1 after :data:`BARE`: one physical effect on at a time."""

AXES = ("x", "y", "z", "total")


def run_dirs(compare_dir: Path, name: str, seeds: int) -> list[Path]:
    """The run folders of ``name`` in a compare output, one per seed index."""
    return [Path(compare_dir) / "runs" / f"s{i}" / name for i in range(seeds)]


def air_forces(run_dir: Path) -> dict:
    """RMS [N] of the true air force |F_aero| and cable force |F_tether| in the hover (from the
    hover start to the approach) and in the interaction, from a run's timeseries.csv."""
    summary = json.loads((run_dir / "summary.json").read_text())
    path = run_dir / "timeseries.csv"
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    column = {name: k for k, name in enumerate(header)}
    t = data[:, column["t [s]"]]
    phases = summary["trajectory_phases"]
    windows = {"hover": (phases["hover"], phases["approach"]),
               "interaction": (summary["separation_phases"]["interaction_start"], np.inf)}
    out = {}
    for label, prefix in [("air", "F_aero"), ("cable", "F_tether")]:
        values = data[:, [column[f"{prefix}_{a} [N]"] for a in "xyz"]]
        for window, (start, end) in windows.items():
            rows = (t >= start) & (t < end)
            out[f"{label}_{window}"] = float(np.sqrt(np.mean(np.sum(values[rows] ** 2, axis=1))))
            out[f"{label}_{window}_axes"] = np.sqrt(np.mean(values[rows] ** 2, axis=0)).tolist()
    return out


def experiment_table(compare_dir: Path, compare: dict, seeds: int) -> dict:
    """Per experiment: the raw observer RMSE per axis (Figure 5.6), the observer's own lag,
    the air and cable forces, each method's total error (mean and 95 % interval over seeds)."""
    table = {}
    for name in compare["available"]:
        dirs = [d for d in run_dirs(compare_dir, name, seeds) if (d / "summary.json").is_file()]
        summaries = [json.loads((d / "summary.json").read_text()) for d in dirs]
        forces = [air_forces(d) for d in dirs]
        entry = {
            "raw": {a: mean_interval([s["metrics"]["rmse_raw"][a] for s in summaries]) for a in AXES},
            "observer": {a: mean_interval([s["metrics"]["rmse_observer"][a] for s in summaries])
                         for a in AXES},
            "forces": {k: mean_interval([f[k] for f in forces]) for k in forces[0]
                       if not k.endswith("_axes")} if forces else {},
            "forces_axes": {k: np.mean([f[k] for f in forces], axis=0).tolist()
                            for k in forces[0] if k.endswith("_axes")} if forces else {},
            "methods": {m: v["total"] for m, v in
                        compare["scenarios"].get(name, {}).get("methods", {}).items()},
            "seeds": len(summaries),
        }
        table[name] = entry
    return table


def check_options(*, seeds: int, methods: list[str] | None, jobs: int,
                  duration: float | None) -> None:
    """Raises ConfigError for a bad option of the study, before anything runs: seeds, worker
    count, methods, a duration that ends before an experiment's interaction."""
    from hexsep.errors import ConfigError
    from hexsep.scenario import LoadScenario
    from hexsep.separation import ESTIMATORS
    from hexsep.studies.compare.run import MAX_SEEDS
    from hexsep.studies.runner import check_run_options
    from hexsep.validation import check_reaches_interaction

    if not (isinstance(seeds, int) and 1 <= seeds <= MAX_SEEDS):
        raise ConfigError(f"--seeds {seeds}: allowed: 1 to {MAX_SEEDS}")
    check_run_options(jobs=jobs, executor="local", duration=duration)
    unknown = [m for m in methods or () if m not in ESTIMATORS]
    if unknown:
        raise ConfigError(f"unknown method(s) {', '.join(unknown)}; known: "
                          f"{', '.join(sorted(ESTIMATORS))}")
    for name in EXPERIMENTS:
        check_reaches_interaction(LoadScenario(name, overrides=[f"{{duration: {duration!r}}}"]
                                               if duration else []), "--duration")


def failed_runs(compare: dict) -> list[dict]:
    """The runs of a benchmark part that did not finish: key, status, error."""
    return [{"key": r.get("key", r.get("name", "?")), "status": r.get("status", "failed"),
             "error": r.get("error", "")} for r in compare.get("records", [])
            if r.get("status") not in ("done", "skipped")]


def run_experiments(
    out_dir: str | Path, *, seeds: int = 3, jobs: int = 2, methods: list[str] | None = None,
    effects: bool = True, duration: float | None = None, force: bool = False,
    on_record: Callable[[dict], None] | None = None, figures: bool = True,
) -> dict:
    """Runs the study into ``out_dir``; returns (and writes) experiments.json's content."""
    from hexsep.studies.compare.run import run_compare

    out_dir = Path(out_dir)
    compare = run_compare(list(EXPERIMENTS), out_dir / "compare", seeds=seeds, methods=methods,
                          jobs=jobs, force=force, duration=duration, on_record=on_record,
                          figures=False)
    result = {"seeds": seeds, "duration": duration, "methods": compare["methods"],
              "experiments": experiment_table(out_dir / "compare", compare, seeds),
              "wall_time": compare["wall_time"], "effects": {},
              "failed": failed_runs(compare)}
    if effects:
        for label, overrides in EFFECTS.items():
            part = run_compare(["exp1"], out_dir / "effects" / label, seeds=seeds,
                               methods=methods, jobs=jobs, force=force, duration=duration,
                               on_record=on_record, figures=False,
                               overrides=(BARE, *overrides))
            entry = part["scenarios"].get("exp1", {})
            result["effects"][label] = {
                "overrides": [BARE, *overrides], "raw": entry.get("raw"),
                "observer": entry.get("observer"),
                "methods": {m: v["total"] for m, v in entry.get("methods", {}).items()},
            }
            result["wall_time"] += part["wall_time"]
            result["failed"] += [{**f, "key": f"effects/{label}/{f['key']}"}
                                 for f in failed_runs(part)]
    write_text(out_dir / "experiments.json", json.dumps(result, indent=1) + "\n")
    return write_outputs(out_dir, result, figures=figures)


def write_outputs(out_dir: str | Path, result: dict, *, figures: bool = True) -> dict:
    """Figures (from ``result``) and REPORT.md into ``out_dir``; returns ``result``."""
    from hexsep.studies.experiments.report import render

    out_dir = Path(out_dir)
    if figures:
        from hexsep.studies.experiments.figures import write_figures

        result["figures"] = write_figures(result, out_dir)
    write_text(out_dir / "REPORT.md", render(result))
    return result
