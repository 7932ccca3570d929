"""The direct CDR codec against rclpy's serializer and rosbags' (both directions, field for field)."""

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from quad_msgs_py import cdr
from quad_msgs_py.bag import jazzy_typestore
from quad_msgs_py.conversions import (
    MessageError,
    clock_message,
    forces_to_joint_state,
    odometry_covariances,
    odometry_to_state,
    state_to_odometry,
)

STATES = [np.zeros(12), np.array([0.3, -0.2, 3.0, 0.1, -0.4, 2.5, 1.0, -2.0, 3.5, 0.7, -0.3, 1.2])]
COV = odometry_covariances([6e-5] * 6 + [1e-4] * 6)


def same_fields(a, b):
    """Two rclpy messages with equal fields (arrays compared element-wise)."""
    for name in a.get_fields_and_field_types():
        x, y = getattr(a, name), getattr(b, name)
        if hasattr(x, "get_fields_and_field_types"):
            same_fields(x, y)
        else:
            assert list(x) == list(y) if hasattr(x, "__len__") and not isinstance(x, str) else x == y, name


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("ns", [0, 1_234_567_891])
def test_odometry_round_trips_with_rclpy(state, ns):
    raw = cdr.encode_odometry(state, ns, COV)
    expected = state_to_odometry(state, ns, COV)
    same_fields(deserialize_message(raw, Odometry), expected)  # rclpy reads our bytes as the same message
    stamp, decoded = cdr.decode_odometry(serialize_message(expected))  # we read rclpy's bytes
    assert stamp == ns
    np.testing.assert_array_equal(decoded, odometry_to_state(expected))
    store = jazzy_typestore()  # and the canonical serializer writes exactly our bytes
    assert store.serialize_cdr(store.deserialize_cdr(raw, "nav_msgs/msg/Odometry"), "nav_msgs/msg/Odometry") == raw


def test_joint_state_and_clock_round_trip():
    raw = cdr.encode_rotor_forces((1.0, 2.5, 0.0, 4.75), 42_000_000)
    same_fields(deserialize_message(raw, JointState), forces_to_joint_state((1.0, 2.5, 0.0, 4.75), 42_000_000))
    shuffled = forces_to_joint_state((1.0, 2.0, 3.0, 4.0), 7)
    shuffled.name = ["rotor4", "rotor3", "rotor2", "rotor1"]
    assert cdr.decode_rotor_forces(serialize_message(shuffled)) == (7, (4.0, 3.0, 2.0, 1.0))
    full = cdr.encode_joint_state(9, ["a", "bb"], position=(0.5, 1.5), effort=(2.0,), frame="world")
    assert cdr.decode_joint_state(full) == (9, ["a", "bb"], (0.5, 1.5), (), (2.0,))
    same_fields(deserialize_message(cdr.encode_clock(3_500_000_001), Clock), clock_message(3_500_000_001))


def test_bad_bytes_and_bad_messages_are_refused():
    raw = cdr.encode_odometry(STATES[1], 5, COV)
    with pytest.raises(cdr.CdrError, match="truncated"):
        cdr.decode_odometry(raw[:100])
    with pytest.raises(cdr.CdrError, match="CDR little-endian header"):
        cdr.decode_odometry(b"\x00\x00" + raw[2:])
    wrong_frame = state_to_odometry(STATES[0], 5)
    wrong_frame.header.frame_id = "map"
    with pytest.raises(MessageError, match="frames 'map'"):
        cdr.decode_odometry(serialize_message(wrong_frame))
    unnamed = forces_to_joint_state((1.0, 1.0, 1.0, 1.0), 5)
    unnamed.name = ["rotor1", "rotor1", "rotor2", "rotor3"]
    with pytest.raises(MessageError, match="expected each of"):
        cdr.decode_rotor_forces(serialize_message(unnamed))


def test_decision_diagnostics_round_trip():
    from diagnostic_msgs.msg import DiagnosticArray

    from quad_msgs_py.conversions import decision_statuses, decision_to_diagnostics, diagnostics_to_decision

    residuals = (0.01, -0.02, -0.31, 0.0)
    raw = cdr.encode_diagnostic_array(8_000_000, decision_statuses((3,), residuals))
    same_fields(deserialize_message(raw, DiagnosticArray), decision_to_diagnostics((3,), residuals, 8_000_000))
    assert diagnostics_to_decision(deserialize_message(raw, DiagnosticArray)) == ((3,), residuals)
    store = jazzy_typestore()
    assert store.serialize_cdr(store.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray"), "diagnostic_msgs/msg/DiagnosticArray") == raw
