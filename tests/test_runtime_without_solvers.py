"""A flight needs no solver: the nodes import, every gain file loads and re-certifies, and a
flight flies, with cvxpy, clarabel, control and slycot unimportable.

The solvers are the optional ``synthesis`` extra of quad_control (``setup.py``); only
``quad synth`` builds designs. One interpreter per check, with an import hook that refuses
the four packages and records every attempt, so a runtime path that imports one (even
lazily, or catching the ImportError and carrying on) is caught.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from quad_bringup.launcher import die_with_parent

SOLVERS = ("cvxpy", "clarabel", "control", "slycot")
# Bound for a loaded machine (~10 s idle: imports, 36 gain files, the shipped scenarios, a 1 s flight).
TIMEOUT_S = 300

pytestmark = [pytest.mark.multiprocess, pytest.mark.timeout(TIMEOUT_S + 60)]

_BLOCKER = r"""
import importlib.abc, json, sys

SOLVERS = set(json.loads(sys.argv[1]))
attempts = []

class NoSolvers(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in SOLVERS:
            attempts.append(name)
            raise ModuleNotFoundError(f"No module named {name!r} (solvers are unimportable in this test)", name=name)
        return None

sys.meta_path.insert(0, NoSolvers())
"""

_RUNTIME = (
    _BLOCKER
    + r"""
import copy, tempfile
from pathlib import Path

for solver in SOLVERS:  # the hook works
    try:
        __import__(solver)
    except ModuleNotFoundError:
        pass
    else:
        raise SystemExit(f"{solver} imported despite the hook")
probe_attempts = len(attempts)

import quad_bringup.harness, quad_bringup.in_process, quad_bringup.recorder, quad_bringup.run  # noqa: F401
import quad_control.node, quad_fdd.node, quad_sim.node  # noqa: F401
synthesis_at_import = sorted(m for m in sys.modules if m.startswith("quad_control.synthesis"))
import yaml
from quad_bringup.harness import fly
from quad_bringup.run import scenarios_dir
from quad_bringup.scenario import load_scenario, scenario_from_mapping
from quad_msgs_py.topics import CONTROL_STATE_FIELDS
from quad_control.gains import gainfile
from quad_control.gains.catalogue import GAINS_DIR
from quad_sim.params import VehicleParams

vehicle = VehicleParams()
gain_files = sorted(GAINS_DIR.glob("*.yaml"))
for path in gain_files:
    gainfile.load_gain_file(path, vehicle)
# Loading a scenario builds every core of its graph from the node parameters (gain files included).
scenarios = sorted(scenarios_dir().rglob("*.yaml"))
for path in scenarios:
    load_scenario(path)
synthesis_at_load = sorted(m for m in sys.modules if m.startswith("quad_control.synthesis"))
# Re-certification is numpy's, not skipped: a re-sealed file claiming half its certified
# average dwell time must be refused with the solvers gone.
doc = yaml.safe_load((GAINS_DIR / "ch6_ilom_inner.yaml").read_text())
forged = copy.deepcopy(doc)
forged["certificates"]["average_dwell_time_s"] *= 0.5
forged["achieved"]["average_dwell_time_s"] *= 0.5
with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp, "ch6_ilom_inner.yaml")
    path.write_text(gainfile.dump(gainfile.sealed(forged)))
    try:
        gainfile.load_gain_file(path, vehicle)
        refused = ""
    except gainfile.GainFileError as exc:
        refused = str(exc)
flight = fly(scenario_from_mapping({
    "name": "no_solvers", "duration_s": 1.0, "seed": 1, "controller": "switched", "inner_design": "ch6_ilom_inner",
    "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[0.3, 1.0]]}],
}, "no_solvers"))
print("RESULT " + json.dumps({
    "probe_attempts": probe_attempts, "attempts": attempts[probe_attempts:], "synthesis_at_import": synthesis_at_import, "synthesis_at_load": synthesis_at_load,
    "loaded": sorted(m for m in sys.modules if m.split(".")[0] in SOLVERS),
    "gain_files": len(gain_files), "scenarios": len(scenarios), "refused": refused,
    "samples": len(flight.log.t),
    "controllers": sorted({int(c) for c in flight.log.control[:, CONTROL_STATE_FIELDS.index("controller")]}),
}))
"""
)


def _run(code: str) -> dict:
    result = subprocess.run([sys.executable, "-c", code, json.dumps(SOLVERS)], capture_output=True, text=True, timeout=TIMEOUT_S, preexec_fn=die_with_parent)
    lines = [line.removeprefix("RESULT ") for line in result.stdout.splitlines() if line.startswith("RESULT ")]
    assert result.returncode == 0 and lines, result.stdout[-3000:] + result.stderr[-3000:]
    return json.loads(lines[-1])


def test_nodes_gain_files_scenarios_and_a_flight_without_solvers():
    outcome = _run(_RUNTIME)
    assert outcome["probe_attempts"] == len(SOLVERS)  # the hook refused each of them
    assert outcome["attempts"] == [] and outcome["loaded"] == [], outcome
    # The runtime/offline boundary: importing the nodes and the harness imports nothing of the
    # offline package (quad_control.gains holds the gain-file model, the design models, the
    # registry, the discretisation and the certificate checks). Loading the gain files reaches
    # into it only for the chapter-7 certificate checks, which still sit beside their syntheses
    # (switched_hinf, switched_h2, output_feedback_ch7 and what they import), solver-free on this
    # path (the hook above shows it). A new runtime use of synthesis must be added here knowingly.
    assert outcome["synthesis_at_import"] == [], outcome["synthesis_at_import"]
    assert outcome["synthesis_at_load"] == [
        "quad_control.synthesis",
        "quad_control.synthesis.augmented_model",
        "quad_control.synthesis.certificates_ch7",
        "quad_control.synthesis.line_search",
        "quad_control.synthesis.lmi",
        "quad_control.synthesis.output_feedback_ch7",
        "quad_control.synthesis.switched_h2",
        "quad_control.synthesis.switched_hinf",
        "quad_control.synthesis.switched_state_feedback",
    ], outcome["synthesis_at_load"]
    assert outcome["gain_files"] > 30 and outcome["scenarios"] >= 11, outcome
    # Refused by numpy's re-check of the average dwell time bound (6.42), naming the file:
    # "...ch6_ilom_inner.yaml: certificate check failed: (6.42): stored T_a* = 0.367881 s is below ..."
    assert "ch6_ilom_inner.yaml" in outcome["refused"] and "(6.42): stored T_a*" in outcome["refused"], outcome["refused"]
    assert outcome["samples"] == 251  # 1 s at 250 Hz, t = 0 included
    assert outcome["controllers"] == [1, 2]  # the loss of motor 3 was detected and the faulty gain flew


def test_the_hook_catches_a_lazy_solver_import():
    # What the check above sees when a code path imports a solver lazily, as synthesis does.
    outcome = _run(
        _BLOCKER
        + r"""
from quad_control.synthesis.lmi import solver_record
try:
    solver_record()
    raised = False
except ModuleNotFoundError:
    raised = True
print("RESULT " + json.dumps({"attempts": attempts, "raised": raised}))
"""
    )
    assert outcome == {"attempts": ["clarabel"], "raised": True}


def test_the_runtime_gains_never_import_the_offline_side():
    # quad_control.synthesis imports from quad_control.gains, never the reverse: no import
    # statement of a gains module (lazy ones inside functions included) names synthesis. The
    # registry names the offline build functions and the chapter-7 checks as strings only.
    import ast
    from pathlib import Path

    import quad_control.gains

    offenders = []
    for path in sorted(Path(quad_control.gains.__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):  # `from quad_control import synthesis` too
                names = [f"{node.module}.{alias.name}" for alias in node.names]
            else:
                continue
            offenders += [f"{path.name}: {name}" for name in names if name.startswith("quad_control.synthesis")]
    assert offenders == [], offenders
