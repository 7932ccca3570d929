"""The DDS transport of isolated graphs: loopback sockets only, domains apart, a bounded participant lease.

Each node process's sockets are read from ``/proc/<pid>/fd`` and ``/proc/<pid>/net/{udp,udp6,tcp,tcp6}``
(:func:`quad_msgs_py.isolation.bound_sockets`).
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time

import pytest
import rclpy

from quad_msgs_py import topics
from quad_msgs_py.isolation import PROFILE_FILE, BoundSocket, bound_sockets, isolated_environment, lease_domain_id, loopback_violations
from quad_msgs_py.testing import isolated_graph

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

# A node with a publisher on /x in its own process: prints "ready" once created, then
# "<n>" each time the number of publishers it sees on /x changes; stops on SIGINT/SIGTERM.
NODE = """
import signal, sys, time
import rclpy
from std_msgs.msg import String
rclpy.init()
signal.signal(signal.SIGTERM, lambda *a: sys.exit(0))
node = rclpy.create_node(sys.argv[1])
pub = node.create_publisher(String, "/x", 10)
print("ready", flush=True)
seen = None
try:
    while True:
        count = node.count_publishers("/x")
        if count != seen:
            print(count, flush=True)
            seen = count
        time.sleep(0.01)
except KeyboardInterrupt:
    pass
"""


def start_node(name: str, env: dict[str, str]) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", NODE, name], env=env, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready", f"node {name} did not start"
    return proc


def sockets_once_open(pid: int, timeout_s: float = 30.0) -> tuple[BoundSocket, ...]:
    """The sockets of `pid` once it holds its participant's (>= 3 UDP: discovery, data, a unique-flow reader).

    The wait covers the process's start-up (imports and participant creation take seconds on a loaded machine).
    """
    deadline = time.monotonic() + timeout_s
    while True:
        found = bound_sockets(pid)
        if sum(s.protocol.startswith("udp") for s in found) >= 3:
            return found
        assert time.monotonic() < deadline, f"process {pid} opened {found} within {timeout_s} s"
        time.sleep(0.05)


def stop(*procs: subprocess.Popen) -> None:
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in procs:
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def test_the_socket_list_reads_every_family_and_tells_loopback_apart():
    opened = []
    try:
        for family, kind, address in (
            (socket.AF_INET, socket.SOCK_DGRAM, "127.0.0.1"),
            (socket.AF_INET6, socket.SOCK_DGRAM, "::1"),
            (socket.AF_INET, socket.SOCK_STREAM, "0.0.0.0"),
            (socket.AF_INET6, socket.SOCK_STREAM, "::"),
        ):
            sock = socket.socket(family, kind)
            opened.append(sock)
            sock.bind((address, 0))
            if kind == socket.SOCK_STREAM:
                sock.listen()
        ours = {(s.protocol, s.address, s.port) for s in bound_sockets(os.getpid())}
        expected = {(p, sock.getsockname()[0], sock.getsockname()[1]) for p, sock in zip(("udp", "udp6", "tcp", "tcp6"), opened)}
        assert expected <= ours
        assert {(s.address, s.port) for s in loopback_violations(os.getpid())} >= {("0.0.0.0", opened[2].getsockname()[1]), ("::", opened[3].getsockname()[1])}
        assert all(s.port not in (opened[0].getsockname()[1], opened[1].getsockname()[1]) for s in loopback_violations(os.getpid()))
    finally:
        for sock in opened:
            sock.close()
    assert BoundSocket("udp6", "::ffff:127.0.0.1", 1).loopback and not BoundSocket("udp6", "::ffff:192.0.2.1", 1).loopback


def test_an_in_process_graph_binds_only_loopback():
    with isolated_graph() as graph:
        graph.add(rclpy.create_node("probe", context=graph.context))  # creates the participant
        found = sockets_once_open(os.getpid())
        assert [s for s in found if not s.loopback] == [] and len([s for s in found if s.protocol == "udp"]) >= 3, found


def test_every_node_process_of_a_flight_binds_only_loopback(tmp_path):
    from quad_bringup.launcher import Launch
    from quad_bringup.run import graph
    from quad_bringup.scenario import scenario_from_mapping

    scenario = scenario_from_mapping(
        {
            "name": "sockets",
            "duration_s": 300.0,
            "seed": 1,
            "controller": "switched",
            "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[1.0, 2.0]]}],
        },
        "inline",
    )
    launch = Launch(graph(scenario, tmp_path / "bag"), primary="quad_sim", run_dir=tmp_path, timeout_s=120)
    try:
        launch.start()  # the simulator starts last, once the recorder has matched every other node
        assert set(launch.processes) == {"recorder", "quad_fdd", "quad_control", "quad_sim"}
        opened = {name: sockets_once_open(proc.pid) for name, proc in launch.processes.items()}
        for name, proc in launch.processes.items():
            assert proc.poll() is None, f"{name} exited with {proc.returncode}, see {tmp_path / 'logs'}"
    finally:
        launch.stop()
    for name, found in opened.items():
        assert [s for s in found if not s.loopback] == [], f"{name} binds beyond loopback: {found}"
        assert all(s.protocol == "udp" for s in found), f"{name}: {found}"  # UDPv4 only: no TCP, no IPv6


@pytest.mark.parametrize("range_, profile", [("LOCALHOST", False), ("LOCALHOST", True)], ids=["old_setting", "localhost_range_with_profile"])
def test_other_settings_bind_beyond_loopback(range_, profile):
    """The check sees what the isolation avoids: rmw's LOCALHOST range (before the profile: quadft's
    previous setting) binds 0.0.0.0 and the host's own address, profile or not."""
    with lease_domain_id() as lease:
        env = isolated_environment(lease.domain_id)
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = range_
        if not profile:
            del env["FASTRTPS_DEFAULT_PROFILES_FILE"]
        proc = start_node("probe", env)
        try:
            found = sockets_once_open(proc.pid)
            assert any(s.address == "0.0.0.0" for s in loopback_violations(proc.pid)), found
        finally:
            stop(proc)


def test_graphs_on_two_domains_run_side_by_side_and_never_meet():
    with lease_domain_id() as a, lease_domain_id() as b:
        procs = {(d.domain_id, k): start_node(f"n{k}", isolated_environment(d.domain_id)) for d in (a, b) for k in (1, 2)}
        try:
            for proc in procs.values():  # each sees its own graph's two publishers...
                deadline = time.monotonic() + 30
                while proc.stdout.readline().strip() != "2":
                    assert time.monotonic() < deadline, "a node did not see the other node of its domain"
            time.sleep(3.0)  # ...and nothing more: three announcement periods of the profile
        finally:
            stop(*procs.values())
        for (domain, k), proc in procs.items():
            later = [int(n) for n in proc.stdout.read().split()]
            assert all(n < 2 for n in later), f"node n{k} on domain {domain} saw publisher counts {later} after 2"


def test_a_killed_participant_leaves_the_graph_within_the_lease():
    """SIGKILL: no goodbye, the lease decides. Fast DDS's default (20 s lease) took 19-20 s here."""
    with isolated_graph() as graph:
        observer = rclpy.create_node("observer", context=graph.context)
        graph.add(observer)
        env = isolated_environment(graph.domain_id)
        proc = subprocess.Popen(
            [sys.executable, "-c", NODE.replace('"/x"', repr(topics.FDD_DECISION.name)), "quad_fdd"],
            env=env,
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            assert proc.stdout.readline().strip() == "ready"
            graph.spin_until(lambda: observer.count_publishers(topics.FDD_DECISION.name) == 1, timeout_s=30)
            proc.kill()
            proc.wait()
            killed = time.monotonic()
            # 4 s lease (the profile), plus up to a second for the lease check to run on a loaded machine.
            graph.spin_until(lambda: observer.count_publishers(topics.FDD_DECISION.name) == 0, timeout_s=8.0)
            gone_s = time.monotonic() - killed
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        assert gone_s > 2.0, f"removed {gone_s:.2f} s after SIGKILL: sooner than the 4 s lease allows"


def test_a_participant_created_before_the_isolation_settings_is_refused():
    code = """
import os, rclpy
from rclpy.context import Context
from quad_msgs_py.testing import NotIsolatedError, isolated_graph
os.environ.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # the previous setting: sockets on 0.0.0.0
early = Context()
rclpy.init(context=early, domain_id=int(os.environ["PROBE_DOMAIN"]))
rclpy.create_node("early", context=early)  # this process's first participant: Fast DDS reads no profile
with isolated_graph() as graph:
    try:
        graph.add(rclpy.create_node("late", context=graph.context))
    except NotIsolatedError as exc:
        print("refused:", exc)
"""
    with lease_domain_id() as lease:
        env = dict(os.environ, PROBE_DOMAIN=str(lease.domain_id))
        done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert "refused: graph on domain" in done.stdout and str(PROFILE_FILE) in done.stdout, done.stdout + done.stderr
