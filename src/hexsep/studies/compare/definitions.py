"""The separation benchmark's fixed choices, shared by its run, report and figures."""

from __future__ import annotations

DEFAULT_SCENARIOS = ["no_disturbance", "wind_0", "wind_15", "wind_30", "wind_45", "wind_60",
                     "wind_75", "wind_90", "model_error", "model_error_wind_90",
                     "tether_wind_model_error", "wind_shift", "gust_45", "turbulence_moderate",
                     "turbulence_light", "turbulence_severe", "wind_ramp"]
"""The benchmark's default set: the thesis study's scenarios, then the airspeed-wind ones."""

REFERENCE = "hover_baseline"
"""The no-ICA reference every method is measured against."""

THESIS = "thesis"

CLAIRVOYANT = "clairvoyant"
"""The exact-model reference (its key in compare.json, its column in the reports): per run,
every method of the benchmark replayed again with the plant's exact model and noise
(``believed_model(scenario, exact=True)``), and the one with the lowest state-3 total error
on that run. Chosen with the truth, run by run: an oracle choice, so its mean over seeds is
at or below every single exact-model method's (a lower reference, not a method anyone could
run). Never ranked, never the headline."""

MODEL_FREE = ("thesis", "centred", "windowed", "hover_baseline", "filter_bank", "wrench6",
              "online_ica", "nonlinear_ica")
"""Methods that read nothing of the estimator model: replayed with the exact model they give,
sample for sample, what they give with the believed one, so the clairvoyant reuses their
believed replay instead of repeating it (``tests/test_compare.py`` checks, by replaying every
registered method with two different models, that this list holds exactly the methods whose
output does not move)."""

TARGET_SCENARIOS = ["gust_45", "wind_shift", "wind_ramp", "turbulence_moderate"]
"""The scenarios of the estimator-model targets (docs/methods.md)."""

NORMAL_SCENARIOS = ["gust_45", "wind_shift"]
"""Where the wall-normal (body y) separation target is checked."""

IDENTIFIED = "aero_ident"
"""The method that identifies its model in free flight (checked against the clairvoyant)."""

FOLDED = {"kalman": "lever_arm"}
"""Methods folded into another: not in the default method list (kalman's output differed from
lever_arm's by a median 3e-5 N over 70 runs: its filtering gains nothing here)."""

TIMESERIES_RUN = "wind_45"
"""The run whose time series the figure shows (seed index 0), when it is in the set."""

ESTIMATES_FILE = "estimates.csv"
"""Every method's F_inte_hat on the time-series run, written in its run folder by the worker."""

EQUAL_TOLERANCE = 1e-9
"""[N] Errors closer than this are equal: wrench6 with no "other" IC is hover_baseline
computed another way, and their RMSE differ by rounding (~1e-16 N)."""


def timeseries_run(scenarios: list[str]) -> str | None:
    """The scenario whose seed-0 run the time-series figure shows: TIMESERIES_RUN, else the
    first of ``scenarios``."""
    if TIMESERIES_RUN in scenarios:
        return TIMESERIES_RUN
    return scenarios[0] if scenarios else None
