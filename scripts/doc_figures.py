"""The figures the README and docs/ quote, filled in from the committed result files.

A quoted figure is written in Markdown between two comments that name where it comes from:

    <!--fig docs/compare/compare.json: [ranking/[method=aero_ident]/rank] | d-->1<!--/fig-->

The comment is invisible on a rendered page; the text between the comments is the figure.
``FILE`` is a JSON result file of the repository (paths from its root); the expression after
the colon is Python arithmetic over *paths* in brackets, each a ``/``-separated walk through
the JSON (``[k=v]`` picks the list element whose ``k`` is ``v``; several ``k=v,k2=v2``
must all match; ``len``, ``min``, ``max``, ``abs``, ``round``, ``sum``, ``count(list,
value)`` and ``column(list, "sub/path")`` (that path of every element) are there too);
after ``|`` a Python format spec (``.3f``, ``.0f``, ``d``) or ``s`` for text.
A generated block is written the same way:

    <!--table NAME FILE-->
    ...
    <!--/table-->

where ``NAME`` is one of :data:`TABLES` below, rendered from ``FILE``.

``python scripts/doc_figures.py`` rewrites every marked figure and table of README.md and
docs/*.md from the files they name; ``--check`` changes nothing and lists every figure
that differs from its file (exit code 1), which ``tests/test_doc_figures.py`` runs. A figure
is thereby never typed by hand: rerun the study that writes its file, then this script.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

FIGURE = re.compile(r"<!--fig (?P<spec>.*?)-->(?P<text>.*?)<!--/fig-->", re.S)
TABLE = re.compile(r"<!--table (?P<name>\S+) (?P<file>\S+)-->\n(?P<body>.*?)<!--/table-->",
                   re.S)
PATH = re.compile(r"\[((?:[^\[\]]|\[[^\[\]]*\])*)\]")


class FigureError(ValueError):
    """A marker whose file, path or expression cannot be evaluated."""


def documents(root: Path = ROOT) -> list[Path]:
    """README.md and every docs/*.md (the generated study reports are written by their
    studies, not by this script, and are left out)."""
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def walk(data, path: str):
    """The value at ``path`` (``a/b/[k=v]/c``) inside ``data``."""
    node = data
    for step in [s for s in re.split(r"/(?![^\[]*\])", path) if s]:
        if step.startswith("[") and step.endswith("]"):
            wanted = dict(pair.split("=", 1) for pair in step[1:-1].split(","))
            if not isinstance(node, list):
                raise FigureError(f"{path}: {step} selects from a list, found "
                                  f"{type(node).__name__}")
            found = [e for e in node if isinstance(e, dict)
                     and all(str(e.get(k)) == v for k, v in wanted.items())]
            if len(found) != 1:
                raise FigureError(f"{path}: {step} matches {len(found)} elements, not one")
            node = found[0]
        elif isinstance(node, dict):
            if step not in node:
                raise FigureError(f"{path}: no key {step!r} (keys: {', '.join(map(str, node))})")
            node = node[step]
        elif isinstance(node, list) and step.lstrip("-").isdigit():
            node = node[int(step)]
        else:
            raise FigureError(f"{path}: cannot take {step!r} of a {type(node).__name__}")
    return node


def evaluate(spec: str, root: Path = ROOT, cache: dict | None = None) -> str:
    """The text of the figure ``spec`` (``FILE: EXPR | FMT``)."""
    cache = {} if cache is None else cache
    if ":" not in spec or "|" not in spec:
        raise FigureError(f"{spec!r}: a figure is 'FILE: EXPR | FMT'")
    file, rest = spec.split(":", 1)
    expr, fmt = rest.rsplit("|", 1)
    file, expr, fmt = file.strip(), expr.strip(), fmt.strip()
    if file not in cache:
        try:
            cache[file] = json.loads((root / file).read_text())
        except (OSError, ValueError) as e:
            raise FigureError(f"{file}: cannot be read ({e})") from None
    data = cache[file]
    values: list = []

    def substitute(match: re.Match) -> str:
        values.append(walk(data, match.group(1)))
        return f"_v[{len(values) - 1}]"

    code = PATH.sub(substitute, expr)
    names = {"_v": values, "len": len, "min": min, "max": max, "abs": abs, "round": round,
             "sum": sum, "sqrt": math.sqrt,
             "count": lambda seq, value: sum(1 for v in seq if v == value),
             "column": lambda seq, path: [walk(e, path) for e in seq]}
    try:
        value = eval(code, {"__builtins__": {}}, names)  # noqa: S307 (the repo's own docs)
    except Exception as e:  # noqa: BLE001 (any failure of the expression is the doc's)
        raise FigureError(f"{spec!r}: {type(e).__name__}: {e}") from None
    if fmt == "s":
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        raise FigureError(f"{spec!r}: the value is {value}")
    return format(value, fmt)


def _mean(entry) -> float:
    return entry["mean"] if isinstance(entry, dict) else float("nan")


def table_ranking(data: dict) -> str:
    """The benchmark's ranking (``hexsep compare``'s ``ranking``), one row a method."""
    lines = ["| rank | method | mean total [N] | at most the baseline's everywhere | "
             "output equals another's |", "|---|---|---|---|---|"]
    for row in data["ranking"]:
        worse = row.get("worse_than_baseline") or []
        same = row.get("same_as")
        lines.append(
            f"| {row.get('rank', '')} | `{row['method']}` | {row['mean_total']:.3f} | "
            + ("yes" if not worse else
               f"no (worse in {len(worse)} scenario{'s' if len(worse) > 1 else ''})") + " | "
            + (f"`{same}`" if same else f"in {row.get('same_as_runs', 0)} runs") + " |")
    return "\n".join(lines) + "\n"


def table_estimators(data: dict) -> str:
    """Per scenario, total / separation error [N] of the clairvoyant (each run's best method
    with the plant's exact model; which one in how many runs) and of every ranked method."""
    methods = [r["method"] for r in data["ranking"]]
    lines = ["| scenario | clairvoyant | " + " | ".join(f"`{m}`" for m in methods) + " |",
             "|---|---|" + "---|" * len(methods)]
    for name, e in data["scenarios"].items():
        cl = e.get("clairvoyant", {})
        chosen = ", ".join(f"{m} {n}" for m, n in (cl.get("chosen") or {}).items())
        cells = [f"{_mean(cl.get('total')):.3f} / {_mean(cl.get('separation')):.3f}"
                 + (f" ({chosen})" if chosen else "")]
        for m in methods:
            em = e["methods"].get(m, {})
            cells.append(f"{_mean(em.get('total')):.3f} / {_mean(em.get('separation')):.3f}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def table_budget(data: dict) -> str:
    """The error budget of the best-ranked method per scenario: lag, the observer's own
    error and the remainder, RMS [N], beside its total and its separation error."""
    best = data["ranking"][0]["method"]
    lines = [f"| scenario (`{best}`) | total | lag | observer's own error | remainder | "
             "separation error |", "|---|---|---|---|---|---|"]
    for name, e in data["scenarios"].items():
        em = e["methods"].get(best, {})
        b = em.get("budget", {})
        lines.append(f"| {name} | {_mean(em.get('total')):.3f} | "
                     + " | ".join(f"{_mean(b.get(k)):.3f}" for k in ("lag", "observer",
                                                                       "remainder"))
                     + f" | {_mean(em.get('separation')):.3f} |")
    return "\n".join(lines) + "\n"


def table_families(data: dict) -> str:
    """Family means of the benchmark (``hexsep compare``'s ``families``), total / separation
    [N] per method, methods in ranking order, and the observer's lag of each family."""
    families = list(data["families"])
    methods = [r["method"] for r in data["ranking"]]
    lines = ["| method | " + " | ".join(families) + " |", "|---|" + "---|" * len(families)]
    for m in methods:
        cells = []
        for f in families:
            e = data["families"][f]["methods"].get(m, {})
            cells.append(f"{_mean(e.get('total')):.3f} / {_mean(e.get('separation')):.3f}")
        lines.append(f"| `{m}` | " + " | ".join(cells) + " |")
    lines.append("| *observer's lag* | " + " | ".join(
        f"{_mean(data['families'][f].get('observer')):.3f}" for f in families) + " |")
    return "\n".join(lines) + "\n"


def table_experiments(data: dict) -> str:
    """Total error per experiment [N], raw and every method, mean over seeds, and the mean
    over the experiments (methods sorted by it)."""
    names = list(data["experiments"])

    def mean_of(method):
        vals = [_mean(data["experiments"][n]["methods"][method]) for n in names]
        return sum(vals) / len(vals)

    methods = sorted(data["methods"], key=mean_of)
    lines = ["| method | " + " | ".join(names) + " | mean |",
             "|---|" + "---|" * (len(names) + 1)]
    raw = [_mean(data["experiments"][n]["raw"]["total"]) for n in names]
    lines.append("| *raw observer* | " + " | ".join(f"{v:.3f}" for v in raw)
                 + f" | {sum(raw) / len(raw):.3f} |")
    for m in methods:
        vals = [_mean(data["experiments"][n]["methods"][m]) for n in names]
        lines.append(f"| `{m}` | " + " | ".join(f"{v:.3f}" for v in vals)
                     + f" | {mean_of(m):.3f} |")
    return "\n".join(lines) + "\n"


def table_effects(data: dict) -> str:
    """What each physical effect costs each method: its mean total error with the effect
    minus without any (``none``) [N], raw first."""
    effects = [e for e in data["effects"] if e != "none"]
    base = data["effects"]["none"]
    lines = ["| method | none [N] | " + " | ".join(f"+{e}" for e in effects) + " |",
             "|---|---|" + "---|" * len(effects)]
    rows = [("*raw observer*", lambda d: d["raw"])] + [
        (f"`{m}`", lambda d, m=m: d["methods"][m]) for m in data["methods"]]
    for label, get in rows:
        b = _mean(get(base))
        lines.append(f"| {label} | {b:.3f} | " + " | ".join(
            f"{_mean(get(data['effects'][e])) - b:+.3f}" for e in effects) + " |")
    return "\n".join(lines) + "\n"


TABLES: dict[str, Callable[[dict], str]] = {
    "ranking": table_ranking,
    "estimators": table_estimators,
    "budget": table_budget,
    "families": table_families,
    "experiments": table_experiments,
    "effects": table_effects,
}


def render(text: str, root: Path = ROOT) -> tuple[str, list[str]]:
    """(``text`` with every figure and table filled in, the errors met)."""
    cache: dict = {}
    errors: list[str] = []

    def figure(match: re.Match) -> str:
        try:
            value = evaluate(match.group("spec"), root, cache)
        except FigureError as e:
            errors.append(str(e))
            return match.group(0)
        return f"<!--fig {match.group('spec')}-->{value}<!--/fig-->"

    def table(match: re.Match) -> str:
        name, file = match.group("name"), match.group("file")
        if name not in TABLES:
            errors.append(f"table {name!r}: unknown (tables: {', '.join(TABLES)})")
            return match.group(0)
        try:
            data = cache.setdefault(file, json.loads((root / file).read_text()))
            body = TABLES[name](data)
        except (OSError, ValueError, KeyError, TypeError) as e:
            errors.append(f"table {name} of {file}: {type(e).__name__}: {e}")
            return match.group(0)
        return f"<!--table {name} {file}-->\n{body}<!--/table-->"

    return FIGURE.sub(figure, TABLE.sub(table, text)), errors


def differences(path: Path, root: Path = ROOT) -> list[str]:
    """One line per figure or table of ``path`` that differs from its file, or fails."""
    text = path.read_text()
    rendered, errors = render(text, root)
    out = [f"{path.relative_to(root)}: {e}" for e in errors]
    if rendered != text:
        old = {m.start(): m for m in FIGURE.finditer(text)}
        new = list(FIGURE.finditer(rendered))
        for m_old, m_new in zip(old.values(), new, strict=False):
            if m_old.group("text") != m_new.group("text"):
                line = text.count("\n", 0, m_old.start()) + 1
                out.append(f"{path.relative_to(root)}:{line}: '{m_old.group('text')}' should "
                           f"be '{m_new.group('text')}' ({m_old.group('spec').split(':')[0]})")
        for m_old, m_new in zip(TABLE.finditer(text), TABLE.finditer(rendered), strict=False):
            if m_old.group("body") != m_new.group("body"):
                line = text.count("\n", 0, m_old.start()) + 1
                out.append(f"{path.relative_to(root)}:{line}: table {m_old.group('name')} "
                           f"differs from {m_old.group('file')}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="change nothing; list every figure that differs (exit code 1)")
    args = parser.parse_args(argv)
    problems: list[str] = []
    for path in documents():
        if args.check:
            problems += differences(path)
            continue
        text = path.read_text()
        rendered, errors = render(text)
        problems += [f"{path.relative_to(ROOT)}: {e}" for e in errors]
        if rendered != text:
            path.write_text(rendered)
            print(f"updated {path.relative_to(ROOT)}")
    for line in problems:
        print(line, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
