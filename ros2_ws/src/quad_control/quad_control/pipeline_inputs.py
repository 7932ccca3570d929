"""The input side of a node that flies a controller pipeline: sensor samples and decisions in, answers out.

ROS edge shared by the controller node (:mod:`quad_control.node`) and the generic
command-source node (``quad_bringup.command_source_node``): both take the same serialized
inputs, refuse them once a topic has more publishers than the graph's own, hold the
readings received before their start gate opens, and notice the detector's departure.
What they do with the answers (:meth:`PipelineInputs._send`) is theirs.

A node mixing this in sets, before spinning: ``pipeline`` (``add_sensor``, ``add_decision``,
``detector_gone``, ``reads_decisions``), ``_gate`` (a ``StartGate``), ``_allowed``
(``[(topic, publishers the graph has)]``), ``_sub_decisions`` (or None), calls
:meth:`_init_inputs`, and defines ``_send(answers)`` (which sets ``_last_stamp``) and
``_publish_status(stamp, level, message)``.
"""

from __future__ import annotations

from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus

from quad_msgs_py import topics
from quad_msgs_py.cdr import decode_decision_residuals, decode_odometry
from quad_msgs_py.conversions import MessageError


class PipelineInputs:
    """Mixin for an rclpy ``Node``: the pipeline's input callbacks (see the module docstring)."""

    pipeline: Any
    _gate: Any
    _allowed: list[tuple[str, int]]
    _sub_decisions: Any

    def _init_inputs(self) -> None:
        self._refusing = ""  # why inputs are refused (a foreign publisher), once one is
        self._last_stamp = 0  # of the last sample answered [ns]
        self._held: list[tuple[int, object]] = []  # readings received before the gate opened
        self._detector_seen = False

    def _unknown_input(self) -> bool:
        """True (for good) once an input topic has more publishers than the graph's own: its messages could be anyone's."""
        if not self._refusing:
            # The graph's count, not the subscription's matched count: the graph knows a writer
            # before it is matched with our reader, so this sees the sender of the message at hand.
            for topic, allowed in self._allowed:
                count = self.count_publishers(topic)  # the Node's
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
