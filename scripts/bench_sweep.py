"""Time the whole default sweep, as a user runs it: ``hexsep sweep --force --jobs 2``.

Runs every scenario of ``scenarios/`` from scratch into a temporary folder (or ``--out``),
with the per-run plots, the figures and REPORT.md, and prints the wall time against the
2-minute target of issue 4, with the machine's core count and load. ``--json FILE`` also
writes the figures.

    python scripts/bench_sweep.py [--jobs 2] [--out DIR] [--json bench_sweep.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from hexsep.scenario import ScenarioNames
from hexsep.sweep import run_sweep

TARGET_S = 120.0  # [s] wall time of the default sweep on the 2-core machine (issue 4)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, help="output folder (default: a temporary one)")
    parser.add_argument("--json", type=Path, help="also write the figures to this file")
    args = parser.parse_args()
    names = ScenarioNames()
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        start = time.perf_counter()
        records = run_sweep(names, out, jobs=args.jobs, force=True)
        wall = time.perf_counter() - start
    simulated = sum((r.get("summary") or {}).get("simulated_time", 0.0) for r in records)
    figures = {
        "scenarios": len(names),
        "jobs": args.jobs,
        "statuses": {r["name"]: r["status"] for r in records},
        "wall_s": wall,
        "simulated_s": simulated,
        "target_s": TARGET_S,
        "wall_over_target": wall / TARGET_S,
        "per_run_wall_s": {r["name"]: r["wall_time"] for r in records},
        "machine": {"cores": os.cpu_count(), "load_average_at_start": load,
                    "python": platform.python_version()},
    }
    print(f"default sweep: {len(names)} scenarios, {simulated:.0f} simulated s, --jobs "
          f"{args.jobs}: {wall:.1f} s wall; target {TARGET_S:.0f} s; wall / target "
          f"{wall / TARGET_S:.2f} ({os.cpu_count()} cores, load {load[0]:.2f} at start)")
    for r in records:
        print(f"  {r['name']:<26} {r['status']:<8} {r['wall_time']:6.1f} s")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1) + "\n")
    return 0 if all(r["status"] == "done" for r in records) else 1


if __name__ == "__main__":
    raise SystemExit(main())
