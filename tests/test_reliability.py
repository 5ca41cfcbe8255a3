"""Every bad input refused before anything is built, interruptions handled (docs/reliability.md).

The bad-input cases go through the command line as a user types them: exit code 2, one line
on stderr naming the field, the value and what is allowed, and no closed loop built (the
builder is replaced by one that fails the test). The limits they name are checked against
hand computations or against Drake and numpy themselves. The interruption cases run
``hexsep`` in a subprocess and send it the signals a terminal would.
"""

import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import hexsep.simulate
from hexsep.cli import main
from hexsep.errors import ConfigError
from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate
from hexsep.systems.wall import HydroelasticFromKelvinVoigt

HEXSEP = [sys.executable, "-m", "hexsep.cli"]

# A "billion laughs": nine copies of nine copies ... six deep, 9**6 = 531441 values.
ALIAS_BOMB = "{wind: {schedule: [], gusts: []}, description: x, " + ", ".join(
    ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"] + [
        f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 6)]) + "}"

# Hover of the default hexarotor, by hand: six rotors tilted 45 deg, each lifting
# k_f w^2 cos 45 deg, carry m g.
HOVER_SPEED = math.sqrt(2.5 * 9.81 / (6 * 1.0e-5 * math.cos(math.radians(45.0))))
# The softest wall the default pad maps (systems/wall.py): F_n / k is largest at the depth
# d = t / 2 = 1 cm of the 4 cm x 2 cm pad, (w^3 - (w - 2d)^3) / (6 (w - 2d)^2) = 7/300 m.
SOFTEST_WALL = 5.0 / (7.0 / 300.0)


@pytest.fixture
def nothing_built(monkeypatch):
    """Fails the test if a closed loop is built."""
    def refuse(*args, **kwargs):
        raise AssertionError("a closed loop was built for bad input")

    monkeypatch.setattr(hexsep.simulate, "MakeClosedLoop", refuse)


@pytest.fixture
def nothing_run(monkeypatch):
    """Fails the test if a study starts its runs or the benchmark times anything."""
    import hexsep.studies.bench.run
    import hexsep.studies.runner

    def refuse(*args, **kwargs):
        raise AssertionError("a study or benchmark ran for bad input")

    for name in ("local_futures", "dask_futures"):
        monkeypatch.setattr(hexsep.studies.runner, name, refuse)
    monkeypatch.setattr(hexsep.studies.bench.run, "collect", refuse)


def simulate(tmp_path, *args):
    return main(["simulate", "--out", str(tmp_path / "out"), "--quiet", "--no-record",
                 "--no-plots", "--duration", "0.2", *args])


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("override, expected", [
    # YAML of the wrong type or that does not parse
    ("{wind: {angle_deg: abc}}", ["wind.angle_deg", "'abc'", "must be a number"]),
    ("[1,2", ["not valid YAML", "line 1, column 5"]),
    ("[1, 2]", ["must be a mapping", "[1, 2]"]),
    ("{wind: 3}", ["wind must be a mapping", "got 3"]),
    ("{hexarotor: {inertia: 3}}", ["hexarotor.inertia", "list of numbers", "got 3"]),
    ("{hexarotor: {inertia: [0.05, x, 0.09]}}", ["hexarotor.inertia[1]", "'x'"]),
    ("{wind: {enabled: 1}}", ["wind.enabled", "true or false", "got 1"]),
    ("{seed: 1.5}", ["seed", "an integer", "1.5"]),
    ("", ["empty"]),
    ("{wind: {sped: 3}}", ["unknown key 'wind.sped'", "angle_deg"]),
    # NaN or inf in any float field
    ("{trajectory: {hover_height: .nan}}", ["trajectory.hover_height", "finite", "nan"]),
    ("{plant: {penetration_allowance: .inf}}", ["plant.penetration_allowance", "inf"]),
    ("{tether: {anchor: [.nan, 2.0, 0.0]}}", ["tether.anchor[0]", "finite"]),
    ("{separation: {scheduled_time: -.inf}}", ["separation.scheduled_time", "-inf"]),
    # a plant configuration the installed Drake does not accept
    ("{plant: {discrete_contact_approximation: bogus}}",
     ["plant.discrete_contact_approximation", "'bogus'", "allowed here:", "lagged"]),
    ("{plant: {contact_model: springs}}", ["plant.contact_model", "'springs'", "hydroelastic"]),
    # infeasible or inconsistent values
    ("{hexarotor: {rotor_speed_max: 500.0}}",
     ["hexarotor.rotor_speed_max", "500", f"hover speed {HOVER_SPEED:.1f}",
      f"> {HOVER_SPEED:.1f}"]),
    ("{hexarotor: {rotor_speed_min: 800.0}}", ["hexarotor.rotor_speed_min", "800",
                                               f"< {HOVER_SPEED:.1f}"]),
    ("{wall: {position_y: 0.3}}", ["wall.position_y", "0.3", "inside the wall", "> 0.5 m"]),
    ("{controller: {period: 0.003}}",
     ["controller.period", "0.003", "plant.time_step 0.005", "whole multiple"]),
    ("{seed: -1}", ["seed", "-1", "[0, 4294967295]"]),
    ("{seed: 4294967296}", ["seed", "4294967296", "[0, 4294967295]"]),
    ("{wall: {stiffness: 200.0}}",
     ["wall.stiffness", "200", "too soft", f"> {SOFTEST_WALL:.1f} N/m"]),
    # YAML hexsep will not expand or trust
    (ALIAS_BOMB, ["aliases expand to more than 100000 values"]),
    ("[" * 5000 + "]" * 5000, ["nested", "at most 20"]),
    ("{1: 2}", ["key '1'", "a plain string"]),
    ("{wind: {angle_deg: 30}, wind: {enabled: false}}", ["key 'wind' is given twice"]),
    ("{wind: {angle_deg: 30, angle_deg: 40}}", ["key 'wind.angle_deg' is given twice"]),
    # values beyond physical or practical sense
    ("{separation: {sample_period: 1.0e-9}}",
     ["separation.sample_period", "1e-09", "allowed: 0.0025 to 1 s"]),
    ("{plant: {time_step: 10}}", ["plant.time_step 10", "(0, 0.01] s"]),
    ("{wind: {angle_deg: 1.0e300}}", ["wind.angle_deg 1e+300", "-360 to 360"]),
    ("{wall: {friction: 1.0e6}}", ["wall.friction 1e+06", "0 to 2"]),
    ("{trajectory: {hover_height: -5}}", ["trajectory.hover_height -5", "above the ground"]),
    ("{name: ../../x}", ["name '../../x'", "not a plain name"]),
    # rates and steps that would schedule more events than a run may (before: hung or crawled)
    ("{force_control: {period: 1.0e-7}}",
     ["force_control.period 1e-07", "never seen", ">= 0.0025 s"]),
    ("{trajectory: {slide_amplitude: 0.3, slide_step: 1.0e-9}}",
     ["trajectory.slide_step 1e-09", "1.2e+09 slide targets", "100000 allowed", ">= 1.2e-05 m"]),
    ("{trajectory: {gui_step: 1.0e-9}}",
     ["trajectory.gui_step 1e-09", "approach steps", "100000 allowed", ">= 4.5e-06 m"]),
    ("{trajectory: {gui_interval: 1.0e-9}}",
     ["trajectory.gui_interval 1e-09", "clicks over the run", "100000 allowed"]),
    ("{fan: {sample_period: 1.0e-9}}",
     ["fan.sample_period 1e-09", "2e+08 updates", "2000000 allowed"]),
    ("{fan: {outlet_speed: 1.0e6}}", ["fan.outlet_speed 1e+06 m/s", "at most 20 m/s"]),
    ("{fan: {diameter: 50.0}}", ["fan.diameter 50 m", "at most 2 m"]),
    ("{fan: {position: [-1.0e6, 4.4, 1.0]}}", ["fan.position", "within +-100 m"]),
])
def test_bad_override_exits_2_with_one_line_before_building(
        tmp_path, capsys, nothing_built, override, expected):
    assert simulate(tmp_path, "--set", override) == 2
    line = one_error_line(capsys)
    for text in expected:
        assert text in line, line
    assert not (tmp_path / "out").exists()


def _bad_csv(tmp_path):
    path = tmp_path / "run"
    path.mkdir()
    (path / "timeseries.csv").write_text("t [s],x\n0,1\nabc,2\n")
    return path


@pytest.mark.parametrize("args, expected", [
    (["simulate", "--duration", "1e9"], ["--duration", "at most 3600", "1e+09"]),
    (["simulate", "--scenario", "../../x"], ["scenario '../../x'", "not a plain name"]),
    (["compare", "--seeds", "100000"], ["--seeds 100000", "1 to 1000"]),
    (["separate", "LOG", "--seed", "-1"], ["--seed", "-1", "[0, 4294967295]"]),
    (["separate", "LOG", "--sample-period", "1e-7"], ["--sample-period 1e-07", "0.001 to 1 s"]),
    (["to-bag", "BADRUN", "BAG"], ["timeseries.csv", "BADRUN"]),
    # a study whose runs end before the interaction (its figures are all over it)
    (["compare", "--scenarios", "wind_45", "--seeds", "1", "--duration", "5"],
     ["duration 5 s ends before the interaction phase of wind_45", "at the earliest 23 s",
      "allowed: > 23 s"]),
    (["compare", "--closed-loop", "--scenarios", "wind_45", "--seeds", "1", "--duration", "5"],
     ["duration 5 s ends before the interaction phase of wind_45"]),
    (["experiments", "--seeds", "1", "--duration", "20"],
     ["--duration 20 s ends before the interaction phase of exp1", "at the earliest 39 s"]),
    (["experiments", "--seeds", "0"], ["--seeds 0", "1 to 1000"]),
    # the benchmark's options, checked before it times anything
    (["bench", "--fit-repeats", "-3"], ["--fit-repeats -3", "1 to 1000"]),
    (["bench", "--baseline", "EMPTY"], ["--baseline", "holds no hexsep source"]),
    (["bench", "--out", "EMPTY"], ["--out", "a folder is there, a file is needed"]),
])
def test_bad_command_line_values_exit_2_before_running(tmp_path, capsys, nothing_built,
                                                      nothing_run, args, expected):
    from tests.test_logs import flight, write_csv

    t = np.arange(0.0, 40.0, 0.05)
    log = write_csv(tmp_path / "flight.csv", t, flight(t))
    bad_run = _bad_csv(tmp_path)
    (tmp_path / "empty").mkdir()
    args = [str(log) if a == "LOG" else str(bad_run) if a == "BADRUN" else
            str(tmp_path / "bag") if a == "BAG" else str(tmp_path / "empty") if a == "EMPTY"
            else a for a in args]
    expected = [e.replace("BADRUN", str(bad_run)) for e in expected]
    out = tmp_path / "out"
    extra = ([] if args[0] == "to-bag" else ["--out", str(tmp_path / "bench.json")]
             if args[0] == "bench" and "--out" not in args else [] if args[0] == "bench"
             else ["--out", str(out), "--quiet"])
    assert main([*args, *extra]) == 2
    line = one_error_line(capsys)
    for text in expected:
        assert text in line, line
    assert not out.exists() and not (tmp_path / "bag").exists()


@pytest.mark.parametrize("text, expected", [
    ("wind: {angle_deg: [1, 2\n", ["not valid YAML", "line 2"]),
    ("wind:\n  angle_deg: north\n", ["wind.angle_deg", "'north'"]),
    ("- 1\n- 2\n", ["must be a mapping"]),
    ("wind: {angle_deg: 30}\nseed: 3\nwind: {enabled: false}\n",
     ["key 'wind' is given twice"]),  # the second would silently drop the first's wind
])
def test_bad_scenario_file_exits_2_naming_it(tmp_path, capsys, nothing_built, text, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert simulate(tmp_path, "--scenario-file", str(path)) == 2
    line = one_error_line(capsys)
    assert str(path) in line
    for part in expected:
        assert part in line, line


def test_bench_refuses_an_unknown_scenario(capsys):
    assert main(["bench", "--scenario", "nope", "--quick", "--no-sweep"]) == 2
    line = one_error_line(capsys)
    assert "unknown scenario 'nope'" in line and "wind_45" in line


def test_a_drake_error_while_building_is_a_configuration_error(tmp_path, capsys, monkeypatch):
    def drake_refuses(*args, **kwargs):
        raise RuntimeError("SceneGraph: a geometry with an invalid\nhydroelastic modulus")

    monkeypatch.setattr(hexsep.simulate, "MakeClosedLoop", drake_refuses)
    assert simulate(tmp_path) == 2  # not 3: nothing diverged, the input was refused
    line = one_error_line(capsys)
    assert "building the closed loop" in line and "invalid hydroelastic modulus" in line


# The limits named in the messages, against hand computations and the libraries ----------
def test_rotor_speed_limit_is_the_hand_computed_hover_speed():
    LoadScenario("wind_45", overrides=[f"{{hexarotor: {{rotor_speed_max: {HOVER_SPEED + 1}}}}}"])
    with pytest.raises(ConfigError, match="rotor_speed_max"):
        LoadScenario("wind_45",
                     overrides=[f"{{hexarotor: {{rotor_speed_max: {HOVER_SPEED - 1}}}}}"])


def test_softest_wall_is_the_hand_computed_bound():
    pad = dict(damping=123.0, width=0.04, thickness=0.02, nominal_force=5.0)
    _, _, depth = HydroelasticFromKelvinVoigt(stiffness=SOFTEST_WALL * 1.001, **pad)
    assert 0.0099 < depth < 0.01  # reachable, just inside the half thickness
    with pytest.raises(ValueError, match="K must exceed 214.3"):
        HydroelasticFromKelvinVoigt(stiffness=SOFTEST_WALL * 0.999, **pad)
    LoadScenario("wind_45", overrides=[f"{{wall: {{stiffness: {SOFTEST_WALL * 1.001}}}}}"])
    with pytest.raises(ConfigError, match="wall.stiffness"):
        LoadScenario("wind_45", overrides=[f"{{wall: {{stiffness: {SOFTEST_WALL * 0.999}}}}}"])


def test_seed_limits_are_numpys():
    with pytest.raises(ValueError):
        np.random.RandomState(-1)
    with pytest.raises(ValueError):
        np.random.RandomState(2**32)
    np.random.RandomState(2**32 - 1)
    assert LoadScenario("wind_45", overrides=[f"{{seed: {2**32 - 1}}}"]).seed == 2**32 - 1


def test_period_must_be_whole_plant_steps():
    """Commensurate clocks: k plant steps per update, or k updates per plant step (5 ms plant)."""
    for good in [0.01, 0.015, 0.0025, 0.005 / 3]:
        scenario = LoadScenario("wind_45", overrides=[f"{{controller: {{period: {good!r}}}}}"])
        assert scenario.controller.period == good
    LoadScenario("wind_45", overrides=["{plant: {time_step: 0.001}, controller: {period: 0.002}}"])
    for bad in ["{controller: {period: 0.003}}", "{controller: {period: 0.004}}",
                "{controller: {period: 0.0075}}"]:
        with pytest.raises(ConfigError, match="controller.period"):
            LoadScenario("wind_45", overrides=[bad])


def test_supported_approximations_are_those_drake_applies():
    from pydrake.multibody.plant import (
        ApplyMultibodyPlantConfig,
        MultibodyPlant,
        MultibodyPlantConfig,
    )

    from hexsep.scenario import SupportedContactApproximations

    names = SupportedContactApproximations()
    assert "lagged" in names and "sap" in names
    for name in names:  # Drake itself accepts every listed name ...
        config = MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation=name)
        ApplyMultibodyPlantConfig(config, MultibodyPlant(0.002))
        override = f"{{plant: {{discrete_contact_approximation: {name}}}}}"
        loaded = LoadScenario("wind_45", overrides=[override]).plant
        assert loaded.discrete_contact_approximation == name
    with pytest.raises(RuntimeError):  # ... and refuses the name hexsep refuses
        ApplyMultibodyPlantConfig(
            MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation="bogus"),
            MultibodyPlant(0.002))


def test_tip_limit_is_the_rod_length():
    LoadScenario("wind_45", overrides=["{wall: {position_y: 0.51}}"])
    with pytest.raises(ConfigError, match="wall.position_y"):
        LoadScenario("wind_45", overrides=["{wall: {position_y: 0.5}}"])
    with pytest.raises(ConfigError, match="wall.position_y"):
        LoadScenario("wind_45",
                     overrides=["{hexarotor: {rod_length: 0.8}, wall: {position_y: 0.7}}"])


# Interruptions -------------------------------------------------------------------------------
SHORT = ("duration: 10.0\n"
         "trajectory: {takeoff_duration: 3.0, hover_duration: 4.0, approach_duration: 2.0,\n"
         "             sinus1_duration: 3.0, sinus2_duration: 4.0, square_duration: 4.0}\n"
         "separation: {calibration_duration: 3.0}\n")


@pytest.fixture
def short_scenarios(tmp_path):
    folder = tmp_path / "scenarios"
    folder.mkdir()
    for name in ("a", "b", "c"):
        (folder / f"{name}.yaml").write_text(f"seed: {ord(name)}\n" + SHORT)
    return folder


def _default_sigint():
    """In the child before exec: SIGINT back to its default. A shell without job control
    starts a background job (`pytest ... &`) with SIGINT ignored, an ignored signal stays
    ignored across exec, and Python then installs no KeyboardInterrupt handler: the child
    would not see the Ctrl-C these tests send, whatever hexsep does."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args, env=None, **kwargs):
    return subprocess.Popen([*HEXSEP, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, **(env or {})}, start_new_session=True,
                            preexec_fn=_default_sigint, text=True, **kwargs)


def _read_until(stream, text: str, limit: float = 120.0) -> str:
    """Reads ``stream`` until regex ``text`` matches (a guard, not a timing: fails after
    ``limit`` seconds)."""
    seen, start = "", time.monotonic()
    while not re.search(text, seen):
        chunk = os.read(stream.fileno(), 4096).decode(errors="replace")
        assert chunk and time.monotonic() - start < limit, seen
        seen += chunk
    return seen


def test_ctrl_c_in_simulate_prints_one_line_and_exits_130(tmp_path):
    process = _start(["simulate", "--duration", "60", "--no-record", "--no-plots",
                      "--out", str(tmp_path / "run")])
    _read_until(process.stderr, r" [1-9]\.\d/60\.0 sim s")  # the bar: past 1 simulated s
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C signals the terminal's process group
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("interrupted at t = ") and last.endswith(" s")
    assert 1.0 <= float(last.split("=")[1].split()[0]) < 60.0


def _children(pid: int) -> list[int]:
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _all_gone(pids: list[int], limit: float = 10.0) -> bool:
    """Whether every process in ``pids`` has exited within ``limit`` seconds."""
    deadline = time.monotonic() + limit
    while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return not any(_alive(pid) for pid in pids)


def test_ctrl_c_in_sweep_keeps_finished_runs_and_the_rerun_finishes(tmp_path, short_scenarios):
    env = {"HEXSEP_SCENARIOS": str(short_scenarios)}
    out = tmp_path / "sweep"
    process = _start(["sweep", "--jobs", "1", "--no-plots", "--quiet", "--out", str(out)], env)
    _read_until(process.stdout, ": done in")  # one scenario finished, the next one running
    workers = _children(process.pid)
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "Traceback" not in err  # neither the sweep's nor a worker's
    assert err.strip().splitlines()[-1] == "interrupted: 1 of 3 scenarios done"
    assert _all_gone(workers)
    finished = [d for d in out.iterdir() if (d / "summary.json").is_file()]
    assert len(finished) == 1
    assert json.loads((finished[0] / "summary.json").read_text())["run_key"]
    # The rerun reuses the finished run and runs the two others (the unfinished one included).
    rerun = subprocess.run([*HEXSEP, "sweep", "--jobs", "2", "--no-plots", "--quiet",
                            "--out", str(out)], env={**os.environ, **env}, capture_output=True,
                           text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{finished[0].name}: skipped" in rerun.stdout
    assert rerun.stdout.count(": done in") == 2


def test_sigkilled_sweep_leaves_no_worker_behind(tmp_path, short_scenarios):
    process = _start(["sweep", "--jobs", "2", "--no-plots", "--quiet", "--duration", "20",
                      "--out", str(tmp_path / "sweep")],
                     {"HEXSEP_SCENARIOS": str(short_scenarios)})
    start = time.monotonic()
    while len(_children(process.pid)) < 3 and time.monotonic() - start < 60:  # 2 + tracker
        time.sleep(0.1)
    workers = _children(process.pid)
    assert len(workers) >= 2
    process.kill()
    process.wait(timeout=30)  # not communicate(): live workers would hold its pipes open
    _all_gone(workers)  # a few seconds at most: the watchdog polls every 0.5 s
    alive = [pid for pid in workers if _alive(pid)]
    for pid in alive:  # do not leave them to the next test
        os.kill(pid, signal.SIGKILL)
    process.stdout.close()
    process.stderr.close()
    assert alive == []


# The sweep's skip key ------------------------------------------------------------------------
def test_sweep_skips_only_a_complete_run_of_the_same_scenario_code_and_flags(
        tmp_path, short_scenarios, monkeypatch):
    import hexsep.studies.runner as sweep

    monkeypatch.setenv("HEXSEP_SCENARIOS", str(short_scenarios))
    out = tmp_path / "sweep"
    quick = ("{duration: 3.0}",)

    def status(**kwargs):
        return sweep.run_scenario("a", out, overrides=quick, **{"plots": False, **kwargs})["status"]

    assert status() == "done"
    assert status() == "skipped"
    assert status(plots=True) == "done"  # --no-plots changes the files: not the same run
    assert status(plots=True) == "skipped"
    summary_path = out / "a" / "summary.json"
    # A run made by older hexsep code (another source hash) is rerun.
    monkeypatch.setattr(sweep, "source_hash", lambda: "0" * 64)
    assert status(plots=True) == "done"
    monkeypatch.undo()
    monkeypatch.setenv("HEXSEP_SCENARIOS", str(short_scenarios))
    assert status(plots=True) == "done"
    # A summary without a run key (written before this check existed) is not trusted.
    summary = json.loads(summary_path.read_text())
    del summary["run_key"]
    summary_path.write_text(json.dumps(summary))
    assert status(plots=True) == "done"
    # A folder missing a file its summary lists is not complete.
    (out / "a" / "position.png").unlink()
    assert status(plots=True) == "done"
    assert (out / "a" / "position.png").is_file()


def test_a_run_stopped_half_way_is_not_taken_for_finished(tmp_path, short_scenarios,
                                                          monkeypatch):
    import hexsep.studies.runner as sweep

    monkeypatch.setenv("HEXSEP_SCENARIOS", str(short_scenarios))
    out = tmp_path / "sweep"
    quick = ("{duration: 3.0}",)
    assert sweep.run_scenario("b", out, overrides=quick, plots=False)["status"] == "done"
    before = {p.name: p.read_bytes() for p in (out / "b").iterdir()}
    key = sweep.finished_key(out / "b")

    def stops_half_way(scenario, *, out_dir, **kwargs):
        (Path(out_dir) / "timeseries.csv").write_text("t [s]\n0.0\n")  # a partial file
        raise RuntimeError("worker lost")

    monkeypatch.setattr(hexsep.simulate, "Simulate", stops_half_way)
    assert sweep.run_scenario("b", out, overrides=quick, plots=False,
                              force=True)["status"] == "failed"
    # The run is staged: the partial file never reaches the folder, which keeps the earlier
    # whole run (its own summary, series and key), and nothing else is left beside it.
    assert {p.name: p.read_bytes() for p in (out / "b").iterdir()} == before
    assert sweep.finished_key(out / "b") == key is not None
    assert [p.name for p in out.iterdir()] == ["b"]
    monkeypatch.undo()
    monkeypatch.setenv("HEXSEP_SCENARIOS", str(short_scenarios))
    assert sweep.run_scenario("b", out, overrides=quick, plots=False)["status"] == "skipped"


# A failed in-loop fit ------------------------------------------------------------------------
def test_a_failed_in_loop_fit_keeps_the_methods_that_do_not_need_it():
    from hexsep.separation import ESTIMATORS, SeparationError
    from hexsep.separation.stream import register_estimator
    from hexsep.separation.thesis import ThesisEstimator

    @register_estimator("test-always-fails")
    class AlwaysFails(ThesisEstimator):
        def fit(self, prio, cali):
            raise SeparationError("this method never fits")

    try:
        run = Simulate(LoadScenario("wind_45", overrides=[
            "{duration: 16.0, separation: {method: test-always-fails, calibration_duration: 3.0}}",
            "{trajectory: {takeoff_duration: 3.0, hover_duration: 4.0, approach_duration: 2.0,"
            " sinus1_duration: 3.0, sinus2_duration: 4.0, square_duration: 0.0}}"]), plots=False)
    finally:
        ESTIMATORS.pop("test-always-fails", None)
    summary, s = run.summary, run.series
    assert not summary["separation"]["fitted"]
    assert "this method never fits" in summary["separation"]["failure"]
    methods = summary["methods"]
    assert "this method never fits" in methods["test-always-fails"]["failure"]
    assert "total" in methods["thesis"] and "total" in methods["centred"]
    # hover_baseline by hand: F_obse minus the hover mean, against the truth, over state-3.
    interaction = s["phase"] == 2
    assert interaction.sum() > 20
    prio = run.separator_state.F_prio
    error = s["F_obse"][interaction] - prio.mean(axis=0) - s["F_inte"][interaction]
    assert methods["hover_baseline"]["total"] == pytest.approx(
        np.sqrt(np.sum(np.mean(error**2, axis=0))), rel=1e-9)


# --- studies end the way their runs did ------------------------------------------------------

class _Done:
    def __init__(self, record):
        self.record = record

    def result(self):
        return self.record


def _every_run_fails(monkeypatch):
    import hexsep.studies.runner

    def failing(jobs, calls, function=None):
        for args, kwargs in calls:
            yield args[0], _Done({"key": args[0], "name": kwargs.get("name", args[0]),
                                  "seed": kwargs.get("seed", 0),
                                  "seed_index": kwargs.get("seed_index", 0),
                                  "out_dir": str(Path(args[1]) / args[0]), "status": "failed",
                                  "wall_time": 0.0, "error": "RuntimeError: the wall fell"})

    monkeypatch.setattr(hexsep.studies.runner, "local_futures", failing)


def test_a_compare_whose_runs_all_fail_reports_them_and_exits_1(tmp_path, capsys,
                                                                monkeypatch):
    _every_run_fails(monkeypatch)
    out = tmp_path / "cmp"
    assert main(["compare", "--scenarios", "wind_45", "gust_45", "--seeds", "1", "--out",
                 str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [f"{name}/s0: failed: RuntimeError: the wall fell"
                                for name in ("wind_45", "gust_45")]
    assert (out / "REPORT.md").is_file() and (out / "compare.json").is_file()


def test_the_ranking_of_a_study_without_a_finished_run_has_no_rank():
    from hexsep.studies.compare.run import aggregate, ranking

    rows = ranking(aggregate([], ["thesis", "lever_arm"]), ["thesis", "lever_arm"])
    assert [(r["method"], r["rank"], r["same_as"]) for r in rows] == [
        ("thesis", None, None), ("lever_arm", None, None)]


@pytest.mark.parametrize("failures", [[], [{"scenario": "wind_45", "variant": "truth",
                                            "seed": 0, "status": "failed",
                                            "error": "RuntimeError: the wall fell"}]])
def test_the_closed_loop_compare_ends_cleanly(tmp_path, capsys, monkeypatch, failures):
    import hexsep.studies.force_control.run

    def study(names, out, **options):
        return {"rows": [], "failures": failures, "targets": [], "runs": []}

    monkeypatch.setattr(hexsep.studies.force_control.run, "run_force_comparison", study)
    code = main(["compare", "--closed-loop", "--scenarios", "wind_45", "--seeds", "1", "--out",
                 str(tmp_path / "fc"), "--quiet"])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert code == (1 if failures else 0)
    assert err.splitlines() == (["wind_45/truth/seed 0: failed: RuntimeError: the wall fell"]
                                if failures else [])


def test_a_closed_loop_compare_whose_runs_all_fail_reports_them_and_exits_1(tmp_path, capsys,
                                                                            monkeypatch):
    _every_run_fails(monkeypatch)
    out = tmp_path / "fc"
    assert main(["compare", "--closed-loop", "--scenarios", "wind_45", "--seeds", "1",
                 "--methods", "thesis", "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.splitlines()
    assert lines and all(line.startswith("wind_45/") and line.endswith(
        ": failed: RuntimeError: the wall fell") for line in lines), err
    assert "## Runs that did not finish" in (out / "REPORT.md").read_text()
