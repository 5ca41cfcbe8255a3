"""One run end to end: files, determinism, divergence, and the default trajectory."""

import json
import re
import time

import numpy as np
import pytest
from figure_capture import capture_figures

from hexsep.results import column_names, read_series
from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate, SimulationDiverged, divergence


def test_short_run_writes_results(tmp_path, monkeypatch):
    figures = capture_figures(monkeypatch)
    scenario = LoadScenario("wind_45", overrides=["{duration: 1.0}"])
    start = time.perf_counter()
    result = Simulate(scenario, out_dir=tmp_path)
    elapsed = time.perf_counter() - start
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["scenario"] == "wind_45"
    assert summary["simulated_time"] == pytest.approx(1.0)
    # The loop's wall time, against a clock read here around the whole call (which also
    # builds, writes and plots): within it, so the real-time factor is at least 1 s / elapsed.
    assert 0.0 < summary["wall_time"] < elapsed
    assert summary["real_time_factor"] > 1.0 / elapsed
    for name in ["timeseries.csv", "position.png", "disturbances.png", "observer.png"]:
        assert (tmp_path / name).is_file()
        assert name in summary["files"]
    # The plots show this run's data: read back from the CSV, axis by axis.
    written = read_series(tmp_path / "timeseries.csv")
    truth = written["F_inte"] + written["F_aero"] + written["F_tether"]
    for i in range(3):
        (t, body), (_, set_point) = figures["position.png"][i]["lines"][:2]
        np.testing.assert_allclose(t, written["t"], atol=1e-9)
        np.testing.assert_allclose(body, written["p_WB"][:, i], rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(set_point, written["p_WD"][:, i], rtol=1e-8, atol=1e-9)
        (_, true_force), (_, observed) = figures["observer.png"][i]["lines"][:2]
        np.testing.assert_allclose(true_force, truth[:, i], rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(observed, written["F_obse"][:, i], rtol=1e-8, atol=1e-9)
        (_, wind) = figures["disturbances.png"][i]["lines"][2]
        np.testing.assert_allclose(wind, written["F_aero"][:, i], rtol=1e-8, atol=1e-9)
    assert np.ptp(written["F_aero"][:, 0]) > 0.05  # the wind varies: the check has teeth
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header == column_names() and "F_obse_x [N]" in header
    series = read_series(tmp_path / "timeseries.csv")
    np.testing.assert_allclose(series["t"], np.arange(20) * 0.05, atol=1e-12)  # [0, end)
    np.testing.assert_allclose(series["F_obse"], result.series["F_obse"], rtol=1e-9, atol=1e-12)
    assert not list(tmp_path.glob(".*tmp*"))  # atomic writes leave no temporaries


def test_same_seed_same_results_bit_for_bit():
    a = Simulate(LoadScenario("wind_45", overrides=["{duration: 1.5}"]), plots=False).series
    b = Simulate(LoadScenario("wind_45", overrides=["{duration: 1.5}"]), plots=False).series
    c = Simulate(LoadScenario("wind_45", overrides=["{duration: 1.5, seed: 1}"]),
                 plots=False).series
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])
    assert np.abs(a["F_aero"] - c["F_aero"]).max() > 1e-3


def test_divergence_stops_with_time_and_keeps_results(tmp_path):
    scenario = LoadScenario("wind_0", overrides=["{duration: 10.0, wind: {constant: 400.0}}"])
    with pytest.raises(SimulationDiverged, match=r"diverged at t = \d") as info:
        Simulate(scenario, out_dir=tmp_path, plots=False)
    assert 0.0 < info.value.time < 10.0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["diverged"]["time"] == pytest.approx(info.value.time)
    series = read_series(tmp_path / "timeseries.csv")
    assert len(series["t"]) > 2 and series["t"][-1] <= info.value.time + 1e-9


def test_divergence_criteria():
    level = np.concatenate([[1, 0, 0, 0], [0, 0, 0], np.zeros(6)])
    assert divergence(level) is None
    far = level.copy()
    far[4] = 150.0
    assert "100 m" in divergence(far)
    tilted = level.copy()
    tilted[0:4] = [np.cos(0.6), np.sin(0.6), 0, 0]  # 68.8 deg about x
    assert "tilted" in divergence(tilted)
    nan = level.copy()
    nan[10] = np.nan
    assert "finite" in divergence(nan)


def test_default_run_follows_the_thesis_trajectory(wind_45_run):
    s = wind_45_run.series
    summary = wind_45_run.summary
    assert summary["diverged"] is None
    assert summary["simulated_time"] == pytest.approx(67.0)
    contact = s["flight_phase"] >= 3
    # The tip stays at the wall (y_B = 5 - rod length) while sliding, the body level.
    np.testing.assert_allclose(s["p_WB"][contact, 1], 4.5, atol=0.02)
    assert np.abs(s["rpy_WB"][contact, :2]).max() < np.deg2rad(2.0)
    assert np.ptp(s["p_WB"][contact, 0]) > 0.5  # it slides along x
    assert (s["F_inte"][contact, 1] < -3.0).mean() > 0.95  # and keeps pushing


# The printout of a run, on wind_45 to 37 s (2.3 s of state-3): the thesis's method in the
# loop, the thesis's force-only wind.
PRINTOUT_DURATION = 37.0


@pytest.fixture(scope="module")
def printed_run(tmp_path_factory):
    """(stdout of ``hexsep simulate``, summary, series read back, captured figures)."""
    import contextlib
    import io

    from hexsep.cli import main

    out = tmp_path_factory.mktemp("printout")
    buffer = io.StringIO()
    with pytest.MonkeyPatch.context() as patch:
        figures = capture_figures(patch)
        with contextlib.redirect_stdout(buffer):
            code = main(["simulate", "--duration", str(PRINTOUT_DURATION), "--out", str(out),
                         "--no-record", "--quiet"])
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    return buffer.getvalue(), summary, read_series(out / "timeseries.csv"), figures


def _replayed(series, method, scenario):
    """``method`` replayed on the logged samples: the F_inte_hat the printout's figure is of."""
    from hexsep.scenario import believed_model
    from hexsep.separation.phases import phase_config
    from hexsep.separation.replay import replay

    return replay(series, method, seed=scenario.seed, config=phase_config(scenario),
                  model=believed_model(scenario)).F_inte_hat


def _state3_rmse(estimate, series):
    from hexsep.separation.phases import INTERACTION

    mask = series["phase"] == INTERACTION
    return float(np.sqrt(np.sum(np.mean((estimate[mask] - series["F_inte"][mask]) ** 2,
                                        axis=0))))


def _section(text: str, heading: str) -> list[str]:
    """The indented lines under the printout's line starting with ``heading``."""
    lines = text.splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith(heading)]
    if not starts:
        return []
    body = []
    for line in lines[starts[0] + 1:]:
        if not line.startswith("  "):
            break
        body.append(line.strip())
    return body


def test_the_printout_puts_raw_the_loops_method_and_the_default_side_by_side(printed_run):
    """The headline names the scenario's in-loop method and the project's default (the one a
    scenario naming none runs in the loop), each with its own state-3 RMSE computed here."""
    text, summary, series, _ = printed_run
    scenario = LoadScenario("wind_45", overrides=[f"{{duration: {PRINTOUT_DURATION}}}"])
    default = LoadScenario("gust_45").separation.method  # gust_45 names no method
    assert scenario.separation.method == "thesis" and default != "thesis"
    headline = _section(text, "RMSE over state-3")
    raw = _state3_rmse(series["F_obse"], series)
    loop = _state3_rmse(series["F_inte_hat"], series)
    own = _state3_rmse(_replayed(series, default, scenario), series)
    assert loop > raw  # the thesis's method is worse than raw here: why both must show
    assert [line.split(": ")[0] for line in headline] == [
        "raw observer F_obse (nothing separated)", "thesis, this scenario's in-loop method",
        f"{default}, the project's default method (the loop's method where a scenario names "
        "none)"]
    for line, value in zip(headline, [raw, loop, own], strict=True):
        assert line.split(": ")[1].startswith(f"{value:.3f} N"), (line, value)
    assert f"{default}: {own:.3f} N (the project's default method)" in text


def test_the_printout_marks_equal_outputs(printed_run):
    """Every "a = b" line is a pair whose replayed estimates agree within 1e-9 N on every
    state-3 sample; every method printed with a figure of its own differs from the others."""
    from hexsep.separation.phases import INTERACTION

    text, summary, series, _ = printed_run
    scenario = LoadScenario("wind_45", overrides=[f"{{duration: {PRINTOUT_DURATION}}}"])
    mask = series["phase"] == INTERACTION
    same = [line.split(" (")[0].split(" = ") for line in
            _section(text, "the same output as another method")]
    own = [line.split(":")[0] for line in
           _section(text, "total RMSE over state-3 of every method")]
    assert ["wrench6", "hover_baseline"] in same  # no IC removed: the baseline's offset
    estimates = {m: _replayed(series, m, scenario)
                 for m in {*own, *(name for pair in same for name in pair)}}

    def differ(a, b):
        return float(np.max(np.abs(estimates[a][mask] - estimates[b][mask])))

    for method, reference in same:
        assert differ(method, reference) <= 1e-9, (method, reference)
    for i, a in enumerate(own):
        for b in own[i + 1:]:
            assert differ(a, b) > 1e-9, (a, b)


def test_the_printout_marks_refusals_folded_and_inapplicable_methods(printed_run):
    """Under the thesis's force-only wind the airspeed methods have nothing to work with:
    listed as not applicable, with no figure; aero_ident says its air model was refused;
    kalman is folded into lever_arm."""
    text, summary, *_ = printed_run
    inapplicable = dict(line.split(": ", 1) for line in
                        _section(text, "not applicable here"))
    assert set(inapplicable) == {"aero_model", "aero_ident"}
    for name, line in inapplicable.items():
        assert "wind.model thesis" in line and not re.search(r"\d N\b", line.split("(")[0])
        assert summary["methods"][name]["not_applicable"]
    assert "air model refused" in inapplicable["aero_ident"]
    assert "lever_arm's" in inapplicable["aero_ident"]
    assert [line.split(" (")[0] for line in _section(text, "folded into another method")] == [
        "kalman: folded into lever_arm"]
    own = text.split("not applicable here")[0]
    assert not re.search(r"^  (aero_model|aero_ident|kalman):", own, flags=re.M)


def test_not_applicable_follows_what_the_scenario_gives_the_method():
    """An airspeed method needs air that follows the airspeed: an airspeed wind, a fan or the
    wall's air; the thesis's wind and still air give it nothing. Others always apply."""
    from hexsep.simulate import not_applicable

    for name, airspeed in [("wind_45", False), ("no_disturbance", False), ("gust_45", True),
                           ("turbulence_moderate", True), ("exp4", True)]:
        scenario = LoadScenario(name)
        assert bool(not_applicable(scenario, "aero_model")) is not airspeed, name
        assert bool(not_applicable(scenario, "aero_ident")) is not airspeed, name
        for method in ("lever_arm", "thesis", "hover_baseline", "kalman"):
            assert not_applicable(scenario, method) == "", (name, method)
    fan_only = LoadScenario("no_disturbance", overrides=["{fan: {enabled: true}}"])
    assert not_applicable(fan_only, "aero_model") == ""


def test_the_interaction_plots_show_the_default_method_beside_the_loops(printed_run):
    """interaction.png and interaction_error.png draw, after truth, raw and the in-loop
    estimate, the project's default method's estimate replayed on the run."""
    from hexsep.separation.phases import CALIBRATION

    text, summary, series, figures = printed_run
    scenario = LoadScenario("wind_45", overrides=[f"{{duration: {PRINTOUT_DURATION}}}"])
    default = LoadScenario("gust_45").separation.method
    estimate = _replayed(series, default, scenario)
    mask = series["phase"] >= CALIBRATION
    for i in range(3):
        lines = figures["interaction.png"][i]["lines"]
        np.testing.assert_allclose(lines[2][1], series["F_inte_hat"][mask, i], atol=1e-9)
        np.testing.assert_allclose(lines[3][1], estimate[mask, i], atol=1e-9)
        error = figures["interaction_error.png"][i]["lines"][2][1]
        np.testing.assert_allclose(error, estimate[mask, i] - series["F_inte"][mask, i],
                                   atol=1e-9)
    assert np.abs(estimate[mask] - series["F_inte_hat"][mask]).max() > 0.1  # not the loop's
