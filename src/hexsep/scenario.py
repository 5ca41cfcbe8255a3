"""Scenarios: typed dataclasses loaded from ``scenarios/*.yaml`` with Drake's ``yaml_load_typed``.

A scenario file lists only what differs from the defaults below; unknown keys
are errors. ``LoadScenario`` resolves a name (``wind_45``) or a file, applies
command-line overrides (YAML snippets, later ones win) and validates every
field before anything is built, so bad input never reaches the simulator.
"""

import hashlib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig

from hexsep.errors import ConfigError
from hexsep.params import (
    AeroParams,
    FanParams,
    HexarotorParams,
    InnerLoopParams,
    SensorParams,
    TetherParams,
    WallAirParams,
    WallParams,
    WindParams,
    validate_aero,
    validate_fan,
    validate_hexarotor,
    validate_inner_loop,
    validate_sensors,
    validate_tether,
    validate_wall,
    validate_wall_air,
    validate_wind,
)
from hexsep.separation.model import (
    DESIGN_TILT_DEG,
    EstimatorParams,
    validate_estimator_params,
)
from hexsep.separation.phases import DEFAULT_METHOD, SAMPLE_PERIOD
from hexsep.validation import check_plant_config


@dataclass
class IdentPatternParams:
    """A short manoeuvre flown in the hover so that the vehicle's own airspeed changes and
    excites the drag identification (``aero_ident``; docs/methods.md). The offset of the set
    point from the hover point, with g(theta) = 4 / (3 sqrt 3) (sin theta - sin(2 theta) / 2),
    theta = 2 pi frequency (t - t_0), is amplitude * g(theta) over ``periods`` whole periods:
    it starts and ends at rest (offset, velocity and acceleration 0), |g| <= 1, peak speed
    8 / (3 sqrt 3) * 2 pi frequency * amplitude. Its samples and ``settle`` after it are kept
    out of the hover window of the separation (the hover baseline sees the vehicle at rest).
    """

    enabled: bool = False
    amplitude: list[float] = field(default_factory=lambda: [0.6, 0.0, 0.3])  # [m] peak, W x y z
    frequency: float = 0.2  # [Hz] (peak set-point speed 1.30 m/s with the default amplitude)
    periods: int = 1  # [-] whole periods flown
    start: float = 1.0  # [s] after the hover's start
    settle: float = 1.0  # [s] at rest after the pattern before the hover window starts


@dataclass
class TrajectoryParams:
    """Desired pose of the end-effector E over the thesis's phases (§4.1.3, Fig. 4.2)."""

    hover_height: float = 1.0  # [m] z of E while hovering and in contact
    hover_gap: float = 0.2  # [m] distance from E to the wall while hovering
    takeoff_duration: float = 8.0  # [s] phase 1: origin -> hover point (quintic blend)
    hover_duration: float = 10.0  # [s] phase 2: hover (separation state-1)
    approach_duration: float = 4.0  # [s] phase 3: set point moves behind the wall
    push_depth: float = 0.25  # [m] set point behind the wall; push ~ stiffness_y * depth
    sinus1_duration: float = 15.0  # [s] phase 4 (calibration, state-2)
    sinus1_amplitude: float = 0.3  # [m] x_d amplitude
    sinus2_duration: float = 15.0  # [s] phase 5 (interaction, state-3)
    sinus2_amplitude: float = 0.5  # [m]
    sinus_frequency: float = 0.2  # [Hz] of both sinus phases
    square_duration: float = 15.0  # [s] phase 6 (interaction, state-3)
    square_amplitude: float = 0.6  # [m]
    square_period: float = 5.0  # [s]
    # "thesis": the phases above; "experiment": the thesis's flights (§5.1.3, Fig. 5.3), set
    # points moved in steps as an operator clicks a GUI: hover, push in steps of gui_step,
    # nudges along the wall (x, z) while pushing, and a slide along x in the interaction
    # when slide_amplitude > 0 (exp5). The phase durations keep their meaning.
    kind: str = "thesis"
    gui_step: float = 0.05  # [m] set-point change per click (push and nudges)
    gui_interval: float = 1.0  # [s] time between clicks
    slide_amplitude: float = 0.0  # [m] x reach of the slide in the interaction (0: push only)
    slide_step: float = 0.1  # [m] x change per click while sliding
    # An identification manoeuvre in the hover (thesis kind only); off by default.
    ident_pattern: IdentPatternParams = field(default_factory=IdentPatternParams)


@dataclass
class ControllerParams:
    """Impedance controller on E (§2.1, SPEC §3.5); gains in W for translation, B for rotation."""

    period: float = 0.0025  # [s] discrete update period, 400 Hz (docs/performance.md)
    stiffness_translation: list[float] = field(default_factory=lambda: [20.0, 20.0, 20.0])  # [N/m]
    damping_translation: list[float] = field(default_factory=lambda: [10.0, 10.0, 10.0])  # [N s/m]
    stiffness_rotation: list[float] = field(default_factory=lambda: [30.0, 30.0, 60.0])  # [N m/rad]
    damping_rotation: list[float] = field(default_factory=lambda: [2.5, 2.5, 4.0])  # [N m s/rad]
    feedforward: bool = False  # subtract the separator's F_aero_hat (wind) from the command


@dataclass
class ForceControlParams:
    """Force control along the wall normal (thesis Fig. 1.3; docs/force_control.md).

    An admittance loop shifts E's set point along the wall normal (W +y) so that the push
    estimated by ``feedback`` follows the commanded push F_d(t): ramp from the impedance's
    own push (stiffness_y * push_depth) to ``setpoint`` from the start of sinus 1, hold, then
    the ``step_forces`` at ``step_times``. The impedance keeps tracking x and z.
    """

    feedback: str = "none"  # "none" (impedance only), "raw", "separated" or "truth"
    setpoint: float = 5.0  # [N] push held on the wall after the ramp
    ramp_duration: float = 2.0  # [s] linear ramp from the impedance's push to setpoint
    step_times: list[float] = field(default_factory=list)  # [s] absolute times of push steps
    step_forces: list[float] = field(default_factory=list)  # [N] push commanded from each time
    bandwidth: float = 2.0  # [rad/s] closed-loop bandwidth designed for ideal feedback
    period: float = 0.01  # [s] update period of the force loop
    max_force: float = 15.0  # [N] bound on the commanded push; larger commands are refused
    max_offset: float = 0.5  # [m] bound on the set-point shift into the wall (anti-windup)
    min_force: float = 1.0  # [N] the loop never retracts the set point below this impedance push
    contact_loss_detection: bool = True  # stop the loop when the push estimate vanishes
    loss_threshold: float = 0.5  # [N] push estimate below which contact counts as lost
    loss_time: float = 0.2  # [s] time below the threshold before the loop stops


MAX_CONTACT_HOLD = 5.0
"""[s] the longest the contact trigger may wait for a jump to last."""

OBSERVER_KINDS = ("momentum", "acceleration", "hybrid")
"""The wrench observers (docs/methods.md, "Observers"): the thesis's momentum observer
(eq. 2.4-2.5), the acceleration-based estimate (force from the accelerometer, torque from the
gyroscope's rate of change) and the hybrid (force from the accelerometer, torque from the
momentum; Tomic, Ott and Haddadin, IEEE T-RO 2017)."""


@dataclass
class ObserverParams:
    """The wrench observer: which estimate, and its gains."""

    kind: str = "momentum"  # one of OBSERVER_KINDS
    gain: list[float] = field(default_factory=lambda: [15.0] * 6)  # K_0 diagonal (tau, F) [1/s]
    # [1/s] bandwidth of the first-order filter on the acceleration-based force (and, for
    # "acceleration", torque): the IMU-based estimates' only lag besides the IMU's own filter.
    acceleration_gain: float = 50.0


@dataclass
class SeparationParams:
    """Disturbance separation (§3.2, SPEC §3.7)."""

    # A name in hexsep.separation.ESTIMATORS; by default DEFAULT_METHOD (the rule that
    # chose it is there, its figures in docs/compare/REPORT.md). The reproduction
    # scenarios name thesis.
    method: str = DEFAULT_METHOD
    sample_period: float = SAMPLE_PERIOD  # [s] T_s, the thesis's 50 ms
    calibration_duration: float = 15.0  # [s] length of state-2
    trigger: str = "contact"  # "contact" (from the observed force) or "scheduled"
    contact_threshold: float = 1.0  # [N] jump of F_obse along body +y over the hover baseline
    # [s] how long the jump must last before the calibration starts (0: at its first sample,
    # the thesis's rule; a noisy observed force, as with sensed signals, needs a hold)
    contact_hold: float = 0.0
    scheduled_time: float = 0.0  # [s] start of calibration when trigger is "scheduled"


@dataclass
class Scenario:
    """Everything one closed-loop run needs. Units on every line; see README's scenario table."""

    name: str = "unnamed"
    description: str = ""
    seed: int = 0  # seeds the wind noise and FastICA
    duration: float = 0.0  # [s] simulated time; 0 means the whole trajectory
    # [deg] the rotor tilt the controller and observer are configured with; 0: the plant's
    # (a vehicle whose firmware has its airframe's tilt). The separation methods never take
    # the plant's: theirs is estimator.tilt_deg (0: this field when set, else the design 45).
    model_tilt_deg: float = 0.0
    # 5 ms "lagged" (SAP), in every Drake 1.51..1.58; the controller, observer and rotors
    # keep their own period (controller.period, 2.5 ms). docs/performance.md: what this
    # trades against the former 2 ms TAMSI.
    plant: MultibodyPlantConfig = field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=0.005, discrete_contact_approximation="lagged"
        )
    )
    hexarotor: HexarotorParams = field(default_factory=HexarotorParams)
    wall: WallParams = field(default_factory=WallParams)
    wind: WindParams = field(default_factory=WindParams)
    tether: TetherParams = field(default_factory=TetherParams)
    aero: AeroParams = field(default_factory=AeroParams)  # airspeed aerodynamics, power sensor
    fan: FanParams = field(default_factory=FanParams)  # a standing fan's jet (airspeed model)
    wall_air: WallAirParams = field(default_factory=WallAirParams)  # suction, screen
    inner_loop: InnerLoopParams = field(default_factory=InnerLoopParams)  # autopilot's lag
    trajectory: TrajectoryParams = field(default_factory=TrajectoryParams)
    controller: ControllerParams = field(default_factory=ControllerParams)
    force_control: ForceControlParams = field(default_factory=ForceControlParams)
    # What the vehicle senses (an IMU, a state estimate, ESC telemetry); {ideal: true}: the
    # plant's exact signals.
    sensors: SensorParams = field(default_factory=SensorParams)
    observer: ObserverParams = field(default_factory=ObserverParams)
    separation: SeparationParams = field(default_factory=SeparationParams)
    # What the separation methods believe (never the plant's parameters above): the default
    # is a stated mismatch (hexsep.separation.model, docs/methods.md); {exact: true} is the
    # exact-model reference.
    estimator: EstimatorParams = field(default_factory=EstimatorParams)

    @property
    def controller_tilt_deg(self) -> float:
        """The rotor tilt [deg] the controller and observer build their M with."""
        return self.model_tilt_deg if self.model_tilt_deg else self.hexarotor.tilt_deg


def scenario_dir() -> Path:
    """Where named scenarios live: ``$HEXSEP_SCENARIOS`` or the repository's ``scenarios/``."""
    env = os.environ.get("HEXSEP_SCENARIOS")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2] / "scenarios"


def ScenarioNames() -> list[str]:
    """Names of the scenarios in :func:`scenario_dir`, sorted."""
    return sorted(p.stem for p in scenario_dir().glob("*.yaml"))


def _load_yaml(data: str | None, filename: str | None, defaults: Scenario, what: str) -> Scenario:
    from hexsep.validation import check_yaml_document

    if filename is not None:
        try:
            data = Path(filename).read_text()
        except (OSError, UnicodeDecodeError) as e:
            raise ConfigError(f"{what}: cannot be read: {e}") from None
    check_yaml_document(data, Scenario, what)
    try:
        return yaml_load_typed(schema=Scenario, data=data, defaults=defaults)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        raise ConfigError(f"{what}: {' '.join(str(e).split())}") from None


def SupportedContactApproximations() -> list[str]:
    """The ``plant.discrete_contact_approximation`` values the installed Drake accepts."""
    from hexsep.validation import contact_approximations

    return contact_approximations()


def LoadScenario(
    name: str | None = None,
    *,
    filename: str | Path | None = None,
    overrides: list[str] | tuple[str, ...] = (),
) -> Scenario:
    """Loads, overrides and validates a scenario.

    Args:
        name: a scenario name from :func:`ScenarioNames` (default ``wind_45``).
        filename: a YAML file instead of a name.
        overrides: YAML snippets applied in order, e.g. ``"{wind: {angle_deg: 30}}"``.
    Raises:
        ConfigError: unknown scenario or key, or a value out of range (the message names it).
    """
    if filename is not None and name is not None:
        raise ConfigError("give a scenario name or a scenario file, not both")
    if filename is None:
        name = name or "wind_45"
        from hexsep.validation import check_name

        check_name(name, "scenario")
        path = scenario_dir() / f"{name}.yaml"
        if not path.is_file():
            raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(ScenarioNames())}")
    else:
        path = Path(filename)
        if not path.is_file():
            raise ConfigError(f"scenario file {str(path)!r} does not exist")
    scenario = _load_yaml(None, str(path), Scenario(name=path.stem), f"scenario file {path}")
    if scenario.name == "unnamed":
        scenario.name = path.stem
    given = _estimator_fields(path.read_text())
    for snippet in overrides:
        scenario = _load_yaml(snippet, None, scenario, f"override {snippet!r}")
        given |= _estimator_fields(snippet)
    check_exact_estimator(scenario, given)
    ValidateScenario(scenario)
    return scenario


EXACT_KEEPS = ("exact", "force_noise")
"""The estimator fields ``exact: true`` keeps as given: the rest it takes from the plant."""


def _estimator_fields(text: str) -> set[str]:
    """The names a YAML document gives under ``estimator:`` (already checked against the
    schema by :func:`_load_yaml`)."""
    import yaml

    data = yaml.safe_load(text)
    section = data.get("estimator") if isinstance(data, dict) else None
    return set(section) if isinstance(section, dict) else set()


def check_exact_estimator(s: Scenario, given: set[str]) -> None:
    """Raises ConfigError if ``estimator.exact`` is true and a document also gave a field
    that the exact model replaces by the plant's (it would be dropped silently)."""
    if not s.estimator.exact:
        return
    dropped = sorted(given - set(EXACT_KEEPS))
    if dropped:
        name = dropped[0]
        raise ConfigError(
            f"estimator.{name}: given as {getattr(s.estimator, name)!r} with estimator.exact: "
            f"true, which takes every believed field from the plant; with exact: true only "
            f"{', '.join(EXACT_KEEPS)} may be given (or set exact: false to state the field)")


def ValidateScenario(s: Scenario) -> None:
    """Raises ConfigError naming the first out-of-range field of ``s``."""
    from hexsep.physics.allocation import allocation_inverse, hexarotor_allocation
    from hexsep.validation import check_finite, check_runnable, run_end

    check_finite(s)
    validate_hexarotor(s.hexarotor)
    validate_wall(s.wall)
    validate_wind(s.wind)
    validate_tether(s.tether)
    validate_aero(s.aero)
    validate_experiment(s)
    if not (math.isfinite(s.duration) and s.duration >= 0):
        raise ConfigError(f"duration must be > 0 [s] (0 = whole trajectory), got {s.duration}")
    check_plant_config(s.plant)  # time step; contact approximation this Drake has
    _check_wind_noise_samples(s)
    if s.model_tilt_deg and not 0.0 < s.model_tilt_deg < 90.0:
        raise ConfigError(f"model_tilt_deg must lie in (0, 90) deg, got {s.model_tilt_deg}")
    for label, tilt in [("hexarotor.tilt_deg", None), ("model_tilt_deg", s.controller_tilt_deg)]:
        try:
            allocation_inverse(hexarotor_allocation(s.hexarotor, tilt))
        except ValueError as e:
            raise ConfigError(f"{label}: {e}") from None
    c = s.controller
    if not (math.isfinite(c.period) and c.period > 0):
        raise ConfigError(f"controller.period must be > 0 [s], got {c.period}")
    for gains in [
        "stiffness_translation",
        "damping_translation",
        "stiffness_rotation",
        "damping_rotation",
    ]:
        values = getattr(c, gains)
        if len(values) != 3 or not all(math.isfinite(v) and v >= 0 for v in values):
            raise ConfigError(f"controller.{gains} must be 3 non-negative numbers, got {values}")
    if len(s.observer.gain) != 6 or not all(math.isfinite(v) and v > 0 for v in s.observer.gain):
        raise ConfigError(f"observer.gain must be 6 positive numbers [1/s], got {s.observer.gain}")
    if max(s.observer.gain) * c.period >= 1.0:
        raise ConfigError("observer.gain * controller.period must be < 1 for a stable observer")
    validate_observer(s.observer, period=c.period)
    validate_sensors(s.sensors, time_step=s.plant.time_step, end=run_end(s))
    slowest = max(s.sensors.state_estimate.sample_period, s.sensors.esc.sample_period)
    if not s.sensors.ideal and s.separation.sample_period < slowest - 1e-12:
        raise ConfigError(
            f"separation.sample_period {s.separation.sample_period:g} s is faster than the "
            f"sensors it reads (the state estimate every "
            f"{s.sensors.state_estimate.sample_period:g} s, the ESC telemetry every "
            f"{s.sensors.esc.sample_period:g} s): it would read the same sample twice; "
            f"allowed: >= {slowest:g} s")
    t = s.trajectory
    for name in [
        "takeoff_duration",
        "hover_duration",
        "approach_duration",
        "sinus1_duration",
        "sinus2_duration",
        "square_duration",
        "sinus_frequency",
        "square_period",
    ]:
        value = getattr(t, name)
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"trajectory.{name} must be >= 0, got {value}")
    if t.square_period <= 0 or t.takeoff_duration <= 0:
        raise ConfigError("trajectory.square_period and takeoff_duration must be > 0 [s]")
    validate_ident_pattern(s)
    validate_force_control(s)
    sp = s.separation
    if not (math.isfinite(sp.sample_period) and sp.sample_period > 0):
        raise ConfigError(f"separation.sample_period must be > 0 [s], got {sp.sample_period}")
    if sp.trigger not in ("contact", "scheduled"):
        raise ConfigError(
            f"separation.trigger must be 'contact' or 'scheduled', got {sp.trigger!r}"
        )
    if not (math.isfinite(sp.calibration_duration) and sp.calibration_duration > 0):
        raise ConfigError("separation.calibration_duration must be > 0 [s]")
    if not (math.isfinite(sp.contact_threshold) and sp.contact_threshold > 0):
        raise ConfigError("separation.contact_threshold must be > 0 [N]")
    if not (math.isfinite(sp.contact_hold) and 0.0 <= sp.contact_hold <= MAX_CONTACT_HOLD):
        raise ConfigError(f"separation.contact_hold {sp.contact_hold!r} s: allowed: 0 to "
                          f"{MAX_CONTACT_HOLD:g} s")
    try:
        validate_estimator_params(s.estimator)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    from hexsep.separation import ESTIMATORS

    if sp.method not in ESTIMATORS:
        raise ConfigError(
            f"separation.method {sp.method!r} unknown; known: {', '.join(ESTIMATORS)}"
        )
    check_runnable(s)


def validate_observer(o: ObserverParams, *, period: float) -> None:
    """Raises ConfigError naming the first field of the observer section out of range (the
    momentum gains are checked with the controller above)."""
    if o.kind not in OBSERVER_KINDS:
        raise ConfigError(f"observer.kind {o.kind!r}: allowed: {', '.join(OBSERVER_KINDS)}")
    k = o.acceleration_gain
    if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.0 < k * period < 1.0):
        raise ConfigError(f"observer.acceleration_gain {k!r} [1/s]: allowed: above 0 and below "
                          f"1 / controller.period = {1.0 / period:g} 1/s (a stable filter)")


def believed_model(s: Scenario, *, exact: bool | None = None) -> EstimatorParams:
    """The model the separation methods of ``s`` get: ``s.estimator``, every field as the
    section gives it (never the plant's), with ``tilt_deg`` 0 resolved to the tilt the
    vehicle's controller is configured with (``model_tilt_deg``) or, when that is unset too,
    the design tilt DESIGN_TILT_DEG: never the plant's ``hexarotor.tilt_deg``. With ``exact``
    (default ``s.estimator.exact``) every field replaced by the plant's own value (the
    exact-model reference, never the headline), ``force_noise`` kept.
    """
    import copy

    exact = s.estimator.exact if exact is None else exact
    if not exact:
        model = copy.deepcopy(s.estimator)
        if not model.tilt_deg:
            model.tilt_deg = s.model_tilt_deg or DESIGN_TILT_DEG
        return model
    h, a = s.hexarotor, s.aero
    return EstimatorParams(
        exact=True, mass=h.mass, inertia=list(h.inertia), arm_length=h.arm_length,
        tilt_deg=h.tilt_deg, thrust_ratio=h.thrust_ratio, moment_ratio=h.moment_ratio,
        p_BE=[float(v) for v in h.p_BE], air_density=a.air_density,
        drag_area=list(a.drag_area), p_BCp=list(a.p_BCp), rotor_drag=a.rotor_drag,
        rotor_inflow_drag=a.rotor_inflow_drag, rotor_radius=a.rotor_radius,
        induced_power_factor=a.induced_power_factor, power_offset=list(a.power_offset),
        power_noise=a.power_noise if a.power_noise > 0 else 1e-3,
        force_noise=s.estimator.force_noise)


def LoadBelievedModel(
    filename: str | Path | None = None, *, overrides: list[str] | tuple[str, ...] = (),
) -> EstimatorParams:
    """What the separation methods believe about a logged vehicle, as the loop would:
    :func:`believed_model` of the scenario file (loaded and validated whole, by
    :func:`LoadScenario`) with ``overrides`` applied; without a file, of the default
    scenario's estimator section with the overrides (``exact: true`` then refused: a log's
    plant is known only from a scenario file). Raises ConfigError naming the field.
    """
    if filename is not None:
        return believed_model(LoadScenario(filename=filename, overrides=overrides))
    s = Scenario()
    for snippet in overrides:
        s = _load_yaml(snippet, None, s, f"override {snippet!r}")
    if s.estimator.exact:
        raise ConfigError("estimator.exact: true takes the plant's values, which a log has only "
                          "from a scenario file: give --scenario-file F (its hexarotor and aero "
                          "sections), or the believed fields themselves")
    try:
        validate_estimator_params(s.estimator)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    return believed_model(s)


def _check_wind_noise_samples(s: Scenario) -> None:
    """The thesis wind's noise samples are precomputed for the run: at most
    MAX_WIND_NOISE_SAMPLES of them (end time / wind.noise_period)."""
    from hexsep.physics.noise import MAX_WIND_NOISE_SAMPLES
    from hexsep.physics.trajectory import phase_start_times

    w = s.wind
    if not w.enabled or w.model == "airspeed":
        return
    end = s.duration if s.duration > 0 else float(phase_start_times(s.trajectory)[-1])
    if end / w.noise_period > MAX_WIND_NOISE_SAMPLES:
        raise ConfigError(
            f"wind.noise_period {w.noise_period:g} s needs {end / w.noise_period:.3g} noise "
            f"samples over {end:g} s, more than the {MAX_WIND_NOISE_SAMPLES:g} the wind block "
            f"precomputes: use a noise_period >= {end / MAX_WIND_NOISE_SAMPLES:.3g} s")


def DumpScenario(s: Scenario) -> str:
    """The fully resolved scenario as YAML (every field, defaults included)."""
    return yaml_dump_typed(s, schema=Scenario)


def ScenarioHash(s: Scenario) -> str:
    """SHA-256 of the resolved scenario's YAML: equal hashes mean identical runs."""
    return hashlib.sha256(DumpScenario(s).encode()).hexdigest()


FEEDBACK_SOURCES = ("none", "raw", "separated", "truth")
"""Feedback of the force loop: none, the observer's force, the separator's F_inte_hat, the
contact sensor (the thesis's force-torque sensor)."""


def validate_force_control(s: Scenario) -> None:
    """Raises ConfigError naming the first out-of-range field of ``s.force_control``."""
    f = s.force_control
    if f.feedback not in FEEDBACK_SOURCES:
        raise ConfigError(f"force_control.feedback must be one of {', '.join(FEEDBACK_SOURCES)}, "
                          f"got {f.feedback!r}")
    positive = {"bandwidth": "rad/s", "period": "s", "max_force": "N", "max_offset": "m",
                "loss_threshold": "N", "loss_time": "s"}
    for name, unit in positive.items():
        value = getattr(f, name)
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"force_control.{name} must be > 0 [{unit}], got {value}")
    if not (math.isfinite(f.min_force) and 0.0 <= f.min_force < f.setpoint):
        raise ConfigError(f"force_control.min_force must lie in [0, setpoint = {f.setpoint}) "
                          f"[N], got {f.min_force}")
    if not (math.isfinite(f.ramp_duration) and f.ramp_duration >= 0):
        raise ConfigError(f"force_control.ramp_duration must be >= 0 [s], got {f.ramp_duration}")
    if f.bandwidth * f.period >= 1.0:
        raise ConfigError(
            f"force_control.bandwidth * period must be < 1 for a monotone discrete loop, got "
            f"{f.bandwidth} rad/s * {f.period} s = {f.bandwidth * f.period:.3g}")
    observer_gain = min(s.observer.gain[3:])
    if f.feedback == "raw" and f.bandwidth >= observer_gain:
        raise ConfigError(
            f"force_control.bandwidth must be below the observer's force gain "
            f"({observer_gain} 1/s) with raw feedback, got {f.bandwidth} rad/s")
    if f.feedback != "none" and not s.controller.stiffness_translation[1] > 0:
        raise ConfigError("force_control needs controller.stiffness_translation[1] > 0 [N/m]: "
                          "the loop moves the set point along y")
    if len(f.step_times) != len(f.step_forces):
        raise ConfigError(f"force_control.step_times ({len(f.step_times)} values) and "
                          f"step_forces ({len(f.step_forces)} values) must have equal lengths")
    if any(not math.isfinite(t) for t in f.step_times) or list(f.step_times) != sorted(
            set(f.step_times)):
        raise ConfigError(f"force_control.step_times must be finite and strictly increasing, "
                          f"got {f.step_times}")
    for name, value in [("setpoint", f.setpoint), *(
            (f"step_forces[{i}]", v) for i, v in enumerate(f.step_forces))]:
        if not (math.isfinite(value) and 0.0 < value <= f.max_force):
            raise ConfigError(f"force_control.{name} must lie in (0, max_force = "
                              f"{f.max_force}] N, got {value}")
    t = s.trajectory
    ramp_end = t.takeoff_duration + t.hover_duration + t.approach_duration + f.ramp_duration
    if f.step_times and f.step_times[0] < ramp_end:
        raise ConfigError(f"force_control.step_times must start after the ramp ends "
                          f"(sinus 1 start + ramp_duration = {ramp_end} s), got {f.step_times}")
    nominal = s.controller.stiffness_translation[1] * s.trajectory.push_depth
    if f.feedback != "none" and nominal > f.max_force:
        raise ConfigError(
            f"force_control: the impedance's own push stiffness_translation[1] * push_depth = "
            f"{nominal:.3g} N exceeds max_force = {f.max_force} N")


TRAJECTORY_KINDS = ("thesis", "experiment")

MAX_PATTERN_AMPLITUDE = 1.0
"""[m] largest peak offset of the identification pattern along one axis (a short manoeuvre
about the hover point)."""

MAX_PATTERN_SPEED = 2.0
"""[m/s] largest peak set-point speed of the identification pattern (the wind it is meant to
vary is 1.9 m/s in the airspeed scenarios; the impedance lags and overshoots faster ones)."""

MAX_PATTERN_PERIODS = 20
"""[-] most periods of the identification pattern."""


def validate_ident_pattern(s: Scenario) -> None:
    """Raises ConfigError naming the first out-of-range field of ``trajectory.ident_pattern``:
    its own fields always; its ties to the trajectory (inside the hover, clear of the wall
    and the ground, the thesis kind) when it is enabled."""
    t = s.trajectory
    p = t.ident_pattern
    name = "trajectory.ident_pattern"
    if len(p.amplitude) != 3 or not all(
            math.isfinite(a) and abs(a) <= MAX_PATTERN_AMPLITUDE for a in p.amplitude):
        raise ConfigError(f"{name}.amplitude {p.amplitude}: allowed: 3 numbers [m] (x, y, z in "
                          f"W), each within +-{MAX_PATTERN_AMPLITUDE:g} m")
    if not (math.isfinite(p.frequency) and p.frequency > 0):
        raise ConfigError(f"{name}.frequency {p.frequency} Hz: allowed: a finite number > 0 Hz")
    if not 1 <= p.periods <= MAX_PATTERN_PERIODS:
        raise ConfigError(f"{name}.periods {p.periods}: allowed: whole periods, 1 to "
                          f"{MAX_PATTERN_PERIODS}")
    for field_name in ("start", "settle"):
        value = getattr(p, field_name)
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"{name}.{field_name} {value} s: allowed: a finite number >= 0 s")
    from hexsep.physics.trajectory import PATTERN_PEAK_SPEED, phase_start_times

    rate = 2 * math.pi * PATTERN_PEAK_SPEED  # peak speed per (frequency * |amplitude|)
    speed = rate * p.frequency * math.hypot(*p.amplitude)
    if speed > MAX_PATTERN_SPEED:
        raise ConfigError(
            f"{name}: peak speed {speed:.3g} m/s (frequency {p.frequency:g} Hz, amplitude "
            f"{p.amplitude} m) is above the {MAX_PATTERN_SPEED:g} m/s allowed; allowed: "
            f"frequency * |amplitude| <= {MAX_PATTERN_SPEED / rate:.3g} m/s")
    if not p.enabled:
        return
    if t.kind != "thesis":
        raise ConfigError(f"{name}.enabled true with trajectory.kind {t.kind!r}: allowed only "
                          "with kind 'thesis' (the experiment path is flown in clicks)")
    end = p.start + p.periods / p.frequency + p.settle
    if end > t.hover_duration:
        raise ConfigError(
            f"{name}: start {p.start:g} s + periods / frequency {p.periods / p.frequency:g} s + "
            f"settle {p.settle:g} s = {end:g} s does not fit in the hover; allowed: at most "
            f"trajectory.hover_duration = {t.hover_duration:g} s")
    if abs(p.amplitude[1]) > 0.5 * t.hover_gap:
        raise ConfigError(
            f"{name}.amplitude[1] {p.amplitude[1]:g} m (along the wall normal): allowed: "
            f"|amplitude[1]| <= hover_gap / 2 = {0.5 * t.hover_gap:g} m, so that the tip, "
            "which overshoots the set point, stays clear of the wall")
    if abs(p.amplitude[2]) > 0.5 * t.hover_height:
        raise ConfigError(
            f"{name}.amplitude[2] {p.amplitude[2]:g} m (vertical): allowed: |amplitude[2]| <= "
            f"hover_height / 2 = {0.5 * t.hover_height:g} m, clear of the ground")
    sp = s.separation
    window = float(phase_start_times(t)[1]) + end
    if sp.trigger == "scheduled" and sp.scheduled_time <= window:
        raise ConfigError(
            f"separation.scheduled_time {sp.scheduled_time:g} s is not after the start of the "
            f"hover window, {window:g} s (after {name} and its settle): the hover baseline "
            f"would have no sample; allowed: > {window:g} s")


def hover_body_point(s: Scenario) -> list[float]:
    """[m] in W: where the body's origin hovers (the tip E at hover_gap from the wall)."""
    t = s.trajectory
    return [0.0, s.wall.position_y - t.hover_gap - float(s.hexarotor.p_BE[1]), t.hover_height]


def validate_experiment(s: Scenario) -> None:
    """Raises ConfigError naming the first out-of-range field of the experiments' models:
    the fan, the wall's air, the inner loop and the experiment path."""
    t = s.trajectory
    if t.kind not in TRAJECTORY_KINDS:
        raise ConfigError(f"trajectory.kind must be one of {', '.join(TRAJECTORY_KINDS)}, "
                          f"got {t.kind!r}")
    for name, unit in [("gui_step", "m"), ("gui_interval", "s"), ("slide_step", "m")]:
        value = getattr(t, name)
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"trajectory.{name} must be > 0 [{unit}], got {value}")
    if not (math.isfinite(t.slide_amplitude) and t.slide_amplitude >= 0):
        raise ConfigError(f"trajectory.slide_amplitude must be >= 0 [m], got {t.slide_amplitude}")
    validate_fan(s.fan, wall_y=s.wall.position_y, hover_point=hover_body_point(s))
    validate_wall_air(s.wall_air, rotor_radius=s.aero.rotor_radius)
    validate_inner_loop(s.inner_loop, period=s.controller.period)
    if (s.fan.enabled or s.wall_air.enabled) and s.wind.enabled and s.wind.model != "airspeed":
        raise ConfigError(
            "fan and wall_air push through the airspeed aerodynamics: with them, wind.model "
            f"must be 'airspeed' (or wind.enabled false), got {s.wind.model!r}")
