"""What the hover window's start does to the hover-window methods: each run's log replayed with
the separation's hover window starting at the given times (the in-loop start is
:func:`hexsep.physics.trajectory.hover_window_start`: after the identification pattern and
its settle when the run flies one).

    hexsep simulate --scenario gust_45 --no-record --no-plots --out R/gust_45_off
    hexsep simulate --scenario gust_45 --set '{trajectory: {ident_pattern: {enabled: true}}}' \\
        --no-record --no-plots --out R/gust_45_on
    python scripts/hover_window_replay.py gust_45:R/gust_45_off gust_45:R/gust_45_on --starts 8 15

Prints one Markdown table: per run and window start, the calibration start the replay found
and the state-3 errors total / separation (vs F_inte_filt) / wall normal (body y) [N] of
hover_baseline, lever_arm and aero_ident, over the replay's own interaction samples.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from hexsep.metrics import rmse
from hexsep.results import read_series
from hexsep.scenario import LoadScenario, believed_model
from hexsep.separation.phases import CALIBRATION, INTERACTION, phase_config
from hexsep.separation.replay import replay_methods

METHODS = ["hover_baseline", "lever_arm", "aero_ident"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="SCENARIO:RUN",
                        help="a scenario name and the run folder simulated from it")
    parser.add_argument("--starts", nargs="+", type=float, required=True,
                        help="hover window start times [s]")
    args = parser.parse_args()
    print("| run | hover window from [s] | calibration from [s] | "
          + " | ".join(METHODS) + " |")
    print("|---|---|---|" + "---|" * len(METHODS))
    for item in args.runs:
        name, run = item.split(":", 1)
        series = read_series(Path(run) / "timeseries.csv")
        # the seed, the believed model and the calibration do not depend on the pattern
        scenario = LoadScenario(name)
        for start in args.starts:
            config = replace(phase_config(scenario), hover_start=start)
            runs = replay_methods(series, METHODS, seed=scenario.seed, config=config,
                                  model=believed_model(scenario))
            cells, calibration = [], float("nan")
            for method in METHODS:
                result = runs[method].replay
                if result is None:
                    cells.append(runs[method].error)
                    continue
                mask = result.phase == INTERACTION
                calibration = float(series["t"][np.argmax(result.phase == CALIBRATION)])
                total = rmse(result.F_inte_hat, series["F_inte"], mask)
                separation = rmse(result.F_inte_hat, series["F_inte_filt"], mask)
                cells.append(f"{total['total']:.3f} / {separation['total']:.3f} / "
                             f"{total['y']:.3f}")
            print(f"| {Path(run).name} | {start:g} | {calibration:.2f} | "
                  + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
