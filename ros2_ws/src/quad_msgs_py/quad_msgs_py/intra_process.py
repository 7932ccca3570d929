"""Intra-process delivery between the nodes of one rclpy context (rclpy has none of its own).

rclcpp's ``use_intra_process_comms`` hands a message from a publisher to the
subscriptions of the same process without going through DDS; rclpy has no
equivalent, and for quadft's in-process graph the DDS round trip through the
executor costs more per control period than the nodes' own work. This module
gives the nodes that equivalent. :class:`quad_bringup.in_process.InProcessLaunch`
installs an :class:`IntraProcessBus` on its context; the nodes create their
endpoints with :func:`create_publisher` / :func:`create_subscription`, which are
plain rclpy endpoints when no bus is installed (every multi-process run, every
test graph spun without the launcher).

With a bus:

- **Every endpoint still exists in DDS**, so the graph is what it would be without
  the bus: endpoint counts, matching, ready checks, other processes' tools.
- **Publishing** queues the message for each subscription of the bus on that topic
  and sends it over DDS only while a subscription outside the bus is matched
  (more matched subscriptions than the bus holds for the topic; looked up at most
  every :data:`MATCH_CHECK_S`, so a reader in another process is served within that
  much of its matching).
- **Receiving**: a bus subscription ignores what DDS delivers on a topic that has a
  publisher on the bus: those are the DDS copies of messages it already got. On
  such a topic, publishers in other processes are therefore not heard; on a topic
  with no publisher on the bus, DDS delivers as usual.
- **Transient-local topics** bypass the bus: a late subscriber needs the writer's
  history, which only DDS keeps.
- **Order and dispatch**: one FIFO queue per bus, emptied by whoever spins the
  nodes (:meth:`IntraProcessBus.dispatch`, between executor turns, in slices of at
  most :data:`SLICE_S` of wall time so that timers and DDS events are served in
  between; rclpy's events executor supports no guard conditions to do it from
  inside). A message published as bytes
  reaches a subscription that wants objects deserialised (and vice versa), once
  per publish.

Results do not depend on it: quadft's lockstep nodes pair their inputs by stamp,
never by arrival order (``tests`` fly the same graph both ways and compare).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from quad_msgs_py.throttled import Throttled
from quad_msgs_py.topics import Durability, Topic, rclpy_qos

if TYPE_CHECKING:
    from rclpy.callback_groups import CallbackGroup
    from rclpy.context import Context
    from rclpy.executors import Executor
    from rclpy.node import Node
    from rclpy.publisher import Publisher
    from rclpy.subscription import Subscription

SLICE_S = 0.02  # wall time [s] the bus may run callbacks before the executor gets a turn (a turn costs 0.3-1.5 ms)
MATCH_CHECK_S = 0.05  # wall time [s] between looks at a bus publisher's matched DDS subscriptions

_BUSES: dict[int, IntraProcessBus] = {}  # by id() of the rclpy Context


@dataclass(frozen=True)
class _LocalSubscription:
    msg_type: type
    callback: Callable[[Any], None]
    raw: bool


class IntraProcessBus:
    """The in-process endpoints of one rclpy context and their message queue."""

    def __init__(self) -> None:
        self._subscriptions: dict[str, list[_LocalSubscription]] = {}
        self._published: set[str] = set()  # topics with a publisher on the bus
        self._queue: deque[tuple[Callable[[Any], None], Any]] = deque()

    def has_publisher(self, topic: str) -> bool:
        """True when a publisher on the bus sends on `topic`."""
        return topic in self._published

    def subscription_count(self, topic: str) -> int:
        """Subscriptions on the bus for `topic`."""
        return len(self._subscriptions.get(topic, ()))

    def add_publisher(self, topic: str) -> None:
        """Register a bus publisher on `topic` (from then on DDS copies on it are ignored)."""
        self._published.add(topic)

    def add_subscription(self, topic: str, subscription: _LocalSubscription) -> None:
        """Register a bus subscription on `topic`."""
        self._subscriptions.setdefault(topic, []).append(subscription)

    def publish(self, topic: str, data: Any) -> None:
        """Queue `data` (serialized bytes or a message object) for every bus subscription on `topic`."""
        subscriptions = self._subscriptions.get(topic)
        if not subscriptions:
            return
        converted = None
        for sub in subscriptions:
            if sub.raw == isinstance(data, bytes):
                self._queue.append((sub.callback, data))
            else:
                if converted is None:
                    converted = _convert(data, sub.msg_type)
                self._queue.append((sub.callback, converted))

    def dispatch(self, budget_s: float = SLICE_S) -> bool:
        """Run queued callbacks, oldest first (with what they queue), for up to `budget_s` [s] of wall time.

        Returns
        -------
        bool
            True when messages are still queued.
        """
        queue = self._queue
        deadline = time.perf_counter() + budget_s
        while queue:
            callback, data = queue.popleft()
            callback(data)
            if time.perf_counter() > deadline:
                break
        return bool(queue)


def spin_once(executor: Executor, bus: IntraProcessBus | None, timeout_sec: float) -> None:
    """One turn of a spin loop over nodes with `bus` (or None): a slice of the bus's queue, else the executor.

    While messages stay queued the executor gets a non-blocking turn between slices
    (timers, DDS events); with none queued it waits up to `timeout_sec` [s] for work.
    """
    if bus is not None and bus.dispatch():
        executor.spin_once(timeout_sec=0)
    else:
        executor.spin_once(timeout_sec=timeout_sec)


def _convert(data: Any, msg_type: type) -> Any:
    from rclpy.serialization import deserialize_message, serialize_message

    return deserialize_message(data, msg_type) if isinstance(data, bytes) else serialize_message(data)


def install_bus(context: Context) -> IntraProcessBus:
    """Install a bus on `context` (before the nodes that use it are created); returns it.

    Whoever spins the context's nodes must call :meth:`IntraProcessBus.dispatch`.
    """
    key = id(context)
    if key in _BUSES:
        raise RuntimeError("an intra-process bus is installed on this context already")
    _BUSES[key] = bus = IntraProcessBus()
    return bus


def uninstall_bus(context: Context) -> None:
    """Remove the bus of `context` (when its nodes are destroyed); no-op without one."""
    _BUSES.pop(id(context), None)


def bus_of(context: Context) -> IntraProcessBus | None:
    """The bus installed on `context`, or None."""
    return _BUSES.get(id(context))


class _BusPublisher:
    """A DDS publisher whose messages also (or only) go to the bus; otherwise an rclpy ``Publisher``."""

    def __init__(self, dds: Publisher, bus: IntraProcessBus, topic: str) -> None:
        self._dds, self._bus, self._topic = dds, bus, topic
        self._external = Throttled(lambda: dds.get_subscription_count() > bus.subscription_count(topic), MATCH_CHECK_S)
        bus.add_publisher(topic)

    def publish(self, data: Any) -> None:
        """Deliver `data` (bytes or message) on the bus, and over DDS to subscriptions outside it."""
        self._bus.publish(self._topic, data)
        if self._external.check():
            self._dds.publish(data)

    def __getattr__(self, name: str) -> Any:  # topic_name, get_subscription_count, wait_for_all_acked, ...
        return getattr(self._dds, name)


def create_publisher(node: Node, msg_type: type, topic: Topic) -> Publisher | _BusPublisher:
    """A publisher of `msg_type` on `topic` (name and QoS from the contract), on the node's bus if any."""
    dds = node.create_publisher(msg_type, topic.name, rclpy_qos(topic))
    bus = bus_of(node.context)
    if bus is None or topic.qos.durability is Durability.TRANSIENT_LOCAL:
        return dds
    return _BusPublisher(dds, bus, topic.name)


def create_subscription(
    node: Node, msg_type: type, topic: Topic, callback: Callable[[Any], None], raw: bool = False, callback_group: CallbackGroup | None = None
) -> Subscription:
    """A subscription to `topic` calling `callback(message or bytes)`, on the node's bus if any.

    Returns the rclpy ``Subscription`` (its DDS side; its ``callback`` is what a message taken
    from it must be given, see :func:`take_all`). `callback_group` is its DDS side's.
    """
    qos = rclpy_qos(topic)
    bus = bus_of(node.context)
    if bus is None or topic.qos.durability is Durability.TRANSIENT_LOCAL:
        return node.create_subscription(msg_type, topic.name, callback, qos, raw=raw, callback_group=callback_group)
    name = topic.name

    def from_dds(data: Any) -> None:
        if not bus.has_publisher(name):
            callback(data)

    bus.add_subscription(name, _LocalSubscription(msg_type, callback, raw))
    return node.create_subscription(msg_type, name, from_dds, qos, raw=raw, callback_group=callback_group)


def taken_by_the_node() -> CallbackGroup:
    """A callback group for subscriptions whose messages their node takes itself (:func:`take_all`): a wait-set executor never waits on them.

    rclpy's wait-set executors leave out of the wait set whatever its group says it cannot
    execute. An executor that dispatches such a subscription anyway (the events executor)
    only takes a message before the node does: each message is taken, and handled, once.
    """
    from rclpy.callback_groups import CallbackGroup

    class TakenByTheNode(CallbackGroup):
        def can_execute(self, entity: Any) -> bool:
            return False

        def beginning_execution(self, entity: Any) -> bool:
            return True

        def ending_execution(self, entity: Any) -> None:
            pass

    return TakenByTheNode()


def take_all(subscription: Subscription, limit: int) -> int:
    """Take up to `limit` messages queued on rclpy `subscription` and give each to its callback; returns how many.

    For a node that empties its readers itself, every so often, instead of having the
    executor dispatch each message (a wait-set turn per message in rclpy's wait-set
    executors): see :class:`quad_bringup.recorder.RecorderNode`.
    """
    handle, msg_type, raw, callback = subscription.handle, subscription.msg_type, subscription.raw, subscription.callback
    taken = 0
    while taken < limit:
        with handle:
            got = handle.take_message(msg_type, raw)
        if got is None:
            break
        callback(got[0])
        taken += 1
    return taken
