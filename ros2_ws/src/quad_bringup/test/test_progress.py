"""quad run's progress bar (quad_bringup.progress_monitor): simulated time to the end, faults and switches as they happen."""

import pytest

from quad_bringup.run import main as quad_run

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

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


def test_the_bar_follows_the_bag_to_the_end_with_the_fault_and_the_switch(tmp_path, capfd):
    (tmp_path / "progress.yaml").write_text(SCENARIO)
    assert quad_run([str(tmp_path / "progress.yaml"), "--out", str(tmp_path / "run"), "--progress"]) == 0
    err = capfd.readouterr().err
    assert "2.00/2 s simulated" in err and "sim s/s = real-time factor" in err, err[-2000:]
    assert "t = 1.000 s: motor 3 healthy -> loss_of_motor" in err
    # The detector's decision (lockstep, so always this sample) and the controller's switch, as it logs it.
    assert "[quad_control] t = 1.052 s: switched to the faulty controller of motor 3" in err
    assert err.index("motor 3 healthy -> loss_of_motor") < err.index("switched to the faulty controller")


def test_no_bar_for_an_in_process_flight(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        quad_run([str(tmp_path / "x.yaml"), "--in-process", "--progress"])
    assert exit_.value.code == 2 and "not with --in-process" in capsys.readouterr().err
