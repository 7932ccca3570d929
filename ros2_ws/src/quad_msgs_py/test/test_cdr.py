"""The direct CDR codec against rclpy's serializer and rosbags' (both directions, field for field)."""

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from quad_msgs_py import cdr
from quad_msgs_py.bag import jazzy_typestore
from quad_msgs_py.conversions import (
    MessageError,
    clock_message,
    decision_statuses,
    decision_to_diagnostics,
    diagnostics_to_decision,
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
    residuals = (0.01, -0.02, -0.31, 0.0)
    raw = cdr.encode_diagnostic_array(8_000_000, decision_statuses((3,), residuals))
    same_fields(deserialize_message(raw, DiagnosticArray), decision_to_diagnostics((3,), residuals, 8_000_000))
    assert diagnostics_to_decision(deserialize_message(raw, DiagnosticArray)) == ((3,), residuals)
    store = jazzy_typestore()
    assert store.serialize_cdr(store.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray"), "diagnostic_msgs/msg/DiagnosticArray") == raw


DECISIONS = [((), (0.01, -0.02, 0.0, 1e-7)), ((3,), (0.01, -0.02, -0.31, 0.0)), ((1, 4), (-1.25, 3e-17, float("nan"), -float("inf")))]


@pytest.mark.parametrize("faulty, residuals", DECISIONS)
def test_decision_encoder_and_decoder_agree_with_the_general_path_and_rclpy(faulty, residuals):
    ns = 12_345_678_901
    ours = cdr.encode_decision(ns, faulty, residuals)
    assert ours == cdr.encode_diagnostic_array(ns, decision_statuses(faulty, residuals))
    theirs = serialize_message(decision_to_diagnostics(faulty, residuals, ns))  # padding not zeroed: the general reader
    for raw in (ours, theirs):
        assert cdr.decode_decision(raw) == (ns, faulty) == (ns, diagnostics_to_decision(deserialize_message(raw, DiagnosticArray))[0])
        # With the residuals (what the controller reads): the same numbers as the general path, repr for repr (nan included).
        stamp, motors, decoded = cdr.decode_decision_residuals(raw)
        general = diagnostics_to_decision(deserialize_message(raw, DiagnosticArray))
        assert (stamp, motors, repr(decoded)) == (ns, general[0], repr(general[1])) == (ns, faulty, repr(tuple(residuals)))
    five = cdr.encode_decision(ns, faulty, (0.5,) * 5)  # another number of motor statuses
    assert five == cdr.encode_diagnostic_array(ns, decision_statuses(faulty, (0.5,) * 5))
    assert cdr.decode_decision(five) == (ns, faulty)


@pytest.mark.parametrize("faulty, residuals", DECISIONS)
def test_decision_padded_as_between_processes_takes_the_fast_path(faulty, residuals):
    # Fast DDS pads a payload with zeros to a multiple of 4 bytes between processes (not
    # within one); the controller reads every decision it gets over DDS, so that form must
    # not fall back to the general reader (it did: ~4x the decode time in a multi-process flight).
    for last in (0.5, 0.25, 0.125, 1.0625):  # residual texts of every length mod 4
        raw = cdr.encode_decision(7, faulty, residuals[:3] + (last,))
        padded = raw + b"\x00" * (-len(raw) % 4)
        sent = residuals[:3] + (last,)
        # repr: a nan residual is read back as nan, which compares unequal to itself.
        assert repr(cdr._decision_as_published(padded)) == repr(cdr._decision_as_published(raw)) == repr((7, faulty, sent))
        assert cdr.decode_decision(padded) == (7, faulty)
    if len(raw) % 4:
        assert cdr._decision_as_published(raw + b"\x01" * (-len(raw) % 4)) is None  # not padding: the general reader decides
    assert cdr._decision_as_published(raw + b"\x00" * 4) is None


HEAD, *MOTORS = decision_statuses((2,), (0.0, 0.4, 0.0, 0.0))


@pytest.mark.parametrize(
    "statuses",
    [
        pytest.param(MOTORS, id="no quad_fdd status"),
        pytest.param([HEAD, *MOTORS[:3]], id="a motor missing"),
        pytest.param([HEAD, *MOTORS[:3], MOTORS[3][:4] + ((("residual_n", "lots"),),)], id="unreadable residual"),
        pytest.param([HEAD[:4] + ((("faulty_motors", "2,x"),),), *MOTORS], id="unreadable motor list"),
        pytest.param([HEAD[:4] + ((("motors", "2"),),), *MOTORS], id="no faulty_motors value"),
    ],
)
def test_decision_decoder_refuses_what_diagnostics_to_decision_refuses(statuses):
    raw = cdr.encode_diagnostic_array(5, statuses)
    with pytest.raises(MessageError, match="fault-decision DiagnosticArray is malformed"):
        diagnostics_to_decision(deserialize_message(raw, DiagnosticArray))
    with pytest.raises(MessageError, match="fault-decision DiagnosticArray is malformed"):
        cdr.decode_decision(raw)


def test_decision_decoder_refuses_bad_bytes_and_reads_other_layouts_as_rclpy_does():
    raw = cdr.encode_decision(5, (2,), (0.0, 0.4, 0.0, 0.0))
    with pytest.raises(cdr.CdrError, match="truncated"):
        cdr.decode_decision(raw[:-3])
    with pytest.raises(cdr.CdrError, match="CDR little-endian header"):
        cdr.decode_decision(b"\x01\x00" + raw[2:])
    with pytest.raises(MessageError):
        cdr.decode_decision(cdr.encode_odometry(STATES[1], 5, COV))
    # Readable variations take the general reader and give what diagnostics_to_decision gives.
    for statuses in ([*MOTORS, HEAD], [HEAD, *MOTORS, (0, "extra", "", "", ())], [HEAD[:4] + ((("faulty_motors", "4,1"),),), *MOTORS]):
        raw = cdr.encode_diagnostic_array(5, statuses)
        assert cdr.decode_decision(raw) == (5, diagnostics_to_decision(deserialize_message(raw, DiagnosticArray))[0])
    assert cdr.decode_decision(raw + b"\x00") == (5, (4, 1))  # trailing bytes are ignored, as by rclpy


def test_fixed_layout_decoders_read_our_bytes_as_the_general_reader_reads_rclpy_bytes():
    msg = state_to_odometry(STATES[1], 77, COV)
    ours, theirs = cdr.encode_odometry(STATES[1], 77, COV), serialize_message(msg)
    assert cdr.decode_odometry(ours)[0] == cdr.decode_odometry(theirs)[0] == 77
    np.testing.assert_array_equal(cdr.decode_odometry(ours)[1], cdr.decode_odometry(theirs)[1])
    forces = (1.0, 2.5, 0.0, 4.75)
    assert (
        cdr.decode_rotor_forces(cdr.encode_rotor_forces(forces, 9))
        == cdr.decode_rotor_forces(serialize_message(forces_to_joint_state(forces, 9)))
        == (9, forces)
    )
    assert cdr.encode_rotor_forces(np.array(forces), 9) == cdr.encode_rotor_forces(forces, 9)
    wrong_frame = cdr.encode_odometry(STATES[1], 77, COV).replace(b"world", b"earth")
    with pytest.raises(MessageError, match="frames 'earth'"):
        cdr.decode_odometry(wrong_frame)
