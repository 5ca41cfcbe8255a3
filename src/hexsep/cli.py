"""Command line: ``hexsep simulate``, ``hexsep sweep``, ``hexsep compare``, ``hexsep bench``,
``hexsep separate``, ``hexsep to-bag``."""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
from pathlib import Path

from hexsep.errors import ConfigError
from hexsep.outputs import (
    check_new_path,
    check_output_dir,
    check_output_file,
    claimed_dir,
    describe_os_error,
    output_lock,
    staged_dir,
    staged_entry,
)


def _add_simulate(sub) -> None:
    p = sub.add_parser("simulate", help="run one scenario in closed loop and write its results")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--scenario", help="scenario name (default wind_45)")
    group.add_argument("--scenario-file", type=Path, help="a scenario YAML file")
    p.add_argument("--set", action="append", default=[], metavar="YAML",
                   help="override, e.g. '{wind: {angle_deg: 30}}' (repeatable)")
    p.add_argument("--duration", type=float, help="simulated seconds (default: whole trajectory)")
    p.add_argument("--out", type=Path, help="output folder (default results/<scenario>)")
    p.add_argument("--meshcat", action="store_true", help="serve Meshcat live, at real time")
    p.add_argument("--record", type=Path,
                   help="Meshcat replay HTML file (default <out>/recording.html)")
    p.add_argument("--no-record", action="store_true", help="do not write a Meshcat recording")
    p.add_argument("--no-plots", action="store_true", help="do not write PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--bag", type=Path, help="also write the run as a ROS 2 bag (hexsep to-bag)")


def _simulate(args) -> int:
    from hexsep.scenario import LoadScenario

    overrides = list(args.set)
    if args.duration is not None:
        from hexsep.validation import MAX_DURATION

        if not 0 < args.duration <= MAX_DURATION:
            raise ConfigError(f"--duration must be > 0 and at most {MAX_DURATION:g} [s] "
                              f"(default: the whole trajectory), got {args.duration:g}")
        overrides.append(f"{{duration: {args.duration!r}}}")
    scenario = LoadScenario(args.scenario, filename=args.scenario_file, overrides=overrides)
    out = args.out or Path("results") / scenario.name
    record = None if args.no_record else (args.record or out / "recording.html")
    inputs = [args.scenario_file]
    check_output_dir(out, "--out", inputs=inputs)
    if record is not None:
        if os.path.abspath(record) == os.path.abspath(out):
            raise ConfigError(f"--record {record}: the same path as --out; name a file such "
                              "as recording.html")
        check_output_file(record, "--record", inputs=inputs)
    if args.bag is not None:
        check_new_path(args.bag, "--bag", others=[("--out", out), ("--record", record),
                                                  ("--scenario-file", args.scenario_file)])
    with output_lock(out):
        return _run_simulation(args, scenario, out, record)


def _write_bag_staged(series: dict, bag: Path) -> Path:
    """The run as a bag at ``bag``: written under its own name in a temporary folder beside
    it (so its data file is ``<bag>.db3``), renamed in at the end (none on failure)."""
    from hexsep.logs import write_run_bag

    with output_lock(bag), staged_entry(bag) as tmp:
        write_run_bag(series, tmp)
    return bag


def _role(summary: dict, name: str) -> str:
    """What ``name`` is in this run: the reference, the scenario's in-loop method, the
    project's default ('' for none of them)."""
    roles = []
    if name == "hover_baseline":
        roles.append("the no-ICA reference")
    if name == summary["separation"]["method"]:
        roles.append("in the loop: this scenario's separation.method")
    if name == summary.get("default_method"):
        roles.append("the project's default method")
    return "; ".join(roles)


def headline_lines(summary: dict) -> list[str]:
    """The state-3 RMSE of the raw observer, of the scenario's in-loop method and of the
    project's default method (replayed on the run) side by side."""
    m, loop = summary["metrics"], summary["separation"]["method"]
    default = summary.get("default_method")
    lines = ["RMSE over state-3 (total error against the true contact force F_inte):",
             f"  raw observer F_obse (nothing separated): {m['rmse_raw']['total']:.3f} N",
             f"  {loop}, this scenario's in-loop method: {m['rmse_separated']['total']:.3f} N"
             + (" (also the project's default method)" if loop == default else "")]
    entry = summary.get("methods", {}).get(default)
    if default is not None and default != loop:
        figure = (f"{entry['total']:.3f} N (replayed on this run's samples)"
                  if entry and "total" in entry else
                  "not replayed (see the methods below)" if not entry else entry["error"])
        lines.append(f"  {default}, the project's default method (the loop's method where a "
                     f"scenario names none): {figure}")
    return lines


def method_lines(summary: dict) -> list[str]:
    """The replayed methods, grouped: those with their own output (their figure), those whose
    output equals another's (named), those with nothing to work with in the scenario, those
    folded into another. Each says its role and an identification that refused its model."""
    from hexsep.separation.replay import SAME_TOLERANCE
    from hexsep.studies.compare.definitions import FOLDED

    methods = summary.get("methods") or {}
    if not methods:
        return []
    first = ["hover_baseline", summary.get("default_method"), summary["separation"]["method"]]
    names = list(dict.fromkeys([n for n in first if n in methods] + list(methods)))
    own, same, inapplicable, folded = [], [], [], []
    for name in names:
        e = methods[name]
        notes = [r for r in [_role(summary, name)] if r]
        status = (e.get("identification") or {}).get("status")
        if status and status != "identified":
            notes.append(f"its identification: {status}")
        if e.get("failure"):
            notes.append(f"not applied: {e['failure']}")
        tail = f" ({'; '.join(notes)})" if notes else ""
        if name in FOLDED:
            figure = f"{e['total']:.3f} N, " if "total" in e else ""
            folded.append(f"  {name}: folded into {FOLDED[name]} ({figure}an alias of it, not "
                          f"a method of its own){tail}")
        elif e.get("not_applicable"):
            same_as = e.get("same_as")
            also = f"; its output is {same_as['same_as']}'s" if same_as else ""
            inapplicable.append(f"  {name}: {e['not_applicable']}{also}{tail}")
        elif "total" not in e:
            own.append(f"  {name}: failed: {e.get('error', '')}{tail}")
        elif e.get("same_as"):
            ref = e["same_as"]
            same.append(f"  {name} = {ref['same_as']} ({e['total']:.3f} N): "
                        f"{ref['why']}{tail}")
        else:
            own.append(f"  {name}: {e['total']:.3f} N{tail}")
    lines = ["total RMSE over state-3 of every method, replayed on this run:", *own]
    if same:
        lines += ["the same output as another method, sample by sample (within "
                  f"{SAME_TOLERANCE:.0e} N; counted once):".replace("e-0", "e-"), *same]
    if inapplicable:
        lines += ["not applicable here (nothing to work with in this scenario; the figure is "
                  "in summary.json):", *inapplicable]
    if folded:
        lines += ["folded into another method:", *folded]
    return lines


def _run_simulation(args, scenario, out: Path, record: Path | None) -> int:
    from hexsep.simulate import Simulate, SimulationDiverged, SimulationInterrupted

    meshcat = None
    if args.meshcat:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
        print(f"Meshcat: {meshcat.web_url()}")
    try:
        result = Simulate(
            scenario, out_dir=out, meshcat=meshcat, record=record, progress=not args.quiet,
            plots=not args.no_plots, realtime_rate=1.0 if args.meshcat else 0.0,
        )
    except SimulationDiverged as e:
        print(f"error: {e}; partial results in {out}", file=sys.stderr)
        return 3
    except SimulationInterrupted as e:
        print(str(e), file=sys.stderr)
        return 130
    if args.bag is not None:
        result.files.append(_write_bag_staged(result.series, args.bag))
    s = result.summary
    print(f"wrote {len(result.files)} files under {out}:")
    for f in result.files:
        print(f"  {f}")
    m = s["metrics"]
    if s["separation_phases"]["interaction_start"] is None:
        starts = s["trajectory_phases"]
        print(f"no separation figures: the run stopped at t = {s['simulated_time']:.1f} s, before "
              f"the separation's interaction phase (state 3, from about the sinus 2 start at "
              f"{starts['sinus2']:.1f} s); give a --duration beyond it, or none")
    else:
        for line in headline_lines(s):
            print(line)
    if "rmse_observer" in m and s["separation_phases"]["interaction_start"] is not None:
        print(f"observer's lag (F_inte_filt vs F_inte): "
              f"{m['rmse_observer']['total']:.3f} N; F_inte_hat vs F_inte_filt: "
              f"{m['rmse_separation']['total']:.3f} N")
    if "budget" in m and s["separation_phases"]["interaction_start"] is not None:
        b = m["budget"]
        print(f"error budget (RMS): lag {b['lag']['total']:.3f}, observer's own "
              f"{b['observer']['total']:.3f}, remainder {b['remainder']['total']:.3f} N "
              f"(total {b['total']['total']:.3f} N)")
    fc = s.get("force_control")
    if fc and fc["samples"]:
        print(f"push on the wall, feedback {fc['feedback']}: error RMS "
              f"{fc['push_error_rms']:.3f} N, peak {fc['push_error_peak']:.3f} N, "
              f"contact losses {fc['contact_losses']}")
    if s["separation"]["failure"]:
        print(f"separation not applied: {s['separation']['failure']}")
    for line in method_lines(s):
        print(line)
    print(f"real-time factor: {s['real_time_factor']:.2f} "
          f"({s['simulated_time']:.1f} sim s in {s['wall_time']:.1f} wall s)")
    return 0


def _add_sweep(sub) -> None:
    p = sub.add_parser("sweep", help="run many scenarios in parallel; write figures and REPORT.md")
    p.add_argument("--scenarios", nargs="+", metavar="NAME",
                   help="scenario names (default: every scenario in scenarios/)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--out", type=Path, default=Path("results") / "sweep",
                   help="output folder (default results/sweep)")
    p.add_argument("--force", action="store_true", help="rerun scenarios already done")
    p.add_argument("--duration", type=float, help="simulated seconds of every run")
    p.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local process pool (default) or a Dask cluster")
    p.add_argument("--scheduler", metavar="HOST:PORT",
                   help="Dask scheduler address (default: a loopback LocalCluster)")
    p.add_argument("--no-plots", action="store_true", help="no per-run PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _sweep(args) -> int:
    from tqdm import tqdm

    from hexsep.scenario import ScenarioNames
    from hexsep.studies.sweep.run import SweepInterrupted, describe, run_sweep

    names = args.scenarios or ScenarioNames()
    known = set(ScenarioNames())
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ConfigError(f"unknown scenario(s) {', '.join(unknown)}; "
                          f"known: {', '.join(sorted(known))}")
    if args.scheduler and args.executor != "dask":
        raise ConfigError("--scheduler needs --executor dask")
    _claim_folder(args.out)
    try:
        with output_lock(args.out), claimed_dir(args.out), tqdm(
                total=len(names), unit="run", disable=args.quiet) as bar:
            def finished(record):
                bar.write(describe(record))
                bar.update()

            records = run_sweep(names, args.out, jobs=args.jobs, force=args.force,
                                duration=args.duration, executor=args.executor,
                                scheduler=args.scheduler, plots=not args.no_plots,
                                on_record=finished)
    except SweepInterrupted as e:
        print(str(e), file=sys.stderr)
        return 130
    bad = [r for r in records if r["status"] in ("failed", "diverged")]
    print(f"wrote {args.out / 'REPORT.md'}; {len(records) - len(bad)} of {len(records)} "
          f"scenarios finished")
    _report_failures([(r["name"], r["status"], r.get("error", "")) for r in bad])
    return 1 if bad else 0


def _report_failures(failed: list[tuple[str, str, str]]) -> None:
    """One line per run that did not finish (which, and why) on stderr."""
    for name, status, error in failed:
        print(f"{name}: {status}: {' '.join(str(error).split())[:300]}", file=sys.stderr)


def _claim_folder(out: Path) -> None:
    """Checks a study's output folder (see hexsep.outputs); writes nothing."""
    check_output_dir(out, "--out")


def _add_separate(sub) -> None:
    p = sub.add_parser("separate", help="separate a flight log (CSV, ROS bag or PX4 ULog)")
    p.add_argument("log", type=Path,
                   help="a CSV file, a ROS 2 bag folder / ROS 1 .bag, or a PX4 .ulg")
    p.add_argument("--format", choices=["csv", "rosbag", "ulog"], help="default: from the name")
    p.add_argument("--method", action="extend", nargs="+", metavar="NAME",
                   help="separation method(s) (default: all, thesis first)")
    p.add_argument("--phases", default="auto", metavar="auto|T_HOVER,T_CALIB,T_INTERACT",
                   help="phase start times [s], or auto: the loop's contact trigger")
    p.add_argument("--map", action="append", default=[], metavar="FIELD=SOURCE",
                   help="column (CSV) or topic (bag) of a field (repeatable; docs/logs.md)")
    p.add_argument("--out", type=Path, help="output folder (default results/separate/<log>)")
    from hexsep.separation.phases import SAMPLE_PERIOD

    p.add_argument("--sample-period", type=float, default=SAMPLE_PERIOD,
                   help=f"T_s [s] (default {SAMPLE_PERIOD:g})")
    p.add_argument("--seed", type=int, default=0, help="FastICA seed (default 0)")
    p.add_argument("--hover-start", type=float, help="auto: hover from this time [s]")
    p.add_argument("--calibration-duration", type=float, default=15.0,
                   help="auto: calibration length [s] (default 15)")
    p.add_argument("--contact-threshold", type=float, default=1.0,
                   help="auto: contact when |F_y - hover mean| exceeds this [N] (default 1)")
    p.add_argument("--max-gap", type=float, default=0.5,
                   help="longest gap between two samples of a signal [s] (default 0.5)")
    p.add_argument("--delimiter", metavar="CHAR",
                   help="CSV: cell separator: ',' (default), ';', tab, '|', space")
    p.add_argument("--decimal", default=".", choices=[".", ","],
                   help="CSV: decimal mark (default '.'; ',' needs another --delimiter)")
    p.add_argument("--time-unit", choices=["s", "ms", "us", "ns"],
                   help="CSV: unit of the time column when its header gives none")
    p.add_argument("--sort", action="store_true",
                   help="put samples out of time order in order (repeated times dropped, "
                        "counted) instead of refusing the log")
    p.add_argument("--frame", choices=["flu", "frd"], default="flu",
                   help="body frame of the log's forces, torques, body velocities "
                        "(default flu, hexsep's; frd: PX4's)")
    p.add_argument("--world", choices=["enu", "ned"], default="enu",
                   help="world frame of the log's pose (default enu, hexsep's; ned: PX4's)")
    p.add_argument("--set", action="append", default=[], metavar="YAML",
                   help="what the methods believe about the vehicle, e.g. '{estimator: {p_BE: "
                        "[0, 0.8, 0]}}' (the estimator section; repeatable, later ones win)")
    p.add_argument("--scenario-file", type=Path,
                   help="a scenario YAML file: the methods believe its estimator section, as "
                        "in the loop")
    p.add_argument("--bag-out", action="store_true",
                   help="bag input: also write separated_bag/ with WrenchStamped estimates")
    p.add_argument("--no-plots", action="store_true", help="do not write PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _separate(args) -> int:
    from hexsep.logs import separate_log
    from hexsep.logs.fields import COLUMN_FIELDS, TOPIC_FIELDS, parse_map
    from hexsep.logs.geometry import log_believed_model
    from hexsep.logs.ulog_log import ULOG_FIELDS

    mapping = parse_map(args.map, {**COLUMN_FIELDS, **TOPIC_FIELDS, **ULOG_FIELDS})
    out = args.out or Path("results") / "separate" / (args.log.stem or args.log.name)
    model = log_believed_model(args.set, args.scenario_file)
    result = separate_log(
        args.log, out=out, format=args.format, methods=args.method, phases=args.phases,
        mapping=mapping, sample_period=args.sample_period, seed=args.seed,
        hover_start=args.hover_start, calibration_duration=args.calibration_duration,
        contact_threshold=args.contact_threshold, max_gap=args.max_gap,
        write_bag=args.bag_out, plots=not args.no_plots, progress=not args.quiet,
        delimiter=args.delimiter, decimal=args.decimal, time_unit=args.time_unit,
        sort=args.sort, frame=args.frame, world=args.world, model=model)
    s = result.summary
    p = s["phases"]
    wrench = s["signals"]["F_obse"]
    if s["t_start"] - wrench["first"] > args.max_gap or wrench["last"] - s["t_end"] > args.max_gap:
        late = [n for n, v in s["signals"].items()
                if v["first"] > wrench["first"] + args.max_gap
                or v["last"] < wrench["last"] - args.max_gap]
        print(f"note: the signals overlap over [{s['t_start']:.2f}, {s['t_end']:.2f}] s of the "
              f"observed wrench's [{wrench['first']:.2f}, {wrench['last']:.2f}] s (shortened by "
              f"{', '.join(late)}; --map FIELD=- leaves a signal out)")
    for note in s["notes"]:
        print(f"note: {note}")
    print(f"{s['samples']} samples at {s['sample_period'] * 1e3:.0f} ms; hover from "
          f"{p['hover_start']:.2f} s, calibration {p['calibration_start']:.2f} s, interaction "
          f"{p['interaction_start']:.2f} s ({p['source']})")
    for method, m in s["methods"].items():
        if m["error"]:
            print(f"  {method}: not fitted ({m['error']})")
        elif m["rmse"] is not None:
            print(f"  {method}: RMSE over interaction {m['rmse']['total']:.3f} N")
    if s["metrics"] is not None:
        print(f"  raw observer: RMSE over interaction {s['metrics']['rmse_raw']['total']:.3f} N")
    print(f"wrote {len(result.files)} files under {out}")
    return 0


def _add_bench(sub) -> None:
    from hexsep.studies.bench.run import DEFAULT_SCENARIO, QUICK_DURATION, QUICK_SWEEP_DURATION

    p = sub.add_parser("bench", help="speed benchmark of the closed loop; prints the figures "
                       "and writes bench.json", description="Simulation-speed benchmark of the "
                       "closed loop.")
    p.add_argument("--out", type=Path, default=Path("bench.json"),
                   help="JSON file of the figures (default bench.json)")
    p.add_argument("--quick", action="store_true",
                   help=f"short runs ({QUICK_DURATION:g} sim s, two sweep runs of "
                        f"{QUICK_SWEEP_DURATION:g} sim s): a smoke test, not figures")
    p.add_argument("--scenario", default=DEFAULT_SCENARIO,
                   help=f"scenario to time (default {DEFAULT_SCENARIO})")
    p.add_argument("--fit-repeats", type=int, default=5, help="separation fit repeats")
    p.add_argument("--set", action="append", default=[], metavar="YAML",
                   help="scenario override for the timed run and the floor, e.g. "
                        "'{plant: {time_step: 0.001}}' (repeatable; not the sweep)")
    p.add_argument("--no-sweep", action="store_true", help="skip the sweep throughput")
    p.add_argument("--no-compare", action="store_true",
                   help="skip the default-vs-TAMSI real-time factors")
    p.add_argument("--baseline", metavar="REF",
                   help="also time the benchmark (hexsep compare, default set, one seed) with "
                        "this git ref or checkout folder and with this code, alternately")


def _bench(args) -> int:
    from hexsep.scenario import LoadScenario
    from hexsep.studies.bench.report import render
    from hexsep.studies.bench.run import MAX_FIT_REPEATS, run_bench

    # Refuse a bad scenario, option, output or baseline before timing anything (exit 2).
    if not 1 <= args.fit_repeats <= MAX_FIT_REPEATS:
        raise ConfigError(f"--fit-repeats {args.fit_repeats}: allowed: 1 to {MAX_FIT_REPEATS}")
    LoadScenario(args.scenario, overrides=list(args.set))
    if args.baseline is not None:
        from hexsep.studies.bench.versions import check_baseline

        check_baseline(args.baseline)
    check_output_file(args.out, "--out")
    with output_lock(args.out):
        figures = run_bench(args.out, quick=args.quick, scenario=args.scenario,
                            fit_repeats=args.fit_repeats, overrides=tuple(args.set),
                            sweep=not args.no_sweep, compare=not args.no_compare,
                            baseline=args.baseline)
    print(render(figures))
    print(f"wrote {args.out}")
    return 0


def _add_to_bag(sub) -> None:
    p = sub.add_parser("to-bag", help="write a run's timeseries.csv as a ROS 2 bag")
    p.add_argument("run_dir", type=Path, help="a run folder (with timeseries.csv)")
    p.add_argument("bag", type=Path, help="the bag folder to create")


def _to_bag(args) -> int:
    import numpy as np

    from hexsep.results import read_series

    csv = args.run_dir / "timeseries.csv"
    if not csv.is_file():
        raise ConfigError(f"run_dir {args.run_dir}: no timeseries.csv in it")
    check_new_path(args.bag, "bag", others=[("run_dir", args.run_dir)])
    try:
        series = read_series(csv)
    except (ValueError, OSError, KeyError) as e:
        raise ConfigError(f"run_dir {args.run_dir}: timeseries.csv cannot be read as a run's "
                          f"time series ({' '.join(str(e).split())})") from None
    missing = [k for k in ("t", "F_obse", "tau_obse", "F_inte", "rotor_speeds", "p_WB",
                           "rpy_WB", "F_inte_hat") if k not in series]
    if missing or len(np.atleast_1d(series.get("t", []))) < 1:
        raise ConfigError(f"run_dir {args.run_dir}: timeseries.csv lacks the columns "
                          f"{', '.join(missing) or 't'}; it is not a hexsep run's time series")
    print(f"wrote {_write_bag_staged(series, args.bag)}")
    return 0


def _add_compare(sub) -> None:
    p = sub.add_parser("compare", help="benchmark every separation method over seeds; "
                       "write REPORT.md, compare.json and figures")
    p.add_argument("--scenarios", nargs="+", metavar="NAME",
                   help="scenario names (default: hexsep.studies.compare.run.DEFAULT_SCENARIOS)")
    p.add_argument("--seeds", type=int, default=5, help="seeds per scenario (default 5)")
    p.add_argument("--methods", nargs="+", metavar="NAME",
                   help="separation methods (default: every registered one)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local process pool (default) or a Dask cluster")
    p.add_argument("--scheduler", metavar="HOST:PORT",
                   help="Dask scheduler address (default: a loopback LocalCluster)")
    p.add_argument("--out", type=Path, default=Path("results") / "compare",
                   help="output folder (default results/compare)")
    p.add_argument("--force", action="store_true", help="rerun runs already done")
    p.add_argument("--duration", type=float, help="simulated seconds of every run")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--closed-loop", action="store_true",
                   help="force control instead: feedback source x feed-forward x scenario, "
                        "push-force errors (docs/force_control.md; default out "
                        "results/force_compare)")


def _compare_closed_loop(args) -> int:
    from tqdm import tqdm

    from hexsep.studies.force_control.run import DEFAULT_METHODS, run_force_comparison
    from hexsep.studies.sweep.run import describe

    out = args.out if args.out != Path("results") / "compare" else (
        Path("results") / "force_compare")
    _claim_folder(out)
    with output_lock(out), claimed_dir(out), tqdm(unit="run", disable=args.quiet) as bar:
        def finished(record):
            bar.write(describe(record))
            bar.update()

        result = run_force_comparison(
            args.scenarios, out, seeds=args.seeds, methods=args.methods or list(DEFAULT_METHODS),
            jobs=args.jobs, executor=args.executor, scheduler=args.scheduler, force=args.force,
            duration=args.duration, on_record=finished)
    for t in result["targets"]:
        print(f"{t['scenario']}: best separated {t['best_separated']} {t['best']:.3f} N, "
              f"truth {t['truth']:.3f} N, raw {t['raw']:.3f} N: "
              f"{'met' if t['met'] else 'not met'}")
    print(f"wrote {out / 'REPORT.md'} and force_compare.json")
    _report_failures([(f"{f['scenario']}/{f['variant']}/seed {f['seed']}", f["status"],
                       f["error"] or "no force-control figures") for f in result["failures"]])
    return 1 if result["failures"] else 0


def _compare(args) -> int:
    from tqdm import tqdm

    from hexsep.studies.compare.run import DEFAULT_SCENARIOS, describe_case, run_compare

    if args.scheduler and args.executor != "dask":
        raise ConfigError("--scheduler needs --executor dask")
    from hexsep.studies.compare.run import MAX_SEEDS

    if not 1 <= args.seeds <= MAX_SEEDS:
        raise ConfigError(f"--seeds {args.seeds}: allowed: 1 to {MAX_SEEDS}")
    if args.duration is not None:
        from hexsep.studies.runner import check_run_options

        check_run_options(jobs=args.jobs, executor=args.executor, duration=args.duration)
    if args.duration is not None:  # the study's figures are over the interaction
        from hexsep.scenario import LoadScenario, ScenarioNames
        from hexsep.validation import check_reaches_interaction

        known = set(ScenarioNames())
        for name in args.scenarios or DEFAULT_SCENARIOS:
            if name in known:
                check_reaches_interaction(LoadScenario(
                    name, overrides=[f"{{duration: {args.duration!r}}}"]), "duration")
    if args.closed_loop:
        return _compare_closed_loop(args)
    scenarios = args.scenarios or DEFAULT_SCENARIOS
    _claim_folder(args.out)
    with output_lock(args.out), claimed_dir(args.out), tqdm(unit="run",
                                                            disable=args.quiet) as bar:
        def finished(record):
            bar.write(describe_case(record))
            bar.update()

        result = run_compare(scenarios, args.out, seeds=args.seeds, methods=args.methods,
                             jobs=args.jobs, executor=args.executor, scheduler=args.scheduler,
                             force=args.force, duration=args.duration, on_record=finished)
    bad = [r for r in result["records"] if r["status"] not in ("done", "skipped")]
    print(f"wrote {args.out / 'REPORT.md'} and compare.json; {len(result['records']) - len(bad)}"
          f" of {len(result['records'])} runs finished in {result['wall_time']:.0f} s")
    _report_failures([(r["key"], r["status"], r.get("error", "")) for r in bad])
    return 1 if bad else 0


def _add_experiments(sub) -> None:
    p = sub.add_parser("experiments", help="the thesis's experiments exp1..exp5: Fig. 5.6's "
                       "analogue, every method, each effect's cost; REPORT.md and figures")
    p.add_argument("--seeds", type=int, default=3, help="seeds per scenario (default 3)")
    p.add_argument("--methods", nargs="+", metavar="NAME",
                   help="separation methods (default: every registered one)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--out", type=Path, default=Path("results") / "experiments",
                   help="runs and results (default results/experiments)")
    p.add_argument("--report", type=Path, metavar="DIR",
                   help="also write REPORT.md, experiments.json and figures here")
    p.add_argument("--no-effects", action="store_true", help="skip the one-effect runs")
    p.add_argument("--force", action="store_true", help="rerun runs already done")
    p.add_argument("--duration", type=float, help="simulated seconds of every run")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _experiments(args) -> int:
    import json
    import shutil

    from tqdm import tqdm

    from hexsep.studies.compare.run import describe_case
    from hexsep.studies.experiments.report import findings
    from hexsep.studies.experiments.run import check_options, run_experiments, write_outputs

    check_options(seeds=args.seeds, methods=args.methods, jobs=args.jobs,
                  duration=args.duration)
    report = args.report
    if report is not None and os.path.abspath(report) == os.path.abspath(args.out):
        report = None  # REPORT.md and experiments.json are written into --out anyway
    check_output_dir(args.out, "--out")
    if report is not None:
        check_new_path_apart(report, "--report", "--out", args.out)
        check_output_dir(report, "--report")
    with contextlib.ExitStack() as held:
        held.enter_context(output_lock(args.out))
        if report is not None:
            held.enter_context(output_lock(report))
        held.enter_context(claimed_dir(args.out))
        bar = held.enter_context(tqdm(unit="run", disable=args.quiet))

        def finished(record):
            bar.write(describe_case(record))
            bar.update()

        result = run_experiments(args.out, seeds=args.seeds, methods=args.methods,
                                 jobs=args.jobs, effects=not args.no_effects,
                                 duration=args.duration, force=args.force, on_record=finished)
        if report is not None:
            with staged_dir(report) as tmp:
                shutil.copy(args.out / "experiments.json", tmp / "experiments.json")
                write_outputs(tmp, json.loads((args.out / "experiments.json").read_text()))
    for f in findings(result):
        print(f"{f['name']}: {f['verdict']} ({f['numbers']})")
    print(f"wrote {(report or args.out) / 'REPORT.md'}")
    failed = result.get("failed") or []
    _report_failures([(r["key"], r["status"], r.get("error", "")) for r in failed])
    return 1 if failed else 0


def check_new_path_apart(path: Path, what: str, other_name: str, other: Path) -> None:
    """ConfigError when ``path`` lies inside ``other`` or holds it."""
    a, b = Path(os.path.abspath(path)), Path(os.path.abspath(other))
    if a in b.parents or b in a.parents:
        raise ConfigError(f"{what} {path}: inside or around {other_name} {other}; choose a "
                          f"folder apart from it (or {other_name} itself)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hexsep", description=__doc__)
    sub = parser.add_subparsers(dest="command")
    _add_simulate(sub)
    _add_sweep(sub)
    _add_separate(sub)
    _add_to_bag(sub)
    _add_compare(sub)
    _add_bench(sub)
    _add_experiments(sub)
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:2] == ["bench", "--"]:  # the former spelling `hexsep bench -- --quick`
        del argv[1]
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    terminated = []

    def on_sigterm(signum, frame):
        # SIGTERM as Ctrl-C: unwind (temporary folders and locks removed), one line, 143.
        terminated.append(signum)
        raise KeyboardInterrupt("terminated (SIGTERM)")

    previous = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        code = {"simulate": _simulate, "sweep": _sweep, "compare": _compare,
                "separate": _separate, "to-bag": _to_bag, "bench": _bench,
                "experiments": _experiments}[args.command](args)
    except ConfigError as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    except OSError as e:  # a full disk, a name too long, a permission error: one line
        print(f"error: {describe_os_error(e)}", file=sys.stderr)
        code = 1
    except KeyboardInterrupt as e:  # Ctrl-C outside the simulation loop or the sweep
        print(str(e) or "interrupted", file=sys.stderr)
        code = 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 143 if terminated and code == 130 else code


if __name__ == "__main__":
    sys.exit(main())
