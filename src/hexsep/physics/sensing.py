"""The vehicle's sensors as pure maths: filters, noise, vibration, DShot telemetry, pose noise.

Shared by :mod:`hexsep.systems.imu`, :mod:`hexsep.systems.state_estimate` and
:mod:`hexsep.systems.esc_telemetry`; numpy only, no Drake.

First-order low-pass H(s) = w_c / (s + w_c), w_c = 2 pi f_c, sampled every T:

- a signal u held constant over each interval (a zero-order hold, as a discrete plant's
  acceleration is over its step) gives exactly y_k+1 = y_k + (1 - e) (u_k - y_k),
  e = exp(-w_c T) (:func:`lowpass_decay`, :func:`lowpass_step`);
- white noise of one-sided density N [unit/sqrt(Hz)] (two-sided S_0 = N^2 / 2) gives the
  stationary Ornstein-Uhlenbeck process of variance
      sigma^2 = int_-inf^inf S_0 |H(j 2 pi f)|^2 df = (N^2 / 2) int df / (1 + (f / f_c)^2)
              = (N^2 / 2) pi f_c,   sigma = N sqrt(pi f_c / 2)
  (:func:`filtered_noise_std`), whose samples every T are exactly the AR(1) process
  n_k+1 = e n_k + sqrt(1 - e^2) sigma xi_k, xi_k ~ N(0, 1) (:func:`filtered_noise_step`);
- a sinusoid of frequency f leaves it, once settled, scaled by 1 / sqrt(1 + (f / f_c)^2) and
  delayed in phase by atan(f / f_c) (:func:`lowpass_response`).
"""

from __future__ import annotations

import math

import numpy as np

from hexsep.physics.kinematics import quaternion_product, rotation_quaternion

DSHOT_MANTISSA_MAX = 511
"""Largest 9-bit mantissa of a DShot eRPM telemetry frame."""

DSHOT_EXPONENT_MAX = 7
"""Largest 3-bit exponent of a DShot eRPM telemetry frame."""


def whole_steps(value: float, time_step: float) -> int | None:
    """``value`` [s] as a whole number of plant steps ``time_step`` [s], or None when it is
    not one (to 1e-9 of the ratio): a sensor reads the plant, whose state changes once a
    step, so its sample period and latency are counted in steps."""
    steps = value / time_step
    k = round(steps)
    return k if abs(steps - k) <= 1e-9 * max(steps, 1.0) else None


def lowpass_decay(cutoff_hz: float, period: float) -> float:
    """e = exp(-2 pi f_c T) [-]: how much of the first-order low-pass's state survives one
    sample period T [s] at the cutoff f_c [Hz]."""
    return math.exp(-2.0 * math.pi * cutoff_hz * period)


def lowpass_step(y: np.ndarray, u: np.ndarray, decay: float) -> np.ndarray:
    """y one period later: y + (1 - e) (u - y), the exact sample of the continuous low-pass
    driven by u held over the period (e from :func:`lowpass_decay`; y, u in one unit)."""
    return y + (1.0 - decay) * (u - y)


def filtered_noise_std(density: float, cutoff_hz: float) -> float:
    """sigma = N sqrt(pi f_c / 2) [unit]: the stationary std of white noise of one-sided
    density N [unit/sqrt(Hz)] through the first-order low-pass of cutoff f_c [Hz]."""
    return density * math.sqrt(0.5 * math.pi * cutoff_hz)


def filtered_noise_step(n: np.ndarray, xi: np.ndarray, decay, std) -> np.ndarray:
    """The filtered noise one period later: e n + sqrt(1 - e^2) sigma xi (exact AR(1)
    sampling of the low-passed white noise; xi standard normals, sigma = ``std``)."""
    return decay * n + np.sqrt(1.0 - decay * decay) * std * xi


def bias_walk_step(b: np.ndarray, xi: np.ndarray, walk: float, period: float) -> np.ndarray:
    """The bias one period T [s] later: b + sigma_w sqrt(T) xi, a random walk of density
    sigma_w [unit/s/sqrt(Hz)] (variance sigma_w^2 t after t seconds); xi standard normals."""
    return b + walk * math.sqrt(period) * xi


def lowpass_response(frequency_hz, cutoff_hz: float):
    """(gain [-], phase [rad]) of the first-order low-pass at ``frequency_hz`` (scalar or
    array): 1 / sqrt(1 + (f / f_c)^2) and -atan(f / f_c)."""
    ratio = np.asarray(frequency_hz, dtype=float) / cutoff_hz
    return 1.0 / np.sqrt(1.0 + ratio * ratio), -np.arctan(ratio)


def rotor_disc_bases(
    axes: np.ndarray, positions: np.ndarray, spin_signs: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(e1, e2), each (6, 3) in B: two unit vectors spanning each rotor's disc plane, so that
    cos(theta) e1 + sin(theta) e2 turns with the rotor as theta grows.

    e1_i is the direction from the body origin to the hub, less its part along the thrust axis
    n_i (``axes``, unit); e2_i = (-s_i n_i) x e1_i: rotor i turns about -s_i n_i, since its
    drag moment on the body, s_i k_m u_i n_i (``spin_signs`` s_i), opposes its spin.
    """
    n = np.asarray(axes, dtype=float)
    radial = np.asarray(positions, dtype=float)
    in_plane = radial - np.sum(radial * n, axis=1, keepdims=True) * n
    e1 = in_plane / np.linalg.norm(in_plane, axis=1, keepdims=True)
    e2 = np.cross(-np.asarray(spin_signs, dtype=float)[:, None] * n, e1)
    return e1, e2


def rotor_vibration(
    phases: np.ndarray, speeds: np.ndarray, *, hover_speed: float, amplitude: float,
    cutoff_hz: float, e1: np.ndarray, e2: np.ndarray,
) -> np.ndarray:
    """The rotors' 1/rev vibration after the low-pass [m/s^2], in B, shape (3,).

    Rotor i (phase theta_i [rad], speed w_i [rad/s]) shakes the sensor with a vector turning in
    its disc plane, a_i = A_i (cos theta_i e1_i + sin theta_i e2_i), A_i = ``amplitude``
    (w_i / ``hover_speed``)^2; at f_i = w_i / (2 pi) the low-pass of cutoff f_c [Hz] scales it
    by g_i and turns it back by phi_i (:func:`lowpass_response`):
    sum_i A_i g_i (cos(theta_i + phi_i) e1_i + sin(theta_i + phi_i) e2_i), phi_i < 0.
    """
    w = np.abs(np.asarray(speeds, dtype=float))
    gain, phase = lowpass_response(w / (2.0 * math.pi), cutoff_hz)
    scale = amplitude * (w / hover_speed) ** 2 * gain
    angle = np.asarray(phases, dtype=float) + phase
    return (scale * np.cos(angle)) @ e1 + (scale * np.sin(angle)) @ e2


def dshot_period_us(speed: float, pole_pairs: int) -> int:
    """The electrical period [us], rounded to whole microseconds, of a motor of ``pole_pairs``
    turning at ``speed`` [rad/s] > 0: T = 60e6 / (pole_pairs rpm) = 2 pi 1e6 / (pole_pairs w)."""
    return math.floor(2.0 * math.pi * 1.0e6 / (pole_pairs * speed) + 0.5)


def dshot_encode(period_us: int) -> tuple[int, int]:
    """(mantissa m, exponent e) of bidirectional DShot's eRPM telemetry frame (``eeem mmmm
    mmmm`` before the checksum) for a period [us] >= 1: period ~ m << e, with the smallest e
    whose rounded shift m = round(period / 2^e) (half up) fits 9 bits, so
    |m 2^e - period| <= 2^(e - 1). A period too long for any e gives (511, 7), the frame the
    flight controller reads as stopped (Betaflight's ``0x0FFF``)."""
    for e in range(DSHOT_EXPONENT_MAX + 1):
        m = (period_us + ((1 << e) >> 1)) >> e
        if m <= DSHOT_MANTISSA_MAX:
            return max(m, 1), e
    return DSHOT_MANTISSA_MAX, DSHOT_EXPONENT_MAX


def dshot_decode(mantissa: int, exponent: int, pole_pairs: int) -> float:
    """The rotor speed [rad/s] a flight controller decodes from a DShot eRPM frame: period
    m << e [us], speed 2 pi 1e6 / (pole_pairs period); 0 for the stopped frame (511, 7)."""
    if (mantissa, exponent) == (DSHOT_MANTISSA_MAX, DSHOT_EXPONENT_MAX):
        return 0.0
    return 2.0 * math.pi * 1.0e6 / (pole_pairs * (mantissa << exponent))


def dshot_speed(speed: float, pole_pairs: int) -> float:
    """``speed`` [rad/s] as bidirectional DShot reports it (:func:`dshot_period_us`,
    :func:`dshot_encode`, :func:`dshot_decode`); ``pole_pairs`` 0: unquantised. The frame has
    no sign: the magnitude is reported, and 0 for a stopped rotor."""
    speed = abs(float(speed))
    if pole_pairs == 0:
        return speed
    if speed == 0.0:
        return 0.0
    return dshot_decode(*dshot_encode(dshot_period_us(speed, pole_pairs)), pole_pairs)


def noisy_pose_sample(
    q_WB: np.ndarray, p_WB: np.ndarray, v_WB_W: np.ndarray, xi: np.ndarray, *,
    position_noise: float, attitude_noise: float, velocity_noise: float,
) -> np.ndarray:
    """(q_WB_est, p_WB_est [m], v_WB_W_est [m/s]), 10, from the truth and 9 standard normals
    ``xi``: p + sigma_p xi[0:3]; q_WB exp(sigma_a xi[3:6]) (a small rotation in B of
    ``attitude_noise`` [rad] std per axis); v + sigma_v xi[6:9].

    The product is renormalised to the norm of ``q_WB`` (a discrete plant's quaternion drifts
    from unit norm by about (|w| h)^2 / 8 a step), so that without noise the sample is the
    truth exactly."""
    xi = np.asarray(xi, dtype=float)
    q_WB = np.asarray(q_WB, dtype=float)
    q = quaternion_product(q_WB, rotation_quaternion(attitude_noise * xi[3:6]))
    return np.concatenate([
        q * (np.linalg.norm(q_WB) / np.linalg.norm(q)),
        np.asarray(p_WB, dtype=float) + position_noise * xi[0:3],
        np.asarray(v_WB_W, dtype=float) + velocity_noise * xi[6:9],
    ])
