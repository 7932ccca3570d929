"""Benchmark: the recorder process's memory (RSS) over a long flight, in MiB per simulated hour, before and after the fix.

Run:  .venv/bin/python bench/bench_recorder_memory.py [--hours 1.0] [--before-minutes 10] [--json FILE]

Two processes on a leased, localhost-only ROS domain, as in ``quad run``:

- the **recorder**, ``RecorderNode`` on the single-threaded executor exactly as
  ``python -m quad_bringup.recorder`` runs it (MCAP, zstd, commits every 0.5 s);
- a **publisher** in the simulator's place: the contract's per-sample streams at
  the graph's rate (the eight ``SAMPLE_STREAMS`` every 4 ms of simulated time,
  ``/diagnostics`` every simulated second, the fault state once), each message a
  ``quad_msgs_py.sample_messages`` message of its type (every field set, 12 to
  708 bytes, 2.2 kB per sample) restamped per sample, as fast as the recorder
  takes them: like the lockstep simulator, it holds while the bag is more than
  2 simulated seconds behind (the recorder's progress topic,
  ``max_recorder_lag_s``).

The parent samples the recorder's RSS (``VmRSS``) once per wall second, with the
simulated time the bag has reached (its ``metadata.yaml``, rewritten on every
commit), and fits RSS against simulated time by least squares over the samples
after the first 10 % (start-up: DDS pools, the first chunk). Two flights:

1. **before** (``--before-minutes``, 10 simulated minutes by default): the
   recorder under the spin loop ``quad_msgs_py.runtime.run_node`` had until the
   fix, which spun ``SingleThreadedExecutor.spin_until_future_complete`` on one
   never-done ``Future`` for the whole run. rclpy 7.1.6 adds a done-callback to
   that future on every executor turn, i.e. for every message taken, so it grew
   without bound. Reproduced here by the worker, everything else being the same code.
2. **after, one file** (``--hours``, 1 simulated hour by default): ``run_node`` as it is
   now (a fresh future for each 0.1 s of spinning), the bag in one MCAP file
   (``max_file_bytes:=0``): what remains is the file's chunk index, one entry per
   0.5 s commit, kept for the summary written at the close;
3. **after** (``--hours``): the recorder as ``quad run`` starts it, the bag split into
   files of ``DEFAULT_MAX_FILE_BYTES``, each file's index dropped with it.

Each flight's bag is checked to hold every message published. About 1 + 10 wall
minutes on 2 cores at the defaults (the recorder takes ~10k messages per second).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

NS = 1_000_000_000
PERIOD_NS = 4_000_000  # 250 Hz control
LAG_NS = 2 * NS  # quad_bringup.scenario.RECORDER_LAG_S
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


# -- workers (child processes) ----------------------------------------------------------


def recorder_worker(loop: str, ros_args: list[str]) -> int:
    """Run the RecorderNode as ``python -m quad_bringup.recorder`` does (`loop` "after"), or under the loop before the fix."""
    from quad_bringup import recorder

    if loop == "after":
        return recorder.main(ros_args)
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.task import Future

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, recorder._stop_requested)
    rclpy.init(args=ros_args)
    node = recorder.RecorderNode()
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    never = Future()  # the previous run_node: one future for the whole run
    try:
        while rclpy.ok() and not node.finished:
            executor.spin_until_future_complete(never, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def publisher_worker(sim_s: float) -> int:
    """Publish `sim_s` simulated seconds of the contract's streams, held to 2 s ahead of the bag."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from quad_bringup.recorder import _message_class
    from quad_msgs_py import topics
    from quad_msgs_py.sample_messages import serialized

    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    pubs = {t.name: node.create_publisher(_message_class(t.type_name), t.name, topics.rclpy_qos(t)) for t in topics.ALL_TOPICS}
    templates = {t.name: bytearray(serialized(t, 1, 0)) for t in topics.ALL_TOPICS}
    bag_ns = [-1]  # where the bag is (the recorder's progress)

    def on_progress(raw: bytes) -> None:
        sec, nanosec = struct.unpack_from("<iI", raw, 4)
        bag_ns[0] = sec * NS + nanosec

    progress = topics.RECORDER_PROGRESS
    node.create_subscription(_message_class(progress.type_name), progress.name, on_progress, topics.rclpy_qos(progress), raw=True)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    while not all(p.get_subscription_count() for p in pubs.values()):
        executor.spin_once(timeout_sec=0.05)

    def stamped(name: str, ns: int) -> bytes:
        raw = templates[name]
        struct.pack_into("<iI", raw, 4, ns // NS, ns % NS)  # every contract message begins with its stamp
        return bytes(raw)

    pubs[topics.FAULT_STATE.name].publish(stamped(topics.FAULT_STATE.name, 0))
    periods = int(sim_s * NS / PERIOD_NS)
    for k in range(periods):
        ns = k * PERIOD_NS
        while ns - bag_ns[0] > LAG_NS:
            executor.spin_once(timeout_sec=0.005)
        for t in topics.SAMPLE_STREAMS:
            pubs[t.name].publish(stamped(t.name, ns))
        if k % 250 == 0:
            pubs[topics.DIAGNOSTICS.name].publish(stamped(topics.DIAGNOSTICS.name, ns))
        if k % 25 == 0:
            executor.spin_once(timeout_sec=0)
    last = (periods - 1) * PERIOD_NS
    while bag_ns[0] < last:
        executor.spin_once(timeout_sec=0.01)
    sent = periods * len(topics.SAMPLE_STREAMS) + (periods + 249) // 250 + 1
    print(json.dumps({"published": sent}), flush=True)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


# -- the parent ---------------------------------------------------------------------------


def rss_mib(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS")) / 1024


def bag_sim_s(bag: Path) -> float | None:
    try:
        info = yaml.load((bag / "metadata.yaml").read_text(), Loader=_Loader)["rosbag2_bagfile_information"]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return None
    return info["duration"]["nanoseconds"] / NS if info["message_count"] else None


def _count(bag: Path) -> int:
    """Messages in the bag so far, /rosout aside (its ``metadata.yaml``)."""
    try:
        info = yaml.load((bag / "metadata.yaml").read_text(), Loader=_Loader)["rosbag2_bagfile_information"]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return 0
    return sum(t["message_count"] for t in info["topics_with_message_count"] if t["topic_metadata"]["name"] != "/rosout")


def fly(loop: str, sim_s: float, scratch: Path, label: str | None = None, extra: tuple[str, ...] = ()) -> dict:
    """One recorded flight; RSS samples (simulated s, MiB), the fitted slope and the bag's count (`extra`: more ROS args)."""
    label = label or loop
    from quad_msgs_py.isolation import isolated_environment, lease_domain_id

    bag = scratch / f"bag-{label}"
    me = [sys.executable, str(Path(__file__).resolve())]
    samples: list[tuple[float, float]] = []
    with lease_domain_id() as lease:
        env = isolated_environment(lease.domain_id)
        with open(scratch / f"recorder-{label}.log", "wb") as log:
            rec = subprocess.Popen(
                [*me, "--worker", "recorder", "--loop", loop, "--ros-args", "-p", f"output:={bag}", "-p", "use_sim_time:=false", *extra],
                env=env,
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
            )
        pub = subprocess.Popen(
            [*me, "--worker", "publisher", "--sim-s", str(sim_s)],
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        t0 = time.monotonic()
        try:
            while pub.poll() is None:
                if rec.poll() is not None:
                    raise RuntimeError(f"recorder exited with {rec.returncode}: {(scratch / f'recorder-{label}.log').read_text()[-2000:]}")
                reached = bag_sim_s(bag)
                if reached is not None:
                    samples.append((reached, rss_mib(rec.pid)))
                time.sleep(1.0)
            wall = time.monotonic() - t0
            out = pub.stdout.read()
            settled = time.monotonic() + 10.0  # the other streams' last samples may still be in the recorder's queues
            while time.monotonic() < settled and _count(bag) < json.loads(out.splitlines()[-1])["published"]:
                time.sleep(0.2)
            rec.send_signal(signal.SIGINT)
            rec.wait(timeout=120)
        finally:
            for proc in (pub, rec):
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
    lines = [line for line in out.splitlines() if line.startswith("{")]
    if pub.returncode != 0 or not lines:
        raise RuntimeError(f"publisher failed ({pub.returncode}): {out[-2000:]}")
    published = json.loads(lines[-1])["published"]
    recorded = _count(bag)
    kept = samples[len(samples) // 10 :]
    sim_h = np.array([s for s, _ in kept]) / 3600
    rss = np.array([r for _, r in kept])
    slope = float(np.polyfit(sim_h, rss, 1)[0]) if len(kept) >= 3 else float("nan")
    size = sum(f.stat().st_size for f in bag.iterdir())
    return {
        "loop": label,
        "sim_s": sim_s,
        "files": len(list(bag.glob("*.mcap"))),
        "wall_s": wall,
        "published": published,
        "recorded": recorded,
        "samples": samples,
        "slope_mib_per_sim_h": slope,
        "rss_first_mib": samples[0][1],
        "rss_last_mib": samples[-1][1],
        "bag_mb": size / 1e6,
    }


def main() -> int:
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        if sys.argv[2] == "recorder":
            loop = sys.argv[sys.argv.index("--loop") + 1]
            return recorder_worker(loop, sys.argv[sys.argv.index("--ros-args") :])
        return publisher_worker(float(sys.argv[sys.argv.index("--sim-s") + 1]))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hours", type=float, default=1.0, help="simulated hours of the flight after the fix (default 1)")
    ap.add_argument("--before-minutes", type=float, default=10.0, help="simulated minutes of the flight before the fix (default 10; 0 skips it)")
    ap.add_argument("--json", type=Path, help="also write the results (with every RSS sample) here")
    args = ap.parse_args()
    from importlib.metadata import version

    flights = []
    with tempfile.TemporaryDirectory(prefix="bench-recorder-memory-") as tmp:
        if args.before_minutes > 0:
            flights.append(fly("before", args.before_minutes * 60, Path(tmp), extra=("-p", "max_file_bytes:=0")))
        flights.append(fly("after", args.hours * 3600, Path(tmp), "one file", ("-p", "max_file_bytes:=0")))
        flights.append(fly("after", args.hours * 3600, Path(tmp), "split"))
    print(
        f"bench_recorder_memory: Python {platform.python_version()}, rclpy {version('ros-rclpy')}, mcap {version('mcap')}, "
        f"{os.cpu_count()} CPUs; recorder RSS against the simulated time its bag has reached (fit after the first 10 %)"
    )
    print()
    print(
        f"  {'recorder':<10} {'simulated':>10} {'wall s':>7} {'msgs/s':>7} {'RSS first':>10} {'RSS last':>9} "
        f"{'MiB / sim h':>12} {'bag MB':>8} {'files':>6} {'kept':>12}"
    )
    for f in flights:
        print(
            f"  {f['loop']:<10} {f['sim_s'] / 60:>8.1f} m {f['wall_s']:>7.0f} {f['recorded'] / f['wall_s']:>7.0f} {f['rss_first_mib']:>8.1f} M "
            f"{f['rss_last_mib']:>7.1f} M {f['slope_mib_per_sim_h']:>12.1f} {f['bag_mb']:>8.1f} {f['files']:>6} {f['recorded']:>6}/{f['published']}"
        )
    print()
    print("  growth per simulated hour: " + ", ".join(f"{f['loop']} {f['slope_mib_per_sim_h']:.1f} MiB" for f in flights))
    if args.json:
        args.json.write_text(json.dumps({"flights": flights}, indent=2))
    return 0 if all(f["recorded"] == f["published"] for f in flights) else 1


if __name__ == "__main__":
    sys.exit(main())
