"""Switched H-inf state feedback for the undetected LOE polytope: seed Theorems 7.3.2 and 7.3.3 (7.5.1).

For controller i and vertex j, with S_i > 0, Y_i, rho and the prechosen gamma
(Remark 8: one gamma for all i), mu (1 for min-switching)::

    [[He(A S_i + B_j Y_i) - gamma S_i,  H,        (E_i S_i + F_i Y_i)',  c S_i],
     [H',                               -rho I,   G_i',                  0    ],
     [E_i S_i + F_i Y_i,                G_i,      -I,                    0    ],
     [c S_i,                            0,        0,                     -S_j ]]  < 0,   c = sqrt(gamma mu)

which is (7.25) (mu = 1) or (7.27) after the congruence diag(I, I, I, 1/sqrt(gamma mu))
(the printed last block gamma mu S_i / -gamma mu S_j is badly scaled for large gamma).
Unlike the H2 LMIs, this one is not balanced further with
:func:`~quad_control.synthesis.switched_state_feedback.block_scales`: measured on
the seed's problem over gamma in [10, 1000], balancing made Clarabel stop short
of its tolerances at more grid points (9 of 24 solved instead of 18 of 24).
Then ``K_i = Y_i S_i^-1``, ``P_i = S_i^-1`` and, for every w in L2 and x(0) = 0,
``||z||^2 < rho ||w||^2`` (7.6): rho is a bound on the *squared* H-inf norm of the
switched closed loop, minimised here for each gamma of a line search.

Seed (7.5.1): rho = 21.70 at gamma = 400 (min-switching); rho = 23.0568 at
gamma = 100 with mu = 1.09 (relaxed). See :data:`DEFAULT_SPECS` for the settings
and :mod:`quad_control.synthesis.switched_state_feedback` for the pole-radius
regularisation that the defaults add.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from quad_control.gains.design import Design
from quad_control.gains.models import ModeSet, ch7_augmented_rotational
from quad_control.synthesis import lmi
from quad_control.synthesis.augmented_model import WeightedPolytope, merge_spec, seed_hinf_weights, weighted_polytope, with_thrust_row_weight
from quad_control.synthesis.certificates_ch7 import (
    CertificateError,
    Preconditioner,
    candidate_scalings,
    certificate_scalar,
    require_equal,
    solve_preconditioned,
)
from quad_control.synthesis.line_search import line_search
from quad_control.synthesis.switched_state_feedback import (
    StateFeedbackSolution,
    certified,
    check_frozen_loops,
    check_model,
    check_pair_lmis,
    check_scalars,
    disk_lmi,
    mu_of_pair,
    physical_solution,
    solver_matrices,
    solver_variables,
    stored_matrices,
    switched_design,
)
from quad_sim.params import VehicleParams

_COMMON = {
    "faulty_motor": 3,
    "degraded_effectiveness": 0.5,  # k_{3,2} of 7.2
    "g2_factor": 0.05,  # (7.89) "0.0.5"
    "f_reading": "repeat",  # (7.87): 9-row F~
    "pole_radius": 200.0,  # rad/s; None = the seed's unregularised problem
    "thrust_row_faulty_factor": None,  # None = the seed's F; see augmented_model.with_thrust_row_weight
    "gamma_grid": [10.0, 30.0, 100.0, 200.0, 400.0, 1000.0],
    "refine_steps": 3,
}

DEFAULT_SPECS: dict[str, dict] = {
    "ch7_switched_hinf_min": dict(_COMMON),
    "ch7_switched_hinf_relaxed": {**_COMMON, "mu": 1.09, "mu_on_diagonal": True},
}

SEED_REFERENCE: dict[str, dict[str, float]] = {
    "ch7_switched_hinf_min": {"rho": 21.70, "gamma": 400.0},
    "ch7_switched_hinf_relaxed": {"rho": 23.0568, "gamma": 100.0, "mu": 1.09},
}


def hinf_lmi(poly: WeightedPolytope, i: int, j: int, s, y, rho, gamma: float, mu_ij: float, bmat: Callable):
    """The (i, j) inequality (7.25)/(7.27), scaled as in the module notes; cvxpy (``cp.bmat``) or numpy (``np.block``)."""
    n, q, p = poly.n, poly.q, poly.p
    closed = poly.a @ s[i] + poly.b[j] @ y[i]
    z = poly.e[i] @ s[i] + poly.f[i] @ y[i]
    c = np.sqrt(gamma * mu_ij)
    return bmat(
        [
            [closed + closed.T - gamma * s[i], poly.h, z.T, c * s[i]],
            [poly.h.T, -rho * np.eye(q), poly.g[i].T, np.zeros((q, n))],
            [z, poly.g[i], -np.eye(p), np.zeros((p, n))],
            [c * s[i], np.zeros((n, q)), np.zeros((n, p)), -s[j]],
        ]
    )


def solve_switched_hinf(
    poly: WeightedPolytope, pre: Preconditioner, gamma: float, mu: float = 1.0, mu_on_diagonal: bool = True, pole_radius: float | None = None
) -> StateFeedbackSolution:
    """Minimise rho subject to (7.25) (mu = 1) or (7.27) (mu > 1) at fixed gamma.

    Parameters
    ----------
    poly : WeightedPolytope
        Plant and weights in physical coordinates.
    pre : Preconditioner
        Solver coordinates (see :mod:`quad_control.synthesis.certificates_ch7`).
    gamma : float
        Metzler scalar gamma > 0 [1/s].
    mu : float
        Relaxation factor >= 1 of the relaxed min-switching rule (7.28).
    mu_on_diagonal : bool
        See :func:`~quad_control.synthesis.switched_state_feedback.mu_of_pair`.
    pole_radius : float or None
        Closed-loop pole disk radius [rad/s], or None.

    Raises
    ------
    LmiInfeasible
        Infeasible at this gamma, or the solver did not reach its tolerances.
    """
    import cvxpy as cp

    check_scalars(gamma, mu, pole_radius)
    ps = pre.polytope(poly)
    s, y = solver_variables(ps, "S")
    rho = cp.Variable(name="rho")
    constraints = []
    count = len(ps.modes)
    for i in range(count):
        for j in range(count):
            m = hinf_lmi(ps, i, j, s, y, rho, gamma, mu_of_pair(i, j, mu, mu_on_diagonal), cp.bmat)
            constraints.append(lmi.sym(m) << -lmi.MARGIN * np.eye(m.shape[0]))
            if pole_radius is not None:
                d = disk_lmi(ps, i, j, s, y, pole_radius, cp.bmat)
                constraints.append(lmi.sym(d) << -lmi.MARGIN * np.eye(d.shape[0]))
    theorem = "7.3.2" if mu == 1.0 else "7.3.3"
    stats = lmi.solve(cp.Problem(cp.Minimize(rho), constraints), f"Theorem {theorem} at gamma = {gamma:g}, mu = {mu:g}")
    return physical_solution(pre, s, y, float(rho.value), stats)


def design_ch7_switched_hinf_min(params: VehicleParams, spec: Mapping | None = None) -> Design:
    """Seed 7.5.1, Theorem 7.3.2: switched H-inf state feedback with min-switching (7.12).

    `spec` overrides :data:`DEFAULT_SPECS` ``["ch7_switched_hinf_min"]``.
    """
    return _design("ch7_switched_hinf_min", params, spec, relaxed=False)


def design_ch7_switched_hinf_relaxed(params: VehicleParams, spec: Mapping | None = None) -> Design:
    """Seed 7.5.1, Theorem 7.3.3: switched H-inf state feedback with relaxed min-switching (7.28).

    `spec` overrides :data:`DEFAULT_SPECS` ``["ch7_switched_hinf_relaxed"]``.
    """
    return _design("ch7_switched_hinf_relaxed", params, spec, relaxed=True)


def verify_switched_hinf(design: Design, modeset: ModeSet) -> None:
    """Re-check a Theorem 7.3.2/7.3.3 design from its stored gains and Lyapunov matrices (numpy only).

    Checks: P_i symmetric positive definite; every (i, j) inequality (7.25)/(7.27)
    at ``S_i = P_i^-1``, ``Y_i = K_i S_i`` with the stored gamma, mu and rho; every
    frozen closed loop ``A + B_j K_i`` stable (and in the pole disk if claimed);
    the recorded rho equals the certified one.

    Raises
    ------
    CertificateError
    """
    check_model(design, modeset)
    poly = weighted_polytope(modeset.models, modeset.modes, design.settings["weights"])
    pre = Preconditioner.from_settings(design.settings["preconditioner"])
    gamma = certificate_scalar(design.certificates, "gamma", design.name)
    rho = certificate_scalar(design.certificates, "rho", design.name)
    mu = certificate_scalar(design.certificates, "mu", design.name)
    if not (gamma > 0 and rho > 0 and mu >= 1.0):
        raise CertificateError(f"{design.name}: gamma = {gamma}, rho = {rho}, mu = {mu}: expected gamma > 0, rho > 0, mu >= 1")
    require_equal(float(design.achieved["rho"]), rho, f"{design.name}: achieved.rho vs certificates.rho")
    gains, lyapunov = stored_matrices(design, poly.n, poly.m)
    radius = design.settings.get("pole_radius")
    check_switched_hinf(design.name, design.modes, poly, pre, gains, lyapunov, rho, gamma, mu, bool(design.settings.get("mu_on_diagonal", True)), radius)


def check_switched_hinf(
    what: str, modes, poly: WeightedPolytope, pre: Preconditioner, gains, lyapunov, rho: float, gamma: float, mu: float, mu_on_diagonal: bool, pole_radius
) -> None:
    """The numpy core of :func:`verify_switched_hinf`, on physical gains and Lyapunov matrices."""
    ps = pre.polytope(poly)
    s, y = solver_matrices(pre, gains, lyapunov)
    label = "(7.25)" if mu == 1.0 else "(7.27)"
    check_pair_lmis(what, modes, lambda i, j: hinf_lmi(ps, i, j, s, y, rho, gamma, mu_of_pair(i, j, mu, mu_on_diagonal), np.block), label)
    radius = None if pole_radius is None else float(pole_radius)
    if radius is not None:
        check_pair_lmis(what, modes, lambda i, j: disk_lmi(ps, i, j, s, y, radius, np.block), "pole disk LMI")
    check_frozen_loops(what, modes, gains, poly, radius)


def _design(name: str, params: VehicleParams, spec: Mapping | None, relaxed: bool) -> Design:
    settings = merge_spec(DEFAULT_SPECS[name], spec, name)
    modeset = ch7_augmented_rotational(params, settings["faulty_motor"], settings["degraded_effectiveness"])
    weights = seed_hinf_weights(modeset.models[0].b, settings["faulty_motor"], settings["g2_factor"], settings["f_reading"])
    weights = with_thrust_row_weight(weights, settings["faulty_motor"], settings["thrust_row_faulty_factor"])
    poly = weighted_polytope(modeset.models, modeset.modes, weights)
    mu = float(settings["mu"]) if relaxed else 1.0
    on_diagonal = bool(settings.get("mu_on_diagonal", True))
    radius = None if settings["pole_radius"] is None else float(settings["pole_radius"])

    def evaluate(gamma: float):
        solution = solve_preconditioned(lambda pre: solve_switched_hinf(poly, pre, gamma, mu, on_diagonal, radius), candidate_scalings(modeset.models[0]))
        certified(
            lambda: check_switched_hinf(
                name, modeset.modes, poly, solution.preconditioner, solution.gains, solution.lyapunov, solution.value, gamma, mu, on_diagonal, radius
            )
        )
        return solution.value, solution

    search = line_search(evaluate, settings["gamma_grid"], int(settings["refine_steps"]), f"{name}: gamma")
    theorem = "7.3.3, relaxed min-switching (7.28)" if relaxed else "7.3.2, min-switching (7.12)"
    design = switched_design(
        name,
        f"Seed 7.5.1 / Theorem {theorem}: switched H-inf state feedback on the LOE polytope of motor {settings['faulty_motor']}",
        modeset,
        search.solution,
        search,
        {"rho": search.value, "gamma": search.argument, "mu": mu},
        SEED_REFERENCE[name],
        {**settings, "weights": weights, "preconditioner": search.solution.preconditioner.to_settings()},
    )
    verify_switched_hinf(design, modeset)
    return design
