"""kill -9 of each node during a recorded multi-process flight: honest outcome, exit status, readable bag, nothing left.

- the detector: the controller sees its publisher leave the graph and the chapter-7
  fallback flies the rest of the flight (the scenario's fault, a loss of
  effectiveness, is one the fallback is designed for); the run completes;
- the controller, the simulator, the recorder: the flight is aborted, ``quad run``
  exits with :data:`~quad_bringup.run.EXIT_ABORTED` and its report says which node
  exited with which status at which simulated time (the recorder's bag rebuilt
  from what it committed).
"""

import os
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_bringup import launcher
from quad_bringup.flight_log import read_flight
from quad_bringup.run import EXIT_ABORTED, EXIT_COMPLETED, EXIT_FAILED, main

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess, pytest.mark.slow]

#: Motor 3 loses half its effectiveness at 8 s, after the kill (1 s of wall time into the flight, at most ~6 s
#: simulated on an idle machine): the chapter-7 fallback is designed for it (the chapter-6 ILOC scheme is not).
SCENARIO = {
    "name": "node_failure",
    "duration_s": 12.0,
    "seed": 5,
    "controller": "switched",
    "inner_design": "ch6_iloc_inner",
    "reference": [[0, 0, 0, 0], [0.5, 0, 0, 0.2], [4.0, 0, 0, 0]],
    "faults": [{"type": "loss_of_effectiveness", "motor": 3, "profile": {"steps": {"initial": 1.0, "steps": [[8.0, 0.5]]}}}],
}


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def fly_and_kill(tmp_path: Path, node: str, monkeypatch) -> tuple[int, Path, list[int]]:
    """`quad run` of SCENARIO with `node` killed (SIGKILL) 1 s of wall time after the flight starts."""
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(SCENARIO))
    pids: list[int] = []
    start = launcher.Launch.start

    def start_and_arm(self):
        start(self)
        pids.extend(p.pid for p in self.processes.values())

        def kill() -> None:
            log = self.run_dir / "logs" / "quad_sim.log"
            deadline = time.monotonic() + 120  # generous: the simulator starts once every node is connected
            while time.monotonic() < deadline and not (log.exists() and "simulation started" in log.read_text()):
                time.sleep(0.05)
            time.sleep(1.0)
            self.processes[node].kill()

        threading.Thread(target=kill, daemon=True).start()

    monkeypatch.setattr(launcher.Launch, "start", start_and_arm)
    rc = main([str(path), "--out", str(tmp_path / "run")])
    return rc, tmp_path / "run", pids


@pytest.mark.parametrize("node", ["quad_control", "quad_sim", "recorder"])
def test_killing_a_node_the_flight_needs_aborts_it_and_says_so(tmp_path, monkeypatch, capsys, node):
    rc, run, pids = fly_and_kill(tmp_path, node, monkeypatch)
    out = capsys.readouterr()
    assert rc == EXIT_ABORTED, out.out + out.err
    assert not any(alive(pid) for pid in pids)
    report = (run / "report.md").read_text()
    assert f"aborted: {node} exited with status -9 (SIGKILL) at t = " in report
    bag = run / ("bag_recovered" if node == "recorder" else "bag")
    log = read_flight(bag)  # readable
    assert 0.0 < log.t[-1] < SCENARIO["duration_s"]


def test_killing_the_detector_hands_the_flight_to_the_fallback_which_completes_it(tmp_path, monkeypatch, capsys):
    rc, run, pids = fly_and_kill(tmp_path, "quad_fdd", monkeypatch)
    out = capsys.readouterr()
    assert rc == EXIT_COMPLETED, out.out + out.err
    assert not any(alive(pid) for pid in pids)
    log = read_flight(run / "bag")
    assert log.sim_status["outcome"] == "completed" and log.t[-1] == SCENARIO["duration_s"]
    fallback = log.control[:, 8] > 0.5
    assert fallback[-1] and not fallback[0]  # the fallback took over during the flight and flew to the end
    first = int(np.argmax(fallback))
    assert np.all(fallback[first:])  # latched
    assert log.counts["/quad/fdd/decision"] < log.t.size  # the detector's streams end where it died
    report = (run / "report.md").read_text()
    assert "node ended during the flight: quad_fdd exited with status -9 (SIGKILL)" in report
    assert "SAMPLES LOST" not in report  # the detector's streams ended with it; nothing else is short
    assert "is gone; falling back to ch7_switched_hinf_relaxed" in (run / "logs" / "quad_control.log").read_text()


LOSSY_CONTROLLER = '''
"""The controller node, losing ten of its /quad/control/state messages (a broken transport)."""
import itertools
import sys

from quad_control.node import ControllerNode
from quad_msgs_py.runtime import run_node


class LossyController(ControllerNode):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        publish, count = self._pub_state.publish, itertools.count()
        self._pub_state.publish = lambda msg: None if 250 <= next(count) < 260 else publish(msg)


NODE_CLASS = LossyController

if __name__ == "__main__":
    sys.exit(run_node(LossyController))
'''


def test_a_stream_short_of_samples_fails_the_run_and_the_report_says_which(tmp_path, monkeypatch, capsys):
    (tmp_path / "lossy_controller_for_test.py").write_text(LOSSY_CONTROLLER)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({**SCENARIO, "duration_s": 2.0, "node_modules": {"quad_control": "lossy_controller_for_test"}}))
    rc = main([str(path), "--out", str(tmp_path / "run")])
    out = capsys.readouterr()
    assert rc == EXIT_FAILED, out.out + out.err
    assert "FAILED: 1 stream(s) lost samples" in out.err
    report = (tmp_path / "run" / "report.md").read_text()
    assert "SAMPLES LOST: /quad/control/state: 491 of 501 samples (10 lost)" in report
    assert "/quad/sensors/odom" not in "".join(line for line in report.splitlines() if "SAMPLES LOST" in line)


def test_a_timeout_stops_the_flight_writes_what_was_flown_and_names_the_option(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({**SCENARIO, "duration_s": 500.0}))
    rc = main([str(path), "--out", str(tmp_path / "run"), "--timeout", "8"])
    out = capsys.readouterr()
    assert rc == EXIT_ABORTED, out.out + out.err
    report = (tmp_path / "run" / "report.md").read_text()
    assert "aborted: not finished within --timeout 8 s of wall time (flown to t = " in report
    assert read_flight(tmp_path / "run" / "bag").t[-1] > 0.5
