"""quad run's progress bar (quad_bringup.progress_monitor): simulated time to the end, faults and switches as they happen.

The same node shows it beside a graph of node processes and inside an in-process graph.
"""

import pytest

from quad_bringup.run import main as quad_run

pytestmark = pytest.mark.ros

SCENARIO = """\
name: progress
duration_s: 2.0
seed: 1
controller: switched
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[1.0, 2.0]]
"""


def _assert_the_bar_followed_the_flight(err: str) -> None:
    assert "2.00/2 s simulated" in err and "sim s/s = real-time factor" in err, err[-2000:]
    assert "t = 1.000 s: motor 3 healthy -> loss_of_motor" in err, err[-2000:]
    # The detector's decision (lockstep, so always this sample) and the controller's switch, as it logs it.
    # (An in-process flight also has the nodes' own console lines on stderr: "[INFO] [<time>] [quad_control]: t = ...".)
    switch = "[quad_control] t = 1.052 s: switched to the faulty controller of motor 3"
    assert switch in err, err[-2000:]
    assert err.index("motor 3 healthy -> loss_of_motor") < err.index(switch)


@pytest.mark.multiprocess
def test_the_bar_follows_the_bag_to_the_end_with_the_fault_and_the_switch(tmp_path, capfd):
    (tmp_path / "progress.yaml").write_text(SCENARIO)
    assert quad_run([str(tmp_path / "progress.yaml"), "--out", str(tmp_path / "run"), "--progress"]) == 0
    _assert_the_bar_followed_the_flight(capfd.readouterr().err)


def test_the_same_bar_for_an_in_process_flight(tmp_path, capfd):
    (tmp_path / "progress.yaml").write_text(SCENARIO)
    assert quad_run([str(tmp_path / "progress.yaml"), "--out", str(tmp_path / "run"), "--in-process", "--progress"]) == 0
    _assert_the_bar_followed_the_flight(capfd.readouterr().err)


def test_no_bar_when_stderr_is_no_terminal_or_with_no_progress(tmp_path, capfd):
    # Under pytest stderr is no terminal: the default is no bar, as --no-progress.
    (tmp_path / "progress.yaml").write_text(SCENARIO)
    for name, flag in (("default", []), ("off", ["--no-progress"])):
        assert quad_run([str(tmp_path / "progress.yaml"), "--out", str(tmp_path / name), "--in-process", *flag]) == 0
        err = capfd.readouterr().err
        assert "s simulated" not in err and "healthy -> loss_of_motor" not in err, err[-2000:]
