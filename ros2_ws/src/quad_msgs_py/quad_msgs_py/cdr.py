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
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Sequence

import numpy as np

from quad_msgs_py.conversions import MessageError, Status, forces_by_rotor, odometry_fields, state_from_odometry_fields
from quad_msgs_py.topics import BODY_FRAME, ROTOR_NAMES, WORLD_FRAME

_NS = 1_000_000_000
_HEADER = b"\x00\x01\x00\x00"  # CDR_LE encapsulation
_STAMP = struct.Struct("<iI")
_U32 = struct.Struct("<I")
_U8 = struct.Struct("<B")
_ODOMETRY_DOUBLES = struct.Struct("<85d")  # pose (3 + 4), pose covariance 36, twist (3 + 3), twist covariance 36
_ZEROS36 = (0.0,) * 36


class CdrError(MessageError):
    """Bytes that are not the expected message (truncated, wrong encapsulation, bad lengths)."""


@functools.lru_cache(maxsize=64)
def _doubles(n: int) -> struct.Struct:
    """The packer of `n` float64 (cached: the hot-path messages have a few fixed lengths)."""
    return struct.Struct(f"<{n}d")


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


def _put_doubles(buf: bytearray, values: Sequence[float]) -> None:
    _pad(buf, 4)
    buf += _U32.pack(len(values))
    if values:
        _pad(buf, 8)
        buf += _doubles(len(values)).pack(*values)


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

    def unpack(self, fmt: struct.Struct, alignment: int) -> tuple:
        return fmt.unpack_from(self.view, self._take(fmt.size, alignment))

    def count(self) -> int:
        return self.unpack(_U32, 4)[0]

    def string(self) -> str:
        size = self.count()
        start = self._take(size, 1)
        if size == 0 or self.view[start + size - 1] != 0:
            raise CdrError(f"{self.what}: malformed string at byte {start}")
        return bytes(self.view[start:start + size - 1]).decode()

    def stamp_ns(self) -> int:
        sec, nanosec = self.unpack(_STAMP, 4)
        return sec * _NS + nanosec

    def doubles(self) -> tuple[float, ...]:
        n = self.count()
        return self.unpack(_doubles(n), 8) if n else ()

    def strings(self) -> list[str]:
        return [self.string() for _ in range(self.count())]


def peek_stamp_ns(raw: bytes) -> int | None:
    """The leading ``header.stamp`` [ns] of a serialized message, None if unreadable (for error reports)."""
    try:
        return _Reader(raw, "message").stamp_ns()
    except CdrError:
        return None


def encode_clock(ns: int) -> bytes:
    """``rosgraph_msgs/Clock`` at `ns` [ns]."""
    return _HEADER + _STAMP.pack(*divmod(int(ns), _NS))


def encode_odometry(state: Sequence[float], ns: int, covariances: tuple[np.ndarray, np.ndarray] | None = None) -> bytes:
    """Serialized ``nav_msgs/Odometry`` of a 12-state, as :func:`quad_msgs_py.conversions.state_to_odometry` builds it."""
    position, orientation, linear, angular = odometry_fields(state)
    pose_cov, twist_cov = (_ZEROS36, _ZEROS36) if covariances is None else (tuple(covariances[0]), tuple(covariances[1]))
    buf = bytearray()
    _put_stamp_and_frame(buf, ns, WORLD_FRAME)
    _put_string(buf, BODY_FRAME)
    _pad(buf, 8)
    buf += _ODOMETRY_DOUBLES.pack(*position, *orientation, *pose_cov, *linear, *angular, *twist_cov)
    return _HEADER + bytes(buf)


def decode_odometry(raw: bytes) -> tuple[int, np.ndarray]:
    """``(stamp [ns], 12-state)`` of a serialized ``Odometry`` (as :func:`quad_msgs_py.conversions.odometry_to_state`).

    Raises
    ------
    CdrError, MessageError
        Not an Odometry, or not one of the contract (frames, quaternion, finite values).
    """
    reader = _Reader(raw, "Odometry")
    ns = reader.stamp_ns()
    frames = (reader.string(), reader.string())
    d = reader.unpack(_ODOMETRY_DOUBLES, 8)
    return ns, state_from_odometry_fields(frames, d[0:3], d[3:7], d[43:46], d[46:49])


def encode_joint_state(ns: int, names: Sequence[str], position: Sequence[float] = (), effort: Sequence[float] = (), frame: str = BODY_FRAME) -> bytes:
    """Serialized ``sensor_msgs/JointState`` (velocity empty)."""
    buf = bytearray()
    _put_stamp_and_frame(buf, ns, frame)
    _pad(buf, 4)
    buf += _U32.pack(len(names))
    for name in names:
        _put_string(buf, name)
    for values in (position, (), effort):
        _put_doubles(buf, [float(v) for v in values])
    return _HEADER + bytes(buf)


def decode_joint_state(raw: bytes) -> tuple[int, list[str], tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], name, position, velocity, effort)`` of a serialized ``JointState``."""
    reader = _Reader(raw, "JointState")
    ns = reader.stamp_ns()
    reader.string()  # frame_id
    return ns, reader.strings(), reader.doubles(), reader.doubles(), reader.doubles()


def encode_rotor_forces(forces: Sequence[float], ns: int) -> bytes:
    """Serialized rotor forces (effort f1..f4 [N]), as :func:`quad_msgs_py.conversions.forces_to_joint_state`."""
    return encode_joint_state(ns, ROTOR_NAMES, effort=forces)


def decode_rotor_forces(raw: bytes) -> tuple[int, tuple[float, ...]]:
    """``(stamp [ns], f1..f4 [N])`` by rotor name, as :func:`quad_msgs_py.conversions.joint_state_to_forces`.

    Raises
    ------
    CdrError, MessageError
        Malformed bytes; missing, duplicated or unknown names; effort of the wrong length.
    """
    ns, names, _, _, effort = decode_joint_state(raw)
    return ns, forces_by_rotor(names, effort)



def encode_diagnostic_array(ns: int, statuses: Sequence[Status], frame: str = "") -> bytes:
    """Serialized ``diagnostic_msgs/DiagnosticArray`` of status values (see :data:`quad_msgs_py.conversions.Status`)."""
    buf = bytearray()
    _put_stamp_and_frame(buf, ns, frame)
    _pad(buf, 4)
    buf += _U32.pack(len(statuses))
    for level, name, message, hardware_id, values in statuses:
        buf += _U8.pack(level)
        for text in (name, message, hardware_id):
            _put_string(buf, text)
        _pad(buf, 4)
        buf += _U32.pack(len(values))
        for key, value in values:
            _put_string(buf, key)
            _put_string(buf, value)
    return _HEADER + bytes(buf)

