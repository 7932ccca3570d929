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
from quad_control.pipeline_inputs import PipelineInputs
from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import encode_joint_state, encode_rotor_forces
from quad_msgs_py.conversions import status_message
from quad_msgs_py.graph_guard import trusted_publishers
from quad_msgs_py.runtime import EvaluationStream, StartGate, declare_parameters, run_node
from quad_msgs_py.topics import CONTROL_STATE_FIELDS, WORLD_FRAME

_WATCH_PERIOD_S = 0.1  # steady time between looks at the detector's publisher and at the start gate


class ControllerNode(PipelineInputs, Node):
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
        self._init_inputs()
        # Serialized bytes on the hot path (quad_msgs_py.cdr): rclpy's message objects cost more than the controller.
        self._sub_sensors = intra_process.create_subscription(self, Odometry, topics.SENSORS, self._on_sensors, raw=True)
        self._sub_decisions = None
        if self.pipeline.reads_decisions:
            self._sub_decisions = intra_process.create_subscription(self, DiagnosticArray, topics.FDD_DECISION, self._on_decision, raw=True)
        self._allowed = [(sub.topic_name, allowed[sub.topic_name]) for sub in (self._sub_sensors, self._sub_decisions) if sub is not None and sub.topic_name in allowed]
        steady = Clock(clock_type=ClockType.STEADY_TIME)  # in lockstep, simulated time stands still while we wait
        self.create_timer(_WATCH_PERIOD_S, self._watch, clock=steady)
        source = config.mode_source.value if self.core.reads_fault_mode else "state-dependent rule (no detector)"
        fallback = config.fallback_design if self.pipeline.reads_decisions else ""
        self.get_logger().info(
            f"{config.inner_design} + {config.outer_design}, mode source {source}, {config.timing.value} timing, "
            f"fallback {fallback or 'none'}; certificate {self.core.supervisor.certificate.describe()}"
        )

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
