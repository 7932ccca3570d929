"""ROS 2 node ``feedforward``: answers every sensor sample with the hover thrust m g / 4 per rotor.

An open-loop command source for comparison flights (scenario controller
``feedforward``): it closes the lockstep loop but applies no feedback, so any
fault or disturbance goes uncorrected. It says so when it starts.
"""

from __future__ import annotations

import sys

from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from quad_msgs_py import intra_process, topics
from quad_msgs_py.conversions import forces_to_joint_state, ns_from_stamp
from quad_msgs_py.runtime import run_node
from quad_sim.params import VehicleParams

NODE_NAME = "feedforward"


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
        force = self.get_parameter("hover_force").value
        self._forces = (force,) * 4
        self._pub = intra_process.create_publisher(self, JointState, topics.ROTOR_COMMANDS)
        intra_process.create_subscription(self, Odometry, topics.SENSORS, self._on_sensors)
        self.get_logger().warn(f"open loop: every rotor gets the hover feed-forward {force:.4f} N, no feedback")

    def _on_sensors(self, msg: Odometry) -> None:
        self._pub.publish(forces_to_joint_state(self._forces, ns_from_stamp(msg.header.stamp)))


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = FeedforwardNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``feedforward_node``)."""
    return run_node(FeedforwardNode, args)


if __name__ == "__main__":
    sys.exit(main())
