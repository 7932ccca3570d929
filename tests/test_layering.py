"""Architecture rules that span packages: pure cores never import rclpy; one source of topic names."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros2_ws" / "src"
CORE_MODULES = [
    "quad_sim", "quad_sim.dynamics", "quad_sim.faults", "quad_sim.sensors", "quad_sim.linearisation",
    "quad_sim.simulation", "quad_sim.params", "quad_sim.kinematics",
    "quad_msgs_py.topics", "quad_bringup.scenario",
]


@pytest.mark.parametrize("module", CORE_MODULES)
def test_core_module_does_not_import_rclpy(module):
    code = f"import sys, {module}; sys.exit(3 if 'rclpy' in sys.modules else 0)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, f"{module} pulls in rclpy: {result.stderr[-500:]}"


def test_no_topic_string_outside_the_contract():
    # Every node takes topic names from quad_msgs_py.topics; a literal "/quad/..." or
    # "/clock" elsewhere in package code is a second source of truth.
    pattern = re.compile(r"""["'](/quad/[\w/]+|/clock|/diagnostics)["']""")
    offenders = []
    for path in SRC.glob("*/*/**/*.py"):
        if path.name == "topics.py" or "/test/" in str(path):
            continue
        for lineno, line in enumerate(path.read_text().splitlines(), 1):
            if pattern.search(line):
                offenders.append(f"{path.relative_to(ROOT)}:{lineno}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


def test_readme_quick_start_is_two_commands_and_ci_runs_the_test_one():
    text = (ROOT / "README.md").read_text()
    block = text.split("## Quick start", 1)[1].split("```", 2)[1]
    commands = [line for line in block.splitlines()[1:] if line.strip()]
    assert commands == ["./quad run", "./quad test"]
    assert "exec ./quad test" in (ROOT / ".ci" / "run").read_text()
