"""Bag recording core (no ROS): rosbag2 bags through rosbags, flushed as they grow, recoverable after a hard kill.

:class:`BagRecorder` writes serialized CDR messages to a rosbag2 bag (metadata
version 9, as ROS 2 Jazzy writes it; MCAP by default, sqlite3 on request) with
one connection per topic, its type, message definition, type hash and offered
QoS. :func:`recover_bag` rebuilds a complete bag from what a killed recorder
left on disk. ``quad recover BAG`` (``python -m quad_bringup.recording BAG``) runs it.

Durability
----------
rosbags' writers keep data in memory until ``close``: the MCAP writer holds the
current chunk (up to 1 MiB) in memory and writes the summary, the footer and
``metadata.yaml`` only on close; the sqlite3 writer keeps one transaction open
for the whole bag. So :meth:`BagRecorder.flush` *commits*: it ends the MCAP
chunk and hands it to the kernel (write + flush, no fsync), or commits the
sqlite3 transaction, and rewrites ``metadata.yaml`` (atomically, marked
``custom_data: {quadft_recording: in_progress}``). A commit also happens by
itself once ``flush_bytes`` of messages are pending, which keeps MCAP chunks
under rosbags' own 1 MiB limit and sqlite3 transactions under SQLite's default
2 MB page cache (beyond which SQLite writes uncommitted pages into the file).

A hard kill (SIGKILL, OOM) therefore loses the messages written since the last
commit: less than ``flush_bytes`` of them, and no more than one flush period of
the caller's (the recorder node flushes every ``flush_period_s`` wall seconds),
plus whatever the process had received but not yet written. What it leaves behind:

- sqlite3: a bag readable in place (its ``metadata.yaml`` counts may lag the
  data by one flush period; the messages are exact). Killed in the middle of a
  commit, the database has a hot journal that only a writing SQLite connection
  rolls back; :func:`recover_bag` does that.
- MCAP: complete chunks but no summary and no footer, which rosbags' reader
  refuses (it needs the footer); :func:`recover_bag` scans the complete
  chunks and writes a fresh, indexed bag.

Nothing here calls fsync (sqlite3 runs with ``synchronous = OFF``, its journal
on disk): the committed data survive the recorder's death, not an OS crash or a
power loss.

The commits reach into rosbags' storage writers (``McapWriter.chunk`` /
``close_chunk`` / ``bio``, ``Sqlite3Writer.conn``), which rosbags does not
expose otherwise; requirements pin rosbags 0.11.9.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sqlite3
import struct
import sys
import tempfile
from collections.abc import Iterator, Sequence
from io import BytesIO
from pathlib import Path
from typing import BinaryIO, NamedTuple

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos
from rosbags.rosbag2.storage_mcap import decompress

from quad_msgs_py.bag import jazzy_typestore, offered_qos
from quad_msgs_py.cdr import peek_stamp_ns
from quad_msgs_py.topics import ALL_TOPICS, Topic

STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
SUFFIXES = {"mcap": ".mcap", "sqlite3": ".db3"}
STATE_KEY = "quadft_recording"  # custom_data key: in_progress | complete | recovered
DEFAULT_FLUSH_BYTES = 512 * 1024
_RECORD_OVERHEAD = 31  # bytes of an MCAP message record besides the message: opcode, length, ids, two times
_BAG_FILES = ("metadata.yaml", "metadata.yaml.tmp", "*.mcap", "*.db3", "*.db3-journal")


class RecorderError(ValueError):
    """The bag cannot be written or recovered (exists, bad storage, unwritable or unreadable path)."""


def stamp_ns_of(raw: bytes) -> int:
    """Simulated time [ns] of a serialized contract message (its leading ``builtin_interfaces/Time``)."""
    stamp = peek_stamp_ns(raw)
    if stamp is None:
        raise RecorderError(f"message of {len(raw)} bytes is not little-endian CDR with a leading stamp")
    return stamp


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
    """Make room for a new bag at `path`: refuse an existing one unless `overwrite`; create the parent."""
    if path.exists():
        if not overwrite:
            raise RecorderError(f"{path}: a bag already exists there (set overwrite to replace it)")
        _remove_bag(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RecorderError(f"{path}: cannot create the bag: {exc}") from None


def _open_writer(path: Path, storage: str) -> Writer:
    writer = Writer(path, version=9, storage_plugin=STORAGES[storage])
    try:
        writer.open()
    except OSError as exc:
        raise RecorderError(f"{path}: cannot create the bag: {exc}") from None
    return writer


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

    Attributes
    ----------
    counts : dict of str to int
        Messages written per topic.
    pending : int
        Messages written since the last commit (what a hard kill would lose now).
    """

    def __init__(
        self,
        path: str | Path,
        storage: str = "mcap",
        overwrite: bool = False,
        *,
        topics: Sequence[Topic] = ALL_TOPICS,
        flush_bytes: int = DEFAULT_FLUSH_BYTES,
    ) -> None:
        self.path = Path(path)
        self.storage = storage
        if storage not in STORAGES:
            raise RecorderError(f"recorder storage {storage!r}: expected one of {sorted(STORAGES)}")
        store = jazzy_typestore()
        unknown = sorted(t.type_name for t in topics if t.type_name not in store.fielddefs)
        if unknown:
            raise RecorderError(f"{self.path}: message types {unknown} are not in the ROS 2 Jazzy type store")
        if flush_bytes <= 0:
            raise RecorderError(f"{self.path}: flush_bytes = {flush_bytes}: expected > 0")
        _prepare_target(self.path, overwrite)
        self._writer = _open_writer(self.path, storage)
        self._connections = {
            t.name: self._writer.add_connection(t.name, t.type_name, typestore=store, offered_qos_profiles=[offered_qos(t)])
            for t in topics
        }
        self.counts = {t.name: 0 for t in topics}
        self.flush_bytes = flush_bytes
        self.pending = 0
        self._pending_bytes = 0
        self._unlisted = 0  # messages not yet counted in metadata.yaml
        self._open = True
        self._commit()
        if storage == "sqlite3":
            # Commits hand the pages to the kernel without fsync, as MCAP chunks are: that
            # survives the death of the process (the journal is written before the pages),
            # not an OS crash. rosbags' default (FULL) would fsync twice per commit.
            self._writer.storage.conn.execute("PRAGMA synchronous = OFF")
        self._write_metadata("in_progress")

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
        self._writer.write(self._connections[topic], stamp, raw)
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
            self._write_metadata("in_progress")
            self._unlisted = 0

    def close(self) -> None:
        """Finish the bag (index, summary, final ``metadata.yaml``); idempotent."""
        if self._open:
            self._open = False
            self._writer.set_custom_data(STATE_KEY, "complete")
            self._writer.close()
            self.pending = 0

    def _commit(self) -> None:
        storage = self._writer.storage
        if self.storage == "mcap":
            if storage.chunk.msgs:  # the schemas and channels stay with the first messages
                storage.close_chunk()
            storage.bio.flush()
        else:
            storage.conn.commit()
        self.pending = 0
        self._pending_bytes = 0

    def _write_metadata(self, state: str) -> None:
        """``metadata.yaml`` as rosbags' ``Writer.close`` writes it, for the messages so far."""
        w = self._writer
        count = sum(w.counts.values())
        duration = max(0, w.max_timestamp - w.min_timestamp)
        name = w.storage.path.name
        info = {
            "version": w.version,
            "storage_identifier": self.storage,
            "relative_file_paths": [name],
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": w.min_timestamp},
            "message_count": count,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": c.topic,
                        "type": c.msgtype,
                        "serialization_format": c.ext.serialization_format,
                        "offered_qos_profiles": dump_qos_v9(c.ext.offered_qos_profiles),
                        "type_description_hash": c.digest,
                    },
                    "message_count": w.counts[c.id],
                }
                for c in w.connections
            ],
            "compression_format": "",
            "compression_mode": "",
            "files": [
                {
                    "path": name,
                    "starting_time": {"nanoseconds_since_epoch": w.min_timestamp},
                    "duration": {"nanoseconds": duration},
                    "message_count": count,
                }
            ],
            "custom_data": {STATE_KEY: state},
            "ros_distro": "rosbags",
        }
        tmp = self.path / "metadata.yaml.tmp"
        tmp.write_text(yaml.dump({"rosbag2_bagfile_information": info}, Dumper=_Dumper, sort_keys=False), "utf8")
        os.replace(tmp, self.path / "metadata.yaml")


_Dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


# -- recovery -------------------------------------------------------------------------


class _Channel(NamedTuple):
    """A topic found in a damaged bag (`cid`: its id there)."""

    cid: int
    topic: str
    msgtype: str
    msgdef: str
    qos: list[Qos]
    digest: str


def recover_bag(path: str | Path, output: str | Path | None = None, overwrite: bool = False) -> Path:
    """Rebuild a complete bag from one whose recorder was killed (or from any bag of ours).

    Every message that reached the disk intact is copied, in order, to a fresh
    bag of the same storage with a proper index and ``metadata.yaml``
    (``custom_data: {quadft_recording: recovered}``): for MCAP the complete
    chunks (a chunk cut short by the kill is dropped), for sqlite3 the committed
    transactions (a hot journal is rolled back on a copy). The input is never
    modified.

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
    storage, data_file, hashes = _inspect(src)
    _prepare_target(out, overwrite)
    writer = _open_writer(out, storage)
    try:
        with tempfile.TemporaryDirectory(prefix="quadft-recover-") as scratch:
            items = _salvage_mcap(data_file) if storage == "mcap" else _salvage_sqlite3(data_file, Path(scratch))
            _copy(items, writer, hashes)
        writer.set_custom_data(STATE_KEY, "recovered")
        writer.close()
    except BaseException:
        writer.abort()
        shutil.rmtree(out, ignore_errors=True)
        raise
    return out


def _copy(items: _Salvage, writer: Writer, hashes: dict[tuple[str, str], str]) -> None:
    """Write the salvaged channels and messages (those of a known channel) to `writer`."""
    connections = {}
    for item in items:
        if isinstance(item, _Channel):
            connections[item.cid] = _add_connection(writer, item, hashes)
        elif item[0] in connections:
            cid, stamp, data = item
            writer.write(connections[cid], stamp, data)


def _inspect(src: Path) -> tuple[str, Path, dict[tuple[str, str], str]]:
    """Storage id, data file and type hashes by (topic, type) of the bag at `src`."""
    meta = {}
    try:
        meta = yaml.safe_load((src / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        pass  # no metadata.yaml (not written by this module): go by the files
    storage = meta.get("storage_identifier")
    if storage is None:
        storage = next((s for s, suffix in SUFFIXES.items() if any(src.glob(f"*{suffix}"))), None)
    if storage not in SUFFIXES:
        raise RecorderError(f"{src}: no MCAP or sqlite3 bag found there (storage {storage!r})")
    files = sorted(src.glob(f"*{SUFFIXES[storage]}"))
    if len(files) != 1:
        raise RecorderError(f"{src}: expected one {SUFFIXES[storage]} file, found {[f.name for f in files]}")
    hashes = {
        (t["topic_metadata"]["name"], t["topic_metadata"]["type"]): t["topic_metadata"].get("type_description_hash", "")
        for t in meta.get("topics_with_message_count", [])
    }
    return storage, files[0], hashes


def _add_connection(writer: Writer, channel: _Channel, hashes: dict[tuple[str, str], str]):
    digest = channel.digest or hashes.get((channel.topic, channel.msgtype), "")
    if not digest:
        store = jazzy_typestore()
        if channel.msgtype not in store.fielddefs:
            raise RecorderError(f"{writer.path}: no type hash for {channel.topic} ({channel.msgtype}), not a Jazzy type")
        digest = store.hash_rihs01(channel.msgtype)
    return writer.add_connection(
        channel.topic, channel.msgtype, msgdef=channel.msgdef, rihs01=digest, offered_qos_profiles=channel.qos
    )


_Salvage = Iterator["_Channel | tuple[int, int, bytes]"]


def _salvage_sqlite3(db3: Path, scratch: Path) -> _Salvage:
    """Channels, then the committed messages (channel id, stamp [ns], data), of a sqlite3 bag file."""
    copy = scratch / db3.name
    shutil.copyfile(db3, copy)
    journal = db3.with_name(db3.name + "-journal")
    if journal.exists():
        shutil.copyfile(journal, copy.with_name(copy.name + "-journal"))
    try:
        conn = sqlite3.connect(copy)  # a writing connection rolls a hot journal back on first read
        conn.execute("SELECT count(*) FROM messages").fetchone()
        conn.close()
        reader = Reader(copy)
        reader.open()
    except (sqlite3.Error, ReaderError) as exc:
        raise RecorderError(f"{db3}: not a readable sqlite3 bag: {exc}") from None
    try:
        for c in reader.connections:
            yield _Channel(c.id, c.topic, c.msgtype, c.msgdef.data, c.ext.offered_qos_profiles, c.digest)
        for connection, stamp, data in reader.messages():
            yield connection.id, stamp, data
    finally:
        reader.close()


_MAGIC = b"\x89MCAP0\r\n"
_OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_DATA_END = 0x02, 0x03, 0x04, 0x05, 0x06, 0x0F


def _salvage_mcap(path: Path) -> _Salvage:
    """Channels and messages (channel id, stamp [ns], data) of the complete records of an MCAP file, in file order."""
    with path.open("rb") as f:
        if f.read(len(_MAGIC)) != _MAGIC:
            raise RecorderError(f"{path}: not an MCAP file (bad magic)")
        schemas: dict[int, tuple[str, str]] = {}
        for op, body in _records(f):
            if op in (_OP_FOOTER, _OP_DATA_END):
                return
            if op != _OP_CHUNK:
                yield from _parse(op, body, schemas)
                continue
            try:
                inner = _chunk_records(body)
            except (ReaderError, ValueError, struct.error):
                return  # a chunk damaged by the kill: the data ends here
            for inner_op, inner_body in inner:
                yield from _parse(inner_op, inner_body, schemas)


def _records(f: BinaryIO) -> Iterator[tuple[int, bytes]]:
    """(opcode, body) of each complete record read from `f`; stops at the first one cut short."""
    while len(head := f.read(9)) == 9:
        op, length = head[0], int.from_bytes(head[1:], "little")
        body = f.read(length)
        if len(body) != length:
            return
        yield op, body


def _chunk_records(body: bytes) -> list[tuple[int, bytes]]:
    """The records inside one chunk record (decompressed; sizes and CRC checked)."""
    _start, _end, size, crc = struct.unpack_from("<QQQI", body, 0)
    bio = BytesIO(body)
    bio.seek(28)
    compression = _read_string(bio)
    (compressed_size,) = struct.unpack("<Q", bio.read(8))
    payload = bio.read(compressed_size)
    if len(payload) != compressed_size:
        raise ValueError("chunk cut short")
    records = list(_records(BytesIO(decompress(payload, compression, size, crc))))
    if sum(9 + len(b) for _, b in records) != size:
        raise ValueError("chunk ends in a partial record")
    return records


def _read_string(bio: BytesIO) -> str:
    (n,) = struct.unpack("<I", bio.read(4))
    return bio.read(n).decode()


def _parse(op: int, body: bytes, schemas: dict[int, tuple[str, str]]) -> Iterator:
    """A channel or a message from one record (schemas are collected in `schemas`; other records skipped)."""
    if op == _OP_SCHEMA:
        (sid,) = struct.unpack_from("<H", body, 0)
        bio = BytesIO(body[2:])
        name, _encoding = _read_string(bio), _read_string(bio)
        schemas[sid] = (name, _read_string(bio))
    elif op == _OP_CHANNEL:
        cid, sid = struct.unpack_from("<HH", body, 0)
        bio = BytesIO(body[4:])
        topic, _encoding = _read_string(bio), _read_string(bio)
        (size,) = struct.unpack("<I", bio.read(4))
        meta = BytesIO(bio.read(size))
        pairs = {}
        while meta.tell() < size:
            key = _read_string(meta)
            pairs[key] = _read_string(meta)
        msgtype, msgdef = schemas[sid]
        yield _Channel(cid, topic, msgtype, msgdef, parse_qos(pairs.get("offered_qos_profiles", "")), "")
    elif op == _OP_MESSAGE:
        cid, _sequence, log_time, _publish_time = struct.unpack_from("<HIQQ", body, 0)
        yield cid, log_time, body[22:]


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
        print(f"error: {exc}", file=sys.stderr)
        return 2
    with Reader(out) as reader:
        print(f"{out}: {reader.message_count} messages on {len(reader.connections)} topics")
    return 0


if __name__ == "__main__":
    sys.exit(main())
