"""Scenarios: loading, overrides and bad input refused before simulating."""

import pytest

from hexsep.errors import ConfigError
from hexsep.scenario import LoadScenario, ScenarioHash, ScenarioNames


def test_named_scenarios_exist():
    names = ScenarioNames()
    for name in ["no_disturbance", "wind_45", "model_error", "model_error_wind_90"]:
        assert name in names
    assert [f"wind_{a}" in names for a in range(0, 91, 15)] == [True] * 7


def test_loaded_values_and_overrides():
    s = LoadScenario("wind_45", overrides=["{wind: {angle_deg: 30}}", "{seed: 9}"])
    assert s.name == "wind_45" and s.wind.enabled and s.wind.angle_deg == 30 and s.seed == 9
    assert LoadScenario("model_error").controller_tilt_deg == 47.0
    assert LoadScenario("no_disturbance").controller_tilt_deg == 45.0


def test_hash_changes_with_configuration():
    assert ScenarioHash(LoadScenario("wind_45")) == ScenarioHash(LoadScenario("wind_45"))
    assert ScenarioHash(LoadScenario("wind_45")) != ScenarioHash(
        LoadScenario("wind_45", overrides=["{seed: 1}"]))


@pytest.mark.parametrize("override, field", [
    ("{no_such_key: 1}", "no_such_key"),
    ("{wind: {gustiness: 3}}", "gustiness"),  # wind.speed is the field now
    ("{hexarotor: {mass: -1.0}}", "hexarotor.mass"),
    ("{hexarotor: {inertia: [0.05, -0.05, 0.09]}}", "hexarotor.inertia"),
    ("{hexarotor: {tilt_deg: 0.0}}", "hexarotor.tilt_deg"),
    ("{hexarotor: {tilt_deg: 95.0}}", "hexarotor.tilt_deg"),
    ("{model_tilt_deg: 90.0}", "model_tilt_deg"),
    ("{hexarotor: {arm_length: 1.0e-13, moment_ratio: 1.0e-30}}", "singular"),
    ("{duration: -1.0}", "duration"),
    ("{plant: {time_step: 0.0}}", "plant.time_step"),
    ("{controller: {period: -0.001}}", "controller.period"),
    ("{separation: {trigger: sometimes}}", "separation.trigger"),
    ("{separation: {method: magic}}", "separation.method"),
    ("{wall: {stiffness: 0.0}}", "wall.stiffness"),
])
def test_bad_input_is_refused_naming_the_field(override, field):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        LoadScenario("wind_45", overrides=[override])


def test_unknown_scenario_and_missing_file():
    with pytest.raises(ConfigError, match="unknown scenario 'nope'"):
        LoadScenario("nope")
    with pytest.raises(ConfigError, match="does not exist"):
        LoadScenario(filename="/no/such/file.yaml")


ON = "enabled: true, "


@pytest.mark.parametrize("pattern, message", [
    ("{frequency: 0.0}", r"ident_pattern\.frequency 0\.0 Hz: allowed: a finite number > 0"),
    ("{frequency: -0.2}", r"ident_pattern\.frequency -0\.2 Hz"),
    ("{frequency: .inf}", r"ident_pattern\.frequency must be a finite number"),
    ("{amplitude: [0.3, 0.0]}", r"ident_pattern\.amplitude \[0\.3, 0\.0\]: allowed: 3 numbers"),
    ("{amplitude: [1.5, 0.0, 0.0]}", r"ident_pattern\.amplitude .*within \+-1 m"),
    ("{periods: 0}", r"ident_pattern\.periods 0: allowed: whole periods, 1 to 20"),
    ("{periods: 1.5}", r"ident_pattern\.periods must be an integer"),
    ("{start: -1.0}", r"ident_pattern\.start -1\.0 s: allowed: a finite number >= 0"),
    ("{settle: -0.5}", r"ident_pattern\.settle -0\.5 s"),
    ("{frequency: 1.0}", r"ident_pattern: peak speed 6\.49 m/s .* above the 2 m/s allowed"),
    # the ties to the trajectory, checked when the pattern is flown
    (f"{{{ON}periods: 2}}", r"ident_pattern: start 1 s \+ periods / frequency 10 s \+ settle "
                            r"1 s = 12 s does not fit in the hover; allowed: at most "
                            r"trajectory\.hover_duration = 10 s"),
    (f"{{{ON}amplitude: [0.0, 0.15, 0.0]}}", r"ident_pattern\.amplitude\[1\] 0\.15 m \(along "
                                             r"the wall normal\): allowed: \|amplitude\[1\]\| "
                                             r"<= hover_gap / 2 = 0\.1 m"),
    (f"{{{ON}amplitude: [0.0, 0.0, 0.6]}}", r"ident_pattern\.amplitude\[2\] 0\.6 m \(vertical\)"
                                            r": allowed: \|amplitude\[2\]\| <= hover_height / 2"),
    (f"{{{ON}start: 3.0}}}}, separation: {{trigger: scheduled, scheduled_time: 12.0",
     r"separation\.scheduled_time 12 s is not after the start of the hover window, 17 s "
     r"\(after trajectory\.ident_pattern and its settle\).*allowed: > 17 s"),
])
def test_bad_identification_pattern_is_refused_in_one_line(pattern, message):
    with pytest.raises(ConfigError, match=message) as refused:
        LoadScenario("gust_45", overrides=[f"{{trajectory: {{ident_pattern: {pattern}}}}}"])
    assert "\n" not in str(refused.value)


def test_identification_pattern_on_the_experiment_path_is_refused():
    with pytest.raises(ConfigError, match=r"ident_pattern\.enabled true with trajectory\.kind "
                                          r"'experiment': allowed only with kind 'thesis'"):
        LoadScenario("exp1", overrides=["{trajectory: {ident_pattern: {enabled: true}}}"])


def test_identification_pattern_is_off_by_default_and_on_in_gust_45_ident():
    from hexsep.separation.phases import phase_config

    assert not LoadScenario("gust_45").trajectory.ident_pattern.enabled
    assert phase_config(LoadScenario("gust_45")).hover_start == 8.0
    s = LoadScenario("gust_45_ident")
    assert s.trajectory.ident_pattern.enabled
    # the hover window starts after the pattern (8 + 1 + 5 s) and its settle (1 s)
    assert phase_config(s).hover_start == pytest.approx(15.0)


def test_a_disabled_pattern_has_its_own_fields_checked_but_not_its_ties():
    # 5 periods at 0.2 Hz (25 s) do not fit in the 10 s hover, and exp1 is an experiment
    # path: both load while the pattern is off, and are refused once it is on (above)
    assert LoadScenario("gust_45", overrides=["{trajectory: {ident_pattern: {periods: 5}}}"])
    assert LoadScenario("exp1", overrides=["{trajectory: {ident_pattern: {periods: 5}}}"])
    with pytest.raises(ConfigError, match=r"ident_pattern\.frequency"):
        LoadScenario("exp1", overrides=["{trajectory: {ident_pattern: {frequency: 0.0}}}"])


def test_gust_45_ident_is_gust_45_with_the_pattern_on():
    from hexsep.scenario import DumpScenario

    ident = LoadScenario("gust_45_ident")
    plain = LoadScenario("gust_45", overrides=["{trajectory: {ident_pattern: {enabled: true}}}"])
    ident.name, ident.description = plain.name, plain.description
    assert DumpScenario(ident) == DumpScenario(plain)
