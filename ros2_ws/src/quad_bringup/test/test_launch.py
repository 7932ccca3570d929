"""Multi-process runs through the launcher: a whole flight, a killed node, no orphans."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from quad_bringup.flight_log import FlightLogError, read_flight
from quad_bringup.launcher import Launch, LaunchError, NodeSpec, _start_node, pinned
from quad_bringup.run import graph, main
from quad_bringup.scenario import scenario_from_mapping

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

SHORT = {
    "name": "smoke",
    "controller": "feedforward",
    "duration_s": 1.0,
    "seed": 5,
    "faults": [{"type": "loss_of_motor", "motor": 2, "intervals": [[0.5, 0.7]]}],
}


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def write(tmp_path, mapping):
    import yaml

    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(mapping))
    return path


def test_run_flies_records_and_reports(tmp_path, capsys):
    out = tmp_path / "run"
    assert main([str(write(tmp_path, SHORT)), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "Open-loop feed-forward" in printed and f"bag:    {out / 'bag'}" in printed
    log = read_flight(out / "bag")
    assert log.t.size == 251 and log.t[0] == 0.0 and log.t[-1] == pytest.approx(1.0)  # nothing lost
    from quad_msgs_py import topics

    streams = (topics.CLOCK, topics.SENSORS, topics.GROUND_TRUTH, topics.ROTOR_COMMANDS, topics.ROTOR_FORCES)
    assert [log.counts[t.name] for t in streams] == [251] * len(streams)
    assert [k[1] for _, k in log.fault_events] == ["healthy", "loss_of_motor", "healthy"]
    assert log.sim_status["outcome"] == "completed"
    np.testing.assert_allclose(log.commands, 0.468 * 9.81 / 4)
    assert (out / "plots" / "flight.png").stat().st_size > 10_000
    assert "| outcome | completed |" in (out / "report.md").read_text()
    # Determinism across processes: a second run, placed on CPUs (--pin), records the same flight.
    out2 = tmp_path / "run2"
    assert main([str(write(tmp_path, SHORT)), "--out", str(out2), "--pin"]) == 0
    again = read_flight(out2 / "bag")
    np.testing.assert_array_equal(log.truth, again.truth)
    np.testing.assert_array_equal(log.measured, again.measured)


def test_pinned_puts_the_lockstep_pair_on_one_cpu_and_the_detector_on_another(monkeypatch):
    specs = [NodeSpec(n, "m") for n in ("recorder", "quad_fdd", "quad_control", "quad_sim")]
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {4, 7})
    assert {n.name: n.cpus for n in pinned(specs)} == {"recorder": (7,), "quad_fdd": (7,), "quad_control": (4,), "quad_sim": (4,)}
    assert all(n.batch_scheduling for n in pinned(specs)) and not any(n.cpus for n in specs)  # copies; the input is unchanged
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3})
    assert [n.cpus for n in pinned(specs)] == [(2,), (1,), (0,), (0,)]
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {3})
    with pytest.raises(LaunchError, match="two CPUs or more"):
        pinned(specs)


def test_a_node_process_starts_on_its_cpus_under_its_scheduling_policy():
    cpu = max(os.sched_getaffinity(0))
    probe = "import os; print(sorted(os.sched_getaffinity(0)), os.sched_getscheduler(0) == os.SCHED_BATCH)"
    for spec, expected in (
        (NodeSpec("n", "m", cpus=(cpu,), batch_scheduling=True), f"[{cpu}] True"),
        (NodeSpec("n", "m"), f"{sorted(os.sched_getaffinity(0))} False"),
    ):
        out = subprocess.run([sys.executable, "-c", probe], preexec_fn=_start_node(spec), capture_output=True, text=True, timeout=30)
        assert out.stdout.strip() == expected


def test_a_killed_node_aborts_the_run_naming_it_and_leaves_no_process(tmp_path):
    scenario = scenario_from_mapping({**SHORT, "duration_s": 200.0}, "inline")
    launch = Launch(graph(scenario, tmp_path / "bag"), primary="quad_sim", run_dir=tmp_path, timeout_s=60)

    def kill_feedforward():
        sim_log = tmp_path / "logs" / "quad_sim.log"
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (sim_log.exists() and "simulation started" in sim_log.read_text()):
            time.sleep(0.05)  # the simulator starts last, once the recorder is connected
        time.sleep(1.0)  # fly a little
        launch.processes["feedforward"].kill()

    killer = threading.Thread(target=kill_feedforward)
    killer.start()
    result = launch.run()
    killer.join()
    assert result.aborted is not None and result.aborted.describe() == "feedforward exited with status -9 (SIGKILL)"
    assert result.exits == (result.aborted,) and not result.flew_to_the_end
    pids = [p.pid for p in launch.processes.values()]
    assert all(p.returncode is not None for p in launch.processes.values())
    assert not any(alive(pid) for pid in pids)
    # The recorder was stopped with SIGINT and closed its bag properly.
    log = read_flight(tmp_path / "bag")
    assert log.t.size > 10


def test_sigint_to_quad_run_stops_every_node(tmp_path):
    path = write(tmp_path, {**SHORT, "duration_s": 500.0})
    env = dict(os.environ)
    proc = subprocess.Popen(
        [sys.executable, "-m", "quad_bringup.run", str(path), "--out", str(tmp_path / "run")],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    deadline = time.monotonic() + 60
    children = []
    while len(children) < 3 and time.monotonic() < deadline:  # the simulator starts last
        time.sleep(0.2)
        children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    assert len(children) == 3, children
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    output, _ = proc.communicate(timeout=30)
    assert proc.returncode == 130, output
    assert b"interrupted; every node stopped" in output
    assert not any(alive(int(pid)) for pid in children)


def test_corrupt_bag_gives_a_clear_error(tmp_path):
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 9}\n")
    with pytest.raises(FlightLogError, match="cannot read as a rosbag2 bag"):
        read_flight(bag)
    with pytest.raises(FlightLogError):
        read_flight(tmp_path / "missing")


def test_switched_recovery_through_the_launcher(tmp_path):
    # Every node in its own process: sim, detector, controller, recorder.
    scenario = {
        "name": "ilom_short",
        "duration_s": 8.0,
        "seed": 3,
        "controller": "switched",
        "reference": [[0, 0, 0, 0], [1, 0, 0, 0.3], [4, 0, 0, 0]],
        "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[2.0, 6.0]]}],
    }
    out = tmp_path / "run"
    assert main([str(write(tmp_path, scenario)), "--out", str(out)]) == 0
    log = read_flight(out / "bag")
    assert log.sim_status["outcome"] == "completed" and log.t[-1] == pytest.approx(8.0)
    from quad_msgs_py import topics

    streams = [t.name for t in topics.ALL_TOPICS if t.qos.depth == topics.SENSORS.qos.depth and t.name != topics.DIAGNOSTICS.name]
    assert {name: log.counts[name] for name in streams} == {name: 2001 for name in streams}  # the recorder lost nothing
    # The same flight with every node in this process: the same bag contents, sample for sample.
    assert main([str(write(tmp_path, scenario)), "--out", str(tmp_path / "inproc"), "--in-process"]) == 0
    inproc = read_flight(tmp_path / "inproc" / "bag")
    for field in ("t", "truth", "measured", "rotor_forces", "command_t", "commands", "control", "decision_t", "decisions", "residuals"):
        np.testing.assert_array_equal(getattr(inproc, field), getattr(log, field), err_msg=field)
    assert inproc.counts == log.counts
    assert np.degrees(np.abs(log.truth[:, :2])).max() < 30.0
    assert abs(log.truth[-1, 5]) < 0.3  # the spin stopped once motor 3 was back
    assert log.counts["/quad/fdd/decision"] == 2001
    # The motor-3 command carries the probe force only while the controller is in faulty mode.
    faulty = (log.command_t > 2.1) & (log.command_t < 6.0)
    assert np.all(log.commands[faulty, 2] >= 0.3 - 1e-12)


def test_nodes_die_with_a_launcher_killed_hard(tmp_path):
    path = write(tmp_path, {**SHORT, "duration_s": 500.0})
    proc = subprocess.Popen(
        [sys.executable, "-m", "quad_bringup.run", str(path), "--out", str(tmp_path / "run")], stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT
    )
    deadline = time.monotonic() + 60
    children = []
    while len(children) < 3 and time.monotonic() < deadline:
        time.sleep(0.2)
        children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    assert len(children) == 3, children
    proc.kill()  # no chance to clean up
    proc.wait(timeout=10)
    deadline = time.monotonic() + 20
    while any(alive(int(pid)) for pid in children) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(alive(int(pid)) for pid in children)


_STAGE_NODE = """
import pathlib, sys, time, yaml
params = yaml.safe_load(open(sys.argv[sys.argv.index("--params-file") + 1]))
(name, p), = ((k, v["ros__parameters"]) for k, v in params.items())
log = pathlib.Path(p["log"])
with log.open("a") as f:
    f.write(f"{name} started {time.monotonic()}\\n")
if p.get("ready_file"):
    time.sleep(1.0)  # a node that takes its time to connect
    pathlib.Path(p["ready_file"]).touch()
    with log.open("a") as f:
        f.write(f"{name} ready {time.monotonic()}\\n")
    time.sleep(30)  # until the launcher stops it
else:
    while not pathlib.Path(p["start_file"]).exists():
        time.sleep(0.01)
    with log.open("a") as f:
        f.write(f"{name} go {time.monotonic()}\\n")
"""


def test_a_primary_with_a_start_file_loads_with_the_others_and_goes_once_they_are_ready(tmp_path, monkeypatch):
    # quad run's simulator (start_file): its process starts with the others, so it loads while they
    # do, but the launcher creates the start file only once every ready file exists.
    (tmp_path / "stage_node.py").write_text(_STAGE_NODE)
    monkeypatch.setenv("PYTHONPATH", f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    log = tmp_path / "stages.log"
    ready, start = tmp_path / "other.ready", tmp_path / "primary.start"
    nodes = [
        NodeSpec("other", "stage_node", {"log": str(log), "ready_file": str(ready)}, ready_file=str(ready)),
        NodeSpec("primary", "stage_node", {"log": str(log), "start_file": str(start)}, start_file=str(start)),
    ]
    start.touch()  # a previous launch's: removed before anything starts
    result = Launch(nodes, "primary", tmp_path / "run", timeout_s=60).run()
    assert result.exit_codes["primary"] == 0, result
    t = {" ".join(line.split()[:2]): float(line.split()[2]) for line in log.read_text().splitlines()}
    assert t["primary started"] < t["other ready"] <= t["primary go"], t
