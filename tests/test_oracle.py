"""The oracle bound: the true forces through the observer's own first-order dynamics."""

from __future__ import annotations

import numpy as np
import pytest
from observer_truth import filtered_truth
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from hexsep.diagram import MakeClosedLoop
from hexsep.metrics import rmse
from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate
from hexsep.systems.observer_oracle import ObserverOracle, observer_response_step
from hexsep.systems.wrench_observer import observer_step


def test_response_step_is_the_observer_step_with_no_model_rate():
    rng = np.random.default_rng(0)
    y, u, K = rng.normal(size=3), rng.normal(size=3), np.array([15.0, 10.0, 5.0])
    np.testing.assert_array_equal(observer_response_step(y, u, K, 0.002),
                                  observer_step(y, u, np.zeros(3), K, 0.002))
    np.testing.assert_allclose(observer_response_step(y, u, K, 0.002),
                               y + 0.002 * K * (u - y), rtol=0, atol=1e-15)


def test_oracle_block_step_response_is_the_discrete_first_order_one():
    oracle = ObserverOracle(gain=[15.0, 15.0, 15.0], period=0.002)
    assert [oracle.get_input_port(i).get_name() for i in range(4)] == [
        "plant_state", "contact_wrench_W", "F_aero_W", "F_tether_W"]
    simulator = Simulator(oracle)
    context = simulator.get_mutable_context()
    # 90 deg about z: the W-frame wind +x is -y in B, the contact force (1, 2, 3) in B is
    # (-2, 1, 3) in W.
    c = np.cos(np.pi / 4)
    oracle.get_input_port(0).FixValue(context, np.r_[c, 0, 0, c, np.zeros(9)])
    oracle.get_input_port(1).FixValue(context, [0, 0, 0, -2.0, 1.0, 3.0])
    oracle.get_input_port(2).FixValue(context, [0.5, 0.0, 0.0])
    oracle.get_input_port(3).FixValue(context, [0.0, 0.0, 0.0])
    simulator.AdvanceTo(0.1)  # updates at 0, 2, ..., 98 ms: 50 steps
    k = 50
    gain = 1.0 - (1.0 - 15.0 * 0.002) ** k
    np.testing.assert_allclose(oracle.GetOutputPort("F_inte_filt").Eval(context),
                               gain * np.array([1.0, 2.0, 3.0]), rtol=1e-12)
    np.testing.assert_allclose(oracle.GetOutputPort("F_dist_filt").Eval(context),
                               gain * np.array([1.0, 1.5, 3.0]), rtol=1e-12, atol=1e-15)


def test_oracle_follows_the_continuous_observer_dynamics_on_a_step_and_a_ramp():
    """Thesis eq. 2.6 with an exact model: dF_hat/dt = K0 (F - F_hat), F_hat(0) = 0. Its
    answers: a step F gives F (1 - exp(-K0 t)); a ramp r t gives r (t - (1 - exp(-K0 t)) / K0),
    a steady lag r / K0. The oracle is its forward-Euler discretisation at the observer's
    period T (a = K0 T = 0.0375, 400 Hz): (1 - a)^k against exp(-a k) differs by a / (2 e)
    = 0.0069 of the step to first order in a, 0.0070 exactly; the bound a (1 + a) / (2 e) =
    0.0072 covers it; for the ramp the same times r / K0. A gain 10 % off is 0.037 of the step at
    t = 1 / K0, a one-step delay 0.0375 at t = 0: both fail."""
    K0, T = 15.0, 0.0025
    oracle = ObserverOracle(gain=[K0] * 3, period=T)
    builder = DiagramBuilder()
    builder.AddSystem(oracle)
    rate, step = 0.8, np.array([0.0, 2.0, -1.0])  # [N/s] ramp along x, [N] step along y, z
    horizon = 1.0
    wrench = PiecewisePolynomial.FirstOrderHold(
        [0.0, horizon], np.array([[0, 0, 0, 0.0, *step[1:]],
                                  [0, 0, 0, rate * horizon, *step[1:]]]).T)
    source = builder.AddSystem(TrajectorySource(wrench))
    builder.Connect(source.get_output_port(), oracle.GetInputPort("contact_wrench_W"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    oracle_context = oracle.GetMyContextFromRoot(context)
    oracle.GetInputPort("F_aero_W").FixValue(oracle_context, np.zeros(3))
    oracle.GetInputPort("F_tether_W").FixValue(oracle_context, np.zeros(3))
    oracle.GetInputPort("plant_state").FixValue(oracle_context, np.r_[1.0, np.zeros(12)])
    bound = T * K0 / (2 * np.e) * (1 + T * K0)
    t_read = np.arange(1, round(horizon / T)) * T
    got = []
    for t in t_read:  # after AdvanceTo(k T) the updates at 0, T, ..., (k - 1) T have run
        simulator.AdvanceTo(t)
        got.append(oracle.GetOutputPort("F_inte_filt").Eval(oracle_context).copy())
    got = np.array(got)
    decay = np.exp(-K0 * t_read)
    np.testing.assert_allclose(got[:, 1:], np.outer(1 - decay, step[1:]), rtol=0,
                               atol=bound * np.abs(step).max())
    ramp = rate * (t_read - (1 - decay) / K0)
    np.testing.assert_allclose(got[:, 0], ramp, rtol=0, atol=bound * rate / K0)
    late = t_read > 0.5  # 7.5 time constants: the lag is r / K0 to 1e-3 of it
    np.testing.assert_allclose(rate * t_read[late] - got[late, 0], rate / K0, rtol=1e-3)


def test_oracle_is_the_wrench_observer_in_free_flight_with_a_known_wind():
    """wind_45 (eq. 4.4's wind, exact model) in hover, before the approach reaches the wall:
    the true disturbance is the wind alone (2.0 N RMS), and the momentum observer, a different
    computation (the plant's momentum and the rotor model), must equal the oracle's filtered
    disturbance F_dist_filt. Measured at the logged 50 ms samples from 10 s to 18.5 s: 4.4 mN
    RMS and 15 mN at most, where the observer's lag behind the true force (what the oracle is
    there to model) is 103 mN RMS. The 10 mN RMS bound leaves the observer's free-flight
    residual of its 5 ms plant (1.1 mN RMS with no wind, 13 mN at most) and is a tenth of
    the lag: an oracle without the wind, or with the wind in the wrong frame, fails it."""
    scenario = LoadScenario("wind_45", overrides=["{duration: 18.5}"])
    s = Simulate(scenario, plots=False).series
    hover = (s["t"] >= 10.0) & (s["t"] <= 18.5)
    assert hover.sum() > 150 and np.abs(s["F_inte"][hover]).max() == 0.0  # no contact yet
    truth = s["F_aero"] + s["F_tether"]
    to_oracle = rmse(s["F_obse"], s["F_dist_filt"], hover)["total"]
    lag = rmse(truth, s["F_dist_filt"], hover)["total"]
    assert rmse(truth, np.zeros_like(truth), hover)["total"] > 1.5  # the wind is there
    assert to_oracle < 0.01 and to_oracle < 0.1 * lag, (to_oracle, lag)
    assert np.abs(s["F_obse"][hover] - s["F_dist_filt"][hover]).max() < 0.03


@pytest.fixture(scope="module")
def control_rate_samples():
    """no_disturbance (exact model, no wind) to 23 s (first contact near 19 s), sampled at
    every control step: F_inte from the sensor, F_inte_filt from the oracle, F_obse."""
    scenario = LoadScenario("no_disturbance", overrides=["{duration: 23.0}"])
    loop = MakeClosedLoop(scenario)
    simulator = Simulator(loop.diagram)
    context = simulator.get_mutable_context()
    sensor, oracle, observer = (loop.subsystem(n) for n in
                                ("interaction_sensor", "oracle", "observer"))
    contexts = [s.GetMyContextFromRoot(context) for s in (sensor, oracle, observer)]
    dt = scenario.controller.period
    simulator.Initialize()
    F_inte, F_filt, F_obse = [], [], []
    for k in range(round(23.0 / dt) + 1):
        if k:
            simulator.AdvanceTo(k * dt)
        F_inte.append(sensor.GetOutputPort("interaction_wrench").Eval(contexts[0])[3:].copy())
        F_filt.append(oracle.GetOutputPort("F_inte_filt").Eval(contexts[1]).copy())
        F_obse.append(observer.GetOutputPort("force_hat").Eval(contexts[2]).copy())
    return scenario, np.array(F_inte), np.array(F_filt), np.array(F_obse)


def test_observer_tracks_the_oracle_with_an_exact_model_and_no_wind(control_rate_samples):
    """With no wind and the exact model the observer's error is its lag, which the oracle
    models: during contact F_obse is 1.48 N RMS from the true F_inte and 0.059 N from
    F_inte_filt (measured). What remains is the rates: the plant steps every 5 ms, the
    observer every 2.5 ms, so the observer's estimate moves in 5 ms stairs around the
    oracle's 2.5 ms recursion (at the impact, 19 N, one step's increment K0 T 19 N = 0.7 N,
    the largest difference measured). Bound: 0.07 N RMS, under 5 % of the lag; an oracle
    gain 10 % high gives 0.091 N, one delayed by a step 0.098 N."""
    _, F_inte, F_filt, F_obse = control_rate_samples
    contact = np.abs(F_inte[:, 1]) > 0.5
    assert contact.sum() > 500
    to_oracle = rmse(F_obse, F_filt, contact)["total"]
    to_truth = rmse(F_obse, F_inte, contact)["total"]
    assert to_oracle < 0.07 and to_oracle < 0.05 * to_truth, (to_oracle, to_truth)


def test_the_logged_oracle_is_the_observer_recursion_on_the_true_forces(
        true_forces_at_the_observer_rate):
    """A closed-loop run with contact, airspeed wind and a tether (gust_45 with the tether on):
    the time series' F_inte_filt and F_dist_filt, which the error budget subtracts, equal the
    observer's first-order recursion run by hand (numpy, from the thesis's equations) on the
    plant's true contact force (from ContactResults, where the oracle reads the generalized
    contact force) and on the true air and tether forces rotated into B with Drake's
    quaternion, to the decay of the hand recursion's zero start (bound 1.1e-8 N; measured
    9.9e-11 N for F_dist_filt, 9e-16 N for F_inte_filt). Every logged row from 18.5 s to 23 s
    (the push from 19.7 s). What the test can see (measured over those rows): the unfiltered
    truth is 1.28 N RMS away, noise as far as its size, a gain 10 % off 0.047 N RMS (0.47 N
    at the impact), each 10^6 times the bound or more; the margins are asserted below."""
    truth = true_forces_at_the_observer_rate
    s = truth["series"]
    ref = filtered_truth(truth)
    rows, bound = ref["log_rows"], max(ref["bound"], 1e-12)
    assert bound < 2e-8 and len(rows) >= 90
    assert (np.abs(s["F_inte"][rows, 1]) > 5.0).sum() > 40  # pushing on the wall
    assert np.abs(s["F_tether"][rows]).max() > 0.1 and np.abs(s["F_aero"][rows]).max() > 1.0
    np.testing.assert_allclose(s["F_inte_filt"][rows], ref["log_inte"], rtol=0, atol=bound)
    np.testing.assert_allclose(s["F_dist_filt"][rows], ref["log_dist"], rtol=0, atol=bound)

    # The test's reach: what a broken oracle would give, against the bound.
    def rms(e):
        return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))

    off = filtered_truth(truth, gain=1.1 * truth["gain"])
    for name in ("F_inte_filt", "F_dist_filt"):
        assert rms(off[name] - ref[name]) > 1e6 * bound
        assert rms(ref[name] - ref[name.replace("_filt", "")]) > 1e6 * bound  # unfiltered
