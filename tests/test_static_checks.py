"""Static checks in the test suite, so `./quad test` and CI fail on a finding.

ruff lints and format-checks the repository (ruff.toml), mypy type-checks quad_msgs_py,
quad_sim and quad_fdd strictly (mypy.ini). Both run offline from the repository root with
the pinned versions of the venv. The probes check that the configuration is live: a
violation introduced into a checked package is reported.
"""

import subprocess
import sys
from pathlib import Path

import pytest

from quad_bringup.launcher import die_with_parent

ROOT = Path(__file__).resolve().parents[1]
# Generous: mypy's cold run takes ~6 s on an idle machine; this only stops a hung checker.
TIMEOUT_S = 300


def run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m <args>`` in the repository root; text output, no network."""
    return subprocess.run(
        [sys.executable, "-m", *args],
        cwd=ROOT,
        input=stdin,
        stdin=None if stdin is not None else subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        check=False,
        preexec_fn=die_with_parent,
    )


def test_ruff_check_finds_nothing():
    result = run("ruff", "check", "--no-cache", "--output-format", "concise", ".")
    assert result.returncode == 0, result.stdout + result.stderr


def test_ruff_format_would_change_nothing():
    result = run("ruff", "format", "--no-cache", "--check", ".")
    assert result.returncode == 0, "run `ruff format` on:\n" + result.stdout + result.stderr


def test_mypy_strict_finds_nothing():
    # mypy's own cache (.mypy_cache/, ignored by git): ~1 s warm, ~6 s cold (a fresh clone).
    result = run("mypy")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Success: no issues found" in result.stdout
    for package in ("quad_msgs_py", "quad_sim", "quad_fdd"):  # mypy.ini's files: a package dropped from it fails here
        assert f"ros2_ws/src/{package}/{package}" in (ROOT / "mypy.ini").read_text()


@pytest.mark.parametrize(
    ("source", "code"),
    [
        ("import os\n", "F401"),  # pyflakes: unused import
        ("def f(x=[]):\n    return x\n", "B006"),  # bugbear: mutable default
        ("import numpy\nimport math\n", "I001"),  # import order
        ("from typing import List\n\nx: List[int] = []\n", "UP006"),  # pyupgrade to 3.11
        ("x = '" + "a" * 170 + "'\n", "E501"),  # the line length
    ],
)
def test_ruff_reports_a_violation_in_a_checked_package(source, code):
    result = run("ruff", "check", "--no-cache", "--output-format", "concise", "--stdin-filename", "ros2_ws/src/quad_sim/quad_sim/probe.py", "-", stdin=source)
    assert result.returncode == 1 and code in result.stdout, result.stdout + result.stderr


def test_ruff_format_reports_a_misformatted_file():
    result = run("ruff", "format", "--no-cache", "--check", "--stdin-filename", "ros2_ws/src/quad_fdd/quad_fdd/probe.py", "-", stdin="x = { 'a':1 }\n")
    assert result.returncode == 1, result.stdout + result.stderr


def test_mypy_strict_reports_an_unannotated_function_and_a_type_error(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("def f(x):\n    return x\n\n\nmass: str = 0.468\n")
    result = run("mypy", "--cache-dir", str(tmp_path / "cache"), str(probe))  # its own cache: the probe is no module of ours
    assert result.returncode == 1, result.stdout + result.stderr
    assert "[no-untyped-def]" in result.stdout and "[assignment]" in result.stdout, result.stdout
