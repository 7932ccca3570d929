"""Benchmark: lockstep throughput of the quad_sim node, single-threaded vs events executor.

Run:  .venv/bin/python bench/bench_sim_node.py [--duration 20] [--repeats 3] [--kinds single events]

For each executor kind, in one process on an isolated ROS graph
(``quad_msgs_py.testing.isolated_graph``: own context, leased domain id,
localhost-only discovery, Fast DDS):

1. **lockstep**: one ``SimNode`` (``duration_s`` simulated seconds, ``linger_s``
   0, default noise, 250 Hz control, 1 kHz physics) and a pilot node that
   answers every sensor sample with a rotor command (same pattern as the Pilot
   of ``ros2_ws/src/quad_sim/test/test_sim_node.py``). Reported: simulated
   seconds per wall second (real-time factor), control periods per wall second
   and µs per lockstep round trip (sample -> command -> advance -> next sample).
   The first second of simulated time is a warm-up and is not timed; each
   repeat is a fresh graph; best of the repeats (median also shown).
2. **ping-pong**: two trivial nodes bouncing a ``sensor_msgs/JointState`` (the
   rotor-command message, same QoS) back and forth: the bare per-message cost
   of rclpy + Fast DDS + the executor, i.e. the floor of a lockstep round trip.

And once, without ROS: the simulator's and the pilot's own Python work per
control period (plant advance, sensor model, message building and parsing),
and the cost of publishing each message type with no subscriber, so the report
can split a round trip into transport, simulation and message handling.

The graph is spun as the tests spin it (``InProcessGraph.spin_until``, i.e.
``executor.spin_once(timeout_sec=0.05)`` in a loop); the nodes in production
use the same kind of loop (``quad_msgs_py.runtime.run_node``).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
from _quadft_path import ensure_importable  # noqa: E402

IMPORT_SOURCE = ensure_importable()

import rclpy  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from quad_msgs_py import topics  # noqa: E402
from quad_msgs_py.conversions import (  # noqa: E402
    clock_message,
    forces_to_joint_state,
    joint_state_to_forces,
    ns_from_stamp,
    odometry_covariances,
    odometry_to_state,
    state_to_odometry,
)
from quad_msgs_py.testing import isolated_graph  # noqa: E402
from quad_sim.node import SimNode  # noqa: E402
from quad_sim.params import VehicleParams  # noqa: E402
from quad_sim.simulation import NS_PER_S, SimConfig, Simulation  # noqa: E402

HOVER = VehicleParams().hover_force
CONTROL_RATE_HZ = 250  # SimNode default
WARMUP_S = 1.0  # simulated seconds not timed at the start of each lockstep run
DISCOVERY_TIMEOUT_S = 30.0


# -- lockstep -------------------------------------------------------------------------


class Pilot(Node):
    """Answers each sensor sample with a deterministic rate-damping command; times the samples.

    A copy of the test Pilot's pattern (decode the Odometry, compute four forces,
    publish a JointState stamped with the sample's stamp), without the bad-command
    injection. With `subscribe_all` it also subscribes to ground truth, rotor
    forces and /clock, as an evaluator or recorder would.
    """

    def __init__(self, context, warmup_ns: int, subscribe_all: bool = False) -> None:
        super().__init__("bench_pilot", context=context)
        self.warmup_ns = warmup_ns
        self.count = 0  # samples received
        self.last_stamp = -1
        self.t_first = None  # perf_counter at the first timed sample (stamp == warmup_ns)
        self.t_last = None
        self.timed_rounds = 0
        self.pub = self.create_publisher(JointState, topics.ROTOR_COMMANDS.name, topics.rclpy_qos(topics.ROTOR_COMMANDS))
        self.create_subscription(Odometry, topics.SENSORS.name, self.on_sensor, topics.rclpy_qos(topics.SENSORS))
        self.extra = 0
        if subscribe_all:

            def count(_msg):
                self.extra += 1

            self.create_subscription(Odometry, topics.GROUND_TRUTH.name, count, topics.rclpy_qos(topics.GROUND_TRUTH))
            self.create_subscription(JointState, topics.ROTOR_FORCES.name, count, topics.rclpy_qos(topics.ROTOR_FORCES))
            self.create_subscription(Clock, topics.CLOCK.name, count, topics.rclpy_qos(topics.CLOCK))

    def on_sensor(self, msg: Odometry) -> None:
        now = time.perf_counter()
        stamp = ns_from_stamp(msg.header.stamp)
        if stamp <= self.last_stamp:
            raise RuntimeError(f"bench pilot: sample stamped {stamp} after {self.last_stamp} (lost or repeated)")
        self.last_stamp = stamp
        self.count += 1
        if stamp == self.warmup_ns:
            self.t_first = now
        elif stamp > self.warmup_ns:
            self.t_last = now
            self.timed_rounds += 1
        x = odometry_to_state(msg)
        p, q, r = x[3:6]
        k = 0.05
        forces = [HOVER + k * q - k * r, HOVER - k * p + k * r, HOVER - k * q - k * r, HOVER + k * p + k * r]
        self.pub.publish(forces_to_joint_state(forces, stamp))


def run_lockstep(kind: str, duration_s: float, subscribe_all: bool) -> dict:
    """One fresh graph, one full lockstep flight; wall time of the rounds after the warm-up."""
    periods = round(duration_s * CONTROL_RATE_HZ)
    warmup_ns = round(WARMUP_S * NS_PER_S)
    end_ns = round(duration_s * NS_PER_S)
    with isolated_graph(kind) as graph:
        sim = SimNode(
            context=graph.context,
            parameter_overrides=[Parameter("duration_s", value=float(duration_s)), Parameter("linger_s", value=0.0)],
        )
        pilot = Pilot(graph.context, warmup_ns, subscribe_all)
        graph.add(sim, pilot)
        t0 = time.perf_counter()
        graph.spin_until(lambda: pilot.count > 0, timeout_s=DISCOVERY_TIMEOUT_S)
        t_discovery = time.perf_counter() - t0
        graph.spin_until(lambda: sim.finished and pilot.last_stamp == end_ns, timeout_s=max(120.0, 0.05 * periods))
        if sim.sim.accepted != periods or sum(sim.sim.rejected.values()):
            raise RuntimeError(f"lockstep run: {sim.sim.accepted} commands accepted of {periods}, rejected {dict(sim.sim.rejected)}")
        wall = pilot.t_last - pilot.t_first
        rounds = pilot.timed_rounds
    return {
        "rounds": rounds,
        "wall_s": wall,
        "us_per_round": wall / rounds * 1e6,
        "periods_per_s": rounds / wall,
        "rtf": rounds / CONTROL_RATE_HZ / wall,
        "discovery_s": t_discovery,
    }


# -- ping-pong ------------------------------------------------------------------------


class Ponger(Node):
    def __init__(self, context) -> None:
        super().__init__("bench_ponger", context=context)
        qos = topics.rclpy_qos(topics.ROTOR_COMMANDS)
        self.pub = self.create_publisher(JointState, "/bench/pong", qos)
        self.create_subscription(JointState, "/bench/ping", self.pub.publish, qos)


class Pinger(Node):
    def __init__(self, context) -> None:
        super().__init__("bench_pinger", context=context)
        qos = topics.rclpy_qos(topics.ROTOR_COMMANDS)
        self.pub = self.create_publisher(JointState, "/bench/ping", qos)
        self.sub = self.create_subscription(JointState, "/bench/pong", self.on_pong, qos)
        self.remaining = 0
        self.received = 0

    def connected(self) -> bool:
        return self.pub.get_subscription_count() > 0 and self.sub.get_publisher_count() > 0

    def start(self, rounds: int) -> None:
        self.remaining, self.received = rounds, 0
        self.pub.publish(forces_to_joint_state([HOVER] * 4, 0))

    def on_pong(self, msg: JointState) -> None:
        self.received += 1
        self.remaining -= 1
        if self.remaining > 0:
            msg.header.stamp.nanosec = (msg.header.stamp.nanosec + 4_000_000) % NS_PER_S
            self.pub.publish(msg)


def run_pingpong(kind: str, rounds: int, repeats: int) -> list[float]:
    """µs per ping-pong round trip, one value per repeat (after a warm-up batch), same graph."""
    out = []
    with isolated_graph(kind) as graph:
        pinger, ponger = Pinger(graph.context), Ponger(graph.context)
        graph.add(pinger, ponger)
        graph.spin_until(pinger.connected, timeout_s=DISCOVERY_TIMEOUT_S)
        graph.spin_until(lambda: ponger.pub.get_subscription_count() > 0, timeout_s=DISCOVERY_TIMEOUT_S)
        for batch in range(repeats + 1):  # batch 0 is the warm-up
            n = max(250, rounds // 4) if batch == 0 else rounds
            t0 = time.perf_counter()
            pinger.start(n)
            graph.spin_until(lambda: pinger.remaining <= 0, timeout_s=120.0)
            wall = time.perf_counter() - t0
            if batch:
                out.append(wall / n * 1e6)
    return out


# -- per-period Python work without ROS -----------------------------------------------


def best_us(fn, n: int, repeats: int = 5) -> float:
    fn()
    gc.disable()
    try:
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            best = min(best, (time.perf_counter() - t0) / n)
    finally:
        gc.enable()
    return best * 1e6


def python_work(n: int) -> dict:
    """µs per control period of each piece of Python work the lockstep loop does, no transport."""
    sim = Simulation(SimConfig())
    cov, zero = odometry_covariances(sim.config.noise.variances()), odometry_covariances([0.0] * 12)
    hover = (HOVER,) * 4

    def advance_and_sample():
        sim.submit(sim.stamp_ns, hover)
        sim.advance()
        return sim.sample()

    sample = advance_and_sample()

    def build_messages():
        ns = sample.stamp_ns
        clock_message(ns)
        state_to_odometry(sample.measured, ns, cov)
        state_to_odometry(sample.true_state, ns, zero)
        forces_to_joint_state(sample.rotor_forces, ns)
        tuple((s.kind.value, s.effectiveness, s.stuck_force) for s in sample.fault_states)

    odom = state_to_odometry(sample.measured, sample.stamp_ns, cov)
    command = forces_to_joint_state(hover, sample.stamp_ns)

    def pilot_work():
        x = odometry_to_state(odom)
        p, q, r = x[3:6]
        forces = [HOVER + 0.05 * q, HOVER - 0.05 * p, HOVER - 0.05 * q, HOVER + 0.05 * p + r]
        forces_to_joint_state(forces, ns_from_stamp(odom.header.stamp))

    def parse_command():
        ns_from_stamp(command.header.stamp)
        joint_state_to_forces(command)

    return {
        "sim_advance_and_sample": best_us(advance_and_sample, n),
        "sim_build_messages": best_us(build_messages, n),
        "sim_parse_command": best_us(parse_command, n),
        "pilot_parse_and_answer": best_us(pilot_work, n),
    }


def publish_costs(n: int) -> dict:
    """µs per ``publish`` with no subscriber (serialisation + rmw), per message type of the loop."""
    sample_ns = 4_000_000
    cov = odometry_covariances([1e-4] * 12)
    msgs = {
        "Odometry": (Odometry, state_to_odometry([0.0] * 12, sample_ns, cov)),
        "JointState": (JointState, forces_to_joint_state([HOVER] * 4, sample_ns)),
        "Clock": (Clock, clock_message(sample_ns)),
    }
    out = {}
    with isolated_graph("single") as graph:
        node = Node("bench_publisher", context=graph.context)
        graph.add(node)
        for name, (kind, msg) in msgs.items():
            pub = node.create_publisher(kind, f"/bench/publish_{name.lower()}", 10)
            out[name] = best_us(lambda pub=pub, msg=msg: pub.publish(msg), n)
    return out


# -- report ---------------------------------------------------------------------------


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=20.0, help="simulated seconds per lockstep run (default 20)")
    ap.add_argument("--repeats", type=int, default=3, help="lockstep runs and ping-pong batches per executor (best reported)")
    ap.add_argument("--pingpong-rounds", type=int, default=5000, help="round trips per ping-pong batch")
    ap.add_argument("--kinds", nargs="+", default=["single", "events"], choices=["single", "events"])
    ap.add_argument("--subscribe-all", action="store_true", help="pilot also subscribes to ground truth, rotor forces and /clock")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    if args.duration <= WARMUP_S + 1.0:
        ap.error(f"--duration must exceed {WARMUP_S + 1.0} s (the first {WARMUP_S} s is a warm-up)")

    results: dict = {"lockstep": {}, "pingpong": {}}
    for kind in args.kinds:
        runs = [run_lockstep(kind, args.duration, args.subscribe_all) for _ in range(args.repeats)]
        results["lockstep"][kind] = runs
        results["pingpong"][kind] = run_pingpong(kind, args.pingpong_rounds, args.repeats)
    results["python_work_us"] = python_work(2000)
    results["publish_us"] = publish_costs(5000)

    print(f"bench_sim_node: Python {platform.python_version()}, rclpy on {rclpy.__file__.split('/site-packages/')[0]}, quad_sim from {IMPORT_SOURCE}")
    print(
        f"  lockstep: {args.duration:g} s simulated at {CONTROL_RATE_HZ} Hz control / 1 kHz physics, first {WARMUP_S:g} s "
        f"untimed, best of {args.repeats} fresh graphs; pilot subscribes to "
        f"{'sensors, ground truth, rotor forces, clock' if args.subscribe_all else 'sensors only'}"
    )
    print(f"  ping-pong: JointState round trips, {args.pingpong_rounds} per batch, best of {args.repeats} batches after a warm-up")
    print()
    print(f"  {'executor':<8} {'RTF (sim s / wall s)':>21} {'periods / s':>12} {'µs / round trip':>16} {'(median)':>9} {'ping-pong µs':>13} {'(median)':>9}")
    best = {}
    for kind in args.kinds:
        runs = results["lockstep"][kind]
        top = min(runs, key=lambda r: r["us_per_round"])
        med_us = statistics.median(r["us_per_round"] for r in runs)
        pp = results["pingpong"][kind]
        best[kind] = (top, min(pp))
        print(
            f"  {kind:<8} {top['rtf']:>21.2f} {top['periods_per_s']:>12.0f} {top['us_per_round']:>16.0f} {med_us:>9.0f} "
            f"{min(pp):>13.0f} {statistics.median(pp):>9.0f}"
        )
    print()
    if "single" in best and "events" in best:
        (s_top, s_pp), (e_top, e_pp) = best["single"], best["events"]
        print(f"  ratio events/single  throughput (RTF)      : {e_top['rtf'] / s_top['rtf']:.2f}")
        print(f"  ratio events/single  ping-pong rate        : {s_pp / e_pp:.2f}")
    work = results["python_work_us"]
    pub = results["publish_us"]
    sim_work = work["sim_advance_and_sample"] + work["sim_build_messages"] + work["sim_parse_command"]
    sim_publish = pub["Clock"] + 2 * pub["Odometry"] + pub["JointState"]
    print()
    print("  Python work per control period, no ROS (µs):")
    print(f"    sim: advance 4 ms (4 RK4 steps) + sensor sample : {work['sim_advance_and_sample']:7.1f}")
    print(f"    sim: build clock + 2 Odometry + JointState      : {work['sim_build_messages']:7.1f}")
    print(f"    sim: parse the command                          : {work['sim_parse_command']:7.1f}")
    print(f"    pilot: decode Odometry + build the command      : {work['pilot_parse_and_answer']:7.1f}")
    print(
        f"  publish with no subscriber (µs): Odometry {pub['Odometry']:.1f}, JointState {pub['JointState']:.1f}, "
        f"Clock {pub['Clock']:.1f}; the sim publishes clock + 2 Odometry + JointState = {sim_publish:.1f} per period"
    )
    print()
    for kind, (top, pp) in best.items():
        rt = top["us_per_round"]
        print(
            f"  {kind}: round trip {rt:.0f} µs = ping-pong floor {pp:.0f} ({pp / rt:.0%}) + sim Python work {sim_work:.0f} "
            f"({sim_work / rt:.0%}) + pilot work {work['pilot_parse_and_answer']:.0f} ({work['pilot_parse_and_answer'] / rt:.0%}) "
            f"+ extra publishes {sim_publish - pub['JointState']:.0f} + rest (executor, callbacks) "
            f"{rt - pp - sim_work - work['pilot_parse_and_answer'] - (sim_publish - pub['JointState']):.0f}"
        )
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
