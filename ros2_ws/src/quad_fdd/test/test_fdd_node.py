"""The quad_fdd node in one process with the simulator: latency, isolation, no false alarm, stamp pairing."""

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from quad_fdd.node import FddNode
from quad_msgs_py import topics
from quad_msgs_py.conversions import diagnostics_to_decision, forces_to_joint_state, ns_from_stamp
from quad_msgs_py.testing import isolated_graph
from quad_sim.node import SimNode
from quad_sim.params import VehicleParams

pytestmark = [pytest.mark.ros]
H = VehicleParams().hover_force


class HoverPilot(Node):
    """Answers every sample with the hover command and records the detector's decisions."""

    def __init__(self, context):
        super().__init__("hover_pilot", context=context)
        self.decisions = []
        self.pub = self.create_publisher(JointState, topics.ROTOR_COMMANDS.name, topics.rclpy_qos(topics.ROTOR_COMMANDS))
        self.create_subscription(
            Odometry,
            topics.SENSORS.name,
            lambda m: self.pub.publish(forces_to_joint_state([H] * 4, ns_from_stamp(m.header.stamp))),
            topics.rclpy_qos(topics.SENSORS),
        )
        self.create_subscription(
            DiagnosticArray,
            topics.FDD_DECISION.name,
            lambda m: self.decisions.append((ns_from_stamp(m.header.stamp), diagnostics_to_decision(m)[0])),
            topics.rclpy_qos(topics.FDD_DECISION),
        )


def run(faults, duration, fdd_params=()):
    with isolated_graph() as graph:
        sim = SimNode(
            context=graph.context,
            parameter_overrides=[
                Parameter("duration_s", value=duration),
                Parameter("faults", value=faults),
                Parameter("seed", value=2),
                Parameter("linger_s", value=0.0),
                Parameter("wait_for_sensor_subscribers", value=2),
                Parameter("envelope.max_tilt_deg", value=89.0),  # open loop: flies on until it turns over
            ],
        )
        fdd = FddNode(context=graph.context, parameter_overrides=list(fdd_params))
        pilot = HoverPilot(graph.context)
        graph.add(sim, fdd, pilot)
        samples = round(duration * 250) + 1
        graph.spin_until(lambda: sim.finished and len(pilot.decisions) >= samples - 1, timeout_s=60)
        return fdd, pilot


def test_lost_motor_is_detected_and_isolated_within_the_persistence_time():
    fdd, pilot = run("[{type: loss_of_motor, motor: 3, intervals: [[0.3, 5.0]]}]", 0.76)  # open loop: turned over at ~0.8 s
    onset = next(t for t, faulty in pilot.decisions if faulty)
    assert [faulty for t, faulty in pilot.decisions if t >= onset] == [(3,)] * len([t for t, _ in pilot.decisions if t >= onset])
    latency = onset / 1e9 - 0.3
    assert 0.0 < latency < 0.08  # residual crossing (~30 ms) + 20 ms persistence
    assert fdd.rejected == 0 and fdd.decisions[-1][1] == (3,)


def test_decision_delay_parameter_adds_t_d():
    faults = "[{type: loss_of_motor, motor: 3, intervals: [[0.3, 5.0]]}]"
    _, base = run(faults, 0.76)  # open loop: turned over at ~0.8 s
    _, delayed = run(faults, 0.76, [Parameter("detector.decision_delay_s", value=0.1)])
    first = lambda decisions: next(t for t, faulty in decisions if faulty)  # noqa: E731
    assert first(delayed.decisions) - first(base.decisions) == 100_000_000


def test_no_false_alarm_in_a_noisy_healthy_flight():
    fdd, pilot = run("[]", 3.0)
    assert all(not faulty for _, faulty in pilot.decisions)
    assert fdd.processed == 751


def test_bad_detector_parameter_is_refused():
    with isolated_graph() as graph:
        with pytest.raises(ValueError, match="hysteresis"):
            FddNode(context=graph.context, parameter_overrides=[Parameter("detector.clear_threshold_n", value=0.5)])
