"""Replays separation methods on a log's series: the one place a log meets the methods.

Every method runs through the streaming estimator interface exactly as in the loop
(:func:`hexsep.separation.replay.replay_methods`: the separator's phase logic, then the
method's own update, one sample record at a time). The phases of the log
(:class:`~hexsep.logs.phases.PhasePlan`, found
by the loop's contact trigger or given as times) enter as a scheduled trigger at the plan's
calibration sample, so the windows are the plan's. Signals a log does not carry (torque, rotor
speeds, attitude, body velocities, per-rotor power) are NaN in the records: a method that reads
one passes those samples through and records why, the others are unaffected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexsep.logs.bag_writer import quaternion_from_rpy
from hexsep.logs.phases import PhasePlan
from hexsep.separation import replay as core
from hexsep.separation.model import EstimatorParams
from hexsep.separation.phases import SAMPLE_PERIOD, PhaseConfig


@dataclass
class MethodReplay:
    """One method's result on a log: F_inte_hat (n, 3) in B [N], its fit, or why it failed."""

    F_inte_hat: np.ndarray | None
    diagnostics: dict | None = None
    error: str | None = None


def record_series(series: dict) -> dict:
    """``series`` with every signal a SampleRecord holds: missing ones NaN, attitude from rpy.

    ``rotor_power`` is the log's ``power`` when it has one column per rotor (6), else absent.
    """
    n = len(series["t"])
    out = dict(series)
    for name, width in (("tau_obse", 3), ("rotor_speeds", 6), ("w_B", 3), ("v_B", 3)):
        if name not in out:
            out[name] = np.full((n, width), np.nan)
    if "q_WB" not in out:
        out["q_WB"] = (quaternion_from_rpy(np.asarray(out["rpy_WB"], dtype=float))
                       if "rpy_WB" in out else np.full((n, 4), np.nan))
    power = out.get("power")
    if power is not None and np.asarray(power).reshape(n, -1).shape[1] == 6:
        out["rotor_power"] = np.asarray(power, dtype=float).reshape(n, 6)
    return out


def phase_config_of(plan: PhasePlan, t: np.ndarray, sample_period: float) -> PhaseConfig:
    """The plan as the separator's PhaseConfig: hover from its sample, calibration scheduled."""
    return PhaseConfig(hover_start=float(t[plan.hover]),
                       calibration_samples=plan.calibration_samples,
                       sample_period=sample_period, trigger="scheduled",
                       scheduled_time=float(t[plan.calibration]))


def replay_methods(
    series: dict, methods: list[str], *, seed: int, phases: PhasePlan,
    sample_period: float = SAMPLE_PERIOD, model: EstimatorParams | None = None,
) -> dict[str, MethodReplay]:
    """Each method's F_inte_hat over the whole series, in the plan's phases, every method
    believing ``model`` (the estimator section of ``--scenario-file`` / ``--set``,
    :func:`hexsep.logs.geometry.log_believed_model`; None: the stated default mismatch).

    ``series`` has ``t`` [s] and ``F_obse`` (n, 3) [N, in B], and whatever other signals the
    log carries. Before interaction F_inte_hat = F_obse, as in the loop. A method that cannot
    separate (its fit failed, or it passed every interaction sample through) gets ``error``.
    """
    records = record_series(series)
    config = phase_config_of(phases, np.asarray(series["t"], dtype=float), sample_period)
    interaction = np.arange(len(series["t"])) >= phases.interaction
    results = {}
    for method, run in core.replay_methods(records, methods, seed=seed, config=config,
                                           model=model).items():
        if run.replay is None:
            results[method] = MethodReplay(None, error=run.error)
            continue
        state = run.replay.state
        fit = state.diagnostics
        diagnostics = fit.to_dict() if fit is not None else None
        other = getattr(state.stream.method, "fit", None)  # a fit that is not a 3-D ICA
        if diagnostics is None and hasattr(other, "to_dict"):
            diagnostics = other.to_dict()
        failure = state.failure
        passed = np.all(run.replay.F_inte_hat[interaction] == np.asarray(series["F_obse"])[
            interaction]) and state.stream.bad_samples > 0
        if failure or passed:
            results[method] = MethodReplay(None, diagnostics, error=failure or (
                "every interaction sample passed through: " + "; ".join(state.stream.events[:1])))
            continue
        results[method] = MethodReplay(run.replay.F_inte_hat, diagnostics)
    return results
