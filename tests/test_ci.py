"""``.ci/run``: a failed apt install fails CI (CI=true) and only warns on a developer's machine.

The script is copied into a temporary tree and run with stub ``apt-get`` (always failing) and
``python3`` (recording its call, then stopping the script) first on PATH, so nothing is
installed and the real venv is not touched.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def ci_tree(tmp_path):
    (tmp_path / ".ci").mkdir()
    for name in ("run", "apt-packages.txt"):
        shutil.copy2(ROOT / ".ci" / name, tmp_path / ".ci" / name)
    stubs = tmp_path / "stubs"
    stubs.mkdir()
    (stubs / "apt-get").write_text("#!/bin/sh\necho 'E: no network' >&2\nexit 100\n")
    (stubs / "python3").write_text(f"#!/bin/sh\necho \"$@\" >> {tmp_path / 'python_calls'}\n"
                                   "exit 1\n")
    # The interpreters .ci/run looks for (python3.11, python3.12, pyenv's) fail, so it falls
    # back on the stub python3 for 3.11 and skips 3.12.
    for name in ("python3.11", "python3.12"):
        (stubs / name).write_text("#!/bin/sh\nexit 1\n")
    (stubs / "pyenv").write_text(f"#!/bin/sh\necho {tmp_path / 'no-pyenv'}\n")
    for stub in stubs.iterdir():
        stub.chmod(0o755)
    return tmp_path


def run_ci(tree: Path, ci: str | None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env["PATH"] = f"{tree / 'stubs'}:/usr/bin:/bin"
    if ci is not None:
        env["CI"] = ci
    return subprocess.run(["bash", str(tree / ".ci" / "run")], capture_output=True, text=True,
                          env=env, timeout=60)


def test_failed_apt_install_fails_in_ci(ci_tree):
    result = run_ci(ci_tree, "true")
    assert result.returncode == 1, result.stderr
    assert "error: apt-get could not install: graphviz chromium" in result.stderr
    assert not (ci_tree / "python_calls").exists()  # stopped before the venv and the tests


@pytest.mark.parametrize("ci", [None, "false"])
def test_failed_apt_install_only_warns_on_a_developer_machine(ci_tree, ci):
    result = run_ci(ci_tree, ci)
    assert "warning: apt-get could not install" in result.stderr
    assert "error: apt-get" not in result.stderr
    # It went on to the next step (the stub python3, or whichever command comes next).
    assert (ci_tree / "python_calls").exists() or "not found" in result.stderr


TOOL_TEST = """
from required_tools import needs_tool

@needs_tool(False, "frobnicator is not installed")
def test_needs_the_frobnicator():
    pass
"""


@pytest.mark.parametrize("ci, outcome", [("true", "1 failed"), ("", "1 skipped")])
def test_missing_tool_fails_only_in_ci(tmp_path, ci, outcome):
    (tmp_path / "test_tool.py").write_text(TOOL_TEST)
    env = {**os.environ, "CI": ci, "PYTHONPATH": str(ROOT / "tests")}
    result = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                             "--rootdir", str(tmp_path), str(tmp_path / "test_tool.py")],
                            capture_output=True, text=True, env=env, timeout=120)
    assert outcome in result.stdout, result.stdout
    if ci:
        assert "CI=true, so this test may not skip" in result.stdout
