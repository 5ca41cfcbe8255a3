"""Result files of one run: the time series (CSV) and the JSON summary, written atomically."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

# Column groups of the time series, in file order: name -> (unit, components).
SERIES_COLUMNS = {
    "t": ("s", None),
    "phase": ("-", None),
    "flight_phase": ("-", None),
    "p_WB": ("m", "xyz"),
    "rpy_WB": ("rad", ("roll", "pitch", "yaw")),
    "p_WD": ("m", "xyz"),
    "F_obse": ("N", "xyz"),
    "tau_obse": ("N m", "xyz"),
    "F_inte": ("N", "xyz"),
    "F_aero": ("N", "xyz"),
    "F_tether": ("N", "xyz"),
    "F_inte_hat": ("N", "xyz"),
    "F_aero_hat": ("N", "xyz"),
    "rotor_speeds": ("rad/s", "123456"),
    "tau_aero": ("N m", "xyz"),
    "v_wind_W": ("m/s", "xyz"),
    "rotor_power": ("W", "123456"),
    "p_WE": ("m", "xyz"),
    "F_push_d": ("N", None),
    "push": ("N", None),
    "push_hat": ("N", None),
    "push_offset": ("m", None),
    "contact_lost": ("-", None),
    "feedback_held": ("s", None),
    "q_WB": ("-", ("w", "x", "y", "z")),
    "w_B": ("rad/s", "xyz"),
    "v_B": ("m/s", "xyz"),
    "F_inte_filt": ("N", "xyz"),
    "F_dist_filt": ("N", "xyz"),
}


def column_names() -> list[str]:
    """CSV header cells, e.g. ``F_obse_x [N]``."""
    names = []
    for name, (unit, parts) in SERIES_COLUMNS.items():
        if parts is None:
            names.append(f"{name} [{unit}]")
        else:
            names.extend(f"{name}_{p} [{unit}]" for p in parts)
    return names


def _temporary_prefix(path: Path) -> str:
    """``.<name>.`` for the temporary file beside ``path``, or a hash of the name when that,
    with mkstemp's 8 random characters and ``.tmp``, would not fit the file system's name
    limit (a valid name near it must still be writable)."""
    prefix = f".{path.name}."
    try:
        limit = os.pathconf(path.parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    if len(prefix.encode()) + 12 <= limit:
        return prefix
    import hashlib

    return f".{hashlib.sha256(path.name.encode()).hexdigest()[:16]}."


def atomic_write(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=_temporary_prefix(path), suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            write(f)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are meant to be shared
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_text(path: Path, text: str) -> None:
    """Writes ``text`` to ``path`` atomically (temporary file + rename)."""
    atomic_write(Path(path), lambda f: f.write(text))


def jsonable(value):
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return None if not math.isfinite(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


def write_summary(path: Path, summary: dict) -> None:
    """Writes the JSON summary atomically; NaN and inf become null."""
    write_text(path, json.dumps(jsonable(summary), indent=2, sort_keys=False) + "\n")


def write_series(path: Path, series: dict) -> None:
    """Writes the time series as CSV with a unit in every header cell, atomically."""
    columns = [np.asarray(series[name], dtype=float).reshape(len(series["t"]), -1)
               for name in SERIES_COLUMNS]
    table = np.hstack(columns)

    def write(f):
        f.write(",".join(column_names()) + "\n")
        # 17 significant digits: the file holds every double exactly, so an offline replay
        # of the log equals the run bit for bit.
        np.savetxt(f, table, delimiter=",", fmt="%.17g")

    atomic_write(Path(path), write)


def read_series(path: Path) -> dict:
    """Reads a time-series CSV back into the dict of arrays :func:`write_series` took.

    Columns are found by their header cells; a group missing from the file (a log written
    before it existed) is left out of the dict.
    """
    with open(path) as f:
        header = f.readline().strip().split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    index = {cell: i for i, cell in enumerate(header)}
    series = {}
    for name, (unit, parts) in SERIES_COLUMNS.items():
        cells = [f"{name} [{unit}]"] if parts is None else [f"{name}_{p} [{unit}]" for p in parts]
        if not all(cell in index for cell in cells):
            continue
        block = table[:, [index[cell] for cell in cells]]
        series[name] = block[:, 0] if parts is None else block
    return series
