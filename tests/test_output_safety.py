"""Output safety: every output path checked before anything runs, a folder always one whole
result or none, never a file hexsep did not write deleted (docs/reliability.md)."""

import errno
import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest

import hexsep.plots
import hexsep.simulate
from hexsep.cli import main
from hexsep.studies.runner import finished_key
from tests.test_logs import flight, write_csv


@pytest.fixture
def nothing_built(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a closed loop was built although an output path is bad")

    monkeypatch.setattr(hexsep.simulate, "MakeClosedLoop", refuse)


def one_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    return lines[0]


def tree(folder: Path) -> dict:
    """{relative path: bytes} of every file under ``folder``: an independent snapshot."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.fixture
def log_csv(tmp_path):
    t = np.arange(0.0, 40.0, 0.05)
    return write_csv(tmp_path / "flight.csv", t, flight(t))


def separate(log, out, *extra):
    return main(["separate", str(log), "--out", str(out), "--quiet", "--no-plots",
                 "--method", "hover_baseline", *map(str, extra)])


def test_separate_never_deletes_a_users_folder(tmp_path, log_csv, capsys):
    flights = tmp_path / "flights"
    (flights / "sub").mkdir(parents=True)
    (flights / "notes.txt").write_text("mine")
    (flights / "sub" / "photo.jpg").write_bytes(b"\xff\xd8")
    before = tree(flights)
    assert separate(log_csv, flights) == 2
    line = one_error(capsys)
    assert "--out" in line and "did not write" in line
    assert tree(flights) == before


def test_separate_refuses_its_own_input_as_out(tmp_path, log_csv, capsys):
    before = log_csv.read_bytes()
    assert separate(log_csv, log_csv) == 2
    assert "input" in one_error(capsys)
    assert log_csv.read_bytes() == before
    assert separate(log_csv, tmp_path) == 2  # the folder holding the log
    assert "input" in one_error(capsys)
    assert log_csv.read_bytes() == before


def test_separate_twice_into_its_own_folder_replaces_only_its_files(tmp_path, log_csv,
                                                                    capsys):
    out = tmp_path / "out"
    assert separate(log_csv, out) == 0
    (out / "my_notes.txt").write_text("kept")  # a user's file added afterwards
    assert separate(log_csv, out, "--seed", "3") == 0
    assert (out / "my_notes.txt").read_text() == "kept"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["options"]["seed"] == 3
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]


@pytest.mark.parametrize("case", ["out_is_a_file", "record_is_a_folder", "bag_is_out",
                                  "out_under_a_file", "out_not_writable"])
def test_simulate_refuses_bad_outputs_before_running(tmp_path, capsys, nothing_built, case,
                                                     monkeypatch):
    args = ["simulate", "--quiet", "--no-plots", "--duration", "0.2"]
    if case == "out_is_a_file":
        (tmp_path / "f").write_text("x")
        args += ["--out", str(tmp_path / "f"), "--no-record"]
    elif case == "record_is_a_folder":
        (tmp_path / "rec").mkdir()
        args += ["--out", str(tmp_path / "out"), "--record", str(tmp_path / "rec")]
    elif case == "bag_is_out":
        args += ["--out", str(tmp_path / "out"), "--no-record", "--bag", str(tmp_path / "out")]
    elif case == "out_under_a_file":  # cannot be written, as root too
        (tmp_path / "f").write_text("x")
        args += ["--out", str(tmp_path / "f" / "run"), "--no-record"]
    else:
        locked = tmp_path / "ro"
        locked.mkdir()
        locked.chmod(0o555)
        if os.access(locked, os.W_OK):  # root: writes anywhere; the denial is faked
            real = os.access
            monkeypatch.setattr(os, "access", lambda path, mode, **kw: False if Path(
                path) == locked and mode & os.W_OK else real(path, mode, **kw))
        args += ["--out", str(locked / "run"), "--no-record"]
    assert main(args) == 2
    line = one_error(capsys)
    assert any(w in line for w in ("--out", "--record", "--bag"))
    if case == "out_under_a_file":
        assert "is a file, not a folder" in line
    if case == "out_not_writable":
        assert "not writable" in line


def test_sweep_and_compare_refuse_a_file_as_out(tmp_path, capsys):
    (tmp_path / "f").write_text("x")
    assert main(["sweep", "--scenarios", "wind_45", "--out", str(tmp_path / "f"),
                 "--quiet"]) == 2
    assert "a folder is needed" in one_error(capsys)
    assert main(["compare", "--scenarios", "wind_45", "--seeds", "1", "--out",
                 str(tmp_path / "f"), "--quiet"]) == 2
    assert "a folder is needed" in one_error(capsys)
    assert (tmp_path / "f").read_text() == "x"


def test_an_interrupted_write_keeps_the_earlier_run_whole(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    args = ["simulate", "--out", str(out), "--quiet", "--no-record", "--duration", "0.3",
            "--no-plots"]
    assert main(args) == 0
    before = tree(out)

    def stop_half_way(result, folder):
        (Path(folder) / "position.png").write_bytes(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(hexsep.plots, "PlotRun", stop_half_way)
    assert main([*args[:-1], "--set", "{seed: 7}"]) == 130  # with plots, a new seed
    assert tree(out) == before  # the old summary with its own time series, nothing new
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run")]


def test_a_truncated_time_series_is_not_a_finished_run(tmp_path):
    out = tmp_path / "run"
    assert main(["simulate", "--out", str(out), "--quiet", "--no-record", "--no-plots",
                 "--duration", "0.3"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    summary["run_key"] = "k"
    (out / "summary.json").write_text(json.dumps(summary))
    assert finished_key(out) == "k"
    data = (out / "timeseries.csv").read_bytes()
    (out / "timeseries.csv").write_bytes(data[: len(data) // 2])
    assert finished_key(out) is None


def test_a_second_writer_is_refused(tmp_path, log_csv, capsys):
    from hexsep.outputs import output_lock

    out = tmp_path / "out"
    with output_lock(out):
        assert separate(log_csv, out) == 2
        assert "another hexsep" in one_error(capsys)
    assert not out.exists()
    assert separate(log_csv, out) == 0  # the lock is gone with its holder
    assert not (tmp_path / ".out.lock").exists()


def test_sigterm_unwinds_like_ctrl_c(tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"

    def terminated_while_plotting(result, folder):
        (Path(folder) / "position.png").write_bytes(b"half")
        os.kill(os.getpid(), signal.SIGTERM)
        raise AssertionError("SIGTERM did not interrupt")

    def unhandled(signum, frame):  # what runs if hexsep installs no handler of its own
        raise AssertionError("hexsep does not handle SIGTERM")

    monkeypatch.setattr(hexsep.plots, "PlotRun", terminated_while_plotting)
    previous = signal.signal(signal.SIGTERM, unhandled)
    try:
        code = main(["simulate", "--out", str(out), "--quiet", "--no-record", "--duration",
                     "0.3"])
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert code == 143
    assert capsys.readouterr().err.strip() == "terminated (SIGTERM)"
    assert not out.exists() and not list(tmp_path.iterdir())  # no temporary files left


# --- one owner of outputs -------------------------------------------------------------------

def test_a_summary_with_a_files_list_does_not_make_a_folder_hexsep_s(tmp_path, log_csv, capsys):
    other = tmp_path / "model"
    other.mkdir()
    (other / "data.csv").write_text("a,b\n1,2\n")
    (other / "model.pt").write_bytes(b"weights")
    (other / "summary.json").write_text(json.dumps({"files": ["data.csv", "model.pt"],
                                                    "epochs": 3}))
    before = tree(other)
    assert separate(log_csv, other) == 2
    assert "did not write" in one_error(capsys)
    assert tree(other) == before


def test_a_folder_hexsep_wrote_carries_its_marker_and_is_taken_again(tmp_path, log_csv):
    from hexsep import __version__
    from hexsep.outputs import MARKER, is_hexsep_folder

    out = tmp_path / "out"
    assert separate(log_csv, out) == 0
    assert (out / MARKER).read_text() == f"hexsep {__version__}\n"
    (out / MARKER).unlink()  # an older hexsep's folder: its summary has hexsep's own keys
    assert is_hexsep_folder(out)
    summary = json.loads((out / "summary.json").read_text())
    (out / "summary.json").write_text(json.dumps({"files": summary["files"]}))
    assert not is_hexsep_folder(out)


@pytest.fixture
def nothing_run(monkeypatch):
    import hexsep.studies.bench.run
    import hexsep.studies.experiments.run
    import hexsep.studies.runner

    def refuse(*args, **kwargs):
        raise AssertionError("the study ran although an output path is bad")

    for name in ("local_futures", "dask_futures"):
        monkeypatch.setattr(hexsep.studies.runner, name, refuse)
    monkeypatch.setattr(hexsep.studies.experiments.run, "run_experiments", refuse)
    monkeypatch.setattr(hexsep.studies.bench.run, "collect", refuse)


@pytest.mark.parametrize("option", ["--out", "--report"])
def test_experiments_checks_both_outputs_before_running(tmp_path, capsys, nothing_run, option):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "REPORT.md").write_text("my report")
    (mine / "experiments.json").write_text('{"my": 1}')
    before = tree(mine)
    other = tmp_path / "new"
    out, report = (mine, other) if option == "--out" else (other, mine)
    assert main(["experiments", "--seeds", "1", "--quiet", "--out", str(out), "--report",
                 str(report)]) == 2
    line = one_error(capsys)
    assert option in line and "did not write" in line
    assert tree(mine) == before
    (tmp_path / "f").write_text("x")
    assert main(["experiments", "--out", str(other), "--report", str(tmp_path / "f")]) == 2
    assert "--report" in one_error(capsys)
    assert main(["experiments", "--out", str(other), "--report", str(other / "r")]) == 2
    assert "inside or around --out" in one_error(capsys)


@pytest.mark.parametrize("args", [["bench", "--out", "FOLDER"], ["bench", "--out", "FILE/b"],
                                  ["sweep", "--scenarios", "wind_45", "--out", "FILE/s"],
                                  ["compare", "--scenarios", "wind_45", "--seeds", "1", "--out",
                                   "FILE/c"],
                                  ["compare", "--closed-loop", "--scenarios", "wind_45",
                                   "--seeds", "1", "--out", "FILE/c"]])
def test_every_study_output_is_checked_before_running(tmp_path, capsys, nothing_run, args):
    (tmp_path / "folder").mkdir()
    (tmp_path / "file").write_text("x")
    args = [a.replace("FOLDER", str(tmp_path / "folder")).replace("FILE", str(tmp_path / "file"))
            for a in args]
    assert main([*args, "--quiet"] if args[0] != "bench" else args) == 2
    assert "--out" in one_error(capsys)
    assert (tmp_path / "file").read_text() == "x" and not list((tmp_path / "folder").iterdir())


def test_a_rerun_sweep_stopped_half_way_keeps_the_earlier_run_whole(tmp_path, monkeypatch):
    from hexsep.studies.runner import run_scenario

    first = run_scenario("wind_45", tmp_path, overrides=("{duration: 0.3}",), plots=False,
                         methods=False)
    assert first["status"] == "done"
    before = tree(tmp_path / "wind_45")

    def stopped(scenario, out_dir, **kwargs):
        (Path(out_dir) / "timeseries.csv").write_text("half")
        raise KeyboardInterrupt  # SIGTERM unwinds the same way

    monkeypatch.setattr(hexsep.simulate, "Simulate", stopped)
    with pytest.raises(KeyboardInterrupt):
        run_scenario("wind_45", tmp_path, overrides=("{duration: 0.4}",), plots=False,
                     methods=False)
    assert tree(tmp_path / "wind_45") == before  # its summary, scenario.yaml and series
    assert [p.name for p in tmp_path.iterdir()] == ["wind_45"]  # no temporary folder left


# --- I/O errors as one line -----------------------------------------------------------------

def one_io_error(capsys, path_part: str, cause: str) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("error: ") and path_part in lines[0] and cause in lines[0], err
    return lines[0]


def full_disk(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_a_full_disk_in_simulate_is_one_line_and_keeps_the_earlier_run(tmp_path, capsys,
                                                                       monkeypatch):
    out = tmp_path / "run"
    args = ["simulate", "--out", str(out), "--quiet", "--no-record", "--no-plots",
            "--duration", "0.3"]
    assert main(args) == 0
    before = tree(out)
    capsys.readouterr()
    monkeypatch.setattr(hexsep.simulate, "write_series", full_disk)
    assert main([*args, "--set", "{seed: 7}"]) == 1
    one_io_error(capsys, str(out), "ENOSPC")
    assert tree(out) == before
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_a_full_disk_in_separate_is_one_line_and_keeps_the_earlier_result(tmp_path, capsys,
                                                                          log_csv, monkeypatch):
    import importlib

    out = tmp_path / "out"
    assert separate(log_csv, out) == 0
    before = tree(out)
    capsys.readouterr()
    module = importlib.import_module("hexsep.logs.separate_log")  # the package re-exports a
    monkeypatch.setattr(module, "write_separated", full_disk)     # function of this name
    assert separate(log_csv, out, "--seed", "3") == 1
    one_io_error(capsys, str(out), "No space left on device")
    assert tree(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flight.csv", "out"]


@pytest.fixture
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "run"
    assert main(["simulate", "--out", str(out), "--quiet", "--no-record", "--no-plots",
                 "--duration", "0.3"]) == 0
    return out


def test_a_full_bag_database_is_one_line_and_leaves_no_bag(tmp_path, capsys, run_dir,
                                                           monkeypatch):
    import sqlite3

    from rosbags.rosbag2 import Writer

    def database_full(self, *args, **kwargs):  # what sqlite says when the disk is full
        raise sqlite3.OperationalError("database or disk is full")

    monkeypatch.setattr(Writer, "write", database_full)
    capsys.readouterr()
    assert main(["to-bag", str(run_dir), str(tmp_path / "bag")]) == 1
    one_io_error(capsys, str(tmp_path / "bag"), "ENOSPC")
    assert not list(tmp_path.iterdir())


def test_the_bag_s_data_file_has_its_final_name(tmp_path, run_dir):
    import yaml

    bag = tmp_path / "flight_bag"
    assert main(["to-bag", str(run_dir), str(bag)]) == 0
    assert sorted(p.name for p in bag.glob("*.db3")) == ["flight_bag.db3"]
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["relative_file_paths"] == ["flight_bag.db3"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_a_long_output_name_is_written_and_a_too_long_one_refused(tmp_path, log_csv, capsys):
    from hexsep.outputs import name_max

    limit = name_max(tmp_path)
    longest = tmp_path / ("r" * limit)  # valid: the lock and staging names must not break it
    assert separate(log_csv, longest) == 0
    assert (longest / "summary.json").is_file()
    assert separate(log_csv, longest, "--seed", "2") == 0  # rerun: replaced in place
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["flight.csv", longest.name])
    too_long = tmp_path / ("r" * (limit + 1))
    assert separate(log_csv, too_long) == 2
    assert f"more than the {limit} the file system allows" in one_error(capsys)


@pytest.mark.parametrize("same", [True, False])
def test_experiments_report_beside_or_equal_to_out_and_its_failed_runs(tmp_path, capsys,
                                                                       monkeypatch, same):
    import hexsep.studies.experiments.run
    from tests.test_experiments_study import result as made_result

    def study(out_dir, **kwargs):  # what the study leaves in --out, one run failed
        made = {**made_result(1.1), "failed": [{"key": "exp3/s0", "status": "failed",
                                                "error": "RuntimeError: the wall fell"}]}
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        (Path(out_dir) / "experiments.json").write_text(json.dumps(made))
        (Path(out_dir) / "REPORT.md").write_text("report")
        return made

    monkeypatch.setattr(hexsep.studies.experiments.run, "run_experiments", study)
    out = tmp_path / "exp"
    report = out if same else tmp_path / "report"
    code = main(["experiments", "--seeds", "1", "--quiet", "--out", str(out), "--report",
                 str(report)])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    assert code == 1 and captured.err.splitlines() == [
        "exp3/s0: failed: RuntimeError: the wall fell"]
    assert f"wrote {report / 'REPORT.md'}" in captured.out
    assert (report / "REPORT.md").is_file() and (report / "experiments.json").is_file()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_a_file_name_near_the_limit_is_written_whole(tmp_path):
    """The temporary file beside a result must fit the name limit whenever the result's
    own name does (a 254-character name: mkstemp's prefix and tail would add 14)."""
    from hexsep.results import write_text

    name = "a" * 250 + ".csv"
    write_text(tmp_path / name, "t,F\n0,1\n")
    assert (tmp_path / name).read_text() == "t,F\n0,1\n"
    assert [p.name for p in tmp_path.iterdir()] == [name]  # no temporary left
