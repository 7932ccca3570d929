"""Switched H-inf dynamic output feedback with min-switching on the controller state (seed Theorem 7.3.4, 7.5.4).

Plant: :func:`quad_control.gains.models.ch7_rotational` (6 states, y = [phi theta psi]),
weights (7.92)-(7.93), H = B_1. Variables Y, X_i > 0, Z_ij, N_i, L_i, W_i; with
``Sigma_ij`` the 4x4-block matrix of (7.60)::

    [[He(Y A + L_i C),   *,                                *,       *  ],
     [A + N_i',          He(A X_i + B_j W_i) + gamma Z_ij, *,       *  ],
     [H' Y + D' L_i',    H',                               -rho I,  *  ],
     [E_i,               E_i X_i + F_i W_i,                G_i,     -I ]]

(7.18) for the closed loop (7.36)-(7.40) with P~_i of the form (7.41) is, after the
congruence (7.52)-(7.55), ``Sigma_ij(Z^_ij) + a b + b' a' < 0`` with the bilinear
cross term ``a = [Y; 0; 0; 0]``, ``b = [0, (B_j - B_i) W_i, 0, 0]`` (zero for i = j).
Lemma 7.3.4 bounds it by ``eps a a' + b' b / eps``; the seed's (7.47) then replaces
``eps Y^2`` and ``W'(B_j-B_i)'(B_j-B_i)W / eps`` by ``2Y - I/eps`` and
``He((B_j-B_i)W) - eps I`` using ``T' R^-1 T >= T + T' - R`` -- a *lower* bound, so the
printed (7.47) is not sufficient (and it also places the two terms in each
other's blocks). ``young_bound="schur"`` (default) keeps the Young bound exact via a
Schur complement::

    [[Sigma_ij, a, b'], [a', -I/eps, 0], [b, 0, -eps I]] < 0,   i != j

a sufficient LMI for fixed eps; ``"as_printed"`` is the seed's (7.47), kept to
show where the seed's rho = 2 comes from. Either way (7.48) bounds Z_ij >= Z^_ij
(Z_ii is not needed: Z^_ii = 0).

Controller (7.49)-(7.51) with V = I: ``A_Ki = (N_i - Y A X_i - Y B_i W_i - L_i C X_i)(I - Y X_i)^-1``,
``B_Ki = L_i``, ``C_Ki = W_i (I - Y X_i)^-1``; switching (7.42) on x_K with
``Y^_i = (Y - X_i^-1)^-1`` (certificates ``switching/<mode>``). Stored in the (6.24)
convention of :func:`quad_control.gains.models.closed_loop_matrix`: the
controller input is e = r - y, so the stored B is -B_Ki.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.models import ModeSet, ch7_rotational, closed_loop_matrix
from quad_control.synthesis import lmi
from quad_control.synthesis.augmented_model import WeightedPolytope, merge_spec, seed_output_feedback_weights, weighted_polytope
from quad_control.synthesis.certificates_ch7 import (
    CertificateError,
    Preconditioner,
    candidate_scalings,
    certificate_matrix,
    certificate_scalar,
    require_equal,
    require_hurwitz,
    require_in_disk,
    require_negative_definite,
    require_positive_definite,
    solve_preconditioned,
)
from quad_control.synthesis.line_search import line_search
from quad_control.synthesis.switched_state_feedback import certified
from quad_sim.params import VehicleParams

NAME = "ch7_switched_hinf_output_feedback"
YOUNG_BOUNDS = ("schur", "as_printed")
OUTPUT_FEEDBACK_BANDWIDTHS = (10.0, 3.0, 5.0)  # solver scalings tried after no scaling (measured on the seed's grid)
RECONSTRUCTION_RTOL = 1e-8  # stored controllers / P~ vs their reconstruction from the stored LMI variables

DEFAULT_SPECS: dict[str, dict] = {
    NAME: {
        "faulty_motor": 3,
        "degraded_effectiveness": 0.5,
        "young_bound": "schur",
        "gamma_grid": [10.0, 100.0, 700.0, 3000.0],
        "epsilon_grid": [1e-3, 3e-3, 1e-2, 0.063],
        "refine_steps": 0,
        "pole_radius": None,  # rad/s; None = the seed's problem (no pole region)
    }
}

SEED_REFERENCE: dict[str, dict[str, float]] = {NAME: {"rho": 2.0, "gamma": 700.0, "epsilon": 0.063}}


@dataclass(frozen=True)
class OutputFeedbackSolution:
    """A solved Theorem 7.3.4 problem; LMI variables in solver coordinates.

    Attributes
    ----------
    variables : dict
        ``Y`` (n, n); ``X``, ``N``, ``L``, ``W``: tuples per mode ((n, n), (n, n), (n, r), (m, n));
        ``Z``: dict ``(i, j) -> (n, n)`` for i != j.
    rho : float
        Bound on the squared H-inf norm, (7.6).
    stats : quad_control.synthesis.lmi.SolveStats
    preconditioner : Preconditioner
    """

    variables: dict
    rho: float
    stats: lmi.SolveStats
    preconditioner: Preconditioner


def output_feedback_lmi(ps: WeightedPolytope, i: int, j: int, v: Mapping, rho, gamma: float, eps: float, young_bound: str, scale, bmat: Callable):
    """(7.47) for the pair (i, j) in the chosen form (see the module notes); cvxpy or numpy.

    `ps` and `v` are in solver coordinates ``x = T x_s`` (`scale` = diag of T). The
    LMI there is the congruence ``D' M D``, D = diag(T, T^-1, I, I), of the physical
    one, except for the eps terms, which are not congruence-invariant: they are
    mapped explicitly so that eps keeps the meaning it has in physical
    coordinates (the seed's eps = 0.063).
    """
    if i == j:
        return _sigma(ps, i, j, v, None, rho, gamma, exact_cross=False, bmat=bmat)
    n = ps.n
    t = np.diag(np.asarray(scale, dtype=float))
    t_inv = np.diag(1.0 / np.asarray(scale, dtype=float))
    delta_w = t @ (ps.b[j] - ps.b[i]) @ v["W"][i]  # (B_j - B_i) W_i T^-1 in physical coordinates, times D
    sigma = _sigma(ps, i, j, v, v["Z"][(i, j)], rho, gamma, exact_cross=False, bmat=bmat)
    if young_bound == "as_printed":  # the seed's (7.47): D' diag(He(dBW) - eps I, 2Y - I/eps, 0, 0) D
        y_phys = t_inv @ v["Y"] @ t_inv
        extra_11 = t @ (delta_w @ t + (delta_w @ t).T) @ t - eps * t @ t
        extra_22 = t_inv @ (2.0 * y_phys - np.eye(n) / eps) @ t_inv
        zeros = lambda rows, cols: np.zeros((rows, cols))  # noqa: E731
        extra = bmat(
            [
                [extra_11, zeros(n, n), zeros(n, ps.q), zeros(n, ps.p)],
                [zeros(n, n), extra_22, zeros(n, ps.q), zeros(n, ps.p)],
                [zeros(ps.q, n), zeros(ps.q, n), zeros(ps.q, ps.q), zeros(ps.q, ps.p)],
                [zeros(ps.p, n), zeros(ps.p, n), zeros(ps.p, ps.q), zeros(ps.p, ps.p)],
            ]
        )
        return sigma + extra
    a = bmat([[v["Y"] @ t_inv], [np.zeros((n, n))], [np.zeros((ps.q, n))], [np.zeros((ps.p, n))]])
    b_t = bmat([[np.zeros((n, n))], [delta_w.T], [np.zeros((ps.q, n))], [np.zeros((ps.p, n))]])
    return bmat([[sigma, a, b_t], [a.T, -np.eye(n) / eps, np.zeros((n, n))], [b_t.T, np.zeros((n, n)), -eps * np.eye(n)]])


def disk_lmi(ps: WeightedPolytope, i: int, j: int, v: Mapping, radius: float, eps: float, bmat: Callable):
    """Closed loop of controller i on vertex j with every pole in ``|s| < radius`` (not in the seed; cvxpy or numpy).

    The disk region of Chilali and Gahinet, ``[[-r P, P A_cl], [*, -r P]] < 0``, with P~_i of (7.41),
    after the congruence diag(Pi, Pi) of (7.52)-(7.55) and division by r: ``[[-Q_i, M_ij / r], [*, -Q_i]] < 0``
    with ``Q_i = [[Y, I], [I, X_i]]`` and ``M_ij = [[Y A + L_i C, N_i + Y (B_j - B_i) W_i], [A, A X_i + B_j W_i]]``.
    For i != j the bilinear ``Y (B_j - B_i) W_i`` is bounded as in (7.47) (Young, kept exact by a Schur
    complement with the same eps, here in solver coordinates: pole locations do not depend on them).
    """
    n = ps.n
    eye, zero = np.eye(n), np.zeros((n, n))
    q = bmat([[v["Y"], eye], [eye, v["X"][i]]])
    m = bmat([[v["Y"] @ ps.a + v["L"][i] @ ps.c, v["N"][i]], [ps.a, ps.a @ v["X"][i] + ps.b[j] @ v["W"][i]]])
    region = bmat([[-q, m / radius], [m.T / radius, -q]])
    if i == j:
        return region
    a = bmat([[v["Y"]], [zero], [zero], [zero]])
    b = bmat([[zero, zero, zero, (ps.b[j] - ps.b[i]) @ v["W"][i] / radius]])
    return bmat([[region, a, b.T], [a.T, -eye / eps, zero], [b, zero, -eps * eye]])


def coupling_lmi(ps: WeightedPolytope, i: int, j: int, v: Mapping, bmat: Callable):
    """(7.48) for i != j: ``[[Z_ij + X_i, X_i, I], [X_i, X_j, I], [I, I, Y]] > 0``."""
    eye = np.eye(ps.n)
    x_i, x_j = v["X"][i], v["X"][j]
    return bmat([[v["Z"][(i, j)] + x_i, x_i, eye], [x_i, x_j, eye], [eye, eye, v["Y"]]])


def exact_condition(ps: WeightedPolytope, i: int, j: int, v: Mapping, rho: float, gamma: float) -> np.ndarray:
    """(7.18) for the pair (i, j) after the congruence (7.52)-(7.57), numpy: ``Sigma_ij(Z^_ij) + a b + b' a'``.

    Exactly congruent to (7.18) at the controller and P~_i reconstructed from `v`,
    but built from the well-conditioned LMI variables rather than from P~_i.
    """
    y = v["Y"]
    if i == j:
        z_hat = np.zeros_like(y)
    else:
        d = v["X"][i] - v["X"][j]
        z_hat = d + d @ np.linalg.solve(v["X"][j] - np.linalg.inv(y), d)
    return _sigma(ps, i, j, v, z_hat, rho, gamma, exact_cross=True, bmat=np.block)


def reconstruct(ps: WeightedPolytope, v: Mapping) -> list[tuple[np.ndarray, ...]]:
    """(7.49)-(7.51) and (7.41)/(7.42) with V = I, solver coordinates: per mode (A_K, B_K, C_K, P~, Y^)."""
    y = v["Y"]
    out = []
    for i in range(len(ps.modes)):
        x, w = v["X"][i], v["W"][i]
        m = np.linalg.inv(np.eye(ps.n) - y @ x)
        a_k = (v["N"][i] - y @ ps.a @ x - y @ ps.b[i] @ w - v["L"][i] @ ps.c @ x) @ m
        y_hat = np.linalg.inv(y - np.linalg.inv(x))
        y_hat = 0.5 * (y_hat + y_hat.T)
        p_tilde = np.block([[y, np.eye(ps.n)], [np.eye(ps.n), y_hat]])
        out.append((a_k, v["L"][i], w @ m, p_tilde, y_hat))
    return out


def solve_output_feedback(
    poly: WeightedPolytope, pre: Preconditioner, gamma: float, eps: float, young_bound: str = "schur", pole_radius: float | None = None
) -> OutputFeedbackSolution:
    """Minimise rho subject to (7.47) (in the `young_bound` form) and (7.48) at fixed gamma and eps.

    With `pole_radius` [rad/s], also :func:`disk_lmi` for every pair (controller i, vertex j).

    Raises
    ------
    LmiInfeasible
    """
    import cvxpy as cp

    if young_bound not in YOUNG_BOUNDS:
        raise ValueError(f"young_bound = {young_bound!r}: expected one of {YOUNG_BOUNDS}")
    for label, value in (("gamma", gamma), ("epsilon", eps)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{label} = {value!r}: expected a finite value > 0")
    ps = pre.polytope(poly)
    n, r, count = ps.n, ps.c.shape[0], len(ps.modes)
    modes = ps.modes
    v = {
        "Y": cp.Variable((n, n), symmetric=True, name="Y"),
        "X": tuple(cp.Variable((n, n), symmetric=True, name=f"X_{m}") for m in modes),
        "N": tuple(cp.Variable((n, n), name=f"N_{m}") for m in modes),
        "L": tuple(cp.Variable((n, r), name=f"L_{m}") for m in modes),
        "W": tuple(cp.Variable((ps.m, n), name=f"W_{m}") for m in modes),
        "Z": {(i, j): cp.Variable((n, n), symmetric=True, name=f"Z_{modes[i]}_{modes[j]}") for i in range(count) for j in range(count) if i != j},
    }
    rho = cp.Variable(name="rho")
    constraints = []
    for i in range(count):
        for j in range(count):
            m = output_feedback_lmi(ps, i, j, v, rho, gamma, eps, young_bound, pre.state_scale, cp.bmat)
            constraints.append(lmi.sym(m) << -lmi.MARGIN * np.eye(m.shape[0]))
            if i != j:
                c = coupling_lmi(ps, i, j, v, cp.bmat)
                constraints.append(lmi.sym(c) >> lmi.MARGIN * np.eye(c.shape[0]))
            if pole_radius is not None:
                d = disk_lmi(ps, i, j, v, pole_radius, eps, cp.bmat)
                constraints.append(lmi.sym(d) << -lmi.MARGIN * np.eye(d.shape[0]))
    stats = lmi.solve(cp.Problem(cp.Minimize(rho), constraints), f"Theorem 7.3.4 ({young_bound}) at gamma = {gamma:g}, eps = {eps:g}")
    values = {
        "Y": _sym(v["Y"].value),
        "X": tuple(_sym(x.value) for x in v["X"]),
        "N": tuple(x.value for x in v["N"]),
        "L": tuple(x.value for x in v["L"]),
        "W": tuple(x.value for x in v["W"]),
        "Z": {k: _sym(z.value) for k, z in v["Z"].items()},
    }
    return OutputFeedbackSolution(values, float(rho.value), stats, pre)


def design_ch7_switched_hinf_output_feedback(params: VehicleParams, spec: Mapping | None = None) -> Design:
    """Seed 7.5.4 / Theorem 7.3.4: switched full-order H-inf output feedback, min-switching on x_K.

    Line search: for each gamma of ``gamma_grid``, eps over ``epsilon_grid`` (plus
    ``refine_steps`` golden-section steps); the best certified rho wins.
    `spec` overrides :data:`DEFAULT_SPECS`.
    """
    settings = merge_spec(DEFAULT_SPECS[NAME], spec, NAME)
    modeset = ch7_rotational(params, settings["faulty_motor"], settings["degraded_effectiveness"])
    weights = seed_output_feedback_weights(modeset.models[0].b, settings["faulty_motor"])
    poly = weighted_polytope(modeset.models, modeset.modes, weights, measured=True)
    young = settings["young_bound"]
    radius = None if settings["pole_radius"] is None else float(settings["pole_radius"])
    scalings = candidate_scalings(modeset.models[0], OUTPUT_FEEDBACK_BANDWIDTHS, identity_first=True)
    traces = []

    def over_epsilon(gamma: float):
        def evaluate(eps: float):
            solution = solve_preconditioned(lambda pre: solve_output_feedback(poly, pre, gamma, eps, young, radius), scalings)
            pre = solution.preconditioner
            certified(
                lambda: check_output_feedback(
                    NAME, modeset.modes, modeset.models, pre, pre.polytope(poly), solution.variables, solution.rho, gamma, eps, young, radius
                )
            )
            return solution.rho, solution

        inner = line_search(evaluate, settings["epsilon_grid"], int(settings["refine_steps"]), f"{NAME}: epsilon at gamma = {gamma:g}")
        traces.append([gamma, inner.trace_as_lists()])
        return inner.value, (inner.argument, inner.solution, inner.at_boundary)

    outer = line_search(over_epsilon, settings["gamma_grid"], 0, f"{NAME}: gamma")
    eps, solution, eps_at_boundary = outer.solution
    ps = solution.preconditioner.polytope(poly)
    controllers, certificates = {}, {}
    for mode, (controller, p_tilde, y_hat) in zip(modeset.modes, physical_controllers(solution.preconditioner, ps, solution.variables)):
        controllers[mode] = controller
        certificates[f"lyapunov/{mode}"] = p_tilde
        certificates[f"switching/{mode}"] = y_hat
    certificates.update(_variables_to_certificates(solution.variables, modeset.modes))
    certificates.update({"rho": solution.rho, "gamma": outer.argument, "epsilon": eps})
    design = Design(
        name=NAME,
        kind=DesignKind.SWITCHED_OUTPUT_FEEDBACK,
        description=(
            "Seed 7.5.4 / Theorem 7.3.4: switched H-inf dynamic output feedback, "
            f"min-switching on the controller state, LOE of motor {settings['faulty_motor']}"
        ),
        model=modeset.name,
        model_args={"faulty_motor": settings["faulty_motor"], "degraded_effectiveness": settings["degraded_effectiveness"]},
        modes=modeset.modes,
        controllers=controllers,
        achieved={"rho": solution.rho, "gamma": outer.argument, "epsilon": eps},
        seed_reference=SEED_REFERENCE[NAME],
        certificates=certificates,
        settings={
            **settings,
            "weights": weights,
            "preconditioner": solution.preconditioner.to_settings(),
            "V": "identity",
            "feedback": "(6.24) convention: controller input e = r - y; sigma = argmin x_K' switching/<mode> x_K (7.42)",
            "line_search_trace": traces,
            "line_search_at_boundary": outer.at_boundary or eps_at_boundary,
        },
        solver=lmi.solver_record(solution.stats),
    )
    verify_switched_hinf_output_feedback(design, modeset)
    return design


def verify_switched_hinf_output_feedback(design: Design, modeset: ModeSet) -> None:
    """Re-check a Theorem 7.3.4 design from its stored matrices (numpy only).

    Checks: (7.47) in the stored form and (7.48) at the stored LMI variables;
    (7.18) itself through its congruent form :func:`exact_condition` (this is what
    rejects the seed's printed (7.47)); the stored controllers, P~_i and Y^_i equal
    their reconstruction (7.49)-(7.51) from the variables; P~_i > 0; every frozen
    closed loop (controller i on vertex j) stable.

    Raises
    ------
    CertificateError
    """
    if design.model != modeset.name or tuple(design.modes) != tuple(modeset.modes):
        raise CertificateError(f"{design.name}: designed for model {design.model} {list(design.modes)}, given {modeset.name} {list(modeset.modes)}")
    poly = weighted_polytope(modeset.models, modeset.modes, design.settings["weights"], measured=True)
    pre = Preconditioner.from_settings(design.settings["preconditioner"])
    ps = pre.polytope(poly)
    rho = certificate_scalar(design.certificates, "rho", design.name)
    gamma = certificate_scalar(design.certificates, "gamma", design.name)
    eps = certificate_scalar(design.certificates, "epsilon", design.name)
    require_equal(float(design.achieved["rho"]), rho, f"{design.name}: achieved.rho vs certificates.rho")
    young = design.settings["young_bound"]
    if young not in YOUNG_BOUNDS or not (gamma > 0 and eps > 0 and rho > 0):
        raise CertificateError(f"{design.name}: young_bound = {young!r}, gamma = {gamma}, epsilon = {eps}, rho = {rho}")
    v = _certificates_to_variables(design, ps)
    radius = design.settings.get("pole_radius")
    check_output_feedback(design.name, design.modes, modeset.models, pre, ps, v, rho, gamma, eps, young, None if radius is None else float(radius))
    for mode, (controller, p_tilde, y_hat) in zip(design.modes, physical_controllers(pre, ps, v)):
        stored = design.controllers[mode]
        for label in ("a", "b", "c", "d"):
            _require_close(getattr(stored, label), getattr(controller, label), f"{design.name}: controllers.{mode}.{label} vs (7.49)-(7.51)")
        p_stored = certificate_matrix(design.certificates, f"lyapunov/{mode}", (2 * ps.n, 2 * ps.n), design.name)
        require_positive_definite(p_stored, f"{design.name}: certificates.lyapunov/{mode}")
        _require_close(p_stored, p_tilde, f"{design.name}: certificates.lyapunov/{mode} vs (7.41)")
        _require_close(
            certificate_matrix(design.certificates, f"switching/{mode}", (ps.n, ps.n), design.name),
            y_hat,
            f"{design.name}: certificates.switching/{mode} vs (7.42)",
        )


def check_output_feedback(
    what: str,
    modes,
    plants,
    pre: Preconditioner,
    ps: WeightedPolytope,
    v: Mapping,
    rho: float,
    gamma: float,
    eps: float,
    young_bound: str,
    pole_radius: float | None = None,
) -> None:
    """The numpy core of :func:`verify_switched_hinf_output_feedback`, on LMI variables in solver coordinates.

    (7.47) (stored form) and (7.48) with the strictness margin, (7.18) via
    :func:`exact_condition`, P~_i > 0, and the reconstructed controllers stabilise
    every vertex model in `plants` (with `pole_radius`: :func:`disk_lmi` holds and every frozen closed-loop
    pole is inside the disk).
    """
    count = len(modes)
    for i in range(count):
        for j in range(count):
            pair = f"(i, j) = ({modes[i]}, {modes[j]})"
            require_negative_definite(output_feedback_lmi(ps, i, j, v, rho, gamma, eps, young_bound, pre.state_scale, np.block), f"{what}: (7.47) for {pair}")
            if i != j:
                require_negative_definite(-coupling_lmi(ps, i, j, v, np.block), f"{what}: (7.48) for {pair}")
            require_negative_definite(exact_condition(ps, i, j, v, rho, gamma), f"{what}: (7.18) for {pair}", margin=0.0)
            if pole_radius is not None:
                require_negative_definite(disk_lmi(ps, i, j, v, pole_radius, eps, np.block), f"{what}: pole disk LMI for {pair}")
    for mode, (controller, p_tilde, y_hat) in zip(modes, physical_controllers(pre, ps, v)):
        require_positive_definite(p_tilde, f"{what}: P~ of (7.41) for {mode}")
        require_positive_definite(y_hat, f"{what}: switching matrix of (7.42) for {mode}")
        for vertex, plant in zip(modes, plants):
            closed = closed_loop_matrix(plant, controller)
            require_hurwitz(closed, f"{what}: controller {mode} on vertex {vertex}")
            if pole_radius is not None:
                require_in_disk(closed, pole_radius, f"{what}: controller {mode} on vertex {vertex}")


def physical_controllers(pre: Preconditioner, ps: WeightedPolytope, v: Mapping) -> list[tuple[StateSpace, np.ndarray, np.ndarray]]:
    """Per mode: the controller as stored ((6.24) convention, physical units), P~_i (physical) and Y^_i."""
    out = []
    for a_k, b_k, c_k, p_tilde, y_hat in reconstruct(ps, v):
        controller = StateSpace(a_k, -b_k, pre.input_scale * c_k, np.zeros((c_k.shape[0], b_k.shape[1])))
        out.append((controller, pre.lyapunov_to_physical(p_tilde), y_hat))
    return out


def _sigma(ps, i, j, v, z, rho, gamma, exact_cross: bool, bmat: Callable):
    q, p = ps.q, ps.p
    y, x, w, l = v["Y"], v["X"][i], v["W"][i], v["L"][i]  # noqa: E741 - the LMI's L_i, named as in the thesis
    top = y @ ps.a + l @ ps.c
    mid = ps.a @ x + ps.b[j] @ w
    b22 = mid + mid.T
    if z is not None:
        b22 = b22 + gamma * z
    b21 = ps.a + v["N"][i].T
    if exact_cross and i != j:
        b21 = b21 + w.T @ (ps.b[j] - ps.b[i]).T @ y
    b31 = ps.h.T @ y + ps.d.T @ l.T
    b42 = ps.e[i] @ x + ps.f[i] @ w
    return bmat(
        [
            [top + top.T, b21.T, b31.T, ps.e[i].T],
            [b21, b22, ps.h, b42.T],
            [b31, ps.h.T, -rho * np.eye(q), ps.g[i].T],
            [ps.e[i], b42, ps.g[i], -np.eye(p)],
        ]
    )


def _variables_to_certificates(v: Mapping, modes) -> dict:
    out = {"lmi/Y": v["Y"]}
    for key in ("X", "N", "L", "W"):
        out.update({f"lmi/{key}/{mode}": mat for mode, mat in zip(modes, v[key])})
    out.update({f"lmi/Z/{modes[i]}/{modes[j]}": z for (i, j), z in v["Z"].items()})
    return out


def _certificates_to_variables(design: Design, ps: WeightedPolytope) -> dict:
    n, r, m = ps.n, ps.c.shape[0], ps.m
    get = lambda key, shape: certificate_matrix(design.certificates, key, shape, design.name)  # noqa: E731
    modes = design.modes
    return {
        "Y": get("lmi/Y", (n, n)),
        "X": tuple(get(f"lmi/X/{mode}", (n, n)) for mode in modes),
        "N": tuple(get(f"lmi/N/{mode}", (n, n)) for mode in modes),
        "L": tuple(get(f"lmi/L/{mode}", (n, r)) for mode in modes),
        "W": tuple(get(f"lmi/W/{mode}", (m, n)) for mode in modes),
        "Z": {(i, j): get(f"lmi/Z/{modes[i]}/{modes[j]}", (n, n)) for i in range(len(modes)) for j in range(len(modes)) if i != j},
    }


def _require_close(got: np.ndarray, want: np.ndarray, what: str) -> None:
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    scale = max(float(np.abs(want).max()), 1e-300)
    if got.shape != want.shape or float(np.abs(got - want).max()) > RECONSTRUCTION_RTOL * scale:
        raise CertificateError(f"{what}: stored matrix differs from its reconstruction")


def _sym(m: np.ndarray) -> np.ndarray:
    return 0.5 * (m + m.T)
