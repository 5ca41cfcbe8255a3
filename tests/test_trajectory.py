"""Trajectory: the phases of SPEC §3.4."""

import numpy as np
import pytest

from hexsep.physics.trajectory import PHASE_NAMES, desired_state, phase_start_times
from hexsep.scenario import TrajectoryParams

TRAJ = TrajectoryParams()
P_WE0 = np.array([0.0, 0.5, 0.0])


def _at(t, traj=TRAJ):
    return desired_state(t, traj, p_WE0=P_WE0, wall_y=5.0)


def test_phase_times_follow_durations():
    starts = phase_start_times(TRAJ)
    np.testing.assert_allclose(np.diff(starts), [8, 10, 4, 15, 15, 15])
    for k, name in enumerate(PHASE_NAMES[:6]):
        assert _at(starts[k] + 0.5)[2] == k, name
    assert _at(starts[-1] + 1.0)[2] == 6


def test_takeoff_starts_at_tip_and_ends_at_hover_point():
    p0, v0, _ = _at(0.0)
    np.testing.assert_allclose(p0, P_WE0)
    np.testing.assert_allclose(v0, 0.0)
    p, v, phase = _at(12.0)
    np.testing.assert_allclose(p, [0.0, 5.0 - TRAJ.hover_gap, TRAJ.hover_height])
    np.testing.assert_allclose(v, 0.0)


def test_push_set_point_behind_the_wall_and_y_z_constant_in_contact():
    starts = phase_start_times(TRAJ)
    for t in np.linspace(starts[3], starts[6] - 1e-6, 50):
        p, _, _ = _at(t)
        assert p[1] == pytest.approx(5.0 + TRAJ.push_depth)
        assert p[2] == pytest.approx(TRAJ.hover_height)


def test_sinus_and_square_amplitudes_grow():
    starts = phase_start_times(TRAJ)
    amplitude = {}
    for k in (3, 4, 5):
        xs = [_at(t)[0][0] for t in np.linspace(starts[k], starts[k + 1] - 1e-6, 400)]
        amplitude[k] = max(np.abs(xs))
    assert amplitude[3] == pytest.approx(TRAJ.sinus1_amplitude, rel=0.01)
    assert amplitude[4] == pytest.approx(TRAJ.sinus2_amplitude, rel=0.01)
    assert amplitude[5] == pytest.approx(TRAJ.square_amplitude)
    assert amplitude[3] < amplitude[4] < amplitude[5]


def test_velocity_is_the_derivative_of_position():
    for t in [3.0, 19.5, 25.3, 40.1]:
        h = 1e-6
        numeric = (_at(t + h)[0] - _at(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(_at(t)[1], numeric, atol=1e-5)


# The experiments' path (§5.1.3): set points moved in steps, as through a GUI -------------
EXP = TrajectoryParams(kind="experiment", approach_duration=6.0, square_duration=0.0)
SLIDE = TrajectoryParams(kind="experiment", approach_duration=6.0, square_duration=0.0,
                         slide_amplitude=0.3)


def test_experiment_path_moves_in_clicks_of_the_gui_step():
    from hexsep.physics.trajectory import experiment_clicks

    times, points = experiment_clicks(EXP, wall_y=5.0)
    starts = phase_start_times(EXP)
    np.testing.assert_allclose(points[0], [0.0, 4.8, 1.0])  # hover, tip 0.2 m from the wall
    steps = np.diff(points, axis=0)
    moved = np.abs(steps).max(axis=1)
    assert np.all(np.count_nonzero(np.abs(steps) > 1e-12, axis=1) <= 1)  # one axis a click
    assert np.all(moved <= EXP.gui_step + 1e-12)
    # the push: y steps to wall + push_depth before the calibration starts
    approach = [p for t, p in zip(times, points, strict=True) if starts[2] <= t < starts[3]]
    assert approach[-1][1] == pytest.approx(5.0 + EXP.push_depth)
    # while pushing the set point only nudges along the wall, by one step at most
    pushing = points[[starts[3] <= t for t in times]]
    np.testing.assert_allclose(pushing[:, 1], 5.25)
    assert np.abs(pushing[:, 0]).max() == pytest.approx(EXP.gui_step)
    assert np.abs(pushing[:, 2] - 1.0).max() == pytest.approx(EXP.gui_step)
    assert np.all(np.diff(times) > 0)


def test_slide_reaches_both_ends_along_x_only():
    from hexsep.physics.trajectory import experiment_clicks

    times, points = experiment_clicks(SLIDE, wall_y=5.0)
    starts = phase_start_times(SLIDE)
    sliding = points[[t > starts[4] for t in times]]
    assert sliding[:, 0].max() == pytest.approx(0.3)
    assert sliding[:, 0].min() == pytest.approx(-0.3)
    np.testing.assert_allclose(sliding[:, 1:], [[5.25, 1.0]] * len(sliding))
    assert np.abs(np.diff(sliding[:, 0])).max() == pytest.approx(SLIDE.slide_step)


@pytest.mark.parametrize("traj", [EXP, SLIDE])
def test_experiment_trajectory_source_plays_the_clicks(traj):
    from hexsep.systems.trajectory import set_point_trajectory

    position, _ = set_point_trajectory(traj, p_WE0=P_WE0, wall_y=5.0)
    rng = np.random.default_rng(1)
    for t in rng.uniform(0.0, phase_start_times(traj)[-1] + 2.0, 200):
        p, v, _ = desired_state(t, traj, p_WE0=P_WE0, wall_y=5.0)
        np.testing.assert_allclose(position.value(t).ravel(), p, atol=1e-12)
        np.testing.assert_allclose(position.EvalDerivative(t, 1).ravel(), v, atol=1e-9)


# The identification pattern in the hover: amplitude * g(2 pi f tau), g = 4 / (3 sqrt 3)
# (sin theta - sin(2 theta) / 2), one period of 5 s from 1 s into the hover ---------------
def _pattern_traj(**fields):
    from hexsep.scenario import IdentPatternParams

    return TrajectoryParams(ident_pattern=IdentPatternParams(enabled=True, **fields))


PATTERN = _pattern_traj()  # amplitude [0.6, 0, 0.3] m, 0.2 Hz, 1 period, start 1 s
HOVER_POINT = np.array([0.0, 5.0 - TRAJ.hover_gap, TRAJ.hover_height])
T_0 = 8.0 + 1.0  # take-off 8 s, then start 1 s


@pytest.mark.parametrize("tau, g, dg", [
    (0.0, 0.0, 0.0),  # at rest at its start
    (1.25, 4 / (3 * np.sqrt(3)), 4 / (3 * np.sqrt(3))),  # theta = pi/2: K (1 - 0), K (0 + 1)
    (5.0 / 3.0, 1.0, 0.0),  # theta = 2 pi/3: the peak, g = K 3 sqrt(3)/4 = 1, at rest
    (2.5, 0.0, -8 / (3 * np.sqrt(3))),  # theta = pi: through the centre at the peak speed
    (10.0 / 3.0, -1.0, 0.0),  # theta = 4 pi/3: the other peak
    (5.0, 0.0, 0.0),  # at rest at its end
])
def test_pattern_position_and_velocity_at_chosen_times(tau, g, dg):
    p, v, phase = desired_state(T_0 + tau, PATTERN, p_WE0=P_WE0, wall_y=5.0)
    amplitude = np.array([0.6, 0.0, 0.3])
    omega = 2 * np.pi * 0.2
    assert phase == 1
    np.testing.assert_allclose(p, HOVER_POINT + g * amplitude, atol=1e-12)
    np.testing.assert_allclose(v, dg * omega * amplitude, atol=1e-12)


def test_pattern_starts_and_ends_at_rest_continuously():
    """Offset, velocity and acceleration are 0 at both ends: the offset grows as tau^3."""
    h = 1e-3
    for t_end, inside in [(T_0, T_0 + h), (T_0 + 5.0, T_0 + 5.0 - h)]:
        for t in (t_end - h, t_end, t_end + h):
            p, v, _ = desired_state(t, PATTERN, p_WE0=P_WE0, wall_y=5.0)
            # g ~ K theta^3 / 2 near the ends: 1.5e-9 m and 3.6e-6 m/s at theta = 2 pi f h
            assert np.abs(p - HOVER_POINT).max() < 1e-8
            assert np.abs(v).max() < 1e-5
        p_in, v_in, _ = desired_state(inside, PATTERN, p_WE0=P_WE0, wall_y=5.0)
        assert np.abs(v_in).max() > 0  # and it does move inside


def test_pattern_peaks_at_its_amplitude_with_zero_mean_and_the_stated_peak_speed():
    from hexsep.physics.trajectory import PATTERN_PEAK_SPEED

    t = np.linspace(T_0, T_0 + 5.0, 20001)
    states = [desired_state(ti, PATTERN, p_WE0=P_WE0, wall_y=5.0) for ti in t]
    offset = np.array([s[0] for s in states]) - HOVER_POINT
    speed = np.linalg.norm([s[1] for s in states], axis=1)
    np.testing.assert_allclose(offset.max(axis=0), [0.6, 0.0, 0.3], rtol=1e-6)
    np.testing.assert_allclose(offset.min(axis=0), [-0.6, 0.0, -0.3], rtol=1e-6)
    np.testing.assert_allclose(offset.mean(axis=0), 0.0, atol=1e-4)
    peak = PATTERN_PEAK_SPEED * 2 * np.pi * 0.2 * np.hypot(0.6, 0.3)
    assert speed.max() == pytest.approx(peak, rel=1e-6) and peak == pytest.approx(1.2978, 1e-4)


def test_pattern_velocity_is_the_derivative_of_position():
    for t in np.linspace(T_0 + 0.1, T_0 + 4.9, 13):
        h = 1e-6
        p_plus = desired_state(t + h, PATTERN, p_WE0=P_WE0, wall_y=5.0)[0]
        p_minus = desired_state(t - h, PATTERN, p_WE0=P_WE0, wall_y=5.0)[0]
        v = desired_state(t, PATTERN, p_WE0=P_WE0, wall_y=5.0)[1]
        np.testing.assert_allclose(v, (p_plus - p_minus) / (2 * h), atol=1e-7)


def test_pattern_is_off_by_default_and_the_hover_holds_still():
    for t in np.linspace(8.0, 18.0 - 1e-6, 101):
        p, v, _ = _at(t)
        np.testing.assert_allclose(p, HOVER_POINT)
        np.testing.assert_allclose(v, 0.0)


@pytest.mark.parametrize("traj", [PATTERN, _pattern_traj(
    amplitude=[-0.3, 0.05, 0.2], frequency=0.7, periods=3, start=0.5, settle=0.0)])
def test_trajectory_source_plays_the_pattern_exactly(traj):
    """The Drake block's PiecewisePolynomial (Taylor pieces) equals desired_state at the
    separation's sample times and at random times, and its derivative equals v_WD."""
    from hexsep.systems.trajectory import set_point_trajectory

    position, _ = set_point_trajectory(traj, p_WE0=P_WE0, wall_y=5.0)
    starts = phase_start_times(traj)
    samples = np.arange(0.0, starts[3], 0.05)  # take-off, hover (pattern), approach
    random = np.random.default_rng(2).uniform(starts[1], starts[2], 300)
    for t in np.concatenate([samples, random]):
        p, v, _ = desired_state(t, traj, p_WE0=P_WE0, wall_y=5.0)
        np.testing.assert_allclose(position.value(t).ravel(), p, atol=1e-13)
        np.testing.assert_allclose(position.EvalDerivative(t, 1).ravel(), v, atol=1e-12)


def test_the_separation_hover_window_starts_after_the_pattern_and_its_settle():
    from hexsep.physics.trajectory import hover_window_start, pattern_times

    assert hover_window_start(TRAJ) == 8.0
    assert pattern_times(PATTERN) == (9.0, 14.0)
    assert hover_window_start(PATTERN) == pytest.approx(15.0)
    assert hover_window_start(_pattern_traj(periods=2, frequency=0.4, settle=0.5)) == \
        pytest.approx(8.0 + 1.0 + 5.0 + 0.5)


def test_trajectory_block_outputs_the_pattern_at_the_sample_times():
    """The Drake block itself (p_WD, v_WD ports) against desired_state, every 50 ms."""
    from hexsep.systems.trajectory import TrajectorySource

    block = TrajectorySource(PATTERN, p_WE0=P_WE0, wall_y=5.0)
    context = block.CreateDefaultContext()
    p_port, v_port = block.GetOutputPort("p_WD"), block.GetOutputPort("v_WD")
    moved = 0.0
    for t in np.arange(8.0, 18.0 + 1e-9, 0.05):
        context.SetTime(t)
        p, v, _ = desired_state(t, PATTERN, p_WE0=P_WE0, wall_y=5.0)
        np.testing.assert_allclose(p_port.Eval(context), p, atol=1e-13)
        np.testing.assert_allclose(v_port.Eval(context), v, atol=1e-12)
        moved = max(moved, float(np.abs(v).max()))
    assert moved > 1.0  # the x velocity peaks at 8 / (3 sqrt 3) * 2 pi 0.2 * 0.6 = 1.16 m/s
