"""The separator's phase logic (§3.2, Fig. 3.2): hover, calibration, interaction.

One pure function, :func:`next_phase`, used by the in-loop ``DisturbanceSeparator`` and by
the offline replay (:mod:`hexsep.separation.replay`), so both cut the same windows out of the same
samples. Every T_s one sample of the observed force F_obse (B, N) goes in:

- before ``hover_start`` the sample belongs to no window (TAKEOFF);
- state-1 hover: the sample joins the hover window, unless the contact trigger fires (a
  jump of F_y over the hover mean by more than ``contact_threshold``) or, with the
  scheduled trigger, t has reached ``scheduled_time``: then calibration starts with it;
- state-2 calibration: ``calibration_samples`` samples, the trigger sample included;
- state-3 interaction: every later sample.

A non-finite F_obse never starts calibration and never enters the hover mean.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

TAKEOFF, HOVER, CALIBRATION, INTERACTION = -1, 0, 1, 2
PHASE_LABELS = ("hover", "calibration", "interaction")

SAMPLE_PERIOD = 0.05
"""[s] T_s, the thesis's 50 ms separation sample period: the default everywhere (scenario,
log replay, command line)."""

DEFAULT_METHOD = "lever_arm"
"""The separation method a scenario that names none runs in the loop, and the one a log is
separated with first: the best-ranked method of the committed benchmark
(docs/compare/REPORT.md, "Ranking") whose total error is at most hover_baseline's in every
scenario. The thesis's scenarios name ``thesis``."""


def reached(t, time: float, sample_period: float):
    """True where the sample(s) at t [s] count as at or after ``time`` [s]: t >= time - T_s / 2.

    The one rounding rule of the phases: a time falls on the nearest sample, in the loop's
    block (hover start, scheduled trigger) and on a log (``--phases`` times) alike.
    """
    return t >= time - 0.5 * sample_period


@dataclass(frozen=True)
class PhaseConfig:
    """What decides the phases; units on every line."""

    hover_start: float  # [s] start of the hover window (the hover phase, after any pattern)
    calibration_samples: int  # [-] samples in state-2
    sample_period: float = SAMPLE_PERIOD  # [s] T_s
    trigger: str = "contact"  # "contact" or "scheduled"
    contact_threshold: float = 1.0  # [N] jump of F_y over the hover mean
    scheduled_time: float = 0.0  # [s] start of calibration with the scheduled trigger
    # [-] samples beyond the first that the jump must last before the calibration starts
    # (0: at the first sample, the thesis's rule)
    contact_hold_samples: int = 0


@dataclass(frozen=True)
class PhaseState:
    """The phase before the next sample, and what the trigger needs to decide."""

    phase: int = HOVER
    calibration_start: float = float("nan")  # [s]
    hover_F_y: np.ndarray = field(default_factory=lambda: np.zeros(0))  # [N] hover samples' F_y
    calibration_count: int = 0  # [-] calibration samples taken so far
    contact_count: int = 0  # [-] consecutive samples beyond the threshold, still in hover

    def __deepcopy__(self, memo):
        return self  # immutable: arrays are replaced, never edited


def phase_config(scenario) -> PhaseConfig:
    """The separator's PhaseConfig of a ``Scenario``: hover from the trajectory's hover phase
    (after its identification pattern and settle, when it flies one), the calibration window,
    the trigger (the loop's block and every replay use this one)."""
    from hexsep.physics.trajectory import hover_window_start

    sp = scenario.separation
    return PhaseConfig(
        hover_start=hover_window_start(scenario.trajectory),
        calibration_samples=calibration_samples(sp.calibration_duration, sp.sample_period),
        sample_period=sp.sample_period, trigger=sp.trigger,
        contact_threshold=sp.contact_threshold, scheduled_time=sp.scheduled_time,
        contact_hold_samples=round(sp.contact_hold / sp.sample_period))


def calibration_samples(calibration_duration: float, sample_period: float) -> int:
    """Samples in the calibration window: round(duration / T_s), at least one."""
    return max(1, round(calibration_duration / sample_period))


def contact_detected(F_obse: np.ndarray, F_prio: np.ndarray, threshold: float) -> bool:
    """True when the force along body +y (the end-effector axis) leaves the hover baseline.

    ``F_prio`` is the (n, 3) hover window or its (n,) F_y column; the baseline is its mean;
    the jump is |F_y - mean(F_prio_y)| > threshold.
    """
    F_prio = np.asarray(F_prio)
    if len(F_prio) == 0:
        return False
    column = F_prio[:, 1] if F_prio.ndim == 2 else F_prio
    return bool(abs(F_obse[1] - column.mean()) > threshold)


def next_phase(config: PhaseConfig, state: PhaseState, t: float,
               F_obse: np.ndarray) -> tuple[int, PhaseState]:
    """(phase of this sample, state after it) for the sample F_obse (B, N) taken at t [s].

    The sample's phase is TAKEOFF, HOVER, CALIBRATION or INTERACTION: the window it belongs
    to. ``state.phase`` is the phase *before* the sample (what the block outputs and logs).
    """
    if not reached(t, config.hover_start, config.sample_period):
        return TAKEOFF, state
    finite = bool(np.all(np.isfinite(F_obse)))
    if state.phase == HOVER:
        if config.trigger == "scheduled":
            start = reached(t, config.scheduled_time, config.sample_period)
        else:
            jump = finite and contact_detected(F_obse, state.hover_F_y, config.contact_threshold)
            if jump and state.contact_count < config.contact_hold_samples:
                # Beyond the threshold, not yet for long enough: still the hover, and not
                # part of its baseline either (it may be the contact).
                return HOVER, replace(state, contact_count=state.contact_count + 1)
            start = jump
        if not start:
            if finite:
                state = replace(state, hover_F_y=np.append(state.hover_F_y, F_obse[1]),
                                contact_count=0)
            return HOVER, state
        state = replace(state, phase=CALIBRATION, calibration_start=float(t))
    if state.phase == CALIBRATION:
        count = state.calibration_count + 1
        phase = INTERACTION if count >= config.calibration_samples else CALIBRATION
        return CALIBRATION, replace(state, phase=phase, calibration_count=count)
    return INTERACTION, state

