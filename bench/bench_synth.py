"""Synthesis time: every design of designs.yaml, against python-control's mixsyn-style hinfsyn in the same run.

Baseline: ``control.hinfsyn`` (python-control 0.10.2 -> SLICOT SB10AD) on the
chapter-5 generalised plant (Table 5.2 weights, the same 0.01 1/s shift the
Glover-Doyle design uses) -- what a user of python-control would run for the
full-order design. Prints seconds per design, the total, and ratios to it.

Run: ``.venv/bin/python bench/bench_synth.py [--repeats N]`` (needs the repo venv).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import control

from quad_control.gains.models import attitude_altitude
from quad_control.gains.registry import builder, load_specs
from quad_control.synthesis import ch5_designs
from quad_control.synthesis.cli import SPECS_FILE, synthesise
from quad_control.synthesis.full_order import shifted_plant
from quad_control.synthesis.weights import weights_from_spec
from quad_sim.params import VehicleParams


def time_hinfsyn(params: VehicleParams, repeats: int) -> float:
    spec = ch5_designs.DEFAULT_SPECS["ch5_glover_doyle"]
    model = attitude_altitude(params).models[0]
    weights = weights_from_spec([spec["weights"][o] for o in model.outputs], spec["w2"], len(model.inputs))
    plant = shifted_plant(model, weights, spec["min_decay"])
    system = control.ss(*plant.matrices())
    n_w, n_u, n_z, n_v = plant.dims
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        _, _, gamma, _ = control.hinfsyn(system, n_v, n_u)
        best = min(best, time.perf_counter() - t0)
    print(f"  baseline control.hinfsyn on the ch5 plant: {best:.2f} s (gamma {gamma:.4f})")
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="best of N for each design (default 1)")
    args = parser.parse_args()
    params = VehicleParams()
    specs = load_specs(SPECS_FILE)
    print(f"bench_synth: python-control {control.__version__}, {len(specs)} designs, best of {args.repeats}")
    baseline = time_hinfsyn(params, max(1, args.repeats))
    total = 0.0
    print(f"  {'design':28s} {'seconds':>8s} {'/ hinfsyn':>10s}")
    for name, spec in specs.items():
        best = float("inf")
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            builder(name)(params, spec)
            best = min(best, time.perf_counter() - t0)
        total += best
        print(f"  {name:28s} {best:8.2f} {best / baseline:10.2f}")
    print(f"  {'total, one after another':28s} {total:8.2f} {total / baseline:10.2f}")
    # What `quad synth` does: the independent designs on both cores.
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        synthesise(list(specs), specs, params, Path(tmp), progress=lambda _: None, jobs=2)
        wall = time.perf_counter() - t0
    verdict = "MET" if wall < 60 else ("over target" if wall < 120 else "DEFECT (> 2 min)")
    print(f"  {'quad synth --jobs 2 (wall)':28s} {wall:8.2f} {wall / baseline:10.2f}   target < 60 s: {verdict}")


if __name__ == "__main__":
    main()
