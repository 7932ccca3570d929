"""Direct CDR encoding and decoding of the lockstep loop's hot messages (no rclpy objects).

rclpy turns every received message into Python objects through the generated
classes (a ``nav_msgs/Odometry`` takes ~70 µs to deserialise here, ~60 µs to build
and serialise), which is most of a 4 ms control period's budget at high real-time
factors. The sensor stream, the rotor commands and ``/clock`` are therefore
published as serialized bytes (``Publisher.publish(bytes)``) and read from
``raw=True`` subscriptions with the functions here: plain ``struct`` packing of the
ROS 2 wire format (XCDR1, little endian, the 4-byte encapsulation header ``00 01
00 00``; primitives aligned to their size from the start of the payload; strings
and sequences prefixed by a uint32 count, strings with their NUL). The bytes are
the same messages as rclpy's: any ROS 2 tool reads them (a test checks both
directions against rclpy and against rosbags' serializer).

Per-sample messages have a fixed layout but for their numbers, so each is one
precompiled ``struct.Struct`` holding the static bytes (frames, names, counts,
padding), built once by the general writer below. The decoders read a message laid
out exactly as these encoders (and rclpy) write it with one ``unpack`` at fixed
offsets; anything else (other frames, names in another order, trailing bytes,
non-zero padding) goes through the general reader, which gives the same values
or names what is wrong.
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from quad_msgs_py.conversions import (
    MessageError,
    Status,
    decision_from_statuses,
    decision_statuses,
    forces_by_rotor,
    odometry_fields,
    residual_text,
    state_from_odometry_fields,
)
from quad_msgs_py.topics import BODY_FRAME, ROTOR_NAMES, WORLD_FRAME
from quad_msgs_py.vectors import FloatVector

_NS = 1_000_000_000
_HEADER = b"\x00\x01\x00\x00"  # CDR_LE encapsulation
_STAMP = struct.Struct("<iI")
_U32 = struct.Struct("<I")
_U8 = struct.Struct("<B")
_ZEROS36: tuple[float, ...] = (0.0,) * 36
_COVARIANCE_SIZE = 36  # row-major 6x6


class CdrError(MessageError):
    """Bytes that are not the expected message (truncated, wrong encapsulation, bad lengths)."""


@functools.lru_cache(maxsize=64)
def _doubles(n: int) -> struct.Struct:
    """The packer of `n` float64 (cached: the hot-path messages have a few fixed lengths)."""
    return struct.Struct(f"<{n}d")


def _floats(values: FloatVector) -> Sequence[float]:
    """`values` ready for ``struct``: an array as Python floats (unpacking its numpy scalars costs more)."""
    if isinstance(values, np.ndarray):
        floats: list[float] = values.tolist()
        return floats
    return values


# --- general writer (payload offsets: `buf` starts at the payload, as CDR aligns from there) ---


def _pad(buf: bytearray, alignment: int) -> None:
    buf.extend(b"\x00" * (-len(buf) % alignment))


def _put_string(buf: bytearray, text: str) -> None:
    data = text.encode()
    _pad(buf, 4)
    buf += _U32.pack(len(data) + 1) + data + b"\x00"


def _put_stamp_and_frame(buf: bytearray, ns: int, frame: str) -> None:
    sec, nanosec = divmod(int(ns), _NS)
    buf += _STAMP.pack(sec, nanosec)
    _put_string(buf, frame)


def _put_status(buf: bytearray, status: Status) -> None:
    level, name, message, hardware_id, values = status
    buf += _U8.pack(level)
    for text in (name, message, hardware_id):
        _put_string(buf, text)
    _pad(buf, 4)
    buf += _U32.pack(len(values))
    for key, value in values:
        _put_string(buf, key)
        _put_string(buf, value)


#: Writes a payload after the stamp into its bytearray, calling the second argument ``numbers(n)`` where a run of n doubles goes.
_Layout = Callable[[bytearray, Callable[[int], None]], None]


def _static_parts(build: _Layout) -> tuple[bytes, ...]:
    """The static byte runs of a message around its runs of float64.

    `build(buf, numbers)` writes the payload after the stamp, calling ``numbers(n)``
    where a run of n doubles goes; this returns the bytes between the runs: the first
    part follows the stamp, the last one ends the message (often empty).
    """
    buf = bytearray(_STAMP.size)
    marks: list[int] = []

    def numbers(n: int) -> None:
        _pad(buf, 8)
        marks.append(len(buf))
        buf.extend(bytes(8 * n))
        marks.append(len(buf))

    build(buf, numbers)
    edges = [_STAMP.size, *marks, len(buf)]
    return tuple(bytes(buf[edges[i] : edges[i + 1]]) for i in range(0, len(edges), 2))


def _struct_of(parts: Sequence[bytes], counts: Sequence[int]) -> struct.Struct:
    """``header, sec, nanosec, part0, n0 doubles, part1, ...``: a whole message in one ``pack``."""
    fmt = "<4siI" + "".join(f"{len(p)}s{n}d" for p, n in zip(parts, counts)) + f"{len(parts[-1])}s"
    return struct.Struct(fmt)


# --- general reader ---


class _Reader:
    """Sequential reader over a CDR payload (offsets relative to the payload, as CDR aligns them)."""

    def __init__(self, raw: bytes, what: str) -> None:
        if len(raw) < 4 or raw[:2] != _HEADER[:2]:
            raise CdrError(f"{what}: {len(raw)} bytes without the CDR little-endian header")
        self.view, self.at, self.what = memoryview(raw)[4:], 0, what

    def _take(self, size: int, alignment: int) -> int:
        self.at += -self.at % alignment
        start, self.at = self.at, self.at + size
        if self.at > len(self.view):
            raise CdrError(f"{self.what}: truncated at byte {start} of {len(self.view)}")
        return start

    def unpack(self, fmt: struct.Struct, alignment: int) -> tuple[Any, ...]:
        return fmt.unpack_from(self.view, self._take(fmt.size, alignment))

    def count(self) -> int:
        n: int = self.unpack(_U32, 4)[0]
        return n

    def string(self) -> str:
        size = self.count()
        start = self._take(size, 1)
        if size == 0 or self.view[start + size - 1] != 0:
            raise CdrError(f"{self.what}: malformed string at byte {start}")
        try:
            return bytes(self.view[start : start + size - 1]).decode()
        except UnicodeDecodeError:
            raise CdrError(f"{self.what}: string at byte {start} is not UTF-8") from None

    def stamp_ns(self) -> int:
        sec: int
        nanosec: int
        sec, nanosec = self.unpack(_STAMP, 4)
        return sec * _NS + nanosec

    def doubles(self) -> tuple[float, ...]:
        n = self.count()
        return self.unpack(_doubles(n), 8) if n else ()

    def strings(self) -> list[str]:
        return [self.string() for _ in range(self.count())]

    def status(self) -> Status:
        level = self.unpack(_U8, 1)[0]
        name, message, hardware_id = self.string(), self.string(), self.string()
        return level, name, message, hardware_id, tuple((self.string(), self.string()) for _ in range(self.count()))


def peek_stamp_ns(raw: bytes) -> int | None:
    """The leading ``header.stamp`` [ns] of a serialized message, None if unreadable (for error reports)."""
    try:
        return _Reader(raw, "message").stamp_ns()
    except CdrError:
        return None


def encode_clock(ns: int) -> bytes:
    """``rosgraph_msgs/Clock`` at `ns` [ns]."""
    return _HEADER + _STAMP.pack(*divmod(int(ns), _NS))


# --- nav_msgs/Odometry ---


def _odometry_layout(buf: bytearray, numbers: Callable[[int], None]) -> None:
    _put_string(buf, WORLD_FRAME)
    _put_string(buf, BODY_FRAME)
    numbers(85)  # pose (3 + 4), pose covariance 36, twist (3 + 3), twist covariance 36


_ODOMETRY_FRAMES, _ = _static_parts(_odometry_layout)
_ODOMETRY = _struct_of((_ODOMETRY_FRAMES, b""), (85,))
_ODOMETRY_DOUBLES = _doubles(85)
# The pose (7 doubles) and the twist (6) at their raw offsets; the pose covariance (36) lies between them.
_ODOMETRY_POSE, _ODOMETRY_POSE_AT = _doubles(7), _ODOMETRY.size - 85 * 8
_ODOMETRY_TWIST, _ODOMETRY_TWIST_AT = _doubles(6), _ODOMETRY_POSE_AT + (7 + 36) * 8


def encode_odometry(state: FloatVector, ns: int, covariances: tuple[FloatVector, FloatVector] | None = None) -> bytes:
    """Serialized ``nav_msgs/Odometry`` of a 12-state, as :func:`quad_msgs_py.conversions.state_to_odometry` builds it.

    `covariances` (pose, twist; 36 each) default to zeros; pass tuples when they never change (arrays are converted per call).
    """
    position, orientation, linear, angular = odometry_fields(state)
    pose_cov: Sequence[float]
    twist_cov: Sequence[float]
    if covariances is None:
        pose_cov = twist_cov = _ZEROS36
    else:
        pose_cov, twist_cov = _floats(covariances[0]), _floats(covariances[1])
        if len(pose_cov) != _COVARIANCE_SIZE or len(twist_cov) != _COVARIANCE_SIZE:
            raise ValueError(f"encode_odometry: covariances of {len(pose_cov)} and {len(twist_cov)} entries, expected {_COVARIANCE_SIZE} each")
    sec, nanosec = divmod(int(ns), _NS)
    return _ODOMETRY.pack(_HEADER, sec, nanosec, _ODOMETRY_FRAMES, *position, *orientation, *pose_cov, *linear, *angular, *twist_cov, b"")


def decode_odometry(raw: bytes) -> tuple[int, np.ndarray]:
    """``(stamp [ns], 12-state)`` of a serialized ``Odometry`` (as :func:`quad_msgs_py.conversions.odometry_to_state`).

    Raises
    ------
    CdrError, MessageError
        Not an Odometry, or not one of the contract (frames, quaternion, finite values).
    """
    if len(raw) == _ODOMETRY.size and raw.startswith(_HEADER) and raw.startswith(_ODOMETRY_FRAMES, 12):
        sec, nanosec = _STAMP.unpack_from(raw, 4)
        pose, twist = _ODOMETRY_POSE.unpack_from(raw, _ODOMETRY_POSE_AT), _ODOMETRY_TWIST.unpack_from(raw, _ODOMETRY_TWIST_AT)
        return sec * _NS + nanosec, state_from_odometry_fields((WORLD_FRAME, BODY_FRAME), pose[0:3], pose[3:7], twist[0:3], twist[3:6])
    reader = _Reader(raw, "Odometry")
    ns = reader.stamp_ns()
    frames = (reader.string(), reader.string())
    d = reader.unpack(_ODOMETRY_DOUBLES, 8)
    return ns, state_from_odometry_fields(frames, d[0:3], d[3:7], d[43:46], d[46:49])


# --- sensor_msgs/JointState ---


@functools.lru_cache(maxsize=32)
def _joint_state_struct(frame: str, names: tuple[str, ...], n_position: int, n_effort: int) -> tuple[struct.Struct, tuple[bytes, ...]]:
    """Packer and static parts of a JointState with these frame and names, `n_position` positions, no velocity and `n_effort` efforts."""

    def layout(buf: bytearray, numbers: Callable[[int], None]) -> None:
        _put_string(buf, frame)
        _pad(buf, 4)
        buf += _U32.pack(len(names))
        for name in names:
            _put_string(buf, name)
        for n in (n_position, 0, n_effort):
            _pad(buf, 4)
            buf += _U32.pack(n)
            if n:
                numbers(n)

    counts = tuple(n for n in (n_position, n_effort) if n)
    parts = _static_parts(layout)
    return _struct_of(parts, counts), parts


def encode_joint_state(ns: int, names: Sequence[str], position: FloatVector = (), effort: FloatVector = (), frame: str = BODY_FRAME) -> bytes:
    """Serialized ``sensor_msgs/JointState`` (velocity empty)."""
    position, effort = _floats(position), _floats(effort)
    packer, parts = _joint_state_struct(frame, tuple(names), len(position), len(effort))
    sec, nanosec = divmod(int(ns), _NS)
    if position and effort:
        return packer.pack(_HEADER, sec, nanosec, parts[0], *position, parts[1], *effort, parts[2])
    if position or effort:
        return packer.pack(_HEADER, sec, nanosec, parts[0], *(position or effort), parts[1])
    return packer.pack(_HEADER, sec, nanosec, parts[0])


def decode_joint_state(raw: bytes) -> tuple[int, list[str], tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], name, position, velocity, effort)`` of a serialized ``JointState``."""
    reader = _Reader(raw, "JointState")
    ns = reader.stamp_ns()
    reader.string()  # frame_id
    return ns, reader.strings(), reader.doubles(), reader.doubles(), reader.doubles()


_ROTOR_FORCES, (_ROTOR_FORCES_STATIC, _) = _joint_state_struct(BODY_FRAME, ROTOR_NAMES, 0, len(ROTOR_NAMES))
_ROTOR_FORCES_AT = _ROTOR_FORCES.size - 8 * len(ROTOR_NAMES)
_ROTOR_FORCE_DOUBLES = _doubles(len(ROTOR_NAMES))


def encode_rotor_forces(forces: FloatVector, ns: int) -> bytes:
    """Serialized rotor forces (effort f1..f4 [N]), as :func:`quad_msgs_py.conversions.forces_to_joint_state`."""
    forces = _floats(forces)
    if len(forces) != len(ROTOR_NAMES):
        return encode_joint_state(ns, ROTOR_NAMES, effort=forces)
    sec, nanosec = divmod(int(ns), _NS)
    return _ROTOR_FORCES.pack(_HEADER, sec, nanosec, _ROTOR_FORCES_STATIC, *forces, b"")


def decode_rotor_forces(raw: bytes) -> tuple[int, tuple[float, ...]]:
    """``(stamp [ns], f1..f4 [N])`` by rotor name, as :func:`quad_msgs_py.conversions.joint_state_to_forces`.

    Raises
    ------
    CdrError, MessageError
        Malformed bytes; missing, duplicated or unknown names; effort of the wrong length.
    """
    if len(raw) == _ROTOR_FORCES.size and raw.startswith(_HEADER) and raw.startswith(_ROTOR_FORCES_STATIC, 12):
        sec, nanosec = _STAMP.unpack_from(raw, 4)
        return sec * _NS + nanosec, _ROTOR_FORCE_DOUBLES.unpack_from(raw, _ROTOR_FORCES_AT)
    ns, names, _, _, effort = decode_joint_state(raw)
    return ns, forces_by_rotor(names, effort)


# --- diagnostic_msgs/DiagnosticArray ---


def encode_diagnostic_array(ns: int, statuses: Sequence[Status], frame: str = "") -> bytes:
    """Serialized ``diagnostic_msgs/DiagnosticArray`` of status values (see :data:`quad_msgs_py.conversions.Status`)."""
    buf = bytearray()
    _put_stamp_and_frame(buf, ns, frame)
    _pad(buf, 4)
    buf += _U32.pack(len(statuses))
    for status in statuses:
        _put_status(buf, status)
    return _HEADER + bytes(buf)


@functools.lru_cache(maxsize=64)
def _decision_layout(faulty_motors: tuple[int, ...], motors: int) -> tuple[bytes, tuple[tuple[bytes, ...], ...]]:
    """Static bytes of a decision with `faulty_motors` and `motors` motor statuses, from :func:`decision_statuses`.

    Returns the payload from the frame through the ``quad_fdd`` status, and per motor
    status its bytes up to the residual's string length, for each start offset mod 4
    (the residual texts before it vary in length).
    """
    head, *statuses = decision_statuses(faulty_motors, (0.0,) * motors)
    buf = bytearray(_STAMP.size)
    _put_string(buf, "")  # frame_id
    _pad(buf, 4)
    buf += _U32.pack(1 + motors)
    _put_status(buf, head)
    blocks = []
    for level, name, message, hardware_id, ((key, _),) in statuses:
        by_offset = []
        for offset in range(4):
            block = bytearray(offset)
            _put_status(block, (level, name, message, hardware_id, ((key, ""),)))
            by_offset.append(bytes(block[offset:-5]))  # without the empty residual string (length 1, NUL)
        blocks.append(tuple(by_offset))
    return bytes(buf[_STAMP.size :]), tuple(blocks)


def encode_decision(ns: int, faulty_motors: Sequence[int], residuals: Sequence[float]) -> bytes:
    """Serialized ``/quad/fdd/decision``: ``encode_diagnostic_array(ns, decision_statuses(faulty_motors, residuals))``, faster.

    Parameters
    ----------
    ns : int
        Stamp [ns].
    faulty_motors : sequence of int
        Motors (1..4) declared faulty, ascending.
    residuals : sequence of float
        Residual [N] per motor.
    """
    head, blocks = _decision_layout(tuple(faulty_motors), len(residuals))
    sec, nanosec = divmod(int(ns), _NS)
    parts = [_HEADER, _STAMP.pack(sec, nanosec), head]
    offset = _STAMP.size + len(head)
    for by_offset, residual in zip(blocks, residuals):
        block = by_offset[offset % 4]
        text = residual_text(residual).encode()
        parts += (block, _U32.pack(len(text) + 1), text, b"\x00")
        offset += len(block) + len(text) + 5
    return b"".join(parts)


def _decision_messages() -> dict[bytes, tuple[tuple[int, ...], bytes, tuple[tuple[bytes, ...], ...]]]:
    """Layout of the decision on four motors by the CDR string (length, text, NUL) of its ``quad_fdd`` status message."""
    layouts = {}
    motors = range(1, len(ROTOR_NAMES) + 1)
    for mask in range(2 ** len(ROTOR_NAMES)):
        faulty = tuple(m for m in motors if mask >> (m - 1) & 1)
        message = decision_statuses(faulty, ())[0][2].encode() + b"\x00"
        head, blocks = _decision_layout(faulty, len(ROTOR_NAMES))
        layouts[_U32.pack(len(message)) + message] = (faulty, head, blocks)
    return layouts


_DECISIONS = _decision_messages()
# Payload offset of the quad_fdd status message (after the frame, the status count, the level and the name): the same in every layout.
_HEALTHY_MESSAGE, _HEALTHY_LAYOUT = next(iter(_DECISIONS.items()))
_DECISION_MESSAGE_AT = _STAMP.size + _HEALTHY_LAYOUT[1].index(_HEALTHY_MESSAGE)


def decode_decision(raw: bytes) -> tuple[int, tuple[int, ...]]:
    """``(stamp [ns], faulty motors)`` of a serialized ``/quad/fdd/decision``, as :func:`quad_msgs_py.conversions.diagnostics_to_decision`.

    The motors come in the message's order: ascending, as the detector publishes them.

    Raises
    ------
    CdrError, MessageError
        Malformed bytes; the ``quad_fdd`` status or a motor's residual missing or unreadable.
    """
    ns, faulty, _ = decode_decision_residuals(raw)
    return ns, faulty


def decode_decision_residuals(raw: bytes) -> tuple[int, tuple[int, ...], tuple[float, ...]]:
    """``(stamp [ns], faulty motors, residuals [N])`` of a serialized ``/quad/fdd/decision``, as
    :func:`quad_msgs_py.conversions.diagnostics_to_decision` (the residuals read back exactly, ``repr``).

    Raises
    ------
    CdrError, MessageError
        As :func:`decode_decision`.
    """
    fast = _decision_as_published(raw)
    if fast is not None:
        return fast
    reader = _Reader(raw, "DiagnosticArray")
    ns = reader.stamp_ns()
    reader.string()  # frame_id
    statuses = [reader.status() for _ in range(reader.count())]
    faulty, residuals = decision_from_statuses(statuses)
    return ns, faulty, residuals


def _decision_as_published(raw: bytes) -> tuple[int, tuple[int, ...], tuple[float, ...]] | None:
    """:func:`decode_decision_residuals` of bytes laid out exactly as :func:`encode_decision` writes them; None for any other layout."""
    at = 4 + _DECISION_MESSAGE_AT
    if not raw.startswith(_HEADER) or len(raw) < at + 4:
        return None
    (size,) = _U32.unpack_from(raw, at)
    layout = _DECISIONS.get(raw[at : at + 4 + size])
    if layout is None:
        return None
    faulty, head, blocks = layout
    if not raw.startswith(head, 12):
        return None
    at = 12 + len(head)
    residuals = []
    for by_offset in blocks:
        block = by_offset[(at - 4) % 4]
        if not raw.startswith(block, at):
            return None
        at += len(block)
        if len(raw) < at + 4:
            return None
        (size,) = _U32.unpack_from(raw, at)
        end = at + 4 + size
        if size == 0 or len(raw) < end or raw[end - 1] != 0:
            return None
        try:
            residuals.append(float(raw[at + 4 : end - 1].decode()))  # decision_from_statuses refuses an unreadable residual
        except (UnicodeDecodeError, ValueError):
            return None
        at = end
    # Between processes Fast DDS pads the payload with zeros to a multiple of 4 bytes
    # (measured; within a process the bytes arrive as written): accept that padding.
    if at != len(raw) and not (len(raw) % 4 == 0 and len(raw) - at < 4 and not any(raw[at:])):
        return None
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    return sec * _NS + nanosec, faulty, tuple(residuals)


# --- views of the flight (quad_msgs_py.views): TFMessage, Vector3Stamped, std_msgs scalars, the Log ---


def odometry_pose(raw: bytes) -> tuple[int, tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], position (x, y, z) [m], orientation (x, y, z, w))`` of a serialized ``Odometry``, as written.

    Raises
    ------
    CdrError, MessageError
        Not an Odometry of the contract (frames ``world -> base_link``).
    """
    if len(raw) == _ODOMETRY.size and raw.startswith(_HEADER) and raw.startswith(_ODOMETRY_FRAMES, 12):
        sec, nanosec = _STAMP.unpack_from(raw, 4)
        pose = _ODOMETRY_POSE.unpack_from(raw, _ODOMETRY_POSE_AT)
        return sec * _NS + nanosec, pose[0:3], pose[3:7]
    reader = _Reader(raw, "Odometry")
    ns = reader.stamp_ns()
    frames = (reader.string(), reader.string())
    if frames != (WORLD_FRAME, BODY_FRAME):
        raise MessageError(f"Odometry frames '{frames[0]}' -> '{frames[1]}': expected '{WORLD_FRAME}' -> '{BODY_FRAME}'")
    pose = reader.unpack(_doubles(7), 8)
    return ns, pose[0:3], pose[3:7]


def _tf_frames() -> bytes:
    """Static bytes of a ``TFMessage`` with one ``world -> base_link`` transform, between its stamp and its 7 doubles.

    The payload is the sequence count (uint32), then the transform: stamp, frame, child
    frame, padding to 8, translation (3 doubles) and rotation (4 doubles).
    """
    buf = bytearray(4 + _STAMP.size)
    _put_string(buf, WORLD_FRAME)
    _put_string(buf, BODY_FRAME)
    _pad(buf, 8)
    return bytes(buf[4 + _STAMP.size :])


_TF_FRAMES = _tf_frames()
_TF = struct.Struct(f"<4sIiI{len(_TF_FRAMES)}s7d")


def encode_tf(ns: int, translation: Sequence[float], rotation: Sequence[float]) -> bytes:
    """Serialized ``tf2_msgs/TFMessage`` holding one transform ``world -> base_link`` stamped `ns` [ns].

    Parameters
    ----------
    translation : sequence of 3 float
        Position of base_link in world [m].
    rotation : sequence of 4 float
        Orientation quaternion (x, y, z, w) of base_link in world.
    """
    sec, nanosec = divmod(int(ns), _NS)
    return _TF.pack(_HEADER, 1, sec, nanosec, _TF_FRAMES, *translation, *rotation)


@functools.lru_cache(maxsize=8)
def _vector3_stamped(frame: str) -> tuple[struct.Struct, bytes]:
    def layout(buf: bytearray, numbers: Callable[[int], None]) -> None:
        _put_string(buf, frame)
        numbers(3)

    (frame_part, _) = _static_parts(layout)
    return _struct_of((frame_part, b""), (3,)), frame_part


def encode_vector3_stamped(ns: int, vector: Sequence[float], frame: str) -> bytes:
    """Serialized ``geometry_msgs/Vector3Stamped`` (x, y, z) in `frame`, stamped `ns` [ns]."""
    packer, frame_part = _vector3_stamped(frame)
    sec, nanosec = divmod(int(ns), _NS)
    return packer.pack(_HEADER, sec, nanosec, frame_part, *vector, b"")


_FLOAT64 = struct.Struct("<4sd")
_UINT8 = struct.Struct("<4sB")


def encode_float64(value: float) -> bytes:
    """Serialized ``std_msgs/Float64``."""
    return _FLOAT64.pack(_HEADER, value)


def encode_uint8(value: int) -> bytes:
    """Serialized ``std_msgs/UInt8`` (0..255)."""
    return _UINT8.pack(_HEADER, value)


def encode_bool(value: bool) -> bytes:
    """Serialized ``std_msgs/Bool``."""
    return _UINT8.pack(_HEADER, 1 if value else 0)


def decode_log(raw: bytes) -> tuple[int, int, str, str]:
    """``(stamp [ns], level, logger name, text)`` of a serialized ``rcl_interfaces/Log`` (``/rosout``).

    Raises
    ------
    CdrError
        Not a Log message.
    """
    reader = _Reader(raw, "Log")
    ns = reader.stamp_ns()
    level = reader.unpack(_U8, 1)[0]
    return ns, level, reader.string(), reader.string()
