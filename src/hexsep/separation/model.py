"""What a separation method believes about the vehicle: the scenario's ``estimator:`` section.

A real vehicle's separator knows its own model only as well as its datasheets, CAD and
bench tests give it, never the truth. Every method gets this object (and its sensors'
signals), never the plant's ``HexarotorParams`` / ``AeroParams``: using the plant's own
numbers is an inverse crime (SPEC §3.9). ``tests/test_estimator_model.py`` fails if a module
of ``hexsep.separation`` imports a plant parameter object.

The defaults are a stated, realistic mismatch against the plant's defaults (docs/methods.md,
"What the methods believe"): where each figure comes from is on its line. No field follows
the plant: changing the plant (its rod, tilt, drag, ...) leaves what the methods believe as
the section says. ``exact: true`` replaces every field but ``force_noise`` by the plant's own
value (:func:`hexsep.scenario.believed_model`): the exact-model reference reported beside the
headline, never as it; a section that gives another field beside ``exact: true`` is refused.

Units on every field; lists so that Drake's ``yaml_load_typed`` reads the section.
"""


import math
from dataclasses import dataclass, field, fields

import numpy as np


@dataclass
class EstimatorParams:
    """The believed model of the vehicle, its air and its sensors (scenario ``estimator:``)."""

    exact: bool = False  # true: every field below is replaced by the plant's own value
    # Rigid body (the plant's 2.5 kg, diag(0.05, 0.05, 0.09)): a scale weighs to 1 %,
    # inertia from CAD is off by ~10 % (no method uses either yet; stated for completeness).
    mass: float = 2.5  # [kg]
    inertia: list[float] = field(default_factory=lambda: [0.055, 0.055, 0.1])  # diag [kg m^2]
    arm_length: float = 0.30  # [m] CoM to each rotor centre (CAD: exact)
    # [deg] rotor tilt; 0 = the tilt the controller is configured with (the scenario's
    # model_tilt_deg) or, unset too, DESIGN_TILT_DEG: never the plant's hexarotor.tilt_deg.
    tilt_deg: float = 0.0
    # Propeller datasheet / static thrust stand: k_f to ~5 % (the plant's 1.0e-5).
    thrust_ratio: float = 1.05e-5  # k_f [N/(rad/s)^2]
    moment_ratio: float = 1.6e-7  # k_m [N m/(rad/s)^2], sets the believed profile power
    p_BE: list[float] = field(default_factory=lambda: [0.0, 0.5, 0.0])  # [m] tool tip E in B
    air_density: float = 1.225  # rho [kg/m^3] (ISA; the plant's)
    # Flat-plate / CFD estimates of a multirotor's drag area are good to 20-30 %
    # (RotorPy's own coefficients "mostly made up", notes §4): the plant's 0.025, 0.025, 0.05.
    drag_area: list[float] = field(default_factory=lambda: [0.02, 0.02, 0.04])  # CdA [m^2]
    # Centre of pressure from CAD projected areas, ~3 cm off (the plant's (0, 0.1, 0)).
    p_BCp: list[float] = field(default_factory=lambda: [0.0, 0.07, 0.0])  # [m]
    # Rotor H-force from a wind-tunnel paper on another propeller, scaled: 20-25 % off
    # (the plant's k_d 1.85e-4, k_z 3.6e-4).
    rotor_drag: float = 2.3e-4  # k_d [N/((rad/s)(m/s))]
    rotor_inflow_drag: float = 2.8e-4  # k_z [N/((rad/s)(m/s))]
    rotor_radius: float = 0.116  # [m] (datasheet: exact)
    # Momentum theory's ideal induced power (factor 1); real rotors need kappa = 1.1-1.2
    # (Leishman, Principles of Helicopter Aerodynamics, §2.7): the plant's 1.15.
    induced_power_factor: float = 1.0  # kappa [-]
    # Motor and ESC losses read as power: unknown per rotor, a few W (the plant's offsets).
    power_offset: list[float] = field(default_factory=lambda: [0.0] * 6)  # [W] per rotor
    # The telemetry noise assumed: 30 % low (the plant's 0.5 W).
    power_noise: float = 0.35  # [W] standard deviation per rotor and sample
    force_noise: float = 0.05  # [N] the observer's force noise assumed in free flight

    def p_BE_array(self) -> np.ndarray:
        return np.array(self.p_BE, dtype=float)

    def p_BCp_array(self) -> np.ndarray:
        return np.array(self.p_BCp, dtype=float)


DESIGN_TILT_DEG = 45.0
"""[deg] the rotor tilt of the design: what ``tilt_deg: 0`` means when the scenario
configures no controller tilt (``model_tilt_deg``), or no scenario resolves it (a log)."""


def resolved_tilt(p: EstimatorParams) -> EstimatorParams:
    """``p`` itself, or a copy with tilt_deg DESIGN_TILT_DEG when it is 0 (unresolved)."""
    if p.tilt_deg:
        return p
    import copy

    q = copy.deepcopy(p)
    q.tilt_deg = DESIGN_TILT_DEG
    return q


def _bad(name: str, value, allowed: str) -> ValueError:
    return ValueError(f"estimator.{name} must be {allowed}, got {value!r}")


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def validate_estimator_params(p: EstimatorParams) -> None:
    """Raises ValueError naming the first field of ``p`` that is not finite, out of range or
    of the wrong type: ``estimator.<field> must be <allowed>, got <value>``."""
    if not isinstance(p.exact, bool):
        raise _bad("exact", p.exact, "true or false")
    positive = ["mass", "arm_length", "thrust_ratio", "moment_ratio", "air_density",
                "rotor_radius", "power_noise", "force_noise"]
    for name in positive:
        value = getattr(p, name)
        if not (_is_number(value) and math.isfinite(value) and value > 0):
            raise _bad(name, value, "a positive finite number")
    for name in ["rotor_drag", "rotor_inflow_drag"]:
        value = getattr(p, name)
        if not (_is_number(value) and math.isfinite(value) and value >= 0):
            raise _bad(name, value, "a finite number >= 0")
    if not (_is_number(p.tilt_deg) and math.isfinite(p.tilt_deg)
            and (p.tilt_deg == 0 or 0 < p.tilt_deg < 90)):
        raise _bad("tilt_deg", p.tilt_deg, "0 (the configured or design tilt) or in (0, 90) deg")
    if not (_is_number(p.induced_power_factor) and math.isfinite(p.induced_power_factor)
            and 0.5 <= p.induced_power_factor <= 2.0):
        raise _bad("induced_power_factor", p.induced_power_factor, "a number in [0.5, 2]")
    lists = {"inertia": (3, "3 positive moments [kg m^2]", lambda v: v > 0),
             "p_BE": (3, "3 finite coordinates [m]", lambda v: True),
             "drag_area": (3, "3 areas >= 0 [m^2]", lambda v: v >= 0),
             "p_BCp": (3, "3 finite coordinates [m]", lambda v: True),
             "power_offset": (6, "6 finite powers within +-100 W, one per rotor",
                              lambda v: abs(v) <= 100.0)}
    for name, (n, allowed, ok) in lists.items():
        value = getattr(p, name)
        if not (isinstance(value, (list, tuple)) and len(value) == n
                and all(_is_number(v) and math.isfinite(v) and ok(v) for v in value)):
            raise _bad(name, value, allowed)


def model_summary(p: EstimatorParams) -> dict:
    """The believed model as a JSON-able dict (every field)."""
    return {f.name: getattr(p, f.name) for f in fields(p)}
