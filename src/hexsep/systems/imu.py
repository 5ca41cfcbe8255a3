"""The vehicle's IMU: Drake's ``Accelerometer`` and ``Gyroscope`` read through a MEMS model.

Drake's sensors give the exact specific force a_WS - g (at rest: +9.81 m/s^2 along W's z)
and angular velocity, both in the sensor frame S (pose X_BS on the body B). The readout
adds, per axis, what a MEMS IMU behind an autopilot's filters adds (:mod:`hexsep.physics.sensing`
has the maths):

- the first-order low-pass of ``accel_cutoff_hz`` / ``gyro_cutoff_hz``, run at the plant
  step h (y_n = y_n-1 + (1 - exp(-2 pi f_c h)) (u_n - y_n-1)): exact for the plant's
  acceleration, constant over each step, and so for any T a whole number of steps; the
  angular velocity, the step's end value, is held over the step the same way;
- white noise of ``accel_noise_density`` / ``gyro_noise_density`` through the same low-pass,
  sampled exactly every T = ``sample_period``: an AR(1) process of stationary std
  N sqrt(pi f_c / 2), its first sample drawn from that stationary law;
- a bias: an offset of std ``accel_bias`` / ``gyro_bias`` drawn once, plus a random walk
  b_k+1 = b_k + sigma_w sqrt(T) xi (added after the filter: it varies far below the cutoff);
- on the accelerometer, each rotor's 1/rev vibration: a vector turning in the rotor's disc
  plane at its rotation frequency, ``vibration`` (w_i / w_hover)^2 at the sensor, through the
  low-pass analytically (gain and phase at that frequency); phases integrated from the speeds,
  starting at angles drawn once.

Noise is a pure function of (seed, sample), so a run is bit-reproducible at any restart.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.sensors import Accelerometer, Gyroscope

from hexsep.params import ImuParams
from hexsep.physics.allocation import rotor_axes, rotor_positions, rotor_spin_signs
from hexsep.physics.noise import philox_at, telemetry_noise
from hexsep.physics.sensing import (
    bias_walk_step,
    filtered_noise_std,
    filtered_noise_step,
    lowpass_decay,
    lowpass_step,
    rotor_disc_bases,
    rotor_vibration,
    whole_steps,
)
from hexsep.systems.caching import DeclareArrayCache

IMU_NOISE_KEY = 0x5EED_0010
"""Mixed into the scenario seed for the IMU's per-sample draws (white noise, bias walks)."""

IMU_INITIAL_KEY = 0x5EED_0011
"""Mixed into the scenario seed for the IMU's draws made once (noise state, bias offsets,
rotor phases)."""

# The readout's state vector: the step label n it holds, the filters, last speeds and phases at
# that step, then the noise, bias, reading and phases of the latest sample (n or before).
_STEP, _Y, _W_PREV, _PHASE, _NOISE, _BIAS, _ACCEL, _GYRO, _SAMPLE_PHASE = (
    slice(0, 1), slice(1, 7), slice(7, 13), slice(13, 19), slice(19, 25), slice(25, 31),
    slice(31, 34), slice(34, 37), slice(37, 43))
_STATE_SIZE = 43


def MakeX_BS(params: ImuParams) -> RigidTransform:
    """X_BS: the sensor frame S in B, from ``p_BS`` [m] and ``rpy_BS_deg`` [deg]."""
    return RigidTransform(RollPitchYaw(np.deg2rad(params.rpy_BS_deg)), np.asarray(params.p_BS))


class ImuReadout(LeafSystem):
    """Samples the exact accelerometer and gyroscope readings as a MEMS IMU reports them.

    Inputs are in S: ``accel_S`` [m/s^2] (specific force), ``gyro_S`` [rad/s], and the rotor
    speeds [rad/s] (for the vibration). Outputs, in S: ``accel`` [m/s^2], ``gyro`` [rad/s],
    refreshed every ``sample_period`` T and held in between. With ``ideal`` the outputs are
    the inputs, unsampled (the exact Drake readings at every plant step).

    Timing: the state advances at every plant step h (``time_step``) in an unrestricted
    update, the phase of the discrete plant's own step, so the update of step n reads the
    plant's step-n data as the plant's step does; a sample is taken when n is a multiple of
    T / h. An output shows the sample of the plant data its context shows: stored, or
    computed from the inputs when the plant has stepped and this block not yet (a controller's
    update at the same instant), so the readout adds no delay of Drake's event order (other
    than the filter's) and every reader of one plant step sees the same sample. The rotor
    speeds, not in the plant's phase, enter through the state: the vibration of step n uses
    the speeds read at step n - 1 (phase theta_n = theta_n-1 + w_n-1 h).

    .. pydrake_system::
        name: ImuReadout
        input_ports:
        - accel_S
        - gyro_S
        - rotor_speeds
        output_ports:
        - accel
        - gyro
    """

    def __init__(
        self, params: ImuParams, *, R_SB: np.ndarray, hover_speed: float, tilt_deg: float,
        seed: int, time_step: float, ideal: bool = False,
    ):
        super().__init__()
        self._accel = self.DeclareVectorInputPort("accel_S", 3)
        self._gyro = self.DeclareVectorInputPort("gyro_S", 3)
        self._speeds = self.DeclareVectorInputPort("rotor_speeds", 6)
        if ideal:
            self.DeclareVectorOutputPort(
                "accel", 3, lambda c, o: o.set_value(self._accel.Eval(c)))
            self.DeclareVectorOutputPort(
                "gyro", 3, lambda c, o: o.set_value(self._gyro.Eval(c)))
            return
        if not time_step > 0.0:
            raise ValueError(f"the IMU readout samples a discrete plant: time_step must be > 0 "
                             f"[s], got {time_step}")
        steps = whole_steps(params.sample_period, time_step)
        if steps is None or steps < 1:
            raise ValueError(f"imu.sample_period {params.sample_period:g} s must be a whole "
                             f"number of plant steps {time_step:g} s")
        self._steps_per_sample = steps
        self._h = float(time_step)
        self._R_SB = np.asarray(R_SB, dtype=float)
        period = params.sample_period
        self._decay_h = np.repeat([lowpass_decay(params.accel_cutoff_hz, time_step),
                                   lowpass_decay(params.gyro_cutoff_hz, time_step)], 3)
        self._decay_T = np.repeat([lowpass_decay(params.accel_cutoff_hz, period),
                                   lowpass_decay(params.gyro_cutoff_hz, period)], 3)
        self._noise_std = np.repeat(
            [filtered_noise_std(params.accel_noise_density, params.accel_cutoff_hz),
             filtered_noise_std(params.gyro_noise_density, params.gyro_cutoff_hz)], 3)
        self._walk = np.repeat([params.accel_bias_walk, params.gyro_bias_walk], 3)
        self._period = period
        self._draws = bool(np.any(self._noise_std > 0.0) or np.any(self._walk > 0.0))
        self._vibration = dict(
            hover_speed=float(hover_speed), amplitude=float(params.vibration),
            cutoff_hz=float(params.accel_cutoff_hz))
        tilt = math.radians(tilt_deg)
        e1, e2 = rotor_disc_bases(rotor_axes(tilt), rotor_positions(1.0), rotor_spin_signs())
        self._vibration.update(e1=e1, e2=e2)
        self._key = (int(seed) ^ IMU_NOISE_KEY) & (2**64 - 1)
        initial_key = (int(seed) ^ IMU_INITIAL_KEY) & (2**64 - 1)
        once = telemetry_noise(initial_key, 0, 12)
        initial = np.zeros(_STATE_SIZE)
        initial[_STEP] = -1.0
        initial[_PHASE] = philox_at(initial_key, 1, word=1).uniform(0.0, 2.0 * math.pi, 6)
        initial[_NOISE] = self._noise_std * once[0:6]
        initial[_BIAS] = np.repeat([params.accel_bias, params.gyro_bias], 3) * once[6:12]
        self.DeclareDiscreteState(initial)
        self.DeclarePeriodicUnrestrictedUpdateEvent(time_step, 0.0, self._update)
        # The sample does not read the rotor speeds of its own step (the vibration uses the
        # ones stored at the step before): it changes with the state and the readings only.
        self._sample = DeclareArrayCache(
            self, "sample", _STATE_SIZE, self._calc_sample,
            {self.xd_ticket(), self._accel.ticket(), self._gyro.ticket()})
        self.DeclareVectorOutputPort(
            "accel", 3, lambda c, o: o.set_value(self._sample.Eval(c)[_ACCEL]),
            prerequisites_of_calc={self._sample.ticket()})
        self.DeclareVectorOutputPort(
            "gyro", 3, lambda c, o: o.set_value(self._sample.Eval(c)[_GYRO]),
            prerequisites_of_calc={self._sample.ticket()})

    def rotor_phases(self, context) -> np.ndarray:
        """theta_i [rad] in [0, 2 pi) of the rotors' imbalance (the angle of
        cos theta e1_i + sin theta e2_i, :func:`hexsep.physics.sensing.rotor_disc_bases`) at
        the sample the outputs show, before the low-pass's phase lag."""
        return self._sample.Eval(context)[_SAMPLE_PHASE].copy()

    def _step(self, state: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The state at step n + 1 from the state at step n and the readings ``u`` (accel_S,
        gyro_S) and rotor speeds ``w`` of step n + 1."""
        new = state.copy()
        n = round(state[0]) + 1
        new[_STEP] = n
        if n == 0:
            new[_Y] = u
            vibrating = w
        else:
            new[_Y] = lowpass_step(state[_Y], u, self._decay_h)
            new[_PHASE] = np.mod(state[_PHASE] + state[_W_PREV] * self._h, 2.0 * math.pi)
            vibrating = state[_W_PREV]
        new[_W_PREV] = w
        k, remainder = divmod(n, self._steps_per_sample)
        if remainder == 0:
            if k > 0 and self._draws:
                xi = telemetry_noise(self._key, k, 12)
                new[_NOISE] = filtered_noise_step(
                    state[_NOISE], xi[0:6], self._decay_T, self._noise_std)
                new[_BIAS] = bias_walk_step(state[_BIAS], xi[6:12], self._walk, self._period)
            reading = new[_Y] + new[_NOISE] + new[_BIAS]
            new[_ACCEL] = reading[0:3] + self._R_SB @ rotor_vibration(
                new[_PHASE], vibrating, **self._vibration)
            new[_GYRO] = reading[3:6]
            new[_SAMPLE_PHASE] = new[_PHASE]
        return new

    def _inputs(self, context) -> tuple[np.ndarray, np.ndarray]:
        u = np.concatenate([self._accel.Eval(context), self._gyro.Eval(context)])
        return u, self._speeds.Eval(context)

    def _calc_sample(self, context) -> np.ndarray:
        state = context.get_discrete_state(0).value()
        if (round(state[0]) + 1) % self._steps_per_sample == 0:
            u = np.concatenate([self._accel.Eval(context), self._gyro.Eval(context)])
            # After the first step w only sets the next step's stored speeds, which no output
            # reads; the first step's vibration uses its own.
            first = round(state[0]) < 0
            return self._step(state, u, self._speeds.Eval(context) if first else
                              state[_W_PREV])
        return state.copy()

    def _update(self, context, state):
        current = context.get_discrete_state(0).value()
        if (round(current[0]) + 1) % self._steps_per_sample == 0:
            # A sample step: the readers' cache has already made this step; only the speeds
            # it stores for the next step's phase are the input's.
            new = self._sample.Eval(context).copy()
            new[_W_PREV] = self._speeds.Eval(context)
        else:
            new = self._step(current, *self._inputs(context))
        state.get_mutable_discrete_state(0).set_value(new)


class Imu(Diagram):
    """An IMU on ``body``: Drake's ``Accelerometer`` and ``Gyroscope`` at X_BS (from ``params``)
    feeding an :class:`ImuReadout`.

    ``accel`` is the specific force at S [m/s^2] in S (at rest, level: +9.81 along z, with the
    plant's gravity), ``gyro`` the angular velocity of B [rad/s] in S. With ``ideal`` they are
    Drake's exact readings, passed straight through (not sampled); otherwise sampled every
    ``params.sample_period`` with filter, noise, bias and vibration (see :class:`ImuReadout`;
    the plant must then be discrete, its step the readout's h). ``tilt_deg`` is the plant's
    rotor tilt [deg] (the vibration's disc planes), ``hover_speed`` [rad/s] the speed at which
    each rotor shakes the sensor by ``params.vibration``.

    .. pydrake_system::
        name: Imu
        input_ports:
        - body_poses
        - body_spatial_velocities
        - body_spatial_accelerations
        - rotor_speeds
        output_ports:
        - accel
        - gyro
    """

    def __init__(self, params: ImuParams, *, body, hover_speed: float, tilt_deg: float,
                 seed: int, ideal: bool):
        super().__init__()
        plant = body.GetParentPlant()
        X_BS = MakeX_BS(params)
        builder = DiagramBuilder()
        accelerometer = builder.AddNamedSystem(
            "accelerometer", Accelerometer(body, X_BS, plant.gravity_field().gravity_vector()))
        gyroscope = builder.AddNamedSystem("gyroscope", Gyroscope(body, X_BS))
        readout = builder.AddNamedSystem("readout", ImuReadout(
            params, R_SB=X_BS.rotation().inverse().matrix(), hover_speed=hover_speed,
            tilt_deg=tilt_deg, seed=seed, time_step=plant.time_step(), ideal=ideal))
        builder.Connect(accelerometer.get_measurement_output_port(),
                        readout.GetInputPort("accel_S"))
        builder.Connect(gyroscope.get_measurement_output_port(), readout.GetInputPort("gyro_S"))
        builder.ExportInput(accelerometer.get_body_poses_input_port(), "body_poses")
        builder.ConnectInput("body_poses", gyroscope.get_body_poses_input_port())
        builder.ExportInput(accelerometer.get_body_velocities_input_port(),
                            "body_spatial_velocities")
        builder.ConnectInput("body_spatial_velocities", gyroscope.get_body_velocities_input_port())
        builder.ExportInput(accelerometer.get_body_accelerations_input_port(),
                            "body_spatial_accelerations")
        builder.ExportInput(readout.GetInputPort("rotor_speeds"), "rotor_speeds")
        builder.ExportOutput(readout.GetOutputPort("accel"), "accel")
        builder.ExportOutput(readout.GetOutputPort("gyro"), "gyro")
        builder.BuildInto(self)
        self._X_BS = X_BS
        self._readout = readout

    def X_BS(self) -> RigidTransform:
        """The sensor frame S in B."""
        return self._X_BS

    def readout(self) -> ImuReadout:
        return self._readout
