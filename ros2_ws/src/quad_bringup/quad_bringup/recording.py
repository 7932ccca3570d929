"""Bag recording core (no ROS): rosbag2 Jazzy bags, committed as they grow, recoverable after a hard kill.

:class:`BagRecorder` writes serialized CDR messages to a rosbag2 bag as ROS 2
Jazzy writes it (``metadata.yaml`` version 9, one connection per topic with its
type, message definition, RIHS01 type hash and offered QoS): MCAP by default,
sqlite3 on request. :func:`recover_bag` rebuilds a complete bag from what a
killed recorder left on disk. ``quad recover BAG`` (``python -m
quad_bringup.recording BAG``) runs it.

Storage
-------
MCAP files are written with the ``mcap`` package (foxglove's reference Python
writer): ``ros2`` profile, ``ros2msg`` schemas, ``cdr`` channels whose metadata
carry ``offered_qos_profiles`` and ``topic_type_hash`` (as rosbag2's MCAP plugin
writes them), chunks compressed with zstd (default), lz4 or not at all, and
every CRC on: each chunk's (of its uncompressed records), the data section's
(in the Data End record) and the summary's (in the footer). A ``rosbag2``
metadata record holds the bag's metadata, as rosbag2 writes it. sqlite3 bags
(rosbag2 schema 4, with message definitions) are written through Python's own
``sqlite3`` module and are not compressed.

Durability
----------
Messages are buffered in memory until a *commit*: :meth:`BagRecorder.flush`
ends the MCAP chunk and hands it to the kernel (``mcap.writer.Writer.flush``:
write + flush, no fsync), or commits the sqlite3 transaction, and rewrites
``metadata.yaml`` (atomically, marked ``custom_data: {quadft_recording:
in_progress}``). A commit also happens by itself once ``flush_bytes`` of
messages are pending, which bounds the chunk (and the memory it takes) and
keeps sqlite3 transactions under SQLite's default 2 MB page cache (beyond which
SQLite writes uncommitted pages into the file).

A hard kill (SIGKILL, OOM) therefore loses the messages written since the last
commit: less than ``flush_bytes`` of them, and no more than one flush period of
the caller's (the recorder node flushes every ``flush_period_s`` wall seconds),
plus whatever the process had received but not yet written. What it leaves behind:

- sqlite3: a bag readable in place (its ``metadata.yaml`` counts may lag the
  data by one flush period; the messages are exact). Killed in the middle of a
  commit, the database has a hot journal that only a writing SQLite connection
  rolls back; :func:`recover_bag` does that.
- MCAP: complete chunks but no summary and no footer, which readers refuse;
  :func:`recover_bag` reads the complete chunks (checking their CRCs) and
  writes a fresh, indexed bag.

Nothing here calls fsync (sqlite3 runs with ``synchronous = OFF``, its journal
on disk): the committed data survive the recorder's death, not an OS crash or a
power loss.

Signals
-------
:meth:`BagRecorder.close` holds SIGINT and SIGTERM while it writes the summary,
the footer and the final ``metadata.yaml`` (:func:`signals_held`): a signal
then is delivered once the bag is complete, so it can never leave a bag
half-closed (a KeyboardInterrupt raised inside the close did, twice in nine
loaded runs).

Memory
------
What stays in memory as a bag grows: the current chunk (at most
``flush_bytes``), and one index entry per chunk for the summary (a few hundred
bytes per chunk, i.e. per commit); nothing per message.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import sqlite3
import struct
import sys
import tempfile
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from importlib.metadata import version
from pathlib import Path
from typing import NamedTuple, Protocol

import yaml
import zstandard
from mcap.exceptions import InvalidMagic, McapError
from mcap.records import Channel, DataEnd, Footer, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rosbags.interfaces import Qos
from rosbags.rosbag2 import Reader

from quad_msgs_py.bag import BAG_READ_ERRORS, jazzy_typestore, offered_qos
from quad_msgs_py.cdr import peek_stamp_ns
from quad_msgs_py.topics import ALL_TOPICS, Topic

STORAGES = ("mcap", "sqlite3")
SUFFIXES = {"mcap": ".mcap", "sqlite3": ".db3"}
COMPRESSIONS = ("zstd", "lz4", "none")
#: Chunk compression when none is asked for: zstd for MCAP; sqlite3 bags are not compressed.
DEFAULT_COMPRESSION = {"mcap": "zstd", "sqlite3": "none"}
STATE_KEY = "quadft_recording"  # custom_data key: in_progress | complete | recovered
DEFAULT_FLUSH_BYTES = 512 * 1024
#: Data-file size at which the recorder starts the bag's next file [bytes]: ~1000 zstd chunks of 0.5 s
#: (~3 MiB of index in memory), ~20 simulated minutes of a flight's topics; a 125 s flight is one file.
DEFAULT_MAX_FILE_BYTES = 256 * 1024 * 1024
METADATA_VERSION = 9  # rosbag2 Jazzy
ROS_DISTRO = "jazzy"
_RECORD_OVERHEAD = 31  # bytes of an MCAP message record besides the message: opcode, length, ids, two times
_NO_AUTOMATIC_CHUNKS = 2**62  # the mcap writer's chunk size: chunks end on our commits only
_MCAP_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
_BAG_FILES = ("metadata.yaml", "metadata.yaml.tmp", "*.mcap", "*.db3", "*.db3-journal")
_HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class RecorderError(ValueError):
    """The bag cannot be written or recovered (exists, bad storage, unwritable or unreadable path)."""


def stamp_ns_of(raw: bytes) -> int:
    """Simulated time [ns] of a serialized contract message (its leading ``builtin_interfaces/Time``)."""
    stamp = peek_stamp_ns(raw)
    if stamp is None:
        raise RecorderError(f"message of {len(raw)} bytes is not little-endian CDR with a leading stamp")
    return stamp


@contextmanager
def signals_held() -> Iterator[list[int]]:
    """Hold SIGINT and SIGTERM for the duration of the block, then deliver them.

    Yields the list of the signals held so far. On leaving, the handlers that
    were in place are put back (at the Python level: a C-level handler installed
    behind Python's back, such as rclpy's, is replaced by the Python handler it
    chains to) and each held signal is raised once, in order, so the program
    sees it after the block: a KeyboardInterrupt, a launcher's stop request.
    Off the main thread nothing is held: Python runs its signal handlers in the
    main thread only, so none raises inside the block there (a signal left to
    its default action, SIGTERM without a handler, still ends the process).
    """
    held: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield held
        return
    previous = {s: signal.signal(s, lambda signum, _frame: held.append(signum)) for s in _HELD_SIGNALS}
    try:
        yield held
    finally:
        for s, handler in previous.items():
            signal.signal(s, signal.SIG_DFL if handler is None else handler)
        for s in dict.fromkeys(held):
            signal.raise_signal(s)


# -- what a bag holds per topic --------------------------------------------------------


@dataclass(frozen=True)
class Connection:
    """One topic of a bag as rosbag2 describes it.

    Attributes
    ----------
    topic : str
        Topic name.
    msgtype : str
        ROS 2 interface name, e.g. ``nav_msgs/msg/Odometry``.
    msgdef : str
        Its message definition with every dependency (``ros2msg`` text).
    digest : str
        RIHS01 type description hash.
    qos : str
        Offered QoS profiles, as rosbag2 Jazzy serialises them (metadata version 9: a YAML list).
    """

    topic: str
    msgtype: str
    msgdef: str
    digest: str
    qos: str

    @classmethod
    def of(cls, topic: Topic) -> Connection:
        """The connection of `topic` (a type of the Jazzy type store), its QoS as offered."""
        store = jazzy_typestore()
        msgdef, _ = store.generate_msgdef(topic.type_name, ros_version=2)
        return cls(topic.name, topic.type_name, msgdef, store.hash_rihs01(topic.type_name), _qos_yaml([offered_qos(topic)]))


def _qos_yaml(profiles: Sequence[Qos]) -> str:
    """QoS profiles as rosbag2 Jazzy writes ``offered_qos_profiles`` (metadata version 9: a YAML list, enum names)."""
    duration = lambda t: {"sec": t.sec, "nsec": t.nsec}  # noqa: E731
    listed = [
        {
            "history": q.history.name.lower(),
            "depth": q.depth,
            "reliability": q.reliability.name.lower(),
            "durability": q.durability.name.lower(),
            "deadline": duration(q.deadline),
            "lifespan": duration(q.lifespan),
            "liveliness": q.liveliness.name.lower(),
            "liveliness_lease_duration": duration(q.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": q.avoid_ros_namespace_conventions,
        }
        for q in profiles
    ]
    return yaml.dump(listed, Dumper=_Dumper, sort_keys=False).strip()


_Dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


# -- the two storage files -------------------------------------------------------------


class _StorageFile(Protocol):
    """The data file of a bag: connections, messages, commits, close."""

    path: Path

    def add(self, connection: Connection) -> int: ...
    def write(self, cid: int, stamp_ns: int, raw: bytes) -> None: ...
    def commit(self) -> None: ...
    def close(self, metadata: str) -> None: ...
    def abort(self) -> None: ...


class _McapFile:
    """An MCAP file (ros2 profile) written with the ``mcap`` package; chunks end on :meth:`commit` only."""

    def __init__(self, path: Path, compression: str) -> None:
        self.path = path
        self._file = path.open("xb")
        self._writer = McapWriter(
            self._file,
            chunk_size=_NO_AUTOMATIC_CHUNKS,
            compression=_MCAP_COMPRESSION[compression],
            enable_crcs=True,
            enable_data_crcs=True,
        )
        self._writer.start(profile="ros2", library=f"quadft recorder, mcap-python {version('mcap')}")
        self._schemas: dict[str, int] = {}

    def add(self, connection: Connection) -> int:
        schema = self._schemas.get(connection.msgtype)
        if schema is None:
            schema = self._schemas[connection.msgtype] = self._writer.register_schema(connection.msgtype, "ros2msg", connection.msgdef.encode())
        metadata = {"offered_qos_profiles": connection.qos, "topic_type_hash": connection.digest}
        return self._writer.register_channel(connection.topic, "cdr", schema, metadata)

    def write(self, cid: int, stamp_ns: int, raw: bytes) -> None:
        self._writer.add_message(cid, log_time=stamp_ns, data=raw, publish_time=stamp_ns)

    def commit(self) -> None:
        self._writer.flush()  # ends the chunk, writes it and its message indexes, flushes the file

    def close(self, metadata: str) -> None:
        self._writer.flush()
        self._writer.add_metadata("rosbag2", {"serialized_metadata": metadata})
        self._writer.finish()
        self._file.close()

    def abort(self) -> None:
        self._file.close()


class _Sqlite3File:
    """A rosbag2 sqlite3 database (schema version 4, with message definitions), one transaction per commit."""

    _SCHEMA = """
    CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
    CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);
    CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, serialization_format TEXT NOT NULL,
                        offered_qos_profiles TEXT NOT NULL, type_description_hash TEXT NOT NULL);
    CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, encoding TEXT NOT NULL,
                                     encoded_message_definition TEXT NOT NULL, type_description_hash TEXT NOT NULL);
    CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB NOT NULL);
    CREATE INDEX timestamp_idx ON messages (timestamp ASC);
    """

    def __init__(self, path: Path, compression: str) -> None:
        self.path = path
        self._conn = sqlite3.connect(path)
        # Commits hand the pages to the kernel without fsync, as MCAP chunks are: that
        # survives the death of the process (the journal is written before the pages),
        # not an OS crash. SQLite's default (FULL) would fsync twice per commit.
        self._conn.execute("PRAGMA synchronous = OFF")
        self._conn.executescript(self._SCHEMA)
        self._conn.execute("INSERT INTO schema (schema_version, ros_distro) VALUES (4, ?)", (ROS_DISTRO,))
        self._types: set[str] = set()
        self._topics = 0

    def add(self, connection: Connection) -> int:
        if connection.msgtype not in self._types:
            self._types.add(connection.msgtype)
            self._conn.execute(
                "INSERT INTO message_definitions (topic_type, encoding, encoded_message_definition, type_description_hash) VALUES (?, 'ros2msg', ?, ?)",
                (connection.msgtype, connection.msgdef, connection.digest),
            )
        self._topics += 1
        self._conn.execute(
            "INSERT INTO topics VALUES (?, ?, ?, 'cdr', ?, ?)",
            (self._topics, connection.topic, connection.msgtype, connection.qos, connection.digest),
        )
        return self._topics

    def write(self, cid: int, stamp_ns: int, raw: bytes) -> None:
        self._conn.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", (cid, stamp_ns, raw))

    def commit(self) -> None:
        self._conn.commit()

    def close(self, metadata: str) -> None:
        self._conn.execute("INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?)", (METADATA_VERSION, metadata))
        self._conn.commit()
        self._conn.close()

    def abort(self) -> None:
        self._conn.close()


def _compression_for(path: Path, storage: str, compression: str | None) -> str:
    """The compression to write `storage` with (None: its default); a RecorderError for what does not fit."""
    if storage not in STORAGES:
        raise RecorderError(f"{path}: storage {storage!r}: expected one of {list(STORAGES)}")
    chosen = DEFAULT_COMPRESSION[storage] if compression is None else compression
    if chosen not in COMPRESSIONS:
        raise RecorderError(f"{path}: compression {chosen!r}: expected one of {list(COMPRESSIONS)}")
    if storage == "sqlite3" and chosen != "none":
        raise RecorderError(f"{path}: compression {chosen!r}: sqlite3 bags are stored uncompressed (use 'none', or storage mcap)")
    return chosen


def _remove_bag(path: Path) -> None:
    """Delete the bag directory `path`, refusing anything that holds more than bag files."""
    if not path.is_dir():
        raise RecorderError(f"{path}: a file, not a bag directory; refusing to delete it")
    bag_files = {f for pattern in _BAG_FILES for f in path.glob(pattern)}
    others = sorted(f.name for f in path.iterdir() if f not in bag_files)
    if others:
        raise RecorderError(f"{path}: not a bag directory (holds {others[:5]}); refusing to delete it")
    shutil.rmtree(path)


def _prepare_target(path: Path, overwrite: bool) -> None:
    """Make room for a new bag at `path`: refuse an existing one unless `overwrite`."""
    if path.exists():
        if not overwrite:
            raise RecorderError(f"{path}: a bag already exists there (set overwrite to replace it)")
        _remove_bag(path)


# -- a bag being written ---------------------------------------------------------------


@dataclass
class _FileSpan:
    """A data file of a bag: its name, message count and time span [ns]."""

    name: str
    count: int = 0
    start_ns: int = 2**63 - 1  # as rosbag2 has them for a file without messages
    end_ns: int = 0

    def info(self) -> dict:
        return {
            "path": self.name,
            "starting_time": {"nanoseconds_since_epoch": self.start_ns},
            "duration": {"nanoseconds": max(0, self.end_ns - self.start_ns)},
            "message_count": self.count,
        }


class _BagWriter:
    """A bag being written: its directory, data files, connections, counts and time span, and ``metadata.yaml``.

    With `max_file_bytes` > 0 the bag is split (as rosbag2's ``--max-bag-size``): after a
    commit that leaves the current data file at that size or more, the file is finished
    (summary and footer) and the next one begins (``<bag>_1.mcap``, ``<bag>_2.mcap``, ...,
    every connection registered again). A finished file's index is dropped with it, so the
    writer's memory is bounded by one file's chunks however long the recording.
    """

    def __init__(self, path: Path, storage: str, compression: str, *, max_file_bytes: int = 0) -> None:
        self.path, self.storage, self.compression, self.max_file_bytes = path, storage, compression, max_file_bytes
        try:
            path.mkdir(parents=True)
        except OSError as exc:
            raise RecorderError(f"{path}: cannot create the bag: {exc}") from None
        self.connections: list[Connection] = []
        self.counts: list[int] = []
        self._qos: list[list] = []
        self._spans: list[_FileSpan] = []
        self.file = self._new_file()
        self._ids: list[int] = []

    def _new_file(self) -> _StorageFile:
        n = len(self._spans)
        data = self.path / f"{self.path.name}{f'_{n}' if n else ''}{SUFFIXES[self.storage]}"
        try:
            file: _StorageFile = _McapFile(data, self.compression) if self.storage == "mcap" else _Sqlite3File(data, self.compression)
        except (OSError, sqlite3.Error) as exc:
            raise RecorderError(f"{self.path}: cannot create the bag: {exc}") from None
        self._spans.append(_FileSpan(data.name))
        return file

    def add(self, connection: Connection) -> int:
        """Add a connection; returns its index for :meth:`write`."""
        self._ids.append(self.file.add(connection))
        self.connections.append(connection)
        self.counts.append(0)
        self._qos.append(yaml.load(connection.qos, Loader=_Loader) or [])
        return len(self.connections) - 1

    def write(self, index: int, stamp_ns: int, raw: bytes) -> None:
        self.file.write(self._ids[index], stamp_ns, raw)
        self.counts[index] += 1
        span = self._spans[-1]
        span.count += 1
        if stamp_ns < span.start_ns:
            span.start_ns = stamp_ns
        if stamp_ns > span.end_ns:
            span.end_ns = stamp_ns

    def commit(self) -> None:
        """Commit the pending messages; then start the next file if this one has reached `max_file_bytes`."""
        self.file.commit()
        if self.max_file_bytes and self.file.path.stat().st_size >= self.max_file_bytes:
            self.file.close(yaml.dump(self.info("in_progress"), Dumper=_Dumper, sort_keys=False))
            self.file = self._new_file()
            self._ids = [self.file.add(c) for c in self.connections]

    def info(self, state: str) -> dict:
        """The ``rosbag2_bagfile_information`` of the bag so far (what ``ros2 bag info`` reads)."""
        count = sum(self.counts)
        start = min(span.start_ns for span in self._spans)
        end = max(span.end_ns for span in self._spans)
        return {
            "version": METADATA_VERSION,
            "storage_identifier": self.storage,
            "relative_file_paths": [span.name for span in self._spans],
            "duration": {"nanoseconds": max(0, end - start)},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": c.topic,
                        "type": c.msgtype,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": qos,
                        "type_description_hash": c.digest,
                    },
                    "message_count": n,
                }
                for c, qos, n in zip(self.connections, self._qos, self.counts)
            ],
            "compression_format": "",  # MCAP chunk compression is the storage's own, not rosbag2's file/message mode
            "compression_mode": "",
            "files": [span.info() for span in self._spans],
            "custom_data": {STATE_KEY: state},
            "ros_distro": ROS_DISTRO,
        }

    def write_metadata(self, state: str, info: dict | None = None) -> None:
        """Rewrite ``metadata.yaml`` atomically (with `info`, else the bag's :meth:`info` now)."""
        text = yaml.dump({"rosbag2_bagfile_information": info or self.info(state)}, Dumper=_Dumper, sort_keys=False)
        tmp = self.path / "metadata.yaml.tmp"
        tmp.write_text(text, "utf8")
        os.replace(tmp, self.path / "metadata.yaml")

    def close(self, state: str) -> None:
        """Finish the current data file (summary and footer, the bag's metadata in it too), then ``metadata.yaml``."""
        info = self.info(state)
        self.file.close(yaml.dump(info, Dumper=_Dumper, sort_keys=False))
        self.write_metadata(state, info)


class BagRecorder:
    """Writes raw CDR messages of known topics to a rosbag2 bag, committing as it goes.

    Parameters
    ----------
    path : path-like
        Bag directory to create.
    storage : str
        ``"mcap"`` (default) or ``"sqlite3"``.
    overwrite : bool
        Replace an existing bag instead of refusing (only a directory holding
        nothing but bag files is ever deleted).
    topics : sequence of quad_msgs_py.topics.Topic
        Topics to record (default: the whole contract); their types must be in
        the Jazzy type store.
    flush_bytes : int
        Commit once this many bytes of messages (with their MCAP record
        headers) are pending [bytes].
    compression : str, optional
        MCAP chunk compression: ``"zstd"``, ``"lz4"`` or ``"none"`` (default:
        :data:`DEFAULT_COMPRESSION` of the storage; sqlite3 takes ``"none"`` only).
    max_file_bytes : int
        Split the bag into data files of about this size [bytes] (0: one file); keeps the
        writer's memory bounded over any length of recording (see :class:`_BagWriter`).

    Attributes
    ----------
    counts : dict of str to int
        Messages written per topic.
    pending : int
        Messages written since the last commit (what a hard kill would lose now).
    held_signals : tuple of int
        SIGINT / SIGTERM that arrived during :meth:`close` (held, then delivered).
    """

    def __init__(
        self,
        path: str | Path,
        storage: str = "mcap",
        overwrite: bool = False,
        *,
        topics: Sequence[Topic] = ALL_TOPICS,
        flush_bytes: int = DEFAULT_FLUSH_BYTES,
        compression: str | None = None,
        max_file_bytes: int = 0,
    ) -> None:
        self.path = Path(path)
        self.storage = storage
        self.compression = _compression_for(self.path, storage, compression)
        store = jazzy_typestore()
        unknown = sorted(t.type_name for t in topics if t.type_name not in store.fielddefs)
        if unknown:
            raise RecorderError(f"{self.path}: message types {unknown} are not in the ROS 2 Jazzy type store")
        if flush_bytes <= 0:
            raise RecorderError(f"{self.path}: flush_bytes = {flush_bytes}: expected > 0")
        if max_file_bytes < 0:
            raise RecorderError(f"{self.path}: max_file_bytes = {max_file_bytes}: expected >= 0 (0: one file)")
        _prepare_target(self.path, overwrite)
        self._bag = _BagWriter(self.path, storage, self.compression, max_file_bytes=max_file_bytes)
        self._index = {t.name: self._bag.add(Connection.of(t)) for t in topics}
        self.counts = {t.name: 0 for t in topics}
        self.flush_bytes = flush_bytes
        self.pending = 0
        self.held_signals: tuple[int, ...] = ()
        self._pending_bytes = 0
        self._unlisted = 0  # messages not yet counted in metadata.yaml
        self._open = True
        self._commit()
        self._bag.write_metadata("in_progress")

    def write(self, topic: str, raw: bytes, stamp_ns: int | None = None) -> int:
        """Append one serialized message of `topic`; returns its bag time [ns].

        Parameters
        ----------
        topic : str
            One of the recorded topics.
        raw : bytes
            The CDR message as received.
        stamp_ns : int, optional
            Bag time [ns]; by default the message's own leading stamp (simulated time).
        """
        stamp = stamp_ns_of(raw) if stamp_ns is None else stamp_ns
        self._bag.write(self._index[topic], stamp, raw)
        self.counts[topic] += 1
        self.pending += 1
        self._unlisted += 1
        self._pending_bytes += len(raw) + _RECORD_OVERHEAD
        if self._pending_bytes >= self.flush_bytes:
            self._commit()
        return stamp

    def flush(self) -> None:
        """Commit the pending messages and rewrite ``metadata.yaml``; a no-op when nothing is new."""
        if self._open and self._unlisted:
            self._commit()
            self._bag.write_metadata("in_progress")
            self._unlisted = 0

    def close(self) -> None:
        """Finish the bag (index, summary, final ``metadata.yaml``); idempotent.

        SIGINT and SIGTERM arriving meanwhile are held until the bag is complete
        (:func:`signals_held`), and listed in :attr:`held_signals`.
        """
        if not self._open:
            return
        with signals_held() as held:
            try:
                self._bag.close("complete")
            finally:
                self._open = False
                self.pending = 0
                self.held_signals = tuple(held)

    def _commit(self) -> None:
        self._bag.commit()
        self.pending = 0
        self._pending_bytes = 0


# -- recovery -------------------------------------------------------------------------


def recover_bag(path: str | Path, output: str | Path | None = None, overwrite: bool = False) -> Path:
    """Rebuild a complete bag from one whose recorder was killed (or from any bag of ours).

    Every message that reached the disk intact is copied, in order, to a fresh
    bag of the same storage with a proper index and ``metadata.yaml``
    (``custom_data: {quadft_recording: recovered}``): for MCAP the complete
    chunks whose CRC holds (a chunk cut short or damaged ends the data; the
    copy is zstd-compressed), for sqlite3 the committed transactions (a hot
    journal is rolled back on a copy). The input is never modified.

    Parameters
    ----------
    path : path-like
        The damaged bag directory.
    output : path-like, optional
        Where to write the recovered bag (default: ``<path>_recovered`` beside it).
    overwrite : bool
        Replace an existing bag at `output`.

    Returns
    -------
    pathlib.Path
        The recovered bag.

    Raises
    ------
    RecorderError
        `path` is not a bag this module can read, or `output` exists.
    """
    src = Path(path)
    out = Path(output) if output is not None else src.with_name(f"{src.name}_recovered")
    if out.resolve() == src.resolve():
        raise RecorderError(f"{src}: cannot recover a bag onto itself; choose another output")
    storage, data_files, hashes = _inspect(src)
    _prepare_target(out, overwrite)
    bag, closed = None, False
    try:
        bag = _BagWriter(out, storage, DEFAULT_COMPRESSION[storage])
        topics: dict[tuple[str, str], int] = {}  # (topic, type) -> connection in the recovered bag, across the files
        for data_file in data_files:
            with tempfile.TemporaryDirectory(prefix="quadft-recover-") as scratch:
                items = _salvage_mcap(data_file) if storage == "mcap" else _salvage_sqlite3(data_file, Path(scratch))
                index: dict[int, int] = {}  # connection id in this file -> the recovered bag's
                for item in items:
                    if isinstance(item, _Found):
                        key = (item.connection.topic, item.connection.msgtype)
                        if key not in topics:
                            topics[key] = bag.add(_with_hash(item.connection, hashes))
                        index[item.cid] = topics[key]
                    elif item[0] in index:  # a message of a known channel
                        bag.write(index[item[0]], item[1], item[2])
        bag.close("recovered")
        closed = True
        _check_readable(out)
    except BaseException as exc:
        if bag is not None and not closed:
            bag.file.abort()
        shutil.rmtree(out, ignore_errors=True)
        if isinstance(exc, (OSError, UnicodeError, ValueError, struct.error, yaml.YAMLError)) and not isinstance(exc, RecorderError):
            raise RecorderError(f"{src}: cannot recover: {' '.join(str(exc).split())}") from None
        raise
    return out


def _check_readable(out: Path) -> None:
    """Refuse a rebuilt bag that rosbags cannot open (e.g. a channel's damaged QoS text made its metadata unreadable)."""
    try:
        with Reader(out) as reader:
            reader.message_count  # noqa: B018 (opening is the check)
    except BAG_READ_ERRORS as exc:  # rosbags' ReaderError among them
        raise RecorderError(f"{out}: the rebuilt bag does not read back ({' '.join(str(exc).split())}); the damage is in its channel records") from None


def _inspect(src: Path) -> tuple[str, list[Path], dict[tuple[str, str], str]]:
    """Storage id, data files (in recording order) and type hashes by (topic, type) of the bag at `src`."""
    meta = {}
    try:
        meta = yaml.safe_load((src / "metadata.yaml").read_text(encoding="utf-8"))["rosbag2_bagfile_information"]
    except (FileNotFoundError, NotADirectoryError):
        pass  # no metadata.yaml (not written by this module, or no directory at all): go by the files
    except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise RecorderError(f"{src / 'metadata.yaml'}: unreadable ({' '.join(str(exc).split())}); move it away to recover by the data file alone") from None
    if not isinstance(meta, dict):
        raise RecorderError(f"{src / 'metadata.yaml'}: not a rosbag2 metadata file; move it away to recover by the data file alone")
    storage = meta.get("storage_identifier")
    if storage is None:
        storage = next((s for s, suffix in SUFFIXES.items() if any(src.glob(f"*{suffix}"))), None)
    if storage not in SUFFIXES:
        raise RecorderError(f"{src}: no MCAP or sqlite3 bag found there (storage {storage!r})")
    listed = meta.get("relative_file_paths")
    if isinstance(listed, list) and listed and all(isinstance(name, str) and "/" not in name for name in listed):
        files = [src / name for name in listed if (src / name).exists()]  # a killed recorder's next file may not exist yet
    else:
        files = sorted(src.glob(f"*{SUFFIXES[storage]}"), key=_file_order)
    if not files:
        raise RecorderError(f"{src}: no {SUFFIXES[storage]} file found there")
    for file in files:
        if not file.is_file():
            raise RecorderError(f"{file}: not a file (Is a directory?)" if file.is_dir() else f"{file}: not a regular file")
    hashes = {
        (t["topic_metadata"]["name"], t["topic_metadata"]["type"]): t["topic_metadata"].get("type_description_hash", "")
        for t in meta.get("topics_with_message_count", [])
    }
    return storage, files, hashes


def _file_order(path: Path) -> tuple[int, str]:
    """``bag.mcap``, ``bag_1.mcap``, ``bag_2.mcap``, ... in the order the recorder wrote them."""
    stem = path.stem
    head, _, number = stem.rpartition("_")
    return (int(number), stem) if head and number.isdigit() else (0, stem)


def _with_hash(connection: Connection, hashes: dict[tuple[str, str], str]) -> Connection:
    """`connection` with a type hash: its own, else ``metadata.yaml``'s, else the Jazzy type store's."""
    if connection.digest:
        return connection
    digest = hashes.get((connection.topic, connection.msgtype), "")
    if not digest:
        store = jazzy_typestore()
        if connection.msgtype not in store.fielddefs:
            raise RecorderError(f"no type hash for {connection.topic} ({connection.msgtype}), not a Jazzy type")
        digest = store.hash_rihs01(connection.msgtype)
    return replace(connection, digest=digest)


class _Found(NamedTuple):
    """A connection found in a damaged bag (`cid`: its id there)."""

    cid: int
    connection: Connection


#: Connections and messages (connection id, stamp [ns], data) of a damaged bag, in file order.
_Salvage = Iterator["_Found | tuple[int, int, bytes]"]


def _salvage_sqlite3(db3: Path, scratch: Path) -> _Salvage:
    """The connections, then the committed messages in the order they were written, of a rosbag2 sqlite3 file."""
    copy = scratch / db3.name
    shutil.copyfile(db3, copy)
    journal = db3.with_name(db3.name + "-journal")
    if journal.exists():
        shutil.copyfile(journal, copy.with_name(copy.name + "-journal"))
    try:
        conn = sqlite3.connect(copy)  # a writing connection rolls a hot journal back on its first read
        try:
            definitions = dict(conn.execute("SELECT topic_type, encoded_message_definition FROM message_definitions"))
            found = [
                _Found(cid, Connection(name, msgtype, definitions.get(msgtype, ""), digest, qos))
                for cid, name, msgtype, qos, digest in conn.execute(
                    "SELECT id, name, type, offered_qos_profiles, type_description_hash FROM topics ORDER BY id"
                )
            ]
            yield from found
            yield from conn.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY id")
        finally:
            conn.close()
    except sqlite3.Error as exc:
        raise RecorderError(f"{db3}: not a readable sqlite3 bag: {exc}") from None


#: What reading an MCAP file raises where it was cut short or damaged: the mcap reader's own
#: errors, the decompressors' (lz4 raises RuntimeError) and a record's fields read past its end.
_MCAP_DAMAGE = (McapError, zstandard.ZstdError, RuntimeError, EOFError, ValueError, KeyError, OverflowError, struct.error)


def _salvage_mcap(path: Path) -> _Salvage:
    """The channels and the messages of the complete, CRC-checked records of an MCAP file, in file order."""
    schemas: dict[int, Schema] = {}
    with path.open("rb") as f:
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, (DataEnd, Footer)):
                    return  # the summary repeats what came before
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel) and record.schema_id in schemas:
                    schema = schemas[record.schema_id]
                    yield _Found(
                        record.id,
                        Connection(
                            record.topic,
                            schema.name,
                            schema.data.decode(),
                            record.metadata.get("topic_type_hash", ""),
                            record.metadata.get("offered_qos_profiles", "[]"),
                        ),
                    )
                elif isinstance(record, Message):
                    yield record.channel_id, record.log_time, record.data
        except InvalidMagic:
            raise RecorderError(f"{path}: not an MCAP file (bad magic)") from None
        except _MCAP_DAMAGE:
            return  # a record cut short or damaged by the kill: the data end here


def main(argv: list[str] | None = None) -> int:
    """``quad recover BAG [--output OUT] [--overwrite]`` (or ``python -m quad_bringup.recording``): recover a killed recorder's bag."""
    parser = argparse.ArgumentParser(prog="quad recover", description=recover_bag.__doc__.splitlines()[0])
    parser.add_argument("bag", type=Path, help="bag directory left by a killed recorder")
    parser.add_argument("--output", type=Path, help="recovered bag (default: <bag>_recovered)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing output bag")
    args = parser.parse_args(argv)
    try:
        out = recover_bag(args.bag, args.output, args.overwrite)
    except RecorderError as exc:
        print(f"quad recover: {exc}", file=sys.stderr)
        return 2
    with Reader(out) as reader:
        count, topics_found = reader.message_count, len(reader.connections)
    print(f"{out}: {count} messages on {topics_found} topics")
    if count == 0:
        print(f"quad recover: {args.bag}: no complete message could be salvaged ({out} is an empty bag)", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
