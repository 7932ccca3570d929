"""Index of the chapter-7 designs and their comparison with the seed's reported numbers.

``python -m quad_control.synthesis.ch7`` runs every design twice -- as the seed
posed it (its gamma/eps, no pole radius) and with this project's defaults (line
search, pole radius) -- and prints what each achieves beside the seed's value,
with the solve time. ``--quick`` skips the line searches (seed settings only).

:data:`ENTRIES` lists ``(name, build, verify)`` references in the form the
design registry (:mod:`quad_control.gains.registry`) takes.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from quad_control.gains.design import Design
from quad_control.synthesis import output_feedback_ch7, switched_h2, switched_hinf
from quad_sim.params import VehicleParams

_H = "quad_control.synthesis.switched_hinf"
_H2 = "quad_control.synthesis.switched_h2"
_OF = "quad_control.synthesis.output_feedback_ch7"

ENTRIES: tuple[tuple[str, str, str], ...] = (
    ("ch7_switched_hinf_min", f"{_H}:design_ch7_switched_hinf_min", f"{_H}:verify_switched_hinf"),
    ("ch7_switched_hinf_relaxed", f"{_H}:design_ch7_switched_hinf_relaxed", f"{_H}:verify_switched_hinf"),
    ("ch7_switched_h2_min", f"{_H2}:design_ch7_switched_h2_min", f"{_H2}:verify_switched_h2"),
    ("ch7_switched_h2_relaxed", f"{_H2}:design_ch7_switched_h2_relaxed", f"{_H2}:verify_switched_h2"),
    ("ch7_robust_h2_constant", f"{_H2}:design_ch7_robust_h2_constant", f"{_H2}:verify_robust_h2_constant"),
    ("ch7_switched_hinf_output_feedback", f"{_OF}:design_ch7_switched_hinf_output_feedback", f"{_OF}:verify_switched_hinf_output_feedback"),
)

DESIGNS: dict[str, Callable[[VehicleParams, Mapping | None], Design]] = {
    "ch7_switched_hinf_min": switched_hinf.design_ch7_switched_hinf_min,
    "ch7_switched_hinf_relaxed": switched_hinf.design_ch7_switched_hinf_relaxed,
    "ch7_switched_h2_min": switched_h2.design_ch7_switched_h2_min,
    "ch7_switched_h2_relaxed": switched_h2.design_ch7_switched_h2_relaxed,
    "ch7_robust_h2_constant": switched_h2.design_ch7_robust_h2_constant,
    "ch7_switched_hinf_output_feedback": output_feedback_ch7.design_ch7_switched_hinf_output_feedback,
}

DEFAULT_SPECS: dict[str, dict] = {**switched_hinf.DEFAULT_SPECS, **switched_h2.DEFAULT_SPECS, **output_feedback_ch7.DEFAULT_SPECS}

# The seed's own problems: its gamma (and eps), no line search, no pole radius.
SEED_PROBLEMS: dict[str, dict] = {
    "ch7_switched_hinf_min": {"gamma_grid": [400.0], "refine_steps": 0, "pole_radius": None},
    "ch7_switched_hinf_relaxed": {"gamma_grid": [100.0], "refine_steps": 0, "pole_radius": None},
    "ch7_switched_h2_min": {"gamma_grid": [200.0], "refine_steps": 0, "pole_radius": None},
    "ch7_switched_h2_relaxed": {"gamma_grid": [20.0], "refine_steps": 0, "pole_radius": None},
    "ch7_robust_h2_constant": {"pole_radius": None},
    "ch7_switched_hinf_output_feedback": {"gamma_grid": [700.0], "epsilon_grid": [0.063], "refine_steps": 0},
}


@dataclass(frozen=True)
class Comparison:
    """One design's headline number beside the seed's."""

    name: str
    quantity: str
    seed: float
    achieved: float
    scalars: Mapping[str, float]
    seconds: float

    @property
    def difference(self) -> float:
        """Relative difference to the seed [%]."""
        return 100.0 * (self.achieved - self.seed) / self.seed


def compare(params: VehicleParams, names: Sequence[str] | None = None, seed_problem: bool = True) -> list[Comparison]:
    """Build designs (the seed's problems, or the defaults) and compare their headline number with the seed's."""
    rows = []
    for name in names or list(DESIGNS):
        start = time.perf_counter()
        design = DESIGNS[name](params, SEED_PROBLEMS[name] if seed_problem else None)
        seconds = time.perf_counter() - start
        quantity = next(q for q in ("rho", "J", "h2_norm") if q in design.seed_reference)
        scalars = {k: float(v) for k, v in design.achieved.items() if k != quantity}
        rows.append(Comparison(name, quantity, float(design.seed_reference[quantity]), float(design.achieved[quantity]), scalars, seconds))
    return rows


def format_rows(rows: Sequence[Comparison], title: str) -> str:
    """A plain-text table of :func:`compare` rows."""
    lines = [title, f"{'design':36s} {'qty':7s} {'seed':>8s} {'ours':>9s} {'diff':>8s} {'time':>7s}  settings"]
    for r in rows:
        extra = ", ".join(f"{k}={v:.4g}" for k, v in r.scalars.items())
        lines.append(f"{r.name:36s} {r.quantity:7s} {r.seed:8.4g} {r.achieved:9.5g} {r.difference:+7.1f}% {r.seconds:6.1f}s  {extra}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Print the comparison tables; exit status 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only the seed's own problems (no line searches)")
    parser.add_argument("designs", nargs="*", help=f"designs to run (default: all of {', '.join(DESIGNS)})")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.designs) - set(DESIGNS))
    if unknown:
        parser.error(f"unknown design(s) {unknown}; known: {sorted(DESIGNS)}")
    names = args.designs or None
    params = VehicleParams()
    print(format_rows(compare(params, names, seed_problem=True), "The seed's problems (its gamma/eps, no pole radius):"))
    if not args.quick:
        print()
        print(format_rows(compare(params, names, seed_problem=False), "Defaults (line search, pole radius where applicable):"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
