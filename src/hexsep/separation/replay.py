"""Replay of logged samples through any registered method: the one replay of every method.

The time-series logger samples, at the instants the in-loop DisturbanceSeparator does,
every signal the separator reads (the observer's wrench, the rotor speeds, the attitude
and the body velocities; the rotor power where logged). :func:`replay` feeds them, one
record at a time, through the same :func:`hexsep.separation.step.separator_step` as the
block (phase logic, then the method's own streaming update), so a replay of the in-loop
method equals the loop bit for bit, and every other method runs on exactly the same data.
:func:`replay_methods` replays several and keeps a failing fit as that method's error; the
run summary (:func:`compare_methods`), ``hexsep compare`` and the log tools all call it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from hexsep.errors import FIT_ERRORS
from hexsep.metrics import rmse
from hexsep.separation.ica import SeparationError
from hexsep.separation.model import EstimatorParams
from hexsep.separation.phases import CALIBRATION, INTERACTION, PhaseConfig
from hexsep.separation.step import SeparatorState, initial_separator_state, separator_step
from hexsep.separation.stream import make_estimator

BASELINE = "hover_baseline"
"""Name of the no-ICA reference method: F_inte_hat = F_obse - mean(F_prio)."""

RECORD_SIGNALS = ("tau_obse", "F_obse", "rotor_speeds", "q_WB", "w_B", "v_B")
"""The series a replay needs (``rotor_power`` too where the log has it)."""


@dataclass
class Replay:
    """What a replay produced: estimates per sample, the final state and the cost."""

    F_inte_hat: np.ndarray  # (n, 3) [N] in B
    F_aero_hat: np.ndarray  # (n, 3) [N] in B
    phase: np.ndarray  # (n,) the separator's phase before each sample, as logged
    state: SeparatorState
    cost_per_sample: float  # [s] mean wall time of one separator_step


@dataclass
class MethodReplay:
    """One method's replay, or the error its fit or update raised (then ``replay`` is None)."""

    replay: Replay | None
    error: str = ""


def replay(series: dict, method: str, *, seed: int, config: PhaseConfig,
           model: EstimatorParams | None = None) -> Replay:
    """Feeds the logged samples of ``series`` through ``method``, one record at a time.

    ``series`` is the dict of :func:`hexsep.simulate.collect_series` or
    :func:`hexsep.results.read_series`; ``seed`` the run's seed (FastICA's random state);
    ``model`` what the method believes (:func:`hexsep.scenario.believed_model`; default the
    stated mismatch of :class:`EstimatorParams`), the tool tip p_BE included.
    """
    estimator = make_estimator(method, seed=seed, model=model)
    state = initial_separator_state(estimator)
    t = np.asarray(series["t"], dtype=float)
    n = len(t)
    missing = [k for k in RECORD_SIGNALS if k not in series]
    if missing:
        raise SeparationError(f"the log has no {', '.join(missing)} columns (written before "
                              "they were logged): rerun the scenario")
    wrench = np.hstack([np.asarray(series["tau_obse"], dtype=float),
                        np.asarray(series["F_obse"], dtype=float)])
    rotor_speeds = np.asarray(series["rotor_speeds"], dtype=float)
    q_WB, w_B, v_B = (np.asarray(series[k], dtype=float) for k in ("q_WB", "w_B", "v_B"))
    power = series.get("rotor_power")
    F_inte_hat, F_aero_hat, phase = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
    start = time.perf_counter()
    for k in range(n):
        phase[k] = state.phase
        state, F_inte_hat[k], F_aero_hat[k] = separator_step(
            config, estimator, state, t[k], wrench[k], rotor_speeds[k], q_WB[k], w_B[k],
            v_B[k], None if power is None else np.asarray(power[k], dtype=float))
    cost = (time.perf_counter() - start) / max(n, 1)
    return Replay(F_inte_hat, F_aero_hat, phase, state, cost)


def replay_methods(series: dict, methods: list[str], *, seed: int, config: PhaseConfig,
                   model: EstimatorParams | None = None) -> dict[str, MethodReplay]:
    """Each method of ``methods`` replayed on ``series``; a fit that raises one of
    :data:`hexsep.errors.FIT_ERRORS` becomes that method's ``error``, the others go on."""
    results = {}
    for method in methods:
        try:
            results[method] = MethodReplay(replay(series, method, seed=seed, config=config,
                                                  model=model))
        except FIT_ERRORS as e:
            results[method] = MethodReplay(None, f"{type(e).__name__}: {e}")
    return results


def separation_windows(
    series: dict, hover_start: float, calibration_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """(F_prio, F_cali) of a logged run, the samples the in-loop block fitted on [N, in B].

    ``hover_start`` is the trajectory's hover start [s]; ``calibration_samples`` the block's
    calibration length. Raises SeparationError if the run never reached calibration.
    """
    phase = np.asarray(series["phase"])
    if not np.any(phase == CALIBRATION):
        raise SeparationError("the run never entered calibration: nothing to fit")
    # The sample at which the block switched to calibration is logged with the hover phase.
    start = int(np.argmax(phase == CALIBRATION)) - 1
    t = np.asarray(series["t"])
    hover = (t >= hover_start - 1e-9) & (np.arange(len(t)) < start)
    F = np.asarray(series["F_obse"])
    return F[hover], F[start:start + calibration_samples]


def method_errors(series: dict, F_inte_hat: np.ndarray) -> dict:
    """State-3 RMSE of an estimate: vs F_inte (the rmse dict) plus ``separation`` vs F_inte_filt.

    The logged phase decides state-3. ``separation`` is absent from a log without F_inte_filt.
    """
    interaction = np.asarray(series["phase"]) == INTERACTION
    errors = rmse(F_inte_hat, series["F_inte"], interaction)
    if "F_inte_filt" in series:
        errors["separation"] = rmse(F_inte_hat, series["F_inte_filt"], interaction)
    return errors


def compare_methods(series: dict, methods: list[str], *, seed: int, config: PhaseConfig,
                    model: EstimatorParams | None = None) -> dict:
    """State-3 errors of each method replayed on a run: {method: errors or {"error": ...}}.

    Errors as :func:`method_errors`, plus ``bad_samples`` and ``failure``.
    """
    runs = replay_methods(series, methods, seed=seed, config=config, model=model)
    return replay_errors(series, runs, seed=seed, model=model)


def replay_errors(series: dict, runs: dict[str, MethodReplay], *, seed: int,
                  model: EstimatorParams | None = None) -> dict:
    """:func:`compare_methods`' entries for replays already made (:func:`replay_methods`)."""
    results = {}
    for method, run in runs.items():
        if run.replay is None:
            results[method] = {"error": run.error}
            continue
        results[method] = {**method_errors(series, run.replay.F_inte_hat),
                           "bad_samples": run.replay.state.stream.bad_samples,
                           "failure": run.replay.state.failure}
        described = make_estimator(method, seed=seed, model=model).describe(
            run.replay.state.stream.method)
        if described.get("identification") is not None:
            results[method]["identification"] = described["identification"]
    return results


SAME_TOLERANCE = 1e-9
"""[N] two methods whose F_inte_hat differ by at most this on every state-3 sample give the
same output: one is the other computed another way, and a ranking counts it once."""


def why_same(replay: Replay) -> str:
    """Why a method's output equals another's, from its final state ('' if unknown)."""
    method = replay.state.stream.method
    fit = getattr(method, "fit", None)
    failure = replay.state.failure
    if failure:
        return f"no separation applied ({failure})"
    keep = getattr(fit, "keep", None)
    if keep is None:
        start = getattr(fit, "base", None)  # online_ica starts from wrench6's fit
        keep = getattr(start, "keep", None)
    if keep is not None and bool(np.all(keep)):
        return "no IC removed (none passes the hover-power rule): the hover baseline's offset"
    if keep is not None and not bool(np.any(keep)):
        return ("every IC removed (all pass the hover-power rule, as in a turbulent hover): "
                "a constant estimate")
    ident = getattr(method, "ident", None)
    if isinstance(ident, dict) and str(ident.get("status", "")).startswith("air model refused"):
        return "its air model refused in free flight: lever_arm's split"
    return "the same fit, the same estimate sample by sample"


def same_outputs(replays: dict[str, Replay], mask: np.ndarray, *,
                 order: list[str] | None = None, tol: float = SAME_TOLERANCE) -> dict:
    """{method: {"same_as": earlier method, "max_difference": N, "why": ...}} for each method
    whose state-3 output equals (within ``tol`` on every sample and axis) that of a method
    before it in ``order`` (default: ``replays``' order; put the reference first)."""
    names = [m for m in (order or list(replays)) if m in replays]
    out: dict[str, dict] = {}
    for i, m in enumerate(names):
        for ref in names[:i]:
            if ref in out:
                continue  # compare with the first of each group only
            d = float(np.max(np.abs(replays[m].F_inte_hat[mask] - replays[ref].F_inte_hat[mask]),
                             initial=0.0))
            if d <= tol:
                out[m] = {"same_as": ref, "max_difference": d, "why": why_same(replays[m])}
                break
    return out
