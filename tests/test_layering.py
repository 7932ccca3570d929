"""Architecture rules that span packages: pure cores never import rclpy; one source of topic names."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros2_ws" / "src"
# Modules allowed to import rclpy: the thin ROS edge (nodes, the recorder node) only. The
# command-source node wraps the pure quad_bringup.command_source, the live view
# (foxglove_bridge) the pure quad_msgs_py.views; quad run's progress bar (progress_monitor) only reads the graph.
ROS_EDGE = {"node.py", "recorder.py", "feedforward_node.py", "in_process.py", "command_source_node.py", "foxglove_bridge.py", "progress_monitor.py"}


def core_modules() -> list[str]:
    """Every package module except the ROS edge, as dotted names."""
    names = []
    for path in sorted(SRC.glob("*/*/**/*.py")):
        package_dir = path.relative_to(SRC).parts[0]
        rel = path.relative_to(SRC / package_dir)
        if rel.parts[0] != package_dir or path.name in ROS_EDGE or path.name == "__main__.py":
            continue
        names.append(".".join(rel.with_suffix("").parts).removesuffix(".__init__"))
    return names


CORE_MODULES = core_modules()


_PROBE = """
import importlib, importlib.abc, json, sys

class NoRclpy(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "rclpy" or name.startswith("rclpy."):
            raise ImportError("rclpy is banned in the pure core")
        return None

sys.meta_path.insert(0, NoRclpy())
offenders = {}
for module in json.loads(sys.argv[1]):
    try:
        importlib.import_module(module)
    except ImportError as exc:
        offenders[module] = str(exc)
print(json.dumps(offenders))
"""


def test_core_modules_do_not_import_rclpy():
    # One interpreter with rclpy made unimportable: any core module that imports it at
    # import time (directly or through another module) fails and is reported.
    import json

    result = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(CORE_MODULES)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    offenders = json.loads(result.stdout.strip().splitlines()[-1])
    assert len(CORE_MODULES) > 30
    assert offenders == {}, offenders


def test_the_probe_catches_a_module_that_imports_rclpy():
    import json

    result = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(["quad_sim.node"])], capture_output=True, text=True, timeout=120)
    assert "quad_sim.node" in json.loads(result.stdout.strip().splitlines()[-1])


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
