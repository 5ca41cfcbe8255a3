"""The closed-loop force-control comparison: statistics, targets, grid and files."""

from __future__ import annotations

import json
import math

import pytest

from hexsep.errors import ConfigError
from hexsep.studies.force_control.figures import push_error_bar_data
from hexsep.studies.force_control.report import render
from hexsep.studies.force_control.run import (
    Variant,
    run_force_comparison,
    summarize_runs,
    targets,
    variants,
)
from hexsep.studies.stats import mean_interval


def test_mean_interval_is_the_student_t_interval():
    got = mean_interval([1.0, 2.0, 3.0])
    # s = 1, t_0.975 with 2 degrees of freedom = 4.303 (any t table): 4.303 / sqrt(3).
    assert got["mean"] == 2.0 and got["n"] == 3
    assert got["high"] - 2.0 == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6)
    assert 2.0 - got["low"] == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6)
    assert mean_interval([4.0]) == {"mean": 4.0, "low": 4.0, "high": 4.0, "n": 1}
    assert mean_interval([None, float("nan"), 2.0, 4.0])["mean"] == 3.0


def test_report_prints_mean_and_half_width():
    def row(values):
        return {"scenario": "s", "variant": "raw", "seeds": len(values),
                **{k: mean_interval(values) for k in ("push_error_rms", "push_error_peak",
                                                      "push_error_mean", "tangential_error_rms",
                                                      "hover_position_error_rms")},
                "contact_losses": 0, "detector_losses": 0}

    result = {"targets": [], "failures": [], "figures": [],
              "rows": [row([1.0, 2.0, 3.0]), row([4.0])]}
    text = render(result)
    half = 4.302653 / math.sqrt(3)  # 2.484
    assert f"| s | raw | 3 | 2.000 ± {half:.3f} |" in text
    assert "| s | raw | 1 | 4.000 | 4.000 |" in text


def test_variant_grid_and_overrides():
    grid = variants(methods=["thesis", "centred"], seeds=[1, 2], feedforward=(False, True))
    # (none, raw, separated x 2, truth) x 2 feed-forward x 2 seeds
    assert len(grid) == 5 * 2 * 2
    assert len({(v.label, v.seed) for v in grid}) == len(grid)
    v = Variant("separated", "centred", True, 7)
    assert v.label == "separated-centred+ff"
    assert set(v.overrides()) == {"{force_control: {feedback: separated}}",
                                  "{controller: {feedforward: true}}", "{seed: 7}",
                                  "{separation: {method: centred}}"}


def _row(scenario, variant, rms):
    return {"scenario": scenario, "variant": variant,
            "push_error_rms": {"mean": rms, "low": rms - 0.1, "high": rms + 0.1, "n": 2}}


def test_targets_pick_the_best_separated_and_apply_both_ratios():
    rows = [_row("a", "truth", 0.2), _row("a", "raw", 1.0), _row("a", "separated-x", 0.24),
            _row("a", "separated-y", 0.6), _row("a", "separated-z+ff", 0.01),
            _row("b", "truth", 0.2), _row("b", "raw", 0.4), _row("b", "separated-x", 0.24)]
    by = {t["scenario"]: t for t in targets(rows)}
    assert by["a"]["best_separated"] == "separated-x" and by["a"]["met"]  # +ff not counted
    assert by["b"]["vs_raw"] == pytest.approx(0.6) and not by["b"]["met"]


def test_summary_groups_seeds_and_lists_failures():
    def run(seed, rms, status="done"):
        summary = {"force_control": {
            "push_error_rms": rms, "push_error_peak": 2 * rms, "push_error_mean": 0.0,
            "tangential_error_rms": 0.1, "hover_position_error_rms": 0.05,
            "contact_losses": 0, "detector_losses": 0}}
        return {"scenario": "s", "variant": Variant("raw", None, False, seed),
                "record": {"status": status, "summary": summary, "error": "boom"}}

    result = summarize_runs([run(1, 1.0), run(2, 3.0), run(3, 9.0, status="failed")])
    (row,) = result["rows"]
    assert row["seeds"] == 2 and row["push_error_rms"]["mean"] == 2.0
    assert row["push_error_peak"]["mean"] == 4.0
    assert result["failures"][0]["seed"] == 3


def test_bar_data_are_the_rows():
    rows = [_row("a", "raw", 1.0), _row("a", "raw+ff", 0.5), _row("a", "truth", 0.2)]
    data = push_error_bar_data(rows)
    assert data["a"]["labels"] == ["raw", "truth"]
    assert data["a"]["off"]["raw"] == pytest.approx((1.0, 0.1))
    assert data["a"]["on"]["raw"] == pytest.approx((0.5, 0.1))


def test_bad_input_is_refused():
    with pytest.raises(ConfigError, match="unknown scenario"):
        run_force_comparison(["nope"], "/tmp/unused")
    with pytest.raises(ConfigError, match="seeds"):
        run_force_comparison(["wind_45"], "/tmp/unused", seeds=0)
    with pytest.raises(ConfigError, match="unknown separation method"):
        run_force_comparison(["wind_45"], "/tmp/unused", methods=["magic"])
    with pytest.raises(ConfigError, match="jobs must be an integer >= 1, got 0"):
        run_force_comparison(["wind_45"], "/tmp/unused", jobs=0)
    with pytest.raises(ConfigError, match="duration must be > 0"):
        run_force_comparison(["wind_45"], "/tmp/unused", duration=-1.0)


@pytest.mark.slow
def test_end_to_end_runs_in_parallel_and_reuses_by_hash(tmp_path):
    kwargs = dict(seeds=1, methods=["thesis"], feedforward=(False,), jobs=2, duration=24.0)
    result = run_force_comparison(["no_disturbance"], tmp_path, **kwargs)
    assert {r["variant"] for r in result["rows"]} == {"none", "raw", "separated-thesis",
                                                      "truth"}
    assert not result["failures"]
    saved = json.loads((tmp_path / "force_compare.json").read_text())
    assert saved["rows"][0]["variant"] == result["rows"][0]["variant"]
    report = (tmp_path / "REPORT.md").read_text()
    assert report.split("## Every variant")[1].count("| no_disturbance |") == 4
    assert (tmp_path / "figures" / "push_error_by_source.png").is_file()
    statuses = []
    run_force_comparison(["no_disturbance"], tmp_path, on_record=lambda r: statuses.append(
        r["status"]), **kwargs)
    assert statuses == ["skipped"] * 4


def test_cli_closed_loop_refuses_an_unknown_scenario(tmp_path, capsys):
    from hexsep.cli import main

    code = main(["compare", "--closed-loop", "--scenarios", "nope", "--out", str(tmp_path / "o"),
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "unknown scenario(s) nope" in err
    assert not (tmp_path / "o").exists()


def test_a_seed_draws_the_uncertain_parts_the_same_for_every_feedback():
    """As in hexsep compare: seed index 0 is gust_45 as written; index 1 draws the wind, the
    gust and the estimator's mismatch (the draw of compare's own function), the same for
    every feedback of that seed, so the feedbacks meet the same air."""
    from hexsep.scenario import LoadScenario
    from hexsep.studies.force_control.run import scenario_grid
    from hexsep.studies.uncertain import uncertain_overrides

    scenario = LoadScenario("gust_45")
    grid = scenario_grid(scenario, seeds=2, methods=["aero_ident"], feedforward=(False,))
    first = [v for v in grid if v.seed == scenario.seed]
    second = [v for v in grid if v.seed == scenario.seed + 1]
    assert {v.drawn for v in first} == {()}
    expected = tuple(uncertain_overrides(scenario, 1))
    assert expected and {v.drawn for v in second} == {expected}
    assert [v.label for v in second] == ["none", "raw", "separated-aero_ident", "truth"]
    v = second[0]
    assert v.overrides()[:len(expected)] == expected and v.overrides()[-1] == (
        f"{{seed: {scenario.seed + 1}}}")
    drawn = LoadScenario("gust_45", overrides=list(v.overrides()))
    assert drawn.wind.gusts[0].peak != scenario.wind.gusts[0].peak
