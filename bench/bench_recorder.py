"""Benchmark: recorder throughput (messages/s, MB/s) and bag size, against rosbags' own writer loop and the previous recorder, same run.

Run:  .venv/bin/python bench/bench_recorder.py [--periods 3000] [--repeats 5] [--storages mcap sqlite3] [--executor single]

Needs the repo venv (``quad_bringup`` installed). The messages are a flight's
worth of pre-serialized CDR: one message per contract topic per 4 ms control
period (every topic of ``quad_msgs_py.topics.ALL_TOPICS``, every field set,
sequences of 3), stamped like a flight. For each storage, into a fresh bag in a
temporary directory (the same file system for all rows):

1. **baseline**: a bare rosbags ``Writer`` loop (``Writer.write`` per message,
   then ``close``), connections added up front as the recorder adds them: the
   floor of any recorder built on rosbags (MCAP: uncompressed 1 MiB chunks, CRCs 0).
2. **previous**: the recorder's core as it was before its own MCAP writer, on
   rosbags' ``Writer``: each message's stamp read, a commit every 512 KiB through
   rosbags' private storage internals (``McapWriter.close_chunk`` + ``bio.flush``,
   ``Sqlite3Writer.conn.commit``), then ``close``. Reproduced here for the
   comparison only (:func:`run_previous`).
3. **BagRecorder.write** (``zstd``, ``lz4``, ``none`` for MCAP): the recorder's
   core now, writing MCAP through the ``mcap`` package with chunk compression
   and every CRC (chunks, data section, summary), sqlite3 through ``sqlite3``;
   stamps read, a commit every ``flush_bytes`` (512 KiB: MCAP chunk written out,
   or sqlite3 transaction committed), then ``close``.
4. **RecorderNode**: the node (default compression, zstd for MCAP) receiving the same bytes from a publisher node in
   one process (``quad_msgs_py.testing.isolated_graph``, single-threaded
   executor as the recorder runs in production, ``--executor events`` to compare): the publisher sends bursts of
   50 periods (500 messages, well inside every topic's 1000-deep history), the
   executor spins until the recorder has written them all, and so on; then the
   node is destroyed (bag closed). Includes the publisher's ``publish`` calls
   and DDS delivery, i.e. everything the recorder process would do plus the
   publishing side.

The timed span of each row is the first write to the end of ``close`` (bag
creation and connection set-up excluded). Rows 1-3: best of ``--repeats`` (5),
run in turn; row 4: best of ``repeats // 2``. Bag size: the bag directory after
``close``. The messages are synthetic (``sample_messages``: small integers and
quarter steps, very regular), so they compress far better than a flight's noisy
floats: ``quad run``'s own bag is the measure of that (bench/README.md). Also:
the cost of one periodic ``BagRecorder.flush`` (commit + ``metadata.yaml``
rewrite) with a message pending, which the node does every ``flush_period_s`` (0.5 s).
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import statistics
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer

from quad_bringup.recording import COMPRESSIONS, DEFAULT_FLUSH_BYTES, STORAGES, BagRecorder, stamp_ns_of
from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore, offered_qos
from quad_msgs_py.sample_messages import flight_sequence

STORE = jazzy_typestore()
PERIOD_NS = 4_000_000
BURST_PERIODS = 50
PLUGINS = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


def flight_messages(periods: int) -> list[tuple[str, int, bytes]]:
    """(topic, stamp [ns], CDR) for every contract topic and control period."""
    return flight_sequence(periods, PERIOD_NS)


# -- the writers ----------------------------------------------------------------------


def _rosbags_writer(path: Path, storage: str):
    writer = Writer(path, version=9, storage_plugin=PLUGINS[storage])
    writer.open()
    conns = {t.name: writer.add_connection(t.name, t.type_name, typestore=STORE, offered_qos_profiles=[offered_qos(t)]) for t in topics.ALL_TOPICS}
    return writer, conns


def run_baseline(messages, path: Path, storage: str) -> float:
    """Wall seconds of a bare rosbags Writer loop + close."""
    writer, conns = _rosbags_writer(path, storage)
    t0 = time.perf_counter()
    for topic, stamp, raw in messages:
        writer.write(conns[topic], stamp, raw)
    writer.close()
    return time.perf_counter() - t0


def run_previous(messages, path: Path, storage: str) -> float:
    """Wall seconds of the previous BagRecorder's write path (rosbags Writer, commits through its internals) + close."""
    writer, conns = _rosbags_writer(path, storage)
    if storage == "sqlite3":
        writer.storage.conn.commit()  # the connections' rows, as the previous recorder committed them at open
        writer.storage.conn.execute("PRAGMA synchronous = OFF")
    pending = 0
    t0 = time.perf_counter()
    for topic, _, raw in messages:
        writer.write(conns[topic], stamp_ns_of(raw), raw)
        pending += len(raw) + 31
        if pending >= DEFAULT_FLUSH_BYTES:
            if storage == "mcap":
                writer.storage.close_chunk()
                writer.storage.bio.flush()
            else:
                writer.storage.conn.commit()
            pending = 0
    writer.close()
    return time.perf_counter() - t0


def core(compression: str | None):
    """The row of BagRecorder.write per message + close, with `compression` (None: the storage's default)."""

    def run_core(messages, path: Path, storage: str) -> float:
        bag = BagRecorder(path, storage, compression=compression)
        t0 = time.perf_counter()
        for topic, _, raw in messages:
            bag.write(topic, raw)
        bag.close()
        return time.perf_counter() - t0

    run_core.__name__ = f"core_{compression}"
    return run_core


def run_node(messages, path: Path, storage: str, executor: str) -> float:
    """Wall seconds for a RecorderNode to receive and write every message from a publisher in its process, + close."""
    import rclpy
    from rclpy.parameter import Parameter

    from quad_bringup.recorder import RecorderNode, _message_class
    from quad_msgs_py.testing import isolated_graph

    by_name = {t.name: t for t in topics.ALL_TOPICS}
    burst = BURST_PERIODS * len(topics.ALL_TOPICS)
    with isolated_graph(executor) as graph:
        recorder = RecorderNode(
            context=graph.context,
            parameter_overrides=[Parameter("output", value=str(path)), Parameter("storage", value=storage)],
        )
        node = rclpy.create_node("bench_publisher", context=graph.context)
        graph.add(recorder, node)
        pubs = {n: node.create_publisher(_message_class(t.type_name), n, topics.rclpy_qos(t)) for n, t in by_name.items()}
        graph.spin_until(lambda: all(p.get_subscription_count() for p in pubs.values()), timeout_s=30)
        written = lambda: sum(n for t, n in recorder.bag.counts.items() if t in pubs)  # noqa: E731  (not /rosout)
        t0 = time.perf_counter()
        for start in range(0, len(messages), burst):
            for topic, _, raw in messages[start : start + burst]:
                pubs[topic].publish(raw)
            target = min(start + burst, len(messages))
            graph.spin_until(lambda target=target: written() >= target, timeout_s=60)
        recorder.bag.close()
        wall = time.perf_counter() - t0
        if written() != len(messages):
            raise RuntimeError(f"bench recorder node: wrote {written()} of {len(messages)} messages")
    return wall


def flush_cost_ms(messages, path: Path, storage: str, n: int = 40) -> float:
    """Median wall milliseconds of BagRecorder.flush with one message pending."""
    bag = BagRecorder(path, storage)
    costs = []
    for topic, _, raw in messages[:n]:
        bag.write(topic, raw)
        t0 = time.perf_counter()
        bag.flush()
        costs.append(time.perf_counter() - t0)
    bag.close()
    return statistics.median(costs) * 1e3


def bag_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.iterdir())


def interleaved(fns, messages, storage: str, repeats: int, scratch: Path) -> tuple[list[list[float]], list[int]]:
    """Wall seconds of each of `fns`, run in turn `repeats` times (so slow drift of the machine hits all alike); bag sizes [bytes]."""
    out, sizes = [[] for _ in fns], [0] * len(fns)
    for r in range(repeats):
        for i, fn in enumerate(fns):
            path = scratch / f"{fn.__name__}-{storage}-{r}"
            out[i].append(fn(messages, path, storage))
            sizes[i] = bag_bytes(path)
            shutil.rmtree(path)
    return out, sizes


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--periods", type=int, default=3000, help="control periods (x one message per contract topic; default 3000)")
    ap.add_argument("--repeats", type=int, default=5, help="runs of rows 1-2, half as many of the node row (best reported)")
    ap.add_argument("--storages", nargs="+", default=list(STORAGES), choices=list(STORAGES))
    ap.add_argument("--executor", default="single", choices=["single", "events"], help="executor of the node row (the recorder runs on single)")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()

    messages = flight_messages(args.periods)
    n = len(messages)
    mb = sum(len(raw) for _, _, raw in messages) / 1e6
    results: dict = {"messages": n, "MB": mb, "rows": {}}
    with tempfile.TemporaryDirectory(prefix="bench-recorder-") as tmp:
        scratch = Path(tmp)
        for storage in args.storages:
            rows = [("baseline", "rosbags Writer loop", run_baseline), ("previous", "previous BagRecorder", run_previous)]
            compressions = COMPRESSIONS if storage == "mcap" else (None,)
            rows += [(f"core-{c or 'none'}", f"BagRecorder {c or 'none'}", core(c)) for c in compressions]
            times, sizes = interleaved([fn for *_, fn in rows], messages, storage, args.repeats, scratch)
            table = {key: {"label": label, "wall_s": t, "bytes": size} for (key, label, _), t, size in zip(rows, times, sizes)}
            node_paths = [scratch / f"node-{storage}-{r}" for r in range(max(1, args.repeats // 2))]
            node = [run_node(messages, path, storage, args.executor) for path in node_paths]
            table["node"] = {"label": "RecorderNode (DDS)", "wall_s": node, "bytes": bag_bytes(node_paths[-1])}
            flush = flush_cost_ms(messages, scratch / f"flush-{storage}", storage)
            results["rows"][storage] = {"table": table, "flush_ms": flush}

    print(f"bench_recorder: Python {platform.python_version()}, rosbags {version('rosbags')}, mcap {version('mcap')}, node row on the {args.executor} executor")
    print(
        f"  {n} messages ({args.periods} periods x {len(topics.ALL_TOPICS)} contract topics), {mb:.2f} MB of CDR "
        f"({mb * 1e6 / n:.0f} B mean); best of {args.repeats} (node: {max(1, args.repeats // 2)}); bags in {tempfile.gettempdir()}"
    )
    print()
    print(
        f"  {'storage':<8} {'writer':<22} {'msgs/s':>8} {'MB/s':>6} {'µs/msg':>7} {'(median)':>9} {'speed/base':>10} "
        f"{'speed/prev':>10} {'bag MB':>7} {'size/prev':>9}"
    )
    for storage, rows in results["rows"].items():
        table = rows["table"]
        base, prev = min(table["baseline"]["wall_s"]), min(table["previous"]["wall_s"])
        for row in table.values():
            wall = min(row["wall_s"])
            print(
                f"  {storage:<8} {row['label']:<22} {n / wall:>8.0f} {mb / wall:>6.1f} {wall / n * 1e6:>7.1f} "
                f"{statistics.median(row['wall_s']) / n * 1e6:>9.1f} {base / wall:>10.2f} {prev / wall:>10.2f} "
                f"{row['bytes'] / 1e6:>7.2f} {row['bytes'] / table['previous']['bytes']:>9.3f}"
            )
        print(f"  {storage:<8} periodic flush (commit + metadata.yaml), one message pending: {rows['flush_ms']:.2f} ms")
    print()
    print("  speed/base, speed/prev = wall time of the rosbags loop / of the previous recorder, over the row's (1.00 = as fast)")
    print("  size/prev = the row's bag over the previous recorder's (uncompressed MCAP chunks; sqlite3 is never compressed)")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
