"""Wind force on the body, eq. 4.4 with the rotation of eq. 4.5 corrected (SPEC §3.3)."""

from __future__ import annotations

import functools

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from hexsep.params import WindParams
from hexsep.systems._spatial_force import force_at_body_origin


def wind_direction(angle_deg: float) -> np.ndarray:
    """Unit wind direction in W: R_z(theta) e_x = (cos theta, sin theta, 0)."""
    theta = np.deg2rad(angle_deg)
    return np.array([np.cos(theta), np.sin(theta), 0.0])


def wind_noise(seed: int, k: int) -> float:
    """The k-th standard-normal noise sample n_k of the scenario seeded ``seed``.

    A counter-based generator (Philox keyed by the seed, counter k), so the
    sample is a pure function of (seed, k): the same at any step size or restart.
    The generator object is reused with its state reset to counter k, which gives the
    same sample as ``Generator(Philox(key=seed, counter=k)).standard_normal()``
    in a third of the time.
    """
    return float(philox_at(int(seed) & (2**64 - 1), k).standard_normal())


def philox_at(key: int, k: int) -> np.random.Generator:
    """The reused Generator of Philox keyed by ``key``, its state reset to counter k.

    Draws from it equal those of ``Generator(Philox(key=key, counter=k))``: a pure function
    of (key, k), whatever was drawn before.
    """
    bit_generator, generator = _philox(key)
    bit_generator.state = {
        "bit_generator": "Philox",
        "state": {"counter": np.array([int(k), 0, 0, 0], dtype=np.uint64),
                  "key": np.array([key, 0], dtype=np.uint64)},
        "buffer": np.zeros(4, dtype=np.uint64), "buffer_pos": 4, "has_uint32": 0,
        "uinteger": 0,
    }
    return generator


@functools.lru_cache(maxsize=16)
def _philox(key: int) -> tuple[np.random.Philox, np.random.Generator]:
    """A reusable Philox bit generator keyed by ``key`` and a Generator drawing from it."""
    bit_generator = np.random.Philox(key=key)
    return bit_generator, np.random.Generator(bit_generator)


def wind_force(
    t: float, noise: float, wind: WindParams, direction: np.ndarray | None = None
) -> np.ndarray:
    """F_aero_W [N] = R_z(theta) [A + B sin(2 pi f t) + C n, 0, 0]^T (eq. 4.4), zero if disabled.

    ``direction`` may pass :func:`wind_direction` of ``wind.angle_deg`` precomputed.
    """
    if not wind.enabled:
        return np.zeros(3)
    magnitude = (
        wind.constant
        + wind.sine_amplitude * np.sin(2 * np.pi * wind.sine_frequency * t)
        + wind.noise_amplitude * noise
    )
    return magnitude * (wind_direction(wind.angle_deg) if direction is None else direction)


class WindSource(LeafSystem):
    """Wind pushing the body origin, as a spatial force for the plant and as a vector.

    State: the current noise sample n_k, held for ``wind.noise_period``.

    .. pydrake_system::
        name: WindSource
        output_ports:
        - spatial_force
        - F_aero_W
        - tau_aero_B
        - v_wind_W

    ``tau_aero_B`` and ``v_wind_W`` are zero (the force acts at the body origin and has no
    wind velocity behind it); they give the thesis model the airspeed model's outputs.
    """

    def __init__(self, wind: WindParams, *, body_index, seed: int):
        super().__init__()
        self._wind = wind
        self._direction = wind_direction(wind.angle_deg)
        self._body_index = body_index
        self._seed = seed
        self._noise = self.DeclareDiscreteState(np.array([wind_noise(seed, 0)]))
        self.DeclarePeriodicDiscreteUpdateEvent(wind.noise_period, 0.0, self._draw)
        self.DeclareAbstractOutputPort(
            "spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial_force,
            prerequisites_of_calc={self.time_ticket(), self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "F_aero_W", BasicVector(3), self._calc_force,
            prerequisites_of_calc={self.time_ticket(), self.xd_ticket()},
        )
        for name in ("tau_aero_B", "v_wind_W"):
            self.DeclareVectorOutputPort(name, 3, lambda c, o: o.set_value(np.zeros(3)),
                                         prerequisites_of_calc={self.nothing_ticket()})

    def _draw(self, context, discrete_state):
        k = round(context.get_time() / self._wind.noise_period)
        discrete_state.get_mutable_vector().SetAtIndex(0, wind_noise(self._seed, k))

    def _force(self, context) -> np.ndarray:
        noise = context.get_discrete_state_vector().GetAtIndex(0)
        return wind_force(context.get_time(), noise, self._wind, self._direction)

    def _calc_force(self, context, output):
        output.set_value(self._force(context))

    def _calc_spatial_force(self, context, output):
        output.set_value(force_at_body_origin(self._body_index, self._force(context)))
