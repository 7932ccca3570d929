"""Line search over a prechosen scalar of an LMI problem (gamma of the Lyapunov-Metzler inequalities, epsilon).

The seed's chapter-7 conditions are LMIs only once the scalar gamma (and, for
output feedback, epsilon) is fixed; the seed finds them "by line search". Here:
evaluate a log-spaced grid, then refine by golden-section search on log(x)
between the grid neighbours of the best point. A grid point where the LMIs are
infeasible, or where the solver does not reach its tolerances, counts as
"no value" and is recorded as such (never silently dropped).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from quad_control.synthesis.lmi import LmiInfeasible

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class SearchResult:
    """Outcome of :func:`line_search`.

    Attributes
    ----------
    argument : float
        Best scalar found.
    value : float
        Objective there (rho, J, ...).
    solution : Any
        What `evaluate` returned with it.
    trace : tuple of (float, float or None)
        Every evaluated point in order, None where no certified value exists.
    at_boundary : bool
        The best point is an end of the grid: the optimum may lie beyond it.
    """

    argument: float
    value: float
    solution: Any
    trace: tuple[tuple[float, float | None], ...]
    at_boundary: bool

    def trace_as_lists(self) -> list[list[float | None]]:
        """The trace as nested lists (for a design's settings)."""
        return [[x, v] for x, v in self.trace]


def line_search(evaluate: Callable[[float], tuple[float, Any]], grid: Sequence[float], refine_steps: int = 0, what: str = "line search") -> SearchResult:
    """Minimise ``evaluate(x)[0]`` over positive `x`.

    Parameters
    ----------
    evaluate : callable
        ``x -> (value, solution)``; raises :class:`~quad_control.synthesis.lmi.LmiInfeasible`
        where the problem has no certified solution.
    grid : sequence of float
        Positive, strictly increasing points evaluated first.
    refine_steps : int
        Golden-section evaluations on log(x) in the bracket around the best grid
        point: 0 keeps the grid optimum, otherwise at least 2.
    what : str
        Name used in error messages.

    Raises
    ------
    LmiInfeasible
        If no point of the grid has a value (the message quotes the last failure).
    """
    grid = [float(x) for x in grid]
    if not grid or any(x <= 0 or not math.isfinite(x) for x in grid) or any(b <= a for a, b in zip(grid, grid[1:])):
        raise ValueError(f"{what}: grid {grid} must be positive, finite and strictly increasing")
    if refine_steps < 0 or refine_steps == 1:
        raise ValueError(f"{what}: refine_steps = {refine_steps!r}, expected 0 or >= 2")
    trace: list[tuple[float, float | None]] = []
    found: dict[float, tuple[float, Any]] = {}
    failures: list[str] = []

    def probe(x: float) -> float:
        try:
            value, solution = evaluate(x)
        except LmiInfeasible as exc:
            trace.append((x, None))
            failures.append(str(exc))
            return math.inf
        trace.append((x, float(value)))
        found[x] = (float(value), solution)
        return float(value)

    values = [probe(x) for x in grid]
    if not found:
        raise LmiInfeasible(f"{what}: no feasible point on the grid {grid} (last: {failures[-1]})")
    best = min(range(len(grid)), key=lambda k: values[k])
    if refine_steps and len(grid) > 1:
        lo = math.log(grid[max(best - 1, 0)])
        hi = math.log(grid[min(best + 1, len(grid) - 1)])
        inner_lo, inner_hi = hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo)
        f_lo, f_hi = probe(math.exp(inner_lo)), probe(math.exp(inner_hi))
        for _ in range(refine_steps - 2):
            if f_lo <= f_hi:
                hi, inner_hi, f_hi = inner_hi, inner_lo, f_lo
                inner_lo = hi - GOLDEN * (hi - lo)
                f_lo = probe(math.exp(inner_lo))
            else:
                lo, inner_lo, f_lo = inner_lo, inner_hi, f_hi
                inner_hi = lo + GOLDEN * (hi - lo)
                f_hi = probe(math.exp(inner_hi))
    argument = min(found, key=lambda x: found[x][0])
    value, solution = found[argument]
    return SearchResult(argument, value, solution, tuple(trace), len(grid) > 1 and argument in (grid[0], grid[-1]))
