"""The disturbance-separation block in the loop (§3.2, Fig. 3.2-3.4, SPEC §3.7).

Wraps the numpy/scikit-learn core of :mod:`hexsep.separation`: the block only
samples, keeps the buffers in the Context and decides the state; every number
comes from the core, so the in-loop result equals an offline fit on the same
samples bit for bit.
"""

from __future__ import annotations

import copy
import warnings
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from hexsep.separation import SeparationDiagnostics, SeparationWarning, make_separator, separate

HOVER, CALIBRATION, INTERACTION = 0, 1, 2
PHASE_LABELS = ("hover", "calibration", "interaction")


@dataclass
class SeparatorState:
    """The block's abstract state: buffers, current separation state and the fit."""

    phase: int = HOVER
    calibration_start: float = float("nan")  # [s]
    F_prio: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # [N] in B
    F_cali: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # [N] in B
    diagnostics: SeparationDiagnostics | None = None
    failure: str = ""  # why no separation is applied after calibration, if so

    def __deepcopy__(self, memo):
        # Buffers are only ever replaced, never edited in place: a shallow copy is a true copy.
        return copy.copy(self)


def calibration_samples(calibration_duration: float, sample_period: float) -> int:
    """Samples in the calibration window: round(duration / T_s), at least one."""
    return max(1, round(calibration_duration / sample_period))


def contact_detected(F_obse: np.ndarray, F_prio: np.ndarray, threshold: float) -> bool:
    """True when the force along body +y (the end-effector axis) leaves the hover baseline.

    The baseline is the mean of the hover samples; the jump is |F_y - mean(F_prio_y)| > threshold.
    """
    if len(F_prio) == 0:
        return False
    return abs(F_obse[1] - F_prio[:, 1].mean()) > threshold


class DisturbanceSeparator(LeafSystem):
    """Splits the observed force F_obse (B, N) into interaction and "other" (wind) parts.

    Every ``sample_period`` (T_s = 50 ms) the block samples F_obse:
    state-1 hover (from ``hover_start``) fills F_prio; on contact (a jump of
    F_obse along body +y over the hover baseline by ``contact_threshold``), or
    at ``scheduled_time``, state-2 calibration fills F_cali for
    ``calibration_duration`` (round(duration / T_s) samples); then the fit runs once in the
    update that takes the last calibration sample, and
    state-3 applies eq. 3.2-3.3. Before a successful fit the outputs pass
    F_obse through (F_inte_hat = F_obse, F_aero_hat = 0). A failed fit never
    stops the simulation: the cause is kept in the state (:meth:`failure`).

    .. pydrake_system::
        name: DisturbanceSeparator
        input_ports:
        - F_obse
        output_ports:
        - F_inte_hat
        - F_aero_hat
        - phase
    """

    def __init__(
        self, *, method: str, seed: int, sample_period: float, hover_start: float,
        calibration_duration: float, trigger: str = "contact", contact_threshold: float = 1.0,
        scheduled_time: float = 0.0,
    ):
        super().__init__()
        self._method = method
        self._seed = seed
        self._hover_start = hover_start
        self._calibration_samples = calibration_samples(calibration_duration, sample_period)
        self._trigger = trigger
        self._threshold = contact_threshold
        self._scheduled_time = scheduled_time
        self._half_period = 0.5 * sample_period
        self._F_obse = self.DeclareVectorInputPort("F_obse", 3)
        self._state_index = self.DeclareAbstractState(AbstractValue.Make(SeparatorState()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(sample_period, 0.0, self._sample)
        prerequisites = {self._F_obse.ticket(), self.abstract_state_ticket(self._state_index)}
        self.DeclareVectorOutputPort(
            "F_inte_hat", 3, self._calc_inte, prerequisites_of_calc=prerequisites
        )
        self.DeclareVectorOutputPort(
            "F_aero_hat", 3, self._calc_aero, prerequisites_of_calc=prerequisites
        )
        self.DeclareVectorOutputPort(
            "phase", 1, lambda c, o: o.SetAtIndex(0, self.state(c).phase),
            prerequisites_of_calc={self.abstract_state_ticket(self._state_index)},
        )

    def state(self, context) -> SeparatorState:
        """The block's state in ``context`` (buffers, phase, diagnostics)."""
        return context.get_abstract_state(self._state_index).get_value()

    def diagnostics(self, context) -> SeparationDiagnostics | None:
        """The fit's diagnostics once calibration has ended and the fit succeeded."""
        return self.state(context).diagnostics

    def failure(self, context) -> str:
        """Why the fit failed ('' if it did not, or has not run yet)."""
        return self.state(context).failure

    def _sample(self, context, state):
        t = context.get_time()
        if t < self._hover_start - self._half_period:
            return
        old = self.state(context)
        F = self._F_obse.Eval(context)
        new = copy.copy(old)
        if old.phase == HOVER:
            if self._trigger == "scheduled":
                start = t >= self._scheduled_time - self._half_period
            else:
                start = contact_detected(F, old.F_prio, self._threshold)
            if start:
                new.phase = CALIBRATION
                new.calibration_start = t
            else:
                new.F_prio = np.vstack([old.F_prio, F])
        if new.phase == CALIBRATION:
            new.F_cali = np.vstack([old.F_cali, F])
            if len(new.F_cali) >= self._calibration_samples:
                self._fit(new)
                new.phase = INTERACTION
        if new.phase != old.phase or new.F_prio is not old.F_prio or new.F_cali is not old.F_cali:
            state.get_mutable_abstract_state(self._state_index).set_value(new)

    def _fit(self, new: SeparatorState) -> None:
        separator = make_separator(self._method, seed=self._seed)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SeparationWarning)
                new.diagnostics = separator.fit(new.F_prio, new.F_cali)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as e:
            period = 2 * self._half_period
            new.failure = (f"{type(e).__name__}: {e} (F_prio {len(new.F_prio)} and F_cali "
                           f"{len(new.F_cali)} samples at T_s = {period * 1e3:g} ms: "
                           f"{len(new.F_prio) * period:g} s and {len(new.F_cali) * period:g} s)")

    def _inte(self, context) -> np.ndarray:
        F = self._F_obse.Eval(context)
        d = self.state(context).diagnostics
        if d is None:
            return F
        return separate(F, d.W, d.mu, d.A_filt, d.offset)[0]

    def _calc_inte(self, context, output):
        output.set_value(self._inte(context))

    def _calc_aero(self, context, output):
        output.set_value(self._F_obse.Eval(context) - self._inte(context))
