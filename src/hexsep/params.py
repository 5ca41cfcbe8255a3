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


class ConfigError(ValueError):
    """A scenario or parameter value is out of range; the message names the field."""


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


@dataclass
class WindParams:
    """Wind force at the body origin, eq. 4.4 with the rotation corrected (SPEC §3.3)."""

    enabled: bool = False
    angle_deg: float = 0.0  # [deg] theta about world z; 0 blows +x, 90 blows +y (into the wall)
    constant: float = 2.0  # A [N]
    sine_amplitude: float = 0.1  # B [N]
    sine_frequency: float = 3.0  # f [Hz]
    noise_amplitude: float = 0.1  # C [N]
    noise_period: float = 0.01  # [s] sample-and-hold period of the Gaussian noise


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
    if not 0.0 <= p.rotor_speed_min < p.rotor_speed_max:
        raise ConfigError(
            f"{prefix}.rotor_speed_min must be in [0, rotor_speed_max), got {p.rotor_speed_min}"
        )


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
