"""Render the closed loop's block diagram (thesis Fig. 1.3, SPEC §1) with Graphviz.

Writes ``closed_loop.dot``/``.svg`` (top-level blocks, ``max_depth=1``) and
``closed_loop_detailed.dot``/``.svg`` (``max_depth=2``: the hexarotor subdiagram's
plant, scene graph, rotors and propellers too). Needs the ``dot`` binary
(Debian package ``graphviz``).

    python scripts/render_diagrams.py [--scenario wind_45] [--out diagrams/]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

from hexsep.diagram import MakeClosedLoop
from hexsep.scenario import LoadScenario

REPO_ROOT = Path(__file__).resolve().parents[1]
RENDERINGS = {"closed_loop": 1, "closed_loop_detailed": 2}  # file stem -> Graphviz max_depth


class DotNotFound(RuntimeError):
    """The Graphviz ``dot`` binary is not on PATH."""


def find_dot() -> str:
    """Path of the ``dot`` binary; raises :class:`DotNotFound` when Graphviz is missing."""
    dot = shutil.which("dot")
    if dot is None:
        raise DotNotFound(
            "Graphviz 'dot' not found on PATH: install it (Debian: apt-get install graphviz)"
        )
    return dot


def render_diagrams(out_dir: str | Path, *, scenario: str = "wind_45") -> list[Path]:
    """Writes the .dot and .svg renderings of ``scenario``'s closed loop; returns their paths."""
    dot = find_dot()
    diagram = MakeClosedLoop(LoadScenario(scenario)).diagram
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for stem, max_depth in RENDERINGS.items():
        dot_path = out / f"{stem}.dot"
        svg_path = out / f"{stem}.svg"
        dot_path.write_text(diagram.GetGraphvizString(max_depth=max_depth))
        subprocess.run([dot, "-Tsvg", str(dot_path), "-o", str(svg_path)], check=True)
        written += [dot_path, svg_path]
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "diagrams",
                        help="output directory (default: diagrams/ at the repo root)")
    parser.add_argument("--scenario", default="wind_45", help="scenario name (default: wind_45)")
    args = parser.parse_args(argv)
    try:
        written = render_diagrams(args.out, scenario=args.scenario)
    except DotNotFound as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
