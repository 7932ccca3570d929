"""Switched H2 state feedback (seed Theorems 7.4.2, 7.4.3, 7.5.2) and the constant robust H2 baseline (7.5.3).

Switched (controller i, vertex j; X_i > 0, Y_i, prechosen gamma and mu)::

    [[He(A X_i + B_j Y_i) - gamma X_i,  (E_i X_i + F_i Y_i)',  c X_i],
     [E_i X_i + F_i Y_i,                -I,                    0    ],
     [c X_i,                            0,                     -X_j ]]  < 0,   c = sqrt(gamma mu)

((7.71) for mu = 1, (7.74) for mu > 1, after the congruence diag(I, I, 1/sqrt(gamma mu)),
built balanced as in :func:`~quad_control.synthesis.switched_state_feedback.block_scales`),
and the guaranteed cost (7.72)-(7.73): for an impulse w = delta(t) through H~,
``J = sum_k ||z_k||_2^2 < min_i Tr(H' X_i^-1 H)`` -- the *squared* worst-case H2
norm over the polytope, bounded by ``min_i inf_{gamma, X} Tr(W_i)`` subject to
``[[W_i, H'], [H, X_i]] > 0``. Each i of that outer minimum is one SDP here.

Constant baseline (7.5.3): the seed used MATLAB ``msfsyn`` (quadratic, one
Lyapunov matrix over the polytope, pole region Re(s) < -4). msfsyn reports the
H2 *norm* ``h2opt = sqrt(trace(Q))``; we solve the same guaranteed-cost problem
in the form of Theorem 7.4.2 with N = 1 (common S, K = Y S^-1)::

    [[He(A S + B_j Y), (E S + F Y)'], [*, -I]] < 0,  He(A S + B_j Y) + 2 alpha S < 0  (every vertex j)

and report ``h2_norm = sqrt(J)``. The seed does not print its "suitable weighting
matrices"; the default is the degraded-mode H2 weights (E~_22, F~_22), the
reading that reproduces 2.82 (see the tests).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.models import ModeSet, ch7_augmented_rotational
from quad_control.synthesis import lmi
from quad_control.synthesis.augmented_model import WeightedPolytope, merge_spec, seed_h2_weights, weighted_polytope, with_thrust_row_weight
from quad_control.synthesis.certificates_ch7 import (
    CertificateError,
    Preconditioner,
    candidate_scalings,
    certificate_matrix,
    certificate_scalar,
    require_equal,
    require_in_disk,
    require_negative_definite,
    require_positive_definite,
    solve_preconditioned,
)
from quad_control.synthesis.line_search import line_search
from quad_control.synthesis.switched_state_feedback import (
    StateFeedbackSolution,
    block_scales,
    certified,
    check_frozen_loops,
    check_model,
    check_pair_lmis,
    check_pole_radius,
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

WEIGHT_MODES = ("healthy", "degraded")

_COMMON = {
    "faulty_motor": 3,
    "degraded_effectiveness": 0.5,
    "h2_disturbance": "column",  # 7.5.2: H~ printed as a row
    "f_reading": "repeat",
    "pole_radius": 200.0,  # rad/s; None = the seed's unregularised problem
    "thrust_row_faulty_factor": None,  # None = the seed's F; see augmented_model.with_thrust_row_weight
}
_SWITCHED = {**_COMMON, "gamma_grid": [1.0, 10.0, 30.0, 100.0, 200.0, 400.0], "refine_steps": 3}

DEFAULT_SPECS: dict[str, dict] = {
    "ch7_switched_h2_min": dict(_SWITCHED),
    "ch7_switched_h2_relaxed": {**_SWITCHED, "mu": 1.1, "mu_on_diagonal": True},
    "ch7_robust_h2_constant": {**_COMMON, "weights_mode": "degraded", "decay_rate": 4.0},
}

SEED_REFERENCE: dict[str, dict[str, float]] = {
    "ch7_switched_h2_min": {"J": 3.05, "gamma": 200.0},
    "ch7_switched_h2_relaxed": {"J": 10.8578, "gamma": 20.0, "mu": 1.1},
    "ch7_robust_h2_constant": {"h2_norm": 2.82, "decay_rate": 4.0},
}


def h2_lmi(poly: WeightedPolytope, i: int, j: int, x, y, gamma: float, mu_ij: float, bmat: Callable):
    """The (i, j) inequality (7.71)/(7.74), scaled as in the module notes (cvxpy or numpy)."""
    n, p = poly.n, poly.p
    d1, d3 = block_scales(poly, gamma)
    closed = poly.a @ x[i] + poly.b[j] @ y[i]
    z = poly.e[i] @ x[i] + poly.f[i] @ y[i]
    c = np.sqrt(gamma * mu_ij) * d1 * d3
    return bmat(
        [
            [d1 * d1 * (closed + closed.T - gamma * x[i]), d1 * z.T, c * x[i]],
            [d1 * z, -np.eye(p), np.zeros((p, n))],
            [c * x[i], np.zeros((n, p)), -d3 * d3 * x[j]],
        ]
    )


def solve_switched_h2(
    poly: WeightedPolytope,
    pre: Preconditioner,
    gamma: float,
    initial: int,
    mu: float = 1.0,
    mu_on_diagonal: bool = True,
    pole_radius: float | None = None,
) -> StateFeedbackSolution:
    """Minimise Tr(W) subject to (7.71)/(7.74) and ``[[W, H'], [H, X_initial]] > 0`` at fixed gamma.

    Parameters
    ----------
    initial : int
        The index i of the outer minimum of (7.73) (the mode sigma(0) of the bound).
    gamma, mu, mu_on_diagonal, pole_radius
        As in :func:`quad_control.synthesis.switched_hinf.solve_switched_hinf`.

    Returns
    -------
    StateFeedbackSolution
        ``value`` = Tr(W), the guaranteed cost J of (7.72).
    """
    import cvxpy as cp

    check_scalars(gamma, mu, pole_radius)
    ps = pre.polytope(poly)
    x, y = solver_variables(ps, "X")
    w = cp.Variable((ps.q, ps.q), symmetric=True, name="W")
    constraints = []
    count = len(ps.modes)
    for i in range(count):
        for j in range(count):
            m = h2_lmi(ps, i, j, x, y, gamma, mu_of_pair(i, j, mu, mu_on_diagonal), cp.bmat)
            constraints.append(lmi.sym(m) << -lmi.MARGIN * np.eye(m.shape[0]))
            if pole_radius is not None:
                d = disk_lmi(ps, i, j, x, y, pole_radius, cp.bmat)
                constraints.append(lmi.sym(d) << -lmi.MARGIN * np.eye(d.shape[0]))
    cost = cp.bmat([[w, ps.h.T], [ps.h, x[initial]]])
    constraints.append(lmi.sym(cost) >> lmi.MARGIN * np.eye(cost.shape[0]))
    theorem = "7.4.2" if mu == 1.0 else "7.4.3"
    stats = lmi.solve(cp.Problem(cp.Minimize(cp.trace(w)), constraints), f"Theorem {theorem} at gamma = {gamma:g}, mu = {mu:g}, i = {ps.modes[initial]}")
    return physical_solution(pre, x, y, float(np.trace(w.value)), stats)


def solve_robust_h2(poly: WeightedPolytope, pre: Preconditioner, mode: int, decay_rate: float, pole_radius: float | None) -> StateFeedbackSolution:
    """One gain for the whole polytope (7.5.3): minimise Tr(W) with mode `mode`'s weights and Re(poles) < -decay_rate.

    Returns a solution with one gain and one (common) Lyapunov matrix; ``value`` = J (squared norm bound).
    """
    import cvxpy as cp

    if not (np.isfinite(decay_rate) and decay_rate >= 0):
        raise ValueError(f"decay_rate = {decay_rate!r}: expected a value >= 0 [1/s]")
    check_pole_radius(pole_radius)
    ps = pre.polytope(poly)
    s = cp.Variable((ps.n, ps.n), symmetric=True, name="S_common")
    y = cp.Variable((ps.m, ps.n), name="Y_common")
    w = cp.Variable((ps.q, ps.q), symmetric=True, name="W")
    constraints = []
    for j in range(len(ps.modes)):
        for m in _robust_lmis(ps, j, mode, s, y, decay_rate, pole_radius, cp.bmat):
            constraints.append(lmi.sym(m) << -lmi.MARGIN * np.eye(m.shape[0]))
    cost = cp.bmat([[w, ps.h.T], [ps.h, s]])
    constraints.append(lmi.sym(cost) >> lmi.MARGIN * np.eye(cost.shape[0]))
    stats = lmi.solve(cp.Problem(cp.Minimize(cp.trace(w)), constraints), f"robust H2 (7.5.3), decay rate {decay_rate:g}")
    return physical_solution(pre, [s], [y], float(np.trace(w.value)), stats)


def design_ch7_switched_h2_min(params: VehicleParams, spec: Mapping | None = None) -> Design:
    """Seed 7.5.2, Theorem 7.4.2: switched H2 state feedback with min-switching; `spec` overrides :data:`DEFAULT_SPECS`."""
    return _design_switched("ch7_switched_h2_min", params, spec, relaxed=False)


def design_ch7_switched_h2_relaxed(params: VehicleParams, spec: Mapping | None = None) -> Design:
    """Seed 7.5.2, Theorem 7.4.3: switched H2 state feedback with relaxed min-switching (7.75)."""
    return _design_switched("ch7_switched_h2_relaxed", params, spec, relaxed=True)


def design_ch7_robust_h2_constant(params: VehicleParams, spec: Mapping | None = None) -> Design:
    """Seed 7.5.3: one robust H2 gain for the LOE polytope with a pole region (the seed's msfsyn baseline)."""
    name = "ch7_robust_h2_constant"
    settings = merge_spec(DEFAULT_SPECS[name], spec, name)
    if settings["weights_mode"] not in WEIGHT_MODES:
        raise ValueError(f"{name}: weights_mode = {settings['weights_mode']!r}, expected one of {WEIGHT_MODES}")
    modeset, weights, poly = _plant(params, settings)
    mode = WEIGHT_MODES.index(settings["weights_mode"])
    radius = None if settings["pole_radius"] is None else float(settings["pole_radius"])
    solution = solve_preconditioned(lambda pre: solve_robust_h2(poly, pre, mode, float(settings["decay_rate"]), radius), candidate_scalings(modeset.models[0]))
    gain, lyapunov = solution.gains[0], solution.lyapunov[0]
    design = Design(
        name=name,
        kind=DesignKind.STATE_FEEDBACK,
        description=(
            f"Seed 7.5.3: constant robust H2 state feedback, poles Re < -{settings['decay_rate']:g} 1/s, LOE polytope of motor {settings['faulty_motor']}"
        ),
        model=modeset.name,
        model_args={"faulty_motor": settings["faulty_motor"], "degraded_effectiveness": settings["degraded_effectiveness"]},
        modes=modeset.modes,
        controllers={m: StateSpace.gain(gain) for m in modeset.modes},
        achieved={"h2_norm": float(np.sqrt(solution.value)), "J": solution.value},
        seed_reference=SEED_REFERENCE[name],
        certificates={"lyapunov/common": lyapunov, "J": solution.value},
        settings={**settings, "weights": weights, "preconditioner": solution.preconditioner.to_settings(), "feedback": "u = +K x (the same K in every mode)"},
        solver=lmi.solver_record(solution.stats),
    )
    verify_robust_h2_constant(design, modeset)
    return design


def verify_switched_h2(design: Design, modeset: ModeSet) -> None:
    """Re-check a Theorem 7.4.2/7.4.3 design from its stored gains and Lyapunov matrices (numpy only).

    Checks the (i, j) inequalities (7.71)/(7.74) at ``X_i = P_i^-1``, ``Y_i = K_i X_i``,
    the cost bound ``Tr(H' P_i0 H) < J`` for the stored initial mode i0 (so
    ``min_i Tr(H' P_i H) < J`` as (7.72) claims), stability of every frozen
    closed loop and the pole disk if claimed.

    Raises
    ------
    CertificateError
    """
    check_model(design, modeset)
    poly = weighted_polytope(modeset.models, modeset.modes, design.settings["weights"])
    pre = Preconditioner.from_settings(design.settings["preconditioner"])
    gamma = certificate_scalar(design.certificates, "gamma", design.name)
    cost = certificate_scalar(design.certificates, "J", design.name)
    mu = certificate_scalar(design.certificates, "mu", design.name)
    initial = design.settings.get("initial_mode")
    if initial not in design.modes or not (gamma > 0 and mu >= 1.0):
        raise CertificateError(f"{design.name}: initial_mode = {initial!r}, gamma = {gamma}, mu = {mu}: expected a mode, gamma > 0, mu >= 1")
    require_equal(float(design.achieved["J"]), cost, f"{design.name}: achieved.J vs certificates.J")
    gains, lyapunov = stored_matrices(design, poly.n, poly.m)
    check_switched_h2(
        design.name,
        design.modes,
        poly,
        pre,
        gains,
        lyapunov,
        cost,
        design.modes.index(initial),
        gamma,
        mu,
        bool(design.settings.get("mu_on_diagonal", True)),
        design.settings.get("pole_radius"),
    )


def check_switched_h2(
    what: str,
    modes,
    poly: WeightedPolytope,
    pre: Preconditioner,
    gains,
    lyapunov,
    cost: float,
    initial: int,
    gamma: float,
    mu: float,
    mu_on_diagonal: bool,
    pole_radius,
) -> None:
    """The numpy core of :func:`verify_switched_h2`, on physical gains and Lyapunov matrices."""
    ps = pre.polytope(poly)
    x, y = solver_matrices(pre, gains, lyapunov)
    label = "(7.71)" if mu == 1.0 else "(7.74)"
    check_pair_lmis(what, modes, lambda i, j: h2_lmi(ps, i, j, x, y, gamma, mu_of_pair(i, j, mu, mu_on_diagonal), np.block), label)
    radius = None if pole_radius is None else float(pole_radius)
    if radius is not None:
        check_pair_lmis(what, modes, lambda i, j: disk_lmi(ps, i, j, x, y, radius, np.block), "pole disk LMI")
    bound = _cost_bound(poly, lyapunov[initial])
    if not bound < cost:
        raise CertificateError(f"{what}: Tr(H' P_{modes[initial]} H) = {bound:.6g} is not below the stored J = {cost:.6g} (7.72)")
    check_frozen_loops(what, modes, gains, poly, radius)


def verify_robust_h2_constant(design: Design, modeset: ModeSet) -> None:
    """Re-check the constant robust H2 design: its LMIs at the stored common P and K on every vertex, cost, poles.

    Raises
    ------
    CertificateError
    """
    if design.model != modeset.name or tuple(design.modes) != tuple(modeset.modes):
        raise CertificateError(f"{design.name}: designed for model {design.model}, given {modeset.name}")
    poly = weighted_polytope(modeset.models, modeset.modes, design.settings["weights"])
    pre = Preconditioner.from_settings(design.settings["preconditioner"])
    gains = [design.controllers[m].d for m in design.modes]
    if any(not np.array_equal(k, gains[0]) for k in gains) or gains[0].shape != (poly.m, poly.n):
        raise CertificateError(f"{design.name}: a constant design stores the same {poly.m}x{poly.n} gain in every mode")
    p = certificate_matrix(design.certificates, "lyapunov/common", (poly.n, poly.n), design.name)
    require_positive_definite(p, f"{design.name}: certificates.lyapunov/common")
    cost = certificate_scalar(design.certificates, "J", design.name)
    require_equal(float(design.achieved["h2_norm"]) ** 2, cost, f"{design.name}: achieved.h2_norm^2 vs certificates.J", rtol=1e-9)
    if design.settings["weights_mode"] not in WEIGHT_MODES:
        raise CertificateError(f"{design.name}: settings.weights_mode = {design.settings['weights_mode']!r}, expected one of {WEIGHT_MODES}")
    check_robust_h2(
        design.name,
        poly,
        pre,
        gains[0],
        p,
        cost,
        WEIGHT_MODES.index(design.settings["weights_mode"]),
        float(design.settings["decay_rate"]),
        design.settings.get("pole_radius"),
    )


def check_robust_h2(what: str, poly: WeightedPolytope, pre: Preconditioner, gain, lyapunov, cost: float, mode: int, decay_rate: float, pole_radius) -> None:
    """The numpy core of :func:`verify_robust_h2_constant`."""
    ps = pre.polytope(poly)
    (s,), (y,) = solver_matrices(pre, [gain], [lyapunov])
    radius = None if pole_radius is None else float(pole_radius)
    for j, vertex in enumerate(ps.modes):
        for k, m in enumerate(_robust_lmis(ps, j, mode, s, y, decay_rate, radius, np.block)):
            require_negative_definite(m, f"{what}: robust H2 LMI {k} on vertex {vertex}")
        closed = poly.a + poly.b[j] @ gain
        worst = float(np.linalg.eigvals(closed).real.max())
        if not worst < -decay_rate:
            raise CertificateError(f"{what}: vertex {vertex}: pole with Re = {worst:.4g} outside the region Re < -{decay_rate:g}")
        if radius is not None:
            require_in_disk(closed, radius, f"{what}: vertex {vertex}")
    bound = _cost_bound(poly, lyapunov)
    if not bound < cost:
        raise CertificateError(f"{what}: Tr(H' P H) = {bound:.6g} is not below the stored J = {cost:.6g}")


def _robust_lmis(ps: WeightedPolytope, j: int, mode: int, s, y, decay_rate: float, pole_radius: float | None, bmat: Callable) -> list:
    d1, _ = block_scales(ps, 0.0)
    closed = ps.a @ s + ps.b[j] @ y
    z = ps.e[mode] @ s + ps.f[mode] @ y
    lmis = [bmat([[d1 * d1 * (closed + closed.T), d1 * z.T], [d1 * z, -np.eye(ps.p)]])]
    if decay_rate > 0:
        lmis.append((closed + closed.T + 2.0 * decay_rate * s) * (d1 * d1))
    if pole_radius is not None:
        closed = closed / pole_radius
        lmis.append(bmat([[-s, closed], [closed.T, -s]]))
    return lmis


def _cost_bound(poly: WeightedPolytope, p) -> float:
    return float(np.trace(poly.h.T @ np.asarray(p, dtype=float) @ poly.h))


def _plant(params: VehicleParams, settings: Mapping):
    modeset = ch7_augmented_rotational(params, settings["faulty_motor"], settings["degraded_effectiveness"])
    weights = seed_h2_weights(settings["faulty_motor"], settings["h2_disturbance"], settings["f_reading"])
    weights = with_thrust_row_weight(weights, settings["faulty_motor"], settings["thrust_row_faulty_factor"])
    return modeset, weights, weighted_polytope(modeset.models, modeset.modes, weights)


def _solve_h2(poly, modeset, gamma, initial, mu, on_diagonal, radius) -> StateFeedbackSolution:
    return solve_preconditioned(lambda pre: solve_switched_h2(poly, pre, gamma, initial, mu, on_diagonal, radius), candidate_scalings(modeset.models[0]))


def _design_switched(name: str, params: VehicleParams, spec: Mapping | None, relaxed: bool) -> Design:
    settings = merge_spec(DEFAULT_SPECS[name], spec, name)
    modeset, weights, poly = _plant(params, settings)
    mu = float(settings["mu"]) if relaxed else 1.0
    on_diagonal = bool(settings.get("mu_on_diagonal", True))
    radius = None if settings["pole_radius"] is None else float(settings["pole_radius"])

    def evaluate(gamma: float):
        best = None
        for initial in range(len(poly.modes)):
            try:
                solution = _solve_h2(poly, modeset, gamma, initial, mu, on_diagonal, radius)
                certified(
                    lambda solution=solution, initial=initial: check_switched_h2(
                        name,
                        modeset.modes,
                        poly,
                        solution.preconditioner,
                        solution.gains,
                        solution.lyapunov,
                        solution.value,
                        initial,
                        gamma,
                        mu,
                        on_diagonal,
                        radius,
                    )
                )
            except lmi.LmiInfeasible:
                continue
            if best is None or solution.value < best[0]:
                best = (solution.value, (initial, solution))
        if best is None:
            raise lmi.LmiInfeasible(f"{name}: no initial mode feasible at gamma = {gamma:g}")
        return best

    search = line_search(evaluate, settings["gamma_grid"], int(settings["refine_steps"]), f"{name}: gamma")
    initial, solution = search.solution
    theorem = "7.4.3, relaxed min-switching (7.75)" if relaxed else "7.4.2, min-switching (7.69)"
    design = switched_design(
        name,
        f"Seed 7.5.2 / Theorem {theorem}: switched H2 state feedback on the LOE polytope of motor {settings['faulty_motor']}",
        modeset,
        solution,
        search,
        {"J": search.value, "gamma": search.argument, "mu": mu},
        SEED_REFERENCE[name],
        {**settings, "weights": weights, "preconditioner": solution.preconditioner.to_settings(), "initial_mode": modeset.modes[initial]},
    )
    verify_switched_h2(design, modeset)
    return design
