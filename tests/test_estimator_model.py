"""What the methods believe, apart from the plant: no method reads a plant parameter object,
the scenario's estimator section reaches every method, bad values are refused by name, the
free-flight identification recovers a known plant, and the telemetry noise does not repeat."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from mixtures import mixture_records, run_records  # noqa: E402 (tests/mixtures.py)

from hexsep.errors import ConfigError
from hexsep.separation import ESTIMATORS, make_estimator
from hexsep.separation.model import EstimatorParams
from hexsep.separation.phases import CALIBRATION, TAKEOFF
from hexsep.separation.stream import make_record

SEPARATION = Path(__file__).resolve().parents[1] / "src" / "hexsep" / "separation"
PLANT_NAMES = {"HexarotorParams", "AeroParams", "WallParams", "WindParams", "TetherParams",
               "Scenario", "LoadScenario"}
PLANT_MODULES = ("hexsep.params", "hexsep.scenario", "hexsep.systems", "hexsep.diagram")


@pytest.mark.parametrize("path", sorted(SEPARATION.glob("*.py")), ids=lambda p: p.name)
def test_no_separation_module_reads_a_plant_parameter_object(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            assert not node.module.startswith(PLANT_MODULES), (path.name, node.module)
            assert not {a.name for a in node.names} & PLANT_NAMES, (path.name, node.module)
        if isinstance(node, ast.Import):
            assert not any(a.name.startswith(PLANT_MODULES) for a in node.names), path.name
        if isinstance(node, ast.Name):
            assert node.id not in PLANT_NAMES, (path.name, node.id, node.lineno)


@pytest.mark.parametrize("method", sorted(ESTIMATORS))
def test_every_estimator_runs_with_the_plant_parameter_objects_unbuildable(method,
                                                                           monkeypatch):
    """At run time too: building a plant parameter object raises, every method still runs."""
    import hexsep.params as params

    def refuse(self, *args, **kwargs):
        raise AssertionError(f"an estimator built {type(self).__name__}")

    for name in ("HexarotorParams", "AeroParams"):
        monkeypatch.setattr(getattr(params, name), "__init__", refuse)
    records, _ = mixture_records()
    state, inte, _ = run_records(method, records, model=EstimatorParams())
    assert state.failures == 0 or method in ("aero_model", "aero_ident")  # no power here
    assert np.all(np.isfinite(inte))


# The estimator section, never the plant, reaches the methods -------------------------------

# An estimator section that differs from the plant's default in every field a method uses
# (tilt_deg left 0: resolved to the design tilt, never the plant's).
ESTIMATOR = {"p_BE": [0.0, 0.6, 0.0], "p_BCp": [0.0, 0.05, 0.02], "arm_length": 0.28,
             "thrust_ratio": 1.1e-5, "moment_ratio": 1.7e-7, "air_density": 1.18,
             "drag_area": [0.018, 0.022, 0.035], "rotor_drag": 2.1e-4,
             "rotor_inflow_drag": 2.6e-4, "rotor_radius": 0.11, "induced_power_factor": 1.05,
             "power_offset": [0.5, 0.0, -0.5, 1.0, 0.0, 0.3], "power_noise": 0.4,
             "force_noise": 0.08, "mass": 2.4, "inertia": [0.06, 0.06, 0.11]}
# A plant that differs from both in every field it shares with the estimator section.
PLANT = ("{hexarotor: {rod_length: 0.45, tilt_deg: 43.0, mass: 2.6, inertia: [0.052, 0.05, "
         "0.092], arm_length: 0.31, thrust_ratio: 0.98e-5, moment_ratio: 1.55e-7}, "
         "aero: {air_density: 1.20, drag_area: [0.027, 0.026, 0.052], p_BCp: [0.0, 0.11, "
         "0.0], rotor_drag: 1.8e-4, rotor_inflow_drag: 3.5e-4, rotor_radius: 0.118, "
         "induced_power_factor: 1.12, power_offset: [1.0, -1.0, 2.0, 0.5, -1.5, 1.0], "
         "power_noise: 0.55}}")
# Each field a method uses, with the method whose output shows it and another value.
USED = [("p_BE", "lever_arm", [0.0, 0.55, 0.0]), ("p_BE", "kalman", [0.0, 0.55, 0.0]),
        ("p_BE", "aero_model", [0.0, 0.55, 0.0]), ("p_BE", "aero_ident", [0.0, 0.55, 0.0]),
        ("p_BCp", "lever_arm", [0.0, 0.1, 0.0]), ("p_BCp", "kalman", [0.0, 0.1, 0.0]),
        ("tilt_deg", "aero_model", 47.0), ("arm_length", "aero_model", 0.3),
        ("thrust_ratio", "aero_model", 1.0e-5), ("moment_ratio", "aero_model", 1.6e-7),
        ("air_density", "aero_model", 1.225), ("drag_area", "aero_model", [0.025, 0.025, 0.05]),
        ("rotor_drag", "aero_model", 1.85e-4), ("rotor_inflow_drag", "aero_model", 3.6e-4),
        ("rotor_radius", "aero_model", 0.116), ("induced_power_factor", "aero_model", 1.15),
        ("power_offset", "aero_model", [1.5, -1.0, 2.5, 0.5, -2.0, 1.0]),
        ("power_noise", "aero_model", 0.5), ("force_noise", "aero_ident", 1.0)]
UNUSED = ["mass", "inertia"]  # stated in the section, used by no method yet


def _section(**changes) -> str:
    import json

    return json.dumps({"estimator": {**ESTIMATOR, **changes}})


def turning_mixture():
    """A short wrench mixture (the contact at the 0.5 m tip) flown with a body rate and
    velocity, so that every rotor's airflow, hence every believed power and drag field,
    matters."""
    from dataclasses import replace

    records, _ = mixture_records(n_prio=120, n_cali=150, n_inte=80)
    return [replace(r, w_B=0.3 * np.array([np.sin(0.7 * r.t), np.cos(0.5 * r.t), 0.5]),
                    v_B=0.5 * np.array([np.sin(0.3 * r.t), 0.2, np.cos(0.4 * r.t)]),
                    rotor_power=r.rotor_power + 3.0 * np.sin(0.9 * r.t + np.arange(6)))
            for r in records]


def method_outputs(method, model):
    """Everything a method gives on records with a known answer (a turning wrench mixture;
    for aero_ident also free flight in a force wind, then one contact sample): its
    estimates and, for an identifying method, the identification report."""
    import json

    sets = [turning_mixture()]
    if method == "aero_ident":
        sets.append(free_flight_records(n=200, force_wind=0.5)[0])
    out = []
    for records in sets:
        state, inte, aero = run_records(method, records, model=model)
        ident = getattr(state.method, "ident", None) if state.method is not None else None
        out.append((inte, aero, json.dumps(ident, sort_keys=True, default=str)))
    return out


def same(a, b) -> bool:
    return all(np.array_equal(x[0], y[0], equal_nan=True)
               and np.array_equal(x[1], y[1], equal_nan=True) and x[2] == y[2]
               for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize("method", ["lever_arm", "kalman", "aero_model", "aero_ident"])
def test_the_believed_model_reaches_the_method(method):
    """A plant that differs in every field changes nothing a method gives: the methods
    follow the estimator section (tilt 0: the design tilt), whatever the plant is."""
    from hexsep.scenario import LoadScenario, believed_model
    from hexsep.separation.model import DESIGN_TILT_DEG

    section = EstimatorParams(**ESTIMATOR, tilt_deg=DESIGN_TILT_DEG)
    expected = method_outputs(method, section)
    for plant in ([], [PLANT]):
        s = LoadScenario("wind_45", overrides=[_section(), *plant])
        believed = believed_model(s)
        assert same(method_outputs(method, believed), expected), (method, plant)
    # the exact reference copies the plant: with the changed plant it gives another output
    exact = believed_model(LoadScenario("wind_45", overrides=[_section(), PLANT]), exact=True)
    assert not same(method_outputs(method, exact), expected)


@pytest.mark.parametrize("name, method, other", USED, ids=[f"{n}-{m}" for n, m, _ in USED])
def test_every_believed_field_moves_the_method_that_uses_it(name, method, other):
    """Each field the methods are said to use changes what the method gives: so the test
    above, which finds the outputs unchanged under a changed plant, covers that field."""
    from hexsep.separation.model import DESIGN_TILT_DEG

    base = EstimatorParams(**ESTIMATOR, tilt_deg=DESIGN_TILT_DEG)
    moved = EstimatorParams(**{**ESTIMATOR, "tilt_deg": DESIGN_TILT_DEG, name: other})
    assert not same(method_outputs(method, moved), method_outputs(method, base))


@pytest.mark.parametrize("name", UNUSED)
def test_the_fields_no_method_uses_move_nothing(name):
    """mass and inertia are stated but unused: if a method starts using one, add it to USED."""
    from hexsep.separation.model import DESIGN_TILT_DEG

    base = EstimatorParams(**ESTIMATOR, tilt_deg=DESIGN_TILT_DEG)
    value = getattr(base, name)
    other = value * 1.2 if isinstance(value, float) else [v * 1.2 for v in value]
    moved = EstimatorParams(**{**ESTIMATOR, "tilt_deg": DESIGN_TILT_DEG, name: other})
    for method in ["lever_arm", "kalman", "aero_model", "aero_ident"]:
        assert same(method_outputs(method, moved), method_outputs(method, base)), method


def test_the_believed_tool_tip_sets_the_lever_arms_split():
    """The contact acts at the 0.5 m tip (the mixture's torques), the wind with no moment.
    Across r = p_BE - p_BA, lever_arm reads F_c from the moment |r| x F_c: believing
    p_BE = (0, 0.6, 0) m it reads 0.5 / 0.6 of the true x and z components, believing the
    true 0.5 m it reads them whole."""
    from hexsep.scenario import LoadScenario, believed_model

    records, F_inte = mixture_records(torque_noise=1e-4)
    inter = np.arange(len(records)) >= 500  # the mixture's interaction samples
    for tip, ratio in [(0.6, 0.5 / 0.6), (0.5, 1.0)]:
        s = LoadScenario("wind_45", overrides=[f"{{estimator: {{p_BE: [0.0, {tip}, 0.0]}}}}"])
        _, inte, _ = run_records("lever_arm", records, model=believed_model(s))
        for axis in (0, 2):
            got = np.linalg.lstsq(F_inte[inter, axis:axis + 1], inte[inter, axis],
                                  rcond=None)[0][0]
            assert got == pytest.approx(ratio, abs=0.02), (tip, axis, got)


# The loop, its summary and the benchmark's replays believe the estimator section ----------

SHORT = ("{trajectory: {takeoff_duration: 3.0, hover_duration: 3.0, approach_duration: 2.0, "
         "sinus1_duration: 4.0, sinus2_duration: 3.0, square_duration: 0.5}, "
         "separation: {calibration_duration: 3.0, method: lever_arm}, "
         "estimator: {p_BE: [0.0, 0.6, 0.0]}}")


@pytest.fixture(scope="module")
def tip_run(tmp_path_factory):
    """A short closed loop whose plant's tip is at 0.5 m and whose methods believe 0.6 m."""
    from hexsep.scenario import DumpScenario, LoadScenario
    from hexsep.simulate import Simulate

    scenario = LoadScenario("wind_45", overrides=[SHORT])
    out = tmp_path_factory.mktemp("tip") / "run"
    result = Simulate(scenario, out_dir=out, plots=False)
    (out / "scenario.yaml").write_text(DumpScenario(scenario))  # as the studies' runner does
    return scenario, result, out


def _replayed(series, scenario, method, p_BE):
    from dataclasses import replace

    from hexsep.scenario import believed_model
    from hexsep.separation.phases import phase_config
    from hexsep.separation.replay import method_errors, replay

    model = replace(believed_model(scenario), p_BE=p_BE)
    run = replay(series, method, seed=scenario.seed, config=phase_config(scenario), model=model)
    return run.F_inte_hat, method_errors(series, run.F_inte_hat)["total"]


def test_the_loop_its_summary_and_the_benchmark_believe_the_estimators_tool_tip(tip_run):
    from hexsep.studies.compare.run import replay_errors

    scenario, result, out = tip_run
    assert float(scenario.hexarotor.p_BE[1]) == 0.5
    series = result.series
    believed, believed_total = _replayed(series, scenario, "lever_arm", [0.0, 0.6, 0.0])
    plant, plant_total = _replayed(series, scenario, "lever_arm", [0.0, 0.5, 0.0])
    assert abs(believed_total - plant_total) > 1e-3  # the two tips tell the runs apart
    # in the loop: the block's estimate is the believed tip's replay
    np.testing.assert_allclose(series["F_inte_hat"], believed, atol=1e-9)
    # the summary's replays
    for method in ("lever_arm", "kalman"):
        total = _replayed(series, scenario, method, [0.0, 0.6, 0.0])[1]
        assert result.summary["methods"][method]["total"] == pytest.approx(total, abs=1e-12)
    # the benchmark's replays of the stored run
    compared = replay_errors(out, ["lever_arm", "kalman"])["methods"]
    assert compared["lever_arm"]["total"] == pytest.approx(believed_total, abs=1e-12)


def test_the_default_mismatch_and_the_exact_model():
    from hexsep.scenario import LoadScenario, believed_model

    s = LoadScenario("gust_45")
    believed, exact = believed_model(s), believed_model(s, exact=True)
    assert not believed.exact and exact.exact
    ratio = np.array(believed.drag_area) / np.array(s.aero.drag_area)
    np.testing.assert_allclose(ratio, 0.8)  # the believed drag areas 20 % below the plant's
    assert 0.2 <= abs(believed.rotor_drag / s.aero.rotor_drag - 1) <= 0.3
    assert 0.2 <= abs(believed.rotor_inflow_drag / s.aero.rotor_inflow_drag - 1) <= 0.3
    assert math.isclose(np.linalg.norm(np.subtract(s.aero.p_BCp, believed.p_BCp)), 0.03)
    assert math.isclose(believed.thrust_ratio / s.hexarotor.thrust_ratio, 1.05)
    assert (s.aero.induced_power_factor, believed.induced_power_factor) == (1.15, 1.0)
    assert math.isclose(believed.power_noise / s.aero.power_noise, 0.7)
    assert believed.tilt_deg == 45.0  # unset: the design tilt (the plant's too, here)
    assert exact.drag_area == s.aero.drag_area and exact.power_offset == s.aero.power_offset
    # model_error: the methods believe the controller's 47 deg, the exact model the plant's 45
    m = LoadScenario("model_error")
    assert believed_model(m).tilt_deg == 47.0 and believed_model(m, exact=True).tilt_deg == 45
    assert believed_model(LoadScenario(
        "gust_45", overrides=["{estimator: {exact: true}}"])).drag_area == s.aero.drag_area


@pytest.mark.parametrize("snippet, field", [
    ("{estimator: {drag_area: [0.02, .nan, 0.04]}}", "estimator.drag_area"),
    ("{estimator: {drag_area: [0.02, 0.04]}}", "estimator.drag_area"),
    ("{estimator: {induced_power_factor: 5.0}}", "estimator.induced_power_factor"),
    ("{estimator: {power_noise: 0.0}}", "estimator.power_noise"),
    ("{estimator: {power_offset: [1, 2, 3]}}", "estimator.power_offset"),
    ("{estimator: {tilt_deg: 95.0}}", "estimator.tilt_deg"),
    ("{estimator: {rotor_drag: -1.0e-4}}", "estimator.rotor_drag"),
    ("{aero: {induced_power_factor: .inf}}", "aero.induced_power_factor"),
    ("{aero: {power_offset: [0, 0, 0, 0, 0, 1000]}}", "aero.power_offset"),
])
def test_a_bad_estimator_field_is_refused_by_name(snippet, field):
    from hexsep.scenario import LoadScenario

    with pytest.raises(ConfigError, match=field.replace(".", r"\.")) as info:
        LoadScenario("gust_45", overrides=[snippet])
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("overrides, field", [
    (["{estimator: {exact: true, drag_area: [0.03, 0.03, 0.06]}}"], "drag_area"),
    (["{estimator: {p_BE: [0.0, 0.6, 0.0]}}", "{estimator: {exact: true}}"], "p_BE"),
    (["{estimator: {exact: true}}", "{estimator: {tilt_deg: 47.0}}"], "tilt_deg"),
])
def test_exact_with_a_field_it_would_drop_is_refused_in_one_line(overrides, field):
    """exact: true takes every believed field but force_noise from the plant: a field given
    beside it (in the same document or another) would be dropped silently."""
    from hexsep.scenario import LoadScenario

    with pytest.raises(ConfigError, match=rf"estimator\.{field}: given as .* with "
                       r"estimator\.exact: true.*only exact, force_noise may be given") as info:
        LoadScenario("gust_45", overrides=overrides)
    assert "\n" not in str(info.value)


def test_exact_keeps_the_assumed_force_noise_and_exact_false_keeps_the_field():
    from hexsep.scenario import LoadScenario, believed_model

    s = LoadScenario("gust_45", overrides=["{estimator: {exact: true, force_noise: 0.2}}"])
    exact = believed_model(s)
    assert exact.force_noise == 0.2 and exact.drag_area == s.aero.drag_area
    s = LoadScenario("gust_45", overrides=["{estimator: {exact: false, drag_area: [0.03, "
                                           "0.03, 0.06]}}"])
    assert believed_model(s).drag_area == [0.03, 0.03, 0.06]


def test_a_bad_estimator_field_exits_2_from_the_command_line(capsys):
    from hexsep.cli import main

    assert main(["simulate", "--scenario", "gust_45", "--set",
                 "{estimator: {mass: -1.0}}", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "estimator.mass must be a positive finite number, got -1.0" in err


# Identification in free flight -------------------------------------------------------------

def free_flight_records(n=700, excite=True, seed=3, force_wind=0.0):
    """Free-flight samples of the default plant (the plant's own functions: drag, H-force,
    momentum power with kappa and offsets), level, in a steady wind, with the body's velocity
    varied by an identification pattern (or at rest), then one contact sample."""
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.aerodynamics import aerodynamic_wrench, make_aero_model
    from hexsep.physics.allocation import rotor_axes, rotor_positions
    from hexsep.physics.rotor_power import profile_power_coefficient, rotor_power

    h, a = HexarotorParams(), AeroParams()
    drag = make_aero_model(a, h)
    axes, positions = rotor_axes(math.radians(h.tilt_deg)), rotor_positions(h.arm_length)
    k_p = profile_power_coefficient(h.thrust_ratio, h.moment_ratio, a.air_density,
                                    a.rotor_radius)
    rng = np.random.default_rng(seed)
    wind = np.array([1.3, 1.3, 0.0])
    records = []
    for k in range(n + 1):
        t = 1.0 + 0.05 * k
        v_B = (np.array([1.0 * math.sin(0.9 * t), 1.0 * math.sin(0.6 * t + 1.0),
                         0.4 * math.sin(1.3 * t)]) if excite else np.zeros(3))
        speeds = 760.0 + 30.0 * math.sin(0.4 * t) * excite + 2.0 * rng.standard_normal(6)
        v_rel = wind - v_B
        wrench = np.array(aerodynamic_wrench(drag, v_rel, np.zeros(3), speeds))
        power = np.array([rotor_power(s, v_rel + np.cross(p, np.zeros(3)), n_, k_p=k_p,
                                      thrust_ratio=h.thrust_ratio, k_z=a.rotor_inflow_drag,
                                      air_density=a.air_density, rotor_radius=a.rotor_radius,
                                      induced_power_factor=a.induced_power_factor, offset=o)
                          for s, p, n_, o in zip(speeds, positions, axes, a.power_offset,
                                                 strict=True)])
        power += a.power_noise * rng.standard_normal(6)
        F = wrench[3:] + 0.01 * rng.standard_normal(3)
        F = F + force_wind * np.array([1.0, 1.0, 0.0]) * (1 + 0.5 * math.sin(2 * math.pi * 3 * t))
        records.append(make_record(t, TAKEOFF if k < n else CALIBRATION,
                                   np.r_[wrench[:3], F], speeds, np.array([1.0, 0, 0, 0]),
                                   np.zeros(3), v_B, power))
    return records, a


def identified(records):
    from hexsep.scenario import Scenario, believed_model

    model = believed_model(Scenario())  # the stated mismatch, tilt resolved
    state, _, _ = run_records("aero_ident", records, model=model)
    return state.method.ident, model


def test_identification_recovers_the_power_model_and_the_drag_scales_of_a_known_plant():
    records, plant = free_flight_records()
    ident, believed = identified(records)
    assert ident["status"] == "identified", ident
    got = ident["identified"]
    assert abs(got["induced_power_factor"] - plant.induced_power_factor) < 0.03
    offsets = [got[f"power_offset_{i}"] for i in range(1, 7)]
    np.testing.assert_allclose(offsets, plant.power_offset, atol=0.6)
    # the drag scales: the plant's values over the believed ones
    truth = {"drag_area_scale": plant.drag_area[0] / believed.drag_area[0],
             "rotor_drag_scale": plant.rotor_drag / believed.rotor_drag,
             "rotor_inflow_drag_scale": plant.rotor_inflow_drag / believed.rotor_inflow_drag}
    # the H-forces dominate at these airspeeds (notes §4): to 5 %; the body drag (quadratic,
    # ~0.1 N at 1-2 m/s) only to 20 %
    for name, tol in [("rotor_drag_scale", 0.05), ("rotor_inflow_drag_scale", 0.05),
                      ("drag_area_scale", 0.2)]:
        assert abs(got[name] / truth[name] - 1) < tol, (name, got[name], truth[name])


def test_identification_without_excitation_keeps_the_believed_value_and_says_why():
    records, _ = free_flight_records(n=300, excite=False)
    ident, _ = identified(records)
    not_used = {k: p for k, p in ident["parameters"].items() if not p["used"]}
    assert not_used, ident["parameters"]
    for name, p in not_used.items():
        assert p["why_not"], name
        assert ident["identified"][name] == ident["believed"][name]


def test_a_force_that_does_not_follow_the_airspeed_refuses_the_air_model():
    """eq. 4.4's force wind (a constant plus a 3 Hz sine, no airspeed): the model cannot
    explain it, the method says so and splits as lever_arm."""
    records, _ = free_flight_records(n=300, force_wind=0.5)
    ident, _ = identified(records)
    assert ident["status"].startswith("air model refused"), ident["status"]
    assert ident["force_residual_rms"] > 0.05
    clean, _ = free_flight_records(n=300)
    assert identified(clean)[0]["force_residual_rms"] < 0.05


def test_an_identification_that_fails_falls_back_visibly():
    records, _ = free_flight_records(n=40)
    est = make_estimator("aero_ident", model=EstimatorParams())
    state = est.initial_state()
    from dataclasses import replace

    state = replace(state, ident_failure="LinAlgError: singular", ident_samples=5)
    frozen = est.freeze(state)
    assert frozen.ident["status"].startswith("fell back to the believed model: LinAlgError")
    assert frozen.ident["identified"] == frozen.ident["believed"]


# Telemetry noise ---------------------------------------------------------------------------

def lag_correlations(key, n=4000, rotors=6):
    from hexsep.physics.noise import telemetry_noise

    z = np.array([telemetry_noise(key, k, rotors) for k in range(n)])
    a, b = z[:-1], z[1:]  # every rotor at k against every rotor at k + 1
    a = (a - a.mean(0)) / a.std(0)
    b = (b - b.mean(0)) / b.std(0)
    return a.T @ b / len(a), z


def test_neighbouring_telemetry_samples_are_uncorrelated_and_the_seed_changes_them():
    r, z = lag_correlations(0x5EED_0009 ^ 1045)
    assert np.max(np.abs(r)) < 0.05, np.max(np.abs(r))
    _, z_other = lag_correlations(0x5EED_0009 ^ 1046, n=200)
    assert not np.allclose(z[:200], z_other)
    assert abs(np.corrcoef(z[:200].ravel(), z_other.ravel())[0, 1]) < 0.1


def test_the_lag_test_fails_on_a_generator_that_shares_blocks_between_counters():
    """The former draw (counter k in Philox's word 0) repeats: the test above would catch it."""
    from hexsep.physics.noise import philox_at

    z = np.array([philox_at(7, k).standard_normal(6) for k in range(2000)])
    a, b = z[:-1], z[1:]
    r = ((a - a.mean(0)) / a.std(0)).T @ ((b - b.mean(0)) / b.std(0)) / len(a)
    assert np.max(np.abs(r)) > 0.5


def test_the_plant_power_has_the_induced_power_factor_and_the_offset_in_hover():
    """Axial momentum theory in hover (no inflow): P = kappa T v_h + k_p w^3 + o,
    v_h = sqrt(T / (2 rho pi R^2)) (Leishman eq. 2.15 with the induced-power factor)."""
    from hexsep.physics.rotor_power import rotor_power

    w, k_f, rho, R, k_p = 760.0, 1.0e-5, 1.225, 0.116, 5.0e-8
    T = k_f * w * w
    v_h = math.sqrt(T / (2 * rho * math.pi * R * R))
    P = rotor_power(w, np.zeros(3), np.array([0.0, 0.0, 1.0]), thrust_ratio=k_f, k_z=3e-4,
                    air_density=rho, rotor_radius=R, k_p=k_p, induced_power_factor=1.15,
                    offset=2.0)
    assert math.isclose(P, 1.15 * T * v_h + k_p * w**3 + 2.0, rel_tol=1e-9)


def test_the_separator_holds_its_estimate_and_says_when_it_is_a_separation():
    from hexsep.separation.phases import PhaseConfig
    from hexsep.separation.step import initial_separator_state, separator_step

    records, _ = mixture_records()
    est = make_estimator("hover_baseline")
    config = PhaseConfig(hover_start=0.0, calibration_samples=300, trigger="scheduled",
                         scheduled_time=records[200].t)
    state = initial_separator_state(est)
    flags = []
    for r in records:
        state, inte, _ = separator_step(config, est, state, r.t, r.wrench, r.rotor_speeds,
                                        r.q_WB, r.w_B, r.v_B, r.rotor_power)
        np.testing.assert_array_equal(state.F_inte_hat, inte)
        flags.append(state.estimating)
    first = 200 + 300  # the trigger sample, then 300 calibration samples
    assert not any(flags[:first]) and all(flags[first:]), flags.index(True)


def test_the_summary_puts_the_plants_values_beside_the_identified_ones():
    from hexsep.scenario import LoadScenario
    from hexsep.simulate import plant_equivalents

    p = plant_equivalents(LoadScenario("gust_45"))
    assert math.isclose(p["drag_area_scale"], 0.025 / 0.02)
    assert math.isclose(p["rotor_drag_scale"], 1.85e-4 / 2.3e-4)
    assert math.isclose(p["rotor_inflow_drag_scale"], 3.6e-4 / 2.8e-4)
    assert p["induced_power_factor"] == 1.15 and p["power_offset_3"] == 2.5


def test_the_identifications_batched_prediction_is_the_models_powers_and_drag():
    """aero_ident's Jacobian runs 14 states in one batch (predict_many); each row must be the
    composition of the models it stands for: PowerModel.powers and aerodynamic_wrench's force
    of models_of(theta), at random states, winds and parameters."""
    from hexsep.physics.aerodynamics import aerodynamic_wrench
    from hexsep.physics.kinematics import rotation_from_quaternion
    from hexsep.scenario import LoadScenario, believed_model
    from hexsep.separation import make_estimator

    estimator = make_estimator("aero_ident", seed=0, model=believed_model(LoadScenario("gust_45")))
    rng = np.random.default_rng(1)
    X, samples = [], []
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        sample = np.concatenate([rng.uniform(30, 60, 6), rng.uniform(600, 900, 6), q,
                                 rng.normal(0, 0.3, 3), rng.normal(0, 1, 3), np.zeros(6)])
        x = np.concatenate([rng.normal(0, 3, 3), rng.uniform(0.7, 1.3, 3),
                            [rng.uniform(1.0, 1.2)], rng.normal(0, 2, 6)])
        power, drag = estimator.models_of(x[3:])
        v_rel = rotation_from_quaternion(sample[12:16]).T @ x[:3] - sample[19:22]
        expected = np.concatenate([
            power.powers(v_rel[None], sample[16:19], sample[6:12])[0],
            aerodynamic_wrench(drag, v_rel, sample[16:19], sample[6:12])[3:]])
        np.testing.assert_allclose(estimator.predict(x, sample), expected, rtol=1e-12,
                                   atol=1e-12)
        X.append(x)
        samples.append(sample)
    # a batch of states for one sample gives each row's own prediction
    batch = estimator.predict_many(np.array(X), samples[0])
    for x, row in zip(X, batch, strict=True):
        np.testing.assert_allclose(row, estimator.predict(x, samples[0]), rtol=1e-13, atol=1e-13)
