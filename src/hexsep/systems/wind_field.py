"""The wind velocity field v_w(t) in W of the airspeed model (SPEC §3.8).

    v_w(t) = V(t) d(psi(t)) + R_z(psi(t)) (u, v, w)_turbulence + sum of gusts(t),

d(psi) = (cos psi, sin psi, 0). The mean speed V and direction psi start at
``wind.speed``, ``wind.angle_deg`` and follow ``wind.schedule`` (steps and linear ramps).
Dryden turbulence (u along the mean wind, v to its left, w up; :mod:`hexsep.dryden`) runs in
Drake C++: a ``RandomSource`` of 5 standard normals every ``sample_period`` drives a discrete
``LinearSystem`` (or ``AffineSystem``), the exact sampling of the MIL-F-8785C forming
filters, started in its stationary distribution. The filters use one airspeed
(``turbulence.airspeed``, or the mean speed at t = 0) for the whole run: a speed schedule
does not retune them.
Gusts: 1-cosine build-up over ``length``, ``hold`` at the peak, mirror-image decay.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    AffineSystem,
    ConstantVectorSource,
    Demultiplexer,
    LinearSystem,
    RandomSource,
)

from hexsep.dryden import discrete_dryden, matrix_square_root, turbulence_parameters

TURBULENCE_SEED_KEY = 0x7D2B_0009
"""Mixed into the scenario seed for the turbulence's generators."""


def mean_wind(t: float, speed: float, angle_deg: float, schedule) -> tuple[float, float]:
    """(V [m/s], psi [deg]) at time t: the initial values changed by each ``WindChange`` in turn
    (linear from the previous values over [time, time + duration], a step when duration is 0)."""
    for change in schedule:
        if t < change.time:
            break
        if change.duration > 0.0 and t < change.time + change.duration:
            s = (t - change.time) / change.duration
            return (speed + s * (change.speed - speed),
                    angle_deg + s * (change.angle_deg - angle_deg))
        speed, angle_deg = change.speed, change.angle_deg
    return speed, angle_deg


def gust_shape(t: float, start: float, length: float, hold: float) -> float:
    """1-cosine gust profile in [0, 1]: (1 - cos(pi (t - start) / length)) / 2 building up,
    1 for ``hold``, then the mirror image down; 0 outside."""
    s = t - start
    if s <= 0.0 or s >= 2.0 * length + hold:
        return 0.0
    if s > length + hold:
        s = 2.0 * length + hold - s
    elif s >= length:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * s / length))


def gust_velocity(t: float, gusts) -> tuple[float, float, float]:
    """Sum of the ``GustParams`` gusts' velocities [m/s] in W at time t."""
    x = y = z = 0.0
    for g in gusts:
        a = gust_shape(t, g.start, g.length, g.hold)
        if a:
            x += a * g.peak[0]
            y += a * g.peak[1]
            z += a * g.peak[2]
    return x, y, z


def wind_velocity(t: float, turbulence_uvw, wind) -> np.ndarray:
    """v_w(t) [m/s] in W of ``WindParams`` ``wind`` with the turbulence (u, v, w) [m/s]."""
    V, psi = mean_wind(t, wind.speed, wind.angle_deg, wind.schedule)
    c, s = math.cos(math.radians(psi)), math.sin(math.radians(psi))
    u, v, w = turbulence_uvw[0], turbulence_uvw[1], turbulence_uvw[2]
    gx, gy, gz = gust_velocity(t, wind.gusts) if wind.gusts else (0.0, 0.0, 0.0)
    return np.array([(V + u) * c - v * s + gx, (V + u) * s + v * c + gy, w + gz])


class WindVelocity(LeafSystem):
    """Mean wind with its schedule, turbulence rotated into W, and gusts.

    .. pydrake_system::
        name: WindVelocity
        input_ports:
        - turbulence_uvw
        output_ports:
        - v_wind_W
    """

    def __init__(self, wind):
        super().__init__()
        self._wind = wind
        self._turbulence = self.DeclareVectorInputPort("turbulence_uvw", 3)
        self.DeclareVectorOutputPort(
            "v_wind_W", 3,
            lambda c, o: o.set_value(wind_velocity(
                c.get_time(), self._turbulence.Eval(c).tolist(), self._wind)),
            prerequisites_of_calc={self.time_ticket(), self._turbulence.ticket()})


def turbulence_initial_state(covariance: np.ndarray, seed: int) -> np.ndarray:
    """A draw from N(0, covariance), a pure function of ``seed`` (stationary start)."""
    key = (int(seed) ^ TURBULENCE_SEED_KEY) & (2**64 - 1)
    e = np.random.Generator(np.random.Philox(key=key)).standard_normal(len(covariance))
    return matrix_square_root(covariance) @ e


def wind_axes_to_world(angle_deg: float) -> np.ndarray:
    """R_z(psi): turbulence (u, v, w) in the wind axes to W, for a mean wind towards psi [deg]."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class WindField(Diagram):
    """v_w(t) in W: ``RandomSource`` -> Dryden filter (C++) -> mean wind, schedule, gusts.

    A steady mean wind without gusts is folded into the filter, all C++: an ``AffineSystem``
    whose outputs are v_w = V d + R_z(psi) C x and (u, v, w) = C x. With a schedule or gusts
    the filter is a ``LinearSystem`` feeding the Python ``WindVelocity``. Without turbulence
    the filter is a zero source (a steady wind is then a ``ConstantVectorSource``). Call
    :meth:`SeedContext` on a new context: Drake's ``RandomSource`` otherwise takes its seed
    from a process-global counter.

    .. pydrake_system::
        name: WindField
        output_ports:
        - v_wind_W
        - turbulence_uvw
    """

    def __init__(self, wind, *, seed: int):
        super().__init__()
        self._seed = int(seed)
        builder = DiagramBuilder()
        sigmas, lengths, airspeed = turbulence_parameters(wind.turbulence, wind.speed)
        steady = not wind.schedule and not wind.gusts
        mean_W = wind.speed * wind_axes_to_world(wind.angle_deg)[:, 0]
        self._noise = None
        if wind.turbulence.level != "none" and max(sigmas) > 0:
            period = wind.turbulence.sample_period
            A_d, B_d, C, D, P = discrete_dryden(sigmas, lengths, airspeed, period)
            self._noise = builder.AddNamedSystem(
                "turbulence_noise", RandomSource(RandomDistribution.kGaussian, 5, period))
            x0 = turbulence_initial_state(P, seed)
            if steady:
                R = wind_axes_to_world(wind.angle_deg)
                dryden = builder.AddNamedSystem("dryden", AffineSystem(
                    A=A_d, B=B_d, f0=np.zeros(5), C=np.vstack([R @ C, C]),
                    D=np.zeros((6, 5)), y0=np.concatenate([mean_W, np.zeros(3)]),
                    time_period=period))
            else:
                dryden = builder.AddNamedSystem("dryden", LinearSystem(A_d, B_d, C, D, period))
            dryden.configure_default_state(x0)
            builder.Connect(self._noise.get_output_port(), dryden.get_input_port())
            turbulence = dryden.get_output_port()
        else:
            turbulence = builder.AddNamedSystem(
                "no_turbulence", ConstantVectorSource(np.zeros(3))).get_output_port()
        if steady and self._noise is not None:
            split = builder.AddNamedSystem("split", Demultiplexer([3, 3]))
            builder.Connect(turbulence, split.get_input_port())
            velocity, turbulence = split.get_output_port(0), split.get_output_port(1)
        elif steady:
            velocity = builder.AddNamedSystem(
                "mean_wind", ConstantVectorSource(mean_W)).get_output_port()
        else:
            python = builder.AddNamedSystem("wind_velocity", WindVelocity(wind))
            builder.Connect(turbulence, python.GetInputPort("turbulence_uvw"))
            velocity = python.GetOutputPort("v_wind_W")
        builder.ExportOutput(velocity, "v_wind_W")
        builder.ExportOutput(turbulence, "turbulence_uvw")
        builder.BuildInto(self)
        self.sigmas, self.lengths, self.airspeed = sigmas, lengths, airspeed

    def SeedContext(self, root_context) -> None:
        """Seeds the RandomSource in ``root_context`` (of this system or a diagram holding it)
        from the scenario seed, so the same seed gives the same turbulence in any process."""
        if self._noise is None:
            return
        generator = RandomGenerator((self._seed ^ TURBULENCE_SEED_KEY) & 0xFFFFFFFF)
        self._noise.SetRandomContext(self._noise.GetMyMutableContextFromRoot(root_context),
                                     generator)
