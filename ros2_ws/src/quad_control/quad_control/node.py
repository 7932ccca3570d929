"""ROS 2 node ``quad_control``: outer velocity loop + switched inner loop (chapter 6 or 7).

Thin edge over :class:`quad_control.pipeline.ControllerPipeline`, built by
:func:`quad_control.configuration.build_controller_pipeline` from the node's
parameters (:data:`quad_control.configuration.CONTROLLER_PARAMETERS`), with gains
from the committed gain files (refused unless they re-certify for the configured
vehicle). Every sensor sample is answered by one rotor command and one
``/quad/control/state`` message, both carrying the sample's stamp.

Decision timing (mode source ``fdd``): the answer to t_k uses the detector's
decision on t_{k-1}; in lockstep it waits for it, in real time it never waits
(see :mod:`quad_control.pipeline`).

Detector loss: the node watches the publisher of ``/quad/fdd/decision``. Once it
has been matched, its disappearing (the detector's process ended or its
participant's lease expired) hands the vehicle to the chapter-7
``fallback_design`` from the sample waiting on, for the rest of the flight; the
node says so in its log and on ``/diagnostics`` (level WARN). No wall-clock
timeout decides anything in lockstep.

Start: the first command waits until the command publisher has matched
``wait_for_command_subscribers`` subscriptions (simulator, detector, recorder), so
none of them misses it.

Supervision: each switch is checked against the inner design's dwell-time / ADT
certificates; a violation is logged and reported on ``/diagnostics`` (WARN).
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from quad_control.configuration import CONTROLLER_PARAMETERS, NODE_NAME, build_controller_pipeline, controller_config_from_parameters
from quad_control.pipeline import NS_PER_S, Answer
from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import decode_decision_residuals, decode_odometry, encode_joint_state, encode_rotor_forces
from quad_msgs_py.conversions import MessageError, status_message
from quad_msgs_py.graph_guard import publisher_counts, trusted_publishers
from quad_msgs_py.runtime import EvaluationStream, StartGate, declare_parameters, run_node
from quad_msgs_py.topics import CONTROL_STATE_FIELDS, WORLD_FRAME

_WATCH_PERIOD_S = 0.1  # steady time between looks at the detector's publisher and at the start gate


class ControllerNode(Node):
    """The flight controller node; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        values = declare_parameters(self, CONTROLLER_PARAMETERS)
        config = controller_config_from_parameters(values)
        self.pipeline = build_controller_pipeline(config)
        self.core = self.pipeline.controller
        self.switch_log: list[tuple[int, str]] = []
        self._pub = intra_process.create_publisher(self, JointState, topics.ROTOR_COMMANDS)
        self._pub_state = intra_process.create_publisher(self, JointState, topics.CONTROL_STATE)
        self._state_stream = EvaluationStream(self._pub_state, values["always_publish_evaluation"])
        self._pub_diag = intra_process.create_publisher(self, DiagnosticArray, topics.DIAGNOSTICS)
        self._gate = StartGate([(self._pub, values["wait_for_command_subscribers"])])
        allowed = {t.topic: len(t.nodes) for t in trusted_publishers(values["trusted_publishers"], f"{NODE_NAME} parameter 'trusted_publishers'")}
        self._refusing = ""  # why inputs are refused (a foreign publisher), once one is
        self._last_stamp = 0  # of the last sample answered [ns]
        self._held: list[tuple[int, object]] = []  # readings received before the gate opened
        # Serialized bytes on the hot path (quad_msgs_py.cdr): rclpy's message objects cost more than the controller.
        self._sub_sensors = intra_process.create_subscription(self, Odometry, topics.SENSORS, self._on_sensors, raw=True)
        self._sub_decisions = None
        self._detector_seen = False
        if self.pipeline.reads_decisions:
            self._sub_decisions = intra_process.create_subscription(self, DiagnosticArray, topics.FDD_DECISION, self._on_decision, raw=True)
        self._allowed = [
            (sub.topic_name, allowed[sub.topic_name]) for sub in (self._sub_sensors, self._sub_decisions) if sub is not None and sub.topic_name in allowed
        ]
        self._publisher_counts = publisher_counts(self, [topic for topic, _ in self._allowed])
        steady = Clock(clock_type=ClockType.STEADY_TIME)  # in lockstep, simulated time stands still while we wait
        self.create_timer(_WATCH_PERIOD_S, self._watch, clock=steady)
        source = config.mode_source.value if self.core.reads_fault_mode else "state-dependent rule (no detector)"
        fallback = config.fallback_design if self.pipeline.reads_decisions else ""
        self.get_logger().info(
            f"{config.inner_design} + {config.outer_design}, mode source {source}, {config.timing.value} timing, "
            f"fallback {fallback or 'none'}; certificate {self.core.supervisor.certificate.describe()}"
        )

    def _unknown_input(self) -> bool:
        """True (for good) once an input topic has more publishers than the graph's own: its messages could be anyone's."""
        if not self._refusing:
            # The graph's count, not the subscription's matched count: the graph knows a writer
            # before it is matched with our reader, so this sees the sender of the message at hand.
            for (topic, allowed), count in zip(self._allowed, self._publisher_counts()):
                if count > allowed:
                    self._refusing = f"{topic} has {count} publishers, the graph has {allowed}"
                    text = f"{self._refusing}: its input is refused from now on (a foreign publisher; the flight cannot go on safely)"
                    self.get_logger().error(text)
                    self._publish_status(self._last_stamp, DiagnosticStatus.ERROR, text)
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
        """Release the readings held at the start once the gate opens; notice the detector's departure."""
        if self._held and self._gate.is_open():
            held, self._held = self._held, []
            for stamp, state in held:
                self._send(self.pipeline.add_sensor(stamp, state))
        if self._sub_decisions is None or not self.pipeline.reads_decisions:
            return
        if self._sub_decisions.get_publisher_count() > 0:
            self._detector_seen = True
        elif self._detector_seen:
            self._send(self.pipeline.detector_gone(f"the detector's publisher of {topics.FDD_DECISION.name} is gone"))

    def _send(self, answers: list[Answer]) -> None:
        for stamp, out, fallback in answers:
            self._last_stamp = stamp
            if fallback:
                text = f"t = {stamp / NS_PER_S:.3f} s: {fallback}; falling back to {self.core.design_name} (chapter 7, no detector) for the rest of the flight"
                self.get_logger().warn(text)
                self._publish_status(stamp, DiagnosticStatus.WARN, text)
            self._pub.publish(encode_rotor_forces(out.forces, stamp))
            if self._state_stream.wanted():
                self._pub_state.publish(encode_joint_state(stamp, CONTROL_STATE_FIELDS, position=out.state, frame=WORLD_FRAME))
            if out.switched:
                self.switch_log.append((stamp, out.mode))
                which = f" of motor {out.motor} ({self.core.design_name})" if out.motor else ""
                self.get_logger().info(f"t = {stamp / NS_PER_S:.3f} s: switched to the {out.mode} controller{which}")
            for violation in out.violations:
                self.get_logger().warn(f"switching certificate violated: {violation.message}")
                self._publish_status(stamp, DiagnosticStatus.WARN, violation.message)
            for verdict in out.unrecoverable:
                text = f"UNRECOVERABLE: {verdict.describe()}"
                self.get_logger().error(text)
                self._publish_status(stamp, DiagnosticStatus.ERROR, text)
            if stamp % NS_PER_S == 0:
                warn = self.core.supervisor.violations or self.core.fallback_at is not None
                level = DiagnosticStatus.ERROR if self.core.verdicts else DiagnosticStatus.WARN if warn else DiagnosticStatus.OK
                self._publish_status(stamp, level, "running")

    def _publish_status(self, stamp: int, level, message: str) -> None:
        self._pub_diag.publish(status_message(NODE_NAME, level, message, self.core.status(), stamp))


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = ControllerNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``controller_node``)."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
