"""Finding publishers that do not belong to the vehicle's graph, from graph introspection.

rclpy 7.1.6 does not tell a subscription callback who sent a message (its message
info holds timestamps and sequence numbers only, no publisher GID), and DDS in
these wheels has no access control (``docs/security.md``). What the graph does
tell is every publisher matched on a topic: its node's name and its endpoint GID.
A :class:`GraphGuard` latches the trusted publishers' GIDs once the graph is
connected, before the flight starts, and from then on reports any other
publisher on a guarded topic: an untrusted node, a second endpoint under a
trusted name, or an endpoint under a trusted name that was not there at the latch
(an impostor, or a trusted node that restarted: its messages could come from anyone).

The classification is pure (:func:`latch_endpoints`, :func:`foreign_endpoints` on
:class:`Endpoint` values); :class:`GraphGuard` feeds it from an rclpy node.

A publisher is in the graph before any message of it can be taken: Fast DDS 2.14 tells
rmw's graph cache about a discovered writer (``PDP::addWriterProxyData``) before it
matches the writer with the local readers (``EDP::pairing_writer_proxy_with_any_local_reader``),
and a reliable reader accepts data from matched writers only. So a :meth:`GraphGuard.poll`
before taking a message sees its sender, unless since the previous poll a publisher
left the same topic as the sender joined it (then the next :meth:`GraphGuard.check` does).

Cost (CPU time, rclpy 7.1.6, docs/security.md): :meth:`GraphGuard.check` asks the graph
for each guarded topic's publishers, 40-55 µs per publisher found (most of it rclpy
building ``TopicEndpointInfo`` and QoS objects); :meth:`GraphGuard.poll` asks for their
number only, about 5 µs per topic, and checks when one changed.

Node names come from ROS's ``ros_discovery_info`` topic, which anyone on the
domain can publish; GIDs come from DDS discovery. Names are therefore only the
first filter: the latched GIDs are what a publisher must match.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rclpy.node import Node

#: Names rmw_dds_common gives an endpoint whose node it does not know (yet): its participant's
#: ``ros_discovery_info`` has not arrived or does not list it, or it comes from a plain DDS application.
UNIDENTIFIED_NODES = ("_NODE_NAMESPACE_UNKNOWN_/_NODE_NAME_UNKNOWN_", "_CREATED_BY_BARE_DDS_APP_/_CREATED_BY_BARE_DDS_APP_")


class GraphGuardError(ValueError):
    """A trusted-publisher table that cannot be right (names not fully qualified, repeated)."""


class Reason(Enum):
    """Why a publisher is foreign."""

    UNTRUSTED_NODE = "untrusted node"
    SECOND_ENDPOINT = "second endpoint of a trusted node"
    APPEARED_AFTER_LATCH = "endpoint appeared after start"


@dataclass(frozen=True)
class TrustedPublishers:
    """The nodes that may publish `topic`, one endpoint each.

    Attributes
    ----------
    topic : str
        Fully qualified topic name, e.g. ``/quad/rotor_commands``.
    nodes : tuple of str
        Fully qualified node names, e.g. ``("/quad_control",)``; a name absent at the
        latch may not publish afterwards.
    """

    topic: str
    nodes: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.topic.startswith("/"):
            raise GraphGuardError(f"trusted publishers: topic {self.topic!r} is not fully qualified (starts with '/')")
        if isinstance(self.nodes, str):
            raise GraphGuardError(f"trusted publishers of {self.topic}: nodes must be a tuple of names, got the string {self.nodes!r}")
        for name in self.nodes:
            if not name.startswith("/"):
                raise GraphGuardError(f"trusted publishers of {self.topic}: node {name!r} is not fully qualified (starts with '/')")
        if len(set(self.nodes)) != len(self.nodes):
            raise GraphGuardError(f"trusted publishers of {self.topic}: a node is listed twice in {self.nodes}")


@dataclass(frozen=True)
class Endpoint:
    """A publisher in the graph: its topic, its node's fully qualified name and its GID (hex)."""

    topic: str
    node: str
    gid: str


@dataclass(frozen=True)
class ForeignPublisher:
    """A publisher on a guarded topic that is not one of the latched trusted endpoints.

    Attributes
    ----------
    topic : str
        The guarded topic.
    node : str
        Fully qualified name of the node it claims to belong to (or one of :data:`UNIDENTIFIED_NODES`).
    gid : str
        Its endpoint GID, hex.
    reason : Reason
        Why it is foreign.
    """

    topic: str
    node: str
    gid: str
    reason: Reason

    def describe(self) -> str:
        """One line for logs, diagnostics and the report."""
        return f"{self.topic}: publisher of node {self.node} (gid {self.gid}): {self.reason.value}"


@dataclass(frozen=True)
class Latch:
    """The trusted endpoints found at the latch.

    Attributes
    ----------
    endpoints : frozenset of Endpoint
        One per trusted node present with exactly one endpoint on its topic.
    ambiguous : frozenset of (str, str)
        (topic, node) of trusted names with several endpoints at the latch: none of them is trusted.
    """

    endpoints: frozenset[Endpoint]
    ambiguous: frozenset[tuple[str, str]]


def latch_endpoints(trusted: Sequence[TrustedPublishers], present: Iterable[Endpoint]) -> tuple[Latch, tuple[ForeignPublisher, ...]]:
    """Latch the trusted endpoints among `present`; also return those that are foreign already.

    A trusted name with one endpoint on its topic is latched; with several, none is (an
    impostor is among them and the graph cannot tell which) and all are foreign.
    """
    allowed = {t.topic: set(t.nodes) for t in trusted}
    by_name: dict[tuple[str, str], list[Endpoint]] = {}
    for e in present:
        if e.topic in allowed and e.node in allowed[e.topic]:
            by_name.setdefault((e.topic, e.node), []).append(e)
    latched = frozenset(es[0] for es in by_name.values() if len(es) == 1)
    ambiguous = frozenset(key for key, es in by_name.items() if len(es) > 1)
    latch = Latch(latched, ambiguous)
    return latch, foreign_endpoints(trusted, latch, present)


def foreign_endpoints(trusted: Sequence[TrustedPublishers], latch: Latch, present: Iterable[Endpoint]) -> tuple[ForeignPublisher, ...]:
    """The publishers among `present` on guarded topics that are not latched trusted endpoints, sorted."""
    allowed = {t.topic: set(t.nodes) for t in trusted}
    present = [e for e in present if e.topic in allowed]
    alive = set(present) & latch.endpoints
    named = {(e.topic, e.node) for e in alive}
    foreign = []
    for e in present:
        if e in latch.endpoints:
            continue
        if e.node not in allowed[e.topic]:
            reason = Reason.UNTRUSTED_NODE
        elif (e.topic, e.node) in latch.ambiguous or (e.topic, e.node) in named:
            reason = Reason.SECOND_ENDPOINT
        else:
            reason = Reason.APPEARED_AFTER_LATCH
        foreign.append(ForeignPublisher(e.topic, e.node, e.gid, reason))
    return tuple(sorted(foreign, key=lambda f: (f.topic, f.node, f.gid)))


def publishers(node: Node, topics: Iterable[str]) -> tuple[Endpoint, ...]:
    """Every publisher the graph of rclpy `node` knows on `topics` (fully qualified names)."""
    found = []
    for topic in topics:
        for info in node.get_publishers_info_by_topic(topic):
            namespace = info.node_namespace.rstrip("/")
            found.append(Endpoint(topic, f"{namespace}/{info.node_name}", bytes(info.endpoint_gid).hex()))
    return tuple(found)


def publisher_counts(node: Node, topics: Sequence[str]) -> Callable[[], tuple[int, ...]]:
    """A function returning the number of publishers the graph of rclpy `node` knows on each of `topics` (fully qualified).

    What ``node.count_publishers`` returns for each, for a fraction of its cost (1.5 against
    5.5 µs a topic here): the names are validated once, here, instead of being expanded and
    validated again on every call. Nodes ask before taking each input message.

    Raises
    ------
    GraphGuardError
        A name that is not fully qualified.
    """
    from rclpy.validate_full_topic_name import validate_full_topic_name

    names = tuple(topics)
    for name in names:
        if not name.startswith("/"):
            raise GraphGuardError(f"publisher counts: topic {name!r} is not fully qualified (starts with '/')")
        validate_full_topic_name(name)
    handle = node.handle

    def counts() -> tuple[int, ...]:
        with handle:
            return tuple(handle.get_count_publishers(name) for name in names)

    return counts


class GraphGuard:
    """Latches the trusted publishers of `trusted` in the graph of rclpy `node`, then finds foreign ones.

    Parameters
    ----------
    node : rclpy.node.Node
        Any node of the graph (the one that reports).
    trusted : sequence of TrustedPublishers
        The guarded topics, one entry each.
    identify_timeout_s : float
        Wall time [s] :meth:`latch` waits for endpoints whose node is not known yet (see
        :data:`UNIDENTIFIED_NODES`): a node's endpoints can be discovered some milliseconds
        before the message that names their node. Bounds the latch when a plain DDS
        application (never named) publishes on a guarded topic.
    """

    def __init__(self, node: Node, trusted: Sequence[TrustedPublishers], *, identify_timeout_s: float = 2.0) -> None:
        topics = [t.topic for t in trusted]
        if len(set(topics)) != len(topics):
            raise GraphGuardError(f"graph guard: a topic is listed twice in {topics}")
        if identify_timeout_s < 0:
            raise GraphGuardError(f"graph guard: identify_timeout_s = {identify_timeout_s}: expected >= 0")
        self._node = node
        self._trusted = tuple(trusted)
        self._topics = tuple(topics)
        self._identify_timeout_s = identify_timeout_s
        self._latch: Latch | None = None
        self._seen: dict[tuple[str, str], ForeignPublisher] = {}
        self._counts: tuple[int, ...] = ()
        self._publisher_counts = publisher_counts(node, self._topics)
        self._last: tuple[ForeignPublisher, ...] = ()

    @property
    def latched(self) -> Latch | None:
        """The latch, once :meth:`latch` ran."""
        return self._latch

    @property
    def seen(self) -> tuple[ForeignPublisher, ...]:
        """Every foreign publisher found so far (latch and checks), once each, in order of discovery, named if it ever was (for the report)."""
        return tuple(self._seen.values())

    def latch(self) -> tuple[ForeignPublisher, ...]:
        """Record the trusted endpoints present now; return the publishers already foreign.

        Call it once every trusted publisher is matched and before t = 0. A trusted
        name absent now may not publish later. May wait up to `identify_timeout_s`
        for endpoints whose node is not named yet.

        Raises
        ------
        RuntimeError
            Latched already.
        """
        if self._latch is not None:
            raise RuntimeError("graph guard: latched already")
        deadline = time.monotonic() + self._identify_timeout_s
        present = publishers(self._node, self._topics)
        while any(e.node in UNIDENTIFIED_NODES for e in present) and time.monotonic() < deadline:
            time.sleep(0.01)  # rmw's own thread names them; nothing to spin
            present = publishers(self._node, self._topics)
        self._counts = self._publisher_counts()
        self._latch, foreign = latch_endpoints(self._trusted, present)
        self._last = self._remember(foreign)
        return self._last

    def check(self) -> tuple[ForeignPublisher, ...]:
        """The foreign publishers on the guarded topics now (empty when the graph is the latched one).

        Raises
        ------
        RuntimeError
            Not latched yet.
        """
        if self._latch is None:
            raise RuntimeError("graph guard: check() before latch()")
        self._counts = self._publisher_counts()
        self._last = self._remember(foreign_endpoints(self._trusted, self._latch, publishers(self._node, self._topics)))
        return self._last

    def poll(self) -> tuple[ForeignPublisher, ...]:
        """:meth:`check` if the number of publishers on a guarded topic changed since the last look, else its last result.

        Misses a publisher that leaves while another joins between two looks: call
        :meth:`check` now and then too.

        Raises
        ------
        RuntimeError
            Not latched yet.
        """
        if self._latch is None:
            raise RuntimeError("graph guard: poll() before latch()")
        if self._publisher_counts() != self._counts:
            return self.check()
        return self._last

    def _remember(self, foreign: tuple[ForeignPublisher, ...]) -> tuple[ForeignPublisher, ...]:
        for f in foreign:
            known = self._seen.get((f.topic, f.gid))
            if known is None or (known.node in UNIDENTIFIED_NODES and f.node not in UNIDENTIFIED_NODES):
                self._seen[(f.topic, f.gid)] = f  # first sight, or its node's name came since
        return foreign


def trusted_publishers(entries: Iterable[str], where: str) -> tuple[TrustedPublishers, ...]:
    """The table of a node parameter: ``"TOPIC=/node,/node"`` per guarded topic ("" entries skipped).

    Raises
    ------
    GraphGuardError
        An entry not of that form, naming `where`.
    """
    out = []
    for entry in entries:
        if not entry:
            continue
        topic, sep, nodes = entry.partition("=")
        if not sep or not nodes:
            raise GraphGuardError(f"{where}: {entry!r}: expected 'TOPIC=/node[,/node...]'")
        out.append(TrustedPublishers(topic, tuple(n for n in nodes.split(",") if n)))
    return tuple(out)
