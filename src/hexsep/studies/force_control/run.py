"""Closed-loop comparison of force-control feedback: what a better separation buys in the task.

Every scenario runs with each feedback source of the force loop (``none``, ``raw``,
``separated`` with each separation method, ``truth``), with the aerodynamic feed-forward off
and on, for several seeds, through the sweep's executors (local processes or Dask); runs are
reused by hash like the sweep's. From the runs' ``summary.json`` the report gives, per scenario
and variant, the push-force error (RMS, peak) against the commanded push over state-3 as the
mean and 95 % interval over seeds, the tangential tracking error of E, the position error in
free flight, the contact losses, and checks the targets (:func:`targets`). Figures: push-force
error per source with intervals, and the commanded, true and estimated push on one run of a
gust.

:func:`collect` runs the grid and returns the result (force_compare.json);
:func:`run_force_comparison` collects, then writes the figures
(:func:`hexsep.studies.force_control.figures.write_figures`), force_compare.json and REPORT.md
(:func:`hexsep.studies.force_control.report.render`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from hexsep.errors import ConfigError
from hexsep.studies.stats import mean_interval

DEFAULT_SCENARIOS = ("wind_45", "wind_90", "gust_45", "turbulence_moderate")
"""Thesis-wind and airspeed-wind families."""

SOURCES = ("none", "raw", "separated", "truth")

DEFAULT_METHODS = ("thesis", "hover_baseline", "wrench6")
"""Separation methods fed back by ``hexsep compare --closed-loop`` unless --methods says."""


@dataclass(frozen=True)
class Variant:
    """One closed-loop configuration of a scenario: feedback source, method, feed-forward."""

    feedback: str
    method: str | None  # the separation method (the scenario's own when None)
    feedforward: bool
    seed: int
    # The seed's draw of the scenario's uncertain parts (:mod:`hexsep.studies.uncertain`),
    # the same for every feedback of one seed, so that the feedbacks meet the same air.
    drawn: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        source = self.feedback if self.feedback != "separated" else f"separated-{self.method}"
        return f"{source}{'+ff' if self.feedforward else ''}"

    def overrides(self) -> tuple[str, ...]:
        out = [*self.drawn, f"{{force_control: {{feedback: {self.feedback}}}}}",
               f"{{controller: {{feedforward: {str(self.feedforward).lower()}}}}}",
               f"{{seed: {self.seed}}}"]
        if self.method is not None:
            out.append(f"{{separation: {{method: {self.method}}}}}")
        return tuple(out)


def variants(
    *, methods: list[str], seeds: list[int], feedforward: tuple[bool, ...] = (False, True),
    sources: tuple[str, ...] = SOURCES,
) -> list[Variant]:
    """The grid: sources (``separated`` once per method) x feed-forward x seeds."""
    out = []
    for ff in feedforward:
        for source in sources:
            for method in (methods if source == "separated" else [None]):
                out.extend(Variant(source, method, ff, seed) for seed in seeds)
    return out


def scenario_grid(scenario, *, seeds: int, methods: list[str],
                  feedforward: tuple[bool, ...] = (False, True)) -> list[Variant]:
    """:func:`variants` of ``scenario`` over seed indices 0 .. seeds - 1: seed index k runs
    with the scenario's seed + k and, as in ``hexsep compare``, draws the uncertain parts
    (index 0: the scenario as written)."""
    from dataclasses import replace

    from hexsep.studies.uncertain import uncertain_overrides

    drawn = {scenario.seed + k: tuple(uncertain_overrides(scenario, k)) for k in range(seeds)}
    return [replace(v, drawn=drawn[v.seed]) for v in variants(
        methods=methods, seeds=list(drawn), feedforward=feedforward)]


def _calls(names, variant_list, out_dir: Path, force: bool, plots: bool, duration):
    calls, where = [], []
    extra = () if duration is None else (f"{{duration: {duration!r}}}",)
    for name in names:
        for v in variant_list:
            root = out_dir / "runs" / f"{v.label}_seed{v.seed}"
            calls.append(((name, str(root)), {"force": force, "plots": plots,
                                              "overrides": v.overrides() + extra}))
            where.append((name, v))
    return calls, where


def collect(
    names: list[str] | None,
    out_dir: str | Path,
    *,
    seeds: int = 3,
    methods: list[str] | None = None,
    feedforward: tuple[bool, ...] = (False, True),
    jobs: int = 2,
    executor: str = "local",
    scheduler: str | None = None,
    force: bool = False,
    plots: bool = False,
    duration: float | None = None,
    on_record=None,
) -> dict:
    """Runs the grid in parallel into ``out_dir/runs``; returns the result (:func:`summarize_runs`).

    ``names`` default to DEFAULT_SCENARIOS that exist in scenarios/; ``methods`` to every
    registered separation method. Seeds are the scenario's own seed + 0 .. seeds - 1, each
    drawing the scenario's uncertain parts as ``hexsep compare`` does (:func:`scenario_grid`).
    ``duration`` [s] shortens every run (tests).
    """
    from hexsep.scenario import LoadScenario, ScenarioNames
    from hexsep.separation import ESTIMATORS
    from hexsep.studies.runner import check_run_options, dask_futures, local_futures

    known = set(ScenarioNames())
    requested = list(names) if names else list(DEFAULT_SCENARIOS)
    unknown = [n for n in requested if n not in known]
    if unknown:
        raise ConfigError(f"unknown scenario(s) {', '.join(unknown)}; known: "
                          f"{', '.join(sorted(known))}")
    present = requested
    if not present:
        raise ConfigError("no scenarios to compare")
    if not (isinstance(seeds, int) and seeds >= 1):
        raise ConfigError(f"seeds must be an integer >= 1, got {seeds!r}")
    check_run_options(jobs=jobs, executor=executor, duration=duration)
    methods = list(methods) if methods else sorted(ESTIMATORS)
    bad = [m for m in methods if m not in ESTIMATORS]
    if bad:
        raise ConfigError(f"unknown separation method(s) {bad}; known: "
                          f"{', '.join(sorted(ESTIMATORS))}")
    from hexsep.validation import check_reaches_interaction

    for name in present:  # the push-force figures are over the interaction
        check_reaches_interaction(LoadScenario(name, overrides=[f"{{duration: {duration!r}}}"]
                                               if duration else []), "duration")
    out_dir = Path(out_dir)
    all_calls, all_where = [], []
    for name in present:
        grid = scenario_grid(LoadScenario(name), seeds=seeds, methods=methods,
                             feedforward=feedforward)
        calls, where = _calls([name], grid, out_dir, force, plots, duration)
        all_calls += calls
        all_where += where
    futures = (local_futures(jobs, all_calls) if executor == "local"
               else dask_futures(scheduler, jobs, all_calls))
    by_dir = {str(Path(args[1]) / args[0]): w
              for (args, _), w in zip(all_calls, all_where, strict=True)}
    runs = []
    for _, future in futures:
        record = future.result()
        name, v = by_dir[record["out_dir"]]
        runs.append({"scenario": name, "variant": v, "record": record})
        if on_record is not None:
            on_record(record)
    return summarize_runs(runs)


def run_force_comparison(names: list[str] | None, out_dir: str | Path, **options) -> dict:
    """:func:`collect` (``options`` are its keywords), then the figures, force_compare.json
    and REPORT.md in ``out_dir``; returns the result with its ``figures``."""
    result = collect(names, out_dir, **options)
    write_outputs(out_dir, result)
    return result


def summarize_runs(runs: list[dict]) -> dict:
    """Per scenario and variant label: mean and 95 % interval over seeds of each metric
    (:func:`hexsep.studies.stats.mean_interval`). The result's ``runs`` lists every run's
    scenario, variant label, seed, status and folder (the figures read their files)."""
    groups: dict[tuple[str, str], list[dict]] = {}
    failures = []
    for run in runs:
        record = run["record"]
        fc = (record.get("summary") or {}).get("force_control")
        if record["status"] not in ("done", "skipped") or fc is None:
            failures.append({"scenario": run["scenario"], "variant": run["variant"].label,
                             "seed": run["variant"].seed, "status": record["status"],
                             "error": record.get("error", "")})
            continue
        groups.setdefault((run["scenario"], run["variant"].label), []).append(fc)
    rows = []
    for (scenario, label), items in sorted(groups.items()):
        row = {"scenario": scenario, "variant": label, "seeds": len(items)}
        for key in ("push_error_rms", "push_error_peak", "push_error_mean",
                    "tangential_error_rms", "hover_position_error_rms"):
            row[key] = mean_interval([m[key] for m in items])
        row["contact_losses"] = int(sum(m["contact_losses"] for m in items))
        row["detector_losses"] = int(sum(m["detector_losses"] for m in items))
        # the loop held its last action for lack of an estimate (separated feedback) [s]
        row["feedback_held_time"] = mean_interval([m.get("feedback_held_time")
                                                   for m in items])
        rows.append(row)
    where = [{"scenario": run["scenario"], "variant": run["variant"].label,
              "seed": run["variant"].seed, "drawn": list(run["variant"].drawn),
              "status": run["record"]["status"],
              "out_dir": run["record"].get("out_dir")} for run in runs]
    return {"rows": rows, "failures": failures,
            "targets": targets(rows), "runs": where}


def _mean(rows, scenario, label, key="push_error_rms"):
    for row in rows:
        if row["scenario"] == scenario and row["variant"] == label:
            return row[key]["mean"]
    return None


def targets(rows: list[dict]) -> list[dict]:
    """The force-control target per scenario: the best separated feedback's push-error RMS at
    most 1.25 times the truth's and 0.5 times the raw observer's (feed-forward off)."""
    out = []
    for scenario in sorted({r["scenario"] for r in rows}):
        separated = [(r["push_error_rms"]["mean"], r["variant"]) for r in rows
                     if r["scenario"] == scenario and r["variant"].startswith("separated-")
                     and not r["variant"].endswith("+ff")]
        truth = _mean(rows, scenario, "truth")
        raw = _mean(rows, scenario, "raw")
        if not separated or truth is None or raw is None:
            continue
        best, label = min(separated)
        out.append({"scenario": scenario, "best_separated": label, "best": best,
                    "truth": truth, "raw": raw,
                    "vs_truth": best / truth if truth else float("inf"),
                    "vs_raw": best / raw if raw else float("inf"),
                    "met": bool(best <= 1.25 * truth and best <= 0.5 * raw)})
    return out


def write_outputs(out_dir: str | Path, result: dict) -> None:
    """The figures, force_compare.json and REPORT.md of ``result`` in ``out_dir``; the
    figures' paths go into ``result``."""
    from hexsep.results import write_summary, write_text
    from hexsep.studies.force_control.figures import write_figures
    from hexsep.studies.force_control.report import render

    out_dir = Path(out_dir)
    # no finished run, no figure: the report lists the runs that did not finish
    result["figures"] = write_figures(result, out_dir) if result["rows"] else []
    write_summary(out_dir / "force_compare.json", result)
    write_text(out_dir / "REPORT.md", render(result))


def load_result(out_dir: str | Path) -> dict:
    """force_compare.json of a finished comparison."""
    return json.loads((Path(out_dir) / "force_compare.json").read_text())
