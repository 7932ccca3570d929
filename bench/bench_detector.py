"""Benchmark: the detector's per-sample cost, compiled against readable, on a flight's own inputs.

Run:  .venv/bin/python bench/bench_detector.py [--scenario default] [--duration 30] [--repeats 5] [--json FILE]

One harness flight (:func:`quad_bringup.harness.fly`, the shipped ``default``: ILOM on motor 3,
its first fault at 20 s and its return at 39 s) is flown once with its detector's inputs
recorded: every sensor reading and rotor command in the order the pipeline took them. They are
then fed, alternately, to

- **compiled**: :class:`~quad_fdd.pipeline.DetectorPipeline` as it runs (the observer kernels of
  :mod:`quad_fdd.observer_kernel`, the decision kernel of :mod:`quad_fdd.detector_kernel`);
- **readable** (the baseline, same run): both switched off, the numpy / Python forms;
- **detector only**: :meth:`FaultDetector.update <quad_fdd.detector.FaultDetector.update>`
  alone on the recorded residuals, compiled and readable.

Per row, best of ``--repeats`` (a ``gc.collect()`` before each), CPU time per sample
(``time.process_time``: the machine is shared) and the ratio readable / compiled. Every
output of every sample (estimates and decisions) is checked to be the same in both forms,
and the replay to be the flight's own decisions. The load average is printed before and after.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from _kernel_bench import kernels_off, shipped_scenario

from quad_bringup import harness
from quad_fdd import detector_kernel, observer_kernel
from quad_fdd.detector import FaultDetector
from quad_fdd.pipeline import DetectorPipeline, cores_from_parameters


def readable() -> contextlib.AbstractContextManager[None]:
    """The detector's kernels off (read by the cores at construction), restored on exit."""
    return kernels_off(observer_kernel, detector_kernel)


def recorded_flight(name: str, duration: float) -> tuple[dict[str, Any], list[tuple[str, int, Any]], Any]:
    """Fly the scenario; its detector parameters, inputs ("sensor"/"command", stamp [ns], value) in order, and streams."""
    sc, _ = shipped_scenario(name, duration)
    inputs: list[tuple[str, int, Any]] = []
    add_sensor, add_command = DetectorPipeline.add_sensor, DetectorPipeline.add_command

    def sensor(self: DetectorPipeline, stamp: int, state: Any) -> Any:
        inputs.append(("sensor", stamp, state))
        return add_sensor(self, stamp, state)

    def command(self: DetectorPipeline, stamp: int, forces: Any) -> Any:
        inputs.append(("command", stamp, forces))
        return add_command(self, stamp, forces)

    DetectorPipeline.add_sensor, DetectorPipeline.add_command = sensor, command  # type: ignore[method-assign]
    try:
        flight = harness.fly(sc)
    finally:
        DetectorPipeline.add_sensor, DetectorPipeline.add_command = add_sensor, add_command  # type: ignore[method-assign]
    params = {n: p["ros__parameters"] for n, p in sc.node_parameters(recording=False).items()}["quad_fdd"]
    return params, inputs, flight.streams


def replay(params: dict[str, Any], inputs: list[tuple[str, int, Any]]) -> tuple[list[Any], DetectorPipeline]:
    pipeline = DetectorPipeline(*cores_from_parameters(params, "bench"))
    done: list[Any] = []
    add_sensor, add_command = pipeline.add_sensor, pipeline.add_command
    for kind, stamp, value in inputs:
        if kind == "sensor":
            done += add_sensor(stamp, value)
        else:
            add_command(stamp, value)
    return done, pipeline


def best_cpu(run: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeats):
        gc.collect()
        t = time.process_time()
        out = run()
        best = min(best, time.process_time() - t)
    return best, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default", help="a shipped scenario's name (with the detector)")
    parser.add_argument("--duration", type=float, default=30.0, help="simulated seconds")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    print(f"load average before: {os.getloadavg()}  (cores: {os.cpu_count()})", flush=True)
    params, inputs, streams = recorded_flight(args.scenario, args.duration)
    replay(params, inputs[:200])  # warm-up: gain, caches
    with readable():
        replay(params, inputs[:200])
    rows: dict[str, float] = {}
    outputs: dict[str, Any] = {}
    for _ in range(args.repeats):  # interleaved, so that a change of the machine's load hits both forms alike
        cpu, (outputs["compiled"], pipeline) = best_cpu(lambda: replay(params, inputs), 1)
        rows["compiled"] = min(rows.get("compiled", float("inf")), cpu)
        with readable():
            cpu, (outputs["readable"], _) = best_cpu(lambda: replay(params, inputs), 1)
        rows["readable"] = min(rows.get("readable", float("inf")), cpu)
    samples = outputs["compiled"]
    identical = samples == outputs["readable"]
    faithful = [s.decision.faulty_motors for s in samples] == list(streams.faulty)
    # The detector alone: the commands the pipeline passed are those in force at each sample.
    config = pipeline.detector.config
    commands = {stamp: tuple(value) for kind, stamp, value in inputs if kind == "command"}
    stamps = [s.stamp_ns for s in samples]
    applied = [None] + [commands.get(stamp) for stamp in stamps[:-1]]
    rows_in = [(s.stamp_ns, s.estimate.residuals, s.estimate.state[5], c) for s, c in zip(samples, applied)]

    def alone() -> list[Any]:
        update = FaultDetector(config).update
        return [update(stamp, residuals, yaw, command) for stamp, residuals, yaw, command in rows_in]

    for _ in range(args.repeats):
        cpu, outputs["detector compiled"] = best_cpu(alone, 1)
        rows["detector compiled"] = min(rows.get("detector compiled", float("inf")), cpu)
        with readable():
            cpu, outputs["detector readable"] = best_cpu(alone, 1)
        rows["detector readable"] = min(rows.get("detector readable", float("inf")), cpu)
    identical &= outputs["detector compiled"] == outputs["detector readable"] == [s.decision for s in samples]
    n = len(samples)
    print(f"\n{args.scenario}: {args.duration:g} simulated s, {n} samples, best of {args.repeats}")
    print(f"{'':20s} {'us/sample':>10s}")
    for name, cpu in rows.items():
        print(f"{name:20s} {cpu / n * 1e6:10.2f}")
    ratio = rows["readable"] / rows["compiled"]
    ratio_detector = rows["detector readable"] / rows["detector compiled"]
    print(f"\npipeline readable / compiled (CPU): {ratio:.2f}x; detector alone: {ratio_detector:.2f}x")
    print(f"outputs identical: {identical}; the flight's own decisions: {faithful}")
    print(f"load average after: {os.getloadavg()}")
    if args.json:
        summary = {"scenario": args.scenario, "duration_s": args.duration, "samples": n, "us_per_sample": {k: v / n * 1e6 for k, v in rows.items()}}
        args.json.write_text(json.dumps({**summary, "ratio": ratio, "ratio_detector": ratio_detector, "identical": identical}, indent=2))
    return 0 if identical and faithful else 1


if __name__ == "__main__":
    sys.exit(main())
