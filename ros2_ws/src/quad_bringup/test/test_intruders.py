"""Only the graph flies the vehicle: a foreign publisher on a topic the vehicle depends on stops a lockstep flight.

An intruder, a plain rclpy node in another process on the run's own domain, publishes on
the rotor commands, the decisions, ``/clock`` or the recorder's progress (or impersonates
the controller under its node name). The simulator's graph guard finds it, the flight is
aborted with a clear reason in the log and the report, ``quad run`` exits with
``EXIT_ABORTED``, and nothing crashes: the bag, with whatever the intruder got recorded,
still reads and reports.
"""

import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest
import yaml

from quad_bringup import in_process, launcher
from quad_bringup.flight_log import read_flight
from quad_bringup.launcher import die_with_parent
from quad_bringup.run import EXIT_ABORTED, main
from quad_msgs_py import topics
from quad_msgs_py.graph_guard import UNIDENTIFIED_NODES
from quad_msgs_py.isolation import isolated_environment

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess, pytest.mark.slow]

SCENARIO = {
    "name": "intruded",
    "duration_s": 120.0,  # long: the intruder ends it long before (an intruder takes 0.3-15 s to come up here)
    "seed": 2,
    "controller": "switched",
    "inner_design": "ch6_ilom_inner",
    "reference": [[0, 0, 0, 0], [0.5, 0, 0, 0.2]],
}

INTRUDER = textwrap.dedent('''
    """Publishes plausible messages of TYPE on TOPIC at 200 Hz as node NAME, until killed.

    With a third argument TRIGGER, it comes up first (imports, DDS participant: the slow part,
    0.3-15 s on a loaded machine) as a node of another name with no publisher, prints "armed",
    and creates the node NAME and its publisher only once the file TRIGGER exists.
    """
    import os, sys, time
    import rclpy
    from rclpy.node import Node
    from quad_msgs_py import topics

    topic = {t.name: t for t in (*topics.ALL_TOPICS, *topics.FLOW_CONTROL_TOPICS)}[sys.argv[1]]
    rclpy.init()
    if len(sys.argv) > 3:
        standby = Node(sys.argv[2] + "_standby")  # the participant, discovered before the flight
        print("armed", flush=True)
        while not os.path.exists(sys.argv[3]):
            time.sleep(0.01)
    node = Node(sys.argv[2])
    cls = topics.message_class(topic.type_name)
    pub = node.create_publisher(cls, topic.name, topics.rclpy_qos(topic))
    msg = cls()
    if hasattr(msg, "effort"):
        msg.name, msg.effort = ["rotor1", "rotor2", "rotor3", "rotor4"], [5.0, 0.0, 5.0, 0.0]
    print("intruding", flush=True)
    while rclpy.ok():
        pub.publish(msg)
        rclpy.spin_once(node, timeout_sec=0.005)
''')


def intrude(tmp_path, topic: str, name: str, trigger: Path | None = None):
    """A function that starts the intruder on a domain id, and the list its process lands in.

    With `trigger`, the function returns once the intruder is armed (see INTRUDER); it
    intrudes when the file `trigger` is created.
    """
    script = tmp_path / "intruder.py"
    script.write_text(INTRUDER)
    procs: list[subprocess.Popen] = []

    def start(domain_id: int) -> None:
        procs.append(
            subprocess.Popen(
                [sys.executable, str(script), topic, name, *([str(trigger)] if trigger else [])],
                env=isolated_environment(domain_id),
                preexec_fn=die_with_parent,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
            )
        )
        procs[-1].stdout.readline()  # "armed", or "intruding": its publisher exists

    return start, procs


def fly(tmp_path, *extra) -> int:
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(SCENARIO))
    return main([str(path), "--out", str(tmp_path / "run"), *extra])


def assert_aborted_by(tmp_path, rc: int, topic: str, node: str, reason: str, capfd) -> None:
    """Aborted by the intruder. The guard may see its endpoint before the name of its node has
    arrived (rmw names it a moment later): then it is foreign as an unidentified node, just as surely."""
    out = capfd.readouterr()
    assert rc == EXIT_ABORTED, out.out + out.err
    report = (tmp_path / "run" / "report.md").read_text()
    names = [node, *UNIDENTIFIED_NODES]
    lines = [f"{topic}: publisher of node {name} (gid " for name in names]
    heads = ("aborted: ", "aborted before t = 0: ")
    assert any(f"{head}foreign publisher(s) on the vehicle's topics: {line}" in report for head in heads for line in lines), report[:1500]
    assert reason in report or "untrusted node" in report
    if "aborted before t = 0" in report:  # found at the latch: no sample was flown
        return
    assert any(f"FOREIGN PUBLISHER: {line}" in report for line in lines)
    log = read_flight(tmp_path / "run" / "bag")  # post-processing survives whatever was recorded
    assert log.sim_status["outcome"] == "aborted" and log.t[-1] < SCENARIO["duration_s"]


@pytest.mark.parametrize(
    "topic",
    [topics.ROTOR_COMMANDS.name, topics.FDD_DECISION.name, topics.CLOCK.name, topics.RECORDER_PROGRESS.name],
)
def test_a_foreign_publisher_on_a_vehicle_topic_stops_an_in_process_flight(tmp_path, monkeypatch, capfd, topic):
    start, procs = intrude(tmp_path, topic, "intruder")
    graph = in_process.isolated_graph

    def isolated(*args, **kwargs):
        manager = graph(*args, **kwargs)
        inner = manager.__enter__()
        start(inner.domain_id)
        return _Entered(manager, inner)

    monkeypatch.setattr(in_process, "isolated_graph", isolated)
    try:
        rc = fly(tmp_path, "--in-process")
    finally:
        for p in procs:
            p.kill()
            p.wait()
    assert_aborted_by(tmp_path, rc, topic, "/intruder", "untrusted node", capfd)


class _Entered:
    """A context manager already entered (so the intruder starts on its domain first)."""

    def __init__(self, manager, value) -> None:
        self._manager, self._value = manager, value

    def __enter__(self):
        return self._value

    def __exit__(self, *exc):
        return self._manager.__exit__(*exc)


def test_an_impostor_under_the_controllers_name_stops_a_multi_process_flight(tmp_path, monkeypatch, capfd):
    trigger = tmp_path / "intrude-now"
    start, procs = intrude(tmp_path, topics.ROTOR_COMMANDS.name, "quad_control", trigger)
    original = launcher.Launch.start

    def start_with_intruder(self):
        # Armed beside the graph's nodes while they come up, so that its slow start-up cannot
        # outlast the flight on a loaded machine; it takes the controller's name and publishes
        # only once the flight runs: found by the guard's checks, not by its latch.
        original(self)
        start(self._lease.domain_id)
        sim_log = self.run_dir / "logs" / "quad_sim.log"

        def later() -> None:
            deadline = time.monotonic() + 120  # bounds a graph that never starts (the test then fails on rc)
            while time.monotonic() < deadline and not (sim_log.exists() and "simulation started" in sim_log.read_text()):
                time.sleep(0.05)
            trigger.touch()

        threading.Thread(target=later, daemon=True).start()

    monkeypatch.setattr(launcher.Launch, "start", start_with_intruder)
    try:
        rc = fly(tmp_path)
    finally:
        for p in procs:
            p.kill()
            p.wait()
    assert_aborted_by(tmp_path, rc, topics.ROTOR_COMMANDS.name, "/quad_control", "second endpoint of a trusted node", capfd)
    sim_log = (tmp_path / "run" / "logs" / "quad_sim.log").read_text()
    assert "the flight is stopped (lockstep flies on known input only)" in sim_log
