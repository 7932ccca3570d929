"""ROS 2 node ``quad_fdd``: the actuator fault detector behind the topic contract.

Thin edge over :class:`quad_fdd.pipeline.DetectorPipeline` (observer and
detector). Inputs are paired by stamp, never by arrival order: the sample
stamped t_k is corrected and decided once its sensor reading is in (and the
previous sample has been predicted), and predicted once the rotor command that
answers it is in, so the same inputs always give the same decisions, and the
decision on t_k is published before the controller has answered t_k. Publishes
the decision and the residuals for every sample, and its health on ``/diagnostics``.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from quad_fdd.pipeline import FDD_PARAMETERS, DetectorPipeline, ProcessedSample, RejectedInput, cores_from_parameters
from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import decode_odometry, decode_rotor_forces, encode_decision, encode_joint_state, peek_stamp_ns
from quad_msgs_py.conversions import MessageError, status_message
from quad_msgs_py.runtime import EvaluationStream, StartGate, declare_parameters, run_node
from quad_msgs_py.topics import ROTOR_NAMES

NODE_NAME = "quad_fdd"
#: An input's decoder (raw CDR -> stamp [ns], value) and the pipeline's method that takes it.
_Decode = Callable[[bytes], tuple[int, Any]]
_Add = Callable[[int, Any], list[ProcessedSample]]
NS_PER_S = 1_000_000_000


class FddNode(Node):
    """The detector node; see the module docstring and the topic table."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        values = declare_parameters(self, FDD_PARAMETERS)
        self.pipeline = DetectorPipeline(*cores_from_parameters(values, f"{NODE_NAME} parameters"))
        self.rejected = 0
        self.decisions: list[tuple[int, tuple[int, ...]]] = []  # (stamp_ns, faulty motors) at each change, for tests and reports
        self._pub_decision = intra_process.create_publisher(self, DiagnosticArray, topics.FDD_DECISION)
        self._pub_residuals = intra_process.create_publisher(self, JointState, topics.FDD_RESIDUALS)
        always = values["always_publish_evaluation"]
        self._residual_stream = EvaluationStream(self._pub_residuals, always)
        self._pub_diag = intra_process.create_publisher(self, DiagnosticArray, topics.DIAGNOSTICS)
        self._gate = StartGate([(self._pub_decision, values["wait_for_decision_subscribers"]), (self._pub_residuals, int(always))])
        self._held: list[tuple[bytes, _Decode, _Add, str]] = []  # inputs received before the gate opened
        self._ready_file = values["ready_file"]
        self._gate_timer = self.create_timer(0.01, self._watch_gate, clock=Clock(clock_type=ClockType.STEADY_TIME))
        # Serialized bytes on the hot path (quad_msgs_py.cdr): rclpy's message objects cost more than the observer.
        intra_process.create_subscription(self, Odometry, topics.SENSORS, self._on_sensors, raw=True)
        intra_process.create_subscription(self, JointState, topics.ROTOR_COMMANDS, self._on_command, raw=True)

    @property
    def processed(self) -> int:
        """Samples processed so far."""
        return self.pipeline.processed

    def _on_sensors(self, raw: bytes) -> None:
        self._take(raw, decode_odometry, self.pipeline.add_sensor, "sensor sample")

    def _on_command(self, raw: bytes) -> None:
        self._take(raw, decode_rotor_forces, self.pipeline.add_command, "rotor command")

    def _watch_gate(self) -> None:
        """Once every decision reader is matched: say so (ready file), then take the inputs held until now."""
        if not self._gate.is_open():
            return
        self._gate_timer.cancel()
        if self._ready_file:
            Path(self._ready_file).touch()
        held, self._held = self._held, []
        for item in held:
            self._take(*item)

    def _take(self, raw: bytes, decode: _Decode, add: _Add, what: str) -> None:
        """Decode one input, hand it to the pipeline, publish what it completes; count and report a bad one."""
        if self._held or not self._gate.is_open():
            self._held.append((raw, decode, add, what))
            return
        try:
            stamp, value = decode(raw)
            self._publish(add(stamp, value))
        except MessageError as exc:
            self._reject(f"{what} at {peek_stamp_ns(raw)} ns: {exc}")
        except RejectedInput as exc:
            self._reject(str(exc))

    def _publish(self, samples: list[ProcessedSample]) -> None:
        """Log changes and publish decision, residuals (and, each simulated second, status) of each sample."""
        for sample in samples:
            stamp, estimate, decision = sample.stamp_ns, sample.estimate, sample.decision
            if not self.decisions or self.decisions[-1][1] != decision.faulty_motors:
                self.decisions.append((stamp, decision.faulty_motors))
                self.get_logger().info(f"t = {stamp / NS_PER_S:.3f} s: faulty motors {list(decision.faulty_motors) or 'none'}")
            self._pub_decision.publish(encode_decision(stamp, decision.faulty_motors, estimate.residuals))
            if self._residual_stream.wanted():
                self._pub_residuals.publish(encode_joint_state(stamp, ROTOR_NAMES, position=estimate.rotor_forces, effort=estimate.residuals))
            if stamp % NS_PER_S == 0:
                self._publish_status(stamp)

    def _reject(self, what: str) -> None:
        self.rejected += 1
        self.get_logger().warn(f"ignored {what}", throttle_duration_sec=1.0)

    def _publish_status(self, stamp: int) -> None:
        level = DiagnosticStatus.WARN if self.rejected else DiagnosticStatus.OK
        values = {
            "samples_processed": self.processed,
            "inputs_rejected": self.rejected,
            "faulty_motors": ",".join(map(str, self.decisions[-1][1])) if self.decisions else "",
        }
        self._pub_diag.publish(status_message(NODE_NAME, level, "running", values, stamp))


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = FddNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``fdd_node``)."""
    return run_node(FddNode, args)


if __name__ == "__main__":
    sys.exit(main())
