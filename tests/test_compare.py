"""``hexsep compare``: runs over seeds, replays, aggregates; numbers checked from the logs."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from hexsep.cli import main
from hexsep.errors import ConfigError
from hexsep.studies.compare.run import aggregate, family, ranking, run_compare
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
