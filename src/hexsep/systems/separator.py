"""The disturbance-separation block in the loop (§3.2, Fig. 3.2-3.4, SPEC §3.7).

A thin Drake wrapper of :func:`hexsep.separation.step.separator_step`: the block reads its
input ports, calls the step (phase logic, then the method's own streaming ``update``) and
keeps the returned state in its abstract state. Every number comes from the numpy core, so
the offline replay of the logged signals (:mod:`hexsep.separation.replay`) equals the loop bit for bit.
"""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from hexsep.separation import SeparationDiagnostics, make_estimator
from hexsep.separation.phases import (
    PhaseConfig,
)
from hexsep.separation.step import SeparatorState, initial_separator_state, separator_step
from hexsep.separation.stream import body_velocities


class DisturbanceSeparator(LeafSystem):
    """Splits the observed wrench into interaction and "other" (wind) forces, in B [N].

    Every ``sample_period`` (T_s = 50 ms) the block takes one sample of its inputs: the
    phase logic (:func:`hexsep.separation.phases.next_phase`: hover from ``hover_start``,
    calibration on contact or at ``scheduled_time`` for ``calibration_duration``, then
    interaction) labels it, and the method ``method`` (a registered streaming estimator)
    updates its state with it. The outputs are the method's estimate for the current input
    values given the state so far, i.e. what the update at this instant computes (one cache
    entry serves both). A bad sample or a failing method never stops the simulation: it is
    recorded in the state and the sample passed through (F_inte_hat = F_obse, F_aero_hat = 0).
    ``rotor_power`` is optional: left unconnected, methods get None.

    .. pydrake_system::
        name: DisturbanceSeparator
        input_ports:
        - wrench_hat
        - rotor_speeds
        - plant_state
        - rotor_power
        output_ports:
        - F_inte_hat
        - F_aero_hat
        - phase
        - F_inte_held
        - estimating
    """

    def __init__(self, *, method: str, seed: int, config: PhaseConfig, model=None):
        super().__init__()
        # ``model``: what the method believes (the scenario's estimator section, its tool tip
        # included), never the plant's parameters.
        self._estimator = make_estimator(method, seed=seed, model=model)
        self._config = config
        sample_period = config.sample_period
        self._wrench = self.DeclareVectorInputPort("wrench_hat", 6)
        self._rotor_speeds = self.DeclareVectorInputPort("rotor_speeds", 6)
        self._plant_state = self.DeclareVectorInputPort("plant_state", 13)
        self._rotor_power = self.DeclareVectorInputPort("rotor_power", 6)
        self._state_index = self.DeclareAbstractState(
            AbstractValue.Make(initial_separator_state(self._estimator)))
        state_ticket = self.abstract_state_ticket(self._state_index)
        self._step = self.DeclareCacheEntry(
            "separator_step",
            ValueProducer(allocate=lambda: AbstractValue.Make((None, None, None)),
                          calc=lambda c, v: v.set_value(self._calc_step(c))),
            {self.time_ticket(), state_ticket, self._wrench.ticket(),
             self._rotor_speeds.ticket(), self._plant_state.ticket(),
             self._rotor_power.ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(sample_period, 0.0, self._update)
        step_ticket = {self._step.ticket()}
        self.DeclareVectorOutputPort(
            "F_inte_hat", 3, lambda c, o: o.set_value(self._step.Eval(c)[1]),
            prerequisites_of_calc=step_ticket)
        self.DeclareVectorOutputPort(
            "F_aero_hat", 3, lambda c, o: o.set_value(self._step.Eval(c)[2]),
            prerequisites_of_calc=step_ticket)
        self.DeclareVectorOutputPort(
            "phase", 1, lambda c, o: o.SetAtIndex(0, self.state(c).phase),
            prerequisites_of_calc={state_ticket})
        # The estimate of the last sample, held for T_s (feedback at the separator's rate),
        # and 1 when it was a separation, 0 when a pass-through (no estimate yet).
        self.DeclareVectorOutputPort(
            "F_inte_held", 3, lambda c, o: o.set_value(self.state(c).F_inte_hat),
            prerequisites_of_calc={state_ticket})
        self.DeclareVectorOutputPort(
            "estimating", 1, lambda c, o: o.SetAtIndex(0, float(self.state(c).estimating)),
            prerequisites_of_calc={state_ticket})

    @property
    def estimator(self):
        """The method's estimator object (configuration only; its state is in the Context)."""
        return self._estimator

    @property
    def phase_config(self) -> PhaseConfig:
        """The phase logic's configuration."""
        return self._config

    def state(self, context) -> SeparatorState:
        """The block's state in ``context`` (phase logic and the method's stream state)."""
        return context.get_abstract_state(self._state_index).get_value()

    def diagnostics(self, context) -> SeparationDiagnostics | None:
        """The ICA fit's diagnostics once it has run and succeeded (ICA methods only)."""
        return self.state(context).diagnostics

    def failure(self, context) -> str:
        """Why the method passes samples through ('' if it does not)."""
        return self.state(context).failure

    def _calc_step(self, context):
        x = self._plant_state.Eval(context)
        w_B, v_B = body_velocities(x)
        power = (self._rotor_power.Eval(context) if self._rotor_power.HasValue(context)
                 else None)
        return separator_step(
            self._config, self._estimator, self.state(context), context.get_time(),
            self._wrench.Eval(context), self._rotor_speeds.Eval(context), x[0:4], w_B, v_B,
            power)

    def _update(self, context, state):
        state.get_mutable_abstract_state(self._state_index).set_value(
            self._step.Eval(context)[0])
