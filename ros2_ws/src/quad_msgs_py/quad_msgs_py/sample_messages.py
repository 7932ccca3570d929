"""Synthetic messages of every contract type, for tests and benchmarks (rosbags objects, no rclpy).

:func:`sample_message` fills every field of any Jazzy message type from an index,
with every ``builtin_interfaces/Time`` inside set to a chosen stamp, so a sequence
is reproducible and each message distinct; :func:`flight_sequence` interleaves one
per contract topic and control period, as a flight would.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype

from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore

NS = 1_000_000_000
_DTYPES = {"float64": np.float64, "float32": np.float32, "bool": np.bool_, "byte": np.uint8, "char": np.uint8, "octet": np.uint8}


def _scalar(kind: str, i: int) -> str | bool | float | int:
    if kind == "string":
        return f"s{i}"
    if kind == "bool":
        return i % 2 == 0
    if kind.startswith("float"):
        return i * 0.25
    return i % 100


def _field(kind: Nodetype, detail: Any, i: int, stamp_ns: int | None) -> Any:
    if kind == Nodetype.BASE:
        return _scalar(detail[0], i)
    if kind == Nodetype.NAME:
        return sample_message(detail, i, stamp_ns)
    (inner_kind, inner), size = detail
    n = size if kind == Nodetype.ARRAY else min(3, size or 3)
    if inner_kind == Nodetype.BASE and inner[0] != "string":
        dtype = _DTYPES[inner[0]] if inner[0] in _DTYPES else np.dtype(inner[0])
        return np.array([_scalar(inner[0], i + k) for k in range(n)], dtype=dtype)
    return [_field(inner_kind, inner, i + k, stamp_ns) for k in range(n)]


def sample_message(type_name: str, i: int, stamp_ns: int | None = None) -> Any:
    """A message of any Jazzy type with every field set from `i`; every Time in it is `stamp_ns` [ns] (or `i` s)."""
    store = jazzy_typestore()
    if type_name == "builtin_interfaces/msg/Time":
        ns = i * NS if stamp_ns is None else stamp_ns
        return store.types[type_name](sec=ns // NS, nanosec=ns % NS)
    _, fields = store.fielddefs[type_name]
    return store.types[type_name](**{name: _field(kind, detail, i, stamp_ns) for name, (kind, detail) in fields})


def serialized(topic: topics.Topic, i: int, stamp_ns: int) -> bytes:
    """Exact CDR bytes of a sample message of `topic` stamped `stamp_ns` [ns]."""
    return bytes(jazzy_typestore().serialize_cdr(sample_message(topic.type_name, i, stamp_ns), topic.type_name))


def flight_sequence(periods: int, period_ns: int = 4_000_000) -> list[tuple[str, int, bytes]]:
    """(topic, stamp [ns], CDR) for every contract topic and control period, every stamp distinct."""
    out = []
    for k in range(periods):
        for j, topic in enumerate(topics.ALL_TOPICS):
            stamp = k * period_ns + j * 1000
            out.append((topic.name, stamp, serialized(topic, k, stamp)))
    return out
