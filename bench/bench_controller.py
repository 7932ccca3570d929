"""Benchmark: the controller's per-sample cost, compiled against readable, on a flight's own inputs.

Run:  .venv/bin/python bench/bench_controller.py [--scenario default] [--duration 30] [--repeats 5] [--json FILE]

One harness flight (:func:`quad_bringup.harness.fly`, the shipped ``default``: ILOM on motor 3,
its first fault at 20 s and its return at 39 s) is flown once with its controller's inputs
recorded: every sensor reading and detector decision in the order the pipeline took them. They
are then fed, alternately, to a fresh

- **compiled**: :class:`~quad_control.pipeline.ControllerPipeline` as it runs (the kernels of
  :mod:`quad_control.kernels`: the inner loop's :func:`~quad_control.kernels.inner_step`, the
  outer PI's :func:`~quad_control.kernels.velocity_step`);
- **readable** (the baseline, same run): the kernels off, the numpy / Python forms.

Per row, best of ``--repeats`` (a ``gc.collect()`` before each), CPU time per sample
(``time.process_time``: the machine is shared), split into the whole pipeline and, by a second
replay (best of ``--repeats`` too) with :meth:`FlightController.step <quad_control.flight_controller.FlightController.step>`,
:meth:`InnerLoop.step <quad_control.inner_loop.InnerLoop.step>` and
:meth:`VelocityLoop.step <quad_control.outer_loop.VelocityLoop.step>` timed apiece (that
replay's own timer calls are subtracted, calibrated in the same run). Every answer (forces,
controller state, mode, switch, violations, verdicts) is checked to be the same in both forms
and the flight's own commands. The load average is printed before and after.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from _kernel_bench import kernels_off, shipped_scenario

from quad_bringup import harness
from quad_control import kernels
from quad_control.flight_controller import FlightController
from quad_control.inner_loop import InnerLoop
from quad_control.outer_loop import VelocityLoop
from quad_control.pipeline import ControllerPipeline

#: The methods timed apiece by the breakdown replay (outermost first).
SECTIONS = {"FlightController.step": (FlightController, "step"), "InnerLoop.step": (InnerLoop, "step"), "VelocityLoop.step": (VelocityLoop, "step")}


def readable() -> contextlib.AbstractContextManager[None]:
    """The controller's kernels off (read by the cores at construction), restored on exit."""
    return kernels_off(kernels)


def recorded_flight(name: str, duration: float) -> tuple[dict[str, Any], list[tuple[str, int, Any]], Any]:
    """Fly the scenario; its controller parameters, inputs ("sensor"/"decision", stamp [ns], value) in order, and streams."""
    sc, _ = shipped_scenario(name, duration)
    inputs: list[tuple[str, int, Any]] = []
    add_sensor, add_decision = ControllerPipeline.add_sensor, ControllerPipeline.add_decision

    def sensor(self: ControllerPipeline, stamp: int, state: Any) -> Any:
        inputs.append(("sensor", stamp, state))
        return add_sensor(self, stamp, state)

    def decision(self: ControllerPipeline, stamp: int, faulty: Any, residuals: Any = None) -> Any:
        inputs.append(("decision", stamp, (faulty, residuals)))
        return add_decision(self, stamp, faulty, residuals)

    ControllerPipeline.add_sensor, ControllerPipeline.add_decision = sensor, decision  # type: ignore[method-assign]
    try:
        flight = harness.fly(sc)
    finally:
        ControllerPipeline.add_sensor, ControllerPipeline.add_decision = add_sensor, add_decision  # type: ignore[method-assign]
    params = {n: p["ros__parameters"] for n, p in sc.node_parameters(recording=False).items()}["quad_control"]
    return params, inputs, flight.streams


def replay(params: dict[str, Any], inputs: list[tuple[str, int, Any]]) -> list[Any]:
    """Every answer of a fresh pipeline fed `inputs`."""
    pipeline = harness.controller_pipeline(params)
    answers: list[Any] = []
    add_sensor, add_decision = pipeline.add_sensor, pipeline.add_decision
    for kind, stamp, value in inputs:
        if kind == "sensor":
            answers += add_sensor(stamp, value)
        else:
            answers += add_decision(stamp, *value)
    return answers


@contextlib.contextmanager
def sections_timed(spent: dict[str, list[int]]) -> Iterator[None]:
    """Time each of :data:`SECTIONS`: ``spent[name] = [CPU ns, calls]``; restored on exit."""
    saved = {name: getattr(cls, method) for name, (cls, method) in SECTIONS.items()}
    clock = time.process_time_ns

    def timed(name: str, function: Callable[..., Any]) -> Callable[..., Any]:
        tally = spent[name]

        def call(*args: Any) -> Any:
            start = clock()
            out = function(*args)
            tally[0] += clock() - start
            tally[1] += 1
            return out

        return call

    for name, (cls, method) in SECTIONS.items():
        spent[name] = [0, 0]
        setattr(cls, method, timed(name, saved[name]))
    try:
        yield
    finally:
        for name, (cls, method) in SECTIONS.items():
            setattr(cls, method, saved[name])


def timer_cost_ns() -> float:
    """CPU ns one timed call adds (two clock reads and the wrapper), measured now."""
    clock, n = time.process_time_ns, 20000
    start = clock()
    for _ in range(n):
        a = clock()
        _ = clock() - a
    return (clock() - start) / n


def best_cpu(run: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeats):
        gc.collect()
        t = time.process_time()
        out = run()
        best = min(best, time.process_time() - t)
    return best, out


def answer_bytes(answers: list[Any]) -> tuple[bytes, bytes, list[Any]]:
    """Forces and states as bytes (every bit), and the rest of each answer."""
    forces = np.array([a.output.forces for a in answers]).tobytes()
    states = np.array([a.output.state for a in answers]).tobytes()
    rest = [(a.stamp_ns, a.fallback, a.output.mode, a.output.switched, a.output.violations, a.output.unrecoverable, a.output.motor) for a in answers]
    return forces, states, rest


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default", help="a shipped scenario's name")
    parser.add_argument("--duration", type=float, default=30.0, help="simulated seconds")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    print(f"load average before: {os.getloadavg()}  (cores: {os.cpu_count()})", flush=True)
    params, inputs, streams = recorded_flight(args.scenario, args.duration)
    replay(params, inputs[:200])  # warm-up: gain files, caches
    with readable():
        replay(params, inputs[:200])
    rows: dict[str, float] = {}
    outputs: dict[str, Any] = {}
    for _ in range(args.repeats):  # interleaved, so that a change of the machine's load hits both forms alike
        for form in ("compiled", "readable"):
            with readable() if form == "readable" else contextlib.nullcontext():
                cpu, outputs[form] = best_cpu(lambda: replay(params, inputs), 1)
            rows[form] = min(rows.get(form, float("inf")), cpu)
    compiled = answer_bytes(outputs["compiled"])
    identical = compiled == answer_bytes(outputs["readable"])
    faithful = compiled[0] == streams.commands.tobytes() and compiled[1] == streams.control.tobytes()
    n = len(outputs["compiled"])
    # The breakdown: each section's CPU time less its own timer calls and those of the sections it calls.
    breakdown: dict[str, dict[str, float]] = {}
    outer_calls = 0
    for _ in range(args.repeats):
        for form in ("compiled", "readable"):
            spent: dict[str, list[int]] = {}
            gc.collect()
            with readable() if form == "readable" else contextlib.nullcontext(), sections_timed(spent):
                replay(params, inputs)
            cost = timer_cost_ns()
            (top, n_top), (inner, n_inner), (outer, outer_calls) = (spent[name] for name in SECTIONS)
            sections = {
                "FlightController.step": (top - cost * (n_top + n_inner + outer_calls)) / n / 1e3,
                "InnerLoop.step": (inner - cost * n_inner) / n / 1e3,
                "VelocityLoop.step": (outer - cost * outer_calls) / n / 1e3,
            }
            best = breakdown.setdefault(form, sections)
            breakdown[form] = {name: min(best[name], us) for name, us in sections.items()}
    print(f"\n{args.scenario}: {args.duration:g} simulated s, {n} samples, best of {args.repeats}")
    print(f"{'us/sample':32s} {'compiled':>9s} {'readable':>9s} {'ratio':>6s}")
    us = {form: rows[form] / n * 1e6 for form in rows}
    print(f"{'ControllerPipeline (whole)':32s} {us['compiled']:9.2f} {us['readable']:9.2f} {us['readable'] / us['compiled']:5.2f}x")
    for name in SECTIONS:
        a, b = breakdown["compiled"][name], breakdown["readable"][name]
        print(f"{'  ' + name:32s} {a:9.2f} {b:9.2f} {b / a:5.2f}x")
    print(f"  (best of the breakdown replays, each section with what it calls; VelocityLoop.step: {outer_calls} calls, averaged per sample)")
    ratio = rows["readable"] / rows["compiled"]
    print(f"\npipeline readable / compiled (CPU): {ratio:.2f}x; answers identical: {identical}; the flight's own commands: {faithful}")
    print(f"load average after: {os.getloadavg()}")
    if args.json:
        summary = {"scenario": args.scenario, "duration_s": args.duration, "samples": n, "us_per_sample": us, "breakdown_us_per_sample": breakdown}
        args.json.write_text(json.dumps({**summary, "ratio": ratio, "identical": identical, "faithful": faithful}, indent=2))
    return 0 if identical and faithful else 1


if __name__ == "__main__":
    sys.exit(main())
