"""The ROS-free core of ``quad replay``: read a bag's raw messages in bag-time order, select, remap, pace.

:class:`ReplayBag` opens a rosbag2 bag with ``rosbags`` (the Jazzy type store
as default), checks the topic selection and the remapping against it, and
yields :class:`BagMessage` records (target topic, stamp [ns], raw CDR bytes,
message type) in bag-time order, without deserialising anything.
:func:`wall_offset_s` turns a bag time into the wall time it is due at for a
rate factor. The ROS edge (:mod:`quad_bringup.replay`) publishes the bytes as
they are.

``/clock`` is always replayed: the bag's recorded ``/clock`` messages when it
has that topic (every quadft bag does: the simulator publishes it), otherwise
one synthesised ``rosgraph_msgs/Clock`` at each distinct bag timestamp, just
before the first message of that timestamp. Either way a subscriber with
``use_sim_time`` follows the bag's time axis.

The views every quadft bag holds (:data:`quad_msgs_py.topics.VIEW_TOPICS`: ``/tf``, the
named references, ...) are not replayed: they are never on the graph (``/tf`` cannot be,
no ``tf2_msgs`` type support comes with the ROS 2 wheels), and whoever records or shows
the replay derives them again from the replayed streams, byte for byte
(:mod:`quad_msgs_py.views`).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType

from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosReliability

from quad_msgs_py import topics
from quad_msgs_py.bag import BAG_READ_ERRORS, jazzy_typestore
from quad_msgs_py.cdr import encode_clock
from quad_msgs_py.topics import Durability, QosSpec, Reliability, Topic

NS_PER_S = 1_000_000_000
#: QoS of a replayed topic that is not in the contract and has no offered QoS in the bag.
DEFAULT_QOS = QosSpec(Reliability.RELIABLE, Durability.VOLATILE, 1000)
_CLOCK_TYPE = topics.CLOCK.type_name
_CONTRACT = {t.name: t for t in topics.ALL_TOPICS}
_VIEWS = {t.name: t for t in topics.VIEW_TOPICS}
_BAG_ERRORS = BAG_READ_ERRORS


class BagReplayError(ValueError):
    """The bag cannot be replayed (missing, not a bag, corrupt, foreign) or the options do not fit it."""


@dataclass(frozen=True)
class BagMessage:
    """One message to publish.

    Attributes
    ----------
    topic : str
        Topic to publish on (after remapping).
    stamp_ns : int
        Bag time of the message [ns] (for quadft bags, its ``header.stamp``).
    raw : bytes
        Serialized message (CDR, as recorded).
    msgtype : str
        ROS 2 interface name, e.g. ``nav_msgs/msg/Odometry``.
    """

    topic: str
    stamp_ns: int
    raw: bytes
    msgtype: str


@dataclass(frozen=True)
class ReplayTopic:
    """A topic of the bag as it is replayed.

    Attributes
    ----------
    source : str
        Name in the bag.
    row : quad_msgs_py.topics.Topic
        What it is published as: ``row.name`` is the target name (after
        remapping), ``row.qos`` the contract QoS of `source` or, for a topic the
        contract does not know, the QoS the bag offers for it (else
        :data:`DEFAULT_QOS`).
    count : int
        Messages of it in the bag.
    synthesised : bool
        True for a ``/clock`` made up from the bag's timestamps (the bag has none).
    """

    source: str
    row: Topic
    count: int
    synthesised: bool = False


def parse_remap(rule: str) -> tuple[str, str]:
    """``FROM:=TO`` as ``(FROM, TO)``.

    Raises
    ------
    BagReplayError
        Not of that form, or a name is empty.
    """
    source, sep, target = rule.partition(":=")
    if not sep or not source or not target:
        raise BagReplayError(f"remap {rule!r}: expected FROM:=TO with two topic names")
    return source, target


def _qos_from_bag(offered: Sequence) -> QosSpec:
    """Reliability and durability of the first offered profile; deep KEEP_LAST history like the contract streams."""
    if not offered:
        return DEFAULT_QOS
    first = offered[0]
    reliability = Reliability.BEST_EFFORT if first.reliability == QosReliability.BEST_EFFORT else Reliability.RELIABLE
    durability = Durability.TRANSIENT_LOCAL if first.durability == QosDurability.TRANSIENT_LOCAL else Durability.VOLATILE
    return QosSpec(reliability, durability, DEFAULT_QOS.depth)


def _foreign_row(name: str, msgtype: str, qos: QosSpec, bag: Path) -> Topic:
    return Topic(name, msgtype, qos, "quad_replay", "as recorded", "-", f"replayed from {bag}")


class ReplayBag:
    """A bag opened for replay; :meth:`messages` can be iterated any number of times.

    Parameters
    ----------
    path : path-like
        Bag directory (or a single ``.mcap`` / ``.db3`` file).
    select : sequence of str, optional
        Topics to replay (bag names); empty = every topic but the views. ``/clock`` is always replayed.
    remap : mapping of str to str, optional
        Bag topic name -> published name.

    Raises
    ------
    BagReplayError
        The path is missing, not a ROS 2 bag or unreadable; a selected or
        remapped topic is not in the bag or is a view; two topics of different types would
        be published under one name; the selected topics hold no messages.
    """

    def __init__(self, path: str | Path, select: Sequence[str] = (), remap: Mapping[str, str] | None = None) -> None:
        self.path = Path(path)
        self.remap = MappingProxyType(dict(remap or {}))
        connections, self.start_ns, self.end_ns = self._read_connections()
        views = sorted((set(select) | set(self.remap)) & set(_VIEWS))
        if views:
            derived = sorted({_VIEWS[v].derived_from for v in views})
            raise BagReplayError(f"{self.path}: topic(s) {views} are views, not replayed: replay {derived}, from which they are derived")
        unknown = sorted((set(select) | set(self.remap)) - set(connections) - {topics.CLOCK.name})
        if unknown:
            raise BagReplayError(f"{self.path}: topic(s) {unknown} are not in the bag (it has {sorted(connections)})")
        chosen = sorted((set(select) if select else set(connections) - set(_VIEWS)) | {topics.CLOCK.name})
        replayed = tuple(self._replay_topic(name, connections.get(name)) for name in chosen)
        self._check_targets(replayed)
        self.topics: tuple[ReplayTopic, ...] = replayed
        self.bag_topics: tuple[str, ...] = tuple(sorted(connections))
        if not self.message_count:
            raise BagReplayError(f"{self.path}: no messages on the selected topics {list(chosen)}")

    def _replay_topic(self, name: str, connection: tuple | None) -> ReplayTopic:
        """How bag topic `name` (``(msgtype, offered QoS, count)``, None for a missing /clock) is replayed."""
        target = self.remap.get(name, name)
        if connection is None:  # no recorded /clock: made up from the stamps
            return ReplayTopic(name, replace(topics.CLOCK, name=target, publisher="quad_replay", rate="each bag timestamp"), 0, True)
        msgtype, offered, count = connection
        row = _CONTRACT.get(name) or _foreign_row(name, msgtype, _qos_from_bag(offered), self.path)
        if row.type_name != msgtype:
            raise BagReplayError(f"{self.path}: topic {name} holds {msgtype}, the contract says {row.type_name}")
        return ReplayTopic(name, replace(row, name=target), count)

    def _read_connections(self) -> tuple[dict, int, int]:
        """``{topic: (msgtype, offered QoS, count)}``, first and last bag time [ns]."""
        if not self.path.exists():
            raise BagReplayError(f"{self.path}: no such bag (the path does not exist)")
        if self.path.is_dir() and not (self.path / "metadata.yaml").is_file():
            raise BagReplayError(f"{self.path}: not a rosbag2 bag (a directory without metadata.yaml)")
        try:
            with AnyReader([self.path], default_typestore=jazzy_typestore()) as reader:
                if not reader.is2:
                    raise BagReplayError(f"{self.path}: a ROS 1 bag; quad replay publishes ROS 2 (CDR) bags only")
                found: dict = {}
                for c in reader.connections:
                    if c.topic in found and found[c.topic][0] != c.msgtype:
                        raise BagReplayError(f"{self.path}: topic {c.topic} is recorded with two types, {found[c.topic][0]} and {c.msgtype}")
                    offered = getattr(c.ext, "offered_qos_profiles", ())
                    previous = found.get(c.topic, (c.msgtype, offered, 0))
                    found[c.topic] = (c.msgtype, previous[1], previous[2] + c.msgcount)
                if not reader.message_count:
                    raise BagReplayError(f"{self.path}: the bag holds no messages")
                span = (reader.start_time, reader.end_time - 1)  # rosbags' end_time is one past the last
        except BagReplayError:
            raise
        except _BAG_ERRORS as exc:
            raise BagReplayError(f"{self.path}: cannot read as a rosbag2 bag: {_one_line(exc)}") from None
        return found, *span

    def _check_targets(self, replayed: tuple[ReplayTopic, ...]) -> None:
        types: dict[str, str] = {}
        for t in replayed:
            if types.setdefault(t.row.name, t.row.type_name) != t.row.type_name:
                raise BagReplayError(f"{self.path}: remapping publishes {types[t.row.name]} and {t.row.type_name} on one topic {t.row.name}")

    @property
    def span_s(self) -> float:
        """Bag time from the first to the last message [s]."""
        return (self.end_ns - self.start_ns) / NS_PER_S

    @property
    def message_count(self) -> int:
        """Messages :meth:`messages` yields (synthesised ``/clock`` messages not counted)."""
        return sum(t.count for t in self.topics)

    def messages(self) -> Iterator[BagMessage]:
        """Yield the selected messages in bag-time order, on their published names.

        Raises
        ------
        BagReplayError
            The bag's data is damaged (found while reading).
        """
        by_source = {t.source: t for t in self.topics}
        clock = next((t for t in self.topics if t.synthesised), None)
        last_clock = None
        try:
            with AnyReader([self.path], default_typestore=jazzy_typestore()) as reader:
                wanted = [c for c in reader.connections if c.topic in by_source]
                for connection, stamp, raw in reader.messages(connections=wanted):
                    if clock is not None and stamp != last_clock:
                        last_clock = stamp
                        yield BagMessage(clock.row.name, stamp, encode_clock(stamp), _CLOCK_TYPE)
                    yield BagMessage(by_source[connection.topic].row.name, stamp, bytes(raw), connection.msgtype)
        except _BAG_ERRORS as exc:
            raise BagReplayError(f"{self.path}: damaged bag data: {_one_line(exc)}") from None


def wall_offset_s(stamp_ns: int, start_ns: int, rate: float) -> float:
    """Wall time [s] after the replay's start at which the message stamped `stamp_ns` is due.

    Parameters
    ----------
    stamp_ns, start_ns : int
        Bag times of the message and of the first message [ns].
    rate : float
        Rate factor: 1 = as recorded, 2 = twice as fast; 0 = as fast as possible
        (every message is due at once).
    """
    if rate == 0:
        return 0.0
    return (stamp_ns - start_ns) / NS_PER_S / rate


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__
