"""Physical parameters of the hexarotor and the wall, one unit on every field.

BetaX (the University of Twente's tilted hexarotor the thesis flies) is not
published in enough detail to copy, so the numbers below are stated
assumptions (``SPEC.md`` §3.1, §3.2) of the right size for a 2.5 kg
fully-actuated hexarotor with 45 deg tilted rotors.

All dataclasses are loadable with Drake's ``yaml_load_typed`` as part of a
:class:`hexsep.scenario.Scenario`; :func:`validate` refuses values that would
make the model meaningless, naming the field.
"""


import math
from dataclasses import dataclass, field

import numpy as np

from hexsep.errors import ConfigError


@dataclass
class HexarotorParams:
    """Rigid body, rotors and end-effector of the hexarotor (frames: B at the CoM)."""

    mass: float = 2.5  # [kg]
    inertia: list[float] = field(default_factory=lambda: [0.05, 0.05, 0.09])  # diag [kg m^2]
    arm_length: float = 0.30  # [m] CoM to each rotor centre
    tilt_deg: float = 45.0  # [deg] rotor tilt about its arm, alternating +/- (thesis "actual tilt")
    thrust_ratio: float = 1.0e-5  # k_f [N/(rad/s)^2]: thrust per unit command |w| w
    moment_ratio: float = 1.6e-7  # k_m [N m/(rad/s)^2]: drag moment per unit command
    rotor_speed_min: float = 100.0  # [rad/s]
    rotor_speed_max: float = 1200.0  # [rad/s]
    motor_time_constant: float = 0.02  # [s] first-order motor lag
    rod_length: float = 0.5  # [m] B origin to end-effector tip E, along body +y
    tip_pad_width: float = 0.04  # [m] edge of the square compliant contact pad; its face is at E
    tip_pad_thickness: float = 0.02  # [m] of the pad along the rod

    @property
    def inertia_matrix(self) -> np.ndarray:
        """Rotational inertia about the CoM in B [kg m^2], 3x3."""
        return np.diag(self.inertia)

    @property
    def p_BE(self) -> np.ndarray:
        """Position of the end-effector tip E in B [m]."""
        return np.array([0.0, self.rod_length, 0.0])


@dataclass
class WallParams:
    """The wall at y = ``position_y``, and the thesis's Kelvin-Voigt contact it stands for.

    The wall is a rigid hydroelastic half-space; the tip is a compliant
    square pad. ``stiffness`` and ``damping`` are the thesis's Kelvin-Voigt
    K and B (eq. 4.2); :func:`hexsep.systems.wall.HydroelasticFromKelvinVoigt`
    maps them to Drake's hydroelastic modulus and Hunt-Crossley dissipation.
    """

    position_y: float = 5.0  # [m] wall plane y = position_y, face normal -y
    stiffness: float = 2260.0  # K [N/m] (eq. 4.2)
    damping: float = 123.0  # B [N s/m] (eq. 4.2), matched at nominal_force
    nominal_force: float = 5.0  # [N] push force at which B is matched
    friction: float = 0.3  # Coulomb mu, static = dynamic [-] (thesis: viscous 0.1 N s/m)


WIND_MODELS = ("thesis", "airspeed")
TURBULENCE_LEVELS = ("none", "light", "moderate", "severe", "custom")


@dataclass
class WindChange:
    """One change of the mean wind (airspeed model): a linear ramp from the values before it
    to ``speed`` and ``angle_deg``, over [time, time + duration]; duration 0 is a step."""

    time: float = 0.0  # [s] when the change starts
    duration: float = 0.0  # [s] ramp length; 0 = step
    speed: float = 0.0  # [m/s] mean wind speed after the change
    angle_deg: float = 0.0  # [deg] direction after the change (about world z, 0 blows +x)


@dataclass
class TurbulenceParams:
    """Dryden turbulence, MIL-F-8785C low-altitude form (``hexsep.physics.dryden``, docs/aerodynamics.md).

    ``level`` light / moderate / severe sets the wind at 6 m (20 ft) W20 = 15 / 30 / 45 kt as
    the standard does, times ``w20_scale``; ``custom`` takes ``w20``. ``sigma`` and
    ``length_scale`` (3 each, for u along the mean wind, v across it, w up) override the
    standard's values when given.
    """

    level: str = "none"  # none | light | moderate | severe | custom
    w20: float = 0.0  # [m/s] W20 for level custom
    w20_scale: float = 1.0  # [-] multiplies the level's W20 (light/moderate/severe only)
    altitude: float = 1.0  # [m] height above ground for the formulas (clipped to 10 ft = 3.048 m)
    airspeed: float = 0.0  # [m/s] V of the forming filters; 0 = the mean wind speed at t = 0
    sample_period: float = 0.01  # [s] of the RandomSource and the discrete filters
    sigma: list[float] = field(default_factory=list)  # [m/s] (u, v, w) override, or empty
    length_scale: list[float] = field(default_factory=list)  # [m] (L_u, L_v, L_w), or empty


@dataclass
class GustParams:
    """A discrete gust of the standard 1-cosine shape, added to the wind velocity in W.

    v = peak (1 - cos(pi (t - start) / length)) / 2 while it builds up over ``length``, then
    ``peak`` for ``hold``, then the mirror image back to zero (hold 0: a full 1-cosine).
    """

    start: float = 0.0  # [s]
    length: float = 1.0  # [s] build-up time d_m / V of the standard
    hold: float = 0.0  # [s] at the peak before the mirror-image decay
    peak: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # [m/s] in W


@dataclass
class WindParams:
    """Wind: eq. 4.4's force at the body origin (``model: thesis``, SPEC §3.3), or a wind
    velocity field pushing through the airspeed (``model: airspeed``, SPEC §3.8).

    The airspeed model's mean wind starts at ``speed`` towards ``angle_deg`` and follows
    ``schedule``; ``turbulence`` and ``gusts`` add to it. The thesis's fields below
    ``angle_deg`` act only in the thesis model.
    """

    enabled: bool = False
    model: str = "thesis"  # thesis (eq. 4.4 force) | airspeed (velocity field + drag)
    angle_deg: float = 0.0  # [deg] theta about world z; 0 blows +x, 90 blows +y (into the wall)
    speed: float = 0.0  # [m/s] mean wind speed at t = 0 (airspeed model)
    schedule: list[WindChange] = field(default_factory=list)  # mean-wind changes, in time order
    turbulence: TurbulenceParams = field(default_factory=TurbulenceParams)
    gusts: list[GustParams] = field(default_factory=list)
    constant: float = 2.0  # A [N]
    sine_amplitude: float = 0.1  # B [N]
    sine_frequency: float = 3.0  # f [Hz]
    noise_amplitude: float = 0.1  # C [N]
    noise_period: float = 0.01  # [s] sample-and-hold period of the Gaussian noise


@dataclass
class AeroParams:
    """Airspeed aerodynamics of the 2.5 kg hexarotor (SPEC §3.8; sources in docs/aerodynamics.md).

    Body drag F = rho/2 |v| diag(drag_area) v at the centre of pressure p_BCp; rotor drag
    (H-force) F_i = |w_i| R_i diag(k_d, k_d, k_z) R_i^T v_i at each hub (k_z: thrust change
    with axial inflow); power telemetry from momentum theory plus profile power.
    """

    air_density: float = 1.225  # rho [kg/m^3], ISA sea level
    drag_area: list[float] = field(default_factory=lambda: [0.025, 0.025, 0.05])  # CdA [m^2]
    p_BCp: list[float] = field(default_factory=lambda: [0.0, 0.1, 0.0])  # [m] centre of pressure
    rotor_drag: float = 1.85e-4  # k_d [N/((rad/s)(m/s))] in-plane H-force per rotor speed
    rotor_inflow_drag: float = 3.6e-4  # k_z [N/((rad/s)(m/s))] along the thrust axis
    rotor_radius: float = 0.116  # [m] disc radius for momentum theory
    power_noise: float = 0.5  # [W] standard deviation of each rotor's power telemetry
    # The real rotor's induced power is kappa times momentum theory's ideal (Leishman,
    # Principles of Helicopter Aerodynamics, §2.7: kappa = 1.1-1.2 for a hovering rotor).
    induced_power_factor: float = 1.15  # kappa [-]
    # Motor and ESC losses the telemetry reads as power, per rotor (a few W on ~70 W).
    power_offset: list[float] = field(
        default_factory=lambda: [1.5, -1.0, 2.5, 0.5, -2.0, 1.0])  # [W]
    power_sample_period: float = 0.05  # [s] telemetry noise sample-and-hold period
    local_sample_period: float = 0.02  # [s] hold of the wrench of position-dependent air


@dataclass
class TetherParams:
    """An elastic tether from a ground anchor to the body origin (a fourth disturbance).

    Tension T = max(0, tension + stiffness (d - reference_length) + sway_amplitude
    sin(2 pi sway_frequency t)), d = |p_WB - anchor|, pulling the body towards the anchor. It
    stands for the cable of the thesis's experiments (§5.2, §6.2): a force that changes with
    the UAV's position and has a spectrum of its own.
    """

    enabled: bool = False
    anchor: list[float] = field(default_factory=lambda: [-3.0, 2.0, 0.0])  # [m] in W
    tension: float = 1.0  # [N] at the reference length
    stiffness: float = 2.0  # [N/m] change of tension with length
    reference_length: float = 3.9  # [m] about the anchor's distance to the hover point
    sway_amplitude: float = 0.3  # [N] tension oscillation of the swaying cable
    sway_frequency: float = 0.7  # [Hz]


@dataclass
class FanParams:
    """A standing fan as a turbulent round jet (``hexsep.physics.jet``, docs/experiments.md).

    Defaults: a 16-inch (0.40 m) pedestal fan on its top setting, 4.5 m/s mean outlet speed
    (docs/experiments.md: sources and range), 2.5 m from the hover point, blowing along the
    wall (+x) at the hover height; B, S, I of the round jet (Pope 2000, ch. 5).
    """

    enabled: bool = False
    position: list[float] = field(default_factory=lambda: [-2.5, 4.4, 1.0])  # [m] outlet centre, W
    direction: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])  # blowing direction, W
    diameter: float = 0.40  # [m] outlet diameter D
    outlet_speed: float = 4.5  # [m/s] u_0, mean over the outlet
    decay_constant: float = 5.8  # B [-], u_c = B u_0 D / (x - x_0)
    spread_rate: float = 0.094  # S [-], r_1/2 = S (x - x_0)
    virtual_origin: float = 0.0  # x_0 [m] along the axis from the outlet
    turbulence_intensity: float = 0.25  # I [-], axial rms / u_c on the axis
    lateral_ratio: float = 0.8  # [-] lateral rms / axial rms
    turbulence_time: float = 0.05  # [s] correlation time of the fluctuation
    sample_period: float = 0.01  # [s] of its random source


@dataclass
class WallAirParams:
    """Air near the wall (``hexsep.physics.wall_air``): rotor suction, thrust change, and the
    rotors' wash reflected by a screen behind the plate. Off by default."""

    enabled: bool = False
    suction_gain: float = 1.0  # [-] times the point-sink law T R^2 / (32 d^2)
    thrust_change: bool = True  # Cheeseman-Bennett change for wakes blowing at the wall
    min_distance: float = 0.116  # [m] laws held below this hub-wall distance (>= rotor radius)
    cutoff: float = 1.5  # [m] suction zero beyond this distance (cos^2 taper from 0.75 of it)
    reflection: float = 0.0  # [-] screen: fraction of an impinging wake that runs along it


INNER_LOOP_CHANNELS = ("torque", "wrench")


@dataclass
class InnerLoopParams:
    """The autopilot's inner loop (``hexsep.physics.inner_loop``): a first-order lag of
    ``bandwidth`` on the commanded torque (or whole wrench) that the observer's model omits;
    the observer then sees the commanded rotor speeds, as BetaX's does (thesis §5.1.5)."""

    enabled: bool = False
    bandwidth: float = 200.0  # [rad/s] omega_c of the lag (80 rad/s limit-cycles in hover)
    channels: str = "torque"  # torque | wrench


G0 = 9.80665
"""[m/s^2] standard gravity: datasheets give accelerometer figures in g."""


@dataclass
class ImuParams:
    """A MEMS IMU of the TDK ICM-42688-P class on the body, read through the autopilot's
    low-pass filters (docs/model.md, "Sensors": every figure's source).

    The accelerometer reads the specific force at S, the gyroscope the angular velocity, both
    in S (Drake's ``Accelerometer`` and ``Gyroscope``); each then gets the first-order low-pass
    of its cutoff, white noise of its density, a bias (an initial offset and a random walk),
    and the accelerometer the vibration of each rotor at its rotation frequency.
    """

    sample_period: float = 0.005  # [s] output period, a whole number of plant steps
    p_BS: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # [m] S in B
    rpy_BS_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # [deg] R_BS
    accel_noise_density: float = 70e-6 * G0  # [m/s^2/sqrt(Hz)] 70 ug/sqrt(Hz), ICM-42688-P
    gyro_noise_density: float = math.radians(2.8e-3)  # [rad/s/sqrt(Hz)] 2.8 mdps/sqrt(Hz)
    accel_bias: float = 0.02  # [m/s^2] std of the offset left by calibration, per axis
    gyro_bias: float = 1.0e-3  # [rad/s] std of the offset left by calibration, per axis
    accel_bias_walk: float = 3.0e-3  # [m/s^3/sqrt(Hz)] PX4 EKF2_ACC_B_NOISE
    gyro_bias_walk: float = 1.0e-3  # [rad/s^2/sqrt(Hz)] PX4 EKF2_GYR_B_NOISE
    # [m/s^2] amplitude of each rotor's 1/rev vibration at the accelerometer, at the hover
    # speed (growing with the speed squared), before the low-pass; ArduPilot's guidance calls
    # levels below 30 m/s^2 acceptable.
    vibration: float = 3.0
    accel_cutoff_hz: float = 30.0  # [Hz] PX4 IMU_ACCEL_CUTOFF
    gyro_cutoff_hz: float = 40.0  # [Hz] PX4 IMU_GYRO_CUTOFF


@dataclass
class StateEstimateParams:
    """The pose and twist the controller, the observer and the methods read: a commercial
    motion-capture system's pose (noise, rate, latency), the autopilot estimator's velocity,
    the gyroscope's angular velocity (docs/model.md, "Sensors")."""

    sample_period: float = 0.01  # [s] 100 Hz, a whole number of plant steps
    latency: float = 0.005  # [s] from the exposure to the autopilot, a whole number of steps
    position_noise: float = 3.0e-4  # [m] std per axis
    attitude_noise_deg: float = 0.1  # [deg] std of the small rotation error per axis
    velocity_noise: float = 0.01  # [m/s] std per axis of the estimator's velocity
    # [s] correlation time of that velocity error (a first-order Gauss-Markov process: an
    # estimator fusing the IMU and the pose smooths its error over its fusion time); 0: white
    velocity_noise_time: float = 0.2


@dataclass
class EscTelemetryParams:
    """Each rotor's speed as the ESCs report it (bidirectional DShot's eRPM frames): sampled,
    with noise, and quantised as the frame's 9-bit period (docs/model.md, "Sensors")."""

    sample_period: float = 0.005  # [s] a whole number of plant steps
    noise: float = 1.0  # [rad/s] std of each reading
    pole_pairs: int = 7  # [-] motor pole pairs (eRPM = pole_pairs rpm); 0: no quantisation


@dataclass
class SensorParams:
    """What the vehicle senses. ``ideal: true`` gives the plant's exact signals (the
    reference beside the headline, as ``estimator: {exact: true}`` is for the model)."""

    ideal: bool = True
    imu: ImuParams = field(default_factory=ImuParams)
    state_estimate: StateEstimateParams = field(default_factory=StateEstimateParams)
    esc: EscTelemetryParams = field(default_factory=EscTelemetryParams)


def _check_positive(obj, names: list[str], prefix: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ConfigError(f"{prefix}.{name} must be a positive finite number, got {value!r}")


def validate_hexarotor(p: HexarotorParams, prefix: str = "hexarotor") -> None:
    """Raises ConfigError naming the first field of ``p`` out of range."""
    _check_positive(
        p,
        ["mass", "arm_length", "thrust_ratio", "moment_ratio", "motor_time_constant",
         "rod_length", "tip_pad_width", "tip_pad_thickness", "rotor_speed_max"],
        prefix,
    )
    if len(p.inertia) != 3 or not all(math.isfinite(v) and v > 0 for v in p.inertia):
        raise ConfigError(f"{prefix}.inertia must be 3 positive moments [kg m^2], got {p.inertia}")
    i1, i2, i3 = p.inertia
    if i1 + i2 < i3 or i2 + i3 < i1 or i1 + i3 < i2:
        raise ConfigError(f"{prefix}.inertia {p.inertia} violates the triangle inequality")
    if not 0.0 < p.tilt_deg < 90.0:
        raise ConfigError(f"{prefix}.tilt_deg must lie in (0, 90) deg, got {p.tilt_deg}")
    if not 0.0 < p.rotor_speed_min < p.rotor_speed_max:
        raise ConfigError(
            f"{prefix}.rotor_speed_min must be in (0, rotor_speed_max) [rad/s] (the rotors "
            f"compute u = |w| w as w w), got {p.rotor_speed_min}")


def validate_wall(w: WallParams, prefix: str = "wall") -> None:
    """Raises ConfigError naming the first field of ``w`` out of range."""
    _check_positive(w, ["stiffness", "nominal_force"], prefix)
    if not (math.isfinite(w.damping) and w.damping >= 0):
        raise ConfigError(f"{prefix}.damping must be >= 0 [N s/m], got {w.damping}")
    if not (math.isfinite(w.friction) and w.friction >= 0):
        raise ConfigError(f"{prefix}.friction must be >= 0, got {w.friction}")
    if not math.isfinite(w.position_y):
        raise ConfigError(f"{prefix}.position_y must be finite, got {w.position_y}")


def validate_tether(t: TetherParams, prefix: str = "tether") -> None:
    """Raises ConfigError naming the first field of ``t`` out of range."""
    if len(t.anchor) != 3 or not all(math.isfinite(a) for a in t.anchor):
        raise ConfigError(f"{prefix}.anchor must be 3 finite numbers [m], got {t.anchor!r}")
    for name in ["tension", "stiffness", "reference_length", "sway_amplitude", "sway_frequency"]:
        value = getattr(t, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ConfigError(f"{prefix}.{name} must be a finite number >= 0, got {value!r}")


def validate_wind(w: WindParams, prefix: str = "wind") -> None:
    """Raises ConfigError naming the first field of ``w`` out of range."""
    for name in ["angle_deg", "constant", "sine_amplitude", "sine_frequency", "noise_amplitude"]:
        if not math.isfinite(getattr(w, name)):
            raise ConfigError(f"{prefix}.{name} must be finite, got {getattr(w, name)}")
    _check_positive(w, ["noise_period"], prefix)
    if w.noise_amplitude < 0 or w.sine_frequency < 0:
        raise ConfigError(f"{prefix}.noise_amplitude and sine_frequency must be >= 0")
    if w.model not in WIND_MODELS:
        raise ConfigError(
            f"{prefix}.model must be one of {', '.join(WIND_MODELS)}, got {w.model!r}")
    _check_non_negative(w, ["speed"], prefix)
    previous_end = -math.inf
    for k, change in enumerate(w.schedule):
        where = f"{prefix}.schedule[{k}]"
        for name in ["time", "duration", "speed"]:
            _check_non_negative(change, [name], where)
        if not math.isfinite(change.angle_deg):
            raise ConfigError(f"{where}.angle_deg must be finite, got {change.angle_deg}")
        if change.time < previous_end:
            raise ConfigError(
                f"{where}.time {change.time} s starts before the previous change ends at "
                f"{previous_end} s: changes must be sorted and must not overlap")
        previous_end = change.time + change.duration
    validate_turbulence(w.turbulence, f"{prefix}.turbulence")
    if w.model == "airspeed" and w.turbulence.level != "none":
        airspeed = w.turbulence.airspeed or w.speed
        if not airspeed > 0:
            raise ConfigError(
                f"{prefix}.turbulence needs a positive airspeed for its filters: set "
                f"{prefix}.speed or {prefix}.turbulence.airspeed > 0 [m/s], got {airspeed}")
    for k, gust in enumerate(w.gusts):
        where = f"{prefix}.gusts[{k}]"
        _check_non_negative(gust, ["start", "hold"], where)
        _check_positive(gust, ["length"], where)
        if len(gust.peak) != 3 or not all(math.isfinite(v) for v in gust.peak):
            raise ConfigError(f"{where}.peak must be 3 finite numbers [m/s], got {gust.peak!r}")


def validate_turbulence(t: TurbulenceParams, prefix: str = "wind.turbulence") -> None:
    """Raises ConfigError naming the first field of ``t`` out of range."""
    if t.level not in TURBULENCE_LEVELS:
        raise ConfigError(
            f"{prefix}.level must be one of {', '.join(TURBULENCE_LEVELS)}, got {t.level!r}")
    _check_non_negative(t, ["w20", "w20_scale", "airspeed"], prefix)
    _check_positive(t, ["altitude", "sample_period"], prefix)
    if t.level == "custom" and not t.w20 > 0 and not t.sigma:
        raise ConfigError(f"{prefix}.w20 must be > 0 [m/s] for level custom, got {t.w20}")
    if t.sigma and (len(t.sigma) != 3
                    or not all(math.isfinite(v) and v >= 0 for v in t.sigma)):
        raise ConfigError(
            f"{prefix}.sigma must be empty or 3 intensities >= 0 [m/s], got {t.sigma!r}")
    if t.length_scale and (len(t.length_scale) != 3
                           or not all(math.isfinite(v) and v > 0 for v in t.length_scale)):
        raise ConfigError(
            f"{prefix}.length_scale must be empty or 3 lengths > 0 [m], got {t.length_scale!r}")


def validate_aero(a: AeroParams, prefix: str = "aero") -> None:
    """Raises ConfigError naming the first field of ``a`` out of range."""
    _check_positive(a, ["air_density", "rotor_radius", "power_sample_period",
                        "local_sample_period"], prefix)
    _check_non_negative(a, ["rotor_drag", "rotor_inflow_drag", "power_noise"], prefix)
    if len(a.drag_area) != 3 or not all(math.isfinite(v) and v >= 0 for v in a.drag_area):
        raise ConfigError(f"{prefix}.drag_area must be 3 areas >= 0 [m^2], got {a.drag_area!r}")
    if len(a.p_BCp) != 3 or not all(math.isfinite(v) for v in a.p_BCp):
        raise ConfigError(f"{prefix}.p_BCp must be 3 finite numbers [m], got {a.p_BCp!r}")
    if not (isinstance(a.induced_power_factor, (int, float))
            and math.isfinite(a.induced_power_factor) and 0.5 <= a.induced_power_factor <= 2.0):
        raise ConfigError(f"{prefix}.induced_power_factor must be a number in [0.5, 2], "
                          f"got {a.induced_power_factor!r}")
    if len(a.power_offset) != 6 or not all(math.isfinite(v) and abs(v) <= 100.0
                                           for v in a.power_offset):
        raise ConfigError(f"{prefix}.power_offset must be 6 finite powers within +-100 W, "
                          f"got {a.power_offset!r}")


def _check_non_negative(obj, names: list[str], prefix: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ConfigError(f"{prefix}.{name} must be a finite number >= 0, got {value!r}")


def _check_vector(obj, name: str, prefix: str, unit: str) -> list[float]:
    value = getattr(obj, name)
    if len(value) != 3 or not all(math.isfinite(v) for v in value):
        raise ConfigError(f"{prefix}.{name} must be 3 finite numbers [{unit}], got {value!r}")
    return [float(v) for v in value]


MAX_FAN_DISTANCE = 100.0
"""[m] farthest a fan stands from the origin along any axis (where a run diverges)."""

FAN_LIMITS = (
    ("outlet_speed", "m/s", 20.0, "the jet model is a standing fan's, which blows a few m/s"),
    ("diameter", "m", 2.0, "a standing fan is at most about 1 m across"),
    ("virtual_origin", "m", 10.0, "a few diameters at most"),
    ("turbulence_intensity", "-", 1.0, "rms at most the mean speed"),
)
"""(field, unit, largest value, why) of :class:`FanParams`."""


def validate_fan(f: FanParams, *, wall_y: float, hover_point, prefix: str = "fan") -> None:
    """Raises ConfigError naming the first field of ``f`` out of range: sizes and speeds, a fan
    inside the wall, or one that the vehicle's hover point (where it is aimed) lies behind.
    Every field is checked, enabled or not; where the fan stands only when it blows."""
    position = _check_vector(f, "position", prefix, "m")
    direction = _check_vector(f, "direction", prefix, "-")
    norm = math.sqrt(sum(v * v for v in direction))
    if not norm > 0:
        raise ConfigError(f"{prefix}.direction must be a non-zero vector, got {f.direction!r}")
    for name, unit in [("diameter", "m"), ("decay_constant", "-"), ("spread_rate", "-"),
                       ("turbulence_time", "s"), ("sample_period", "s")]:
        value = getattr(f, name)
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"{prefix}.{name} must be > 0 [{unit}], got {value}")
    for name, unit in [("outlet_speed", "m/s"), ("turbulence_intensity", "-"),
                       ("lateral_ratio", "-"), ("virtual_origin", "m")]:
        value = getattr(f, name)
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"{prefix}.{name} must be >= 0 [{unit}], got {value}")
    for name, unit, top, why in FAN_LIMITS:
        value = getattr(f, name)
        if value > top:
            raise ConfigError(f"{prefix}.{name} {value:g} {unit}: allowed: at most {top:g} "
                              f"{unit} ({why})")
    if max(abs(v) for v in position) > MAX_FAN_DISTANCE:
        raise ConfigError(f"{prefix}.position {f.position}: allowed: each coordinate within "
                          f"+-{MAX_FAN_DISTANCE:g} m (the run counts as diverged beyond "
                          f"{MAX_FAN_DISTANCE:g} m from the origin)")
    if not f.enabled:
        return
    edge = position[1] + 0.5 * f.diameter
    if edge >= wall_y:
        raise ConfigError(
            f"{prefix}.position {f.position} puts the fan inside the wall (outlet edge at y = "
            f"{edge:g} m, wall at y = {wall_y:g} m); allowed: position[1] < "
            f"{wall_y - 0.5 * f.diameter:g} m")
    axial = sum((h - p) * d for h, p, d in zip(hover_point, position, direction,
                                               strict=True)) / norm
    if axial <= f.diameter:
        raise ConfigError(
            f"{prefix}.position {f.position} with direction {f.direction} leaves the vehicle's "
            f"hover point {[round(float(v), 3) for v in hover_point]} behind the fan (axial "
            f"distance {axial:.3g} m); allowed: a fan blowing at the vehicle from more than "
            f"one diameter ({f.diameter:g} m) upstream")


def validate_wall_air(w: WallAirParams, *, rotor_radius: float,
                      prefix: str = "wall_air") -> None:
    """Raises ConfigError naming the first field of ``w`` out of range (the suction and thrust
    laws hold from one rotor radius out), enabled or not."""
    for name in ["suction_gain", "reflection"]:
        value = getattr(w, name)
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"{prefix}.{name} must be >= 0 [-], got {value}")
    if w.reflection > 1.0:
        raise ConfigError(f"{prefix}.reflection must lie in [0, 1], got {w.reflection}")
    if not (math.isfinite(w.min_distance) and w.min_distance > 0):
        raise ConfigError(f"{prefix}.min_distance must be > 0 [m], got {w.min_distance}")
    if w.enabled and w.min_distance < rotor_radius:  # the rotor's size: only when it acts
        raise ConfigError(
            f"{prefix}.min_distance {w.min_distance} m asks the suction model for distances "
            f"below the rotor radius (aero.rotor_radius = {rotor_radius} m), where a rotor is "
            f"no point sink; allowed: >= {rotor_radius} m")
    if not (math.isfinite(w.cutoff) and w.cutoff > w.min_distance / 0.75):
        raise ConfigError(
            f"{prefix}.cutoff must be > min_distance / 0.75 = {w.min_distance / 0.75:.3g} m "
            f"(the taper starts at 0.75 cutoff), got {w.cutoff}")


def validate_inner_loop(i: InnerLoopParams, *, period: float,
                        prefix: str = "inner_loop") -> None:
    """Raises ConfigError naming the first field of ``i`` out of range, enabled or not (its
    bandwidth against the control rate only when it runs)."""
    if not (math.isfinite(i.bandwidth) and i.bandwidth > 0):
        raise ConfigError(f"{prefix}.bandwidth must be > 0 [rad/s], got {i.bandwidth}")
    if i.channels not in INNER_LOOP_CHANNELS:
        raise ConfigError(f"{prefix}.channels must be one of {', '.join(INNER_LOOP_CHANNELS)}, "
                          f"got {i.channels!r}")
    if i.enabled and i.bandwidth * period >= 1.0:  # only a running loop needs the rate
        raise ConfigError(
            f"{prefix}.bandwidth * controller.period must be < 1 (the lag must be resolved at "
            f"the control rate), got {i.bandwidth} rad/s * {period} s")


MAX_SENSOR_NOISE = {  # what a working sensor of each kind can be worse than, and still fly
    "imu.accel_noise_density": (0.1, "m/s^2/sqrt(Hz)"),
    "imu.gyro_noise_density": (0.01, "rad/s/sqrt(Hz)"),
    "imu.accel_bias": (2.0, "m/s^2"), "imu.gyro_bias": (0.2, "rad/s"),
    "imu.accel_bias_walk": (0.1, "m/s^3/sqrt(Hz)"),
    "imu.gyro_bias_walk": (0.05, "rad/s^2/sqrt(Hz)"),
    "imu.vibration": (100.0, "m/s^2"),
    "state_estimate.position_noise": (0.1, "m"),
    "state_estimate.attitude_noise_deg": (10.0, "deg"),
    "state_estimate.velocity_noise": (1.0, "m/s"),
    "state_estimate.velocity_noise_time": (10.0, "s"),
    "esc.noise": (100.0, "rad/s"),
}
"""Upper bounds and units of the sensors' noise fields."""

MAX_SENSOR_PERIOD = 1.0
"""[s] the slowest sample period a sensor may have."""


def validate_sensors(p: SensorParams, *, time_step: float, end: float,
                     prefix: str = "sensors") -> None:
    """Raises ConfigError naming the first field of ``p`` out of range: noise levels finite
    and within :data:`MAX_SENSOR_NOISE`, sample periods and the latency whole numbers of the
    plant step ``time_step`` [s] (the plant's state changes only once a step: a sensor between
    steps would read the same sample twice), the latency shorter than the run (``end`` [s]),
    cutoffs below the Nyquist rate of the sensor's period, a mounting pose of 3 finite
    numbers each. The values are checked whether or not ``ideal`` is set; the periods and
    the latency against the plant step only when the sensors are in the loop (``ideal``
    false: an ideal sensor reads at every step, whatever its stated rate)."""
    if not isinstance(p.ideal, bool):
        raise ConfigError(f"{prefix}.ideal must be true or false, got {p.ideal!r}")
    for name, (bound, unit) in MAX_SENSOR_NOISE.items():
        section, field_name = name.split(".")
        value = getattr(getattr(p, section), field_name)
        if not (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value) and 0.0 <= value <= bound):
            raise ConfigError(f"{prefix}.{name} {value!r}: allowed: 0 to {bound:g} {unit}")
    for section in ("imu", "state_estimate", "esc"):
        period = getattr(p, section).sample_period
        if not (isinstance(period, (int, float)) and math.isfinite(period)
                and 0.0 < period <= MAX_SENSOR_PERIOD):
            raise ConfigError(f"{prefix}.{section}.sample_period {period!r} s: allowed: "
                              f"above 0 up to {MAX_SENSOR_PERIOD:g} s")
        if not p.ideal:
            _check_steps(period, time_step, f"{prefix}.{section}.sample_period", minimum=1)
    latency = p.state_estimate.latency
    if not (isinstance(latency, (int, float)) and math.isfinite(latency) and latency >= 0.0):
        raise ConfigError(f"{prefix}.state_estimate.latency {latency!r} s: allowed: 0 or more")
    if not p.ideal:
        _check_steps(latency, time_step, f"{prefix}.state_estimate.latency", minimum=0)
    if latency >= end:
        raise ConfigError(f"{prefix}.state_estimate.latency {latency:g} s is not shorter than "
                          f"the {end:g} s run: nothing would arrive before it ends")
    imu = p.imu
    for name in ("accel_cutoff_hz", "gyro_cutoff_hz"):
        value = getattr(imu, name)
        nyquist = 0.5 / imu.sample_period
        if not (isinstance(value, (int, float)) and math.isfinite(value)
                and 0.0 < value <= nyquist):
            raise ConfigError(f"{prefix}.imu.{name} {value!r} Hz: allowed: above 0 up to "
                              f"{nyquist:g} Hz, the Nyquist rate of imu.sample_period")
    for name in ("p_BS", "rpy_BS_deg"):
        value = getattr(imu, name)
        bound = 1.0 if name == "p_BS" else 180.0
        if len(value) != 3 or not all(math.isfinite(v) and abs(v) <= bound for v in value):
            raise ConfigError(f"{prefix}.imu.{name} {value!r}: allowed: 3 numbers, each "
                              f"within +-{bound:g} {'m' if name == 'p_BS' else 'deg'}")
    pole_pairs = p.esc.pole_pairs
    if not (isinstance(pole_pairs, int) and not isinstance(pole_pairs, bool)
            and 0 <= pole_pairs <= 50):
        raise ConfigError(f"{prefix}.esc.pole_pairs {pole_pairs!r}: allowed: a whole number "
                          "0 (no quantisation) to 50")


def _check_steps(value, time_step: float, name: str, *, minimum: int) -> None:
    """Raises ConfigError unless ``value`` [s] is a whole number (>= ``minimum``) of plant
    steps ``time_step`` [s]."""
    from hexsep.physics.sensing import whole_steps

    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ConfigError(f"{name} {value!r}: allowed: a finite number of seconds")
    steps = value / time_step
    k = whole_steps(value, time_step)
    if k is None or k < minimum:
        raise ConfigError(
            f"{name} {value:g} s is not a whole number of plant steps ({steps:.4g} of "
            f"plant.time_step {time_step:g} s); allowed: k * {time_step:g} s, k >= {minimum}")
