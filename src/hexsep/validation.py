"""Checks that refuse a scenario before anything is built, one ConfigError line each.

Two kinds, both called by :mod:`hexsep.scenario`:

- :func:`check_yaml_document`: a YAML document (a scenario file or a ``--set`` snippet)
  parsed with Drake's own loader and walked against the ``Scenario`` schema, so a value of
  the wrong type is refused naming its field (``wind.angle_deg must be a number, got
  'abc'``) instead of ending in a ValueError or AssertionError inside the loader.
- :func:`check_runnable`: values that pass the per-field range checks but cannot run: a NaN
  or inf in any float field, rotor speed limits that cannot hold hover, a tip that starts inside the wall, a control
  period that is not a whole number of plant steps, a seed FastICA refuses, and a wall whose
  Kelvin-Voigt mapping the tip pad cannot reach.

Every message names the field, the value and what is allowed.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import math
import types
import typing

import numpy as np

from hexsep.errors import ConfigError

SEED_MAX = 2**32 - 1
"""Largest seed: FastICA's ``random_state`` goes to ``numpy.random.RandomState``, which
takes integers in [0, 2**32 - 1]."""


# YAML against the schema -----------------------------------------------------------------
def _schema_fields(schema) -> dict[str, object] | None:
    """{field name: type} of a dataclass or a Drake config struct (``__fields__``), or None."""
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints.get(f.name, f.type) for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if isinstance(fields, tuple) and all(hasattr(f, "name") for f in fields):
        return {f.name: f.type for f in fields}
    return None


def _describe(kind) -> str:
    if kind is float:
        return "a number"
    if kind is int:
        return "an integer"
    if kind is bool:
        return "true or false"
    if kind is str:
        return "a string"
    origin = typing.get_origin(kind)
    if origin in (list, collections.abc.Sequence):
        (item,) = typing.get_args(kind) or (object,)
        return f"a list of {_describe(item).removeprefix('a ').removeprefix('an ')}s"
    if _schema_fields(kind) is not None:
        return "a mapping of fields"
    return str(kind)


def _scalar_ok(value, kind) -> bool:
    """Whether Drake's yaml_load_typed converts ``value`` into ``kind`` (its own rules)."""
    if type(value) is kind:
        return True
    if kind is float and type(value) is int:
        return True
    if kind is int and type(value) is float:
        return value.is_integer()
    if kind in (float, int) and type(value) is str:
        try:
            kind(value)
        except ValueError:
            return False
        return True
    if kind is bool and type(value) is str:
        return value in ("true", "false")
    return False


def _check_value(value, kind, path: str, what: str) -> None:
    fields = _schema_fields(kind)
    if fields is not None:
        if not isinstance(value, collections.abc.Mapping):
            raise ConfigError(f"{what}: {path or 'the document'} must be a mapping of fields "
                              f"like '{{wind: {{angle_deg: 30}}}}', got {value!r}")
        for key, item in value.items():
            name = f"{path}.{key}" if path else str(key)
            if key not in fields:
                raise ConfigError(f"{what}: unknown key {name!r}; allowed here: "
                                  f"{', '.join(fields)}")
            _check_value(item, fields[key], name, what)
        return
    origin = typing.get_origin(kind)
    if origin in (list, collections.abc.Sequence):
        if not isinstance(value, list):
            raise ConfigError(f"{what}: {path} must be {_describe(kind)}, got {value!r}")
        (item_kind,) = typing.get_args(kind) or (object,)
        for i, item in enumerate(value):
            _check_value(item, item_kind, f"{path}[{i}]", what)
        return
    if origin in (typing.Union, types.UnionType) or kind is object:
        return  # not in the Scenario schema today; Drake's loader judges it
    if not _scalar_ok(value, kind):
        raise ConfigError(f"{what}: {path} must be {_describe(kind)}, got {value!r}")


YAML_MAX_VALUES = 100_000
"""Most values a YAML document may hold once its aliases are expanded (a scenario has a few
hundred): more is an alias bomb ("billion laughs"), refused before anything expands it."""

YAML_MAX_DEPTH = 20
"""Deepest nesting of a YAML document (a scenario nests 4 levels)."""

YAML_MAX_CHARS = 1_000_000
"""Longest YAML text accepted (a scenario file is a few kB)."""


def check_yaml_structure(text: str, what: str) -> None:
    """Raises ConfigError (one line) for a YAML document hexsep will not expand or trust:
    longer than :data:`YAML_MAX_CHARS`, aliases expanding to more than
    :data:`YAML_MAX_VALUES` values, nesting deeper than :data:`YAML_MAX_DEPTH`, a key that is
    not a plain string, or a key given twice in one mapping (YAML keeps the last one silently).

    Works on the composed node graph, sizes memoised per node, so a bomb costs its text's
    length, never its expansion.
    """
    import yaml

    if text is None:
        return
    if len(text) > YAML_MAX_CHARS:
        raise ConfigError(f"{what}: {len(text)} characters of YAML; at most {YAML_MAX_CHARS} "
                          "are read")
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except RecursionError:
        raise ConfigError(f"{what}: YAML nested too deeply; at most {YAML_MAX_DEPTH} levels "
                          "are allowed") from None
    except yaml.YAMLError:
        return  # the loader below reports where it does not parse
    if node is None:
        return
    sizes: dict[int, tuple[int, int]] = {}
    str_tag = "tag:yaml.org,2002:str"

    def walk(n, path: str) -> tuple[int, int]:
        """(expanded values, depth) of node ``n``."""
        key = id(n)
        if key in sizes:
            return sizes[key]
        sizes[key] = (YAML_MAX_VALUES + 1, YAML_MAX_DEPTH + 1)  # a cycle counts as too big
        if isinstance(n, yaml.MappingNode):
            seen = set()
            total, depth = 1, 0
            for k, v in n.value:
                if not isinstance(k, yaml.ScalarNode) or k.tag != str_tag:
                    shown = k.value if isinstance(k, yaml.ScalarNode) else "a " + type(
                        k).__name__.removesuffix("Node").lower()
                    raise ConfigError(f"{what}: key {shown!r}{' in ' + path if path else ''} "
                                      "must be a name (a plain string)")
                if k.value in seen:
                    raise ConfigError(f"{what}: key {(path + '.' if path else '') + k.value!r} "
                                      "is given twice; each key may appear once")
                seen.add(k.value)
                size, d = walk(v, f"{path}.{k.value}" if path else k.value)
                total, depth = total + size, max(depth, d)
                if total > YAML_MAX_VALUES:
                    break
            result = (total, depth + 1)
        elif isinstance(n, yaml.SequenceNode):
            total, depth = 1, 0
            for i, v in enumerate(n.value):
                size, d = walk(v, f"{path}[{i}]")
                total, depth = total + size, max(depth, d)
                if total > YAML_MAX_VALUES:
                    break
            result = (total, depth + 1)
        else:
            result = (1, 0)
        sizes[key] = result
        return result

    try:
        total, depth = walk(node, "")
    except RecursionError:
        depth, total = YAML_MAX_DEPTH + 1, 0
    if total > YAML_MAX_VALUES:
        raise ConfigError(f"{what}: the YAML's aliases expand to more than {YAML_MAX_VALUES} "
                          "values; write the values out (a scenario has a few hundred)")
    if depth > YAML_MAX_DEPTH:
        raise ConfigError(f"{what}: YAML nested {depth if depth <= 10_000 else 'too many'} "
                          f"levels deep; at most {YAML_MAX_DEPTH} are allowed")


def check_yaml_document(text: str, schema, what: str) -> None:
    """Raises ConfigError (one line) if ``text`` is not YAML or does not fit ``schema``.

    ``text`` is parsed with Drake's loader (``yaml_load_data``, the one ``yaml_load_typed``
    uses); ``what`` ("override '...'", "scenario file F") starts the message.
    """
    import yaml
    from pydrake.common.yaml import yaml_load_data

    check_yaml_structure(text, what)
    try:
        data = yaml_load_data(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ConfigError(f"{what}: not valid YAML{where}: {problem}; write a mapping like "
                          "'{wind: {angle_deg: 30}}'") from None
    if data is None:
        raise ConfigError(f"{what}: empty; write a mapping like '{{wind: {{angle_deg: 30}}}}'")
    _check_value(data, schema, "", what)


# Values that cannot run ----------------------------------------------------------------------
def non_finite_fields(obj, prefix: str = "") -> list[tuple[str, float]]:
    """(dotted field name, value) of every NaN or inf float in ``obj`` and its sub-configs."""
    fields = _schema_fields(type(obj))
    if fields is None:
        return []
    found = []
    for name in fields:
        value = getattr(obj, name)
        path = f"{prefix}{name}"
        if isinstance(value, float) and not math.isfinite(value):
            found.append((path, value))
        elif isinstance(value, list):
            found.extend((f"{path}[{i}]", v) for i, v in enumerate(value)
                         if isinstance(v, float) and not math.isfinite(v))
        elif _schema_fields(type(value)) is not None:
            found.extend(non_finite_fields(value, f"{path}."))
    return found


def check_finite(scenario) -> None:
    """Raises ConfigError naming the first float field of ``scenario`` that is NaN or inf."""
    bad = non_finite_fields(scenario)
    if bad:
        name, value = bad[0]
        raise ConfigError(f"{name} must be a finite number, got {value}")


def contact_approximations() -> list[str]:
    """The ``discrete_contact_approximation`` names the installed Drake accepts, sorted.

    Read from Drake's ``DiscreteContactApproximation`` enum (``kTamsi`` -> ``tamsi``), so a
    Drake that drops one (TAMSI after 1.51) drops it here too.
    """
    from pydrake.multibody.plant import DiscreteContactApproximation

    return sorted(name[1:].lower() for name in DiscreteContactApproximation.__members__)


def drake_version() -> str:
    """The installed Drake's version string (package metadata), or "" if unknown."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("drake")
    except PackageNotFoundError:
        return ""


def has_tamsi() -> bool:
    """True when the installed Drake still has the TAMSI contact solver."""
    return "tamsi" in contact_approximations()


def _documented_strings(config_type) -> dict[str, list[str]]:
    """{field: valid strings} of a Drake config struct, read from its fields' docstrings."""
    import re

    found = {}
    for name in _schema_fields(config_type) or {}:
        doc = getattr(getattr(config_type, name, None), "__doc__", None) or ""
        _, _, tail = doc.partition("Valid strings are:")
        if tail:
            found[name] = re.findall(r'-\s*"([^"]*)"', tail.split("\n\n")[0])
    return {name: values for name, values in found.items() if values}


def check_plant_config(config, prefix: str = "plant", available: list[str] | None = None
                       ) -> None:
    """Raises ConfigError naming ``plant.<field>`` if the installed Drake cannot build ``config``.

    The one check of a ``MultibodyPlantConfig``: a discrete plant (time_step > 0) whose
    contact approximation is among ``available`` (default :func:`contact_approximations`),
    string fields among those Drake documents, and then the whole config applied to a
    throwaway plant, so any other value Drake refuses is refused here, before the closed loop
    is built.
    """
    from pydrake.multibody.plant import ApplyMultibodyPlantConfig, MultibodyPlant

    if not (math.isfinite(config.time_step) and config.time_step > 0):
        raise ConfigError(f"{prefix}.time_step must be > 0 [s], got {config.time_step}")
    available = contact_approximations() if available is None else available
    approximation = config.discrete_contact_approximation
    if approximation not in available:
        drake = drake_version() or "the installed version"
        raise ConfigError(
            f"{prefix}.discrete_contact_approximation {approximation!r} is not available in "
            f"Drake {drake}; allowed here: {', '.join(repr(a) for a in available)}")
    for name, allowed in _documented_strings(type(config)).items():
        value = getattr(config, name)
        if name != "discrete_contact_approximation" and value not in allowed:
            raise ConfigError(f"{prefix}.{name} {value!r} is not accepted by Drake; allowed: "
                              f"{', '.join(allowed)}")
    try:
        ApplyMultibodyPlantConfig(config, MultibodyPlant(config.time_step))
    except RuntimeError as e:
        raise ConfigError(f"{prefix}: Drake refuses this plant configuration: "
                          f"{' '.join(str(e).split())}") from None


def check_hover_feasible(hexarotor, prefix: str = "hexarotor") -> None:
    """Raises ConfigError if the rotor speed limits exclude the hover speeds."""
    from hexsep.physics.allocation import hover_rotor_speeds

    speeds = np.abs(hover_rotor_speeds(hexarotor))
    high, low = float(speeds.max()), float(speeds.min())
    if hexarotor.rotor_speed_max <= high:
        raise ConfigError(
            f"{prefix}.rotor_speed_max {hexarotor.rotor_speed_max:g} rad/s is below the hover "
            f"speed {high:.1f} rad/s: the rotors cannot hold the {hexarotor.mass:g} kg body "
            f"up; allowed: > {high:.1f} rad/s")
    if hexarotor.rotor_speed_min >= low:
        raise ConfigError(
            f"{prefix}.rotor_speed_min {hexarotor.rotor_speed_min:g} rad/s is above the hover "
            f"speed {low:.1f} rad/s: the body cannot hover; allowed: < {low:.1f} rad/s")


def check_tip_outside_wall(hexarotor, wall) -> None:
    """Raises ConfigError if the tip E starts inside the wall (the body starts at the origin)."""
    tip_y = float(hexarotor.p_BE[1])
    if not wall.position_y > tip_y:
        raise ConfigError(
            f"wall.position_y {wall.position_y:g} m puts the tip inside the wall at the start "
            f"(the body starts at the origin, the tip at y = {tip_y:g} m); allowed: > "
            f"{tip_y:g} m")


def check_whole_steps(period: float, time_step: float) -> None:
    """Raises ConfigError unless the controller period and the plant step are commensurate.

    Either the period is a whole number of plant steps (k >= 1 plant steps per update), or the
    plant step a whole number of periods (the default: two 2.5 ms updates per 5 ms plant step,
    docs/performance.md); anything else drifts the two clocks against each other.
    """
    def whole(ratio: float) -> bool:
        steps = round(ratio)
        return steps >= 1 and abs(ratio - steps) <= 1e-9 * max(ratio, 1.0)

    if whole(period / time_step) or whole(time_step / period):
        return
    ratio = period / time_step
    nearest = max(round(ratio), 1) * time_step
    raise ConfigError(
        f"controller.period {period:g} s is not a whole multiple of plant.time_step "
        f"{time_step:g} s ({ratio:.4g} steps) nor a whole fraction of it; allowed: k * "
        f"{time_step:g} s or {time_step:g} s / k for an integer k >= 1, e.g. {nearest:g} s")


def check_seed(seed: int) -> None:
    """Raises ConfigError unless FastICA (numpy's RandomState) and Philox accept ``seed``."""
    ok = isinstance(seed, int) and 0 <= seed <= SEED_MAX
    if ok:
        try:
            np.random.RandomState(seed)
            np.random.Philox(key=seed)
        except (ValueError, TypeError, OverflowError):
            ok = False
    if not ok:
        raise ConfigError(f"seed must be an integer in [0, {SEED_MAX}] (FastICA's "
                          f"random_state), got {seed!r}")


def check_wall_mapping(wall, hexarotor, prefix: str = "wall") -> None:
    """Raises ConfigError if the pad cannot reach the tangent stiffness K at the nominal push.

    The mapping (``systems/wall.py``) needs the depth delta_0 where F_n / k = F_0 / K; on the
    pad (delta up to half its thickness or width) F_n / k is at most its value at that bound,
    so K must be at least F_0 divided by it.
    """
    from hexsep.physics.contact import largest_force_over_stiffness

    limit = largest_force_over_stiffness(width=hexarotor.tip_pad_width,
                                         thickness=hexarotor.tip_pad_thickness)
    if wall.nominal_force / wall.stiffness >= limit:
        k_min = wall.nominal_force / limit
        raise ConfigError(
            f"{prefix}.stiffness {wall.stiffness:g} N/m is too soft for the tip pad "
            f"({hexarotor.tip_pad_width * 100:g} cm wide, "
            f"{hexarotor.tip_pad_thickness * 100:g} cm thick): it cannot reach the push "
            f"{prefix}.nominal_force {wall.nominal_force:g} N with that tangent stiffness "
            f"inside its depth; allowed: > {k_min:.1f} N/m for this push (or a lower "
            f"nominal_force, a thicker pad)")


MAX_DURATION = 3600.0
"""[s] longest simulated run (an hour: 60 times the thesis's trajectory)."""

MAX_PLANT_STEP = 0.01
"""[s] coarsest plant time step: 10 ms (the default is 5 ms; a coarser step cannot resolve
the 400 Hz controller or the contact)."""

MAX_SAMPLE_PERIOD = 1.0
"""[s] slowest separation period (the thesis's is 50 ms)."""

MAX_FRICTION = 2.0
"""Largest friction coefficient of the wall (rubber on concrete is about 1)."""

MAX_HOVER_HEIGHT = 50.0
"""[m] highest hover (the run counts as diverged at 100 m from the origin)."""

NAME_PATTERN = r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}"
"""A scenario name: a plain file name (it names the result folder), no path."""


def check_name(name: str, what: str = "name") -> None:
    """Raises ConfigError unless ``name`` is a plain name (results/<name> stays in results/)."""
    import re

    if not (isinstance(name, str) and re.fullmatch(NAME_PATTERN, name) and ".." not in name):
        raise ConfigError(f"{what} {name!r} is not a plain name; allowed: letters, digits, "
                          "'_', '-', '.', starting with a letter or digit, no '/' or '..'")


def check_bounds(s) -> None:
    """Raises ConfigError for a value beyond what makes physical or practical sense."""
    check_name(s.name, "name")
    if s.duration > MAX_DURATION:
        raise ConfigError(f"duration {s.duration:g} s is longer than the {MAX_DURATION:g} s "
                          f"allowed; allowed: 0 (the whole trajectory) to {MAX_DURATION:g} s")
    if s.plant.time_step > MAX_PLANT_STEP:
        raise ConfigError(f"plant.time_step {s.plant.time_step:g} s is coarser than the "
                          f"{MAX_PLANT_STEP:g} s allowed; allowed: (0, {MAX_PLANT_STEP:g}] s")
    sp, period = s.separation.sample_period, s.controller.period
    if not period - 1e-12 <= sp <= MAX_SAMPLE_PERIOD:
        raise ConfigError(f"separation.sample_period {sp:g} s: the separator samples the "
                          f"observer at most once per controller.period; allowed: "
                          f"{period:g} to {MAX_SAMPLE_PERIOD:g} s")
    angles = [("wind.angle_deg", s.wind.angle_deg)] + [
        (f"wind.schedule[{k}].angle_deg", c.angle_deg) for k, c in enumerate(s.wind.schedule)]
    for name, angle in angles:
        if not -360.0 <= angle <= 360.0:
            raise ConfigError(f"{name} {angle:g} deg: allowed: -360 to 360 deg")
    if s.wall.friction > MAX_FRICTION:
        raise ConfigError(f"wall.friction {s.wall.friction:g}: allowed: 0 to {MAX_FRICTION:g} "
                          "(a friction coefficient; rubber on concrete is about 1)")
    h = s.trajectory.hover_height
    if not 0.0 < h <= MAX_HOVER_HEIGHT:
        raise ConfigError(f"trajectory.hover_height {h:g} m: the tip must hover above the "
                          f"ground; allowed: (0, {MAX_HOVER_HEIGHT:g}] m")


MAX_EVENTS = 2_000_000
"""[-] most updates of one periodic block a run may need (end time / period): the 400 Hz
controller needs 26 800 for the thesis's 67 s and 1.44 million for the longest run allowed."""

MAX_CLICKS = 100_000
"""[-] most set-point clicks of the experiment path of one kind (approach steps, slide
targets, clicks while pushing); the experiments' paths have a few hundred."""


def run_end(s) -> float:
    """[s] the simulated end of ``s``: its duration, or the whole trajectory."""
    from hexsep.physics.trajectory import phase_start_times

    return s.duration if s.duration > 0 else float(phase_start_times(s.trajectory)[-1])


def check_event_counts(s) -> None:
    """Raises ConfigError for a rate or step that makes the run schedule more than
    :data:`MAX_EVENTS` updates or :data:`MAX_CLICKS` clicks of one kind (before: a
    ``trajectory.slide_step`` of 1e-9 m grew to GBs before running, a
    ``force_control.period`` of 1e-7 s ran 0.1 simulated s a minute)."""
    import math

    end = run_end(s)
    f, period = s.force_control, s.controller.period
    fastest = min(period, s.plant.time_step)
    if f.period < fastest - 1e-12:
        raise ConfigError(f"force_control.period {f.period:g} s: the force loop moves the "
                          f"controller's set point, and updates faster than both the "
                          f"controller and the plant step are never seen; allowed: >= "
                          f"{fastest:g} s "
                          f"(controller.period {period:g} s, plant.time_step "
                          f"{s.plant.time_step:g} s)")
    periodic = [("force_control.period", f.period), ("controller.period", period),
                ("fan.sample_period", s.fan.sample_period)]
    for name, value in periodic:
        if end / value > MAX_EVENTS:
            raise ConfigError(f"{name} {value:g} s needs {end / value:.3g} updates over the "
                              f"{end:g} s run, more than the {MAX_EVENTS} allowed; allowed: "
                              f">= {end / MAX_EVENTS:.3g} s (or a shorter duration)")
    t = s.trajectory
    clicks = [
        ("trajectory.gui_step", t.gui_step, "m",
         (t.hover_gap + t.push_depth) / t.gui_step, "approach steps (hover_gap + push_depth "
         "over it)", (t.hover_gap + t.push_depth) / MAX_CLICKS),
        ("trajectory.slide_step", t.slide_step, "m", 4 * t.slide_amplitude / t.slide_step,
         "slide targets (4 slide_amplitude over it)", 4 * t.slide_amplitude / MAX_CLICKS),
        ("trajectory.gui_interval", t.gui_interval, "s", end / t.gui_interval,
         "clicks over the run", end / MAX_CLICKS)]
    for name, value, unit, count, what, smallest in clicks:
        if math.ceil(count) > MAX_CLICKS:
            raise ConfigError(f"{name} {value:g} {unit} makes {count:.3g} {what}, more than "
                              f"the {MAX_CLICKS} allowed; allowed: >= {smallest:.3g} {unit}")


def earliest_interaction(s) -> float:
    """[s] the earliest time the separation's interaction phase (state 3) can start in ``s``:
    the hover window's start (or the scheduled trigger) plus the calibration window. A lower
    bound: with the contact trigger it starts at the contact, later."""
    from hexsep.separation.phases import phase_config

    c = phase_config(s)
    start = max(c.hover_start, c.scheduled_time) if c.trigger == "scheduled" else c.hover_start
    return start + c.calibration_samples * c.sample_period


def check_reaches_interaction(s, what: str) -> None:
    """Raises ConfigError when the run of ``s`` ends before its interaction phase can start
    (a study's figures are all over the interaction: none would exist)."""
    end, first = run_end(s), earliest_interaction(s)
    if end <= first - s.separation.sample_period:
        raise ConfigError(f"{what} {end:g} s ends before the interaction phase of {s.name} can "
                          f"start (at the earliest {first:g} s: the hover window plus the "
                          f"calibration); the study's figures are over the interaction; "
                          f"allowed: > {first:g} s, or none (the whole trajectory)")


def check_runnable(scenario) -> None:
    """Raises ConfigError for the first value of ``scenario`` that cannot run (see module)."""
    check_bounds(scenario)
    check_event_counts(scenario)
    check_seed(scenario.seed)
    check_whole_steps(scenario.controller.period, scenario.plant.time_step)
    check_hover_feasible(scenario.hexarotor)
    check_tip_outside_wall(scenario.hexarotor, scenario.wall)
    check_wall_mapping(scenario.wall, scenario.hexarotor)
