"""A plain ``colcon build`` (no ``--symlink-install``) of the five packages, and a flight from its install space.

The editable venv of ``./quad`` runs the source tree; ROS users build with colcon and run
the install space, where the modules live under ``install/<pkg>/lib/python3.X/site-packages``
and the data files (gain files, ``designs.yaml``, scenarios, campaign specs) only exist
under ``install/<pkg>/share/<pkg>`` if ``setup.py`` installs them, found through the ament
index (:mod:`quad_msgs_py.package_data`). One build into a temporary directory (a few
seconds on an idle machine), then one short ``quad run --in-process`` flight with the
environment of the install's own ``setup.sh``, the venv's editable source paths removed
from ``sys.path``, and every quadft module checked to have come from the install space.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from quad_bringup.launcher import die_with_parent

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros2_ws" / "src"
PACKAGES = ("quad_msgs_py", "quad_sim", "quad_fdd", "quad_control", "quad_bringup")
#: Every console script, by package: the nodes (the command-source node and the live view too), the recorder, the replay and the CLI.
ENTRY_POINTS = {
    "quad_sim": {"sim_node"},
    "quad_fdd": {"fdd_node"},
    "quad_control": {"controller_node"},
    "quad_bringup": {"quad", "feedforward_node", "command_source_node", "foxglove_bridge", "recorder", "replay"},
    "quad_msgs_py": set(),
}
# Generous bounds for a loaded 2-core machine (the build takes ~7 s, the flight ~10 s idle):
# they only keep a hung build or flight from stalling the suite; nothing waits on wall time.
BUILD_TIMEOUT_S = 600
FLIGHT_TIMEOUT_S = 600

pytestmark = [pytest.mark.slow, pytest.mark.multiprocess, pytest.mark.ros, pytest.mark.timeout(2 * (BUILD_TIMEOUT_S + FLIGHT_TIMEOUT_S))]

#: 1.5 s of the default scheme: motor 3 lost at 0.5 s, so the detector decides and the
#: controller switches to the faulty gain (both gain files and the certificate are used).
SCENARIO = """\
name: colcon_install
description: 1.5 s of the chapter-6 switched scheme, motor 3 lost at 0.5 s (install-space check)
duration_s: 1.5
seed: 1
controller: switched
inner_design: ch6_ilom_inner
reference: [[0, 0, 0, 0], [0.2, 0, 0, 0.5]]
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[0.5, 1.5]]
"""

#: Runs in the install's environment: argv = source dir, install dir, then the `quad` arguments.
_FLIGHT = r"""
import importlib.metadata, json, runpy, sys
from pathlib import Path

source, install, *argv = sys.argv[1:]
# The venv's editable installs put the source packages on sys.path too, after PYTHONPATH: drop
# them, so that whatever the install space lacks fails here instead of coming from the source.
sys.path[:] = [p for p in sys.path if not p.startswith(source)]
script = Path(install, "quad_bringup", "lib", "quad_bringup", "quad")
sys.argv = [str(script), *argv]
try:
    runpy.run_path(str(script), run_name="__main__")
    status = 0
except SystemExit as exc:
    status = exc.code

from quad_bringup.campaign.cli import campaigns_dir
from quad_bringup.run import scenarios_dir
from quad_control.gains.catalogue import GAINS_DIR
from quad_control.synthesis.cli import SPECS_FILE

packages = ("quad_msgs_py", "quad_sim", "quad_fdd", "quad_control", "quad_bringup")
entry_points = {}
for name in packages:
    dist = importlib.metadata.distribution(name)
    scripts = [ep for ep in dist.entry_points if ep.group == "console_scripts"]
    entry_points[name] = {
        "metadata": str(dist.locate_file("")),
        "scripts": {ep.name: callable(ep.load()) for ep in scripts},
    }
print("RESULT " + json.dumps({
    "status": status,
    "modules": {n: getattr(m, "__file__", None) for n, m in sorted(sys.modules.items()) if n.split(".")[0] in packages},
    "gains_dir": str(GAINS_DIR), "specs_file": str(SPECS_FILE),
    "scenarios_dir": str(scenarios_dir()), "campaigns_dir": str(campaigns_dir()),
    "entry_points": entry_points,
}))
"""


def _environment(**extra: str) -> dict[str, str]:
    """A clean environment: none of the caller's ROS, Python or quadft variables, the venv's ament index only."""
    env = {"HOME": os.environ.get("HOME", "/tmp"), "PATH": os.defpath, "LANG": "C.UTF-8"}
    # The ros-* wheels keep their ament index (rmw implementations, message packages) in the venv.
    env["AMENT_PREFIX_PATH"] = sys.prefix
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def install(tmp_path_factory) -> Path:
    """``colcon build`` of ros2_ws/src into a temporary directory; its install space."""
    base = tmp_path_factory.mktemp("colcon")
    cmd = [
        sys.executable,
        "-m",
        "colcon",
        "--log-base",
        str(base / "log"),
        "build",
        "--base-paths",
        str(SRC),
        "--build-base",
        str(base / "build"),
        "--install-base",
        str(base / "install"),
    ]
    result = subprocess.run(cmd, cwd=base, env=_environment(), capture_output=True, text=True, timeout=BUILD_TIMEOUT_S, preexec_fn=die_with_parent)
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-4000:]
    assert f"Summary: {len(PACKAGES)} packages finished" in result.stdout, result.stdout[-2000:]
    return base / "install"


def test_build_installs_every_data_file(install):
    share = install / "quad_control" / "share" / "quad_control"
    assert (share / "designs.yaml").read_bytes() == (SRC / "quad_control" / "designs.yaml").read_bytes()
    source_gains = sorted(p.name for p in (SRC / "quad_control" / "gains").iterdir() if p.suffix in (".yaml", ".md"))
    assert sorted(p.name for p in (share / "gains").iterdir()) == source_gains
    assert len(source_gains) > 30
    for directory in ("scenarios", "campaigns"):
        source = SRC / "quad_bringup" / directory
        installed = install / "quad_bringup" / "share" / "quad_bringup" / directory
        expected = sorted(str(p.relative_to(source)) for p in source.rglob("*.yaml"))
        assert sorted(str(p.relative_to(installed)) for p in installed.rglob("*.yaml")) == expected
        assert expected
    for package in PACKAGES:
        assert (install / package / "share" / "ament_index" / "resource_index" / "packages" / package).is_file()
        assert (install / package / "share" / package / "package.xml").is_file()
        for script in ENTRY_POINTS[package]:  # where `ros2 run <package> <script>` looks
            assert os.access(install / package / "lib" / package / script, os.X_OK), (package, script)
    assert list((install / "quad_msgs_py" / "lib").glob("python3*/site-packages/quad_msgs_py/fastdds_loopback.xml"))


def test_the_install_space_flies(install, tmp_path):
    scenario = tmp_path / "colcon_install.yaml"
    scenario.write_text(SCENARIO)
    run_dir = tmp_path / "run"
    shell = '. "$1/setup.sh" && shift && exec "$@"'
    cmd = [
        "sh",
        "-c",
        shell,
        "sh",
        str(install),
        sys.executable,
        "-c",
        _FLIGHT,
        str(SRC),
        str(install),
        "run",
        "--in-process",
        str(scenario),
        "--out",
        str(run_dir),
    ]
    result = subprocess.run(cmd, cwd=tmp_path, env=_environment(), capture_output=True, text=True, timeout=FLIGHT_TIMEOUT_S, preexec_fn=die_with_parent)
    lines = result.stdout.splitlines()
    log = "\n".join(line for line in lines if not line.startswith("RESULT "))[-4000:] + result.stderr[-4000:]
    results = [line.removeprefix("RESULT ") for line in lines if line.startswith("RESULT ")]
    assert result.returncode == 0 and results, log
    outcome = json.loads(results[-1])
    assert outcome["status"] == 0, log

    # Every quadft module that flew, and every data directory it read, is the install space's.
    modules = outcome["modules"]
    assert {name.split(".")[0] for name in modules} == set(PACKAGES)
    assert {"quad_control.node", "quad_fdd.node", "quad_sim.node", "quad_bringup.recorder"} <= set(modules)
    outside = {name: path for name, path in modules.items() if path and not Path(path).is_relative_to(install)}
    assert not outside, outside
    share = install / "quad_control" / "share" / "quad_control"
    assert Path(outcome["gains_dir"]) == share / "gains"
    assert Path(outcome["specs_file"]) == share / "designs.yaml"
    assert Path(outcome["scenarios_dir"]) == install / "quad_bringup" / "share" / "quad_bringup" / "scenarios"
    assert Path(outcome["campaigns_dir"]) == install / "quad_bringup" / "share" / "quad_bringup" / "campaigns"
    for package, found in outcome["entry_points"].items():
        assert Path(found["metadata"]).is_relative_to(install), (package, found)
        assert found["scripts"] == {name: True for name in ENTRY_POINTS[package]}, (package, found)

    # The flight itself: completed, every stream complete, the detector's decision switched the gain.
    report = json.loads((run_dir / "report.json").read_text())
    assert report["kpis"]["outcome"] == "completed"
    assert report["samples"] == 376  # 1.5 s at 250 Hz, t = 0 included
    assert all(stream["lost"] == 0 for stream in report["streams"]), report["streams"]
    assert report["kpis"]["switching"]["count"] == 1
    assert report["kpis"]["switching"]["certificate"].startswith("ch6_ilom_inner")
