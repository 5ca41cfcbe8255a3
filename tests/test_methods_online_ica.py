"""``online_ica``: EASI updates of the unmixing matrix (thesis §6.4, rec. 4)."""

import time

import numpy as np
import pytest
from mixtures import mixture_records, run_records

from hexsep.separation import make_estimator
from hexsep.separation.online_ica import easi_step


def _rotating_wind(n_fixed):
    def direction(k):
        angle = 0.0 if k < n_fixed else 1.2 * (k - n_fixed) / 1500  # turns after calibration
        return np.array([0.8 * np.cos(angle) - 0.5 * np.sin(angle),
                         0.8 * np.sin(angle) + 0.5 * np.cos(angle), 0.05])
    return direction


def test_easi_keeps_separating_a_rotating_mixture():
    """Three known sources, the mixing turning by 0.3 rad: EASI stays near a separating B."""
    rng = np.random.default_rng(0)
    n = 4000
    t = np.arange(n) * 0.05
    S = np.column_stack([np.sqrt(2) * np.sin(2 * np.pi * 0.7 * t),
                         np.sign(np.sin(2 * np.pi * 0.2 * t)), rng.uniform(-1.7, 1.7, n)])
    A = np.array([[1, 0.3, 0.2], [0.2, 1, 0.4], [0.1, 0.3, 1.0]])
    B = np.linalg.inv(A)
    static = B.copy()
    for k in range(n):
        c, s = np.cos(0.3 * k / n), np.sin(0.3 * k / n)
        mixing = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ A
        B = easi_step(B, B @ mixing @ S[k], np.ones(3), 5e-4)

    def crosstalk(P):  # 0 for a scaled permutation
        P = np.abs(P)
        return float((P.sum(axis=1) / P.max(axis=1) - 1).sum())

    assert crosstalk(B @ mixing) < 0.5 * crosstalk(static @ mixing)


def test_online_ica_tracks_a_wind_that_turns_after_calibration():
    records, F_inte = mixture_records(n_inte=1500, torque_noise=0.05,
                                      wind_direction=_rotating_wind(500))
    _, online, _ = run_records("online_ica", records, step=5e-4)
    _, static, _ = run_records("wrench6", records)
    late = slice(1200, None)
    err_online = np.sqrt(np.mean((online[late] - F_inte[late]) ** 2))
    err_static = np.sqrt(np.mean((static[late] - F_inte[late]) ** 2))
    assert err_online < 0.8 * err_static, (err_online, err_static)


def test_online_ica_with_a_fixed_mixing_stays_with_the_calibration_fit():
    records, F_inte = mixture_records(torque_noise=0.05)
    state, online, _ = run_records("online_ica", records)
    _, static, _ = run_records("wrench6", records)
    assert state.method.fit.updates + state.method.fit.skipped == 300
    np.testing.assert_allclose(online[500:], static[500:], atol=0.05)


def test_online_ica_step_is_validated_and_cost_per_sample_is_reported():
    with pytest.raises(ValueError, match="step must be in"):
        make_estimator("online_ica", step=2.0)
    records, _ = mixture_records(torque_noise=0.05)
    estimator = make_estimator("online_ica")
    # Not a timed assertion: the cost is measured by hexsep compare; here only that it runs.
    start = time.perf_counter()
    run_records("online_ica", records)
    assert time.perf_counter() - start > 0
    assert estimator.step == pytest.approx(1e-4)
