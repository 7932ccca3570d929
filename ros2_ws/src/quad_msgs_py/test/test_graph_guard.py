"""The graph guard: the classification on its own, then intruders and impostors in real graphs."""

from __future__ import annotations

import subprocess
import sys

import pytest
import rclpy
from rclpy.context import Context
from sensor_msgs.msg import JointState

from quad_msgs_py import topics
from quad_msgs_py.graph_guard import (
    Endpoint,
    ForeignPublisher,
    GraphGuard,
    GraphGuardError,
    Reason,
    TrustedPublishers,
    foreign_endpoints,
    latch_endpoints,
    publisher_counts,
    publishers,
)
from quad_msgs_py.isolation import isolated_environment
from quad_msgs_py.testing import isolated_graph
from quad_msgs_py.topics import rclpy_qos

COMMANDS = topics.ROTOR_COMMANDS.name
DECISIONS = topics.FDD_DECISION.name
TRUST = (TrustedPublishers(COMMANDS, ("/quad_control", "/feedforward")), TrustedPublishers(DECISIONS, ("/quad_fdd",)))


# --- the classification ---------------------------------------------------------------------------


def test_trusted_endpoints_are_latched_and_not_foreign():
    present = (Endpoint(COMMANDS, "/quad_control", "aa"), Endpoint(DECISIONS, "/quad_fdd", "bb"), Endpoint("/other", "/x", "cc"))
    latch, foreign = latch_endpoints(TRUST, present)
    assert foreign == ()
    assert latch.endpoints == {present[0], present[1]}  # unguarded topics are ignored
    assert foreign_endpoints(TRUST, latch, present) == ()


def test_each_kind_of_foreign_publisher_after_the_latch():
    genuine = Endpoint(COMMANDS, "/quad_control", "aa")
    latch, _ = latch_endpoints(TRUST, (genuine,))
    now = (
        genuine,
        Endpoint(COMMANDS, "/intruder", "01"),
        Endpoint(COMMANDS, "/quad_control", "02"),  # a second endpoint under the genuine one's name
        Endpoint(COMMANDS, "/feedforward", "03"),  # trusted name, absent at the latch
        Endpoint(DECISIONS, "_NODE_NAMESPACE_UNKNOWN_/_NODE_NAME_UNKNOWN_", "04"),
    )
    assert foreign_endpoints(TRUST, latch, now) == (  # sorted by topic, node, gid
        ForeignPublisher(DECISIONS, "_NODE_NAMESPACE_UNKNOWN_/_NODE_NAME_UNKNOWN_", "04", Reason.UNTRUSTED_NODE),
        ForeignPublisher(COMMANDS, "/feedforward", "03", Reason.APPEARED_AFTER_LATCH),
        ForeignPublisher(COMMANDS, "/intruder", "01", Reason.UNTRUSTED_NODE),
        ForeignPublisher(COMMANDS, "/quad_control", "02", Reason.SECOND_ENDPOINT),
    )
    # The genuine node restarted: its new endpoint is not the latched one, whoever owns it.
    assert foreign_endpoints(TRUST, latch, (Endpoint(COMMANDS, "/quad_control", "05"),)) == (
        ForeignPublisher(COMMANDS, "/quad_control", "05", Reason.APPEARED_AFTER_LATCH),
    )


def test_an_impostor_present_at_the_latch_leaves_nothing_trusted_under_that_name():
    both = (Endpoint(COMMANDS, "/quad_control", "aa"), Endpoint(COMMANDS, "/quad_control", "bb"))
    latch, foreign = latch_endpoints(TRUST, both)
    assert latch.endpoints == frozenset() and latch.ambiguous == {(COMMANDS, "/quad_control")}
    assert [(f.gid, f.reason) for f in foreign] == [("aa", Reason.SECOND_ENDPOINT), ("bb", Reason.SECOND_ENDPOINT)]
    assert [f.gid for f in foreign_endpoints(TRUST, latch, both[:1])] == ["aa"]  # still foreign when alone


@pytest.mark.parametrize(
    "topic, nodes, message",
    [
        ("quad/rotor_commands", ("/quad_control",), "topic 'quad/rotor_commands' is not fully qualified"),
        (COMMANDS, ("quad_control",), "node 'quad_control' is not fully qualified"),
        (COMMANDS, ("/a", "/a"), "listed twice"),
        (COMMANDS, "/quad_control", "must be a tuple of names"),
    ],
)
def test_a_wrong_trust_table_is_refused(topic, nodes, message):
    with pytest.raises(GraphGuardError, match=message):
        TrustedPublishers(topic, nodes)


def test_describe_names_topic_node_gid_and_reason():
    line = ForeignPublisher(COMMANDS, "/intruder", "0a0b", Reason.UNTRUSTED_NODE).describe()
    assert line == "/quad/rotor_commands: publisher of node /intruder (gid 0a0b): untrusted node"


# --- real graphs ------------------------------------------------------------------------------------


def command_publisher(node):
    return node.create_publisher(JointState, COMMANDS, rclpy_qos(topics.ROTOR_COMMANDS))


def gid_of(node, topic: str) -> str:
    """The GID of `node`'s only publisher on `topic`, as the graph reports it."""
    fqn = "/" + node.get_name()
    (gid,) = [e.gid for e in publishers(node, [topic]) if e.node == fqn]
    return gid


def test_an_intruder_node_is_found_with_its_name_and_gid_and_the_trusted_one_is_not():
    with isolated_graph() as graph:
        control = rclpy.create_node("quad_control", context=graph.context)
        sim = rclpy.create_node("quad_sim", context=graph.context)
        command_publisher(control)
        graph.add(control, sim)
        guard = GraphGuard(sim, TRUST)
        graph.spin_until(lambda: len(publishers(sim, [COMMANDS])) == 1, timeout_s=30)
        assert guard.latch() == () and guard.check() == ()
        assert [e.gid for e in guard.latched.endpoints] == [gid_of(control, COMMANDS)]
        intruder = rclpy.create_node("intruder", context=graph.context)
        command_publisher(intruder)
        graph.add(intruder)
        graph.spin_until(lambda: guard.check() != (), timeout_s=30)
        assert guard.check() == (ForeignPublisher(COMMANDS, "/intruder", gid_of(intruder, COMMANDS), Reason.UNTRUSTED_NODE),)
        assert [f.gid for f in guard.seen] == [gid_of(intruder, COMMANDS)]


def test_an_impostor_using_the_trusted_name_is_found_by_its_gid():
    with isolated_graph() as graph:
        control = rclpy.create_node("quad_control", context=graph.context)
        sim = rclpy.create_node("quad_sim", context=graph.context)
        command_publisher(control)
        graph.add(control, sim)
        guard = GraphGuard(sim, TRUST)
        graph.spin_until(lambda: len(publishers(sim, [COMMANDS])) == 1, timeout_s=30)
        assert guard.latch() == ()
        genuine = gid_of(control, COMMANDS)
        # Another participant (as another process would be) with a node of the same name.
        other = Context()
        rclpy.init(context=other, domain_id=graph.domain_id)
        try:
            impostor = rclpy.create_node("quad_control", context=other)
            command_publisher(impostor)
            # Foreign from its discovery on; named some ms later, when its participant's node info arrives.
            graph.spin_until(lambda: [f.node for f in guard.check()] == ["/quad_control"], timeout_s=30)
            (found,) = guard.check()
            assert (found.topic, found.node, found.reason) == (COMMANDS, "/quad_control", Reason.SECOND_ENDPOINT)
            assert found.gid != genuine and len(found.gid) == 32  # 16-byte GID
            impostor.destroy_node()
        finally:
            rclpy.try_shutdown(context=other)
        graph.spin_until(lambda: guard.check() == (), timeout_s=30)  # gone with its participant
        assert guard.seen == (found,)  # the report keeps it, by its name


def test_an_impostor_already_there_at_the_latch_is_reported_by_the_latch():
    with isolated_graph() as graph:
        control = rclpy.create_node("quad_control", context=graph.context)
        impostor = rclpy.create_node("quad_control", context=graph.context)
        sim = rclpy.create_node("quad_sim", context=graph.context)
        command_publisher(control)
        command_publisher(impostor)
        graph.add(control, impostor, sim)
        graph.spin_until(lambda: len(publishers(sim, [COMMANDS])) == 2, timeout_s=30)
        foreign = GraphGuard(sim, TRUST).latch()
        assert {(f.node, f.reason) for f in foreign} == {("/quad_control", Reason.SECOND_ENDPOINT)} and len(foreign) == 2


INTRUDER = """
import sys, time
import rclpy
from sensor_msgs.msg import JointState
from quad_msgs_py import topics
rclpy.init()
node = rclpy.create_node("rogue")
pub = node.create_publisher(JointState, topics.ROTOR_COMMANDS.name, topics.rclpy_qos(topics.ROTOR_COMMANDS))
for k in range(6000):  # from the start, before anyone matched it: 30 s at most
    pub.publish(JointState(name=["rogue"], effort=[float(k)] * 4))
    time.sleep(0.005)
"""


def test_a_publisher_in_another_process_is_found_before_its_first_message_is_taken():
    with isolated_graph() as graph:
        control = rclpy.create_node("quad_control", context=graph.context)
        sim = rclpy.create_node("quad_sim", context=graph.context)
        command_publisher(control)
        guard = GraphGuard(sim, TRUST)
        first: list[tuple[ForeignPublisher, ...]] = []

        def on_command(msg: JointState) -> None:
            if list(msg.name) == ["rogue"] and not first:
                first.append(guard.poll())  # what the simulator would ask before taking the command

        sim.create_subscription(JointState, COMMANDS, on_command, rclpy_qos(topics.ROTOR_COMMANDS))
        graph.add(control, sim)
        graph.spin_until(lambda: len(publishers(sim, [COMMANDS])) == 1, timeout_s=30)
        assert guard.latch() == ()
        proc = subprocess.Popen([sys.executable, "-c", INTRUDER], env=isolated_environment(graph.domain_id))
        try:
            graph.spin_until(lambda: bool(first), timeout_s=60)
            # Named once its participant's node info arrives (some ms after its endpoint).
            graph.spin_until(lambda: any(f.node == "/rogue" for f in guard.check()), timeout_s=30)
        finally:
            proc.kill()
            proc.wait()
        (rogue,) = guard.check()
        assert rogue.reason is Reason.UNTRUSTED_NODE and len(rogue.gid) == 32
        assert [f.gid for f in first[0]] == [rogue.gid]


def test_a_topic_guarded_twice_is_refused():
    with pytest.raises(GraphGuardError, match="listed twice"):
        GraphGuard(None, TRUST + TRUST[:1])


def test_check_and_poll_need_the_latch():
    with isolated_graph() as graph:
        node = rclpy.create_node("quad_sim", context=graph.context)
        graph.add(node)
        guard = GraphGuard(node, TRUST)
        for early in (guard.check, guard.poll):
            with pytest.raises(RuntimeError, match="before latch"):
                early()
        guard.latch()
        with pytest.raises(RuntimeError, match="latched already"):
            guard.latch()


def test_rclpy_does_not_tell_a_callback_who_sent_the_message():
    """rclpy 7.1.6's message info: timestamps and sequence numbers, no publisher GID (docs/security.md).
    Should an rclpy upgrade add it, this fails: foreign messages could then be dropped one by one."""
    with isolated_graph("single") as graph:  # rclpy 7.1.6's EventsExecutor fails on two-argument callbacks
        node = rclpy.create_node("probe", context=graph.context)
        infos = []
        node.create_subscription(JointState, COMMANDS, lambda msg, info: infos.append(info), rclpy_qos(topics.ROTOR_COMMANDS))
        pub = command_publisher(node)
        graph.add(node)
        graph.spin_until(lambda: pub.get_subscription_count() == 1, timeout_s=30)
        pub.publish(JointState())
        graph.spin_until(lambda: bool(infos), timeout_s=30)
    assert set(infos[0]) == {"source_timestamp", "received_timestamp", "publication_sequence_number", "reception_sequence_number"}


def test_publisher_counts_are_the_graphs_and_refuse_a_relative_name():
    with isolated_graph() as graph:
        node = rclpy.create_node("counter", context=graph.context)
        graph.add(node)
        pubs = [node.create_publisher(JointState, "/quad/rotor_commands", 10) for _ in range(2)]
        counts = publisher_counts(node, ["/quad/rotor_commands", "/quad/sensors/odom"])
        graph.spin_until(lambda: node.count_publishers("/quad/rotor_commands") == 2, timeout_s=30)
        assert counts() == (node.count_publishers("/quad/rotor_commands"), node.count_publishers("/quad/sensors/odom")) == (2, 0)
        node.destroy_publisher(pubs[0])
        graph.spin_until(lambda: node.count_publishers("/quad/rotor_commands") == 1, timeout_s=30)
        assert counts() == (1, 0)
        with pytest.raises(GraphGuardError, match="not fully qualified"):
            publisher_counts(node, ["quad/rotor_commands"])
