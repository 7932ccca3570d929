"""rosbag2 support through the `rosbags` library (no rosbag2 install here).

Every contract message is a standard Jazzy message, so the stock Jazzy type
store describes them all; bags written with it open in ``ros2 bag``, Foxglove
and PlotJuggler.
"""

from __future__ import annotations

import struct
import sys
from functools import lru_cache

from rosbags.highlevel import AnyReaderError
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import ReaderError
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from quad_msgs_py.topics import ALL_TOPICS, Durability, Reliability, Topic

if sys.version_info >= (3, 14):
    from compression.zstd import ZstdError  # what rosbags decompresses zstd chunks with
else:
    from backports.zstd import ZstdError


#: Exceptions rosbags raises for a missing, foreign or damaged bag, while opening or reading:
#: damaged chunk data surfaces as a checksum mismatch (ReaderError, raised during iteration,
#: not wrapped in AnyReaderError) or as whatever its decoder trips over (OverflowError, struct.error, ...);
#: damaged compressed chunks as the decompressor's error (zstd: ZstdError; lz4: RuntimeError).
BAG_READ_ERRORS = (AnyReaderError, ReaderError, OSError, ValueError, KeyError, EOFError, ArithmeticError, struct.error, ZstdError, RuntimeError)


@lru_cache(maxsize=1)
def jazzy_typestore() -> Typestore:
    """The rosbags type store for ROS 2 Jazzy (cached)."""
    return get_typestore(Stores.ROS2_JAZZY)


def missing_types() -> tuple[str, ...]:
    """Contract message types absent from the Jazzy type store (should be empty)."""
    known = jazzy_typestore().fielddefs
    return tuple(sorted({t.type_name for t in ALL_TOPICS} - set(known)))


def offered_qos(topic: Topic) -> Qos:
    """The topic's QoS as a rosbags ``Qos``, for the bag's ``offered_qos_profiles``."""
    infinite = QosTime(sec=9223372036, nsec=854775807)  # RMW_DURATION_INFINITE as rosbag2 Jazzy writes it
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=topic.qos.depth,
        reliability=QosReliability.RELIABLE if topic.qos.reliability is Reliability.RELIABLE else QosReliability.BEST_EFFORT,
        durability=QosDurability.TRANSIENT_LOCAL if topic.qos.durability is Durability.TRANSIENT_LOCAL else QosDurability.VOLATILE,
        deadline=infinite,
        lifespan=infinite,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=infinite,
        avoid_ros_namespace_conventions=False,
    )
