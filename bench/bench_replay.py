"""Benchmark: ``quad replay`` throughput against a bare rosbags read loop of the same bag.

Run:  .venv/bin/python bench/bench_replay.py [--bag BAG] [--duration 6] [--repeats 5] [--json FILE]

Without ``--bag`` it first flies a switched flight with a lost motor
(``--duration`` simulated seconds, through ``quad run``) and uses its bag. Then,
each row best of ``--repeats`` (median also shown), in one process:

1. **baseline**: ``AnyReader.messages()`` over every connection, raw bytes
   only (no deserialisation): the floor of any replay of this bag.
2. **core**: :meth:`quad_bringup.bag_replay.ReplayBag.messages` (selection,
   remap table, ``/clock`` handling, ``bytes`` copies), no ROS; it opens its
   own reader like the baseline. Constructing the ``ReplayBag`` (metadata and
   topic checks, done once before a replay) is timed separately, and, like
   every replay row, is not in the row.
3. **publish, no subscriber**: :class:`quad_bringup.replay.Replayer` as fast as
   possible on an isolated graph, nobody listening (rclpy raw publish + Fast DDS).
4. **publish into a subscriber**: the same with an in-process raw subscriber on
   every topic; timed until the subscriber holds every message.
5. **paced**: ``--rate`` 1 and 10 (once each): the achieved bag seconds per
   wall second against the requested factor.
6. **detector re-run**: ``--through fdd`` without ROS (read + re-run), against
   reading the same inputs alone; and ``--through fdd-node`` (a real
   ``FddNode`` fed over ROS).

Rates are messages per wall second and bag (simulated) seconds per wall
second; every row is also given as a ratio to the baseline of the same run.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _ensure_importable() -> str:
    """Import the packages; fall back to the source tree (every ``ros2_ws/src/*`` package)."""
    try:
        import quad_bringup  # noqa: F401

        return "installed"
    except ImportError:
        sys.path.extend(str(p) for p in sorted((REPO / "ros2_ws" / "src").iterdir()) if p.is_dir())
        return "source tree (sys.path fallback)"


IMPORT_SOURCE = _ensure_importable()

import yaml  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402

from quad_bringup.bag_replay import ReplayBag  # noqa: E402
from quad_bringup.fdd_rerun import compare, read_recorded_run, rerun_detector, resolve_parameters  # noqa: E402
from quad_bringup.replay import Replayer, message_class, replay_through_fdd_node  # noqa: E402
from quad_bringup.run import main as quad_run  # noqa: E402
from quad_msgs_py import topics  # noqa: E402
from quad_msgs_py.bag import jazzy_typestore  # noqa: E402
from quad_msgs_py.testing import isolated_graph  # noqa: E402


def fly(duration_s: float, out: Path) -> Path:
    """Fly the benchmark scenario; returns its bag."""
    scenario = {
        "name": "bench_replay",
        "controller": "switched",
        "duration_s": duration_s,
        "seed": 1,
        "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[1.0, duration_s / 2]]}],
    }
    path = out / "scenario.yaml"
    path.write_text(yaml.safe_dump(scenario))
    if quad_run([str(path), "--out", str(out / "run")]) != 0:
        raise RuntimeError("quad run failed; see the run directory's logs")
    return out / "run" / "bag"


def timed(fn) -> tuple[float, object]:
    start = time.perf_counter()
    value = fn()
    return time.perf_counter() - start, value


def bare_read(bag: Path) -> int:
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        return sum(1 for _ in reader.messages())


def core_read(replayed: ReplayBag) -> int:
    return sum(1 for _ in replayed.messages())


def publish(bag: Path, rate: float, subscribe: bool) -> tuple[float, int]:
    """(wall s, messages) of one replay on a fresh isolated graph."""
    replayed = ReplayBag(bag)
    with isolated_graph() as graph:
        replayer = Replayer(replayed, rate, context=graph.context)
        graph.add(replayer.node)
        received = [0]
        if subscribe:
            sink = Node("sink", context=graph.context)
            for t in replayed.topics:
                sink.create_subscription(
                    message_class(t.row.type_name, replayed),
                    t.row.name,
                    lambda _raw: received.__setitem__(0, received[0] + 1),
                    topics.rclpy_qos(t.row),
                    raw=True,
                )
            graph.add(sink)
            replayer.wait_for_subscribers(graph.executor, 1, 30.0)
        start = time.perf_counter()
        throttle = (lambda: replayer.sent.total() - received[0] < 500) if subscribe else None
        result = replayer.run(graph.executor, throttle=throttle)
        if subscribe:
            graph.spin_until(lambda: received[0] == result.messages, timeout_s=60)
            return time.perf_counter() - start, received[0]
        return result.wall_s, result.messages


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bag", type=Path, help="bag to replay (default: fly one)")
    ap.add_argument("--duration", type=float, default=6.0, help="simulated seconds of the flown bag (default 6)")
    ap.add_argument("--repeats", type=int, default=5, help="repeats of each fast row and of the pure re-run (best reported)")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_replay-") as tmp:
        bag = args.bag or fly(args.duration, Path(tmp))
        return report(bag, args.repeats, args.json)


def report(bag: Path, repeats: int, json_path: Path | None) -> int:
    open_s = min(timed(lambda: ReplayBag(bag))[0] for _ in range(repeats))
    replayed = ReplayBag(bag)
    span = replayed.span_s
    rows: dict[str, list[tuple[float, int]]] = {}
    rows["baseline: bare rosbags read loop"] = [timed(lambda: bare_read(bag)) for _ in range(repeats)]
    rows["core: ReplayBag.messages()"] = [timed(lambda: core_read(replayed)) for _ in range(repeats)]
    rows["publish --fast, no subscriber"] = [publish(bag, 0.0, False) for _ in range(repeats)]
    rows["publish --fast into a raw subscriber"] = [publish(bag, 0.0, True) for _ in range(repeats)]
    paced = {rate: publish(bag, rate, False) for rate in (1.0, 10.0)}

    recorded = read_recorded_run(bag)
    parameters = resolve_parameters(bag)
    samples = len(recorded.decisions)
    fdd_read = [timed(lambda: read_recorded_run(bag))[0] for _ in range(repeats)]
    fdd_pure = [timed(lambda: rerun_detector(read_recorded_run(bag).inputs, parameters)) for _ in range(repeats)]
    with isolated_graph() as graph:
        node_s, node_rerun = timed(lambda: replay_through_fdd_node(str(bag), parameters, 0.0, graph.context))
    same = [compare(recorded.decisions, r, str(bag), "").same for _, r in fdd_pure] + [compare(recorded.decisions, node_rerun, str(bag), "").same]

    print(f"bench_replay: Python {platform.python_version()}, packages {IMPORT_SOURCE}")
    print(f"  bag {bag}: {replayed.message_count} messages on {len(replayed.topics)} topics, {span:.3f} s of bag time, {samples} detector samples")
    print(f"  best of {repeats} (median in parentheses); ratios against the baseline's messages/s")
    print(f"  opening it for replay (ReplayBag: metadata, topic checks; not in the rows below but the baseline's open is): {open_s * 1e3:.0f} ms")
    print()
    print(f"  {'':<40} {'messages / s':>13} {'(median)':>10} {'bag s / wall s':>15} {'ratio':>7}")
    best_rate = {}
    for name, runs in rows.items():
        rates = [n / s for s, n in runs]
        best_rate[name] = max(rates)
        base = best_rate["baseline: bare rosbags read loop"]
        best_s = min(s for s, _ in runs)
        print(f"  {name:<40} {max(rates):>13.0f} {statistics.median(rates):>10.0f} {span / best_s:>15.1f} {max(rates) / base:>7.3f}")
    print()
    for rate, (wall, n) in paced.items():
        print(f"  --rate {rate:<4g}: {n} messages in {wall:.3f} s wall = {span / wall:.3f} bag s / wall s ({span / wall / rate:.4f} of the requested factor)")
    print()
    best_read, best_pure = min(fdd_read), min(s for s, _ in fdd_pure)
    print(f"  detector re-run, {samples} samples:")
    print(f"    read the inputs only (baseline)   : {samples / best_read:>9.0f} samples / s, {span / best_read:>7.1f} bag s / wall s")
    print(
        f"    --through fdd (read + re-run)      : {samples / best_pure:>9.0f} samples / s, {span / best_pure:>7.1f} bag s / wall s, "
        f"ratio {best_read / best_pure:.3f}"
    )
    print(
        f"    --through fdd-node (ROS, one run)  : {samples / node_s:>9.0f} samples / s, {span / node_s:>7.1f} bag s / wall s, ratio {best_read / node_s:.3f}"
    )
    print(f"    decisions identical to the recorded ones in every re-run: {all(same)}")
    if json_path:
        json_path.write_text(
            json.dumps(
                {
                    "bag": str(bag),
                    "messages": replayed.message_count,
                    "span_s": span,
                    "rows": rows,
                    "paced": {str(k): v for k, v in paced.items()},
                    "fdd": {"samples": samples, "read_s": fdd_read, "pure_s": [s for s, _ in fdd_pure], "node_s": node_s, "identical": all(same)},
                },
                indent=2,
            )
        )
    return 0 if all(same) else 1


if __name__ == "__main__":
    sys.exit(main())
