"""What the chapter-7 state-feedback designs share: the solution record, the Design they become, its checks.

Convention (seed 7.3): ``u = +K_sigma x~`` with the 9-state augmented model of
:func:`quad_control.gains.models.ch7_augmented_rotational`; sigma is chosen
by :mod:`quad_control.switching_rules` from the ``lyapunov/<mode>``
certificates (and ``mu`` for the relaxed rule). Frozen closed loops are
``A + B_j K_i`` for every controller i and vertex j.

Optional regularisation (not in the seed): ``pole_radius`` keeps every frozen
closed-loop pole in the disk ``|s| < r`` (the LMI region of Chilali and Gahinet,
imposed with the same S_i as the performance LMI, hence sufficient). The seed's
weights leave the rotor-force combination (1, -1, 1, -1) unpenalised and its
H-inf disturbance enters through B~_1, so the seed's problems approach their
infimum only with unbounded gains (the thesis's rho = 21.70 needs closed-loop
poles near -8000 rad/s); the radius makes the optimum attained and the gains
implementable at the inner-loop rate. ``None`` solves the seed's problem as printed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.models import ModeSet
from quad_control.synthesis import lmi
from quad_control.synthesis.augmented_model import WeightedPolytope
from quad_control.synthesis.certificates_ch7 import (
    CertificateError,
    Preconditioner,
    certificate_matrix,
    certificate_scalar,
    require_hurwitz,
    require_in_disk,
    require_negative_definite,
    require_positive_definite,
)
from quad_control.synthesis.line_search import SearchResult

FEEDBACK_CONVENTION = "u = +K_sigma x, sigma from certificates lyapunov/<mode> (seed 7.12 / 7.28)"


@dataclass(frozen=True)
class StateFeedbackSolution:
    """One solved LMI problem of chapter 7, in physical coordinates.

    Attributes
    ----------
    gains : tuple of numpy.ndarray
        K_i, shape (m, n) each [N per state unit].
    lyapunov : tuple of numpy.ndarray
        P_i = S_i^-1 (or X_i^-1), shape (n, n) each, symmetric positive definite.
    value : float
        The minimised bound (rho of (7.6), or the guaranteed H2 cost J of (7.72)).
    stats : quad_control.synthesis.lmi.SolveStats
    preconditioner : Preconditioner
        The solver coordinates it was solved (and is re-checked) in.
    """

    gains: tuple[np.ndarray, ...]
    lyapunov: tuple[np.ndarray, ...]
    value: float
    stats: lmi.SolveStats
    preconditioner: Preconditioner


def mu_of_pair(i: int, j: int, mu: float, mu_on_diagonal: bool) -> float:
    """The relaxation factor of the pair (controller i, vertex j).

    The seed's numbers (rho = 23.0568, J = 10.8578) come from imposing the
    mu-inequality on every pair, i = j included, as (7.74) prints it ("for all
    i, j"); (7.27) prints "i != j". On the diagonal the Metzler term is not needed
    (the S-procedure has multiplier 0 there), so ``mu_on_diagonal=False`` uses
    mu = 1 at i = j: valid and less conservative.
    """
    return mu if (i != j or mu_on_diagonal) else 1.0


def block_scales(poly: WeightedPolytope, gamma: float) -> tuple[float, float]:
    """Congruence factors (d_1, d_last) that balance the Lyapunov-Metzler LMIs.

    The first block row of (7.25)/(7.71) is of size gamma + ||A|| and the last
    (-S_j) of size 1 while the performance blocks are O(1); multiplying the first
    and last block rows and columns by ``d_1 = (gamma + ||A||)^-1/2`` and
    ``d_last = ||A||^-1/2`` is an exact congruence that lets Clarabel reach its
    tolerances over the whole gamma range (it stalls at ~1e-8 without it).
    """
    size = max(float(np.linalg.norm(poly.a, 2)), 1.0)
    return 1.0 / np.sqrt(gamma + size), 1.0 / np.sqrt(size)


def check_scalars(gamma: float, mu: float, pole_radius: float | None) -> None:
    """Refuse a non-positive gamma, mu < 1 or a non-positive pole radius (ValueError naming the setting)."""
    if not (np.isfinite(gamma) and gamma > 0):
        raise ValueError(f"gamma = {gamma!r}: expected a finite value > 0")
    if not (np.isfinite(mu) and mu >= 1.0):
        raise ValueError(f"mu = {mu!r}: expected a finite value >= 1 (1 = min-switching)")
    check_pole_radius(pole_radius)


def check_pole_radius(pole_radius: float | None) -> None:
    """Refuse a pole radius that is not None or a finite value > 0 rad/s."""
    if pole_radius is not None and not (np.isfinite(pole_radius) and pole_radius > 0):
        raise ValueError(f"pole_radius = {pole_radius!r}: expected a radius > 0 rad/s or None")


def disk_lmi(poly: WeightedPolytope, i: int, j: int, s, y, radius: float, bmat: Callable):
    """``[[-S_i, (A S_i + B_j Y_i) / r], [*, -S_i]] < 0``: poles of A + B_j K_i in ``|s| < r`` (cvxpy or numpy).

    The LMI region of Chilali and Gahinet for the disk centred at 0, divided by r.
    """
    closed = (poly.a @ s[i] + poly.b[j] @ y[i]) / radius
    return bmat([[-s[i], closed], [closed.T, -s[i]]])


def solver_variables(poly: WeightedPolytope, letter: str):
    """Named cvxpy variables ``<letter>_<mode>`` (n, n) symmetric and ``Y_<mode>`` (m, n)."""
    import cvxpy as cp

    s = [cp.Variable((poly.n, poly.n), symmetric=True, name=f"{letter}_{mode}") for mode in poly.modes]
    y = [cp.Variable((poly.m, poly.n), name=f"Y_{mode}") for mode in poly.modes]
    return s, y


def physical_solution(pre: Preconditioner, s, y, value: float, stats: lmi.SolveStats) -> StateFeedbackSolution:
    """K_i = Y_i S_i^-1 and P_i = S_i^-1 from solved cvxpy variables (solver coordinates) to physical ones."""
    gains, lyapunov = [], []
    for s_i, y_i in zip(s, y):
        s_val = 0.5 * (s_i.value + s_i.value.T)
        p_s = np.linalg.inv(s_val)
        gains.append(pre.gain_to_physical(np.linalg.solve(s_val, y_i.value.T).T))
        lyapunov.append(pre.lyapunov_to_physical(p_s))
    return StateFeedbackSolution(tuple(gains), tuple(lyapunov), float(value), stats, pre)


def stored_matrices(design: Design, n: int, m: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The gains K_i and Lyapunov matrices P_i a design stores, checked for shape and positive definiteness."""
    gains, lyapunov = [], []
    for mode in design.modes:
        p = certificate_matrix(design.certificates, f"lyapunov/{mode}", (n, n), design.name)
        require_positive_definite(p, f"{design.name}: certificates.lyapunov/{mode}")
        controller = design.controllers[mode]
        if controller.order or controller.d.shape != (m, n):
            raise CertificateError(f"{design.name}: controllers.{mode} must be a static {m}x{n} gain")
        gains.append(controller.d)
        lyapunov.append(p)
    return gains, lyapunov


def solver_matrices(pre: Preconditioner, gains, lyapunov) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Physical K_i, P_i mapped to the solver's ``S_i = P_s,i^-1``, ``Y_i = K_s,i S_i`` (to re-check the LMIs)."""
    s, y = [], []
    for k, p in zip(gains, lyapunov):
        s_i = np.linalg.inv(pre.lyapunov_to_solver(p))
        s.append(0.5 * (s_i + s_i.T))
        y.append(pre.gain_to_solver(k) @ s[-1])
    return s, y


def check_frozen_loops(what: str, modes, gains, poly: WeightedPolytope, pole_radius: float | None) -> None:
    """Every controller on every vertex: Hurwitz (and in the disk when the design claims one)."""
    for mode, k in zip(modes, gains):
        for j, vertex in enumerate(poly.modes):
            closed = poly.a + poly.b[j] @ k
            label = f"{what}: controller {mode} on vertex {vertex}"
            require_hurwitz(closed, label)
            if pole_radius is not None:
                require_in_disk(closed, pole_radius, label)


def check_pair_lmis(what: str, modes, build: Callable[[int, int], np.ndarray], label: str) -> None:
    """``build(i, j) < 0`` (numpy) for every pair; `label` names the seed equation."""
    for i in range(len(modes)):
        for j in range(len(modes)):
            require_negative_definite(build(i, j), f"{what}: {label} for (i, j) = ({modes[i]}, {modes[j]})")


def certified(check: Callable[[], None]) -> None:
    """Run a certificate check inside a line search: a failure makes the point "no value" (LmiInfeasible).

    Clarabel's tolerances are relative, so an 'optimal' solution of an LMI with
    large entries can miss the strictness margin; such a point is not certified
    and must not win the search.
    """
    try:
        check()
    except CertificateError as exc:
        raise lmi.LmiInfeasible(f"solution not certified: {exc}") from None


def switched_design(
    name: str,
    description: str,
    modeset: ModeSet,
    solution: StateFeedbackSolution,
    search: SearchResult,
    scalars: Mapping[str, float],
    seed_reference: Mapping[str, float],
    settings: Mapping,
) -> Design:
    """Assemble the :class:`Design` of a chapter-7 state-feedback solution.

    `scalars` (e.g. rho, gamma, mu) go both to ``achieved`` and, with the
    Lyapunov matrices, to ``certificates``; the line-search trace to ``settings``.
    """
    certificates: dict = {f"lyapunov/{mode}": p for mode, p in zip(modeset.modes, solution.lyapunov)}
    certificates.update(scalars)
    model_args = {"faulty_motor": settings["faulty_motor"], "degraded_effectiveness": settings["degraded_effectiveness"]}
    return Design(
        name=name,
        kind=DesignKind.SWITCHED_STATE_FEEDBACK,
        description=description,
        model=modeset.name,
        model_args=model_args,
        modes=modeset.modes,
        controllers={mode: StateSpace.gain(k) for mode, k in zip(modeset.modes, solution.gains)},
        achieved=dict(scalars),
        seed_reference=dict(seed_reference),
        certificates=certificates,
        settings={**settings, "feedback": FEEDBACK_CONVENTION, "line_search_trace": search.trace_as_lists(), "line_search_at_boundary": search.at_boundary},
        solver=lmi.solver_record(solution.stats),
    )


def check_model(design: Design, modeset: ModeSet) -> None:
    """The design was made for this model (name, modes)."""
    if design.model != modeset.name or tuple(design.modes) != tuple(modeset.modes):
        raise CertificateError(f"{design.name}: designed for model {design.model} {list(design.modes)}, given {modeset.name} {list(modeset.modes)}")
    certificate_scalar(design.certificates, "gamma", design.name)
