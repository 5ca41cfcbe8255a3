"""The observers' gain trade-off, measured: lag, own error and total per observer kind and gain.

    python scripts/observer_gains.py OUT [--scenarios gust_45 wind_shift wind_ramp]
        [--seeds 1] [--jobs 2]

Each run is a closed-loop `hexsep simulate` of the scenario (its seed, then seed + 1, ...)
with the observer and sensors of one row of the grid below and the scenario's in-loop method
(the project's default, lever_arm). Over state-3 it takes the error budget of that method's
estimate (``hexsep.metrics.error_budget``: lag, the observer's own error, the remainder,
total; RMS over the three axes, N), with the sensors ideal and as sensed (``sensors:
{ideal: false}``, with the contact trigger's hold of SENSED_CONTACT_HOLD), and when the
separation's calibration began against the first contact (a noisy observed force can
trigger it in free flight). Writes OUT/observer_gains.json and
OUT/REPORT.md (the table per scenario and its mean over them).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

GRID = [  # (kind, gain [1/s]): the momentum observer's K_0, the IMU-based ones' K_a
    ("momentum", 15.0), ("momentum", 30.0), ("momentum", 60.0),
    ("hybrid", 10.0), ("hybrid", 20.0), ("hybrid", 40.0), ("hybrid", 80.0),
    ("acceleration", 20.0),
]
SENSORS = ("ideal", "sensed")
SENSED_CONTACT_HOLD = 0.25  # [s] separation.contact_hold of the sensed runs (5 samples)


def overrides(kind: str, gain: float, sensors: str) -> list[str]:
    """The YAML overrides of one grid cell."""
    if kind == "momentum":
        observer = f"{{observer: {{kind: momentum, gain: {[gain] * 6}}}}}"
    else:
        observer = f"{{observer: {{kind: {kind}, acceleration_gain: {gain}}}}}"
    if sensors == "ideal":
        return [observer, "{sensors: {ideal: true}}"]
    # The sensed observed force is noisy: the contact trigger waits for its jump to last.
    return [observer, "{sensors: {ideal: false}}",
            f"{{separation: {{contact_hold: {SENSED_CONTACT_HOLD}}}}}"]


def run(cell: tuple) -> dict:
    """One run: the budget of the in-loop method over state-3, and the run's wall time."""
    from hexsep.metrics import error_budget
    from hexsep.scenario import LoadScenario
    from hexsep.separation.phases import CALIBRATION
    from hexsep.simulate import Simulate

    scenario_name, seed_offset, kind, gain, sensors = cell
    s = LoadScenario(scenario_name, overrides=overrides(kind, gain, sensors))
    s.seed += seed_offset
    start = time.perf_counter()
    result = Simulate(s, plots=False, replay_methods=False)
    wall = time.perf_counter() - start
    series = result.series
    budget = error_budget(series, series["F_inte_hat"])
    calibration = np.flatnonzero(np.asarray(series["phase"]) >= CALIBRATION)
    contact = np.flatnonzero(np.linalg.norm(np.asarray(series["F_inte"]), axis=1) > 0.0)
    return {"scenario": scenario_name, "seed": s.seed, "kind": kind, "gain": gain,
            "sensors": sensors, "method": s.separation.method, "wall_time": wall,
            "calibration_start": float(series["t"][calibration[0]]) if len(calibration)
            else None,
            "first_contact": float(series["t"][contact[0]]) if len(contact) else None,
            **{term: budget[term]["total"] for term in ("lag", "observer", "remainder")},
            "total": budget["total"]["total"]}


def table(rows: list[dict], sensors: str, scenarios: list[str]) -> list[str]:
    """Markdown rows: one per grid cell, the scenarios' totals and the mean's terms."""
    head = ["kind", "gain [1/s]"] + [f"{s} total" for s in scenarios] + [
        "mean lag", "mean observer", "mean remainder", "mean total"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for kind, gain in GRID:
        cells = [r for r in rows if r["kind"] == kind and r["gain"] == gain
                 and r["sensors"] == sensors]
        if not cells:
            continue
        per = [np.mean([r["total"] for r in cells if r["scenario"] == s]) for s in scenarios]
        mean = {k: np.mean([r[k] for r in cells]) for k in ("lag", "observer", "remainder",
                                                            "total")}
        lines.append("| " + " | ".join([kind, f"{gain:g}"] + [f"{v:.3f}" for v in per] + [
            f"{mean[k]:.3f}" for k in ("lag", "observer", "remainder", "total")]) + " |")
    return lines


def refuse_bad_arguments(args) -> None:
    """Exits 2 with one line naming the option when it cannot run, before any run."""
    import sys

    from hexsep.errors import ConfigError
    from hexsep.scenario import LoadScenario

    def refuse(line: str) -> None:
        print(f"error: {line}", file=sys.stderr)
        sys.exit(2)

    for name, value in (("--seeds", args.seeds), ("--jobs", args.jobs)):
        if not 1 <= value <= 1000:
            refuse(f"{name} {value}: allowed: 1 to 1000")
    for scenario in args.scenarios:
        try:
            LoadScenario(scenario)
        except ConfigError as e:
            refuse(f"--scenarios: {e}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--scenarios", nargs="+", default=["gust_45", "wind_shift", "wind_ramp"])
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    refuse_bad_arguments(args)
    cells = [(sc, k, kind, gain, sensors) for sc in args.scenarios for k in range(args.seeds)
             for kind, gain in GRID for sensors in SENSORS]
    start = time.perf_counter()
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(run, cells))
    wall = time.perf_counter() - start
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    command = ("python scripts/observer_gains.py " + args.out + " --scenarios "
               + " ".join(args.scenarios) + f" --seeds {args.seeds} --jobs {args.jobs}")
    (out / "observer_gains.json").write_text(json.dumps(
        {"command": command, "wall_time": wall, "grid": GRID, "rows": rows}, indent=1))
    report = ["# Observer gains: lag, own error and total", "",
              f"`{command}` ({len(rows)} runs, {wall:.0f} s wall). In-loop method "
              f"{rows[0]['method']}; RMS over the three axes over state-3, N; the mean over "
              f"{len(args.scenarios)} scenarios x {args.seeds} seed(s). The sensed runs' "
              f"contact trigger waits {SENSED_CONTACT_HOLD:g} s for the jump to last "
              f"(separation.contact_hold).", ""]
    for sensors in SENSORS:
        report += [f"## Sensors {sensors}", ""] + table(rows, sensors, args.scenarios) + [""]
    early = [r for r in rows if r["calibration_start"] is not None and r["first_contact"]
             is not None and r["calibration_start"] < r["first_contact"]]
    report += ["## Calibration begun before the contact", "",
               "The contact trigger (a jump of the observed force over the hover baseline) "
               "fired in free flight in these runs:", ""]
    report += [f"- {r['scenario']}, {r['kind']} {r['gain']:g}, {r['sensors']}: calibration at "
               f"{r['calibration_start']:.2f} s, first contact {r['first_contact']:.2f} s, total "
               f"{r['total']:.3f} N" for r in early] or ["- none"]
    report.append("")
    (out / "REPORT.md").write_text("\n".join(report))
    print("\n".join(report))


if __name__ == "__main__":
    main()
