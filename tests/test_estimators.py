"""The streaming estimator interface: every method on known mixtures, bad samples, and the
in-loop block against a hand computation of the hover baseline."""

from __future__ import annotations

import numpy as np
import pytest
from mixtures import T_S, mixture_records, run_records  # noqa: E402 (tests/mixtures.py)

from hexsep.scenario import LoadScenario
from hexsep.separation import ESTIMATORS, Estimator, make_estimator, register_estimator
from hexsep.separation.phases import (
    CALIBRATION,
    HOVER,
    INTERACTION,
    TAKEOFF,
    PhaseConfig,
    PhaseState,
    next_phase,
)
from hexsep.separation.step import initial_separator_state, separator_step
from hexsep.separation.stream import ESTIMATORS as STREAM_ESTIMATORS
from hexsep.separation.stream import make_record, pass_through
from hexsep.simulate import Simulate


def test_registered_methods_include_the_ported_ones():
    assert {"thesis", "centred", "hover_baseline"} <= set(ESTIMATORS)
    assert ESTIMATORS is STREAM_ESTIMATORS
    with pytest.raises(ValueError, match="unknown separation method 'nope'; known methods:"):
        make_estimator("nope")


@pytest.mark.parametrize("method", sorted(ESTIMATORS))
def test_every_method_passes_through_before_interaction(method):
    records, _ = mixture_records()
    state, inte, aero = run_records(method, records)
    F = np.array([r.F for r in records])
    before = np.array([r.phase != INTERACTION for r in records])
    np.testing.assert_array_equal(inte[before], F[before])
    np.testing.assert_array_equal(aero[before], 0.0)
    assert state.bad_samples == 0 and state.failures == 0


def test_hover_baseline_subtracts_the_hover_mean():
    records, _ = mixture_records()
    _, inte, _ = run_records("hover_baseline", records)
    F = np.array([r.F for r in records])
    hover = F[:200]
    mean = [sum(hover[:, j]) / len(hover) for j in range(3)]  # by hand, not np.mean
    np.testing.assert_allclose(inte[500:], F[500:] - mean, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["centred", "thesis"])
def test_ica_methods_recover_the_contact_of_a_known_mixture(method):
    """Three sources in three channels, the wind alone in hover: the wind IC is removed."""
    records, F_inte = mixture_records()
    state, inte, _ = run_records(method, records)
    err = inte[500:] - F_inte[500:]
    wind_error = np.array([r.F for r in records])[500:] - F_inte[500:]
    if method == "centred":
        # Fluctuation and offset right: the error is a small fraction of the wind's.
        assert np.sqrt(np.mean(err**2)) < 0.15 * np.sqrt(np.mean(wind_error**2))
    else:
        # The thesis's offset mu keeps the calibration mean of the wind (and, with the
        # chosen IC zeroed, part of the contact's mean); its fluctuations are removed.
        centred = err - err.mean(axis=0)
        wind_fluct = wind_error - wind_error.mean(axis=0)
        assert np.sqrt(np.mean(centred**2)) < 0.15 * np.sqrt(np.mean(wind_fluct**2))
    assert state.method.fit is not None


@pytest.mark.parametrize("method", sorted(ESTIMATORS))
def test_nan_samples_are_recorded_and_never_stop_the_loop(method):
    records, _ = mixture_records()
    bad = [50, 350, 650]
    for k in bad:
        r = records[k]
        records[k] = make_record(r.t, r.phase, np.r_[r.tau, np.nan, r.F[1], r.F[2]],
                                 r.rotor_speeds, r.q_WB, r.w_B, r.v_B, r.rotor_power)
    state, inte, aero = run_records(method, records)
    assert state.bad_samples == len(bad)
    assert "non-finite" in state.events[0] and "t = 2.500 s" in state.events[0]
    assert np.isnan(inte[650, 0]) and np.all(aero[650] == 0)  # passed through
    good = np.ones(len(records), bool)
    good[bad] = False
    assert np.all(np.isfinite(inte[good]))


@pytest.mark.parametrize("method", sorted(ESTIMATORS))
def test_short_or_rank_deficient_windows_are_recorded_and_passed_through(method):
    # Two hover and three calibration samples: too short for any fit.
    records, _ = mixture_records(n_prio=2, n_cali=3, n_inte=20)
    state, inte, _ = run_records(method, records)
    F = np.array([r.F for r in records])
    if method == "hover_baseline":  # needs only one hover sample
        np.testing.assert_allclose(inte[5:], F[5:] - F[:2].mean(axis=0), atol=1e-12)
    else:
        np.testing.assert_array_equal(inte, F)
        failure = getattr(state.method, "failure", "") or " ".join(state.events)
        assert failure, "the failure is recorded"
    # Rank-deficient calibration: the z channel constant.
    records, _ = mixture_records(n_prio=60, n_cali=60, n_inte=20)
    records = [make_record(r.t, r.phase, np.r_[r.tau, r.F[0], r.F[1], 0.0], r.rotor_speeds,
                           r.q_WB, r.w_B, r.v_B) for r in records]
    state, inte, _ = run_records(method, records)
    assert np.all(np.isfinite(inte))
    # The physics-based methods need no full-rank force: a constant axis is no failure.
    if method not in ("hover_baseline", "lever_arm", "filter_bank", "kalman"):
        failure = getattr(state.method, "failure", "") or " ".join(state.events)
        assert failure


def test_a_method_that_needs_rotor_power_gets_none_gracefully():
    @register_estimator("test-power")
    class PowerMethod(Estimator):
        reads = ("rotor_power",)

        def initial_state(self):
            return 0

        def update(self, state, record):
            return state + 1, record.F - record.rotor_power[:3] * 0.0, np.zeros(3)

    try:
        records, _ = mixture_records(n_prio=5, n_cali=5, n_inte=5)
        no_power = [make_record(r.t, r.phase, r.wrench, r.rotor_speeds, r.q_WB, r.w_B, r.v_B,
                                None) for r in records]
        state, inte, _ = run_records("test-power", no_power)
        assert state.bad_samples == 15 and state.method == 0
        assert "missing rotor_power" in state.events[0]
        np.testing.assert_array_equal(inte, [r.F for r in records])
        state, _, _ = run_records("test-power", records)
        assert state.bad_samples == 0 and state.method == 15
    finally:
        ESTIMATORS.pop("test-power", None)


def test_a_method_that_raises_is_recorded_and_passed_through():
    @register_estimator("test-raises")
    class Raises(Estimator):
        def initial_state(self):
            return None

        def update(self, state, record):
            if record.t >= 0.5:
                raise ArithmeticError("boom")
            return state, np.zeros(3), np.array(record.F)

    try:
        records, _ = mixture_records(n_prio=10, n_cali=10, n_inte=10)
        state, inte, _ = run_records("test-raises", records)
        assert state.failures == 1 and "ArithmeticError: boom" in state.events[0]
        np.testing.assert_array_equal(inte[:10], 0.0)
        np.testing.assert_array_equal(inte[10:], [r.F for r in records[10:]])
    finally:
        ESTIMATORS.pop("test-raises", None)


def test_phase_logic_windows_and_trigger():
    config = PhaseConfig(hover_start=1.0, calibration_samples=3, contact_threshold=1.0)
    state = PhaseState()
    phases = []
    forces = ([np.zeros(3)] * 30 + [np.array([0.0, np.nan, 0.0])]
              + [np.array([0.0, 2.5, 0.0])] * 5)
    for k, F in enumerate(forces):
        phase, state = next_phase(config, state, k * T_S, F)
        phases.append(phase)
    assert phases[:20] == [TAKEOFF] * 20
    assert phases[20:30] == [HOVER] * 10
    assert phases[30] == HOVER and len(state.hover_F_y) == 10  # NaN: no trigger, not in mean
    assert phases[31:34] == [CALIBRATION] * 3 and phases[34:] == [INTERACTION] * 2
    assert state.calibration_start == pytest.approx(31 * T_S)


def test_the_contact_hold_ignores_a_short_jump_and_starts_after_a_long_one():
    """With a hold of 2 samples: a jump of 2 samples is noise (the hover goes on, and those
    samples are not in its baseline), a jump of 3 samples starts the calibration at its third
    sample; with no hold the first short jump would have started it."""
    config = PhaseConfig(hover_start=0.0, calibration_samples=2, contact_threshold=1.0,
                         contact_hold_samples=2)
    F = [0.0] * 5 + [2.0] * 2 + [0.0] * 3 + [2.0] * 4
    state, phases = PhaseState(), []
    for k, F_y in enumerate(F):
        phase, state = next_phase(config, state, k * T_S, np.array([0.0, F_y, 0.0]))
        phases.append(phase)
        if k == 9:
            assert len(state.hover_F_y) == 8 and not state.hover_F_y.any()
    assert phases[:12] == [HOVER] * 12
    assert phases[12:] == [CALIBRATION] * 2
    assert state.calibration_start == pytest.approx(12 * T_S)
    no_hold = PhaseConfig(hover_start=0.0, calibration_samples=2, contact_threshold=1.0)
    state = PhaseState()
    for k, F_y in enumerate(F[:6]):
        phase, state = next_phase(no_hold, state, k * T_S, np.array([0.0, F_y, 0.0]))
    assert phase == CALIBRATION and state.calibration_start == pytest.approx(5 * T_S)


def test_sample_record_views():
    r = make_record(0.0, 0, np.arange(6.0), np.zeros(6), np.array([0.0, 0.0, 0.0, 1.0]),
                    np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(r.tau, [0, 1, 2])
    np.testing.assert_array_equal(r.F, [3, 4, 5])
    np.testing.assert_allclose(r.R_WB, np.diag([-1.0, -1.0, 1.0]), atol=1e-15)  # 180 deg z
    assert pass_through(r)[0].tolist() == [3, 4, 5] and r.rotor_power is None


# In the loop, against a hand computation -------------------------------------------------

SHORT = ["{duration: 26.0}", "{separation: {calibration_duration: 3.0}}"]


@pytest.fixture(scope="module")
def hover_baseline_run():
    scenario = LoadScenario("wind_45", overrides=[
        *SHORT, "{separation: {method: hover_baseline}}"])
    return Simulate(scenario, plots=False)


def test_in_loop_hover_baseline_is_the_hand_computed_hover_mean(hover_baseline_run):
    """The separator block in the closed loop, against numpy on the logged samples and the
    rules written out here (not the phase code): the hover window runs from the trajectory's
    hover start (8 s) to the first sample whose |F_y| leaves the mean of the window so far by
    more than 1 N (the contact trigger); that sample and the next 59 (3 s / 50 ms) are the
    calibration; after them F_inte_hat = F_obse - mean(window), before them F_obse."""
    run = hover_baseline_run
    s = run.series
    t, F = s["t"], s["F_obse"]
    assert t[1] - t[0] == pytest.approx(0.05)  # one logged sample per separator sample
    start = int(np.argmax(t >= 8.0 - 1e-9))
    trigger = next(k for k in range(start + 1, len(t))
                   if abs(F[k, 1] - F[start:k, 1].mean()) > 1.0)
    assert 19.0 < t[trigger] < 20.5  # the approach reaches the wall near 19.6 s
    mean = F[start:trigger].mean(axis=0)
    first = trigger + 60
    # the logged phase is the phase before each sample (what the block outputs)
    assert (s["phase"][:trigger + 1] == HOVER).all()
    assert (s["phase"][trigger + 1:first] == CALIBRATION).all()
    assert (s["phase"][first:] == INTERACTION).all() and len(t) - first > 20
    np.testing.assert_array_equal(s["F_inte_hat"][:first], F[:first])
    np.testing.assert_allclose(s["F_inte_hat"][first:], F[first:] - mean, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s["F_aero_hat"][first:], np.broadcast_to(mean, F[first:].shape),
                               rtol=0, atol=1e-12)
    # and the summary's RMSE is that estimate's, against the logged truth, by hand
    inter = s["phase"] == INTERACTION
    err = s["F_inte_hat"][inter] - s["F_inte"][inter]
    assert run.summary["metrics"]["rmse_separated"]["total"] == pytest.approx(
        np.sqrt(np.mean(np.sum(err**2, axis=1))), rel=1e-9)


def test_separator_step_with_a_scheduled_trigger_gives_the_hand_computed_baseline():
    """separator_step over a known record stream: hover from 0 s, calibration scheduled at
    2.0 s for 30 samples, then interaction; hover_baseline's answer there is F minus the
    numpy mean of the 40 hover samples' F, and F itself before."""
    estimator = make_estimator("hover_baseline")
    config = PhaseConfig(hover_start=0.0, calibration_samples=30, trigger="scheduled",
                         scheduled_time=2.0)
    records, _ = mixture_records(n_prio=40, n_cali=30, n_inte=5)
    F = np.array([r.F for r in records])
    state = initial_separator_state(estimator)
    phases, inte = [], []
    for r in records:
        phases.append(state.phases.phase)
        state, i, _ = separator_step(config, estimator, state, r.t, r.wrench, r.rotor_speeds,
                                     r.q_WB, r.w_B, r.v_B)
        inte.append(i)
    inte = np.array(inte)
    assert phases == [HOVER] * 41 + [CALIBRATION] * 29 + [INTERACTION] * 5
    np.testing.assert_array_equal(inte[:70], F[:70])
    np.testing.assert_allclose(inte[70:], F[70:] - F[:40].mean(axis=0), rtol=0, atol=1e-12)
