"""Benchmark: recorder throughput (messages/s, MB/s) against rosbags' own writer loop, same run.

Run:  .venv/bin/python bench/bench_recorder.py [--periods 3000] [--repeats 5] [--storages mcap sqlite3] [--executor single]

Needs the repo venv (``quad_bringup`` installed). The messages are a flight's
worth of pre-serialized CDR: one message per contract topic per 4 ms control
period (every topic of ``quad_msgs_py.topics.ALL_TOPICS``, every field set,
sequences of 3), stamped like a flight. For each storage, into a fresh bag in a
temporary directory (the same file system for all rows):

1. **baseline**: a bare rosbags ``Writer`` loop (``Writer.write`` per message,
   then ``close``), connections added up front as the recorder adds them: the
   floor of any recorder built on rosbags.
2. **BagRecorder.write**: the recorder's core on the same messages, which also
   reads each message's stamp and commits every ``flush_bytes`` (512 KiB: MCAP
   chunk written out, or sqlite3 transaction committed), then ``close``.
3. **RecorderNode**: the node receiving the same bytes from a publisher node in
   one process (``quad_msgs_py.testing.isolated_graph``, single-threaded
   executor as the recorder runs in production, ``--executor events`` to compare): the publisher sends bursts of
   50 periods (500 messages, well inside every topic's 1000-deep history), the
   executor spins until the recorder has written them all, and so on; then the
   node is destroyed (bag closed). Includes the publisher's ``publish`` calls
   and DDS delivery, i.e. everything the recorder process would do plus the
   publishing side.

The timed span of each row is the first write to the end of ``close`` (bag
creation and connection set-up excluded). Rows 1-2: best of ``--repeats`` (5),
run in turn; row 3: best of ``repeats // 2``. Also: the cost of one periodic
``BagRecorder.flush`` (commit + ``metadata.yaml`` rewrite) with a message
pending, which the node does every ``flush_period_s`` (0.5 s).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

from rosbags.rosbag2 import Writer

from quad_bringup.recording import STORAGES, BagRecorder
from quad_msgs_py import topics
from quad_msgs_py.sample_messages import flight_sequence
from quad_msgs_py.bag import jazzy_typestore, offered_qos

STORE = jazzy_typestore()
PERIOD_NS = 4_000_000
BURST_PERIODS = 50


def flight_messages(periods: int) -> list[tuple[str, int, bytes]]:
    """(topic, stamp [ns], CDR) for every contract topic and control period."""
    return flight_sequence(periods, PERIOD_NS)


# -- the three writers ----------------------------------------------------------------


def run_baseline(messages, path: Path, storage: str) -> float:
    """Wall seconds of a bare rosbags Writer loop + close."""
    writer = Writer(path, version=9, storage_plugin=STORAGES[storage])
    writer.open()
    conns = {
        t.name: writer.add_connection(t.name, t.type_name, typestore=STORE, offered_qos_profiles=[offered_qos(t)])
        for t in topics.ALL_TOPICS
    }
    t0 = time.perf_counter()
    for topic, stamp, raw in messages:
        writer.write(conns[topic], stamp, raw)
    writer.close()
    return time.perf_counter() - t0


def run_core(messages, path: Path, storage: str) -> float:
    """Wall seconds of BagRecorder.write per message + close."""
    bag = BagRecorder(path, storage)
    t0 = time.perf_counter()
    for topic, _, raw in messages:
        bag.write(topic, raw)
    bag.close()
    return time.perf_counter() - t0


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
        written = lambda: sum(recorder.bag.counts.values())  # noqa: E731
        t0 = time.perf_counter()
        for start in range(0, len(messages), burst):
            for topic, _, raw in messages[start : start + burst]:
                pubs[topic].publish(raw)
            target = min(start + burst, len(messages))
            graph.spin_until(lambda: written() >= target, timeout_s=60)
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


def interleaved(fns, messages, storage: str, repeats: int, scratch: Path) -> list[list[float]]:
    """Wall seconds of each of `fns`, run in turn `repeats` times (so slow drift of the machine hits all alike)."""
    out = [[] for _ in fns]
    for r in range(repeats):
        for times, fn in zip(out, fns):
            times.append(fn(messages, scratch / f"{fn.__name__}-{storage}-{r}", storage))
    return out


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
            baseline, core = interleaved((run_baseline, run_core), messages, storage, args.repeats, scratch)
            node = [
                run_node(messages, scratch / f"node-{storage}-{r}", storage, args.executor) for r in range(max(1, args.repeats // 2))
            ]
            flush = flush_cost_ms(messages, scratch / f"flush-{storage}", storage)
            results["rows"][storage] = {"baseline": baseline, "core": core, "node": node, "flush_ms": flush}

    print(f"bench_recorder: Python {platform.python_version()}, rosbags {version('rosbags')}, node row on the {args.executor} executor")
    print(
        f"  {n} messages ({args.periods} periods x {len(topics.ALL_TOPICS)} contract topics), {mb:.2f} MB of CDR "
        f"({mb * 1e6 / n:.0f} B mean); best of {args.repeats} (node: {max(1, args.repeats // 2)}); bags in {tempfile.gettempdir()}"
    )
    print()
    print(f"  {'storage':<8} {'writer':<22} {'msgs/s':>10} {'MB/s':>8} {'µs/msg':>8} {'(median)':>9} {'ratio to baseline':>18}")
    for storage, rows in results["rows"].items():
        base = min(rows["baseline"])
        for key, label in (("baseline", "rosbags Writer loop"), ("core", "BagRecorder.write"), ("node", "RecorderNode (DDS)")):
            wall = min(rows[key])
            print(
                f"  {storage:<8} {label:<22} {n / wall:>10.0f} {mb / wall:>8.1f} {wall / n * 1e6:>8.1f} "
                f"{statistics.median(rows[key]) / n * 1e6:>9.1f} {base / wall:>18.2f}"
            )
        print(f"  {storage:<8} periodic flush (commit + metadata.yaml), one message pending: {rows['flush_ms']:.2f} ms")
    print()
    print("  ratio = baseline wall time / row wall time (1.00 = as fast as rosbags' own loop; 0.5 = half as fast)")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
