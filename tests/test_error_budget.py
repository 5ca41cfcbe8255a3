"""The error budget: the lag, the observer's own error and the remainder, with their cross terms.

The remainder is defined as what the other two leave of the total error, so the three add up
whatever the oracle computes; what can be wrong is the references the first two subtract
(F_inte_filt, F_dist_filt) and the budget's arithmetic. Both are tested here.
"""

from __future__ import annotations

import numpy as np
from observer_truth import filtered_truth

from hexsep.metrics import BUDGET_TERMS, error_budget
from hexsep.separation.phases import CALIBRATION, INTERACTION


def synthetic_series(n=400, seed=2):
    rng = np.random.default_rng(seed)
    F_inte = rng.normal(size=(n, 3)) + [0.0, -5.0, 0.0]
    F_inte_filt = F_inte + 0.1 * rng.normal(size=(n, 3))
    F_dist_filt = F_inte_filt + [1.0, 1.0, 0.0] + 0.2 * rng.normal(size=(n, 3))
    F_obse = F_dist_filt + 0.05 * rng.normal(size=(n, 3))
    phase = np.where(np.arange(n) < 100, CALIBRATION, INTERACTION)
    return {"F_inte": F_inte, "F_inte_filt": F_inte_filt, "F_dist_filt": F_dist_filt,
            "F_obse": F_obse, "phase": phase}


def test_each_term_is_its_definition_and_the_cross_terms_close_the_mean_squares():
    s = synthetic_series()
    F_hat = s["F_obse"] - [1.0, 0.9, 0.0]
    b = error_budget(s, F_hat)
    m = s["phase"] == INTERACTION
    # independent: each term by its definition; the remainder as the filtered non-contact
    # forces (F_dist_filt - F_inte_filt) less what the method removes (F_obse - F_hat)
    lag = s["F_inte_filt"][m] - s["F_inte"][m]
    obs = s["F_obse"][m] - s["F_dist_filt"][m]
    rest = (s["F_dist_filt"][m] - s["F_inte_filt"][m]) - (s["F_obse"][m] - F_hat[m])
    total = F_hat[m] - s["F_inte"][m]
    assert BUDGET_TERMS == ("lag", "observer", "remainder")
    for name, e in zip(BUDGET_TERMS, (lag, obs, rest), strict=True):
        assert np.isclose(b[name]["total"], np.sqrt(np.mean(np.sum(e * e, axis=1))))
        assert np.isclose(b[name]["y"], np.sqrt(np.mean(e[:, 1] ** 2)))
        assert b[name]["samples"] == m.sum()
    assert np.isclose(b["total"]["total"], np.sqrt(np.mean(np.sum(total**2, axis=1))))
    assert np.isclose(b["cross"]["lag*observer"], 2 * np.mean(np.sum(lag * obs, axis=1)))
    ms = sum(b[k]["total"] ** 2 for k in BUDGET_TERMS) + sum(b["cross"].values())
    assert np.isclose(ms, b["total"]["total"] ** 2, rtol=1e-12)
    # this F_hat removes a constant, not the air's deviation, which is left in the remainder
    assert b["remainder"]["total"] > b["observer"]["total"]


def test_the_budget_of_a_closed_loop_run_against_the_observer_recursion_by_hand(
        true_forces_at_the_observer_rate):
    """A closed-loop run with contact, airspeed wind and a tether: the budget's lag, observer's
    own error and remainder from the run's time series equal the same terms with the
    references computed by hand (the observer's recursion on the plant's true forces,
    tests/observer_truth.py), to 1e-6 of each. A budget fed a wrong F_dist_filt (noise,
    unfiltered, a gain 10 % off) fails here, where a check that the terms add up would not."""
    truth = true_forces_at_the_observer_rate
    s = truth["series"]
    ref = filtered_truth(truth)
    mask = np.zeros(len(s["t"]), bool)
    mask[ref["log_rows"]] = True
    assert s["phase"][mask].max() >= CALIBRATION  # the separator's calibration, in contact
    b = error_budget(s, s["F_inte_hat"], mask)
    rows = ref["log_rows"]
    lag = ref["log_inte"] - s["F_inte"][rows]
    obs = s["F_obse"][rows] - ref["log_dist"]
    rest = (ref["log_dist"] - ref["log_inte"]) - (s["F_obse"][rows] - s["F_inte_hat"][rows])
    for name, e in zip(BUDGET_TERMS, (lag, obs, rest), strict=True):
        for axis, column in (("x", 0), ("y", 1), ("z", 2)):
            assert np.isclose(b[name][axis], np.sqrt(np.mean(e[:, column] ** 2)),
                              rtol=1e-6, atol=1e-9), (name, axis)
    assert b["lag"]["total"] > 0.1 and b["observer"]["total"] > 0.01  # the terms are there
