"""The command line and the scripts, each run with a tiny duration."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hexsep.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_simulate_writes_and_reports(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(
        [
            "simulate",
            "--scenario",
            "no_disturbance",
            "--duration",
            "0.5",
            "--out",
            str(out),
            "--quiet",
            "--no-plots",
            "--record",
            str(tmp_path / "r.html"),
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "real-time factor" in printed and str(out / "summary.json") in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "no_disturbance" and summary["simulated_time"] == 0.5
    assert (tmp_path / "r.html").stat().st_size > 10_000


def test_set_overrides_reach_the_scenario(tmp_path):
    out = tmp_path / "run"
    assert (
        main(
            [
                "simulate",
                "--duration",
                "0.2",
                "--out",
                str(out),
                "--quiet",
                "--no-plots",
                "--no-record",
                "--set",
                "{seed: 42}",
                "--set",
                "{wind: {angle_deg: 10}}",
            ]
        )
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "wind_45" and summary["seed"] == 42


@pytest.mark.parametrize(
    "args, message",
    [
        (["--scenario", "nope"], "unknown scenario 'nope'"),
        (["--duration", "0"], "--duration must be > 0"),
        (["--set", "{hexarotor: {mass: -2.0}}"], "hexarotor.mass"),
        (["--set", "{bogus: 1}"], "bogus"),
    ],
)
def test_bad_input_exits_2_naming_it(tmp_path, capsys, args, message):
    assert main(["simulate", "--out", str(tmp_path), "--quiet", *args]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "summary.json").exists()


def test_divergence_exits_3_and_keeps_results(tmp_path, capsys):
    code = main(
        [
            "simulate",
            "--scenario",
            "wind_0",
            "--set",
            "{wind: {constant: 400.0}}",
            "--duration",
            "10",
            "--out",
            str(tmp_path),
            "--quiet",
            "--no-record",
        ]
    )
    assert code == 3
    assert "diverged at t =" in capsys.readouterr().err
    assert json.loads((tmp_path / "summary.json").read_text())["diverged"] is not None


def test_no_command_prints_help(capsys):
    assert main([]) == 2
    assert "simulate" in capsys.readouterr().out


def test_bench_separation_script(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            str(ROOT / "scripts" / "bench_separation.py"),
            "--repeats",
            "2",
            "--calls",
            "50",
            "--json",
            str(tmp_path / "b.json"),
        ],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert "fit (300 x 3 cali" in result.stdout
    figures = json.loads((tmp_path / "b.json").read_text())
    assert 0 < figures["fit_median_s"] < 10 and figures["block_output_s"] > 0


def test_measure_block_figures_script():
    result = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "measure_block_figures.py")],
        capture_output=True, text=True, check=True, timeout=300,
    )
    lines = result.stdout.splitlines()
    assert lines[0].startswith("wall: effective stiffness between 4 and 6 N:")
    assert "free-flight" in lines[1] and "ContactResults" in lines[2]


def test_bench_subcommand_takes_its_own_options(tmp_path):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--no-sweep", "--out", str(out)]) == 0
    figures = json.loads(out.read_text())
    assert figures["quick"] is True
