"""The topic contract: README in sync, conversions exact, every type in the rosbags Jazzy store."""

import math
from pathlib import Path

import numpy as np
import pytest

from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore, missing_types, offered_qos
from quad_msgs_py.conversions import (
    MessageError,
    diagnostics_to_motor_conditions,
    euler_to_quaternion,
    forces_to_joint_state,
    joint_state_to_forces,
    motor_conditions_to_diagnostics,
    ns_from_stamp,
    odometry_covariances,
    odometry_to_state,
    quaternion_to_euler,
    stamp_from_ns,
    state_to_odometry,
)

README = Path(__file__).resolve().parents[1] / "README.md"
STATE = np.array([0.1, -0.2, 2.9, 0.3, 0.4, -3.0, 1.0, 2.0, 3.0, 0.5, -0.6, 0.7])


def test_readme_topic_table_is_the_generated_one():
    text = README.read_text()
    start, end = text.index("-->", text.index("topic-table:start")) + 3, text.index("<!-- topic-table:end")
    assert text[start:end].strip() == topics.topic_table_markdown()


def test_topic_names_are_unique_and_absolute():
    names = [t.name for t in topics.ALL_TOPICS]
    assert len(set(names)) == len(names) and all(n.startswith("/") for n in names)


def test_euler_quaternion_round_trip_and_against_rotation_matrix():
    from quad_sim.kinematics import rotation_body_to_world

    rng = np.random.default_rng(0)
    for _ in range(200):
        phi, theta, psi = rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-math.pi, math.pi)
        x, y, z, w = euler_to_quaternion(phi, theta, psi)
        assert math.isclose(x * x + y * y + z * z + w * w, 1.0, rel_tol=1e-14)
        np.testing.assert_allclose(quaternion_to_euler(x, y, z, w), (phi, theta, psi), atol=1e-12)
        # Quaternion rotation matrix equals the seed's R_{B->I} (4.4, R33 fixed).
        rq = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        np.testing.assert_allclose(rq, rotation_body_to_world(phi, theta, psi), atol=1e-14)


def test_odometry_round_trip_and_rep105_body_twist():
    msg = state_to_odometry(STATE, 1_234_567_890, odometry_covariances(np.arange(1, 13) * 1e-5))
    assert (msg.header.frame_id, msg.child_frame_id) == ("world", "base_link")
    assert ns_from_stamp(msg.header.stamp) == 1_234_567_890
    np.testing.assert_allclose(odometry_to_state(msg), STATE, atol=1e-15)
    from quad_sim.kinematics import rotation_body_to_world

    body = rotation_body_to_world(*STATE[:3]).T @ STATE[9:12]
    lin = msg.twist.twist.linear
    np.testing.assert_allclose([lin.x, lin.y, lin.z], body, atol=1e-15)
    cov = np.array(msg.pose.covariance).reshape(6, 6)
    np.testing.assert_allclose(np.diag(cov), [7e-5, 8e-5, 9e-5, 1e-5, 2e-5, 3e-5])
    msg.child_frame_id = "map"
    with pytest.raises(MessageError, match="expected 'world' -> 'base_link'"):
        odometry_to_state(msg)
    msg = state_to_odometry(STATE, 0)
    msg.pose.pose.orientation.w = 3.0
    with pytest.raises(MessageError, match="unit quaternion"):
        odometry_to_state(msg)


def test_joint_state_forces_by_name():
    msg = forces_to_joint_state([1.0, 2.0, 3.0, 4.0], 5)
    assert joint_state_to_forces(msg) == (1.0, 2.0, 3.0, 4.0)
    msg.name = ["rotor3", "rotor1", "rotor4", "rotor2"]
    assert joint_state_to_forces(msg) == (2.0, 4.0, 1.0, 3.0)
    msg.name = ["rotor1", "rotor1", "rotor3", "rotor4"]
    with pytest.raises(MessageError, match="expected each of"):
        joint_state_to_forces(msg)
    msg.effort = [1.0]
    with pytest.raises(MessageError, match="1 entries, expected 4"):
        joint_state_to_forces(msg)


def test_fault_diagnostics_round_trip():
    conditions = (("healthy", 1.0, 0.0), ("loss_of_effectiveness", 0.5, 0.0), ("loss_of_control", 0.0, 1.15), ("loss_of_motor", 0.0, 0.0))
    msg = motor_conditions_to_diagnostics(conditions, 7)
    assert diagnostics_to_motor_conditions(msg) == conditions
    assert [s.level for s in msg.status] == [b"\x00", b"\x01", b"\x02", b"\x02"]
    msg.status.pop()
    with pytest.raises(MessageError, match="malformed"):
        diagnostics_to_motor_conditions(msg)


def test_stamps_are_exact_nanoseconds():
    for ns in (0, 1, 999_999_999, 1_000_000_000, 123_456_789_012):
        assert ns_from_stamp(stamp_from_ns(ns)) == ns


@pytest.mark.ros
def test_every_contract_type_is_in_the_rosbags_jazzy_store_and_decodes_wire_bytes():
    # Bytes as a raw subscription (the recorder's view) receives them. Note that
    # rclpy.serialization.serialize_message over-allocates by a few bytes, which
    # rosbags rejects as a size mismatch; the wire payload is exact.
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState

    from quad_msgs_py.testing import isolated_graph

    assert missing_types() == ()
    sent = {
        topics.SENSORS: (Odometry, state_to_odometry(STATE, 42)),
        topics.ROTOR_COMMANDS: (JointState, forces_to_joint_state([1, 2, 3, 4], 9)),
        topics.FAULT_STATE: (DiagnosticArray, motor_conditions_to_diagnostics([("healthy", 1.0, 0.0)] * 4, 3)),
    }
    received = {}
    with isolated_graph() as graph:
        node = rclpy.create_node("contract_probe", context=graph.context)
        graph.add(node)
        publishers = []
        for topic, (msg_type, _) in sent.items():
            publishers.append(node.create_publisher(msg_type, topic.name, topics.rclpy_qos(topic)))
            node.create_subscription(msg_type, topic.name, lambda raw, t=topic: received.setdefault(t, raw), topics.rclpy_qos(topic), raw=True)
        graph.spin_until(lambda: all(p.get_subscription_count() for p in publishers), timeout_s=10)
        for pub, (_, msg) in zip(publishers, sent.values()):
            pub.publish(msg)
        graph.spin_until(lambda: len(received) == len(sent), timeout_s=10)
    store = jazzy_typestore()
    odom = store.deserialize_cdr(received[topics.SENSORS], topics.SENSORS.type_name)
    assert odom.header.stamp.nanosec == 42 and odom.child_frame_id == "base_link"
    assert odom.pose.pose.position.z == pytest.approx(3.0)
    js = store.deserialize_cdr(received[topics.ROTOR_COMMANDS], topics.ROTOR_COMMANDS.type_name)
    assert list(js.effort) == [1, 2, 3, 4] and list(js.name) == ["rotor1", "rotor2", "rotor3", "rotor4"]
    diag = store.deserialize_cdr(received[topics.FAULT_STATE], topics.FAULT_STATE.type_name)
    assert [s.name for s in diag.status] == [f"quad_sim/motor{i}" for i in range(1, 5)]
    assert offered_qos(topics.FAULT_STATE).durability.name == "TRANSIENT_LOCAL"
