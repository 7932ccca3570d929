"""A node started with a bad ``-p`` ends with status 2 and one line naming the parameter, no traceback.

The range and type checks come from the node's own parameter table (rclpy refuses a scalar out of
its declared range or of another type; the node's factory refuses the rest), the same table the
scenario loader checks a scenario against (``test_bad_scenarios.py``). Each case starts one node
process (~1-2 s) on its own leased ROS domain, loopback only.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from quad_msgs_py.isolation import isolated_environment, lease_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

#: A refused node exits while it builds itself: far within this, even on a loaded machine; a node
#: that was wrongly accepted would wait for its peers instead, so the timeout is a failure.
START_TIMEOUT_S = 60.0

#: (id, node module, --ros-args, what the line names). A YAML-text parameter (faults, reference) is quoted:
#: rcl reads an unquoted ``[...]`` as an array parameter.
CASES = [
    ("sim_seed_negative", "quad_sim.node", ["-p", "seed:=-5"], ["seed", "out of range", "Min: 0"]),
    ("sim_seed_text", "quad_sim.node", ["-p", "seed:=abc"], ["'seed'", "expecting type 'INTEGER'"]),
    ("sim_noise_roll_5", "quad_sim.node", ["-p", "noise.roll:=5.0"], ["noise.roll", "Max: 1.0"]),
    ("sim_sensor_delay_100", "quad_sim.node", ["-p", "sensor_delay_s:=100.0"], ["sensor_delay_s", "Max: 10.0"]),
    ("sim_mode_unknown", "quad_sim.node", ["-p", "mode:=warp"], ["quad_sim parameters: parameter 'mode' = 'warp'"]),
    (
        "sim_initial_state_past_89_deg",
        "quad_sim.node",
        ["-p", "initial_state:=[0.0,1.56,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]"],
        ["quad_sim parameters", "initial_state", "flight envelope"],
    ),
    (
        "sim_overlapping_faults",
        "quad_sim.node",
        ["-p", "faults:='[{type: loss_of_motor, motor: 3, intervals: [[1, 3]]}, {type: loss_of_control, motor: 3, force: 1, intervals: [[2, 4]]}]'"],
        ["quad_sim parameters: parameter 'faults'[1]", "overlaps entry [0]"],
    ),
    (
        "control_design_path",
        "quad_control.node",
        ["-p", "inner_design:=../../elsewhere/ch6_ilom_inner"],
        ["quad_control parameters: parameter 'inner_design' = '../../elsewhere/ch6_ilom_inner'"],
    ),
    ("control_reference_nan", "quad_control.node", ["-p", "reference:='[[0, 0, 0, .nan]]'"], ["quad_control parameters: parameter 'reference'"]),
    # Declared with DetectorConfig's range: rclpy refuses it, as the simulator's ranged parameters.
    ("fdd_decision_delay_negative", "quad_fdd.node", ["-p", "detector.decision_delay_s:=-1.0"], ["detector.decision_delay_s", "out of range", "Min: 0.0"]),
    ("fdd_decision_delay_text", "quad_fdd.node", ["-p", "detector.decision_delay_s:=x"], ["'detector.decision_delay_s'", "expecting type 'DOUBLE'"]),
]


@pytest.mark.parametrize("case, module, ros_args, names", CASES, ids=[c[0] for c in CASES])
def test_a_node_refuses_a_bad_parameter_in_one_line(case, module, ros_args, names):
    with lease_domain_id() as lease:
        proc = subprocess.run(
            [sys.executable, "-m", module, "--ros-args", *ros_args],
            env=isolated_environment(lease.domain_id),
            capture_output=True,
            text=True,
            timeout=START_TIMEOUT_S,
        )
    assert "Traceback" not in proc.stderr + proc.stdout, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert all(name in lines[0] for name in names), lines[0]
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
