"""Benchmark: real-time factor of the whole closed-loop graph, in-process and multi-process, per executor.

Run:  .venv/bin/python bench/bench_graph.py [--duration 20] [--repeats 2] [--kinds events single] [--json FILE]

The graph is the one ``quad run`` flies for a switched scenario minus the
recorder (a recorder row is added for the in-process events case): ``quad_sim``
(250 Hz control, 1 kHz physics, seeded noise), ``quad_fdd`` and ``quad_control``
(``ch6_ilom_inner``), lockstep, motor 3 lost over the middle third of the flight.

- **in-process**: :class:`quad_bringup.in_process.InProcessLaunch` (every node on one executor),
  messages on the intra-process bus (:mod:`quad_msgs_py.intra_process`, the default) or,
  for comparison, over DDS only;
- **multi-process**: :class:`quad_bringup.launcher.Launch` (one process per node), the
  executor chosen through ``QUADFT_EXECUTOR`` in the nodes' environment; once placed
  on CPUs by :func:`quad_bringup.launcher.pinned` (``quad run --pin``), events executor;
  and once with the recorder (the graph ``quad run`` flies). Each node process's CPU time
  per sample is printed too (``QUADFT_RUSAGE_DIR``): on a shared machine it varies far
  less than the wall-clock figures.

The real-time factor is the simulator's own: simulated seconds over wall seconds
from its first sample to its last (``SimNode.flight_wall_s``, also printed in its
log), so process start-up and discovery are not counted. Baseline, measured in
the same run: the same flight without ROS (:func:`quad_bringup.harness.fly`, the
nodes' cores in one loop), i.e. the Python work alone.

Per-step latencies (no ROS, best of 5 x 2000 calls): ``FlightController.step``
(outer + inner + supervisor), the detector pipeline per sample (observer correct,
decide, predict), the simulator's advance + sample, and the message conversions
each node does per sample.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from quad_bringup.in_process import InProcessLaunch
from quad_bringup.launcher import Launch, NodeSpec, pinned
from quad_bringup.run import graph
from quad_bringup.scenario import scenario_from_mapping
from quad_msgs_py.runtime import EXECUTOR_ENV, EXECUTORS, RUSAGE_ENV


def scenario(duration: float):
    third = duration / 3.0
    return scenario_from_mapping(
        {
            "name": "bench_graph",
            "duration_s": duration,
            "seed": 1,
            "controller": "switched",
            "inner_design": "ch6_ilom_inner",
            "reference": [[0, 0, 0, 0], [1.0, 0, 0, 0.3], [third, 0, 0, 0]],
            "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[third, 2 * third]]}],
        },
        "bench_graph",
    )


def nodes(duration: float, out: Path, recorder: bool) -> list[NodeSpec]:
    """The launch graph, without the recorder unless asked for."""
    return graph(scenario(duration), out / "bag" if recorder else None)


def in_process(duration: float, kind: str, recorder: bool = False, intra_process: bool = True) -> float:
    """Real-time factor of one in-process flight."""
    out = Path(tempfile.mkdtemp(prefix="bench_graph_"))
    try:
        launch = InProcessLaunch(nodes(duration, out, recorder), "quad_sim", out, timeout_s=600, executor_kind=kind, intra_process=intra_process)
        launch.run()
        sim = launch.instances["quad_sim"]
        return sim.sim.stamp_ns / 1e9 / sim.flight_wall_s
    finally:
        shutil.rmtree(out, ignore_errors=True)


_COMPLETED = re.compile(r"completed at t = ([0-9.]+) s in ([0-9.]+) s wall")


#: CPU µs per sample of each node process in the multi-process flights, by row (filled by :func:`multi_process`).
CPU_US: dict[str, list[dict[str, float]]] = {}


def multi_process(duration: float, kind: str, pin: bool = False, recorder: bool = False, row: str = "") -> float:
    """Real-time factor of one multi-process flight (read from the simulator's log); `pin`: :func:`quad_bringup.launcher.pinned`;
    `recorder`: with the recorder, as ``quad run`` flies. Each node's CPU time per sample (``QUADFT_RUSAGE_DIR``, all its
    threads, over its whole spin) goes to :data:`CPU_US` under `row`."""
    out = Path(tempfile.mkdtemp(prefix="bench_graph_"))
    previous = {name: os.environ.get(name) for name in (EXECUTOR_ENV, RUSAGE_ENV)}
    os.environ[EXECUTOR_ENV] = kind
    os.environ[RUSAGE_ENV] = str(out / "rusage")
    try:
        specs = nodes(duration, out, recorder)
        Launch(pinned(specs) if pin else specs, "quad_sim", out, timeout_s=600).run()
        log = (out / "logs" / "quad_sim.log").read_text()
        match = _COMPLETED.search(log)
        if match is None:
            tail = "\n".join(log.splitlines()[-8:])
            raise RuntimeError(f"multi-process flight did not complete; the simulator's log ended:\n{tail}")
        samples = round(float(match.group(1)) * 250) + 1
        usage = {f.stem: json.loads(f.read_text()) for f in sorted((out / "rusage").glob("*.json"))}
        CPU_US.setdefault(row, []).append({name: (u["user_s"] + u["system_s"]) / samples * 1e6 for name, u in usage.items()})
        return float(match.group(1)) / float(match.group(2))
    finally:
        for name, value in previous.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
        shutil.rmtree(out, ignore_errors=True)


def without_ros(duration: float) -> float:
    """Real-time factor of the same flight with no ROS: the harness (quad_bringup.harness), the nodes' cores in one loop."""
    from quad_bringup.harness import fly

    sc = scenario(duration)
    t0 = time.perf_counter()
    fly(sc)
    return duration / (time.perf_counter() - t0)


def controller():
    """The bench scenario's controller, built by the node's factory from the node's parameters."""
    from quad_control.configuration import build_flight_controller, controller_config_from_parameters

    params = scenario(10.0).node_parameters(recording=False)["quad_control"]["ros__parameters"]
    return build_flight_controller(controller_config_from_parameters(params))


def best_us(fn, n: int = 2000, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for k in range(n):
            fn(k)
        times.append((time.perf_counter() - t0) / n * 1e6)
    return min(times)


def latencies() -> dict[str, float]:
    """µs per call of each node's per-sample Python work, no ROS."""
    import numpy as np

    from quad_fdd.detector import FaultDetector
    from quad_fdd.observer import ActuatorObserver
    from quad_fdd.pipeline import DetectorPipeline
    from quad_msgs_py.cdr import decode_decision, decode_odometry, decode_rotor_forces, encode_decision, encode_odometry, encode_rotor_forces
    from quad_msgs_py.conversions import odometry_covariances
    from quad_sim.params import VehicleParams
    from quad_sim.sensors import NoiseSpec
    from quad_sim.simulation import SimConfig, Simulation

    ctl = controller()
    y = np.zeros(12)
    ticks = itertools.count()  # time keeps increasing across repeats

    def control(_k):
        k = next(ticks)
        ctl.step(k * 0.004, y, (3,) if (k // 500) % 2 else ())

    step = best_us(control)
    pipeline = DetectorPipeline(ActuatorObserver(VehicleParams(), NoiseSpec(), 0.004), FaultDetector())
    hover = (VehicleParams().hover_force,) * 4

    def fdd(_k):
        stamp = (next(ticks) + 1) * 4_000_000
        pipeline.add_sensor(stamp, y)
        pipeline.add_command(stamp, hover)

    fdd_us = best_us(fdd)
    sim = Simulation(SimConfig(duration_s=1e6))

    def advance(k):
        sim.submit(sim.stamp_ns, hover)
        sim.advance()
        sim.sample()

    covariances = odometry_covariances(NoiseSpec().variances())
    sensors = encode_odometry(y, 4_000_000, covariances)
    command = encode_rotor_forces(hover, 4_000_000)
    decision = encode_decision(4_000_000, (3,), (0.0, 0.0, -0.3, 0.0))
    return {
        "controller FlightController.step": step,
        "detector pipeline per sample": fdd_us,
        "simulator advance + sample (4 RK4 steps)": best_us(advance),
        "messages, simulator (encode Odometry, decode JointState)": best_us(lambda k: (encode_odometry(y, k, covariances), decode_rotor_forces(command))),
        "messages, controller (decode Odometry + decision, encode JointState)": best_us(
            lambda k: (decode_odometry(sensors), decode_decision(decision), encode_rotor_forces(hover, k))
        ),
        "messages, detector (decode Odometry + JointState, encode decision)": best_us(
            lambda k: (decode_odometry(sensors), decode_rotor_forces(command), encode_decision(k, (3,), (0.0, 0.0, -0.3, 0.0)))
        ),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds per flight")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--kinds", nargs="+", default=list(EXECUTORS), choices=EXECUTORS)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    rows: dict[str, list[float]] = {"no ROS (baseline: the Python work alone)": [without_ros(args.duration) for _ in range(args.repeats)]}
    for kind in args.kinds:
        rows[f"in-process, {kind}"] = [in_process(args.duration, kind) for _ in range(args.repeats)]
    rows["in-process, events, DDS only (no bus)"] = [in_process(args.duration, "events", intra_process=False) for _ in range(args.repeats)]
    rows["in-process, events, with the recorder"] = [in_process(args.duration, "events", recorder=True) for _ in range(args.repeats)]
    for kind in args.kinds:
        name = f"multi-process, {kind}"
        rows[name] = [multi_process(args.duration, kind, row=name) for _ in range(args.repeats)]
    name = "multi-process, events, pinned (--pin)"
    rows[name] = [multi_process(args.duration, "events", pin=True, row=name) for _ in range(args.repeats)]
    name = "multi-process, events, with the recorder"
    rows[name] = [multi_process(args.duration, "events", recorder=True, row=name) for _ in range(args.repeats)]
    base = max(rows["no ROS (baseline: the Python work alone)"])
    print(f"\nclosed-loop graph, {args.duration:g} s simulated per flight, best of {args.repeats} (median)")
    print(f"  {'':<44} {'RTF':>7} {'(median)':>9} {'/ baseline':>11}")
    for name, values in rows.items():
        print(f"  {name:<44} {max(values):>7.2f} {statistics.median(values):>9.2f} {max(values) / base:>11.3f}")
    for kind in args.kinds:
        if "events" in args.kinds and kind != "events":
            print(
                f"  events / {kind}: in-process {max(rows['in-process, events']) / max(rows[f'in-process, {kind}']):.2f}x, "
                f"multi-process {max(rows['multi-process, events']) / max(rows[f'multi-process, {kind}']):.2f}x"
            )
    print("\nmulti-process: CPU µs per sample of each node process (all its threads, its whole spin; median of the repeats)")
    for name, runs in CPU_US.items():
        nodes_cpu = sorted({node for run in runs for node in run})
        cells = "  ".join(f"{node} {statistics.median(run.get(node, 0.0) for run in runs):.0f}" for node in nodes_cpu)
        print(f"  {name:<44} {cells}")
    lat = latencies()
    print("\nper-sample Python work, no ROS (µs, best of 5 x 2000)")
    for name, us in lat.items():
        print(f"  {name:<48} {us:>8.1f}")
    budget = 4000.0 / 20.0
    print(f"  budget per 4 ms sample at 20x real time: {budget:.0f} µs for all of it, messages included")
    if args.json:
        args.json.write_text(json.dumps({"duration_s": args.duration, "rtf": rows, "cpu_us_per_sample": CPU_US, "latency_us": lat}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
