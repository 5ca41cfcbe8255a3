"""The pose and twist the vehicle's software reads: motion capture, estimator and gyroscope.

Every ``sample_period`` T the estimate takes the plant's state of ``latency`` earlier and
adds Gaussian noise (:func:`hexsep.physics.sensing.noisy_pose_sample`): position
+ N(0, ``position_noise``) per axis; attitude times a small rotation in B of
N(0, ``attitude_noise_deg``) per axis; velocity + a first-order Gauss-Markov error of
stationary std ``velocity_noise`` and correlation time ``velocity_noise_time`` tau, advanced
every plant step h as e_n = a e_n-1 + sqrt(1 - a^2) sigma xi_n, a = exp(-h / tau) (tau = 0:
white, a new draw each step), starting from its stationary law. The
angular velocity is the IMU's current gyroscope reading rotated into W with the estimated
attitude, w_WB_W = R_WB_est R_BS gyro_S: the gyroscope is on the vehicle, without the
motion-capture latency.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from hexsep.params import StateEstimateParams
from hexsep.physics.kinematics import rotation_from_quaternion
from hexsep.physics.noise import telemetry_noise
from hexsep.physics.sensing import noisy_pose_sample, whole_steps
from hexsep.systems.caching import DeclareArrayCache

STATE_ESTIMATE_NOISE_KEY = 0x5EED_0012
"""Mixed into the scenario seed for the state estimate's noise."""

_POSE_SIZE = 13  # the noisy q_WB (w, x, y, z), p_WB, v_WB_W and the velocity error of a step


class StateEstimate(LeafSystem):
    """The plant state as the controller and the observer read it: sampled, late and noisy.

    ``state`` has the plant state's layout, 13: [q_WB (w, x, y, z); p_WB [m]; w_WB_W [rad/s];
    v_WB_W [m/s]]. Every plant step h (``time_step``) an unrestricted update, in the phase of
    the discrete plant's own step, stores the noisy q, p, v of that step n in a ring buffer
    of L + T / h - 1 steps (L = latency / h, at least one). An output shows, for the plant step
    P its context shows, the step j = s - L, s the latest multiple of T / h up to P (j >= 0:
    before the first sample has aged L steps, the first): held for T, L steps late. With
    L = 0 at a sample step the plant has stepped and this block not yet (a controller's update
    at the same instant), so that step comes from the input: the estimate adds no delay of
    Drake's event order, and with no noise and no latency it equals the plant's state in every
    context. The noise of step j is a pure function of (seed, j).

    .. pydrake_system::
        name: StateEstimate
        input_ports:
        - plant_state
        - gyro
        output_ports:
        - state
    """

    def __init__(self, params: StateEstimateParams, *, R_BS: np.ndarray, time_step: float,
                 seed: int):
        super().__init__()
        if not time_step > 0.0:
            raise ValueError(f"the state estimate samples a discrete plant: time_step must be "
                             f"> 0 [s], got {time_step}")
        self._steps_per_sample = _whole_steps(
            params.sample_period, time_step, "state_estimate.sample_period", minimum=1)
        self._latency_steps = _whole_steps(
            params.latency, time_step, "state_estimate.latency", minimum=0)
        self._slots = max(self._latency_steps + self._steps_per_sample - 1, 1)
        self._R_BS = np.asarray(R_BS, dtype=float)
        self._noise = dict(position_noise=params.position_noise,
                           attitude_noise=math.radians(params.attitude_noise_deg),
                           velocity_noise=0.0)  # the velocity's error is the process below
        self._velocity_noise = float(params.velocity_noise)
        tau = params.velocity_noise_time
        self._a = math.exp(-time_step / tau) if tau > 0.0 else 0.0
        self._noisy = self._velocity_noise > 0.0 or any(v > 0.0 for v in self._noise.values())
        self._key = (int(seed) ^ STATE_ESTIMATE_NOISE_KEY) & (2**64 - 1)
        self._plant_state = self.DeclareVectorInputPort("plant_state", 13)
        self._gyro = self.DeclareVectorInputPort("gyro", 3)
        initial = np.zeros(1 + self._slots * _POSE_SIZE)
        initial[0] = -1.0  # the last step stored: none
        self.DeclareDiscreteState(initial)
        self.DeclarePeriodicUnrestrictedUpdateEvent(time_step, 0.0, self._update)
        self._pose = DeclareArrayCache(
            self, "pose", 10, self._calc_pose,  # q, p, v: noisy_pose_sample's
            {self.xd_ticket(), self._plant_state.ticket()})
        self.DeclareVectorOutputPort(
            "state", 13, self._calc_state,
            prerequisites_of_calc={self._pose.ticket(), self._gyro.ticket()})

    def sample_step(self, context) -> int:
        """The plant step j whose state (with its noise) this context's output shows."""
        P = round(context.get_discrete_state(0).value()[0]) + 1
        s = P - P % self._steps_per_sample
        return max(s - self._latency_steps, 0)

    def _velocity_error(self, buffer: np.ndarray, n: int, xi: np.ndarray) -> np.ndarray:
        """e_n [m/s] from the stored e_n-1 (of step n - 1, the latest stored) and the draws
        ``xi`` of step n; at n = 0 the stationary draw sigma xi_0."""
        sigma = self._velocity_noise
        if n == 0 or self._a == 0.0:
            return sigma * xi[6:9]
        start = 1 + ((n - 1) % self._slots) * _POSE_SIZE
        previous = buffer[start + 10:start + 13]
        return self._a * previous + math.sqrt(1.0 - self._a**2) * sigma * xi[6:9]

    def _stored(self, x: np.ndarray, buffer: np.ndarray, n: int) -> np.ndarray:
        """The slot of plant step n: its noisy pose and velocity (q, p, v; the noise a pure
        function of (seed, n), the velocity's error the Gauss-Markov process) and that error,
        which the next step's continues."""
        xi = telemetry_noise(self._key, n, 9) if self._noisy else np.zeros(9)
        e = self._velocity_error(buffer, n, xi)
        return np.concatenate([
            noisy_pose_sample(x[0:4], x[4:7], x[10:13] + e, xi, **self._noise), e])

    def _calc_pose(self, context) -> np.ndarray:
        buffer = context.get_discrete_state(0).value()
        j = self.sample_step(context)
        if j > round(buffer[0]):  # the plant has stepped, this block not yet: from the input
            return self._stored(self._plant_state.Eval(context), buffer, j)[:10]
        start = 1 + (j % self._slots) * _POSE_SIZE
        return buffer[start:start + 10].copy()

    def _calc_state(self, context, output):
        pose = self._pose.Eval(context)
        R_WB = rotation_from_quaternion(pose[0:4])
        w_WB_W = R_WB @ (self._R_BS @ self._gyro.Eval(context))
        output.set_value(np.concatenate([pose[0:7], w_WB_W, pose[7:10]]))

    def _update(self, context, state):
        buffer = context.get_discrete_state(0).value().copy()
        n = round(buffer[0]) + 1
        start = 1 + (n % self._slots) * _POSE_SIZE
        buffer[start:start + _POSE_SIZE] = self._stored(
            self._plant_state.Eval(context), buffer, n)
        buffer[0] = n
        state.get_mutable_discrete_state(0).set_value(buffer)


def _whole_steps(value: float, time_step: float, name: str, *, minimum: int) -> int:
    """``value`` [s] as a whole number of plant steps (:func:`whole_steps`); ValueError
    otherwise."""
    steps = whole_steps(value, time_step)
    if steps is None or steps < minimum:
        raise ValueError(f"{name} {value:g} s must be a whole number (>= {minimum}) of plant "
                         f"steps {time_step:g} s")
    return steps
