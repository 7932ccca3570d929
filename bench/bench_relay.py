"""Benchmark: the ceiling of a multi-process lockstep flight, i.e. the graph's message pattern with no flight in it.

Run:  .venv/bin/python bench/bench_relay.py [--samples 5000] [--repeats 3] [--work 0 40] [--json FILE]

Three processes, one per role of the real graph, exchange the real graph's
messages per 4 ms sample, with the contract's topics and QoS, the project's CDR
encoders and the events executor, on a leased domain with localhost-only
discovery:

- ``sim``: on the command answering sample k, publishes the sensor sample k+1;
- ``controller``: on sensor sample k *and* the decision on sample k-1, publishes
  the command answering k (the real controller's pairing);
- ``detector``: on sensor sample k *and* the command answering it, publishes the
  decision on k.

Each role does `work` µs of busy waiting where the real node computes (0: the
pure cost of the messages). The RTF is 4 ms x samples over the wall time from the
first sample to the last, as the simulator's own; per role, the CPU time per
sample of the whole process (all its threads) over the same span.

Compare with ``bench_graph.py``'s multi-process row, measured the same way: the
gap is what the nodes' own Python work costs when three processes share the
cores.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import struct
import subprocess
import sys
import time
from pathlib import Path

from quad_msgs_py.isolation import isolated_environment, lease_domain_id

PERIOD_NS = 4_000_000
ROLES = ("controller", "detector", "sim")  # the sim last: it starts the flight once the others are matched
_STAMP = struct.Struct("<iI")  # builtin_interfaces/Time right after the 4-byte CDR header


def sample_of(raw: bytes) -> int:
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    return (sec * 1_000_000_000 + nanosec) // PERIOD_NS


def busy(us: float) -> None:
    end = time.perf_counter() + us * 1e-6
    while time.perf_counter() < end:
        pass


def run_role(role: str, samples: int, work_us: float) -> None:
    """One process of the relay; prints ``RESULT <json>`` when its part is done."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from rclpy.task import Future
    from sensor_msgs.msg import JointState

    from quad_msgs_py import topics
    from quad_msgs_py.cdr import encode_decision, encode_odometry, encode_rotor_forces
    from quad_msgs_py.runtime import make_executor
    from quad_msgs_py.topics import rclpy_qos

    rclpy.init()
    node = rclpy.create_node(f"relay_{role}")
    done = Future()
    span: dict[str, float] = {}

    def publisher(msg_type, topic):
        return node.create_publisher(msg_type, topic.name, rclpy_qos(topic))

    def subscribe(msg_type, topic, callback):
        node.create_subscription(msg_type, topic.name, callback, rclpy_qos(topic), raw=True)

    def finish() -> None:
        span["cpu"] = _cpu_s() - span["cpu0"]
        span["wall"] = time.perf_counter() - span["wall0"]
        done.set_result(True)

    if role == "sim":
        sensors = publisher(Odometry, topics.SENSORS)
        state = [0.0] * 12

        def on_command(raw: bytes) -> None:
            k = sample_of(raw)
            busy(work_us)
            if k + 1 == samples:
                finish()
                return
            sensors.publish(encode_odometry(state, (k + 1) * PERIOD_NS, None))

        subscribe(JointState, topics.ROTOR_COMMANDS, on_command)
    elif role == "controller":
        commands = publisher(JointState, topics.ROTOR_COMMANDS)
        pending: set[int] = set()
        decided, nxt = [-1], [0]

        def control() -> None:
            k = nxt[0]
            if k in pending and decided[0] >= k - 1:
                pending.discard(k)
                nxt[0] = k + 1
                busy(work_us)
                commands.publish(encode_rotor_forces((1.0,) * 4, k * PERIOD_NS))
                if k + 1 == samples:
                    finish()

        def on_sensors(raw: bytes) -> None:
            k = sample_of(raw)
            if k == 0:
                span.update(cpu0=_cpu_s(), wall0=time.perf_counter())
            pending.add(k)
            control()

        def on_decision(raw: bytes) -> None:
            decided[0] = max(decided[0], sample_of(raw))
            control()

        subscribe(Odometry, topics.SENSORS, on_sensors)
        subscribe(DiagnosticArray, topics.FDD_DECISION, on_decision)
    else:
        decisions = publisher(DiagnosticArray, topics.FDD_DECISION)
        halves: dict[int, int] = {}

        def arrive(raw: bytes) -> None:
            k = sample_of(raw)
            if k == 0 and "cpu0" not in span:
                span.update(cpu0=_cpu_s(), wall0=time.perf_counter())
            if halves.pop(k, None) is None:
                halves[k] = 1
                return
            busy(work_us)
            decisions.publish(encode_decision(k * PERIOD_NS, (), (0.0,) * 4))
            if k + 1 == samples:
                finish()

        subscribe(Odometry, topics.SENSORS, arrive)
        subscribe(JointState, topics.ROTOR_COMMANDS, arrive)

    executor = make_executor("events")
    executor.add_node(node)
    if role == "sim":
        while sensors.get_subscription_count() < 2 or node.count_publishers(topics.ROTOR_COMMANDS.name) < 1:
            executor.spin_once(timeout_sec=0.05)
        time.sleep(0.5)  # every reader matched to every writer, not only these two counts
        span.update(cpu0=_cpu_s(), wall0=time.perf_counter())
        sensors.publish(encode_odometry([0.0] * 12, 0, None))
    executor.spin_until_future_complete(done, timeout_sec=120.0)
    print("RESULT " + json.dumps({"role": role, **span}), flush=True)
    time.sleep(0.5)  # let the last messages reach the others before this participant leaves
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


def _cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def relay(samples: int, work_us: float) -> dict:
    """One relay flight: RTF and CPU µs per sample per role."""
    with lease_domain_id() as lease:
        env = isolated_environment(lease.domain_id)
        procs = {
            role: subprocess.Popen(
                [sys.executable, __file__, "--role", role, "--samples", str(samples), "--work", str(work_us)], env=env, stdout=subprocess.PIPE, text=True
            )
            for role in ROLES
        }
        results = {}
        for role, proc in procs.items():
            out, _ = proc.communicate(timeout=180)
            line = next((row for row in out.splitlines() if row.startswith("RESULT ")), None)
            if proc.returncode != 0 or line is None:
                raise RuntimeError(f"relay role {role} failed (status {proc.returncode})")
            results[role] = json.loads(line[len("RESULT ") :])
    wall = results["sim"]["wall"]
    return {"rtf": samples * PERIOD_NS / 1e9 / wall, "cpu_us_per_sample": {role: r["cpu"] / samples * 1e6 for role, r in results.items()}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=5000, help="lockstep samples per flight (4 ms each)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--work", type=float, nargs="+", default=[0.0, 40.0], help="busy µs per role and sample, one flight set per value")
    parser.add_argument("--role", choices=ROLES, help=argparse.SUPPRESS)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    if args.role:
        run_role(args.role, args.samples, args.work[0])
        return 0
    rows = {work: [relay(args.samples, work) for _ in range(args.repeats)] for work in args.work}
    print(f"\nmulti-process relay, {args.samples} samples ({args.samples * PERIOD_NS / 1e9:g} s simulated), best of {args.repeats} (median)")
    print(f"  {'busy work per role':<22} {'RTF':>7} {'(median)':>9}   CPU µs per sample: " + "  ".join(ROLES))
    for work, runs in rows.items():
        rtfs = [r["rtf"] for r in runs]
        cpu = "  ".join(f"{statistics.median(r['cpu_us_per_sample'][role] for r in runs):>{len(role)}.0f}" for role in ROLES)
        print(f"  {f'{work:g} µs':<22} {max(rtfs):>7.2f} {statistics.median(rtfs):>9.2f}   {' ' * 19}{cpu}")
    if args.json:
        args.json.write_text(json.dumps({"samples": args.samples, "runs": {str(k): v for k, v in rows.items()}}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
