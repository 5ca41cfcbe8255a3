"""Closed-loop figures against known answers: the modeling error's bias, the observer's
torque channel, and the README's headline numbers (so they cannot drift)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.fixture(scope="module")
def model_error_and_reference():
    """model_error and no_disturbance to 45 s: 8 s of state-3 (interaction) each."""
    return [Simulate(LoadScenario(name, overrides=["{duration: 45.0}"]), plots=False)
            for name in ("model_error", "no_disturbance")]


def test_model_error_raises_the_raw_error_by_the_tilt_bias(model_error_and_reference):
    model_error, reference = model_error_and_reference
    raw, base = (r.summary["metrics"]["rmse_raw"] for r in model_error_and_reference)
    assert raw["samples"] > 100 and base["samples"] > 100
    assert raw["total"] > base["total"] + 0.5  # Fig. 4.5: modeling error raises the error
    # Known answer: the observer subtracts the thrust it believes, k_f sum(u) cos 47 deg in z,
    # while the plant lifts m g = k_f sum(u) cos 45 deg, so F_obse_z has the bias
    # m g (1 - cos 47 / cos 45) = 0.871 N, and nothing pushes along z.
    h = model_error.scenario.hexarotor
    bias = h.mass * 9.81 * (1 - math.cos(math.radians(model_error.scenario.model_tilt_deg))
                            / math.cos(math.radians(h.tilt_deg)))
    assert raw["z"] == pytest.approx(bias, rel=0.02)
    assert base["z"] < 0.02 * bias


def test_observed_torque_is_the_contact_torque_through_the_observer(wind_45_run):
    """tau_obse against p_BE x F_inte (the wind acts at the body origin: no torque), passed
    through the observer's first-order response (eq. 2.6, gain K_0) at the log rate."""
    s, scenario = wind_45_run.series, wind_45_run.scenario
    tau = np.cross(scenario.hexarotor.p_BE, s["F_inte"])
    decay = np.exp(-scenario.observer.gain[0] * scenario.separation.sample_period)
    response = np.zeros_like(tau)
    for k in range(1, len(tau)):
        response[k] = decay * response[k - 1] + (1 - decay) * tau[k - 1]
    sliding = (s["flight_phase"] >= 3) & (s["flight_phase"] < 5)  # sinus 1 and 2
    error = s["tau_obse"][sliding] - response[sliding]
    rms = np.sqrt(np.mean(error**2, axis=0))
    size = np.sqrt(np.mean(tau[sliding] ** 2, axis=0))
    assert size[2] > 0.5  # friction along x makes a yaw torque -0.5 m * F_x: the test has teeth
    # Measured 0.07 N m of 0.93: friction flips sign between 50 ms samples, the rest agrees.
    assert rms[2] < 0.12 * size[2]
    assert rms[0] < 0.01 and rms[1] < 0.01  # no roll or pitch torque from the contact
    assert np.corrcoef(s["tau_obse"][sliding, 2], tau[sliding, 2])[0, 1] > 0.97


def test_the_committed_default_run_is_what_this_code_gives(wind_45_run):
    """docs/default_run/summary.json, from which the README's "Results of the default run"
    is filled (scripts/doc_figures.py; tests/test_doc_figures.py checks the filling), holds
    the figures of a default run of this code, to the half unit of the README's printed
    digit (5e-4 N; the other Drake the project supports must give them too): a change that
    moves them must rerun it."""
    committed = json.loads((README.parent / "docs/default_run/summary.json").read_text())
    summary = wind_45_run.summary
    assert summary["methods_replayed"] is True and summary["methods"]  # a plain run replays
    pairs = {"raw": ("metrics", "rmse_raw"), "in-loop": ("metrics", "rmse_separated"),
             "lag": ("metrics", "rmse_observer")}
    for name, (a, b) in pairs.items():
        for axis in ("x", "y", "z", "total"):
            assert committed[a][b][axis] == pytest.approx(summary[a][b][axis], rel=0,
                                                            abs=5e-4), (name, axis)
    for method, entry in summary["methods"].items():
        if "total" in entry:
            assert committed["methods"][method]["total"] == pytest.approx(
                entry["total"], rel=0, abs=5e-4), method
