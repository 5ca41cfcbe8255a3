"""Desired pose of the end-effector over the thesis's flight phases (§4.1.3, Fig. 4.2).

:func:`desired_state` defines the set point; :func:`set_point_trajectory` writes the same
function as a Drake ``PiecewisePolynomial`` (exact polynomial pieces, the sinusoids as
Taylor pieces accurate to rounding), which the block plays from C++ with no Python call
per step.
"""

from __future__ import annotations

import numpy as np
from pydrake.polynomial import Polynomial
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer
from pydrake.systems.primitives import TrajectorySource as DrakeTrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from hexsep.physics.trajectory import (
    PATTERN_SHAPE,
    experiment_clicks,
    pattern_times,
    phase_start_times,
)
from hexsep.scenario import ForceControlParams, TrajectoryParams

# The sinusoids are written as Taylor polynomials of this degree on pieces short enough that
# omega * length <= _SINE_STEP: the truncation error A (omega h)^(n+1) / (n+1)! is < 1e-18 A.
_SINE_DEGREE = 11
_SINE_STEP = 0.08


def _polynomials(coefficients: list[list[float]]) -> np.ndarray:
    """A 3x1 matrix of univariate Polynomials in s = t - (start of the piece), one per axis."""
    return np.array([[Polynomial(np.asarray(c, dtype=float))] for c in coefficients])


def _quintic_coefficients(start: float, end: float, duration: float) -> list[float]:
    """Coefficients in s of start + (end - start) * (10 u^3 - 15 u^4 + 6 u^5), u = s / duration."""
    delta = end - start
    return [start, 0.0, 0.0, 10 * delta / duration**3, -15 * delta / duration**4,
            6 * delta / duration**5]


def _sine_coefficients(amplitude: float, omega: float, tau_0: float) -> list[float]:
    """Taylor coefficients in s of amplitude * sin(omega (tau_0 + s)) up to _SINE_DEGREE."""
    coefficients, factorial = [], 1.0
    for n in range(_SINE_DEGREE + 1):
        if n:
            factorial *= n
        phase = omega * tau_0 + n * np.pi / 2
        coefficients.append(amplitude * omega**n / factorial * np.sin(phase))
    return coefficients


def _pattern_coefficients(centre: float, scale: float, omega: float, tau_0: float
                          ) -> list[float]:
    """Taylor coefficients in s of centre + scale (sin(omega tau) - sin(2 omega tau) / 2) at
    tau = tau_0 + s (the identification pattern's g, :func:`pattern_offset`)."""
    coefficients = np.add(_sine_coefficients(scale, omega, tau_0),
                          _sine_coefficients(-0.5 * scale, 2 * omega, tau_0))
    coefficients[0] += centre
    return coefficients.tolist()


def set_point_trajectory(
    traj: TrajectoryParams, *, p_WE0: np.ndarray, wall_y: float
) -> tuple[PiecewisePolynomial, PiecewisePolynomial]:
    """(p_WD(t) [m], phase(t)) as PiecewisePolynomials equal to :func:`desired_state`.

    Take-off and approach are quintics, hover and the square wave constants (exact); the
    sinusoids and the hover's identification pattern (when on) are Taylor pieces (error below
    1e-15 m). Its time derivative is v_WD. The
    square wave switches exactly at its half periods (``desired_state`` evaluates
    sign(sin(.)) there, which is 0 or a rounding-dependent sign at those instants only).
    Beyond the end, Drake holds the last value, as ``desired_state`` does.
    """
    starts = phase_start_times(traj)
    p0 = np.asarray(p_WE0, dtype=float)
    x_h, y_h, z_h = 0.0, wall_y - traj.hover_gap, traj.hover_height
    y_push = wall_y + traj.push_depth
    pieces: list[np.ndarray] = []
    breaks: list[float] = [0.0]

    def add(coefficients: list[list[float]], end: float) -> None:
        if end > breaks[-1]:
            pieces.append(_polynomials(coefficients))
            breaks.append(end)

    T0 = traj.takeoff_duration
    add([_quintic_coefficients(a, b, T0) for a, b in zip(p0, (x_h, y_h, z_h), strict=True)],
        starts[1])
    if traj.kind == "experiment":
        times, points = experiment_clicks(traj, wall_y=wall_y, starts=starts)
        ends = [*times[1:], max(times[-1], starts[6]) + 1.0]
        for point, end in zip(points, ends, strict=True):
            add([[v] for v in point], end)
        return PiecewisePolynomial(pieces, breaks), _phase_trajectory(starts)
    t_0, t_1 = pattern_times(traj, starts)
    if t_1 > t_0:
        add([[x_h], [y_h], [z_h]], t_0)
        pattern = traj.ident_pattern
        omega = 2 * np.pi * pattern.frequency
        duration = t_1 - t_0
        count = int(np.ceil(2 * omega * duration / _SINE_STEP))  # the 2 omega term sets it
        for k in range(count):
            tau_0 = duration * k / count
            add([_pattern_coefficients(centre, PATTERN_SHAPE * a, omega, tau_0)
                 for centre, a in zip((x_h, y_h, z_h), pattern.amplitude, strict=True)],
                t_0 + duration * (k + 1) / count)
    add([[x_h], [y_h], [z_h]], starts[2])
    if traj.approach_duration:
        add([[x_h], _quintic_coefficients(y_h, y_push, traj.approach_duration), [z_h]],
            starts[3])
    omega = 2 * np.pi * traj.sinus_frequency
    for phase, amplitude in [(3, traj.sinus1_amplitude), (4, traj.sinus2_amplitude)]:
        duration = starts[phase + 1] - starts[phase]
        count = max(1, int(np.ceil(omega * duration / _SINE_STEP))) if duration else 0
        for k in range(count):
            tau_0 = duration * k / count
            add([_sine_coefficients(amplitude, omega, tau_0), [y_push], [z_h]],
                starts[phase] + duration * (k + 1) / count)
    half = traj.square_period / 2
    duration = starts[6] - starts[5]
    k = 0
    while k * half < duration:
        tau_mid = (k + 0.5) * half
        x = traj.square_amplitude * np.sign(np.sin(2 * np.pi * tau_mid / traj.square_period))
        add([[x], [y_push], [z_h]], starts[5] + min((k + 1) * half, duration))
        k += 1
    x_end = traj.square_amplitude * np.sign(
        np.sin(2 * np.pi * traj.square_duration / traj.square_period))
    add([[x_end], [y_push], [z_h]], starts[6] + 1.0)  # "end": held from here on

    return PiecewisePolynomial(pieces, breaks), _phase_trajectory(starts)


def _phase_trajectory(starts: np.ndarray) -> PiecewisePolynomial:
    """The phase index as a zero-order hold at the phase start times."""
    phase_breaks, phase_values = [], []
    for k, t in enumerate(starts):
        if phase_breaks and t == phase_breaks[-1]:  # zero-length phase: the later one wins
            phase_values[-1] = k
        else:
            phase_breaks.append(float(t))
            phase_values.append(k)
    phase_breaks.append(phase_breaks[-1] + 1.0)
    phase_values.append(phase_values[-1])
    return PiecewisePolynomial.ZeroOrderHold(phase_breaks, np.array([phase_values], float))


def push_setpoint_trajectory(
    force: ForceControlParams, *, t_on: float, nominal: float, end: float
) -> PiecewisePolynomial:
    """:func:`push_setpoint` as a 1x1 PiecewisePolynomial (constants and one linear ramp)."""
    pieces: list[np.ndarray] = []
    breaks: list[float] = [0.0]

    def add(coefficients: list[float], until: float) -> None:
        if until > breaks[-1]:
            pieces.append(np.array([[Polynomial(np.asarray(coefficients, dtype=float))]]))
            breaks.append(until)

    add([nominal], t_on)
    ramp = force.ramp_duration
    if ramp > 0:
        add([nominal, (force.setpoint - nominal) / ramp], t_on + ramp)
    times = [*force.step_times, max(end, t_on + ramp, *force.step_times) + 1.0]
    add([force.setpoint], times[0])
    for k, step_force in enumerate(force.step_forces):
        add([step_force], times[k + 1])
    return PiecewisePolynomial(pieces, breaks)


class TrajectorySource(Diagram):
    """The impedance set point D: position and velocity of E's target in W, and the phase.

    A Diagram of Drake ``TrajectorySource`` s playing :func:`set_point_trajectory` (p_WD and
    its derivative v_WD, demultiplexed) and the phase index: no Python runs per step.

    .. pydrake_system::
        name: TrajectorySource
        output_ports:
        - p_WD
        - v_WD
        - phase
        - F_push_d
    """

    def __init__(
        self, traj: TrajectoryParams, *, p_WE0: np.ndarray, wall_y: float,
        force: ForceControlParams | None = None, nominal_push: float = 0.0,
    ):
        super().__init__()
        self._starts = phase_start_times(traj)
        position, phase = set_point_trajectory(traj, p_WE0=p_WE0, wall_y=wall_y)
        push = push_setpoint_trajectory(force or ForceControlParams(), t_on=self._starts[3],
                                        nominal=nominal_push, end=self._starts[-1])
        builder = DiagramBuilder()
        set_point = builder.AddNamedSystem(
            "set_point", DrakeTrajectorySource(position, output_derivative_order=1))
        split = builder.AddNamedSystem("split", Demultiplexer([3, 3]))
        phase_source = builder.AddNamedSystem("phase", DrakeTrajectorySource(phase))
        builder.Connect(set_point.get_output_port(), split.get_input_port())
        builder.ExportOutput(split.get_output_port(0), "p_WD")
        builder.ExportOutput(split.get_output_port(1), "v_WD")
        builder.ExportOutput(phase_source.get_output_port(), "phase")
        push_source = builder.AddNamedSystem("push_setpoint", DrakeTrajectorySource(push))
        builder.ExportOutput(push_source.get_output_port(), "F_push_d")
        builder.BuildInto(self)

    def end_time(self) -> float:
        """Time [s] at which the last phase (square) ends."""
        return float(self._starts[-1])
