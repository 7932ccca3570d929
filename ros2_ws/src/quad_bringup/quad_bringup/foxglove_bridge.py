"""The live view: a node serving the flight to Foxglove over its WebSocket protocol (foxglove-sdk).

``quad run --foxglove [PORT]`` adds this node (``foxglove_bridge``) to the graph, in a
process of its own. It offers every contract topic, ``/rosout`` and the views of
:data:`quad_msgs_py.topics.VIEW_TOPICS` (``/tf``, the world velocity, the named
references and controller index, computed with :func:`quad_msgs_py.views.views_of`) as
Foxglove channels with their ROS 2 message definitions (``ros2msg`` schemas, ``cdr``
messages): the serialized bytes from the graph go to Foxglove unchanged, each logged at
its simulated stamp, so the app decodes them as it decodes the bag, and the shipped
layout (``layouts/`` of the repository) shows both.

Off the lockstep loop: the node subscribes to a topic of the graph only while a
Foxglove client subscribes to a channel that needs it (looked up every
:data:`_WATCH_PERIOD_S` of wall time in its own thread), so without a viewer it costs
the flight nothing, and it publishes nothing on the graph. It is not essential to the
flight: if it ends, the flight goes on (:attr:`quad_bringup.launcher.NodeSpec.essential`).
The server binds ``host`` (127.0.0.1 by default: no other host can connect) and
``port``; it speaks ``foxglove.sdk.v1`` (the Foxglove app; Lichtblick since it added
that name). Its ready file is written once the server listens (with
``wait_for_client``, once a client has subscribed to a channel: the flight then starts
when someone watches).

Parameters: ``host``, ``port`` (0 = any free port; the port taken is logged and written
into the ready file), ``ready_file``, ``wait_for_client``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from quad_bringup.recorder import ROSOUT
from quad_bringup.recording import Connection
from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import peek_stamp_ns
from quad_msgs_py.conversions import MessageError, ns_from_stamp
from quad_msgs_py.runtime import run_node
from quad_msgs_py.views import SOURCES as VIEW_SOURCES
from quad_msgs_py.views import views_of

NODE_NAME = "foxglove_bridge"
DEFAULT_PORT = 8765
_WATCH_PERIOD_S = 0.1  # wall time between looks at the clients' subscriptions (and the server's time broadcast)
_LINGER_S = 1.0  # wall time the view stays up after the simulator's final status, for the last messages

#: What the bridge offers: the graph's topics it can subscribe to, and the views computed from them.
SERVED: tuple[topics.Topic, ...] = (*topics.ALL_TOPICS, ROSOUT)


class BridgeError(ValueError):
    """The live view cannot start (bad parameters, the port taken)."""


class FoxgloveBridgeNode(Node):
    """Forwards the graph's messages to Foxglove clients; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        import foxglove

        super().__init__(NODE_NAME, **kwargs)
        fixed = {"read_only": True}
        self.declare_parameter(
            "host", "127.0.0.1", ParameterDescriptor(description="address the WebSocket server binds (127.0.0.1: this machine only)", **fixed)
        )
        self.declare_parameter(
            "port",
            DEFAULT_PORT,
            ParameterDescriptor(
                description="TCP port of the WebSocket server (0: any free port)", integer_range=[IntegerRange(from_value=0, to_value=65535, step=1)], **fixed
            ),
        )
        self.declare_parameter(
            "ready_file", "", ParameterDescriptor(description="file created once the server listens (holds the port), for a launcher", **fixed)
        )
        self.declare_parameter(
            "wait_for_client", False, ParameterDescriptor(description="write ready_file only once a client has subscribed to a channel", **fixed)
        )
        host, port = self.get_parameter("host").value, self.get_parameter("port").value
        self._foxglove = foxglove.Context()
        try:
            self.server = foxglove.start_server(
                name="quadft",
                host=host,
                port=port,
                context=self._foxglove,
                capabilities=[foxglove.Capability.Time],
            )
        except RuntimeError as exc:  # FoxgloveError: failed to bind the port
            raise BridgeError(f"{NODE_NAME}: cannot serve on {host}:{port}: {exc}") from None
        self._channels = {t.name: self._channel(t) for t in (*SERVED, *topics.VIEW_TOPICS)}
        # The graph topic each channel needs: its own, or the source of the view.
        self._needs = {t.name: t.name for t in SERVED} | {t.name: t.derived_from for t in topics.VIEW_TOPICS}
        self._served = {t.name: t for t in SERVED}
        self._views = {source: [t.name for t in topics.VIEW_TOPICS if t.derived_from == source] for source in VIEW_SOURCES}
        self._graph_subscriptions: dict[str, object] = {}
        self._newest_ns = 0  # the newest simulated stamp seen: where /rosout lines are logged, the server's time
        self._broadcast_ns = -1
        self._end_wall: float | None = None
        self.finished = False
        self._ready_file = self.get_parameter("ready_file").value
        self._wait_for_client = self.get_parameter("wait_for_client").value
        self._ready = False
        intra_process.create_subscription(self, DiagnosticArray, topics.DIAGNOSTICS, self._on_status)
        steady = Clock(clock_type=ClockType.STEADY_TIME)  # simulated time stands still while the flight waits
        self.create_timer(_WATCH_PERIOD_S, self._watch, clock=steady)
        self.get_logger().info(f"live view on ws://{host}:{self.server.port} (Foxglove: open connection, Foxglove WebSocket)")
        self._watch()

    def _channel(self, topic: topics.Topic):
        import foxglove

        connection = Connection.of(topic)
        schema = foxglove.Schema(name=topic.type_name, encoding="ros2msg", data=connection.msgdef.encode())
        return foxglove.Channel(topic.name, schema=schema, message_encoding="cdr", context=self._foxglove)

    def _watch(self) -> None:
        """Subscribe to the graph topics the clients' channels need, and only to those; readiness; the server's time."""
        subscribed = [name for name, channel in self._channels.items() if channel.has_sinks()]
        wanted = {self._needs[name] for name in subscribed} - {topics.DIAGNOSTICS.name}  # /diagnostics: always (_on_status)
        for name in sorted(set(self._graph_subscriptions) - wanted):
            self.destroy_subscription(self._graph_subscriptions.pop(name))
        for name in sorted(wanted - set(self._graph_subscriptions)):
            self._graph_subscriptions[name] = self._subscribe(self._served[name])
        if not self._ready and (subscribed or not self._wait_for_client):
            self._ready = True
            if self._ready_file:
                Path(self._ready_file).write_text(f"{self.server.port}\n")
        if self._newest_ns != self._broadcast_ns:
            self.server.broadcast_time(self._newest_ns)
            self._broadcast_ns = self._newest_ns
        if self._end_wall is not None and time.monotonic() - self._end_wall > _LINGER_S:
            self.finished = True

    def _subscribe(self, topic: topics.Topic):
        forward = self._forward_log if topic is ROSOUT else self._forward
        return intra_process.create_subscription(
            self,
            topics.message_class(topic.type_name),
            topic,
            lambda raw, name=topic.name: forward(name, raw),
            raw=True,
        )

    def _forward(self, name: str, raw: bytes) -> None:
        stamp = peek_stamp_ns(raw)
        if stamp is None:
            return  # not a stamped message: not the contract's
        self._newest_ns = max(self._newest_ns, stamp)
        channel = self._channels[name]
        if channel.has_sinks():
            channel.log(raw, log_time=stamp)
        if not any(self._channels[view].has_sinks() for view in self._views.get(name, ())):
            return
        try:
            views = views_of(name, raw)
        except MessageError:
            return  # not the contract's message: no views
        for view, view_stamp, data in views:
            self._channels[view].log(data, log_time=view_stamp)

    def _forward_log(self, name: str, raw: bytes) -> None:
        self._channels[name].log(raw, log_time=self._newest_ns)  # a log's own stamp is wall time; see the recorder

    def _on_status(self, msg: DiagnosticArray) -> None:
        from rclpy.serialization import serialize_message

        stamp = ns_from_stamp(msg.header.stamp)
        self._newest_ns = max(self._newest_ns, stamp)
        channel = self._channels[topics.DIAGNOSTICS.name]
        if channel.has_sinks():
            channel.log(serialize_message(msg), log_time=stamp)
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name == "quad_sim" and values.get("outcome", "running") != "running" and self._end_wall is None:
                self._end_wall = time.monotonic()

    def destroy_node(self) -> None:
        try:
            self.server.stop()
        finally:
            super().destroy_node()


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = FoxgloveBridgeNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``python -m quad_bringup.foxglove_bridge``)."""
    return run_node(FoxgloveBridgeNode, args)


if __name__ == "__main__":
    sys.exit(main())
