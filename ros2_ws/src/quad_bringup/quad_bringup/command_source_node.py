"""ROS 2 node flying a scenario's own controller (``controller: external``, :mod:`quad_bringup.command_source`).

It runs under the controller's name (``quad_control``), on the controller's contract
topics: it reads ``/quad/sensors/odom`` (and ``/quad/fdd/decision`` when the source reads
decisions), hands them to the command source built from its parameters
(:data:`quad_bringup.command_source.COMMAND_SOURCE_PARAMETERS`), and publishes each answer
as the rotor command and the ``/quad/control/state`` of the sample it answers, with a
``/diagnostics`` status every simulated second. So the simulator's lockstep, the
recorder, the completeness check, the graph guard and the report treat it as they treat
the thesis's controller node.

Start: the first command waits until ``wait_for_command_subscribers`` subscriptions have
matched the command topic. Detector loss: once the decision publisher has been matched,
its leaving is handed to the source (``detector_gone``). Input topics with more
publishers than ``trusted_publishers`` lists are refused from then on (a foreign
publisher; the simulator ends a lockstep flight on it).
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from quad_bringup.command_source import COMMAND_SOURCE_PARAMETERS, build_command_source, parameters_from_values
from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import decode_decision_residuals, decode_odometry, encode_joint_state, encode_rotor_forces
from quad_msgs_py.conversions import MessageError, status_message
from quad_msgs_py.graph_guard import trusted_publishers
from quad_msgs_py.runtime import EvaluationStream, StartGate, declare_parameters, run_node

NODE_NAME = "quad_control"  # the controller's place in the graph
_NS_PER_S = 1_000_000_000
_WATCH_PERIOD_S = 0.1  # steady time between looks at the start gate and the detector's publisher


class CommandSourceNode(Node):
    """The generic controller node; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        values = declare_parameters(self, COMMAND_SOURCE_PARAMETERS)
        where = f"{self.get_name()} parameters"
        self.pipeline = build_command_source(parameters_from_values(values, where), f"{where}: 'command_source'")
        self._pub = intra_process.create_publisher(self, JointState, topics.ROTOR_COMMANDS)
        self._pub_state = intra_process.create_publisher(self, JointState, topics.CONTROL_STATE)
        self._state_stream = EvaluationStream(self._pub_state, values["always_publish_evaluation"])
        self._pub_diag = intra_process.create_publisher(self, DiagnosticArray, topics.DIAGNOSTICS)
        self._gate = StartGate([(self._pub, values["wait_for_command_subscribers"])])
        allowed = {t.topic: len(t.nodes) for t in trusted_publishers(values["trusted_publishers"], f"{where}: 'trusted_publishers'")}
        self._held: list[tuple[int, object]] = []  # readings received before the gate opened
        self._refusing = ""
        self._sub_sensors = intra_process.create_subscription(self, Odometry, topics.SENSORS, self._on_sensors, raw=True)
        self._sub_decisions = None
        if self.pipeline.reads_decisions:
            self._sub_decisions = intra_process.create_subscription(self, DiagnosticArray, topics.FDD_DECISION, self._on_decision, raw=True)
        self._detector_seen = False
        self._allowed = [(s.topic_name, allowed[s.topic_name]) for s in (self._sub_sensors, self._sub_decisions) if s is not None and s.topic_name in allowed]
        self.create_timer(_WATCH_PERIOD_S, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        reads = "reads the detector's decisions" if self.pipeline.reads_decisions else "reads no detector"
        self.get_logger().info(f"command source {self.pipeline.spec} ({reads})")

    def _unknown_input(self) -> bool:
        """True (for good) once an input topic has more publishers than the graph's own."""
        if not self._refusing:
            for topic, allowed in self._allowed:
                count = self.count_publishers(topic)
                if count > allowed:
                    self._refusing = f"{topic} has {count} publishers, the graph has {allowed}: its input is refused from now on"
                    self.get_logger().error(self._refusing)
                    self._publish_status(0, DiagnosticStatus.ERROR, self._refusing)
        return bool(self._refusing)

    def _on_sensors(self, raw: bytes) -> None:
        if self._unknown_input():
            return
        try:
            stamp, state = decode_odometry(raw)
        except MessageError as exc:
            self.get_logger().warn(f"ignored sensor sample: {exc}", throttle_duration_sec=1.0)
            return
        if not self._gate.is_open():
            self._held.append((stamp, state))
            return
        self._send(self.pipeline.add_sensor(stamp, state))

    def _on_decision(self, raw: bytes) -> None:
        if self._unknown_input():
            return
        try:
            stamp, faulty, residuals = decode_decision_residuals(raw)
        except MessageError as exc:
            self.get_logger().warn(f"ignored decision: {exc}", throttle_duration_sec=1.0)
            return
        self._send(self.pipeline.add_decision(stamp, faulty, residuals))

    def _watch(self) -> None:
        if self._held and self._gate.is_open():
            held, self._held = self._held, []
            for stamp, state in held:
                self._send(self.pipeline.add_sensor(stamp, state))
        if self._sub_decisions is None:
            return
        if self._sub_decisions.get_publisher_count() > 0:
            self._detector_seen = True
        elif self._detector_seen:
            self._send(self.pipeline.detector_gone(f"the detector's publisher of {topics.FDD_DECISION.name} is gone"))

    def _send(self, answers) -> None:
        for stamp, out, fallback in answers:
            if fallback:
                self.get_logger().warn(f"t = {stamp / _NS_PER_S:.3f} s: {fallback}")
                self._publish_status(stamp, DiagnosticStatus.WARN, fallback)
            self._pub.publish(encode_rotor_forces(out.forces, stamp))
            if self._state_stream.wanted():
                self._pub_state.publish(encode_joint_state(stamp, topics.CONTROL_STATE_FIELDS, position=out.state, frame=topics.WORLD_FRAME))
            if out.switched:
                self.get_logger().info(f"t = {stamp / _NS_PER_S:.3f} s: switched to the {out.mode} controller")
            if stamp % _NS_PER_S == 0:
                self._publish_status(stamp, DiagnosticStatus.OK, "running")

    def _publish_status(self, stamp: int, level, message: str) -> None:
        self._pub_diag.publish(status_message(NODE_NAME, level, message, self.pipeline.status(), stamp))


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = CommandSourceNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``python -m quad_bringup.command_source_node``)."""
    return run_node(CommandSourceNode, args)


if __name__ == "__main__":
    sys.exit(main())
