"""``nonlinear_ica``: ICA on quadratic force features (thesis §6.4, rec. 3)."""

import numpy as np
import pytest
from mixtures import mixture_records as _mixture_records
from mixtures import run_records

from hexsep.separation.nonlinear_ica import quadratic_features


def mixture_records(**kwargs):
    """The shared mixture plus 0.01 N of sensor noise: the binary push alone would make
    push^2 a linear function of push, a rank-deficient feature window."""
    records, F_inte = _mixture_records(**kwargs)
    rng = np.random.default_rng(5)
    return [type(r)(**{**r.__dict__, "F": r.F + 0.01 * rng.uniform(-1, 1, 3)})
            for r in records], F_inte


def test_quadratic_features_by_hand():
    np.testing.assert_array_equal(quadratic_features([2.0, 3.0, 5.0]),
                                  [2, 3, 5, 4, 9, 25, 6, 15, 10])
    assert quadratic_features(np.zeros((7, 3))).shape == (7, 9)


def test_nonlinear_ica_without_a_disturbance_in_hover_is_the_hover_baseline():
    records, _ = mixture_records()
    records = [type(r)(**{**r.__dict__, "F": r.F * 1e-3 + 1e-4 * np.sin(k + np.arange(3))})
               if k < 200 else r for k, r in enumerate(records)]
    state, inte, _ = run_records("nonlinear_ica", records)
    assert state.method.fit.keep.all(), state.method.fit.ratio
    F = np.array([r.F for r in records])
    np.testing.assert_allclose(inte[500:], F[500:] - F[:200].mean(axis=0), rtol=0, atol=1e-9)


def _axis_correlations(a, b):
    return np.array([np.corrcoef(a[:, i], b[:, i])[0, 1] for i in range(a.shape[1])])


def _correlation_bound(F_inte, F, noise_std, error, sources=3):
    """Per axis, the lowest correlation with F_inte that a correct separation reaches:
    its estimate is F_inte plus the sensor noise plus, for each of the ``sources``
    independent sources, a mixing weight wrong by ``error`` of the observed force's spread
    on that axis: sqrt(var F_inte / (var F_inte + sources error^2 var F + noise^2)),
    from the mixture's own signals."""
    var = np.var(F_inte, axis=0)
    return np.sqrt(var / (var + sources * error ** 2 * np.var(F, axis=0) + noise_std ** 2))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_nonlinear_ica_recovers_the_interaction_force_of_a_known_mixture(seed):
    """The shared mixture (push and slide through A_CONTACT, a Laplace wind along A_WIND)
    with 1000 calibration samples (a 9-feature FastICA needs more than the 300 of the other
    tests). The answer is known: F_inte = A_CONTACT @ contact. Along x, where the wind is
    largest (0.8) and the contact smallest (0.2 push + 0.1 slide), the observed force itself
    correlates only about 0.33 with F_inte; a separation that removes the wind IC must
    bring every axis to the correlation of a correct separation whose three mixing weights
    are each wrong by 3 / sqrt(n_cali) (three standard errors of a direction estimated from
    n_cali samples) of the observed force's spread (_correlation_bound: computed from the
    mixture, not measured; 0.87 / 0.98 / 0.99 on x / y / z). The x and y error must also be
    under a third of the wind there. FastICA must have converged to its tolerance where it
    can: a fit stopped at its iteration cap is an answer of the floating point (seed 2, x:
    0.9665 with OpenBLAS's Haswell/Zen kernels, 0.9767 with SkylakeX at the former cap of
    200; 0.977 on every kernel once converged, measured with OPENBLAS_CORETYPE)."""
    n_cali = 1000
    records, F_inte = mixture_records(seed=seed, n_cali=n_cali)
    state, inte, _ = run_records("nonlinear_ica", records)
    assert not state.method.fit.keep.all()
    s = slice(1200, None)  # the interaction samples
    F = np.array([r.F for r in records])
    baseline = F[s] - F[:200].mean(axis=0)
    assert _axis_correlations(baseline, F_inte[s])[0] < 0.4  # the wind is there to remove
    noise_std = 0.01 / np.sqrt(3.0)  # the uniform(-0.01, 0.01) N sensor noise
    bound = _correlation_bound(F_inte[s], F[s], noise_std, 3 / np.sqrt(n_cali))
    correlations = _axis_correlations(inte[s], F_inte[s])
    assert (correlations > bound).all(), (correlations, bound)
    err = np.sqrt(np.mean((inte[s] - F_inte[s]) ** 2, axis=0))
    wind = np.sqrt(np.mean((F[s] - F_inte[s]) ** 2, axis=0))
    assert (err[:2] < wind[:2] / 3).all(), (err, wind)


def test_the_correlation_bound_rejects_a_separation_that_keeps_the_wind():
    """The bound is tight enough to fail an estimate that keeps a fifth of the wind."""
    records, F_inte = mixture_records(seed=0, n_cali=1000)
    F = np.array([r.F for r in records])[1200:]
    wind = F - F_inte[1200:]
    bound = _correlation_bound(F_inte[1200:], F, 0.0, 3 / np.sqrt(1000))
    leaky = F_inte[1200:] + 0.2 * wind
    assert _axis_correlations(leaky, F_inte[1200:])[0] < bound[0]
