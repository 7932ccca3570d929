"""ROS 2 node ``feedforward``: answers every sensor sample with the hover thrust m g / 4 per rotor.

An open-loop command source for comparison flights (scenario controller
``feedforward``): it closes the lockstep loop but applies no feedback, so any
fault or disturbance goes uncorrected. It says so when it starts.

Start: like the controller, it answers nothing until its command publisher has matched
``wait_for_command_subscribers`` subscriptions (simulator, detector, recorder;
:class:`quad_msgs_py.runtime.StartGate`): a reader that has matched this writer may not
yet be matched by it, and a reliable message published then never reaches that reader.
"""

from __future__ import annotations

import sys

from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from quad_msgs_py import intra_process, topics
from quad_msgs_py.conversions import forces_to_joint_state, ns_from_stamp
from quad_msgs_py.runtime import StartGate, run_node
from quad_sim.params import VehicleParams

NODE_NAME = "feedforward"
_GATE_PERIOD_S = 0.01  # steady time between looks at the start gate (the simulator stands still meanwhile)


class FeedforwardNode(Node):
    """Open-loop hover command source (no feedback)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.declare_parameter(
            "hover_force",
            VehicleParams().hover_force,
            ParameterDescriptor(
                description="thrust per rotor [N], normally m g / 4",
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=100.0, step=0.0)],
                read_only=True,
            ),
        )
        self.declare_parameter(
            "wait_for_command_subscribers",
            0,
            ParameterDescriptor(
                description="answer the first sample once the command publisher has matched this many subscriptions",
                integer_range=[IntegerRange(from_value=0, to_value=100, step=1)],
                read_only=True,
            ),
        )
        force = self.get_parameter("hover_force").value
        self._forces = (force,) * 4
        self._pub = intra_process.create_publisher(self, JointState, topics.ROTOR_COMMANDS)
        self._gate = StartGate([(self._pub, self.get_parameter("wait_for_command_subscribers").value)])
        self._held: list[int] = []  # stamps [ns] of the samples received before the gate opened
        intra_process.create_subscription(self, Odometry, topics.SENSORS, self._on_sensors)
        self._gate_timer = self.create_timer(_GATE_PERIOD_S, self._watch_gate, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().warn(f"open loop: every rotor gets the hover feed-forward {force:.4f} N, no feedback")

    def _on_sensors(self, msg: Odometry) -> None:
        stamp = ns_from_stamp(msg.header.stamp)
        if self._held or not self._gate.is_open():
            self._held.append(stamp)
            return
        self._answer(stamp)

    def _watch_gate(self) -> None:
        """Answer the samples held at the start once the gate opens."""
        if not self._gate.is_open():
            return
        self._gate_timer.cancel()
        held, self._held = self._held, []
        for stamp in held:
            self._answer(stamp)

    def _answer(self, stamp: int) -> None:
        self._pub.publish(forces_to_joint_state(self._forces, stamp))


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = FeedforwardNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``feedforward_node``)."""
    return run_node(FeedforwardNode, args)


if __name__ == "__main__":
    sys.exit(main())
