"""The wind filters' model bank (separation/model_bank.py) and its use in aero_model and
aero_ident: the maths against hand values and an independent density, the bank against known
random walks and a known power plant (the plant's own rotor_power, not the filter's model)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from hexsep.separation import make_estimator
from hexsep.separation.aero_model import IDENT_MOTION_GATE, AeroModelEstimator
from hexsep.separation.model_bank import (
    BankState,
    WalkBank,
    gaussian_log_likelihood,
    imm_step,
    initial_bank_state,
    matched_variance,
    mixing_weights,
    model_probabilities,
    moment_match,
    noise_sample,
    switching_matrix,
)
from hexsep.separation.phases import HOVER
from hexsep.separation.stream import make_record

T_S = 0.05


def test_the_switching_matrix_is_a_markov_matrix_with_the_stated_sojourn():
    pi = switching_matrix(3, 0.95)
    np.testing.assert_allclose(pi.sum(axis=1), 1.0)
    np.testing.assert_allclose(np.diag(pi), 0.95)
    np.testing.assert_allclose(pi[0, 1:], 0.025)
    # mean sojourn 1 / (1 - stay): the expected run length of a geometric law, 20 samples
    runs = np.arange(1, 2000)
    assert math.isclose(np.sum(runs * 0.95 ** (runs - 1) * 0.05), 20.0, rel_tol=1e-6)
    np.testing.assert_array_equal(switching_matrix(1, 1.0), [[1.0]])


def test_the_log_likelihood_is_scipys_gaussian_density():
    rng = np.random.default_rng(0)
    for m in (1, 3, 6, 9):
        A = rng.standard_normal((m, m))
        S = A @ A.T + m * np.eye(m)
        nu = rng.standard_normal(m)
        assert gaussian_log_likelihood(nu, S) == pytest.approx(
            multivariate_normal(np.zeros(m), S).logpdf(nu), rel=1e-12)


def test_model_probabilities_are_bayes_rule_with_the_markov_prior():
    pi = switching_matrix(2, 0.9)
    mu = np.array([0.8, 0.2])
    prior = np.array([0.8 * 0.9 + 0.2 * 0.1, 0.8 * 0.1 + 0.2 * 0.9])  # 0.74, 0.26
    lik = np.array([0.5, 2.0])
    expected = prior * lik / np.sum(prior * lik)
    np.testing.assert_allclose(model_probabilities(mu, pi, np.log(lik)), expected)
    # likelihoods far below the float range still give the right ratio (computed in logs)
    np.testing.assert_allclose(model_probabilities(mu, pi, np.log(lik) - 2000.0), expected)


def test_the_mixing_weights_are_the_posterior_of_the_previous_model():
    pi = switching_matrix(2, 0.9)
    W = mixing_weights(np.array([0.8, 0.2]), pi)
    # P(i at k-1 | j at k) = pi_ij mu_i / sum_i pi_ij mu_i
    np.testing.assert_allclose(W[:, 0], [0.72 / 0.74, 0.02 / 0.74])
    np.testing.assert_allclose(W[:, 1], [0.08 / 0.26, 0.18 / 0.26])


def test_moment_matching_of_a_two_component_mixture_by_hand():
    mean, cov = moment_match(np.array([0.25, 0.75]), np.array([[0.0], [4.0]]),
                             np.array([[[1.0]], [[2.0]]]))
    # mean 0.75 * 4 = 3; variance 0.25 * 1 + 0.75 * 2 + 0.25 * 3^2 + 0.75 * 1^2 = 4.75
    np.testing.assert_allclose(mean, [3.0])
    np.testing.assert_allclose(cov, [[4.75]])


def scalar_bank_run(truth, r, bank, x0=0.0, P0=10.0):
    """The IMM on a scalar random walk observed directly, z = x + noise (variance r): the
    linear Kalman update per model. Returns (estimates, probabilities) per sample."""
    rng = np.random.default_rng(7)
    z = truth + math.sqrt(r) * rng.standard_normal(len(truth))
    state = initial_bank_state(bank, np.array([x0]), np.array([[P0]]))
    xs, mus = [], []
    for zk in z:
        def update(x, P, zk=zk):
            S = P + r
            K = P / S
            nu = zk - x
            return x + K @ nu, (1 - K) * P, gaussian_log_likelihood(nu, S), 0.0
        state, _ = imm_step(state, bank, np.ones(1, bool), update)
        xs.append(state.combined()[0][0])
        mus.append(state.mu)
    return np.array(xs), np.array(mus)


def test_the_bank_moves_to_the_fast_model_after_a_step_and_back_in_steady_state():
    """A level of 1, a step of 2 at sample 500, then level again; noise std 0.07 (the wind
    the power filter sees through 0.5 W of telemetry noise and 4-9 W/(m/s) of sensitivity on
    six rotors). With the rates 0.003 / 0.02 / 0.1 the slow model explains the level and the
    fast one the step: an innovation of 2 is ~20 sigma for the slow and middle models."""
    truth = np.ones(1000)
    truth[500:] = 3.0
    bank = WalkBank((0.003, 0.02, 0.1), 0.95)
    xs, mus = scalar_bank_run(truth, 0.005, bank)
    assert mus[400:500, 0].mean() > 0.5, mus[400:500].mean(axis=0)
    assert mus[501:506, 2].min() > 0.5, mus[500:506]
    assert mus[900:, 0].mean() > 0.5, mus[900:].mean(axis=0)
    # it follows the step within a second (20 samples) and is then quiet
    assert abs(xs[520] - 3.0) < 0.05
    assert np.std(xs[800:] - 3.0) < 0.04


def test_the_bank_settles_on_the_rate_of_a_simulated_walk():
    """A walk of 0.1 per sample observed with noise 0.3: the fast model, whose rate it is,
    holds most of the probability; a walk of 0.003 per sample: the slow model."""
    rng = np.random.default_rng(3)
    bank = WalkBank((0.003, 0.02, 0.1), 0.95)
    for rate, model in [(0.1, 2), (0.003, 0)]:
        truth = 2.0 + np.cumsum(rate * rng.standard_normal(3000))
        _, mus = scalar_bank_run(truth, 0.005, bank)
        assert np.argmax(mus[500:].mean(axis=0)) == model, (rate, mus[500:].mean(axis=0))


def test_covariance_matching_finds_a_known_noise_variance():
    """A constant observed with noise variance 0.25 by a filter that believes 0.12: the
    matched variance, from the believed one, converges to 0.25 within 10 % (1000 samples at a
    memory of 200: an average of ~200 squared innovations, a relative std of ~0.1)."""
    rng = np.random.default_rng(11)
    r_true, r = 0.25, 0.12
    x, P = 0.0, 10.0
    for _ in range(3000):
        z = 1.0 + math.sqrt(r_true) * rng.standard_normal()
        P = P + 1e-6
        nu = np.array([z - x])
        r = matched_variance(r, noise_sample(nu, np.array([[P]])), 1 / 200, 0.01, 1.0)
        K = P / (P + r)
        x, P = x + K * nu[0], (1 - K) * P
    assert abs(r / r_true - 1) < 0.1, r
    # the bounds hold
    assert matched_variance(0.2, 50.0, 0.5, 0.1, 0.4) == 0.4
    assert matched_variance(0.2, -50.0, 0.5, 0.1, 0.4) == 0.1


# aero_model's wind bank on a known power plant ----------------------------------------------

def power_samples(winds, power_noise=0.5, seed=5):
    """Window samples (aero_model's layout) of a level body at rest in the winds (n, 3) [m/s],
    with the default plant's powers (physics.rotor_power with its kappa and offsets)."""
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.allocation import rotor_axes
    from hexsep.physics.rotor_power import profile_power_coefficient, rotor_power

    h, a = HexarotorParams(), AeroParams()
    axes = rotor_axes(math.radians(h.tilt_deg))
    k_p = profile_power_coefficient(h.thrust_ratio, h.moment_ratio, a.air_density,
                                    a.rotor_radius)
    rng = np.random.default_rng(seed)
    est = AeroModelEstimator(model=exact_model())
    samples = []
    for k, v in enumerate(winds):
        speeds = 700.0 + 5.0 * rng.standard_normal(6)
        power = np.array([rotor_power(s, v, n, thrust_ratio=h.thrust_ratio,
                                      k_z=a.rotor_inflow_drag, air_density=a.air_density,
                                      rotor_radius=a.rotor_radius, k_p=k_p,
                                      induced_power_factor=a.induced_power_factor, offset=o)
                          for s, n, o in zip(speeds, axes, a.power_offset, strict=True)])
        power = power + power_noise * rng.standard_normal(6)
        record = make_record(k * T_S, HOVER, np.zeros(6), speeds, np.array([1.0, 0, 0, 0]),
                             np.zeros(3), np.zeros(3), power)
        samples.append(est.window_sample(record))
    return samples


def exact_model():
    from hexsep.scenario import Scenario, believed_model

    return believed_model(Scenario(), exact=True)


def gust_winds(n=900, start=400):
    """1.3 m/s along x and y, then a 3 m/s 1-cosine gust along y built over 1.5 s (30 samples),
    held 1 s, decayed over 1.5 s: the standard discrete gust, as gust_45's."""
    t = np.arange(n) * T_S
    g = np.zeros(n)
    s = t - start * T_S
    up = (s >= 0) & (s < 1.5)
    g[up] = 1.5 * (1 - np.cos(np.pi * s[up] / 1.5))
    g[(s >= 1.5) & (s < 2.5)] = 3.0
    down = (s >= 2.5) & (s < 4.0)
    g[down] = 1.5 * (1 + np.cos(np.pi * (s[down] - 2.5) / 1.5))
    winds = np.tile([1.3, 1.3, 0.0], (n, 1))
    winds[:, 1] += g
    return winds


def run_wind_filter(est, samples):
    v_w, P, bank, var = np.zeros(3), 9.0 * np.eye(3), None, None
    out, mus = [], []
    for sample in samples:
        v_w, P, bank, var = est.wind_step(v_w, P, sample, None, bank, var)
        out.append(v_w)
        mus.append(bank.mu)
    return np.array(out), np.array(mus), var


def test_the_wind_bank_follows_a_1_cosine_gust_better_than_the_fixed_walk():
    """The same powers, the same trust region: the bank against the single walk of 0.05 m/s
    per sample the filter had. In the gust (its 4 s and 1 s after) the bank's RMS wind error
    is smaller by more than 10 % (measured 0.64 against 0.82 m/s); in the steady wind before
    it, it is no larger (0.14 against 0.18 m/s); the fast model leads in the
    gust's build-up and the slow one before it."""
    winds = gust_winds()
    samples = power_samples(winds)
    bank_est = AeroModelEstimator(model=exact_model())
    fixed_est = AeroModelEstimator(model=exact_model(), wind_bank=WalkBank((0.05,), 1.0))
    v_bank, mus, _ = run_wind_filter(bank_est, samples)
    v_fixed, _, _ = run_wind_filter(fixed_est, samples)
    gust, steady = slice(400, 500), slice(200, 400)

    def err(v, window):
        return float(np.sqrt(np.mean(np.sum((v[window] - winds[window]) ** 2, axis=1))))

    assert err(v_bank, gust) < 0.9 * err(v_fixed, gust), (err(v_bank, gust),
                                                          err(v_fixed, gust))
    assert err(v_bank, steady) <= err(v_fixed, steady), (err(v_bank, steady),
                                                         err(v_fixed, steady))
    assert mus[410:430, 2].mean() > 0.5, mus[410:430].mean(axis=0)
    assert mus[300:400, 0].mean() > mus[300:400, 2].mean(), mus[300:400].mean(axis=0)


def test_the_telemetry_noise_is_matched_from_a_believed_one_30_percent_low():
    """The plant's 0.5 W against a belief of 0.35 W: after 40 s of steady wind the matched
    noise is 0.5 W within 10 %."""
    model = exact_model()
    model.power_noise = 0.35
    samples = power_samples(np.tile([1.3, 1.3, 0.0], (800, 1)))
    _, _, var = run_wind_filter(AeroModelEstimator(model=model), samples)
    assert abs(math.sqrt(var) / 0.5 - 1) < 0.1, math.sqrt(var)


def test_the_identification_keeps_the_slow_walk_while_the_body_moves():
    """A sample with |v_B| above the gate: the identification's bank has every probability on
    its slowest walk and every model at the same state; at rest the full bank runs."""
    est = make_estimator("aero_ident", model=exact_model())
    state = est.initial_state()
    rng = np.random.default_rng(2)
    for v_B, moving in [(np.array([0.0, 1.2 * IDENT_MOTION_GATE, 0.0]), True),
                        (np.zeros(3), False)]:
        speeds = 700.0 + rng.standard_normal(6)
        record = make_record(2.0, HOVER, np.zeros(6), speeds, np.array([1.0, 0, 0, 0]),
                             np.zeros(3), v_B, 60.0 + rng.standard_normal(6))
        sample = est.window_sample(record)
        x, Px, bank, _ = est.ident_step(state.x, state.Px, sample, None, None)
        assert isinstance(bank, BankState)
        if moving:
            np.testing.assert_array_equal(bank.mu, [1.0, 0.0, 0.0])
            np.testing.assert_array_equal(bank.means[0], bank.means[2])
        else:
            assert np.all(bank.mu > 0) and bank.mu[0] < 1.0


# Bad input --------------------------------------------------------------------------------

@pytest.mark.parametrize("levels", [(), (0.1, 0.02), (-0.1,), (0.0, 0.1), (float("nan"),),
                                    (True,), "fast", (0.1, 0.1)])
def test_bad_levels_are_refused_by_name(levels):
    with pytest.raises(ValueError, match="WalkBank.levels must be"):
        WalkBank(levels, 0.95)


@pytest.mark.parametrize("stay", [0.0, -0.5, 1.5, 1.0, float("nan"), True, "0.9"])
def test_a_bad_stay_probability_is_refused_by_name(stay):
    with pytest.raises(ValueError, match="WalkBank.stay must be"):
        WalkBank((0.003, 0.1), stay)


@pytest.mark.parametrize(("method", "name"), [("aero_model", "wind_bank"),
                                              ("aero_ident", "wind_bank"),
                                              ("aero_ident", "ident_wind_bank")])
def test_a_wind_bank_that_is_not_a_walk_bank_is_refused_by_name(method, name):
    with pytest.raises(ValueError, match=f"{method} {name} must be a WalkBank"):
        make_estimator(method, model=exact_model(), **{name: (0.003, 0.1)})


def test_prepare_sees_every_models_mixed_mean_before_its_update():
    """imm_step's prepare hook gets the (r, n) mixed means once, in the order the updates are
    then called with them (aero_model evaluates every model's powers in one batch there)."""
    bank = WalkBank((0.003, 0.02, 0.1), 0.95)
    state = BankState(np.array([[0.0, 1.0], [0.5, 1.5], [1.0, 2.0]]),
                      np.stack([np.eye(2) * v for v in (0.1, 0.2, 0.3)]),
                      np.array([0.2, 0.3, 0.5]))
    seen, prepared = [], []

    def update(x0, P):
        seen.append(x0.copy())
        return x0, P, 0.0, 0.0

    imm_step(state, bank, np.ones(2, bool), update, prepare=prepared.append)
    assert len(prepared) == 1 and prepared[0].shape == (3, 2)
    np.testing.assert_array_equal(prepared[0], np.array(seen))
    weights = mixing_weights(state.mu, bank.transition)
    np.testing.assert_allclose(prepared[0][2], weights[:, 2] @ state.means, rtol=1e-14)
