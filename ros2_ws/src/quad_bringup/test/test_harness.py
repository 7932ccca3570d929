"""The ROS-free harness flies the graph's own flight: every per-sample stream of a multi-process bag, byte for byte.

Also: three recorded multi-process flights of one scenario, flown at once beside two
CPU hogs with a detector slow to start, give byte-identical bags (a lockstep flight is
a function of its scenario, never of the machine's load).
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from quad_bringup.flight_log import read_flight
from quad_bringup.harness import fly, wire_state
from quad_bringup.kpi import flight_kpis
from quad_bringup.launcher import die_with_parent
from quad_bringup.run import main
from quad_bringup.scenario import load_scenario, scenario_from_mapping
from quad_msgs_py import topics
from quad_msgs_py.cdr import encode_clock, encode_decision, encode_joint_state, encode_odometry, encode_rotor_forces
from quad_msgs_py.conversions import odometry_covariances
from quad_msgs_py.topics import CONTROL_STATE_FIELDS, ROTOR_NAMES, WORLD_FRAME

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess, pytest.mark.slow]

#: Motor 3 lost for 1.5 s with a heave step: two switches, a fault event, the detector's isolation.
SCENARIO = {
    "name": "harness_identity",
    "duration_s": 5.0,
    "seed": 3,
    "controller": "switched",
    "inner_design": "ch6_ilom_inner",
    "reference": [[0, 0, 0, 0], [0.5, 0, 0, 0.3], [3.0, 0, 0, 0]],
    "detector": {"decision_delay_s": 0.04, "recovery_delay_s": 0.0, "clear_persistence_s": 0.004},
    "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[1.5, 3.0]]}],
}


def write(tmp_path: Path, data: dict) -> Path:
    import yaml

    path = tmp_path / f"{data['name']}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def bag_streams(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Raw messages of every per-sample topic, as recorded (stamp, bytes)."""
    out: dict[str, list[tuple[int, bytes]]] = {t.name: [] for t in topics.SAMPLE_STREAMS}
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic in out]
        for connection, stamp, data in reader.messages(connections=wanted):
            out[connection.topic].append((stamp, bytes(data)))
    return {k: sorted(v) for k, v in out.items()}


def harness_streams(scenario) -> dict[str, list[tuple[int, bytes]]]:
    """What each node would publish on each per-sample topic, encoded with the nodes' encoders."""
    s = fly(scenario).streams
    covariances = tuple(tuple(c.tolist()) for c in odometry_covariances(scenario.sim.noise.variances()))
    stamps = [int(t) for t in s.stamps_ns]
    return {
        topics.CLOCK.name: [(t, encode_clock(t)) for t in stamps],
        topics.SENSORS.name: [(t, encode_odometry(x, t, covariances)) for t, x in zip(stamps, s.measured)],
        topics.GROUND_TRUTH.name: [(t, encode_odometry(x, t, None)) for t, x in zip(stamps, s.truth)],
        topics.ROTOR_FORCES.name: [(t, encode_rotor_forces(f, t)) for t, f in zip(stamps, s.rotor_forces)],
        topics.ROTOR_COMMANDS.name: [(int(t), encode_rotor_forces(f, int(t))) for t, f in zip(s.command_stamps_ns, s.commands)],
        topics.CONTROL_STATE.name: [
            (int(t), encode_joint_state(int(t), CONTROL_STATE_FIELDS, position=c, frame=WORLD_FRAME)) for t, c in zip(s.command_stamps_ns, s.control)
        ],
        topics.FDD_DECISION.name: [(int(t), encode_decision(int(t), f, r)) for t, f, r in zip(s.decision_stamps_ns, s.faulty, s.decision_residuals)],
        topics.FDD_RESIDUALS.name: [
            (int(t), encode_joint_state(int(t), ROTOR_NAMES, position=e, effort=r))
            for t, e, r in zip(s.decision_stamps_ns, s.estimated_forces, s.decision_residuals)
        ],
    }


def same_message(recorded: bytes, expected: bytes) -> bool:
    """Equal bytes, allowing the 0-3 zero bytes Fast DDS pads a payload with between processes."""
    extra = recorded[len(expected) :]
    return recorded.startswith(expected) and len(extra) < 4 and not any(extra)


def assert_same_streams(recorded: dict, expected: dict) -> None:
    for topic in expected:
        got, want = recorded[topic], expected[topic]
        assert [t for t, _ in got] == [t for t, _ in want], f"{topic}: stamps differ ({len(got)} recorded, {len(want)} from the harness)"
        bad = [t for (t, a), (_, b) in zip(got, want) if not same_message(a, b)]
        assert not bad, f"{topic}: {len(bad)} messages differ, the first at t = {bad[0] / 1e9:.3f} s"


@pytest.fixture(scope="module")
def graph_flight(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("harness")
    path = write(tmp, SCENARIO)
    assert main([str(path), "--out", str(tmp / "run")]) == 0
    return load_scenario(path), tmp / "run" / "bag"


def test_the_harness_flies_the_multi_process_graphs_flight_byte_for_byte(graph_flight):
    scenario, bag = graph_flight
    recorded, expected = bag_streams(bag), harness_streams(scenario)
    assert len(expected[topics.SENSORS.name]) == 1251 and len(expected[topics.FDD_DECISION.name]) == 1251
    assert_same_streams(recorded, expected)


def test_a_harness_flight_reads_and_scores_as_its_bag(graph_flight):
    scenario, bag = graph_flight
    harness, recorded = fly(scenario).log, read_flight(bag)
    for name in ("t", "truth", "measured", "rotor_forces", "command_t", "commands", "control_t", "control", "decisions", "residuals"):
        np.testing.assert_array_equal(getattr(harness, name), getattr(recorded, name), err_msg=name)
    assert harness.fault_events == recorded.fault_events
    a, b = flight_kpis(harness).to_dict(), flight_kpis(recorded).to_dict()
    a.pop("source"), b.pop("source")
    assert a == b
    assert a["switching"]["count"] >= 1 and not a["switching"]["violations"]  # the fault is flown by the switched scheme


def test_the_wire_round_trip_is_what_the_nodes_decode():
    state = np.array([0.1, -0.2, 2.5, 0.3, -0.1, 0.05, 1.0, 2.0, 3.0, 0.4, -0.5, 0.6])
    from quad_msgs_py.cdr import decode_odometry

    _, decoded = decode_odometry(encode_odometry(state, 0, None))
    np.testing.assert_array_equal(wire_state(state), decoded)
    assert not np.array_equal(wire_state(state), state)  # the round trip is not the identity: the test is needed


def test_a_realtime_scenario_is_refused_by_the_harness():
    scenario = scenario_from_mapping({**SCENARIO, "mode": "realtime"}, "inline")
    with pytest.raises(ValueError, match="lockstep scenarios only"):
        fly(scenario)


SLOW_DETECTOR = textwrap.dedent('''
    """The detector node, started 3 s late (a slow machine, a cold cache)."""
    import sys
    import time

    time.sleep(3.0)
    from quad_fdd.node import main

    sys.exit(main())
''')


def test_three_concurrent_flights_beside_cpu_hogs_with_a_slow_detector_record_the_same_bytes(tmp_path, monkeypatch):
    (tmp_path / "slow_detector_for_test.py").write_text(SLOW_DETECTOR)
    monkeypatch.syspath_prepend(str(tmp_path))  # for load_scenario here; the runs get it through PYTHONPATH
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    path = write(tmp_path, {**SCENARIO, "duration_s": 3.0, "node_modules": {"quad_fdd": "slow_detector_for_test"}})
    # The hogs die with this process (even if a timeout kills it) and after 10 minutes in any case.
    hog = "import time\nend = time.monotonic() + 600\nwhile time.monotonic() < end: pass"
    hogs = [subprocess.Popen([sys.executable, "-c", hog], preexec_fn=die_with_parent) for _ in range(2)]
    try:
        runs = [
            subprocess.Popen(
                [sys.executable, "-m", "quad_bringup.run", str(path), "--out", str(tmp_path / f"run{i}")],
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
            )
            for i in range(3)
        ]
        # Generous: three graphs of four processes and two hogs share two CPUs; a healthy run takes ~20 s here.
        outputs = [r.communicate(timeout=300)[0].decode(errors="replace") for r in runs]
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    for run, out in zip(runs, outputs):
        assert run.returncode == 0, out[-2000:]
    logs = [(tmp_path / f"run{i}" / "logs" / "quad_fdd.log").read_text() for i in range(3)]
    assert all("faulty motors none" in text for text in logs)
    streams = [bag_streams(tmp_path / f"run{i}" / "bag") for i in range(3)]
    expected = harness_streams(load_scenario(path))
    for recorded in streams:
        assert_same_streams(recorded, expected)


def test_the_ideal_detector_switches_t_d_after_each_true_change_and_the_node_runs_it_too():
    ideal = {k: v for k, v in SCENARIO.items() if k != "detector"} | {"ideal_detector_delay_s": 0.1}
    log = fly(scenario_from_mapping(ideal, "inline")).log
    changes = log.decision_t[np.flatnonzero(np.diff(log.decisions[:, 2])) + 1]
    np.testing.assert_allclose(changes, [1.6, 3.1], atol=1e-9)  # motor 3 off over [1.5, 3.0) s, T_D = 0.1 s
    switches = log.control_t[np.flatnonzero(np.diff(log.control[:, 7])) + 1]
    np.testing.assert_allclose(switches, [1.604, 3.104], atol=1e-9)  # the controller uses the previous sample's decision
    params = scenario_from_mapping(ideal, "inline").node_parameters(recording=False)["quad_fdd"]["ros__parameters"]
    assert params["ideal_decision_delay_s"] == 0.1 and "loss_of_motor" in params["true_faults"]


def test_the_ideal_detector_needs_a_detector_flight():
    from quad_bringup.scenario import ScenarioError

    with pytest.raises(ScenarioError, match="key 'ideal_detector_delay_s': the 'min_switching' controller reads no detector"):
        scenario_from_mapping({"name": "x", "controller": "min_switching", "ideal_detector_delay_s": 0.1}, "inline")
    with pytest.raises(ScenarioError, match=r"key 'ideal_detector_delay_s' = -1: expected a delay in \[0, 10\] s"):
        scenario_from_mapping({**SCENARIO, "ideal_detector_delay_s": -1}, "inline")


def test_the_detector_node_runs_the_ideal_detector_as_the_harness_does(tmp_path):
    ideal = {k: v for k, v in SCENARIO.items() if k != "detector"} | {"ideal_detector_delay_s": 0.1, "duration_s": 2.5}
    path = write(tmp_path, ideal)
    assert main([str(path), "--out", str(tmp_path / "run"), "--in-process"]) == 0
    assert_same_streams(bag_streams(tmp_path / "run" / "bag"), harness_streams(load_scenario(path)))
