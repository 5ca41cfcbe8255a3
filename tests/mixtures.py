"""Hand-made mixtures with a known answer, shared by the estimator and method tests."""

from __future__ import annotations

import numpy as np

from hexsep.separation.phases import CALIBRATION, HOVER, INTERACTION
from hexsep.separation.stream import advance, initial_stream_state, make_record
from hexsep.separation.stream import make_estimator as _make

T_S = 0.05
A_CONTACT = np.array([[0.2, 0.1], [1.0, 0.0], [0.1, 1.0]])  # columns: normal, friction-like
A_WIND = np.array([0.8, 0.5, 0.05])
LEVER = np.array([0.0, 0.5, 0.0])  # [m] the contact acts at the tip


def sources(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(contact (n, 2), wind (n,)): a square push, a sinus, and a heavy-tailed wind."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * T_S
    push = 3.0 + np.sign(np.sin(2 * np.pi * 0.2 * t + 0.3))
    slide = 0.8 * np.sin(2 * np.pi * 0.7 * t)
    wind = 0.6 * rng.laplace(size=n)
    return np.column_stack([push, slide]), wind


def mixture_records(n_prio=200, n_cali=300, n_inte=300, seed=0, torque_noise=0.0,
                    wind_direction=None):
    """Records of a known mixture and the true interaction force of each.

    Hover: wind only. Calibration and interaction: contact (two sources through A_CONTACT)
    plus wind. Torques: the contact's moment about LEVER, none from the wind, plus
    ``torque_noise`` [N m] of independent uniform noise per axis (present in every phase).
    ``wind_direction(k)`` (3,) replaces A_WIND at sample k (a changing mixing).
    """
    n = n_prio + n_cali + n_inte
    contact, wind = sources(n, seed)
    contact[:n_prio] = 0.0
    F_inte = contact @ A_CONTACT.T
    directions = (np.array([wind_direction(k) for k in range(n)]) if wind_direction
                  else np.tile(A_WIND, (n, 1)))
    F = F_inte + wind[:, None] * directions
    rng = np.random.default_rng(seed + 1)
    tau = np.cross(LEVER, F_inte) + torque_noise * rng.uniform(-1, 1, size=(n, 3))
    phases = [HOVER] * n_prio + [CALIBRATION] * n_cali + [INTERACTION] * n_inte
    records = [make_record(k * T_S, phases[k], np.r_[tau[k], F[k]], np.full(6, 760.0),
                           np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3), np.full(6, 50.0))
               for k in range(n)]
    return records, F_inte


def run_records(method: str, records, seed=0, **kwargs):
    """(final StreamState, F_inte_hat (n, 3), F_aero_hat (n, 3)) of ``method`` on ``records``."""
    estimator = _make(method, seed=seed, **kwargs)
    state = initial_stream_state(estimator)
    inte, aero = [], []
    for record in records:
        state, i, a = advance(estimator, state, record)
        inte.append(i)
        aero.append(a)
    return state, np.array(inte), np.array(aero)
