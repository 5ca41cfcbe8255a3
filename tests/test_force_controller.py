"""Force control along the wall normal: pure functions, the block, and the closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator

from hexsep.errors import ConfigError
from hexsep.physics.trajectory import phase_start_times, push_setpoint
from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate
from hexsep.systems.force_controller import (
    ForceController,
    admittance_step,
    contact_loss_step,
    effective_stiffness,
    minimum_offset,
    push_from_force,
)
from hexsep.systems.trajectory import push_setpoint_trajectory

# Default timeline: take-off 8 s, hover 10 s, approach 4 s: sinus 1 (and the loop) from 22 s.
T_ON = 22.0


def test_push_from_force_against_drake_rotation():
    rpy = RollPitchYaw(0.1, -0.2, 1.3)
    R_WB = RotationMatrix(rpy).matrix()
    F_B = np.array([0.4, -2.0, 0.7])
    expected = -(RotationMatrix(rpy).multiply(F_B))[1]  # minus the world-y component
    assert push_from_force(F_B.tolist(), R_WB) == pytest.approx(expected, abs=1e-12)
    # Yawed by 90 deg, body -x points along world -y: a force -5 N along body x is a 5 N push.
    R_yaw = RotationMatrix.MakeZRotation(math.pi / 2).matrix()
    assert push_from_force([-5.0, 0.0, 0.0], R_yaw) == pytest.approx(5.0, abs=1e-12)


def test_effective_stiffness_is_the_series_spring():
    assert effective_stiffness(20.0, 2260.0) == pytest.approx(1.0 / (1 / 20 + 1 / 2260))


def test_admittance_on_a_static_spring_is_the_discrete_first_order_response():
    """On F = K (Delta), gain omega/K gives F_k = F_d (1 - (1 - omega T)^k) exactly."""
    K, omega, T, F_d = 19.8, 2.0, 0.01, 3.0
    offset, forces = 0.0, []
    for _ in range(300):
        offset = admittance_step(offset, F_d, K * offset, gain=omega / K, period=T,
                                 min_offset=-10.0, max_offset=10.0)
        forces.append(K * offset)
    k = np.arange(1, 301)
    np.testing.assert_allclose(forces, F_d * (1 - (1 - omega * T) ** k), rtol=1e-12)


def test_admittance_clips_to_the_bounds():
    bounds = dict(gain=1.0, period=0.01, min_offset=-0.2, max_offset=0.5)
    assert admittance_step(0.49, 100.0, 0.0, **bounds) == 0.5
    assert admittance_step(-0.19, -100.0, 0.0, **bounds) == -0.2


def test_minimum_offset_keeps_the_impedance_push_and_never_pushes_forward():
    # K_eff 20 N/m, 0.25 m behind the wall: 1 N needs 0.05 m of depth, so retract by 0.2 m.
    assert minimum_offset(1.0, 20.0, 0.25) == pytest.approx(-0.2)
    assert minimum_offset(1.0, 20.0, -0.3) == 0.0  # set point short of the wall: no push


def test_contact_loss_after_loss_time_and_rearm_with_hysteresis():
    lost, below, flags = False, 0.0, []
    for F_hat in [3.0, 0.1, 0.1, 0.1, 0.1, 0.6, 0.9, 1.1, 0.1]:
        lost, below, new = contact_loss_step(lost, below, F_hat, threshold=0.5, loss_time=0.03,
                                             period=0.01)
        flags.append((lost, new))
    # Lost on the third sample below 0.5 N; 0.6 and 0.9 N (< 2 x 0.5) do not re-arm; 1.1 N does.
    assert flags == [(False, False), (False, False), (False, False), (True, True),
                     (True, False), (True, False), (True, False), (False, False),
                     (False, False)]


def test_push_setpoint_profile_and_its_trajectory_agree():
    scenario = LoadScenario("no_disturbance", overrides=[
        "{force_control: {setpoint: 6.0, ramp_duration: 2.0, step_times: [30.0, 34.0], "
        "step_forces: [8.0, 4.0]}}"])
    f = scenario.force_control
    trajectory = push_setpoint_trajectory(f, t_on=T_ON, nominal=5.0, end=67.0)
    hand = {0.0: 5.0, 21.9: 5.0, 22.0: 5.0, 23.0: 5.5, 24.0: 6.0, 29.9: 6.0, 30.0: 8.0,
            33.9: 8.0, 34.0: 4.0, 80.0: 4.0}
    for t, expected in hand.items():
        assert push_setpoint(t, f, t_on=T_ON, nominal=5.0) == pytest.approx(expected)
        assert trajectory.value(t)[0, 0] == pytest.approx(expected, abs=1e-12)


def _block(**overrides):
    kwargs = dict(enabled=True, gain=0.1, period=0.01, t_on=0.05, max_force=15.0,
                  min_offset=-0.5, max_offset=0.5, loss_detection=True, loss_threshold=0.5,
                  loss_time=0.2)
    kwargs.update(overrides)
    return ForceController(**kwargs)


def _fixed_context(block, F_B, F_d, yaw=0.0):
    context = block.CreateDefaultContext()
    q = RotationMatrix.MakeZRotation(yaw).ToQuaternion()
    x = np.zeros(13)
    x[0:4] = [q.w(), q.x(), q.y(), q.z()]
    block.GetInputPort("F_feedback").FixValue(context, np.asarray(F_B, float))
    block.GetInputPort("plant_state").FixValue(context, x)
    block.GetInputPort("F_push_d").FixValue(context, [F_d])
    return context


def test_block_ports_and_integration_after_t_on():
    block = _block()
    assert [block.get_input_port(i).get_name() for i in range(3)] == [
        "F_feedback", "plant_state", "F_push_d"]
    assert block.GetOutputPort("p_WD_offset").size() == 3
    context = _fixed_context(block, [0.0, -3.0, 0.0], 5.0)  # a 3 N push measured, 5 N asked
    simulator = Simulator(block, context)
    simulator.AdvanceTo(0.0401)  # updates at 0, 0.01, ..., 0.04: before t_on, nothing moves
    np.testing.assert_array_equal(block.GetOutputPort("p_WD_offset").Eval(context), np.zeros(3))
    simulator.AdvanceTo(0.1001)  # updates at 0.05 ... 0.10: six steps of T gain (5 - 3)
    offset = block.GetOutputPort("p_WD_offset").Eval(context)
    np.testing.assert_allclose(offset, [0.0, 6 * 0.01 * 0.1 * 2.0, 0.0], rtol=1e-12)
    loop = ForceController.unpack(block.GetOutputPort("force_loop").Eval(context))
    assert loop["F_hat"] == pytest.approx(3.0) and loop["lost"] == 0.0


def test_block_clamps_the_commanded_force_to_the_bound():
    block = _block(max_force=6.0, t_on=0.0)
    context = _fixed_context(block, [0.0, 0.0, -0.0], 50.0, yaw=0.0)
    block.GetInputPort("F_feedback").FixValue(context, [0.0, -4.0, 0.0])
    Simulator(block, context).AdvanceTo(0.0001)  # one update at t = 0
    offset = block.GetOutputPort("p_WD_offset").Eval(context)[1]
    assert offset == pytest.approx(0.01 * 0.1 * (6.0 - 4.0))  # 6 N, not 50 N


def test_block_stops_and_resets_on_contact_loss():
    block = _block(t_on=0.0)
    context = _fixed_context(block, [0.0, 0.0, 0.0], 5.0)  # no push measured at all
    simulator = Simulator(block, context)
    simulator.AdvanceTo(0.1501)  # 16 updates: integrating, the timer below 0.2 s
    assert block.GetOutputPort("p_WD_offset").Eval(context)[1] > 0.0
    simulator.AdvanceTo(0.3001)
    loop = ForceController.unpack(block.GetOutputPort("force_loop").Eval(context))
    assert loop["lost"] == 1.0 and loop["losses"] == 1.0
    np.testing.assert_array_equal(block.GetOutputPort("p_WD_offset").Eval(context), np.zeros(3))


def test_disabled_block_never_moves_the_set_point():
    block = _block(enabled=False, t_on=0.0)
    context = _fixed_context(block, [0.0, 0.0, 0.0], 5.0)
    Simulator(block, context).AdvanceTo(1.0)
    np.testing.assert_array_equal(block.GetOutputPort("p_WD_offset").Eval(context), np.zeros(3))


def test_disabled_block_reports_the_push_when_read_and_has_no_update():
    """Off, the block costs nothing per step: no periodic event, and force_loop is the
    feedback's push at the instant it is read. Yaw 90 deg maps B's -x onto W's -y, so a force
    of -2 N along x in B is a 2 N push on the wall (n_W = +y)."""
    block = _block(enabled=False, t_on=0.0)
    assert block.GetUniquePeriodicDiscreteUpdateAttribute() is None
    context = _fixed_context(block, [-2.0, 0.0, 0.0], 5.0, yaw=np.pi / 2)
    loop = ForceController.unpack(block.GetOutputPort("force_loop").Eval(context))
    assert loop["F_hat"] == pytest.approx(2.0, abs=1e-12)
    assert loop["lost"] == loop["losses"] == loop["held"] == 0.0
    block.GetInputPort("F_feedback").FixValue(context, [0.0, 0.0, 0.0])
    assert ForceController.unpack(
        block.GetOutputPort("force_loop").Eval(context))["F_hat"] == 0.0
    on = _block().GetUniquePeriodicDiscreteUpdateAttribute()  # on: every period
    assert on is not None and on.period_sec() == pytest.approx(0.01)


@pytest.mark.parametrize("override, field", [
    ("{force_control: {feedback: sensor}}", "force_control.feedback"),
    ("{force_control: {feedback: truth, bandwidth: -1.0}}", "force_control.bandwidth"),
    ("{force_control: {feedback: truth, bandwidth: 150.0}}", r"force_control.bandwidth \* period"),
    ("{force_control: {feedback: raw, bandwidth: 20.0}}", "observer's force gain"),
    ("{force_control: {feedback: truth, setpoint: 20.0}}", "force_control.setpoint"),
    ("{force_control: {step_times: [40.0], step_forces: [16.0]}}",
     r"force_control.step_forces\[0\]"),
    ("{force_control: {step_times: [40.0, 35.0], step_forces: [6.0, 7.0]}}",
     "force_control.step_times"),
    ("{force_control: {step_times: [40.0], step_forces: []}}", "force_control.step_times"),
    ("{force_control: {step_times: [23.0], step_forces: [6.0]}}", "after the ramp"),
    ("{force_control: {period: 0.0}}", "force_control.period"),
    ("{force_control: {min_force: 6.0}}", "force_control.min_force"),
    ("{force_control: {feedback: truth, max_offset: .nan}}", "force_control.max_offset"),
    ("{force_control: {feedback: truth}, controller: {stiffness_translation: [20, 0, 20]}}",
     r"stiffness_translation\[1\]"),
    ("{force_control: {feedback: truth, max_force: 4.0, setpoint: 3.0}}", "exceeds max_force"),
])
def test_bad_force_control_input_is_refused_with_the_field(override, field):
    with pytest.raises(ConfigError, match=field):
        LoadScenario("wind_45", overrides=[override])


# Closed loop. A steady push: no sinusoid along the wall, so only the normal force moves.
STEADY = "{trajectory: {sinus1_amplitude: 0.0}}"


def _push_series(run):
    s = run.series
    return s["t"], s["push"], s["F_push_d"]


@pytest.fixture(scope="module")
def step_run():
    """No wind, truth feedback, a 5 -> 7 N step at 27 s (loop bandwidth 2 rad/s)."""
    return Simulate(LoadScenario("no_disturbance", overrides=[
        STEADY, "{duration: 31.0}",
        "{force_control: {feedback: truth, step_times: [27.0], step_forces: [7.0]}}"]),
        plots=False)


def test_step_response_with_truth_feedback_has_the_designed_bandwidth(step_run):
    """The push follows the designed discrete first-order loop, 7 - 2 (1 - omega T)^k.

    The design assumes a static plant (F = K_eff shift); the motors' first-order lag
    (motor_time_constant, 20 ms) and the discrete plant's zero-order hold (half a plant step
    on average) delay it, so the model is shifted by that lag. Tolerance 0.05 N, 2.5 % of the
    step: what is left is the contact's 30 rad/s mode.
    """
    t, push, F_d = _push_series(step_run)
    s = step_run.scenario
    lag = s.hexarotor.motor_time_constant + 0.5 * s.plant.time_step
    after = (t >= 27.0) & (t <= 31.0)
    tau = t[after] - 27.0 - lag
    expected = 7.0 - 2.0 * np.where(tau >= 0, (1 - 2.0 * 0.01) ** (tau / 0.01), 1.0)
    assert np.max(np.abs(push[after] - expected)) < 0.05
    # Rise to 63 % of the step within 10 % of 1/omega = 0.5 s.
    t63 = t[after][np.argmax(push[after] >= 5.0 + 0.632 * 2.0)] - 27.0
    assert t63 == pytest.approx(0.5, rel=0.1)
    np.testing.assert_allclose(F_d[after], 7.0)


def _steady_wind(feedback: str, *extra: str):
    return Simulate(LoadScenario("wind_45", overrides=[
        STEADY, "{duration: 33.0}", "{wind: {sine_amplitude: 0.0, noise_amplitude: 0.0}}",
        f"{{force_control: {{feedback: {feedback}}}}}", *extra]), plots=False)


def _mean_push_error(run, start=28.0):
    t, push, F_d = _push_series(run)
    window = t >= start
    return float(np.mean(push[window] - F_d[window]))


def test_truth_feedback_has_zero_steady_push_error_in_constant_wind():
    run = _steady_wind("truth")
    assert abs(_mean_push_error(run)) < 0.02


def test_raw_feedback_keeps_the_winds_projection_on_the_wall_normal():
    """Raw feedback holds -n.(F_inte + F_aero) = F_d, so the push is off by n.F_aero = A sin 45."""
    run = _steady_wind("raw")
    assert _mean_push_error(run) == pytest.approx(2.0 * math.sin(math.radians(45)), abs=0.03)


def test_separated_feedback_pushes_off_by_the_hand_computed_hover_baseline_error():
    """Separated feedback with the hover baseline, in the constant wind, the interaction (and
    so the separated estimate) from 22.7 s after a 3 s calibration. The loop's integrator
    holds the fed-back push -n.F_inte_hat at F_d, so the steady push error is the estimate's
    error along the wall normal, (F_inte_hat - F_inte)_y. That error is computed here by hand
    from the logged samples: F_obse_y minus its mean over the hover window (from 8 s to the
    trigger sample), minus the true F_inte_y. A constant wind at a constant attitude is the
    hover baseline's best case: the error is the observer's change since hover, measured
    2.8 mN, where raw feedback is off by A sin 45 = 1.41 N (test above). Bounds: the loop's
    steady state, 1e-3 N (measured std 6e-6 N over the window); the figure itself under
    0.02 N, as truth feedback's."""
    run = _steady_wind("separated",
                       "{separation: {method: hover_baseline, calibration_duration: 3.0}}")
    s = run.series
    t, push, F_d = _push_series(run)
    phase_next = np.r_[s["phase"][1:], -1]  # the logged phase is the one before each sample
    hover = (t >= 8.0 - 1e-9) & (phase_next == 0)
    assert 200 < hover.sum() < 240 and t[hover][-1] > 19.0
    window = t >= 28.0
    assert (s["phase"][window] == 2).all()
    baseline_error = s["F_obse"][window, 1] - s["F_obse"][hover, 1].mean() - s["F_inte"][window, 1]
    push_error = push[window] - F_d[window]
    assert np.mean(push_error) == pytest.approx(np.mean(baseline_error), abs=1e-3)
    assert abs(np.mean(push_error)) < 0.02
    assert run.summary["force_control"]["contact_losses"] == 0


def test_contact_loss_detector_keeps_the_loop_from_pushing_into_free_air():
    """A set point 0.3 m short of the wall: the loop must stop instead of moving it forward."""
    common = [STEADY, "{duration: 30.0}", "{trajectory: {push_depth: -0.3}}"]
    guarded = Simulate(LoadScenario("no_disturbance", overrides=[
        *common, "{force_control: {feedback: truth}}"]), plots=False)
    s = guarded.series
    assert guarded.summary["force_control"]["detector_losses"] == 1
    assert np.max(s["push"]) == 0.0  # never touched the wall
    gain = 2.0 / effective_stiffness(20.0, 2260.0)
    assert np.max(s["push_offset"]) <= gain * 5.0 * (0.2 + 0.01) + 1e-9
    assert s["push_offset"][-1] == 0.0 and s["contact_lost"][-1] == 1.0
    unguarded = Simulate(LoadScenario("no_disturbance", overrides=[
        *common, "{force_control: {feedback: truth, contact_loss_detection: false}}"]),
        plots=False)
    assert np.max(unguarded.series["push_offset"]) == pytest.approx(0.5)  # held by the bound


@pytest.mark.slow
@pytest.mark.parametrize("feedback", ["none", "raw", "separated", "truth"])
def test_no_instability_or_contact_loss_with_any_feedback_on_wind_45(feedback, wind_45_run):
    run = wind_45_run if feedback == "none" else Simulate(LoadScenario(
        "wind_45", overrides=[f"{{force_control: {{feedback: {feedback}}}}}"]), plots=False)
    fc = run.summary["force_control"]
    assert run.summary["diverged"] is None
    assert fc["feedback"] == feedback
    assert fc["contact_losses"] == 0 and fc["samples_out_of_contact"] == 0
    assert fc["detector_losses"] == 0
    assert np.max(np.abs(run.series["push_offset"])) < 0.5  # never on the anti-windup bound


def test_phase_start_matches_t_on():
    assert phase_start_times(LoadScenario("wind_45").trajectory)[3] == T_ON


def test_block_holds_its_last_action_while_the_feedback_has_no_estimate():
    """feedback_valid 0 (the separator before its first separated sample): no update, the
    plain impedance before the first estimate, the last shift after; the held time counted."""
    block = _block(t_on=0.0, loss_detection=False)
    context = _fixed_context(block, [0.0, -3.0, 0.0], 5.0)
    valid = block.GetInputPort("feedback_valid")
    valid.FixValue(context, [0.0])
    simulator = Simulator(block, context)
    simulator.AdvanceTo(0.0501)  # six updates without an estimate
    np.testing.assert_array_equal(block.GetOutputPort("p_WD_offset").Eval(context), np.zeros(3))
    loop = ForceController.unpack(block.GetOutputPort("force_loop").Eval(context))
    assert loop["held"] == pytest.approx(6 * 0.01)
    valid.FixValue(context, [1.0])
    simulator.AdvanceTo(0.0801)  # three updates with one: T gain (5 - 3) each
    offset = block.GetOutputPort("p_WD_offset").Eval(context)[1]
    assert offset == pytest.approx(3 * 0.01 * 0.1 * 2.0)
    valid.FixValue(context, [0.0])
    block.GetInputPort("F_feedback").FixValue(context, [0.0, -100.0, 0.0])  # ignored
    simulator.AdvanceTo(0.2001)
    assert block.GetOutputPort("p_WD_offset").Eval(context)[1] == pytest.approx(offset)
