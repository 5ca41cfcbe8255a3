"""Each rotor's speed as the ESCs report it over bidirectional DShot.

Every ``sample_period`` T the true speed w_i [rad/s] gets Gaussian noise of std ``noise``
[rad/s] (a pure function of (seed, sample, rotor)), then the eRPM frame's quantisation
(:func:`hexsep.physics.sensing.dshot_speed`): the electrical period 60e6 / (pole_pairs rpm)
rounded to whole microseconds, sent as a 9-bit mantissa and 3-bit exponent, decoded back.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from hexsep.params import EscTelemetryParams
from hexsep.physics.noise import telemetry_noise
from hexsep.physics.sensing import dshot_speed

ESC_NOISE_KEY = 0x5EED_0013
"""Mixed into the scenario seed for the ESC telemetry's noise."""


class EscTelemetry(LeafSystem):
    """The rotor speeds [rad/s] sampled every ``sample_period``, noisy, DShot-quantised, held.

    State: [k, the 6 speeds of sample k], k the last sample taken (-1 before any). Sample k
    is the input at t = k T, before the events of that instant (the rotors' own update at
    k T included). A periodic discrete update stores it; until it has, at t = k T itself (a
    log at that instant, a block updating at the same instant), the output computes it from
    the input, so every reader at k T sees sample k and the block adds no delay of Drake's
    event order. ``pole_pairs`` 0: no quantisation.

    .. pydrake_system::
        name: EscTelemetry
        input_ports:
        - rotor_speeds
        output_ports:
        - rotor_speeds
    """

    def __init__(self, params: EscTelemetryParams, *, seed: int):
        super().__init__()
        if not params.sample_period > 0.0:
            raise ValueError(f"esc.sample_period must be > 0 [s], got {params.sample_period}")
        self._period = float(params.sample_period)
        self._noise = float(params.noise)
        self._pole_pairs = int(params.pole_pairs)
        self._key = (int(seed) ^ ESC_NOISE_KEY) & (2**64 - 1)
        self._speeds = self.DeclareVectorInputPort("rotor_speeds", 6)
        initial = np.zeros(7)
        initial[0] = -1.0
        self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        # It changes with the sample index (time), its stored sample and the input only.
        self.DeclareVectorOutputPort(
            "rotor_speeds", 6, self._calc_speeds,
            prerequisites_of_calc={self.time_ticket(), self.xd_ticket(),
                                   self._speeds.ticket()})

    def _sample_index(self, context) -> int:
        return math.floor(context.get_time() / self._period + 1e-9)

    def _reading(self, context, k: int) -> np.ndarray:
        """Sample k of the input's rotor speeds [rad/s], with noise and quantisation."""
        w = self._speeds.Eval(context)
        if self._noise > 0.0:
            w = w + self._noise * telemetry_noise(self._key, k, 6)
        return np.array([dshot_speed(v, self._pole_pairs) for v in w.tolist()])

    def _calc_speeds(self, context, output):
        state = context.get_discrete_state(0).value()
        k = self._sample_index(context)
        output.set_value(self._reading(context, k) if k > round(state[0]) else state[1:7])

    def _update(self, context, discrete_state):
        k = self._sample_index(context)
        discrete_state.set_value(0, np.concatenate([[k], self._reading(context, k)]))
