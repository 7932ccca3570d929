"""Full-order H-infinity controllers: Glover-Doyle Riccati (seed 5.3.4) and LMI (seed 5.3.3).

Both need a generalised plant without imaginary-axis poles in the loop: the
seed's plants integrate (angles, height), so the S/KS/T problem violates the
rank condition ``[A - jwI, B1; C2, D21]`` at w = 0 (python-control/SLICOT
reject it) and its infimum is approached only by controllers that cancel the
integrators. Both syntheses therefore run on the plant shifted to
``A - shift I`` (every plant pole moved left by `shift` [1/s]); the controller
is then evaluated on the true plant, where the near-cancelled modes decay at
about `shift`. This is the same minimum decay rate the structured synthesis
imposes as a constraint.

The optimal level gamma_opt is found first; the controller is then built at
``(1 + backoff) gamma_opt`` (MATLAB's ``hinfsyn`` likewise returns a controller
within its 1 % gamma tolerance): at gamma_opt itself the central controller is
ill-conditioned (poles at ~1e9 rad/s).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from quad_control.gains.design import StateSpace
from quad_control.synthesis import lmi
from quad_control.synthesis.weights import GeneralisedPlant, MixedSensitivityWeights, mixed_sensitivity_plant
from quad_sim.linearisation import LinearModel


@dataclass(frozen=True)
class FullOrderResult:
    """A full-order design.

    Attributes
    ----------
    controller : StateSpace
        Continuous time, ``u = K (r - y)``, order = order of the generalised plant.
    gamma_optimal : float
        Optimal level on the shifted generalised plant [-].
    gamma_design : float
        Level the controller was built for, ``(1 + backoff) gamma_optimal`` [-].
    solver : dict
        Name, versions and status (no timings).
    """

    controller: StateSpace
    gamma_optimal: float
    gamma_design: float
    solver: dict


def shifted_plant(model: LinearModel, weights: MixedSensitivityWeights, shift: float) -> GeneralisedPlant:
    """Generalised plant of `model` with its A replaced by ``A - shift I`` (shift > 0 [1/s])."""
    if not shift > 0:
        raise ValueError(f"shift = {shift!r}: expected > 0 1/s (the unshifted problem has imaginary-axis poles)")
    return mixed_sensitivity_plant(dataclasses.replace(model, a=model.a - shift * np.eye(model.a.shape[0])), weights)


def glover_doyle(model: LinearModel, weights: MixedSensitivityWeights, shift: float, backoff: float = 0.01, gamma_tol: float = 1e-6) -> FullOrderResult:
    """Glover-Doyle central controller: gamma_opt by SLICOT ``SB10AD``, the controller by ``SB10FD`` at the backed-off level.

    ``SB10AD`` is the routine behind python-control's ``hinfsyn``, called here with a
    gamma tolerance: ``hinfsyn`` passes ``gtol = 0``, which took ~9 s on this
    problem against 0.06 s with ``gtol = 1e-6`` (same gamma to 1e-6).

    Parameters
    ----------
    model : LinearModel
        Plant; the synthesis uses it shifted by `shift` (module docstring).
    weights : MixedSensitivityWeights
    shift : float
        Left shift of the plant poles for the synthesis [1/s].
    backoff : float
        Relative margin above gamma_opt at which the controller is built.
    gamma_tol : float
        Tolerance of the gamma iteration.
    """
    import control
    import slycot

    plant = shifted_plant(model, weights, shift)
    a, b, c, d = plant.matrices()
    n_w, n_u, n_z, n_v = plant.dims
    n, m, p = a.shape[0], n_w + n_u, n_z + n_v
    start = 10.0 * max(1.0, float(np.linalg.norm(d, 2)))
    gamma_opt = None
    while gamma_opt is None:
        try:
            gamma_opt = float(slycot.sb10ad(n, m, p, n_u, n_v, start, a, b, c, d, job=3, gtol=gamma_tol)[0])
        except slycot.exceptions.SlycotArithmeticError as exc:
            if start > 1e12:
                raise ArithmeticError(f"glover_doyle: SB10AD found no admissible gamma below {start:.3g}: {exc}") from None
            start *= 100.0
    gamma = (1.0 + backoff) * gamma_opt
    ak, bk, ck, dk, rcond = slycot.sb10fd(n, m, p, n_u, n_v, gamma, a, b, c, d)
    solver = {
        "solver": "slicot_sb10ad_sb10fd",
        "python_control_version": control.__version__,
        "slycot_version": slycot.__version__,
        "gamma_tol": gamma_tol,
        "rcond": [float(v) for v in rcond],
        "status": "optimal",
    }
    return FullOrderResult(StateSpace(ak, bk, ck, dk), gamma_opt, gamma, solver)


def _projected_lmis(plant: GeneralisedPlant, gamma, r, s) -> list:
    """Existence LMIs (5.16)-(5.17) of Gahinet and Apkarian (1994) in R, S, strict by :data:`lmi.MARGIN`."""
    import cvxpy as cp

    a, b1, b2, c1, c2, d11, d12, d21 = plant.a, plant.b1, plant.b2, plant.c1, plant.c2, plant.d11, plant.d12, plant.d21
    n_w, _, n_z, _ = plant.dims
    n_r = scipy.linalg.null_space(np.hstack([b2.T, d12.T]))  # basis of ker [B2' D12'], shape (n + n_z, .)
    n_s = scipy.linalg.null_space(np.hstack([c2, d21]))  # basis of ker [C2 D21], shape (n + n_w, .)
    outer_r = scipy.linalg.block_diag(n_r, np.eye(n_w))
    outer_s = scipy.linalg.block_diag(n_s, np.eye(n_z))
    big_r = cp.bmat([[a @ r + r @ a.T, r @ c1.T, b1], [c1 @ r, -gamma * np.eye(n_z), d11], [b1.T, d11.T, -gamma * np.eye(n_w)]])
    big_s = cp.bmat([[a.T @ s + s @ a, s @ b1, c1.T], [b1.T @ s, -gamma * np.eye(n_w), d11.T], [c1, d11, -gamma * np.eye(n_z)]])
    return [
        lmi.sym(outer_r.T @ big_r @ outer_r) << -lmi.MARGIN * np.eye(outer_r.shape[1]),
        lmi.sym(outer_s.T @ big_s @ outer_s) << -lmi.MARGIN * np.eye(outer_s.shape[1]),
    ]


def _bounded_real_lmi(plant: GeneralisedPlant, gamma, x, y, ahat, bhat, chat, dhat):
    """Closed-loop bounded-real LMI in the linearising variables (Scherer, Gahinet and Chilali 1997).

    With ``P = [[Y, N], [N', *]]``, ``P^-1 = [[X, M], [M', *]]`` and the congruence
    ``diag([[X, I], [M', 0]], I, I)`` the bounded-real inequality of F_l(P, K) is
    affine in (X, Y, Ahat, Bhat, Chat, Dhat) for fixed gamma.
    """
    import cvxpy as cp

    a, b1, b2, c1, c2, d11, d12, d21 = plant.a, plant.b1, plant.b2, plant.c1, plant.c2, plant.d11, plant.d12, plant.d21
    n_w, _, n_z, _ = plant.dims
    ax = a @ x + b2 @ chat
    ya = y @ a + bhat @ c2
    bw1 = b1 + b2 @ dhat @ d21
    bw2 = y @ b1 + bhat @ d21
    cz1 = c1 @ x + d12 @ chat
    cz2 = c1 + d12 @ dhat @ c2
    dzw = d11 + d12 @ dhat @ d21
    return cp.bmat(
        [
            [ax + ax.T, a + b2 @ dhat @ c2 + ahat.T, bw1, cz1.T],
            [(a + b2 @ dhat @ c2).T + ahat, ya + ya.T, bw2, cz2.T],
            [bw1.T, bw2.T, -gamma * np.eye(n_w), dzw.T],
            [cz1, cz2, dzw, -gamma * np.eye(n_z)],
        ]
    )


def lmi_full_order(model: LinearModel, weights: MixedSensitivityWeights, shift: float, backoff: float = 0.01, coupling: float = 1.5) -> FullOrderResult:
    """Full-order H-infinity controller from LMIs (cvxpy + Clarabel), seed 5.3.3.

    Two semidefinite programs on the shifted plant (module docstring):

    1. gamma_opt: minimise gamma subject to the Gahinet-Apkarian existence LMIs
       (5.16)-(5.18) in R, S (small LMIs: the controller is eliminated);
    2. the controller: at ``gamma_d = (1 + backoff) gamma_opt``, a feasible point of
       the bounded-real LMI in the linearising variables of Scherer, Gahinet and
       Chilali (1997), with ``[[X, c I], [c I, Y]] > 0`` (c = `coupling` > 1, so
       every eigenvalue of X Y exceeds c^2 and ``I - X Y`` is far from singular),
       then the controller by their explicit formulas with ``M = I``,
       ``N = I - Y X`` (``M N' = I - X Y``).

    The seed's route (5.20)-(5.22) instead fixes the closed-loop Lyapunov matrix
    X_cl (5.21) and solves (5.22) for the controller; here X_cl has a condition
    number of ~1e8 and Clarabel fails on (5.22), while step 2 stays well scaled.
    The seed also let ``I - R S`` lose rank (5.19) to reach order 11; this design is
    full order (the order of the generalised plant). Strict inequalities use the
    margin of :mod:`quad_control.synthesis.lmi`.
    """
    import cvxpy as cp

    if not coupling >= 1.0:
        raise ValueError(f"coupling = {coupling!r}: expected >= 1")
    plant = shifted_plant(model, weights, shift)
    n = plant.order
    n_w, n_u, n_z, n_v = plant.dims
    eye = np.eye(n)
    r, s = cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True)
    gamma = cp.Variable()
    first = cp.Problem(cp.Minimize(gamma), [*_projected_lmis(plant, gamma, r, s), lmi.sym(cp.bmat([[r, eye], [eye, s]])) >> lmi.MARGIN * np.eye(2 * n)])
    lmi.solve(first, "lmi_full_order: minimum gamma of (5.16)-(5.18)")
    gamma_opt = float(gamma.value)
    gamma_d = (1.0 + backoff) * gamma_opt

    x, y = cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True)
    ahat, bhat, chat, dhat = cp.Variable((n, n)), cp.Variable((n, n_v)), cp.Variable((n_u, n)), cp.Variable((n_u, n_v))
    second = cp.Problem(
        cp.Minimize(0),
        [
            lmi.sym(_bounded_real_lmi(plant, gamma_d, x, y, ahat, bhat, chat, dhat)) << -lmi.MARGIN * np.eye(2 * n + n_w + n_z),
            lmi.sym(cp.bmat([[x, coupling * eye], [coupling * eye, y]])) >> lmi.MARGIN * np.eye(2 * n),
        ],
    )
    stats = lmi.solve(second, f"lmi_full_order: controller at gamma = {gamma_d:.6g}")
    xv, yv = 0.5 * (x.value + x.value.T), 0.5 * (y.value + y.value.T)
    a, b2, c2 = plant.a, plant.b2, plant.c2
    dk = dhat.value
    n_mat = eye - yv @ xv
    ck = chat.value - dk @ c2 @ xv
    bk = np.linalg.solve(n_mat, bhat.value - yv @ b2 @ dk)
    ak = np.linalg.solve(n_mat, ahat.value - n_mat @ bk @ c2 @ xv - yv @ b2 @ ck - yv @ (a + b2 @ dk @ c2) @ xv)
    solver = lmi.solver_record(stats)
    solver["cond_I_minus_YX"] = float(np.linalg.cond(n_mat))
    return FullOrderResult(StateSpace(ak, bk, ck, dk), gamma_opt, gamma_d, solver)


def reduced_glover_doyle(model: LinearModel, weights: MixedSensitivityWeights, shift: float, order: int, gamma_tol: float = 1e-3) -> StateSpace:
    """Glover-Doyle controller reduced to `order` states by balanced singular perturbation (DC gain kept).

    A starting point for the structured synthesis: python-control ``balred`` with
    ``method="matchdc"`` (SLICOT ``AB09ND``), which keeps the near-integrators the
    low-frequency weights ask for. Order 0 gives the DC gain.
    """
    import control

    full = glover_doyle(model, weights, shift, gamma_tol=gamma_tol).controller
    if order >= full.order:
        raise ValueError(f"reduced_glover_doyle: order {order} is not below the full order {full.order}")
    if order == 0:
        dc = full.d - full.c @ np.linalg.solve(full.a, full.b)
        return StateSpace.gain(dc)
    reduced = control.balred(control.ss(full.a, full.b, full.c, full.d), order, method="matchdc")
    return StateSpace(reduced.A, reduced.B, reduced.C, reduced.D)
