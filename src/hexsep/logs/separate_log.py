"""``hexsep separate LOG``: read a flight log, find the phases, replay the methods, write results.

``out`` is checked first (:mod:`hexsep.outputs`: not the log, not a folder of someone
else's files); everything is written into a temporary folder beside it and moved in at the
end, so a refused or failed log leaves nothing half-written in ``out`` (an earlier result
there stays as it was) and no file hexsep did not write is ever deleted.
"""

from __future__ import annotations

import io
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hexsep.errors import ConfigError
from hexsep.logs.fields import SERIES_UNITS
from hexsep.logs.frames import (
    FRAMES,
    WORLDS,
    check_frame_ids,
    converted_series,
    to_hexsep_frames,
)
from hexsep.logs.phases import PhasePlan, auto_phases, given_phases, parse_phases
from hexsep.logs.replay import MethodReplay, replay_methods
from hexsep.logs.resample import NS
from hexsep.logs.signals import LogSignals
from hexsep.metrics import rmse
from hexsep.outputs import check_output_dir, file_sizes, output_lock, staged_dir
from hexsep.results import atomic_write, write_summary
from hexsep.separation import ESTIMATORS
from hexsep.separation.model import EstimatorParams, model_summary, resolved_tilt
from hexsep.separation.phases import DEFAULT_METHOD, INTERACTION, SAMPLE_PERIOD
from hexsep.separation.replay import BASELINE, separation_windows

RESAMPLING_RULE = ("zero-order hold: each grid instant takes the latest sample stamped at or "
                   "before it (integer nanoseconds)")
_AXES = ("x", "y", "z")
_PARTS = {"F_obse": _AXES, "tau_obse": _AXES, "F_inte": _AXES, "p_WB": _AXES,
          "rpy_WB": ("roll", "pitch", "yaw"), "v_B": _AXES, "w_B": _AXES}


def default_methods() -> list[str]:
    """The project's default method (DEFAULT_METHOD) first, then every other registered one
    in name order, then the baseline."""
    others = sorted(m for m in ESTIMATORS if m not in (DEFAULT_METHOD, BASELINE))
    return [DEFAULT_METHOD, *others, BASELINE]


FORMATS = ("csv", "rosbag", "ulog")

ULOG_MAGIC = b"ULog\x01\x12\x35"


def _looks_like_ulog(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            return f.read(7) == ULOG_MAGIC
    except OSError:
        return False


def detect_format(path: Path) -> str:
    """``csv``, ``rosbag`` or ``ulog`` from the path: a folder or .bag/.db3/.mcap is a bag,
    .ulg (or a file starting with ULog's magic bytes) a PX4 ULog."""
    if path.is_dir() or path.suffix in (".bag", ".db3", ".mcap"):
        return "rosbag"
    if path.suffix.lower() == ".ulg" or _looks_like_ulog(path):
        return "ulog"
    if path.suffix.lower() in (".csv", ".txt"):
        return "csv"
    raise ConfigError(f"log {path}: cannot tell its format from the name; "
                      f"give --format csv, rosbag or ulog")


@dataclass
class LogResult:
    """What ``separate_log`` produced."""

    signals: LogSignals
    phases: PhasePlan
    series: dict
    replays: dict[str, MethodReplay]
    primary: str
    summary: dict
    files: list[Path] = field(default_factory=list)


SAMPLE_PERIOD_RANGE = (1e-3, 1.0)
"""[s] the separation periods a log is resampled to: 1 ms (1 kHz, faster than any wrench
observer log) to 1 s."""


def _check_options(methods, sample_period, calibration_duration, contact_threshold, max_gap,
                   seed=0):
    from hexsep.validation import check_seed

    try:
        check_seed(seed)
    except ConfigError as e:
        raise ConfigError(f"--{e}") from None
    known = sorted(ESTIMATORS)
    for method in methods:
        if method not in known:
            raise ConfigError(f"--method {method!r} unknown; known: {', '.join(known)}")
    if len(set(methods)) != len(methods):
        raise ConfigError(f"--method lists a method twice: {', '.join(methods)}")
    for name, value in [("--sample-period", sample_period),
                        ("--calibration-duration", calibration_duration),
                        ("--max-gap", max_gap)]:
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"{name} must be a positive number [s], got {value}")
    low, high = SAMPLE_PERIOD_RANGE
    if not low <= sample_period <= high:
        raise ConfigError(f"--sample-period {sample_period:g} s: allowed: {low:g} to {high:g} s "
                          f"(default {SAMPLE_PERIOD:g} s, the thesis's T_s)")
    if not (math.isfinite(contact_threshold) and contact_threshold > 0):
        raise ConfigError(f"--contact-threshold must be a positive number [N], "
                          f"got {contact_threshold}")


def series_columns(series: dict, methods: list[str]) -> list[tuple[str, np.ndarray]]:
    """(header cell, column) of the separated series, in file order."""
    columns = [("t [s]", series["t"]), ("phase [-]", series["phase"])]
    names = ["F_obse", "tau_obse", "F_inte", "F_inte_hat", "F_aero_hat",
             *[f"F_inte_hat_{m}" for m in methods],
             "rotor_speeds", "p_WB", "rpy_WB", "v_B", "w_B", "power"]
    for name in names:
        if name not in series:
            continue
        values = np.asarray(series[name]).reshape(len(series["t"]), -1)
        unit = "N" if name.startswith("F_") else SERIES_UNITS[name]
        parts = _PARTS.get(name, _AXES if name.startswith("F_") else
                           [str(i + 1) for i in range(values.shape[1])])
        columns.extend((f"{name}_{p} [{unit}]", values[:, i]) for i, p in enumerate(parts))
    return columns


def exact_seconds(t_ns: np.ndarray) -> list[str]:
    """Integer nanoseconds as exact decimal seconds (``12.050000000``), no rounding."""
    return [f"{'-' if v < 0 else ''}{abs(v) // NS}.{abs(v) % NS:09d}"
            for v in np.asarray(t_ns, dtype=np.int64).tolist()]


def write_separated(path: Path, series: dict, methods: list[str],
                    t_ns: np.ndarray | None = None) -> Path:
    """Writes the separated series as CSV, a unit in every header cell; the time column
    exactly (from ``t_ns``, integer nanoseconds from the log's time zero)."""
    columns = series_columns(series, methods)
    table = np.column_stack([c for _, c in columns[1:]])
    if t_ns is None:
        t_ns = np.round(np.asarray(series["t"]) * NS).astype(np.int64)
    times = exact_seconds(t_ns)

    def write(f):
        f.write(",".join(name for name, _ in columns) + "\n")
        buffer = io.StringIO()
        np.savetxt(buffer, table, delimiter=",", fmt="%.17g")
        for stamp, line in zip(times, buffer.getvalue().splitlines(), strict=True):
            f.write(f"{stamp},{line}\n")

    atomic_write(path, write)
    return path


def _read(path: Path, fmt: str, mapping, sample_period, max_gap, progress, dialect
           ) -> LogSignals:
    if fmt == "csv":
        from hexsep.logs.csv_log import read_csv_log

        return read_csv_log(path, mapping=mapping, sample_period=sample_period, max_gap=max_gap,
                            **dialect)
    if fmt == "ulog":
        from hexsep.logs.ulog_log import read_ulog

        return read_ulog(path, mapping=mapping, sample_period=sample_period, max_gap=max_gap,
                         sort=dialect["sort"])
    from hexsep.logs.rosbag_log import read_bag_log

    if path.is_file() and path.suffix in (".db3", ".mcap"):
        path = path.parent  # a ROS 2 bag is the folder with metadata.yaml
    return read_bag_log(path, mapping=mapping, sample_period=sample_period, max_gap=max_gap,
                        progress=progress, sort=dialect["sort"])


def _summary(signals: LogSignals, plan: PhasePlan, series: dict, replays: dict, primary: str,
             options: dict) -> dict:
    interaction = series["phase"] == INTERACTION
    truth = "F_inte" in series
    methods = {}
    for method, replay in replays.items():
        methods[method] = {
            "rmse": (rmse(replay.F_inte_hat, series["F_inte"], interaction)
                     if truth and replay.F_inte_hat is not None else None),
            "error": replay.error,
            "diagnostics": replay.diagnostics,
        }
    t = series["t"]
    return {
        "log": signals.path,
        "format": signals.format,
        "options": options,
        "sample_period": signals.sample_period,
        "resampling": RESAMPLING_RULE,
        "time_zero_ns": signals.time_zero,
        "samples": len(t),
        "t_start": float(t[0]),
        "t_end": float(t[-1]),
        "signals": signals.sources,
        "ground_truth": truth,
        "phases": plan.to_dict(t),
        "primary_method": primary,
        "mean_F_obse_interaction": series["F_obse"][interaction].mean(axis=0),
        "metrics": ({"rmse_raw": rmse(series["F_obse"], series["F_inte"], interaction),
                     "rmse_separated": methods[primary]["rmse"]} if truth else None),
        "methods": methods,
        "notes": list(signals.notes),
    }


def separate_log(
    log: str | Path, *, out: str | Path, format: str | None = None,
    methods: list[str] | None = None, phases: str = "auto", mapping: dict | None = None,
    sample_period: float = SAMPLE_PERIOD, seed: int = 0, hover_start: float | None = None,
    calibration_duration: float = 15.0, contact_threshold: float = 1.0, max_gap: float = 0.5,
    write_bag: bool = False, plots: bool = True, progress: bool = False,
    delimiter: str | None = None, decimal: str = ".", time_unit: str | None = None,
    sort: bool = False, frame: str = "flu", world: str = "enu",
    model: EstimatorParams | None = None,
) -> LogResult:
    """Separates the observed force of a flight log with every method in ``methods``.

    Writes under ``out``: ``separated.csv`` (the grid series, the first method's F_inte_hat and
    F_aero_hat and every method's F_inte_hat), ``summary.json``, the plots, and with
    ``write_bag`` (bag input only) ``separated_bag/``. ``delimiter``, ``decimal`` and
    ``time_unit`` read a CSV's dialect, ``sort`` puts samples out of time order in order;
    ``frame`` (flu, frd) and ``world`` (enu, ned) say the log's frames, converted to hexsep's
    (:mod:`hexsep.logs.frames`); ``model`` is what every method believes about the vehicle
    (the estimator section of ``--scenario-file`` / ``--set``, its tool tip p_BE included;
    None: the stated default mismatch of :class:`EstimatorParams`). Raises ConfigError,
    before writing anything, for any bad option or log.
    """
    wall_start = time.perf_counter()
    log, out = Path(log), Path(out)
    methods = list(methods) if methods else default_methods()
    _check_options(methods, sample_period, calibration_duration, contact_threshold, max_gap,
                   seed)
    times = parse_phases(phases)
    fmt = format or detect_format(log)
    if fmt not in FORMATS:
        raise ConfigError(f"--format {fmt!r}: expected {' or '.join(FORMATS)}")
    if frame not in FRAMES:
        raise ConfigError(f"--frame {frame!r}: allowed: {', '.join(FRAMES)}")
    if world not in WORLDS:
        raise ConfigError(f"--world {world!r}: allowed: {', '.join(WORLDS)}")
    if fmt == "csv" and _looks_like_ulog(log):
        raise ConfigError(f"log {log}: a PX4 ULog file, not a CSV; give --format ulog (or "
                          "no --format)")
    if write_bag and fmt != "rosbag":
        raise ConfigError("--bag-out writes a bag for a bag input only; this log is a CSV")
    check_output_dir(out, "--out", inputs=[log])
    dialect = {"delimiter": delimiter, "decimal": decimal, "time_unit": time_unit, "sort": sort}
    signals = _read(log, fmt, mapping, sample_period, max_gap, progress, dialect)
    if fmt != "ulog":  # a ULog reader converts PX4's frames itself
        check_frame_ids(signals.sources, frame, world)
        signals.series = to_hexsep_frames(signals.series, frame=frame, world=world,
                                          skip=converted_series(signals.sources))
    s = signals.series
    if times is None:
        plan = auto_phases(s["t"], s["F_obse"], hover_start=hover_start,
                           calibration_duration=calibration_duration,
                           sample_period=sample_period, contact_threshold=contact_threshold)
    else:
        plan = given_phases(s["t"], times, sample_period)
    series = {**s, "phase": plan.phase_column(len(s["t"]))}
    replays = replay_methods(series, methods, seed=seed, phases=plan,
                             sample_period=sample_period, model=model)
    fitted = [m for m in methods if replays[m].F_inte_hat is not None]
    if not fitted:
        raise ConfigError("no method could separate this log: " + "; ".join(
            f"{m}: {replays[m].error}" for m in methods))
    primary = fitted[0]
    series["F_inte_hat"] = replays[primary].F_inte_hat
    series["F_aero_hat"] = series["F_obse"] - series["F_inte_hat"]
    for m in fitted:
        series[f"F_inte_hat_{m}"] = replays[m].F_inte_hat
    options = {"methods": methods, "phases": phases, "map": dict(mapping or {}), "seed": seed,
               "frame": frame, "world": world, "sort": sort, "time_unit": time_unit,
               "estimator": model_summary(resolved_tilt(model or EstimatorParams())),
               "hover_start": hover_start, "calibration_duration": calibration_duration,
               "contact_threshold": contact_threshold, "max_gap": max_gap}
    summary = _summary(signals, plan, series, replays, primary, options)
    result = LogResult(signals, plan, series, replays, primary, summary)

    with output_lock(out), staged_dir(out) as tmp:
        files = [write_separated(tmp / "separated.csv", series, fitted,
                                 signals.stamps - signals.time_zero)]
        if write_bag:
            from hexsep.logs.bag_writer import write_estimate_bag

            estimates = {m: (replays[m].F_inte_hat, series["F_obse"] - replays[m].F_inte_hat)
                         for m in fitted}
            files.append(write_estimate_bag(tmp / "separated_bag", signals.stamps, estimates))
        if plots:
            from hexsep.logs.plots import plot_log

            windows = separation_windows(series, float(s["t"][plan.hover]),
                                         plan.calibration_samples)
            files.extend(plot_log(series, replays, primary, windows, sample_period, tmp))
        summary["wall_time"] = time.perf_counter() - wall_start
        summary["files"] = [p.name for p in files] + ["summary.json"]
        summary["file_sizes"] = file_sizes(tmp, [p.name for p in files])
        write_summary(tmp / "summary.json", summary)
    result.files = [out / name for name in summary["files"]]
    return result

