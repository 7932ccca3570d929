"""The closed loop as a ROS graph in one process: simulator + detector + controller recover from an ILOM fault."""

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from quad_control.node import ControllerNode
from quad_fdd.node import FddNode
from quad_msgs_py import topics
from quad_msgs_py.conversions import ns_from_stamp, odometry_to_state
from quad_msgs_py.testing import isolated_graph
from quad_sim.node import SimNode

pytestmark = [pytest.mark.ros]


class Truth(Node):
    def __init__(self, context):
        super().__init__("truth_probe", context=context)
        self.states = []
        self.create_subscription(Odometry, topics.GROUND_TRUTH.name, lambda m: self.states.append(odometry_to_state(m)), topics.rclpy_qos(topics.GROUND_TRUTH))


def fly(mode_source, duration=9.0):
    faults = "[{type: loss_of_motor, motor: 3, intervals: [[2.0, 6.0]]}]"
    with isolated_graph() as graph:
        sim = SimNode(
            context=graph.context,
            parameter_overrides=[
                Parameter("duration_s", value=duration),
                Parameter("faults", value=faults),
                Parameter("seed", value=4),
                Parameter("linger_s", value=0.0),
                Parameter("wait_for_sensor_subscribers", value=2 if mode_source == "fdd" else 1),
            ],
        )
        nodes = [
            sim,
            ControllerNode(
                context=graph.context,
                parameter_overrides=[
                    Parameter("mode_source", value=mode_source),
                    Parameter("reference", value="[[0, 0, 0, 0], [1, 0, 0, 0.3], [4, 0, 0, 0]]"),
                ],
            ),
            Truth(graph.context),
        ]
        if mode_source == "fdd":
            nodes.append(FddNode(context=graph.context))
        graph.add(*nodes)
        graph.spin_until(lambda: sim.finished, timeout_s=120)
        return sim, nodes[1], np.array(nodes[2].states)


def test_switched_scheme_with_the_detector_recovers_from_a_lost_motor():
    # 10 s: the return is seen ~0.26 s after the motor restarts (its probe force rises from rest
    # as (1 - e^(-t/tau))^2) and the recovery's tilt leaves ~1 m/s of x velocity, which the outer
    # loop brings back under 0.5 m/s ~2.5 s later (0.67 m/s over 8-9 s, 0.36 m/s at 9 s).
    sim, controller, truth = fly("fdd", duration=10.0)
    assert sim.sim.outcome.value == "completed"
    switches = [(t / 1e9, mode) for t, mode in controller.switch_log]
    assert [m for _, m in switches] == ["faulty", "healthy"]
    assert 2.0 < switches[0][0] < 2.1  # detection latency < 100 ms
    assert 6.0 < switches[1][0] < 6.3  # residual recovery: the probe force shows the motor is back
    tilt = np.degrees(np.abs(truth[:, :2])).max()
    assert tilt < 30.0
    assert abs(truth[-1, 5]) < 0.3  # spin stopped after the motor came back
    assert np.abs(truth[-250:, 9:12]).max() < 0.5  # velocities back near the (zero) reference


def test_healthy_only_controller_loses_the_vehicle():
    sim, controller, truth = fly("healthy_only")
    assert controller.switch_log == []
    assert sim.sim.outcome.value == "vehicle_lost" or np.degrees(np.abs(truth[:, :2])).max() > 45.0


class Recorder(Node):
    """Keeps the controller's per-sample state and every diagnostics status."""

    def __init__(self, context):
        super().__init__("state_probe", context=context)
        self.states, self.warnings = [], []
        self.create_subscription(
            JointState,
            topics.CONTROL_STATE.name,
            lambda m: self.states.append((ns_from_stamp(m.header.stamp), tuple(m.position))),
            topics.rclpy_qos(topics.CONTROL_STATE),
        )
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS.name, self._on_diag, topics.rclpy_qos(topics.DIAGNOSTICS))

    def _on_diag(self, msg):
        self.warnings += [s.message for s in msg.status if s.name == "quad_control" and s.level == DiagnosticStatus.WARN]


def test_a_silent_detector_hands_the_vehicle_to_the_chapter_7_fallback():
    # Motor 3 loses half its effectiveness at 1.5 s; the detector leaves the graph at 1.0 s.
    faults = "[{type: loss_of_effectiveness, motor: 3, profile: {steps: {initial: 1.0, steps: [[1.5, 0.5]]}}}]"
    with isolated_graph() as graph:
        controller = ControllerNode(
            context=graph.context,
            parameter_overrides=[
                Parameter("inner_design", value="ch6_iloc_inner"),
            ],
        )
        fdd, probe = FddNode(context=graph.context), Recorder(graph.context)
        graph.add(controller, fdd, probe)
        graph.spin_until(lambda: controller._pub_state.get_subscription_count() >= 1, timeout_s=30)  # the probe hears every sample
        sim = SimNode(
            context=graph.context,
            parameter_overrides=[
                Parameter("duration_s", value=6.0),
                Parameter("faults", value=faults),
                Parameter("seed", value=2),
                Parameter("linger_s", value=0.0),
                Parameter("wait_for_sensor_subscribers", value=2),
            ],
        )
        graph.add(sim)
        graph.spin_until(lambda: sim.sim.stamp_ns >= 1_000_000_000, timeout_s=60)
        # The detector stops and its decision publisher leaves the graph, as when its process dies.
        fdd._take = lambda *args: None
        fdd.destroy_publisher(fdd._pub_decision)
        graph.spin_until(lambda: sim.finished, timeout_s=120)
    assert sim.sim.outcome.value == "completed"
    fallback_at = controller.core.fallback_at
    assert fallback_at is not None and 1.0 <= fallback_at <= 1.02  # the first sample left without a decision
    states = np.array([v for _, v in sorted(probe.states)])
    assert states.shape == (1501, 10)
    assert np.all(states[:250, 8] == 0.0) and np.all(states[260:, 8] == 1.0)
    assert any("is gone; falling back to ch7_switched_hinf_relaxed" in w for w in probe.warnings)
    assert set(np.unique(states[260:, 7])) <= {1.0, 2.0}
