"""``wrench6``: ICA on the 6-D wrench, "other" ICs by hover power (thesis §6.4, recs. 2, 6)."""

import numpy as np
from mixtures import mixture_records, run_records

from hexsep.separation.ica_features import OTHER_RATIO


def test_wrench6_removes_the_wind_and_the_torque_residuals_of_a_known_mixture():
    # Six sources in six channels: push, slide (contact: force and its moment at the tip),
    # the wind (force only) and three torque residuals present in hover and calibration.
    records, F_inte = mixture_records(torque_noise=0.05)
    state, inte, _ = run_records("wrench6", records)
    fit = state.method.fit
    other = np.flatnonzero(~fit.keep)
    assert len(other) == 4, fit.ratio  # the wind and the three residuals
    assert np.all(fit.ratio[fit.keep] < 0.05) and np.all(fit.ratio[~fit.keep] > OTHER_RATIO)
    wind = np.array([r.F for r in records])[500:] - F_inte[500:]
    err = inte[500:] - F_inte[500:]
    assert np.sqrt(np.mean(err**2)) < 0.15 * np.sqrt(np.mean(wind**2))


def test_wrench6_without_a_disturbance_in_hover_is_the_hover_baseline():
    """No IC is present in hover, so none is removed: F_obse - mean(F_prio) exactly."""
    records, _ = mixture_records(torque_noise=0.05)
    quiet = []
    for r in records[:200]:  # hover: only tiny residuals, no wind
        quiet.append(type(r)(**{**r.__dict__, "F": r.F * 1e-3, "tau": r.tau * 1e-3}))
    records = quiet + records[200:]
    state, inte, _ = run_records("wrench6", records)
    assert state.method.fit.keep.all()
    F = np.array([r.F for r in records])
    np.testing.assert_allclose(inte[500:], F[500:] - F[:200].mean(axis=0), rtol=0, atol=1e-9)


def test_why_two_ica_methods_agree_names_the_ic_choice():
    """The ranking's reason for an equal output follows the fit: no IC removed is the hover
    baseline's offset; every IC removed (each passes the hover-power rule, as in a turbulent
    hover: wrench6 and nonlinear_ica on turbulence_moderate) is a constant estimate; a mixed
    choice is "the same fit"."""
    from types import SimpleNamespace

    from hexsep.separation.replay import why_same

    def replay(keep):
        fit = SimpleNamespace(keep=np.array(keep))
        return SimpleNamespace(state=SimpleNamespace(
            failure="", stream=SimpleNamespace(method=SimpleNamespace(fit=fit))))

    assert why_same(replay([True, True, True])).startswith("no IC removed")
    assert why_same(replay([False, False, False])).startswith("every IC removed")
    assert why_same(replay([True, False, True])) == (
        "the same fit, the same estimate sample by sample")
