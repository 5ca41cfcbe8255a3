"""Desired pose of the end-effector over the thesis's flight phases (§4.1.3, Fig. 4.2), and the
commanded push of the force loop, as pure functions of time (the block plays them from C++:
:mod:`hexsep.systems.trajectory`).

The functions read plain values (durations [s], amplitudes [m], forces [N], a kind name)
as attributes of what they are given; the attribute sets are named here (:class:`FlightPlan`,
:class:`PatternPlan`, :class:`PushPlan`), so this module knows nothing of the scenario that
fills them (``hexsep.scenario``'s trajectory and force-control sections fit them).
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from typing import Protocol

import numpy as np


class PatternPlan(Protocol):
    """The identification pattern's plain values (see :func:`pattern_offset`)."""

    enabled: bool
    amplitude: Sequence[float]  # [m] peak, W x y z
    frequency: float  # [Hz]
    periods: int  # [-]
    start: float  # [s] after the hover's start
    settle: float  # [s]


class FlightPlan(Protocol):
    """The flight's plain values: phase durations, set-point shapes, the experiment's clicks."""

    kind: str  # "thesis" or "experiment"
    hover_height: float  # [m]
    hover_gap: float  # [m]
    takeoff_duration: float  # [s]
    hover_duration: float  # [s]
    approach_duration: float  # [s]
    push_depth: float  # [m]
    sinus1_duration: float  # [s]
    sinus1_amplitude: float  # [m]
    sinus2_duration: float  # [s]
    sinus2_amplitude: float  # [m]
    sinus_frequency: float  # [Hz]
    square_duration: float  # [s]
    square_amplitude: float  # [m]
    square_period: float  # [s]
    gui_step: float  # [m]
    gui_interval: float  # [s]
    slide_amplitude: float  # [m]
    slide_step: float  # [m]
    ident_pattern: PatternPlan


class PushPlan(Protocol):
    """The force loop's commanded push: a ramp to a set point, then steps."""

    setpoint: float  # [N]
    ramp_duration: float  # [s]
    step_times: Sequence[float]  # [s]
    step_forces: Sequence[float]  # [N]


PHASE_NAMES = ("takeoff", "hover", "approach", "sinus1", "sinus2", "square", "end")


def phase_start_times(traj: FlightPlan) -> np.ndarray:
    """Start time [s] of each phase in PHASE_NAMES; the last entry is the end of the flight."""
    durations = [traj.takeoff_duration, traj.hover_duration, traj.approach_duration,
                 traj.sinus1_duration, traj.sinus2_duration, traj.square_duration]
    return np.concatenate([[0.0], np.cumsum(durations)])


PATTERN_SHAPE = 4.0 / (3.0 * np.sqrt(3.0))
"""Scale of sin(theta) - sin(2 theta) / 2 to a peak of 1 (its extremes are +-3 sqrt(3) / 4, at
theta = 2 pi / 3 and 4 pi / 3)."""

PATTERN_PEAK_SPEED = 2.0 * PATTERN_SHAPE
"""Peak |dg/dtheta| of the identification pattern's g (at theta = pi): the peak speed is this
times 2 pi frequency |amplitude|."""


def pattern_times(traj: FlightPlan, starts: np.ndarray | None = None
                  ) -> tuple[float, float]:
    """(start, end) [s] of the identification pattern in the hover; (t, t) when it is off."""
    if starts is None:
        starts = phase_start_times(traj)
    pattern = traj.ident_pattern
    t0 = float(starts[1]) + pattern.start
    if not pattern.enabled or traj.kind != "thesis":
        return t0, t0
    return t0, t0 + pattern.periods / pattern.frequency


def hover_window_start(traj: FlightPlan) -> float:
    """[s] first sample time of the separation's hover window: the hover's start, or, with an
    identification pattern, ``settle`` after the pattern's end (its samples stay out of the
    hover baseline; free-flight identification still sees them)."""
    start, end = pattern_times(traj)
    if end == start:
        return float(phase_start_times(traj)[1])
    return end + traj.ident_pattern.settle


def pattern_offset(tau: float, traj: FlightPlan) -> tuple[np.ndarray, np.ndarray]:
    """(offset [m], its velocity [m/s]) in W of the identification pattern, tau [s] after its
    start: amplitude * g(theta), theta = 2 pi f tau,
    g = PATTERN_SHAPE (sin theta - sin(2 theta) / 2), on [0, periods / f]; zero outside (and
    with the pattern off). g, dg/dtheta and d2g/dtheta2 are 0 at both ends."""
    pattern = traj.ident_pattern
    if not pattern.enabled or traj.kind != "thesis" or not (
            0.0 <= tau <= pattern.periods / pattern.frequency):
        return np.zeros(3), np.zeros(3)
    omega = 2 * np.pi * pattern.frequency
    theta = omega * tau
    amplitude = np.asarray(pattern.amplitude, dtype=float)
    g = PATTERN_SHAPE * (np.sin(theta) - 0.5 * np.sin(2 * theta))
    dg = PATTERN_SHAPE * (np.cos(theta) - np.cos(2 * theta))
    return amplitude * g, amplitude * omega * dg


def _blend(tau: float) -> tuple[float, float]:
    """Quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1] and ds/dtau."""
    tau = min(max(tau, 0.0), 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2), 30 * tau**2 * (1 - tau) ** 2


def desired_state(
    t: float, traj: FlightPlan, *, p_WE0: np.ndarray, wall_y: float,
    starts: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """(p_WD [m], v_WD [m/s], phase index) of the end-effector set point at time t.

    1. takeoff: quintic from the initial tip position p_WE0 to the hover point
       (0, wall_y - hover_gap, hover_height);
    2. hover there (with ``traj.ident_pattern`` on, :func:`pattern_offset` added);
    3. approach: y_d moves (quintic) to wall_y + push_depth,
       behind the wall; 4. sinus1, 5. sinus2: x_d = A sin(2 pi f tau);
    6. square: x_d = A sign(sin(2 pi tau / period)); then hold.
    ``starts`` may pass :func:`phase_start_times` precomputed. ``traj.kind`` "experiment":
    the same take-off, then the clicks of :func:`experiment_clicks` (v_WD = 0 between them).
    """
    if starts is None:
        starts = phase_start_times(traj)
    if traj.kind == "experiment" and t >= starts[1]:
        phase = min(max(bisect.bisect_right(starts, t) - 1, 0), 6)
        times, points = experiment_clicks(traj, wall_y=wall_y, starts=starts)
        k = bisect.bisect_right(times, t) - 1
        return points[k].copy(), np.zeros(3), phase
    phase = min(max(bisect.bisect_right(starts, t) - 1, 0), 6)
    tau = t - starts[min(phase, 5)]
    p_hover = np.array([0.0, wall_y - traj.hover_gap, traj.hover_height])
    y_push = wall_y + traj.push_depth
    p = p_hover.copy()
    v = np.zeros(3)
    if phase == 1:
        offset, rate = pattern_offset(t - starts[1] - traj.ident_pattern.start, traj)
        p, v = p_hover + offset, rate
    elif phase == 0:
        s, ds = _blend(tau / traj.takeoff_duration)
        p = p_WE0 + s * (p_hover - p_WE0)
        v = ds / traj.takeoff_duration * (p_hover - p_WE0)
    elif phase == 2:
        s, ds = _blend(tau / traj.approach_duration if traj.approach_duration else 1.0)
        p[1] = p_hover[1] + s * (y_push - p_hover[1])
        if traj.approach_duration:
            v[1] = ds / traj.approach_duration * (y_push - p_hover[1])
    elif phase >= 3:
        p[1] = y_push
        omega = 2 * np.pi * traj.sinus_frequency
        if phase in (3, 4):
            amplitude = traj.sinus1_amplitude if phase == 3 else traj.sinus2_amplitude
            p[0] = amplitude * np.sin(omega * tau)
            v[0] = amplitude * omega * np.cos(omega * tau)
        elif phase == 5:
            p[0] = traj.square_amplitude * np.sign(np.sin(2 * np.pi * tau / traj.square_period))
        else:
            end = traj.square_duration
            p[0] = traj.square_amplitude * np.sign(np.sin(2 * np.pi * end / traj.square_period))
    return p, v, phase


def push_setpoint(
    t: float, force: PushPlan, *, t_on: float, nominal: float
) -> float:
    """Commanded push F_d [N] of E on the wall at time t [s].

    ``nominal`` (the impedance's own push, stiffness_y * push_depth) until ``t_on`` (start of
    sinus 1), a linear ramp to ``force.setpoint`` over ``force.ramp_duration``, hold, then
    ``force.step_forces[i]`` from ``force.step_times[i]`` on (steps start after the ramp).
    """
    value = nominal
    if t >= t_on:
        ramp = force.ramp_duration
        u = 1.0 if ramp == 0 else min((t - t_on) / ramp, 1.0)
        value = nominal + u * (force.setpoint - nominal)
    for step_time, step_force in zip(force.step_times, force.step_forces, strict=True):
        if t >= step_time:
            value = step_force
    return value


# The operator's clicks while pushing: (axis, direction) in W, a cycle that nudges the set
# point along the wall (x and z) and comes back to where it started.
PUSH_NUDGES = ((0, 1), (2, 1), (0, -1), (2, -1), (0, -1), (2, -1), (0, 1), (2, 1))


def slide_targets(amplitude: float, step: float) -> list[float]:
    """x offsets [m] of the slide, one per click: 0 -> +A -> -A -> 0 in steps of ``step``."""
    n = max(1, int(np.ceil(amplitude / step - 1e-9)))
    up = [min(k * step, amplitude) for k in range(1, n + 1)]
    return up + [u for u in reversed(up[:-1])] + [0.0] + [-u for u in up] + \
        [-u for u in reversed(up[:-1])] + [0.0]


def experiment_clicks(traj: FlightPlan, *, wall_y: float,
                      starts: np.ndarray | None = None) -> tuple[list[float], np.ndarray]:
    """(times [s], set points (n, 3) [m] in W) of the experiment path after take-off (§5.1.3).

    The set point jumps at each time and holds until the next, as a GUI operator moves it:
    hover at (0, wall_y - hover_gap, hover_height) from the hover start; from the approach
    start, steps of ``gui_step`` along +y until wall_y + push_depth (spread over the approach
    if ``gui_interval`` would not fit); while pushing (calibration and interaction) one click
    every ``gui_interval`` of :data:`PUSH_NUDGES` (x and z by ``gui_step``); with
    ``slide_amplitude`` > 0 the interaction slides along x instead (:func:`slide_targets`),
    once the nudges are back at the centre.
    """
    if starts is None:
        starts = phase_start_times(traj)
    hover = np.array([0.0, wall_y - traj.hover_gap, traj.hover_height])
    y_push = wall_y + traj.push_depth
    times, points = [float(starts[1])], [hover.copy()]
    n = max(1, int(np.ceil((y_push - hover[1]) / traj.gui_step - 1e-9)))
    spacing = min(traj.gui_interval, traj.approach_duration / n) if traj.approach_duration \
        else 0.0
    p = hover.copy()
    for k in range(n):
        p[1] = min(hover[1] + (k + 1) * traj.gui_step, y_push)
        times.append(float(starts[2]) + k * spacing)
        points.append(p.copy())
    p[1] = y_push
    centre = p.copy()
    # From the calibration on, one click every gui_interval: nudges; in the interaction of
    # a slide, the nudges finish their cycle (back at the centre), then the slide's targets.
    q, k, j = centre.copy(), 0, 0
    targets = slide_targets(traj.slide_amplitude, traj.slide_step)
    t = float(starts[3]) + traj.gui_interval
    while t < float(starts[6]):
        if traj.slide_amplitude > 0 and t >= float(starts[4]) and k % len(PUSH_NUDGES) == 0:
            q = centre.copy()
            q[0] += targets[j % len(targets)]
            j += 1
        else:
            axis, sign = PUSH_NUDGES[k % len(PUSH_NUDGES)]
            q[axis] += sign * traj.gui_step
            k += 1
        times.append(t)
        points.append(q.copy())
        t += traj.gui_interval
    keep = [0]  # drop clicks at equal times: the later one wins
    for i in range(1, len(times)):
        if times[i] <= times[keep[-1]]:
            keep[-1] = i
        else:
            keep.append(i)
    return [times[i] for i in keep], np.array([points[i] for i in keep])
