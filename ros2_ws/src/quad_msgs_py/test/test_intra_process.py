"""The intra-process bus: delivery inside a context, DDS to other contexts, no duplicates, bypass rules."""

from __future__ import annotations

import time
from contextlib import contextmanager

import pytest
import rclpy
from rclpy.context import Context
from sensor_msgs.msg import JointState

from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import decode_rotor_forces, encode_rotor_forces
from quad_msgs_py.testing import GraphTimeout, isolated_graph
from quad_msgs_py.topics import Durability, QosSpec, Reliability, Topic

STREAM = topics.ROTOR_COMMANDS
LATCHED = Topic("/test/latched", "sensor_msgs/msg/JointState", QosSpec(Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, 10), "test", "-", "-", "-")


class Outsider:
    """A node on its own context (another DDS participant, as another process would be) on the graph's domain."""

    def __init__(self, domain_id: int) -> None:
        from quad_msgs_py.runtime import make_executor

        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("outsider", context=self.context)
        self.executor = make_executor(context=self.context)
        self.executor.add_node(self.node)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@contextmanager
def local_node_and_outsider(name: str):
    """(graph with a bus, a node on it, an :class:`Outsider` on the graph's domain); all torn down after."""
    with isolated_graph(intra_process=True) as graph:
        outsider = Outsider(graph.domain_id)
        try:
            node = rclpy.create_node(name, context=graph.context)
            graph.add(node)
            yield graph, node, outsider
        finally:
            outsider.close()


def spin_both(graph, outsider: Outsider, predicate, what: str, timeout_s: float = 30.0) -> None:
    """Spin both participants until `predicate()`; discovery between them can take seconds on a loaded machine."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, f"not within {timeout_s} s: {what}"
        intra_process.spin_once(graph.executor, graph.bus, 0.01)
        outsider.executor.spin_once(timeout_sec=0.01)


def test_bus_delivers_in_process_without_dds_and_converts_bytes_to_messages():
    with isolated_graph(intra_process=True) as graph:
        pub_node = rclpy.create_node("pub", context=graph.context)
        sub_node = rclpy.create_node("sub", context=graph.context)
        graph.add(pub_node, sub_node)
        raw, objects = [], []
        intra_process.create_subscription(sub_node, JointState, STREAM, raw.append, raw=True)
        intra_process.create_subscription(sub_node, JointState, STREAM, objects.append)
        pub = intra_process.create_publisher(pub_node, JointState, STREAM)
        try:
            graph.spin_until(lambda: pub.get_subscription_count() == 2, timeout_s=30)  # both DDS readers exist and match
        except GraphTimeout:
            pytest.fail(f"{pub.get_subscription_count()} matched subscriptions, expected the 2 local ones")
        for k in range(5):
            pub.publish(encode_rotor_forces((1.0, 2.0, 3.0, float(k)), k))
        assert graph.bus.dispatch() is False
        assert [decode_rotor_forces(r) for r in raw] == [(k, (1.0, 2.0, 3.0, float(k))) for k in range(5)]
        assert [tuple(m.effort) for m in objects] == [(1.0, 2.0, 3.0, float(k)) for k in range(5)]
        # Nothing went over DDS: spinning the executor delivers no copy.
        for _ in range(20):
            graph.executor.spin_once(timeout_sec=0.01)
        assert len(raw) == 5 and len(objects) == 5


def test_dds_copy_reaches_other_processes_once_and_local_subscribers_get_no_duplicate():
    with local_node_and_outsider("local") as (graph, node, outsider):
        local, remote = [], []
        intra_process.create_subscription(node, JointState, STREAM, local.append, raw=True)
        pub = intra_process.create_publisher(node, JointState, STREAM)
        outsider.node.create_subscription(JointState, STREAM.name, remote.append, topics.rclpy_qos(STREAM), raw=True)
        spin_both(graph, outsider, lambda: pub.get_subscription_count() == 2, "the outsider's subscription matched")
        for k in range(10):
            pub.publish(encode_rotor_forces((0.5,) * 4, k))
        spin_both(graph, outsider, lambda: len(remote) == 10, f"10 DDS copies at the outsider (got {len(remote)})")
        for _ in range(20):  # give a DDS copy to the local subscriber time to show up
            intra_process.spin_once(graph.executor, graph.bus, 0.01)
            outsider.executor.spin_once(timeout_sec=0.01)
        assert [decode_rotor_forces(r)[0] for r in local] == list(range(10))
        assert [decode_rotor_forces(r)[0] for r in remote] == list(range(10))


def test_topic_without_a_local_publisher_is_heard_over_dds():
    with local_node_and_outsider("listener") as (graph, node, outsider):
        heard = []
        sub = intra_process.create_subscription(node, JointState, STREAM, heard.append, raw=True)
        pub = outsider.node.create_publisher(JointState, STREAM.name, topics.rclpy_qos(STREAM))
        spin_both(graph, outsider, lambda: sub.get_publisher_count() == 1 and pub.get_subscription_count() == 1, "the outsider's publisher matched")
        pub.publish(encode_rotor_forces((1.0,) * 4, 7))
        spin_both(graph, outsider, lambda: len(heard) == 1, "the outsider's message heard over DDS")
        assert decode_rotor_forces(heard[0]) == (7, (1.0,) * 4)


def test_transient_local_topics_bypass_the_bus_so_late_subscribers_get_the_history():
    with isolated_graph(intra_process=True) as graph:
        node = rclpy.create_node("latched", context=graph.context)
        graph.add(node)
        pub = intra_process.create_publisher(node, JointState, LATCHED)
        assert not isinstance(pub, intra_process._BusPublisher)
        pub.publish(encode_rotor_forces((2.0,) * 4, 3))
        late = []
        intra_process.create_subscription(node, JointState, LATCHED, late.append, raw=True)
        graph.spin_until(lambda: late, timeout_s=10)
        assert decode_rotor_forces(late[0]) == (3, (2.0,) * 4)
        assert graph.bus.dispatch() is False


def test_dispatch_yields_after_its_slice_and_keeps_order():
    bus = intra_process.IntraProcessBus()
    seen = []

    def slow(data):
        seen.append(data)
        time.sleep(0.002)

    bus.add_subscription("/t", intra_process._LocalSubscription(JointState, slow, True))
    for k in range(10):
        bus.publish("/t", bytes([k]))
    assert bus.dispatch(budget_s=0.001) is True  # one callback overruns the slice, the rest wait
    assert seen == [bytes([0])]
    while bus.dispatch():
        pass
    assert seen == [bytes([k]) for k in range(10)]


def test_one_bus_per_context():
    with isolated_graph(intra_process=True) as graph:
        with pytest.raises(RuntimeError, match="installed"):
            intra_process.install_bus(graph.context)


def test_take_all_gives_what_a_reader_the_executor_never_waits_on_holds_in_order_up_to_the_limit():
    # The recorder's pattern: the subscription is in taken_by_the_node(), so a wait-set executor
    # leaves its messages queued; take_all hands them to its callback, oldest first, `limit` at most.
    with isolated_graph("single") as graph:
        node = rclpy.create_node("taker", context=graph.context)
        graph.add(node)
        got: list[int] = []
        sub = intra_process.create_subscription(
            node, JointState, STREAM, lambda raw: got.append(decode_rotor_forces(raw)[0]), raw=True, callback_group=intra_process.taken_by_the_node()
        )
        pub = intra_process.create_publisher(node, JointState, STREAM)
        graph.spin_until(lambda: pub.get_subscription_count() == 1, timeout_s=30)
        for k in range(25):
            pub.publish(encode_rotor_forces((1.0,) * 4, k))
        deadline = time.monotonic() + 0.5
        while time.monotonic() < deadline:
            graph.executor.spin_once(timeout_sec=0.05)
        assert got == []  # the executor dispatched none of them
        taken = []
        deadline = time.monotonic() + 30  # delivery into the reader is asynchronous (a loaded machine)
        while len(got) < 25 and time.monotonic() < deadline:
            taken.append(intra_process.take_all(sub, 10))
        assert got == list(range(25)) and max(taken) == 10 and intra_process.take_all(sub, 10) == 0
