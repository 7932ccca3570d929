"""The sim node as its own process: SIGINT/SIGTERM stop it cleanly; bad parameters exit 2."""

import signal
import subprocess
import sys
import time

import pytest

from quad_msgs_py.isolation import isolated_environment, lease_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]


def start(tmp_path, params: str):
    path = tmp_path / "sim.yaml"
    path.write_text(f"quad_sim:\n  ros__parameters:\n{params}")
    lease = lease_domain_id()
    proc = subprocess.Popen(
        [sys.executable, "-m", "quad_sim.node", "--ros-args", "--params-file", str(path)],
        env=isolated_environment(lease.domain_id),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    return proc, lease


def wait_for_line(proc, text, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    seen = []
    while time.monotonic() < deadline:
        line = proc.stdout.readline().decode()
        seen.append(line)
        if text in line:
            return
        if not line and proc.poll() is not None:
            break
    raise AssertionError(f"'{text}' not printed; got: {''.join(seen)[-2000:]}")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_the_node_cleanly(tmp_path, sig):
    proc, lease = start(tmp_path, "    wait_for_sensor_subscribers: 0\n    wait_for_command_publishers: 0\n")
    try:
        wait_for_line(proc, "simulation started")
        proc.send_signal(sig)
        assert proc.wait(timeout=15) == 0
    finally:
        proc.kill()
        lease.release()


def test_bad_parameter_exits_2_with_the_reason(tmp_path):
    proc, lease = start(tmp_path, "    physics_rate_hz: 1100\n")
    try:
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 2
        assert b"physics_rate_hz = 1100: expected >= 1000 Hz and an integer multiple" in out
    finally:
        lease.release()
