"""The tool offset the methods use is the estimator section's, never the plant's rod nor a
module constant: a scenario with a 0.8 m rod that its methods are told of
(``estimator.p_BE``), in the loop, and its log (``hexsep separate --set`` or
``--scenario-file``) give lever_arm the rod's lever, so it is not worse than hover_baseline
(the README's promise for the default method)."""

import json

import pytest

from hexsep.cli import main
from hexsep.logs import write_run_bag
from hexsep.physics.trajectory import phase_start_times
from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate

SHORT = ("trajectory: {takeoff_duration: 3.0, hover_duration: 3.0, approach_duration: 2.0, "
         "sinus1_duration: 4.0, sinus2_duration: 3.0, square_duration: 0.5}, "
         "separation: {calibration_duration: 3.0, method: lever_arm}, "
         "hexarotor: {rod_length: 0.8}")
LONG_ROD = "{" + SHORT + ", estimator: {p_BE: [0.0, 0.8, 0.0]}}"


@pytest.fixture(scope="module")
def long_rod_run(tmp_path_factory):
    scenario = LoadScenario("wind_45", overrides=[LONG_ROD])
    result = Simulate(scenario, plots=False)
    bag = write_run_bag(result.series, tmp_path_factory.mktemp("rod") / "bag")
    return scenario, result, bag


def test_the_loop_uses_the_believed_rod(long_rod_run):
    _, result, _ = long_rod_run
    methods = result.summary["methods"]
    baseline = methods["hover_baseline"]["total"]
    # In the loop (the block's own estimate) and replayed: lever_arm and kalman, the methods
    # built on the lever p_BE x F_c, are not worse than the baseline with the 0.8 m rod
    # believed (believing the nominal 0.5 m lever they were about twice as bad: 1.17 N
    # against 0.60 N).
    assert result.summary["metrics"]["rmse_separated"]["total"] <= baseline
    assert methods["lever_arm"]["total"] <= baseline
    assert methods["kalman"]["total"] <= baseline


def _args(scenario, bag):
    hover = float(phase_start_times(scenario.trajectory)[1])
    return ["separate", str(bag), "--quiet", "--no-plots", "--hover-start", str(hover),
            "--calibration-duration", "3", "--seed", str(scenario.seed),
            "--method", "lever_arm", "hover_baseline"]


def test_a_logs_rod_comes_from_the_estimator_section_of_set(long_rod_run, tmp_path, capsys):
    scenario, result, bag = long_rod_run
    args = _args(scenario, bag)
    assert main([*args, "--out", str(tmp_path / "a"), "--set",
                 "{estimator: {p_BE: [0.0, 0.8, 0.0]}}"]) == 0
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    lever = summary["methods"]["lever_arm"]
    assert lever["diagnostics"]["p_BE"] == [0.0, 0.8, 0.0]
    assert summary["options"]["estimator"]["p_BE"] == [0.0, 0.8, 0.0]
    assert lever["rmse"]["total"] == pytest.approx(result.summary["methods"]["lever_arm"][
        "total"], abs=1e-9)  # the loop's own figure
    assert lever["rmse"]["total"] <= summary["methods"]["hover_baseline"]["rmse"]["total"]
    # A --set for a log holds only the estimator section; the plant's rod is not a belief.
    assert main([*args, "--out", str(tmp_path / "b"), "--set", "{wind: {angle_deg: 3}}"]) == 2
    assert "allowed: estimator" in capsys.readouterr().err
    assert main([*args, "--out", str(tmp_path / "c"), "--set",
                 "{hexarotor: {rod_length: 0.8}}"]) == 2
    err = capsys.readouterr().err
    assert "hexarotor does not apply to a log" in err and "estimator.p_BE" in err
    assert len(err.strip().splitlines()) == 1


def test_a_logs_scenario_file_gives_its_estimator_section(long_rod_run, tmp_path):
    """The file's estimator section (0.7 m), not its plant's rod (0.8 m), reaches lever_arm;
    a later --set wins over the file."""
    scenario, result, bag = long_rod_run
    args = _args(scenario, bag)
    file = tmp_path / "vehicle.yaml"
    file.write_text("{" + SHORT + ", estimator: {p_BE: [0.0, 0.7, 0.0]}}\n")
    assert main([*args, "--out", str(tmp_path / "a"), "--scenario-file", str(file)]) == 0
    lever = json.loads((tmp_path / "a" / "summary.json").read_text())["methods"]["lever_arm"]
    assert lever["diagnostics"]["p_BE"] == [0.0, 0.7, 0.0]
    assert abs(lever["rmse"]["total"] - result.summary["methods"]["lever_arm"]["total"]) > 1e-3
    assert main([*args, "--out", str(tmp_path / "b"), "--scenario-file", str(file), "--set",
                 "{estimator: {p_BE: [0.0, 0.8, 0.0]}}"]) == 0
    lever = json.loads((tmp_path / "b" / "summary.json").read_text())["methods"]["lever_arm"]
    assert lever["rmse"]["total"] == pytest.approx(result.summary["methods"]["lever_arm"][
        "total"], abs=1e-9)


def test_exact_with_another_estimator_field_is_refused_for_a_log(long_rod_run, tmp_path,
                                                                  capsys):
    scenario, _, bag = long_rod_run
    args = _args(scenario, bag)
    file = tmp_path / "vehicle.yaml"
    file.write_text("{" + SHORT + ", estimator: {exact: true, drag_area: [0.03, 0.03, 0.06]}}")
    assert main([*args, "--out", str(tmp_path / "a"), "--scenario-file", str(file)]) == 2
    err = capsys.readouterr().err
    assert "estimator.drag_area" in err and "exact: true" in err
    assert not (tmp_path / "a").exists()
    # without a scenario file a log has no plant for exact: true to copy
    assert main([*args, "--out", str(tmp_path / "b"), "--set",
                 "{estimator: {exact: true}}"]) == 2
    assert "--scenario-file" in capsys.readouterr().err
