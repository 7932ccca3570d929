"""Benchmark: the harness's real-time factor per core, compiled per-sample path against the readable one.

Run:  .venv/bin/python bench/bench_harness.py [--scenario default] [--duration S] [--repeats 3] [--json FILE]

One scenario (default: the shipped ``default``, 125 s, ILOM on motor 3 with the detector)
flown by :func:`quad_bringup.harness.fly` in this process, alternately:

- **compiled**: as it runs (the observer, controller and ``Odometry`` kernels of
  :mod:`quad_fdd.observer_kernel`, :mod:`quad_control.kernels`, :mod:`quad_bringup.wire_kernel`;
  the plant's RK4 kernel in both rows);
- **readable** (the baseline, same run): every one of those kernels off, the cores'
  numpy / Python forms, as ``test_compiled_golden.py`` flies them;
- **fdd off** (detector section): only the detector's kernels off (observer and decisions,
  :mod:`quad_fdd.detector_kernel`), the rest compiled: the compiled detector's share of a flight;
- **ctl off** (controller section): only the controller's kernels off (:mod:`quad_control.kernels`),
  the rest compiled: the compiled controller's share (``bench_controller.py`` times it alone).

Both flights are checked to give the same streams byte for byte. Per row, best of
``--repeats``: the real-time factor per core, simulated seconds over the process's CPU
seconds (``time.process_time``: on a shared, loaded machine the wall time measures the
neighbours too), and the wall-clock one. Ratio: compiled over readable. The load average
is printed before and after. Imports, the Numba cache and the gain files are warmed by one
short flight before timing.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from _kernel_bench import kernels_off, shipped_scenario

from quad_bringup import harness, wire_kernel
from quad_control import kernels
from quad_fdd import detector_kernel, observer_kernel


@contextlib.contextmanager
def readable():
    """Every per-sample kernel off (read by the cores at construction), restored on exit."""
    saved = observer_kernel.ENABLED, kernels.ENABLED, harness.wire_state, wire_kernel.wire_states
    observer_kernel.ENABLED = kernels.ENABLED = False
    harness.wire_state = harness._wire_state_readable
    wire_kernel.wire_states = lambda states, fallback: np.array([fallback(x) for x in states]).reshape(-1, 12)
    try:
        yield
    finally:
        observer_kernel.ENABLED, kernels.ENABLED, harness.wire_state, wire_kernel.wire_states = saved


def readable_detector() -> contextlib.AbstractContextManager[None]:
    """Detector section: only the detector's kernels off (observer and decision logic), restored on exit."""
    return kernels_off(observer_kernel, detector_kernel)


def readable_controller() -> contextlib.AbstractContextManager[None]:
    """Controller section: only the controller's kernels off, restored on exit."""
    return kernels_off(kernels)


def timed(sc) -> tuple[float, float, harness.HarnessFlight]:
    """(CPU seconds, wall seconds, flight) of one harness flight."""
    cpu, wall = time.process_time(), time.perf_counter()
    flight = harness.fly(sc)
    return time.process_time() - cpu, time.perf_counter() - wall, flight


def same(a: harness.HarnessFlight, b: harness.HarnessFlight) -> bool:
    names = ("stamps_ns", "measured", "truth", "rotor_forces", "commands", "control", "decision_residuals", "estimated_forces")
    return all(getattr(a.streams, n).tobytes() == getattr(b.streams, n).tobytes() for n in names) and a.log.truth.tobytes() == b.log.truth.tobytes()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default", help="a shipped scenario's name")
    parser.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    sc, duration = shipped_scenario(args.scenario, args.duration)
    print(f"load average before: {os.getloadavg()}  (cores: {os.cpu_count()})", flush=True)
    harness.fly(shipped_scenario(args.scenario, 1.0)[0])  # warm-up
    with readable():
        harness.fly(shipped_scenario(args.scenario, 1.0)[0])
    best = {"compiled": (float("inf"), float("inf")), "readable": (float("inf"), float("inf"))}
    identical = True
    for _ in range(args.repeats):
        cpu, wall, compiled = timed(sc)
        best["compiled"] = min(best["compiled"], (cpu, wall))
        with readable():
            cpu, wall, reference = timed(sc)
        best["readable"] = min(best["readable"], (cpu, wall))
        identical &= same(compiled, reference)
        # Detector section: the same flight with the readable detector only.
        with readable_detector():
            cpu, wall, reference = timed(sc)
        best["fdd off"] = min(best.get("fdd off", (float("inf"), float("inf"))), (cpu, wall))
        identical &= same(compiled, reference)
        # Controller section: the same flight with the readable controller only.
        with readable_controller():
            cpu, wall, reference = timed(sc)
        best["ctl off"] = min(best.get("ctl off", (float("inf"), float("inf"))), (cpu, wall))
        identical &= same(compiled, reference)
    rows = {}
    print(f"\n{args.scenario}: {duration:g} simulated s, best of {args.repeats}")
    print(f"{'':10s} {'CPU s':>8s} {'RTF/core':>9s} {'wall s':>8s} {'RTF wall':>9s}")
    for name, (cpu, wall) in best.items():
        rows[name] = {"cpu_s": cpu, "wall_s": wall, "rtf_per_core": duration / cpu, "rtf_wall": duration / wall}
        print(f"{name:10s} {cpu:8.2f} {duration / cpu:8.1f}x {wall:8.2f} {duration / wall:8.1f}x")
    ratio = best["readable"][0] / best["compiled"][0]
    print(f"\ncompiled / readable (CPU): {ratio:.2f}x; streams identical: {identical}")
    print(f"detector section: compiled / fdd off (CPU): {best['fdd off'][0] / best['compiled'][0]:.2f}x")
    print(f"controller section: compiled / ctl off (CPU): {best['ctl off'][0] / best['compiled'][0]:.2f}x")
    print(f"load average after: {os.getloadavg()}")
    if args.json:
        args.json.write_text(json.dumps({"scenario": args.scenario, "duration_s": duration, "rows": rows, "ratio": ratio, "identical": identical}, indent=2))
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
