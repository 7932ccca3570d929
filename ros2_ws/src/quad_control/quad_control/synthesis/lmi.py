"""LMI hygiene shared by every semidefinite design (cvxpy + Clarabel).

- One solver, explicit tolerances: Clarabel with :data:`TOLERANCES`.
- Strict inequalities ``M < 0`` are imposed as ``M <= -MARGIN I``, with the margin
  tied to the tolerances (100x the feasibility tolerance), so a reported solution
  satisfies the strict inequality by more than the solver's own error.
- Status is checked: anything but ``optimal`` raises :class:`LmiInfeasible`.
- :func:`solver_record` gives the solver name, version and status for gain files
  (timings go to the report, so gain files stay reproducible).
- Certificates are re-verified with numpy (:func:`max_eig`, :func:`is_pd`, from
  :mod:`quad_control.gains.matrix_checks`, which the gain-file loader uses too) from the
  stored matrices, never by trusting the solver.
"""

from __future__ import annotations

from dataclasses import dataclass

from quad_control.gains.matrix_checks import is_pd, max_eig

__all__ = ["MARGIN", "SOLVER", "TOLERANCES", "LmiInfeasible", "SolveStats", "is_pd", "max_eig", "solve", "solver_record", "sym"]

SOLVER = "CLARABEL"
TOLERANCES = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9, "max_iter": 500}
MARGIN = 1e-7  # strictness margin of "< 0" constraints, 100x tol_feas


class LmiInfeasible(ArithmeticError):
    """The LMI problem has no (strictly) feasible point, or the solver failed; the message says which."""


@dataclass(frozen=True)
class SolveStats:
    """What a solve reported."""

    status: str
    iterations: int
    solve_time_s: float
    objective: float


def sym(m):
    """Symmetric part of a cvxpy expression or array, ``(M + M') / 2`` (cvxpy needs it for PSD constraints)."""
    return 0.5 * (m + m.T)


def solve(problem, name: str) -> SolveStats:
    """Solve a cvxpy problem with Clarabel at :data:`TOLERANCES`; raise unless optimal."""
    import cvxpy as cp

    try:
        problem.solve(solver=SOLVER, **TOLERANCES)
    except cp.error.SolverError as exc:
        raise LmiInfeasible(f"{name}: solver {SOLVER} failed: {exc}") from None
    if problem.status != cp.OPTIMAL:
        raise LmiInfeasible(f"{name}: {SOLVER} status '{problem.status}' (expected 'optimal')")
    stats = problem.solver_stats
    return SolveStats(problem.status, int(stats.num_iters or 0), float(stats.solve_time or 0.0), float(problem.value if problem.value is not None else 0.0))


def solver_record(stats: SolveStats | None = None) -> dict:
    """Solver provenance for a gain file: names, versions, tolerances, status (no timings)."""
    import clarabel
    import cvxpy

    record = {
        "solver": SOLVER.lower(),
        "clarabel_version": clarabel.__version__,
        "cvxpy_version": cvxpy.__version__,
        "tolerances": dict(TOLERANCES),
        "strictness_margin": MARGIN,
    }
    if stats is not None:
        record.update({"status": stats.status, "iterations": stats.iterations})
    return record
