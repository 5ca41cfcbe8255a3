"""``nonlinear_ica``: ICA on quadratic force features (thesis §6.4, rec. 3)."""

import numpy as np
from mixtures import mixture_records as _mixture_records
from mixtures import run_records

from hexsep.separation.nonlinear_ica import quadratic_features


def mixture_records():
    """The shared mixture plus 0.01 N of sensor noise: the binary push alone would make
    push^2 a linear function of push, a rank-deficient feature window."""
    records, F_inte = _mixture_records()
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


def test_nonlinear_ica_removes_a_hover_disturbance_of_a_known_mixture():
    records, F_inte = mixture_records()
    state, inte, _ = run_records("nonlinear_ica", records)
    assert not state.method.fit.keep.all()
    wind = np.array([r.F for r in records])[500:] - F_inte[500:]
    err = inte[500:] - F_inte[500:]
    assert np.sqrt(np.mean(err**2)) < np.sqrt(np.mean(wind**2))
