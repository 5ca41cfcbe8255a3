"""Two versions of hexsep timed on the same work, alternately, in one run of the benchmark.

The work is the separation benchmark as a user runs it: ``hexsep compare`` with its default
scenario set and options, one seed (``--force``, into a fresh folder, no progress bar). The
baseline is another checkout's ``src`` (for example ``git archive main``), run with the same
interpreter and packages by putting it first on ``PYTHONPATH``; the current version is the
installed one (or another ``src``). The two are timed in turn, the order reversed every
repeat, so that a change of the machine's load falls on both alike.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path


def checkout_source(ref: str, into: Path, repository: Path | None = None) -> Path:
    """``git archive ref`` of ``repository`` (default: this package's checkout) unpacked into
    ``into``; returns its ``src`` folder, to put on PYTHONPATH."""
    repository = repository or Path(__file__).resolve().parents[4]
    archive = subprocess.run(["git", "-C", str(repository), "archive", "--format=tar", ref],
                             check=True, capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into / "src"


def compare_command(out: Path, *, seeds: int = 1, scenarios: list[str] | None = None,
                    duration: float | None = None) -> list[str]:
    """The ``hexsep compare`` command line timed, with this interpreter."""
    command = [sys.executable, "-c", "import sys; from hexsep.cli import main; "
               "sys.exit(main(sys.argv[1:]))", "compare", "--seeds", str(seeds), "--out",
               str(out), "--force", "--quiet"]
    if scenarios:
        command += ["--scenarios", *scenarios]
    if duration is not None:
        command += ["--duration", repr(duration)]
    return command


def time_compare(source: Path | None, **options) -> float:
    """Wall time [s] of one ``hexsep compare`` with ``source`` (a ``src`` folder) first on
    PYTHONPATH, or the installed hexsep when None."""
    env = dict(os.environ)
    if source is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(source), *filter(None, [
            env.get("PYTHONPATH")])])
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        result = subprocess.run(compare_command(Path(out), **options), env=env,
                                capture_output=True, text=True)
        wall = time.perf_counter() - start
    if result.returncode != 0:
        raise RuntimeError(f"hexsep compare ({source or 'installed'}) failed: "
                           f"{result.stderr.strip().splitlines()[-1:]}")
    return wall


def measure_versions(baseline: Path, current: Path | None = None, *, repeats: int = 1,
                     **options) -> dict:
    """Wall times of the benchmark with ``baseline`` and ``current`` (None: installed),
    alternately (baseline first, then reversed every repeat); best of ``repeats`` each."""
    walls: dict[str, list[float]] = {"baseline": [], "current": []}
    sources = {"baseline": baseline, "current": current}
    order = ["baseline", "current"]
    for _ in range(repeats):
        for label in order:
            walls[label].append(time_compare(sources[label], **options))
        order.reverse()
    best = {label: min(values) for label, values in walls.items()}
    return {"baseline": str(baseline), "current": str(current or "installed"),
            "command": "hexsep compare --seeds 1 (default scenario set)"
                       if not options.get("scenarios") else
                       f"hexsep compare --seeds 1 --scenarios {' '.join(options['scenarios'])}",
            "options": options, "repeats": repeats, "wall_samples_s": walls,
            "baseline_wall_s": best["baseline"], "current_wall_s": best["current"],
            "current_over_baseline": best["current"] / best["baseline"],
            "load_average_at_end": list(os.getloadavg())}


def check_baseline(baseline: str, repository: Path | None = None) -> None:
    """Raises ConfigError unless ``baseline`` is a folder or a git ref of this checkout, so a
    typo is refused before the benchmark times anything."""
    from hexsep.errors import ConfigError

    path = Path(baseline)
    if path.is_dir():
        if not any((path / where / "hexsep" / "__init__.py").is_file() for where in ("src", ".")):
            raise ConfigError(f"--baseline {baseline}: the folder holds no hexsep source "
                              "(neither src/hexsep/__init__.py nor hexsep/__init__.py); allowed: "
                              "a checkout's folder, its src, or a commit, branch or tag")
        return
    repository = repository or Path(__file__).resolve().parents[4]
    found = subprocess.run(["git", "-C", str(repository), "rev-parse", "--verify", "--quiet",
                            f"{baseline}^{{commit}}"], capture_output=True)
    if found.returncode != 0:
        raise ConfigError(f"--baseline {baseline!r} is neither a folder nor a git ref of "
                          f"{repository}; allowed: a checkout's folder or a commit, branch or tag")


def resolve_baseline(baseline: str, into: Path) -> Path:
    """The baseline's ``src``: ``baseline`` is a folder (a checkout, or its ``src``) or a git
    ref of this checkout (unpacked into ``into``)."""
    path = Path(baseline)
    if path.is_dir():
        return path / "src" if (path / "src" / "hexsep").is_dir() else path
    return checkout_source(baseline, into)


def versions_line(v: dict | None) -> str:
    """The two versions' benchmark wall times as a line of the report."""
    if v is None:
        return "benchmark wall time, baseline vs this version: not measured (--baseline REF)"
    samples = ", ".join(f"{label} " + "/".join(f"{w:.1f}" for w in walls)
                        for label, walls in v["wall_samples_s"].items())
    return (f"benchmark wall time ({v['command']}), alternately: baseline {v['baseline']} "
            f"{v['baseline_wall_s']:.1f} s, this version {v['current_wall_s']:.1f} s, ratio "
            f"{v['current_over_baseline']:.2f} (samples {samples})   target <= 0.6")


def main(argv: list[str] | None = None) -> int:
    import argparse
    import json

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("baseline", type=Path, help="the baseline's src folder")
    parser.add_argument("--current", type=Path, help="the current src (default: installed)")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--scenarios", nargs="+")
    parser.add_argument("--duration", type=float)
    args = parser.parse_args(argv)
    figures = measure_versions(args.baseline, args.current, repeats=args.repeats,
                               scenarios=args.scenarios, duration=args.duration)
    print(json.dumps(figures, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
