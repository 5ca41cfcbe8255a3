"""``hexsep compare``: every separation method on the same runs, over seeds, with intervals.

Each scenario of the set runs once per seed (the scenario's own seed + i, i < N) through
the sweep's executors (a local process pool or a Dask cluster; a run whose folder holds the
same resolved scenario's hash and the oracle's columns is reused). In the same worker every
method in ``methods`` is replayed offline on the run's ``timeseries.csv``
(:func:`hexsep.separation.replay.replay`, one record at a time, as in the loop), so runs are never
repeated per method. Three state-3 errors per run and method:

- *total*: F_inte_hat vs F_inte (what ``rmse_separated`` is for the in-loop method);
- *observer*: F_inte_filt vs F_inte, the observer's own lag (the same for every method);
- *separation*: F_inte_hat vs F_inte_filt.

For the run the time-series figure shows
(:func:`~hexsep.studies.compare.definitions.timeseries_run`, seed index 0) the worker also
stores every method's F_inte_hat in the run folder (``estimates.csv``), so the figures are
drawn from files, never by replaying again.

:func:`collect` runs the cases and aggregates them: per scenario and per family, the mean and
95 % interval over seeds, the cost per sample, the ranking. :func:`run_compare` collects, then
writes ``figures/`` (:func:`hexsep.studies.compare.figures.write_figures`), ``compare.json``
and ``REPORT.md`` (:func:`hexsep.studies.compare.report.render`, which also checks the targets).
"""

from __future__ import annotations

import json
import math
import os
import re
import time
import traceback
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hexsep.errors import ConfigError
from hexsep.results import atomic_write, jsonable, write_text
from hexsep.studies.compare.definitions import (
    CLAIRVOYANT,
    DEFAULT_SCENARIOS,
    EQUAL_TOLERANCE,
    ESTIMATES_FILE,
    FOLDED,
    MODEL_FREE,
    REFERENCE,
    timeseries_run,
)
from hexsep.studies.stats import mean_interval

__all__ = ["DEFAULT_SCENARIOS", "aggregate", "best_by_total", "clairvoyant_entry", "collect",
           "describe_case", "family", "mean_interval", "ranking", "rebuild_report",
           "replay_errors", "run_case", "run_compare", "write_estimates", "write_outputs"]

CHECK_COLUMN = "F_inte_filt_x [N]"  # a log without it predates the oracle: rerun the run


MAX_SEEDS = 1000
"""Most seeds per scenario of one comparison (the report uses 5)."""

def family(name: str) -> str:
    """The scenario family of a scenario name (the report's aggregation level)."""
    if name == "no_disturbance":
        return "no_disturbance"
    if re.fullmatch(r"wind_\d+", name):
        return "thesis_wind"
    if name.startswith("model_error"):
        return "model_error"
    if name.startswith("tether"):
        return "tether"
    if re.fullmatch(r"exp\d+", name):
        return "experiments"
    return name


def _has_oracle_columns(run_dir: Path) -> bool:
    try:
        with open(run_dir / "timeseries.csv") as f:
            return CHECK_COLUMN in f.readline()
    except OSError:
        return False


def write_estimates(path: Path, t: np.ndarray, estimates: dict[str, np.ndarray]) -> None:
    """``estimates.csv``: the time and each method's F_inte_hat [N] in B, one row a sample."""
    columns = ["t [s]"] + [f"{m} F_inte_hat_{axis} [N]" for m in estimates for axis in "xyz"]
    table = np.column_stack([t, *estimates.values()]) if estimates else np.asarray(t)[:, None]

    def write(f):
        f.write(",".join(columns) + "\n")
        for row in table:
            f.write(",".join(repr(float(v)) for v in row) + "\n")

    atomic_write(Path(path), write)


def replay_errors(run_dir: Path, methods: list[str], *, estimates: Path | None = None) -> dict:
    """{method: errors} of every method replayed on ``run_dir``'s log, and the run's own.

    Every method is built with what the run's scenario says the methods believe
    (:func:`hexsep.scenario.believed_model`: the estimator section, by default a stated
    mismatch), never the plant's parameters. Each method's entry: ``total``, ``separation``
    (RMSE totals [N]), ``separation_y`` (its body-y part, the wall normal), ``budget`` (lag,
    observer and remainder, :func:`hexsep.metrics.error_budget`, totals and y), ``same_as``
    (the earlier method its output equals within SAME_TOLERANCE, and why),
    ``identification`` (its status, for a method that identifies), ``cost_per_sample`` [s],
    ``bad_samples``, ``failure``; or ``error``. Also ``raw`` and ``observer`` totals, and
    ``clairvoyant`` (:func:`clairvoyant_entry`): every method of ``methods`` replayed again
    with the plant's exact model and noise, each one's figures, and the best of them on this
    run by total error (a reference for what model mismatch costs, never a ranked method).
    With ``estimates`` (a path), also writes every replayed method's F_inte_hat there
    (:func:`write_estimates`).
    """
    from hexsep.metrics import BUDGET_TERMS, error_budget, separation_metrics
    from hexsep.results import read_series
    from hexsep.scenario import LoadScenario, believed_model
    from hexsep.separation import make_estimator
    from hexsep.separation.phases import INTERACTION, phase_config
    from hexsep.separation.replay import (
        method_errors,
        replay_methods,
        same_outputs,
    )

    run_dir = Path(run_dir)
    scenario = LoadScenario(filename=run_dir / "scenario.yaml")
    series = read_series(run_dir / "timeseries.csv")
    metrics = separation_metrics(series)
    out = {"methods": {}, "raw": metrics["rmse_raw"]["total"],
           "observer": metrics.get("rmse_observer", {}).get("total"),
           "samples": metrics["rmse_raw"]["samples"]}
    model = believed_model(scenario)
    config = phase_config(scenario)
    runs = replay_methods(series, methods, seed=scenario.seed, config=config, model=model)
    interaction = np.asarray(series["phase"]) == INTERACTION
    has_budget = "F_dist_filt" in series and "F_inte_filt" in series

    def budget_of(F_inte_hat):
        if not has_budget:
            return None
        b = error_budget(series, F_inte_hat, interaction)
        return {**{k: {"total": b[k]["total"], "y": b[k]["y"]}
                   for k in ("total", *BUDGET_TERMS)}, "cross": b["cross"]}

    start = time.perf_counter()
    exact_model = believed_model(scenario, exact=True)
    if exact_model == model:
        exact = runs
    else:  # a method that reads no model would only repeat its believed replay
        exact = {m: runs[m] for m in methods if m in MODEL_FREE and m in runs}
        exact.update(replay_methods(series, [m for m in methods if m not in exact],
                                    seed=scenario.seed, config=config, model=exact_model))
    out[CLAIRVOYANT] = clairvoyant_entry(series, exact, methods, budget_of)
    out[CLAIRVOYANT]["replay_time"] = time.perf_counter() - start
    ok = {m: run.replay for m, run in runs.items() if run.replay is not None}
    order = [REFERENCE, *[m for m in methods if m != REFERENCE]]
    same = same_outputs(ok, interaction, order=order)
    if estimates is not None:
        write_estimates(estimates, series["t"], {m: run.replay.F_inte_hat
                                                 for m, run in runs.items()
                                                 if run.replay is not None})
    for method, run in runs.items():
        if run.replay is None:
            out["methods"][method] = {"error": run.error}
            continue
        errors = method_errors(series, run.replay.F_inte_hat)
        described = make_estimator(method, seed=scenario.seed, model=model).describe(
            run.replay.state.stream.method)
        ident = described.get("identification") if isinstance(described, dict) else None
        out["methods"][method] = {
            "total": errors["total"],
            "separation": errors.get("separation", {}).get("total"),
            "separation_y": errors.get("separation", {}).get("y"),
            "budget": budget_of(run.replay.F_inte_hat),
            "same_as": same.get(method),
            "identification": None if ident is None else {
                "status": ident.get("status"), "identified": ident.get("identified"),
                "force_residual_rms": ident.get("force_residual_rms")},
            "cost_per_sample": run.replay.cost_per_sample,
            "bad_samples": run.replay.state.stream.bad_samples,
            "failure": run.replay.state.failure,
        }
    return out


def best_by_total(figures: dict[str, dict], order: list[str]) -> str | None:
    """The method of ``order`` with the lowest finite ``total`` in ``figures`` (the first
    of ``order`` on a tie); None if none has one."""
    rows = [(figures[m]["total"], i, m) for i, m in enumerate(order)
            if m in figures and figures[m].get("total") is not None
            and math.isfinite(figures[m]["total"])]
    return min(rows)[2] if rows else None


def clairvoyant_entry(series: dict, exact: dict, methods: list[str],
                      budget_of: Callable) -> dict:
    """The clairvoyant reference of one run from ``exact`` ({method: MethodReplay}, every
    method replayed with the plant's exact model and noise).

    ``methods``: {method: its ``total``, ``separation``, ``separation_y`` [N], or ``error``};
    ``method``: the one with the lowest total error on this run (:func:`best_by_total`, an
    oracle choice: it is made with the truth), and its ``total``, ``separation``,
    ``separation_y`` and ``budget``; ``error`` if no method gave an estimate.
    """
    from hexsep.separation.replay import method_errors

    figures = {}
    for m in methods:
        run = exact.get(m)
        if run is None or run.replay is None:
            figures[m] = {"error": "not replayed" if run is None else run.error}
            continue
        errors = method_errors(series, run.replay.F_inte_hat)
        figures[m] = {"total": errors["total"],
                      "separation": errors.get("separation", {}).get("total"),
                      "separation_y": errors.get("separation", {}).get("y")}
    best = best_by_total(figures, methods)
    if best is None:
        return {"method": None, "methods": figures,
                "error": "no method gave an estimate with the exact model"}
    return {"method": best, **figures[best], "budget": budget_of(exact[best].replay.F_inte_hat),
            "methods": figures}


def run_case(key: str, out_root: str, *, name: str, seed: int, seed_index: int,
             methods: list[str], force: bool = False, duration: float | None = None,
             overrides: tuple[str, ...] = (), estimates: bool = False) -> dict:
    """One (scenario, seed): run (or reuse) it, then replay every method; never raises.

    With ``estimates``, the replayed estimates go to the run folder's ``estimates.csv``.
    """
    from hexsep.scenario import LoadScenario
    from hexsep.studies.runner import run_scenario
    from hexsep.studies.uncertain import uncertain_overrides

    drawn = uncertain_overrides(LoadScenario(name, overrides=list(overrides)), seed_index)
    overrides = [*overrides, *drawn, f"{{seed: {seed}}}"]
    if duration is not None:
        overrides.append(f"{{duration: {duration!r}}}")
    run_dir = Path(out_root) / name
    force = force or (run_dir.is_dir() and not _has_oracle_columns(run_dir))
    # The summary does not replay the methods: replay_errors below does, once (both replays
    # together were about 23 % of the benchmark's time).
    record = run_scenario(name, out_root, force=force, overrides=tuple(overrides), plots=False,
                          methods=False)
    record.pop("summary", None)
    record.update(key=key, name=name, seed=seed, seed_index=seed_index, drawn=drawn)
    if record["status"] in ("done", "skipped"):
        start = time.perf_counter()
        try:
            record.update(replay_errors(
                run_dir, methods, estimates=run_dir / ESTIMATES_FILE if estimates else None))
        except Exception as e:  # noqa: BLE001 - a benchmark reports every failure and goes on
            record.update(status="failed", error=f"replay: {type(e).__name__}: {e}",
                          traceback=traceback.format_exc())
        record["replay_time"] = time.perf_counter() - start
    return record


def aggregate(records: list[dict], methods: list[str]) -> dict:
    """Per scenario and per family: each method's errors as mean and 95 % interval over seeds.

    A family's value for one seed is the mean over its scenarios at that seed index.
    """
    from hexsep.metrics import BUDGET_TERMS

    ok = [r for r in records if r.get("status") in ("done", "skipped") and "methods" in r]
    scenarios: dict[str, dict] = {}
    for name in dict.fromkeys(r["name"] for r in ok):
        runs = [r for r in ok if r["name"] == name]
        entry = {"family": family(name), "seeds": [r["seed"] for r in runs],
                 "raw": mean_interval([r["raw"] for r in runs]),
                 "observer": mean_interval([r["observer"] for r in runs]), "methods": {}}
        for m in methods:
            values = [r["methods"].get(m, {}) for r in runs]
            budgets = [v.get("budget") or {} for v in values]
            same = [v.get("same_as") for v in values]
            entry["methods"][m] = {
                "total": mean_interval([v.get("total") for v in values]),
                "separation": mean_interval([v.get("separation") for v in values]),
                "separation_y": mean_interval([v.get("separation_y") for v in values]),
                "budget": {k: mean_interval([b.get(k, {}).get("total") for b in budgets])
                           for k in BUDGET_TERMS},
                "same_as_runs": sum(1 for x in same if x),
                "same_as": (same[0]["same_as"] if same and all(
                    x and x["same_as"] == same[0]["same_as"] for x in same) else None),
                "same_as_why": sorted({x["why"] for x in same if x and x.get("why")}),
                "identification": [(v.get("identification") or {}).get("status")
                                   for v in values if v.get("identification")],
                "cost_per_sample": mean_interval([v.get("cost_per_sample") for v in values]),
                "failures": sum(1 for v in values if v.get("failure") or "error" in v),
            }
        cl = [r.get(CLAIRVOYANT) or {} for r in runs]
        chosen = [c["method"] for c in cl if c.get("method")]
        entry[CLAIRVOYANT] = {
            "chosen": {m: chosen.count(m) for m in dict.fromkeys(chosen)},
            # every run replayed every method with the exact model (records written before
            # that hold one method's exact replay only)
            "every_method": all(set(methods) <= set(c.get("methods") or {}) for c in cl),
            **{k: mean_interval([c.get(k) for c in cl])
               for k in ("total", "separation", "separation_y")},
            "methods": {m: {k: mean_interval([(c.get("methods") or {}).get(m, {}).get(k)
                                              for c in cl])
                            for k in ("total", "separation", "separation_y")}
                        for m in methods}}
        scenarios[name] = entry
    families: dict[str, dict] = {}
    for fam in dict.fromkeys(e["family"] for e in scenarios.values()):
        names = [n for n, e in scenarios.items() if e["family"] == fam]
        seed_indices = sorted({r["seed_index"] for r in ok if r["name"] in names})

        def per_seed(get, names=names, seed_indices=seed_indices):
            values = []
            for i in seed_indices:
                got = [get(r) for r in ok if r["name"] in names and r["seed_index"] == i]
                got = [g for g in got if g is not None]
                if got:
                    values.append(float(np.mean(got)))
            return mean_interval(values)

        entry = {"scenarios": names, "observer": per_seed(lambda r: r["observer"]),
                 "methods": {}}
        for m in methods:
            entry["methods"][m] = {
                k: per_seed(lambda r, k=k, m=m: r["methods"].get(m, {}).get(k))
                for k in ("total", "separation")}
        families[fam] = entry
    return {"scenarios": scenarios, "families": families}


def ranking(aggregates: dict, methods: list[str]) -> list[dict]:
    """Methods by the mean over scenarios of their seed-mean total error, best first.

    ``default_eligible``: total error at most hover_baseline's (+ EQUAL_TOLERANCE) in every
    scenario. A method whose output equals another's in every run of every scenario
    (``same_as``) is that method computed another way: it gets no rank of its own
    (``rank`` None, ``same_as`` its reference) and is listed after the ranked ones.
    """
    scenarios = aggregates["scenarios"]
    rows = []
    for m in methods:
        totals = [e["methods"][m]["total"]["mean"] for e in scenarios.values()]
        if not totals or any(t is None for t in totals):
            rows.append({"method": m, "mean_total": None, "default_eligible": False,
                         "worse_than_baseline": [], "same_as": None, "same_as_runs": 0})
            continue
        worse = [n for n, e in scenarios.items()
                 if REFERENCE in e["methods"]
                 and e["methods"][m]["total"]["mean"]
                 > e["methods"][REFERENCE]["total"]["mean"] + EQUAL_TOLERANCE]
        refs = {e["methods"][m].get("same_as") for e in scenarios.values()}
        same_as = refs.pop() if len(refs) == 1 else None
        same_runs = sum(e["methods"][m].get("same_as_runs", 0) for e in scenarios.values())
        rows.append({"method": m, "mean_total": float(np.mean(totals)),
                     "default_eligible": not worse and REFERENCE in methods,
                     "worse_than_baseline": worse, "same_as": same_as,
                     "same_as_runs": same_runs})
    rows = sorted(rows, key=lambda r: (r["same_as"] is not None, r["mean_total"] is None,
                                       r["mean_total"] or 0.0))
    rank = 0
    for r in rows:
        if r["same_as"] is None and r["mean_total"] is not None:
            rank += 1
            r["rank"] = rank
        else:
            r["rank"] = None
    return rows


def collect(
    scenarios: list[str], out_dir: str | Path, *, seeds: int = 5,
    methods: list[str] | None = None, jobs: int = 2, executor: str = "local",
    scheduler: str | None = None, force: bool = False, duration: float | None = None,
    on_record: Callable[[dict], None] | None = None, overrides: tuple[str, ...] = (),
) -> dict:
    """Runs every (scenario, seed) into ``out_dir/runs`` and aggregates; returns the result
    (the compare.json content, without ``figures``).

    An unknown scenario or method is a ConfigError. ``overrides`` (YAML snippets) apply to
    every run, before the seed and ``duration``.
    """
    from hexsep.scenario import LoadScenario, ScenarioNames
    from hexsep.separation import ESTIMATORS
    from hexsep.studies.runner import check_run_options, dask_futures, local_futures

    methods = (list(methods) if methods
               else sorted(m for m in ESTIMATORS if m not in FOLDED))
    unknown = [m for m in methods if m not in ESTIMATORS]
    if unknown:
        raise ConfigError(f"unknown method(s) {', '.join(unknown)}; known: "
                          f"{', '.join(sorted(ESTIMATORS))}")
    if not (isinstance(seeds, int) and 1 <= seeds <= MAX_SEEDS):
        raise ConfigError(f"seeds must be an integer in [1, {MAX_SEEDS}], got {seeds!r}")
    check_run_options(jobs=jobs, executor=executor, duration=duration)
    if not scenarios or len(set(scenarios)) != len(scenarios):
        raise ConfigError(f"scenarios must be a non-empty list without repeats, got {scenarios}")
    known = set(ScenarioNames())
    bad = [n for n in scenarios if n not in known]
    if bad:
        raise ConfigError(f"unknown scenario(s) {', '.join(bad)}; known: "
                          f"{', '.join(sorted(known))}")
    from hexsep.validation import check_reaches_interaction

    for name in scenarios:  # a study over the interaction: refuse a run that cannot reach it
        with_duration = [*overrides] + ([f"{{duration: {duration!r}}}"] if duration else [])
        check_reaches_interaction(LoadScenario(name, overrides=with_duration), "duration")
    out_dir = Path(out_dir)
    shown = timeseries_run(list(scenarios))
    calls = []
    for name in scenarios:
        base = LoadScenario(name).seed
        for i in range(seeds):
            calls.append(((f"{name}/s{i}", str(out_dir / "runs" / f"s{i}")),
                          {"name": name, "seed": base + i, "seed_index": i,
                           "methods": methods, "force": force, "duration": duration,
                           "overrides": tuple(overrides),
                           "estimates": name == shown and i == 0}))
    start = time.perf_counter()
    futures = (local_futures(jobs, calls, run_case) if executor == "local"
               else dask_futures(scheduler, jobs, calls, run_case))
    records = {}
    for key, future in futures:
        try:
            record = future.result()
        except Exception as e:  # noqa: BLE001 - a lost worker fails its case only
            name, index = key.split("/s")
            record = {"key": key, "name": name, "seed_index": int(index), "status": "failed",
                      "wall_time": 0.0, "error": f"worker lost: {type(e).__name__}: {e}"}
        records[key] = record
        if on_record is not None:
            on_record(record)
    wall = time.perf_counter() - start
    ordered = [records[args[0]] for args, _ in calls]
    aggregates = aggregate(ordered, methods)
    return {
        # "scenarios" becomes the per-scenario aggregates below; "available" keeps the list
        "scenarios": list(scenarios), "available": list(scenarios), "seeds": seeds,
        "methods": methods, "jobs": jobs,
        "executor": executor, "duration": duration, "overrides": list(overrides),
        "wall_time": wall, "load_average": _load(),
        "cpu_count": os.cpu_count(), "records": ordered, **aggregates,
        "ranking": ranking(aggregates, methods),
    }


def write_outputs(out_dir: str | Path, result: dict, *, figures: bool = True) -> None:
    """Writes ``figures/`` (with ``figures``; their paths go into ``result``), compare.json
    and REPORT.md into ``out_dir``."""
    from hexsep.studies.compare.report import render

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if figures:
        from hexsep.studies.compare.figures import write_figures

        result["figures"] = write_figures(result, out_dir)
    write_text(out_dir / "compare.json", json.dumps(jsonable(result), indent=1) + "\n")
    write_text(out_dir / "REPORT.md", render(result))


def run_compare(
    scenarios: list[str], out_dir: str | Path, *, seeds: int = 5,
    methods: list[str] | None = None, jobs: int = 2, executor: str = "local",
    scheduler: str | None = None, force: bool = False, duration: float | None = None,
    on_record: Callable[[dict], None] | None = None, figures: bool = True,
    overrides: tuple[str, ...] = (),
) -> dict:
    """Runs the benchmark into ``out_dir`` (:func:`collect`), writes its figures,
    compare.json and REPORT.md (:func:`write_outputs`); returns the compare.json content."""
    result = collect(scenarios, out_dir, seeds=seeds, methods=methods, jobs=jobs,
                     executor=executor, scheduler=scheduler, force=force, duration=duration,
                     on_record=on_record, overrides=overrides)
    write_outputs(out_dir, result, figures=figures)
    return result


def rebuild_report(out_dir: str | Path, *, figures: bool = True) -> dict:
    """Recomputes the aggregates, ranking, figures and REPORT.md from ``out_dir/compare.json``
    (its records) and the run folders, without running anything; returns the new content."""
    out_dir = Path(out_dir)
    result = json.loads((out_dir / "compare.json").read_text())
    aggregates = aggregate(result["records"], result["methods"])
    result.update(aggregates, ranking=ranking(aggregates, result["methods"]))
    write_outputs(out_dir, result, figures=figures)
    return result


def _load() -> list[float] | None:
    try:
        return [float(x) for x in os.getloadavg()]
    except OSError:
        return None


def describe_case(record: dict) -> str:
    """One line about a finished case, for the command's log."""
    head = f"{record['key']}: {record['status']} in {record.get('wall_time', 0.0):.1f} s"
    if record["status"] not in ("done", "skipped"):
        return f"{head}: {record.get('error', '')}"
    totals = [(v["total"], m) for m, v in record.get("methods", {}).items()
              if v.get("total") is not None and math.isfinite(v["total"])]
    if not totals:
        return head
    best = min(totals)
    return f"{head}; best total {best[1]} {best[0]:.3f} N"
