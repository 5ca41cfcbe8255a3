"""Tests of the numpy/scikit-learn separation core (thesis §3.2, eq. 3.1-3.3, Table 3.1)."""

import dataclasses
import json
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from sklearn.exceptions import ConvergenceWarning

from hexsep.separation import (
    ESTIMATORS,
    MIN_CALIBRATION_SAMPLES,
    MIN_PRIOR_SAMPLES,
    SeparationDiagnostics,
    SeparationError,
    SeparationWarning,
    ThesisSeparator,
    filtered_mixing,
    make_estimator,
    register_estimator,
    separate,
    similarity_coefficients,
)
from hexsep.separation.centred import CentredEstimator
from hexsep.separation.thesis import ThesisEstimator

T_S = 0.05  # separation sample period [s]


def well_conditioned_mixing(rng: np.random.Generator, max_cond: float = 5.0) -> np.ndarray:
    while True:
        A = rng.normal(size=(3, 3))
        if np.linalg.cond(A) < max_cond:
            return A


def wind_and_interaction_sources(n: int, rng: np.random.Generator, t0: float) -> np.ndarray:
    """(n, 3): wind (1.3 N offset + 3 Hz sine + noise), friction sawtooth, contact square."""
    t = t0 + T_S * np.arange(n)
    wind = 1.3 + np.sin(2 * np.pi * 3.0 * t) + 0.3 * rng.standard_normal(n)
    friction = 2.0 * ((0.35 * t) % 1.0) - 1.0
    contact = np.sign(np.sin(2 * np.pi * 0.2 * t + 0.3))
    return np.column_stack([wind, friction, contact])


def hover_and_calibration(seed: int, n_prio: int = 200, n_cali: int = 300):
    """Forces in B [N]: wind only in hover (10 s), wind + interaction in calibration (15 s)."""
    rng = np.random.default_rng(seed)
    A_true = well_conditioned_mixing(rng)
    S_prio = wind_and_interaction_sources(n_prio, rng, t0=0.0)
    S_prio[:, 1:] = 0.0
    S_cali = wind_and_interaction_sources(n_cali, rng, t0=n_prio * T_S)
    return A_true, S_prio, S_cali, S_prio @ A_true.T, S_cali @ A_true.T


@pytest.fixture(scope="module")
def fitted():
    A_true, S_prio, S_cali, F_prio, F_cali = hover_and_calibration(seed=0)
    separator = ThesisSeparator(seed=0)
    separator.fit(F_prio, F_cali)
    return separator, F_prio, F_cali


# ICA itself ----------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(5))
def test_ica_recovers_non_gaussian_sources_up_to_order_and_scale(seed):
    rng = np.random.default_rng(seed)
    n = 400
    t = T_S * np.arange(n)
    sources = np.column_stack(
        [
            np.sin(2 * np.pi * 0.9 * t),
            2.0 * ((0.4 * t) % 1.0) - 1.0,
            rng.laplace(size=n),
        ]
    )
    F = sources @ well_conditioned_mixing(rng).T + rng.normal(size=3)
    separator = ThesisSeparator(seed=seed)
    diagnostics = separator.fit(F[:100], F)
    S = (F - diagnostics.mu) @ diagnostics.W.T
    correlation = np.corrcoef(S.T, sources.T)[:3, 3:]  # IC x true source
    np.testing.assert_array_less(0.95, np.abs(correlation).max(axis=0))
    assert diagnostics.converged
    assert diagnostics.n_iter < 200
    np.testing.assert_allclose(diagnostics.A @ diagnostics.W, np.eye(3), atol=1e-10)
    np.testing.assert_allclose(S.std(axis=0), 1.0, rtol=1e-10)  # unit-variance whitening


# IC choice, A_filt, separation ---------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_source_present_in_hover_and_calibration_is_the_chosen_ic(seed):
    A_true, S_prio, S_cali, F_prio, F_cali = hover_and_calibration(seed)
    diagnostics = ThesisSeparator(seed=seed).fit(F_prio, F_cali)
    S = (F_cali - diagnostics.mu) @ diagnostics.W.T
    wind_correlation = np.abs(np.corrcoef(S.T, S_cali[:, 0])[:3, 3])
    assert diagnostics.chosen_ic == int(np.argmax(wind_correlation))
    assert wind_correlation[diagnostics.chosen_ic] > 0.95
    assert diagnostics.chosen_ic == int(np.argmin(diagnostics.similarity))
    assert diagnostics.window_length == 200


@pytest.mark.parametrize("seed", range(3))
def test_separation_removes_the_varying_wind_and_keeps_its_calibration_mean(seed):
    A_true, S_prio, S_cali, F_prio, F_cali = hover_and_calibration(seed)
    separator = ThesisSeparator(seed=seed)
    separator.fit(F_prio, F_cali)
    F_inte_hat, _ = separator.transform(F_cali)
    F_inte = S_cali[:, 1:] @ A_true[:, 1:].T
    F_wind = np.outer(S_cali[:, 0], A_true[:, 0])
    residual = F_inte_hat - F_inte
    # The constant part of the wind stays in F_inte_hat (mu is added back) ...
    np.testing.assert_allclose(residual.mean(axis=0), F_wind.mean(axis=0), atol=1e-10)
    # ... its varying part is removed.
    varying = np.linalg.norm(residual - residual.mean(axis=0))
    assert varying < 0.15 * np.linalg.norm(F_wind - F_wind.mean(axis=0))


def test_filtered_mixing_zeroes_exactly_the_chosen_column(fitted):
    separator, _, _ = fitted
    d = separator.diagnostics
    A_filt = filtered_mixing(d.A, d.chosen_ic)
    np.testing.assert_array_equal(A_filt, d.A_filt)
    np.testing.assert_array_equal(A_filt[:, d.chosen_ic], 0.0)
    others = [j for j in range(3) if j != d.chosen_ic]
    np.testing.assert_array_equal(A_filt[:, others], d.A[:, others])
    assert np.all(d.A[:, d.chosen_ic] != 0.0)


@pytest.mark.parametrize("chosen_ic", [0, 1, 2])
def test_filtered_mixing_copies_and_zeroes_column(chosen_ic):
    A = np.arange(1.0, 10.0).reshape(3, 3)
    A_filt = filtered_mixing(A, chosen_ic)
    expected = A.copy()
    expected[:, chosen_ic] = 0.0
    np.testing.assert_array_equal(A_filt, expected)
    np.testing.assert_array_equal(A, np.arange(1.0, 10.0).reshape(3, 3))


@pytest.mark.parametrize("chosen_ic", [-1, 3, 1.0, True])
def test_filtered_mixing_rejects_bad_index(chosen_ic):
    with pytest.raises(SeparationError, match=r"chosen_ic must be an integer in \[0, 3\)"):
        filtered_mixing(np.eye(3), chosen_ic)


def test_aero_estimate_is_the_true_varying_wind_along_its_direction():
    # Known answer: the synthetic wind source, mixed by the known A_true. F_aero_hat is the
    # chosen IC re-mixed, so it is the wind minus its calibration mean (mu keeps the mean
    # in F_inte_hat), along the true wind direction A_true[:, 0].
    A_true, S_prio, S_cali, F_prio, F_cali = hover_and_calibration(seed=0)
    separator = ThesisSeparator(seed=0)
    separator.fit(F_prio, F_cali)
    _, F_aero_hat = separator.transform(F_cali)
    F_wind = np.outer(S_cali[:, 0], A_true[:, 0])
    varying_wind = F_wind - F_wind.mean(axis=0)
    error = np.linalg.norm(F_aero_hat - varying_wind)
    assert error < 0.15 * np.linalg.norm(varying_wind)
    direction = np.linalg.svd(F_aero_hat, full_matrices=False)[2][0]
    cosine = abs(direction @ A_true[:, 0]) / np.linalg.norm(A_true[:, 0])
    assert cosine > 0.99


def test_transform_is_eq_3_2_with_corrected_order_and_offset(fitted):
    separator, _, F_cali = fitted
    d = separator.diagnostics
    F = F_cali[17]
    F_inte_hat, F_aero_hat = separator.transform(F)
    np.testing.assert_allclose(F_inte_hat, d.A_filt @ (d.W @ (F - d.mu)) + d.mu, atol=1e-12)
    # The wind estimate is the chosen IC alone, re-mixed by its column of A (A W = I).
    c = d.chosen_ic
    np.testing.assert_allclose(F_aero_hat, d.A[:, c] * (d.W[c] @ (F - d.mu)), atol=1e-9)
    assert F_inte_hat.shape == F_aero_hat.shape == (3,)


def test_separate_broadcasts_over_leading_axes(fitted):
    separator, _, F_cali = fitted
    d = separator.diagnostics
    F = F_cali[:24].reshape(4, 6, 3)
    F_inte_hat, F_aero_hat = separate(F, d.W, d.mu, d.A_filt)
    assert F_inte_hat.shape == F_aero_hat.shape == (4, 6, 3)
    rows = [separate(f, d.W, d.mu, d.A_filt)[0] for f in F_cali[:24]]
    np.testing.assert_allclose(F_inte_hat.reshape(24, 3), rows, atol=1e-12)


finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(
    F=hnp.arrays(float, st.tuples(st.integers(1, 5), st.just(3)), elements=finite),
    W=hnp.arrays(float, (3, 3), elements=st.floats(-10, 10, allow_nan=False)),
    mu=hnp.arrays(float, 3, elements=finite),
    chosen_ic=st.integers(0, 2),
)
def test_separate_removes_exactly_the_chosen_component(F, W, mu, chosen_ic):
    # Unmixing the interaction estimate gives the observed ICs with the chosen one zeroed,
    # and the wind estimate holds that IC alone (checked against W's own inverse).
    assume(np.linalg.cond(W) < 1e3)
    A = np.linalg.inv(W)
    F_inte_hat, F_aero_hat = separate(F, W, mu, filtered_mixing(A, chosen_ic))
    S = np.linalg.solve(A, (F - mu).T).T  # ICs of F, via A rather than W
    expected = S.copy()
    expected[:, chosen_ic] = 0.0
    scale = 1e-7 * (1.0 + np.abs(S).max())
    np.testing.assert_allclose(np.linalg.solve(A, (F_inte_hat - mu).T).T, expected,
                               rtol=0, atol=scale)
    np.testing.assert_allclose(F_aero_hat, np.outer(S[:, chosen_ic], A[:, chosen_ic]),
                               rtol=0, atol=scale * (1.0 + np.abs(A).max()))


# Similarity coefficients ---------------------------------------------------------------------


def test_similarity_of_constants_by_hand():
    # rfft of a constant c over N samples is N c at DC and 0 elsewhere; |.|/N gives c.
    S_prio = np.tile([1.0, -2.0, 0.0], (8, 1))
    S_cali = np.tile([3.0, 2.0, 0.5], (8, 1))
    similarity, window_length = similarity_coefficients(S_prio, S_cali)
    assert window_length == 8
    n_bins = 8 // 2 + 1
    np.testing.assert_allclose(similarity, np.array([2.0, 0.0, 0.5]) / np.sqrt(n_bins))


def test_similarity_uses_the_last_samples_of_the_longer_window():
    rng = np.random.default_rng(1)
    S_prio = rng.normal(size=(30, 3))
    S_cali = np.vstack([rng.normal(size=(50, 3)), S_prio])
    similarity, window_length = similarity_coefficients(S_prio, S_cali)
    assert window_length == 30
    np.testing.assert_allclose(similarity, 0.0, atol=1e-15)
    similarity, window_length = similarity_coefficients(S_cali, S_prio)
    assert window_length == 30
    np.testing.assert_allclose(similarity, 0.0, atol=1e-15)
    similarity, _ = similarity_coefficients(S_cali[:30], S_prio)
    assert np.all(similarity > 0.01)


def test_similarity_is_phase_and_sign_independent():
    t = T_S * np.arange(40)
    S_prio = np.column_stack([np.sin(2 * np.pi * t), np.cos(4 * np.pi * t), t])
    shifted = np.roll(S_prio, 7, axis=0)
    shifted[:, 2] = -S_prio[:, 2]
    np.testing.assert_allclose(similarity_coefficients(S_prio, shifted)[0], 0.0, atol=1e-13)


def test_similarity_is_normalised_by_window_length():
    t = T_S * np.arange(400)
    S = np.column_stack([np.sin(2 * np.pi * 2 * t), 0.5 * np.sin(2 * np.pi * 4 * t), 0 * t])
    long_coefficients, _ = similarity_coefficients(S, np.zeros((400, 3)))
    short_coefficients, _ = similarity_coefficients(S[:100], np.zeros((100, 3)))
    # A sine of amplitude a gives one bin of height a/2: RMS = a / 2 / sqrt(n_bins).
    np.testing.assert_allclose(long_coefficients, [0.5, 0.25, 0] / np.sqrt(201), atol=1e-12)
    np.testing.assert_allclose(short_coefficients, [0.5, 0.25, 0] / np.sqrt(51), atol=1e-12)


def test_similarity_rejects_mismatched_components():
    with pytest.raises(SeparationError, match="same k"):
        similarity_coefficients(np.zeros((5, 3)), np.zeros((5, 2)))
    with pytest.raises(SeparationError, match="at least one sample"):
        similarity_coefficients(np.zeros((0, 3)), np.zeros((5, 3)))


# Invariances (hypothesis) --------------------------------------------------------------------


# FastICA run to the optimum: with Table 3.1's tol = 1e-4 it can stop early at a point that is
# not the optimum (hypothesis found channel scalings where it stops after 2 iterations with
# the wind split over two ICs, see docs/separation.md), and then no invariance can hold.
TIGHT = dict(tol=1e-10, max_iter=2000)


@pytest.fixture(scope="module")
def invariance_case():
    _, _, _, F_prio, F_cali = hover_and_calibration(seed=0)
    separator = ThesisSeparator(seed=0, **TIGHT)
    separator.fit(F_prio, F_cali)
    F_inte_hat, _ = separator.transform(F_cali)
    return F_prio, F_cali, F_inte_hat


@settings(max_examples=30, deadline=None)
@given(
    permutation=st.permutations([0, 1, 2]),
    log_scale=st.lists(st.floats(np.log(0.1), np.log(10.0)), min_size=3, max_size=3),
)
def test_f_inte_hat_is_equivariant_to_channel_permutation_and_scaling(
    invariance_case, permutation, log_scale
):
    # F' = F P D  ->  F_inte_hat' = F_inte_hat P D. The ICA optimum is equivariant; FastICA
    # starts from the same w_init in a whitened space that the change of channels rotates,
    # so run to a tight tolerance both fits reach the same optimum (measured: within 1.2e-6 N
    # over 200 random cases). The IC order and signs change too, which F_inte_hat does not see.
    F_prio, F_cali, F_inte_hat = invariance_case
    D = np.exp(log_scale)
    separator = ThesisSeparator(seed=0, **TIGHT)
    separator.fit(F_prio[:, permutation] * D, F_cali[:, permutation] * D)
    F_inte_hat_changed, _ = separator.transform(F_cali[:, permutation] * D)
    signal = np.abs(F_cali - F_cali.mean(axis=0)).max()
    np.testing.assert_allclose(
        F_inte_hat_changed / D, F_inte_hat[:, permutation], rtol=0, atol=1e-5 * signal
    )


@settings(max_examples=30, deadline=None)
@given(
    S=hnp.arrays(float, (16, 3), elements=finite),
    signs=st.lists(st.sampled_from([-1, 1]), min_size=3, max_size=3),
)
def test_similarity_ignores_ic_sign(S, signs):
    rng = np.random.default_rng(0)
    S_cali = rng.normal(size=(20, 3))
    flipped, _ = similarity_coefficients(S * signs, S_cali * signs)
    original, _ = similarity_coefficients(S, S_cali)
    np.testing.assert_allclose(flipped, original, rtol=1e-12, atol=1e-12)


# Determinism, diagnostics --------------------------------------------------------------------


def test_same_seed_gives_identical_results_bit_for_bit():
    _, _, _, F_prio, F_cali = hover_and_calibration(seed=3)
    first, second = ThesisSeparator(seed=11), ThesisSeparator(seed=11)
    d1, d2 = first.fit(F_prio, F_cali), second.fit(F_prio, F_cali)
    assert d1.to_dict() == d2.to_dict()
    for name in ("W", "A", "mu", "similarity", "A_filt"):
        np.testing.assert_array_equal(getattr(d1, name), getattr(d2, name))
    np.testing.assert_array_equal(first.transform(F_cali)[0], second.transform(F_cali)[0])


def test_diagnostics_are_frozen_and_json_able(fitted):
    separator, _, _ = fitted
    d = separator.diagnostics
    assert isinstance(d, SeparationDiagnostics)
    as_dict = json.loads(json.dumps(d.to_dict()))
    assert set(as_dict) >= {
        "W",
        "A",
        "mu",
        "similarity",
        "chosen_ic",
        "A_filt",
        "n_iter",
        "converged",
        "window_length",
    }
    np.testing.assert_array_equal(np.array(as_dict["W"]), d.W)
    assert as_dict["chosen_ic"] == d.chosen_ic and isinstance(as_dict["converged"], bool)
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.chosen_ic = 1
    with pytest.raises(ValueError, match="read-only"):
        d.W[0, 0] = 0.0


def test_not_converging_warns_and_records(fitted):
    _, F_prio, F_cali = fitted
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        diagnostics = ThesisSeparator(seed=0, max_iter=1).fit(F_prio, F_cali)
    categories = [w.category for w in caught]
    assert SeparationWarning in categories
    assert ConvergenceWarning not in categories
    assert "did not converge" in str(caught[categories.index(SeparationWarning)].message)
    assert not diagnostics.converged and diagnostics.n_iter == 1
    assert any("did not converge" in message for message in diagnostics.fit_warnings)


# Bad input -----------------------------------------------------------------------------------


def bad(F, rows=None, value=None):
    F = np.array(F, dtype=float)
    if rows is not None:
        F[rows, 0] = value
    return F


@pytest.mark.parametrize(
    ("which", "make", "match"),
    [
        ("prio", lambda F: F[:, :2], r"F_prio must have shape \(n, 3\).*\(200, 2\)"),
        ("cali", lambda F: F.ravel(), r"F_cali must have shape \(n, 3\).*\(900,\)"),
        ("cali", lambda F: np.hstack([F, F[:, :1]]), r"F_cali must have shape \(n, 3\)"),
        ("cali", lambda F: F.astype(str).astype(object) + "N", "F_cali is not a numeric array"),
        ("cali", lambda F: bad(F, [3, 8], np.nan), "F_cali has non-finite samples: 2 NaN and 0"),
        ("prio", lambda F: bad(F, [5], -np.inf), "F_prio has non-finite samples: 0 NaN and 1 inf"),
        (
            "cali",
            lambda F: F[: MIN_CALIBRATION_SAMPLES - 1],
            f"F_cali is too short: {MIN_CALIBRATION_SAMPLES - 1} samples, at least "
            f"{MIN_CALIBRATION_SAMPLES} needed",
        ),
        ("prio", lambda F: F[:0], f"F_prio is too short: 0 samples, at least {MIN_PRIOR_SAMPLES}"),
        ("prio", lambda F: F[: MIN_PRIOR_SAMPLES - 1], "F_prio is too short"),
        ("cali", lambda F: np.ones_like(F), "F_cali is constant"),
        (
            "cali",
            lambda F: np.column_stack([F[:, 0], F[:, 1], F[:, 0] - 2 * F[:, 1]]),
            r"F_cali is rank-deficient: covariance rank 2 < 3",
        ),
        (
            "cali",
            lambda F: np.column_stack([F[:, :2], np.full(len(F), 4.0)]),
            r"rank-deficient: covariance rank 2 < 3.*constant channel\(s\): z",
        ),
        (
            "cali",
            lambda F: np.outer(F[:, 0], [1.0, 2.0, 3.0]),
            r"F_cali is rank-deficient: covariance rank 1 < 3",
        ),
    ],
    ids=[
        "prio-2-columns",
        "cali-1d",
        "cali-4-columns",
        "cali-strings",
        "cali-nan",
        "prio-inf",
        "cali-short",
        "prio-empty",
        "prio-short",
        "cali-constant",
        "cali-rank-2",
        "cali-constant-channel",
        "cali-rank-1",
    ],
)
def test_bad_input_raises_naming_the_cause(fitted, which, make, match):
    _, F_prio, F_cali = fitted
    if which == "prio":
        F_prio = make(F_prio)
    else:
        F_cali = make(F_cali)
    separator = ThesisSeparator()
    with pytest.raises(SeparationError, match=match):
        separator.fit(F_prio, F_cali)
    assert separator.diagnostics is None


def test_minimum_lengths_are_accepted():
    rng = np.random.default_rng(2)
    F_prio = rng.laplace(size=(MIN_PRIOR_SAMPLES, 3))
    F_cali = rng.laplace(size=(MIN_CALIBRATION_SAMPLES, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeparationWarning)  # may not converge on 20 samples
        diagnostics = ThesisSeparator().fit(F_prio, F_cali)
    assert diagnostics.window_length == min(MIN_PRIOR_SAMPLES, MIN_CALIBRATION_SAMPLES)


def test_separation_error_is_a_value_error():
    assert issubclass(SeparationError, ValueError)
    assert issubclass(SeparationWarning, UserWarning)


def test_transform_before_fit_raises():
    separator = ThesisSeparator()
    assert separator.diagnostics is None
    with pytest.raises(SeparationError, match="not fitted"):
        separator.transform(np.zeros(3))


def test_transform_rejects_bad_samples(fitted):
    separator, _, _ = fitted
    with pytest.raises(SeparationError, match="F_obse has non-finite samples: 1 NaN"):
        separator.transform([0.0, np.nan, 1.0])
    with pytest.raises(SeparationError, match=r"F_obse must have shape \(\.\.\., 3\)"):
        separator.transform(np.zeros((4, 2)))


# Registry (the streaming one; the batch classes above are the ICA core it calls) ----------


def test_thesis_estimator_builds_the_thesis_ica_with_its_seed():
    estimator = make_estimator("thesis", seed=7)
    assert isinstance(estimator, ThesisEstimator) and estimator.seed == 7
    assert ESTIMATORS["thesis"] is ThesisEstimator


def test_register_estimator_rejects_non_estimators_and_empty_names():
    with pytest.raises(TypeError, match="not an Estimator subclass"):
        register_estimator("not-an-estimator")(dict)
    with pytest.raises(ValueError, match="non-empty string"):
        register_estimator("")
    with pytest.raises(ValueError, match="'thesis' is already registered"):
        register_estimator("thesis")(CentredEstimator)
    assert "not-an-estimator" not in ESTIMATORS and ESTIMATORS["thesis"] is ThesisEstimator
