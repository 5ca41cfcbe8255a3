"""Resampling a log's signals onto the separation grid: zero-order hold, in integer nanoseconds.

Rule: the value at grid instant g is the latest sample whose time stamp is at or before g
(zero-order hold). It is causal, like the loop (the in-loop separator samples the observer's
latest output at each T_s), it never invents a value between two samples, and it is exact when
the log's stamps fall on the grid (hexsep's own logs). Times are integer nanoseconds, as in
ROS, so that "at or before" has no rounding.

The grid is ``origin + k T_s`` for the k whose instants lie where every mapped signal already
has a sample and none has ended: from the latest first stamp to the earliest last stamp.
"""

from __future__ import annotations

import numpy as np

from hexsep.errors import ConfigError

NS = 1_000_000_000  # nanoseconds per second


def to_ns(seconds: float) -> int:
    """Seconds -> integer nanoseconds (rounded)."""
    return int(round(seconds * NS))


def grid_bounds(origin: int, first: int, last: int, period: int) -> tuple[int, int]:
    """(k0, n): the grid ``origin + k period`` for k in [k0, k0 + n) covers [first, last] [ns].

    ``first`` is the latest first stamp of the signals, ``last`` the earliest last stamp; n may
    be 0 when ``last < first``.
    """
    k0 = -((origin - first) // period)  # ceil((first - origin) / period)
    k1 = (last - origin) // period  # floor
    return k0, max(0, k1 - k0 + 1)


def time_order(stamps: np.ndarray) -> tuple[np.ndarray, int, int]:
    """``--sort``: (index that puts ``stamps`` in time order and drops repeated stamps, the
    first kept; samples moved; samples dropped). Stable, so equal stamps keep their order."""
    order = np.argsort(stamps, kind="stable")
    moved = int(np.count_nonzero(order != np.arange(len(order))))
    ordered = stamps[order]
    keep = np.concatenate([[True], np.diff(ordered) != 0])
    return order[keep], moved, int(np.count_nonzero(~keep))


def common_grid(holds: dict, origin: int, period: int) -> tuple[int, int, np.ndarray]:
    """(first grid index, grid length, grid times [s]) over which every signal of ``holds``
    (name -> :class:`StreamingHold`) has started and none has ended."""
    first = max(h.first_stamp for h in holds.values())
    last = min(h.last_stamp for h in holds.values())
    k0, n = grid_bounds(origin, first, last, period)
    return k0, n, (k0 + np.arange(n, dtype=np.int64)) * period / NS


def zero_order_hold(stamps: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Values (n, d) of the latest sample at or before each grid instant; NaN before the first.

    ``stamps`` (m,) strictly increasing and ``grid`` (n,) in the same unit (integer ns);
    ``values`` (m, d).
    """
    index = np.searchsorted(stamps, grid, side="right") - 1
    out = np.asarray(values, dtype=float)[np.clip(index, 0, None)]
    out[index < 0] = np.nan
    return out


def check_stamps(name: str, stamps: np.ndarray) -> None:
    """ConfigError naming ``name`` if ``stamps`` [ns] are not strictly increasing."""
    steps = np.diff(stamps)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        what = "duplicate" if steps[k] == 0 else "non-monotonic"
        raise ConfigError(f"{name}: {what} timestamps: sample {k + 1} at t = "
                          f"{stamps[k + 1] / NS:.9g} s follows t = {stamps[k] / NS:.9g} s")


class StreamingHold:
    """Zero-order hold of one signal arriving in chunks of samples, onto the grid
    ``origin + k T`` [ns].

    Holds only the grid rows (numpy storage, doubling), never the raw samples: memory grows
    with the log's duration at the separation rate, not with the signal's own rate.
    ``push_many`` checks the stamps (strictly increasing, across chunks too) and the values
    (finite) as they come; times in its messages are seconds since ``origin``.
    """

    def __init__(self, name: str, width: int, *, origin: int, period: int, capacity: int = 1024):
        self.name = name
        self.origin = origin
        self.period = period
        self._rows = np.full((max(capacity, 1), width), np.nan)
        self._filled = 0  # grid rows with k < _filled are final
        self._last_value: np.ndarray | None = None
        self.first_stamp: int | None = None
        self.last_stamp: int | None = None
        self.count = 0
        self.max_gap = 0  # longest interval between two consecutive samples [ns]
        self.gap_end = 0  # stamp of the sample that ends the longest gap [ns]

    def figures(self) -> dict:
        """What the log's report says of this signal: samples, mean rate [Hz], the longest
        gap [s] and where it ends, the first and last stamp [s], times since ``origin``."""
        span = (self.last_stamp - self.first_stamp) / NS
        return {"samples": self.count, "rate": (self.count - 1) / span if span > 0 else None,
                "max_gap": self.max_gap / NS, "gap_at": (self.gap_end - self.origin) / NS,
                "first": (self.first_stamp - self.origin) / NS,
                "last": (self.last_stamp - self.origin) / NS}

    def _seconds(self, stamp: int) -> str:
        return f"t = {(int(stamp) - self.origin) / NS:.9g} s"

    def _grow(self, k: int) -> None:
        if k > len(self._rows):
            grown = np.full((max(k, 2 * len(self._rows)), self._rows.shape[1]), np.nan)
            grown[:self._filled] = self._rows[:self._filled]
            self._rows = grown

    def _check(self, stamps: np.ndarray, values: np.ndarray) -> None:
        if values.ndim != 2 or values.shape[1] != self._rows.shape[1]:
            raise ConfigError(f"{self.name}: samples have {values.shape[-1]} values, "
                              f"the first had {self._rows.shape[1]}")
        bad = ~np.all(np.isfinite(values), axis=1)
        if bad.any():
            raise ConfigError(f"{self.name}: NaN or infinite value at "
                              f"{self._seconds(stamps[np.argmax(bad)])} (a gap in the log); "
                              f"remove or fill it before separating")
        previous = np.concatenate([[self.last_stamp], stamps[:-1]]) if self.count else None
        if previous is not None:
            steps = stamps - previous
        else:
            steps = np.diff(stamps)
            previous = stamps[:-1]
            stamps = stamps[1:]
        if np.any(steps <= 0):
            j = int(np.argmax(steps <= 0))
            what = "duplicate" if steps[j] == 0 else "non-monotonic"
            raise ConfigError(f"{self.name}: {what} timestamps: a sample at "
                              f"{self._seconds(stamps[j])} follows one at "
                              f"{self._seconds(previous[j])}; --sort puts each signal's "
                              "samples in time order")
        if len(steps) and steps.max() > self.max_gap:
            j = int(np.argmax(steps))
            self.max_gap, self.gap_end = int(steps[j]), int(stamps[j])

    def push_many(self, stamps, values) -> None:
        """Adds samples ``values`` (m, width) stamped ``stamps`` (m,) [ns], in time order."""
        stamps = np.asarray(stamps, dtype=np.int64)
        if len(stamps) == 0:
            return
        values = np.asarray(values, dtype=float).reshape(len(stamps), -1)
        self._check(stamps, values)
        # Grid rows strictly before the last stamp are final: each takes the latest sample at
        # or before it (the previous chunk's last one, or NaN before the first sample).
        end = max(0, -((self.origin - int(stamps[-1])) // self.period))
        if end > self._filled:
            self._grow(end)
            grid = self.origin + np.arange(self._filled, end, dtype=np.int64) * self.period
            index = np.searchsorted(stamps, grid, side="right") - 1
            block = values[np.clip(index, 0, None)]
            block[index < 0] = np.nan if self._last_value is None else self._last_value
            self._rows[self._filled:end] = block
            self._filled = end
        if self.first_stamp is None:
            self.first_stamp = int(stamps[0])
        self._last_value = values[-1].copy()
        self.last_stamp = int(stamps[-1])
        self.count += len(stamps)

    def push(self, stamp: int, value) -> None:
        """Adds one sample ``value`` (width,) stamped ``stamp`` [ns]."""
        self.push_many([stamp], np.asarray(value, dtype=float).reshape(1, -1))

    def rows(self, k0: int, n: int) -> np.ndarray:
        """Grid rows k0 .. k0 + n - 1 (the last sample held to the end), a new array (n, width)."""
        if k0 + n > self._filled:
            self._grow(k0 + n)
            self._rows[self._filled:k0 + n] = self._last_value
            self._filled = k0 + n
        return self._rows[k0:k0 + n].copy()
