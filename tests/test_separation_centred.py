"""Tests of the ``centred`` separation method (mean-free similarity, hover-baseline offset)."""

import numpy as np
import pytest

from hexsep.separation import (
    ESTIMATORS,
    CentredSeparator,
    ThesisSeparator,
    make_estimator,
    similarity_coefficients,
)
from hexsep.separation.centred import CentredEstimator

T_S = 0.05


def mixed_windows(seed: int, offset_hover, offset_cali, n_prio: int = 200, n_cali: int = 300):
    """Forces in B [N] from three non-Gaussian sources; the wind (source 0) is in both windows.

    Hover: wind only, plus ``offset_hover``. Calibration: wind + sawtooth + square wave, plus
    ``offset_cali``. Returns (A_true, F_prio, F_cali, interaction part of F_cali).
    """
    rng = np.random.default_rng(seed)
    while True:
        A_true = rng.normal(size=(3, 3))
        if np.linalg.cond(A_true) < 5.0:
            break

    def sources(n, t0):
        t = t0 + T_S * np.arange(n)
        wind = np.sin(2 * np.pi * 3.0 * t) + 0.3 * rng.standard_normal(n)
        return np.column_stack([wind, 2.0 * ((0.35 * t) % 1.0) - 1.0,
                                np.sign(np.sin(2 * np.pi * 0.2 * t + 0.3))])

    S_prio = sources(n_prio, 0.0)
    S_prio[:, 1:] = 0.0
    S_cali = sources(n_cali, n_prio * T_S)
    interaction = S_cali[:, 1:] @ A_true[:, 1:].T + (np.asarray(offset_cali) - offset_hover)
    return (A_true, S_prio @ A_true.T + offset_hover, S_cali @ A_true.T + offset_cali,
            interaction)


def test_registered_under_its_name():
    assert ESTIMATORS["centred"] is CentredEstimator
    estimator = make_estimator("centred", seed=3)
    assert isinstance(estimator, CentredEstimator) and estimator.seed == 3


def test_similarity_ignores_each_windows_mean_the_thesis_does_not():
    rng = np.random.default_rng(0)
    S_prio, S_cali = rng.normal(size=(200, 3)), rng.normal(size=(300, 3))
    shift = np.array([5.0, 0.0, -2.0])
    centred = CentredSeparator()
    before, n = centred.similarity(S_prio, S_cali)
    after, _ = centred.similarity(S_prio + shift, S_cali)
    np.testing.assert_allclose(after, before, rtol=1e-12, atol=1e-12)
    assert n == 200
    # In the thesis's coefficient the DC bin of the 101 bins grows by |shift|, so it becomes
    # about |shift| / sqrt(101) (plus the small noise-spectrum part).
    thesis_after, _ = similarity_coefficients(S_prio + shift, S_cali)
    assert thesis_after[0] == pytest.approx(5.0 / np.sqrt(101), rel=0.15)
    assert thesis_after[2] == pytest.approx(2.0 / np.sqrt(101), rel=0.3)
    assert thesis_after[1] == pytest.approx(
        similarity_coefficients(S_prio, S_cali)[0][1], rel=1e-12)


def test_similarity_is_the_rms_of_the_mean_free_spectrum_difference():
    rng = np.random.default_rng(1)
    S_prio, S_cali = rng.normal(size=(64, 2)), rng.normal(size=(80, 2))
    got, n = CentredSeparator().similarity(S_prio, S_cali)
    p, c = S_prio[-64:], S_cali[-64:]
    P = np.abs(np.fft.rfft(p - p.mean(0), axis=0)) / 64
    C = np.abs(np.fft.rfft(c - c.mean(0), axis=0)) / 64
    np.testing.assert_allclose(got, np.sqrt(np.mean((P - C) ** 2, axis=0)), rtol=1e-12)
    assert n == 64


def test_offset_is_the_calibration_mean_less_the_hover_mean():
    _, F_prio, F_cali, _ = mixed_windows(2, [1.0, -2.0, 0.5], [3.0, -7.0, 0.5])
    d = CentredSeparator(seed=2).fit(F_prio, F_cali)
    np.testing.assert_allclose(d.offset, F_cali.mean(0) - F_prio.mean(0), rtol=0, atol=1e-12)
    assert ThesisSeparator(seed=2).fit(F_prio, F_cali).offset.tolist() == d.mu.tolist()


def test_constant_hover_disturbance_is_removed_from_the_interaction_estimate():
    # A steady 2 N wind-like constant present in both windows belongs to the disturbance.
    constant = np.array([1.4, 1.4, 0.0])
    _, F_prio, F_cali, interaction = mixed_windows(4, constant, constant + [0.0, -5.0, 0.0])
    centred, thesis = CentredSeparator(seed=4), ThesisSeparator(seed=4)
    centred.fit(F_prio, F_cali)
    thesis.fit(F_prio, F_cali)
    assert centred.diagnostics.chosen_ic == thesis.diagnostics.chosen_ic
    error_centred = centred.transform(F_cali)[0] - interaction
    error_thesis = thesis.transform(F_cali)[0] - interaction
    # Same re-mixing, offsets differ by exactly the hover mean (the constant, plus the
    # wind's sample mean over hover).
    np.testing.assert_allclose(error_thesis - error_centred, np.broadcast_to(F_prio.mean(0),
                               error_thesis.shape), rtol=0, atol=1e-12)
    assert np.abs(error_centred.mean(0)).max() < 0.1
    assert np.abs(error_thesis.mean(0) - constant).max() < 0.1


def test_picks_the_source_common_to_both_windows():
    A_true, F_prio, F_cali, _ = mixed_windows(5, [0.0, 0.0, 0.0], [2.0, -6.0, 1.0])
    d = CentredSeparator(seed=5).fit(F_prio, F_cali)
    # The chosen column of A is the wind's column of A_true, up to scale and sign.
    column = d.A[:, d.chosen_ic] / np.linalg.norm(d.A[:, d.chosen_ic])
    wind = A_true[:, 0] / np.linalg.norm(A_true[:, 0])
    assert abs(column @ wind) > 0.99
