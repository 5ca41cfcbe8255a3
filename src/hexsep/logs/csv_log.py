"""CSV flight logs: one time column, the observed wrench, optional signals, mapped by name.

The header's cells are column names, each optionally followed by a unit in brackets
(``F_obse_x [N]``, as hexsep writes them). A field's source is a column prefix (``F_obse``
means ``F_obse_x``, ``F_obse_y``, ``F_obse_z``; ``rotor_speeds`` means ``rotor_speeds_1``,
``rotor_speeds_2``, ...) or a comma-separated list of exact column names (``fx,fy,fz``).
Units in the header are checked against hexsep's and scaled when they are a known multiple
(ms, rpm, deg, mm, ...).
"""

from __future__ import annotations

import csv
import io
import re
from decimal import ROUND_HALF_EVEN, Decimal, InvalidOperation
from pathlib import Path

import numpy as np

from hexsep.errors import ConfigError
from hexsep.logs.fields import COLUMN_FIELDS, LEAVE_OUT, ColumnField, parse_map
from hexsep.logs.resample import (
    NS,
    check_stamps,
    grid_bounds,
    time_order,
    to_ns,
    zero_order_hold,
)
from hexsep.logs.signals import LogSignals, check_gaps, check_length, unit_scale

_CELL = re.compile(r"^\s*(?P<name>.*?)\s*(?:\[(?P<unit>[^\]]*)\])?\s*$")
_INDEX = re.compile(r"\[\d+\]$")

DELIMITERS = {",": ",", ";": ";", "tab": "\t", "\t": "\t", "|": "|", "space": " "}
"""``--delimiter`` values: the character, or its name for those a shell mangles."""

TIME_UNITS = {"s": 1_000_000_000, "ms": 1_000_000, "us": 1_000, "µs": 1_000, "ns": 1}
"""Time units of a CSV's time column (header ``t [ms]`` or ``--time-unit``), in ns."""

MAX_LOG_SPAN = 7 * 24 * 3600 * NS
"""[ns] the longest log separated (a week): a longer span is a time column in the wrong
unit (microseconds since boot read as seconds), not a flight."""


def parse_header(line: str, delimiter: str = ",") -> list[tuple[str, str | None]]:
    """[(name, unit or None)] of a CSV header line such as ``t [s],F_obse_x [N]``.

    Quoted cells are unquoted; a bracket holding an integer is an array index, part of the
    name (PX4's ``force[0]``), not a unit.
    """
    row = next(csv.reader([line.rstrip("\r\n")], delimiter=delimiter, skipinitialspace=True))
    cells = []
    for cell in row:
        cell = cell.strip().strip('"').strip()
        name, unit = cell, None
        match = _CELL.match(cell)
        if match and match["unit"] is not None and not match["unit"].strip().isdigit():
            name, unit = match["name"], match["unit"].strip()
        cells.append((name.strip().strip('"'), unit))
    return cells


def _candidates(source: str, part: str, index: int) -> list[str]:
    return [f"{source}_{part}", f"{source}[{index}]"]


def _columns(field: str, spec: ColumnField, source: str, names: list[str]) -> list[str] | None:
    """Column names of ``field`` for ``source``, or None if the file has none of them.

    A prefix ``force`` matches ``force_x, force_y, force_z`` or PX4's ``force[0], force[1],
    force[2]`` (numbered fields: ``rpm_1, ...`` or ``rpm[0], ...``)."""
    if "," in source:
        wanted = [c.strip() for c in source.split(",")]
    elif spec.parts is None:
        wanted = []
        while f"{source}_{len(wanted) + 1}" in names:
            wanted.append(f"{source}_{len(wanted) + 1}")
        if not wanted:
            while f"{source}[{len(wanted)}]" in names:
                wanted.append(f"{source}[{len(wanted)}]")
        if not wanted:
            return None
    elif spec.parts == ():
        wanted = [source]
    else:
        styles = [[_candidates(source, p, i)[k] for i, p in enumerate(spec.parts)]
                  for k in (0, 1)]
        wanted = max(styles, key=lambda cols: sum(c in names for c in cols))
    present = [c in names for c in wanted]
    if not any(present):
        return None
    if not all(present):
        missing = [c for c, ok in zip(wanted, present, strict=True) if not ok]
        raise ConfigError(f"{field}: column(s) {', '.join(missing)} missing from the log")
    width = None if spec.parts is None else max(1, len(spec.parts))
    if width is not None and len(wanted) != width:
        raise ConfigError(f"--map {field}={source}: {len(wanted)} columns given, "
                          f"{field} needs {width}")
    return wanted


DEFAULT_COLUMNS = {"power": "rotor_power"}
"""Column prefixes that differ from the field's name in hexsep's own timeseries.csv."""


def _delimiter(header: str, path: Path, delimiter: str | None) -> str:
    if delimiter is not None:
        if delimiter not in DELIMITERS:
            raise ConfigError(f"--delimiter {delimiter!r}: allowed: "
                              f"{', '.join(repr(d) for d in DELIMITERS)}")
        return DELIMITERS[delimiter]
    if "," not in header:
        for char, name in ((";", "';'"), ("\t", "tab"), ("|", "'|'")):
            if char in header:
                raise ConfigError(f"log {path.name}: the header is separated by {name}, not "
                                  f"commas; give --delimiter {name}")
    return ","


def _nanoseconds(cells: np.ndarray, scale: int, decimal_comma: bool) -> np.ndarray:
    """Exact integer nanoseconds of the time cells (decimal strings) times ``scale``."""
    out = np.empty(len(cells), dtype=np.int64)
    for k, cell in enumerate(cells.tolist()):
        text = cell.strip().strip('"')
        if decimal_comma:
            text = text.replace(",", ".")
        try:
            value = Decimal(text) * scale
            if not value.is_finite():
                raise InvalidOperation
            out[k] = int(value.to_integral_value(ROUND_HALF_EVEN))
        except (InvalidOperation, ValueError):
            raise ConfigError(f"t: {cell!r} at row {k + 2} is not a time") from None
        except OverflowError:
            raise ConfigError(f"t: {cell!r} at row {k + 2} is out of range (more than "
                              f"292 years in ns); check the time column's unit") from None
    return out


def _time_scale(path: Path, column: str, unit: str | None, time_unit: str | None,
                cells: np.ndarray) -> int:
    if time_unit is not None and time_unit not in TIME_UNITS:
        raise ConfigError(f"--time-unit {time_unit!r}: allowed: {', '.join(TIME_UNITS)}")
    if unit is not None:
        if unit not in TIME_UNITS:
            raise ConfigError(f"t column {column!r}: unit [{unit}] where a time is expected; "
                              f"accepted: {', '.join(f'[{u}]' for u in TIME_UNITS)}")
        if time_unit is not None and TIME_UNITS[time_unit] != TIME_UNITS[unit]:
            raise ConfigError(f"--time-unit {time_unit} contradicts the header's [{unit}] of "
                              f"column {column!r}; give one or the other")
        return TIME_UNITS[unit]
    if time_unit is not None:
        return TIME_UNITS[time_unit]
    sample = [c.strip().strip('"') for c in cells[: min(len(cells), 1000)].tolist()]
    if sample and all(re.fullmatch(r"[+-]?\d+", c) for c in sample):
        raise ConfigError(f"t column {column!r}: integer times with no unit (first "
                          f"{sample[0]}) could be s, ms, us or ns; give the unit in the "
                          f"header ('{column} [us]') or --time-unit s|ms|us|ns")
    return TIME_UNITS["s"]


def cut_last_row(body: str) -> tuple[str, str | None]:
    """(body without a last row cut short, the cut row or None). A file whose last row does
    not end in a newline was cut while written (a writer ends every row with one): the row's
    last cell may be a number cut short (``6.5e-06`` to ``6.5``), so the row is dropped."""
    if not body or body.endswith(("\n", "\r")):
        return body, None
    head, newline, last = body.rpartition("\n")
    if not last.strip():
        return body, None
    return (head + newline), last


def _is_list_cell(cell: str) -> bool:
    cell = cell.strip()
    return len(cell) >= 2 and cell[0] == "[" and cell[-1] == "]"


def expand_list_cells(cells: list[tuple[str, str | None]], body: str, sep: str
                      ) -> tuple[list[tuple[str, str | None]], str]:
    """A table whose cells hold lists (``"[1.0, 2.0, 3.0]"``, as pandas writes arrays) as one
    column per element, named ``name[0]``, ``name[1]``, ... (PX4's array style, which the
    column mapping takes): (header cells, body). Unchanged when the first row has no list."""
    first = next((line for line in body.splitlines() if line.strip()), "")
    row = next(csv.reader([first], delimiter=sep, skipinitialspace=True), [])
    lists = [k for k, cell in enumerate(row) if _is_list_cell(cell)]
    if not lists:
        return cells, body
    rows = list(csv.reader(io.StringIO(body), delimiter=sep, skipinitialspace=True))
    widths = {k: len(row[k].strip()[1:-1].split(",")) for k in lists}
    out = io.StringIO()
    writer = csv.writer(out, delimiter=sep, lineterminator="\n")
    for number, row in enumerate(rows, start=2):
        if not row:
            continue
        expanded = []
        for k, cell in enumerate(row):
            if k in widths:
                if not _is_list_cell(cell):
                    raise ConfigError(f"column {cells[k][0]!r}: {cell!r} at row {number} is "
                                      f"not a list like the first row's")
                parts = [v.strip() for v in cell.strip()[1:-1].split(",")]
                if len(parts) != widths[k]:
                    raise ConfigError(f"column {cells[k][0]!r}: {len(parts)} values at row "
                                      f"{number}, {widths[k]} in the first row")
                expanded.extend(parts)
            else:
                expanded.append(cell)
        writer.writerow(expanded)
    header = []
    for k, (name, unit) in enumerate(cells):
        header.extend([(f"{name}[{i}]", unit) for i in range(widths[k])] if k in widths
                      else [(name, unit)])
    return header, out.getvalue()


def _bad_cell(body: str, sep: str, columns: list[int], names: list[str]) -> str | None:
    """Where the first cell that is not a number is: ``'abc' at row 702, column 'F_obse_y'``
    (rows counted as the NaN message counts them, the header being row 1)."""
    for number, row in enumerate(csv.reader(io.StringIO(body), delimiter=sep,
                                            skipinitialspace=True), start=2):
        if not row:
            continue
        for k in columns:
            cell = row[k] if k < len(row) else ""
            try:
                float(cell)
            except ValueError:
                return (f"{cell!r} at row {number}, column {names[k]!r}" if k < len(row)
                        else f"row {number} has {len(row)} cells, column {names[k]!r} missing")
    return None


def read_csv_log(
    path: str | Path, *, mapping: dict[str, str] | None = None, sample_period: float,
    max_gap: float, delimiter: str | None = None, decimal: str = ".",
    time_unit: str | None = None, sort: bool = False,
) -> LogSignals:
    """Reads a CSV log and resamples it onto the grid t_0 + k T_s (zero-order hold).

    ``mapping`` {field: source} overrides the defaults (hexsep's column names); fields that
    are neither mapped nor present under their default name are left out. Times are read as
    exact decimals into integer nanoseconds (unit from the header, ``time_unit``, else
    seconds; integer times with no unit are ambiguous and refused) and counted from the first
    sample (``time_zero``, on the log's own clock). ``delimiter`` (default ``,``; ``;``,
    ``tab``), ``decimal`` (``.`` or ``,``), a UTF-8 BOM and quoted cells are handled. With
    ``sort`` rows out of time order are sorted and repeated times dropped (counted in
    ``notes``). Raises ConfigError naming the column for a missing or mis-united column,
    non-increasing or duplicate times, a NaN, or a gap longer than ``max_gap`` [s].
    """
    path = Path(path)
    mapping = dict(mapping or {})
    parse_map([f"{k}={v}" for k, v in mapping.items()], COLUMN_FIELDS)
    if decimal not in (".", ","):
        raise ConfigError(f"--decimal {decimal!r}: allowed: '.' or ','")
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            header = f.readline()
            body = f.read()
    except OSError as e:
        raise ConfigError(f"log {path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"log {path.name}: not UTF-8 text ({e.reason} at byte "
                          f"{e.start}); is it a CSV file?") from None
    sep = _delimiter(header, path, delimiter)
    body, cut = cut_last_row(body)
    decimal_comma = decimal == ","
    if decimal_comma and sep == ",":
        raise ConfigError("--decimal ',' needs another --delimiter (';' or tab): with commas "
                          "between the cells a decimal comma cannot be told apart")
    cells = parse_header(header, sep)
    cells, body = expand_list_cells(cells, body, sep)
    names = [name for name, _ in cells]
    units = dict(cells)
    chosen: dict[str, list[str]] = {}
    for field, spec in COLUMN_FIELDS.items():
        source = mapping.get(field, DEFAULT_COLUMNS.get(field, field))
        if source == LEAVE_OUT:
            continue
        columns = _columns(field, spec, source, names)
        if columns is None:
            if spec.required or field in mapping:
                shown = ", ".join(names[:12]) + (" ..." if len(names) > 12 else "")
                raise ConfigError(f"{field}: column {source!r} not in the log {path.name} "
                                  f"(columns: {shown}); name it with --map {field}=COLUMN")
            continue
        chosen[field] = columns
    scales = {f: [unit_scale(f"{f} column {c!r}", units[c], COLUMN_FIELDS[f].unit) for c in cols]
              for f, cols in chosen.items() if f != "t"}
    time_index = names.index(chosen["t"][0])
    usecols = [names.index(c) for f, cols in chosen.items() if f != "t" for c in cols]
    text = body.replace(",", ".") if decimal_comma else body
    try:
        table = np.loadtxt(io.StringIO(text), delimiter=sep, usecols=usecols, ndmin=2,
                           quotechar='"')
        time_cells = np.loadtxt(io.StringIO(body), delimiter=sep, usecols=[time_index],
                                dtype=str, ndmin=1, quotechar='"')
    except ValueError as e:
        hint = ""
        if not decimal_comma and sep != "," and re.search(r"\d,\d", body[:100_000]):
            hint = "; the numbers have decimal commas: give --decimal ','"
        where = _bad_cell(text, sep, usecols, names)
        raise ConfigError(f"log {path.name}: not a numeric CSV table "
                          f"({where or ' '.join(str(e).split())}){hint}") from None
    if len(table) < 2:
        raise ConfigError(f"log {path.name}: {len(table)} data rows; at least 2 are needed")
    raw, column = {}, 0
    for field, cols in chosen.items():
        if field == "t":
            continue
        raw[field] = table[:, column:column + len(cols)] * np.array(scales[field])
        column += len(cols)
    scale = _time_scale(path, chosen["t"][0], units[chosen["t"][0]], time_unit, time_cells)
    absolute = _nanoseconds(time_cells, scale, decimal_comma)
    notes = []
    if cut is not None:
        notes.append(f"the last row (row {len(table) + 2}, {len(cut)} characters) does not end "
                     f"in a newline: the file was cut while written, so the row is dropped "
                     f"(1 row of {len(table) + 1})")
    if sort:
        keep, moved, dropped = time_order(absolute)
        absolute = absolute[keep]
        raw = {f: v[keep] for f, v in raw.items()}
        if moved or dropped:
            notes.append(f"--sort: {moved} rows moved into time order, {dropped} rows with a "
                         "repeated time dropped (the first kept)")
    time_zero = int(absolute[0])
    stamps = absolute - time_zero
    try:
        check_stamps(f"t (column {chosen['t'][0]!r})", stamps)
    except ConfigError as e:
        raise ConfigError(f"{e}; --sort sorts the rows by time") from None
    if int(stamps[-1]) > MAX_LOG_SPAN:
        raise ConfigError(f"t: the log spans {stamps[-1] / NS:.4g} s "
                          f"({stamps[-1] / NS / 86400:.3g} days), more than the week allowed; "
                          f"is the time column in another unit? give it in the header "
                          f"('t [us]') or --time-unit")
    seconds = stamps / NS
    for field, values in raw.items():
        bad = ~np.isfinite(values)
        if bad.any():
            k, j = (int(v) for v in np.argwhere(bad)[0])
            row = int(keep[k]) + 2 if sort else k + 2
            what = (f"an infinite value ({values[k, j] / scales[field][j]:g})"
                    if np.isinf(values[k, j]) else "a NaN or empty value")
            raise ConfigError(f"{field}: {what} at t = {seconds[k]:.9g} s (row {row}, column "
                              f"{chosen[field][j]!r}); remove or fill it before separating")
    period = to_ns(sample_period)
    k0, n = grid_bounds(0, 0, int(stamps[-1]), period)
    grid = (k0 + np.arange(n, dtype=np.int64)) * period
    series = {"t": grid / NS}
    series.update({field: zero_order_hold(stamps, values, grid) for field, values in raw.items()})
    steps = np.diff(stamps)
    gap = int(np.argmax(steps))
    sources = {}
    for field, cols in chosen.items():
        if field == "t":
            continue
        sources[field] = {"source": cols, "samples": int(len(stamps)),
                          "rate": (len(stamps) - 1) / ((stamps[-1] - stamps[0]) / NS),
                          "max_gap": steps[gap] / NS, "gap_at": stamps[gap + 1] / NS,
                          "first": stamps[0] / NS, "last": stamps[-1] / NS}
    check_gaps(sources, max_gap)
    check_length(series, f"log {path.name}")
    return LogSignals(path=str(path), format="csv", sample_period=sample_period,
                      time_zero=time_zero, grid_start=time_zero + int(grid[0]), series=series,
                      sources=sources, notes=notes)
