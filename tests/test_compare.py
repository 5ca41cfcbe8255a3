"""``hexsep compare``: runs over seeds, replays, aggregates; numbers checked from the logs."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from hexsep.cli import main
from hexsep.errors import ConfigError
from hexsep.studies.compare.run import (
    aggregate,
    best_by_total,
    family,
    ranking,
    replay_errors,
    run_compare,
)
from hexsep.studies.stats import mean_interval

SHORT = ("{separation: {calibration_duration: 3.0}}",)
METHODS = ["thesis", "hover_baseline", "wrench6"]


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    """wind_45 and no_disturbance over 2 seeds, shortened."""
    out = tmp_path_factory.mktemp("compare")
    result = run_compare(["wind_45", "no_disturbance"], out, seeds=2, methods=METHODS, jobs=2,
                         duration=26.0, overrides=SHORT)
    return out, result


def read_columns(path):
    """The CSV as {header cell: column}, parsed here with the csv module."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return {name: body[:, i] for i, name in enumerate(header)}


def total_rmse(estimate, truth, mask):
    return math.sqrt(sum(float(np.mean((estimate[mask, j] - truth[mask, j]) ** 2))
                         for j in range(3)))


def axes(columns, name):
    return np.column_stack([columns[f"{name}_{a} [N]"] for a in "xyz"])


def test_runs_every_seed_and_writes_the_report(compared):
    out, result = compared
    assert [(r["name"], r["seed"]) for r in result["records"]] == [
        ("wind_45", 45), ("wind_45", 46), ("no_disturbance", 0), ("no_disturbance", 1)]
    assert all(r["status"] == "done" for r in result["records"])
    assert "## Targets" in (out / "REPORT.md").read_text()
    assert json.loads((out / "compare.json").read_text())["methods"] == METHODS
    assert "figures/timeseries_wind_45.png" in result["figures"]
    for figure in result["figures"]:
        assert (out / figure).stat().st_size > 5000


def test_the_time_series_run_stores_every_estimate(compared):
    """estimates.csv (the figure's data) holds the replayed estimates: the thesis's equals the
    loop's logged F_inte_hat, hover_baseline's the hand computation F_obse - mean(hover)."""
    out, _ = compared
    assert [p.parent.relative_to(out).as_posix() for p in sorted(out.glob("runs/*/*/estimates.csv"))
            ] == ["runs/s0/wind_45"]
    run = out / "runs" / "s0" / "wind_45"
    stored = read_columns(run / "estimates.csv")
    c = read_columns(run / "timeseries.csv")
    assert list(stored) == ["t [s]"] + [f"{m} F_inte_hat_{a} [N]" for m in METHODS for a in "xyz"]
    np.testing.assert_array_equal(stored["t [s]"], c["t [s]"])
    state3 = c["phase [-]"] == 2
    thesis = np.column_stack([stored[f"thesis F_inte_hat_{a} [N]"] for a in "xyz"])
    np.testing.assert_allclose(thesis[state3], axes(c, "F_inte_hat")[state3], atol=1e-9)
    phase, t = c["phase [-]"], c["t [s]"]
    trigger = int(np.argmax(phase == 1)) - 1
    hover = (t >= 8.0 - 1e-9) & (np.arange(len(t)) < trigger)
    F_obse = axes(c, "F_obse")
    baseline = np.column_stack([stored[f"hover_baseline F_inte_hat_{a} [N]"] for a in "xyz"])
    np.testing.assert_allclose(baseline[state3], (F_obse - F_obse[hover].mean(axis=0))[state3],
                               atol=1e-9)


def test_report_numbers_equal_those_recomputed_from_the_logs(compared):
    out, result = compared
    for name in ("wind_45", "no_disturbance"):
        thesis, baseline, observer = [], [], []
        for i in range(2):
            c = read_columns(out / "runs" / f"s{i}" / name / "timeseries.csv")
            phase, t = c["phase [-]"], c["t [s]"]
            state3 = phase == 2
            F_obse, F_inte = axes(c, "F_obse"), axes(c, "F_inte")
            # In the loop the method is the thesis's: its estimate is the logged F_inte_hat.
            thesis.append(total_rmse(axes(c, "F_inte_hat"), F_inte, state3))
            # Hover baseline by hand: hover samples from 8 s up to the trigger sample.
            trigger = int(np.argmax(phase == 1)) - 1
            hover = (t >= 8.0 - 1e-9) & (np.arange(len(t)) < trigger)
            baseline.append(total_rmse(F_obse - F_obse[hover].mean(axis=0), F_inte, state3))
            observer.append(total_rmse(axes(c, "F_inte_filt"), F_inte, state3))
        entry = result["scenarios"][name]
        for method, values in (("thesis", thesis), ("hover_baseline", baseline)):
            got = entry["methods"][method]["total"]
            assert got["mean"] == pytest.approx(np.mean(values), rel=1e-12)
            half = 12.706204736 * np.std(values, ddof=1) / math.sqrt(2)  # t(0.975, 1)
            assert got["high"] - got["mean"] == pytest.approx(half, rel=1e-6, abs=1e-12)
        assert entry["observer"]["mean"] == pytest.approx(np.mean(observer), rel=1e-12)
        report = (out / "REPORT.md").read_text()
        assert f"{np.mean(baseline):.3f}" in report


def test_the_methods_are_replayed_once_by_the_benchmark_not_by_each_summary(compared):
    """The benchmark replays every method itself; its runs' summaries do not (a second replay
    was about a quarter of its time), and say so. A plain run still replays them."""
    out, result = compared
    summary = json.loads((out / "runs" / "s0" / "wind_45" / "summary.json").read_text())
    assert summary["methods_replayed"] is False and summary["methods"] == {}
    assert result["scenarios"]["wind_45"]["methods"]["thesis"]["total"]["mean"] > 0
    from hexsep.studies.runner import run_key
    assert run_key("h", plots=False, methods=False) != run_key("h", plots=False)


def test_a_second_compare_reuses_the_runs(compared):
    out, first = compared
    again = run_compare(["wind_45", "no_disturbance"], out, seeds=2, methods=METHODS,
                        duration=26.0, overrides=SHORT, figures=False)
    assert {r["status"] for r in again["records"]} == {"skipped"}
    for name in ("wind_45", "no_disturbance"):
        assert (again["scenarios"][name]["methods"]["wrench6"]["total"]
                == first["scenarios"][name]["methods"]["wrench6"]["total"])


def test_the_clairvoyant_is_each_runs_best_method_with_the_exact_model(compared):
    """Per run: every method's exact-model figures are stored, the clairvoyant is the lowest
    total of them (no worse than any) and is that method's figures; the scenario's entry is
    the mean of the runs' and counts which method each run chose."""
    _, result = compared
    for name in ("wind_45", "no_disturbance"):
        runs = [r for r in result["records"] if r["name"] == name]
        for r in runs:
            cl = r["clairvoyant"]
            assert set(cl["methods"]) == set(METHODS)
            totals = {m: v["total"] for m, v in cl["methods"].items()}
            assert all(cl["total"] <= t for t in totals.values())
            assert cl["total"] == min(totals.values()) == totals[cl["method"]]
            for k in ("separation", "separation_y"):
                assert cl[k] == cl["methods"][cl["method"]][k]
            assert cl["budget"]["total"]["total"] == pytest.approx(cl["total"], rel=1e-9)
            assert cl["replay_time"] > 0
        entry = result["scenarios"][name]["clairvoyant"]
        assert entry["total"]["mean"] == pytest.approx(
            np.mean([r["clairvoyant"]["total"] for r in runs]), rel=1e-12)
        assert sum(entry["chosen"].values()) == len(runs)
        for m in METHODS:
            assert entry["methods"][m]["total"]["mean"] == pytest.approx(
                np.mean([r["clairvoyant"]["methods"][m]["total"] for r in runs]), rel=1e-12)


def test_best_by_total_by_hand():
    figures = {"a": {"total": 0.3}, "b": {"total": 0.2}, "c": {"error": "fit failed"},
               "d": {"total": float("nan")}, "e": {"total": 0.2}}
    assert best_by_total(figures, ["a", "b", "c", "d", "e"]) == "b"
    assert best_by_total(figures, ["e", "b"]) == "e"  # a tie: the first in order
    assert best_by_total(figures, ["c", "d"]) is None


EXACT_METHODS = ["hover_baseline", "lever_arm", "aero_model", "centred", "windowed"]


@pytest.fixture(scope="module")
def exact_replayed(compared, tmp_path_factory):
    """The wind_45 seed-0 run of the comparison replayed with two methods that read the
    model (lever_arm: the tool tip and the centre of pressure; aero_model: the whole power
    and drag model), the baseline, and two that fit alike (centred, windowed); with the
    estimates written."""
    out, _ = compared
    run = out / "runs" / "s0" / "wind_45"
    estimates = tmp_path_factory.mktemp("exact") / "estimates.csv"
    return run, replay_errors(run, EXACT_METHODS, estimates=estimates), estimates


def test_the_clairvoyant_is_given_the_plants_model_not_the_believed_one(exact_replayed):
    """aero_model with the believed model reads the telemetry with per-rotor power offsets of
    0 against the plant's few watts and finds a wind of metres per second that is not there:
    with the exact model its error is a fraction of that. lever_arm's exact-model figures are
    those of lever_arm believing the plant's centre of pressure (its only model input besides
    the tool tip), built here without ``believed_model(..., exact=True)``."""
    from hexsep.results import read_series
    from hexsep.scenario import LoadScenario, believed_model
    from hexsep.separation.phases import phase_config
    from hexsep.separation.replay import method_errors, replay

    run, got, _ = exact_replayed
    believed, exact = got["methods"], got["clairvoyant"]["methods"]
    assert believed["aero_model"]["total"] > 1.0
    assert exact["aero_model"]["total"] < 0.5 * believed["aero_model"]["total"]
    s = LoadScenario(filename=run / "scenario.yaml")
    model = believed_model(s)
    assert model.p_BCp != list(s.aero.p_BCp)  # the default mismatch: 3 cm
    model.p_BCp = [float(v) for v in s.aero.p_BCp]
    series = read_series(run / "timeseries.csv")
    by_hand = method_errors(series, replay(series, "lever_arm", seed=s.seed,
                                           config=phase_config(s), model=model).F_inte_hat)
    assert exact["lever_arm"]["total"] == pytest.approx(by_hand["total"], rel=1e-12)
    assert believed["lever_arm"]["total"] != pytest.approx(by_hand["total"], rel=1e-9)
    # methods that read no model give the same with either
    assert exact["hover_baseline"] == {k: believed["hover_baseline"][k]
                                       for k in ("total", "separation", "separation_y")}


def test_the_clairvoyant_is_no_worse_than_any_exact_model_method(exact_replayed):
    """By construction from the stored figures; and aero_model with the exact model differs
    from its believed-model run where the mismatch matters (its wind). Not a bound on the
    believed-model runs: a believed centre of pressure 3 cm off can land closer by chance."""
    _, got, _ = exact_replayed
    cl = got["clairvoyant"]
    assert cl["total"] == min(v["total"] for v in cl["methods"].values())
    assert cl["total"] == cl["methods"][cl["method"]]["total"]
    mismatch = cl["methods"]["aero_model"]["total"] - got["methods"]["aero_model"]["total"]
    assert mismatch < -1.0


def test_equal_outputs_are_marked_as_the_estimates_show(exact_replayed):
    """same_as on a closed-loop run against the written estimates: a method is marked as the
    first earlier one whose state-3 estimate is within 1e-9 N of its own on every sample, and
    only then."""
    run, got, path = exact_replayed
    stored = read_columns(path)
    state3 = read_columns(run / "timeseries.csv")["phase [-]"] == 2

    def estimate(m):
        return np.column_stack([stored[f"{m} F_inte_hat_{a} [N]"] for a in "xyz"])[state3]

    marked = 0
    for i, m in enumerate(EXACT_METHODS):
        equal = [ref for ref in EXACT_METHODS[:i]
                 if np.max(np.abs(estimate(m) - estimate(ref))) <= 1e-9]
        same = got["methods"][m]["same_as"]
        assert (same or {}).get("same_as") == (equal[0] if equal else None), m
        marked += bool(equal)
    assert marked == 1  # windowed: centred's fit, the same estimate sample by sample
    assert got["methods"]["windowed"]["same_as"]["why"] == (
        "the same fit, the same estimate sample by sample")


def test_mean_interval_and_families_by_hand():
    got = mean_interval([1.0, 2.0, 3.0])
    assert got["mean"] == 2.0 and got["high"] - 2.0 == pytest.approx(4.302652730 / math.sqrt(3))
    assert mean_interval([5.0]) == {"mean": 5.0, "low": 5.0, "high": 5.0, "n": 1}
    assert [family(n) for n in ("wind_0", "wind_90", "model_error_wind_90", "tether_x",
                                "no_disturbance", "gust_45")] == [
        "thesis_wind", "thesis_wind", "model_error", "tether", "no_disturbance", "gust_45"]


def test_ranking_and_default_eligibility_by_hand():
    def rec(name, i, a, b):
        return {"name": name, "seed_index": i, "seed": i, "status": "done", "raw": 1.0,
                "observer": 0.1, "methods": {"a": {"total": a, "separation": a},
                                             "hover_baseline": {"total": b, "separation": b}}}

    records = [rec("wind_0", 0, 0.2, 0.3), rec("wind_0", 1, 0.2, 0.3),
               rec("no_disturbance", 0, 0.45, 0.4), rec("no_disturbance", 1, 0.45, 0.4)]
    agg = aggregate(records, ["a", "hover_baseline"])
    ranked = ranking(agg, ["a", "hover_baseline"])
    assert [r["method"] for r in ranked] == ["a", "hover_baseline"]  # 0.325 < 0.35
    assert ranked[0]["mean_total"] == pytest.approx(0.325)
    assert ranked[0]["worse_than_baseline"] == ["no_disturbance"]
    assert not ranked[0]["default_eligible"] and ranked[1]["default_eligible"]


def test_bad_input_is_refused_before_running(tmp_path):
    with pytest.raises(ConfigError, match="unknown scenario"):
        run_compare(["nope"], tmp_path)
    with pytest.raises(ConfigError, match="unknown scenario.*nope"):
        run_compare(["wind_45", "nope"], tmp_path)
    with pytest.raises(ConfigError, match="unknown method"):
        run_compare(["wind_45"], tmp_path, methods=["magic"])
    with pytest.raises(ConfigError, match="seeds must be"):
        run_compare(["wind_45"], tmp_path, seeds=0)
    assert main(["compare", "--scenarios", "nope", "--out", str(tmp_path)]) == 2
    assert not any(tmp_path.iterdir())


def test_dask_executor_gives_the_local_numbers(compared, tmp_path):
    distributed = pytest.importorskip("distributed")
    _, local = compared
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        address = cluster.scheduler_address.removeprefix("tcp://")
        result = run_compare(["wind_45"], tmp_path, seeds=1, methods=METHODS,
                             executor="dask", scheduler=address, duration=26.0,
                             overrides=SHORT, figures=False)
    assert result["records"][0]["status"] == "done"
    for m in METHODS:
        assert (result["records"][0]["methods"][m]["total"]
                == local["records"][0]["methods"][m]["total"])


def test_the_methods_said_to_read_no_model_are_those_whose_output_does_not_move(compared):
    """MODEL_FREE lets the clairvoyant reuse a believed replay: it must hold exactly the
    registered methods whose estimate is the same, sample for sample, with the believed and
    with the exact model (each replayed here twice, the reuse not involved)."""
    from hexsep.results import read_series
    from hexsep.scenario import LoadScenario, believed_model
    from hexsep.separation import ESTIMATORS
    from hexsep.separation.phases import phase_config
    from hexsep.separation.replay import replay
    from hexsep.studies.compare.definitions import MODEL_FREE

    out, _ = compared
    run = out / "runs" / "s0" / "wind_45"
    s = LoadScenario(filename=run / "scenario.yaml")
    series = read_series(run / "timeseries.csv")
    models = believed_model(s), believed_model(s, exact=True)
    assert models[0] != models[1]
    moves = {}
    for method in sorted(ESTIMATORS):
        a, b = (replay(series, method, seed=s.seed, config=phase_config(s), model=m).F_inte_hat
                for m in models)
        moves[method] = not np.array_equal(a, b, equal_nan=True)
    assert {m for m, moved in moves.items() if not moved} == set(MODEL_FREE), moves
