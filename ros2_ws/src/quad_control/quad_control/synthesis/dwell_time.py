"""Finding the switching certificates of seed section 6.4: the LMI searches (cvxpy + Clarabel).

The certificates themselves (values, closed loops, numpy re-checks, the gain-file
verifier) are :mod:`quad_control.gains.switching_certificates`; this module finds them
offline for ``quad synth``.

Theorem 6.4.1 (minimum dwell time, :func:`minimum_dwell_time`)
    Find S_i > 0 with (6.27) and (6.28). Feasibility is monotone in T_d (feasible at
    T_d implies feasible at every T >= T_d with the same S_i, since
    exp(A_i' t) S_i exp(A_i t) <= S_i), and T_d = 0 is never feasible for two or more
    modes (S_j < S_i and S_i < S_j), so bisection on [0, T_hi] finds the smallest
    certified T_d to a stated tolerance.

Theorem 6.4.2 with Lemma 6.4.1 (average dwell time with detection delay T_D, :func:`average_dwell_time`)
    For given 0 < alpha < 1, beta > 0, mu > 1 find P_i > 0 with (6.45)-(6.47); then
    T_a* is (6.42). Remark 5: choose mu and beta, bisect on alpha (feasibility is
    monotone: a smaller alpha keeps the same P_i feasible);
    :func:`search_average_dwell_time` repeats that over candidate (mu, beta) pairs and
    keeps the smallest T_a*.

Reading of the seed's numbers (section 6.4.2)
    The seed prints "alpha = 0.01, mu = 1.04, beta = 0.21" (ILOC, T_D = 0.5 s) giving
    T_a* = 0.7106 s and "alpha = 0.01, mu = 1.04, beta = 0.04" (ILOM, T_D = 0.1 s)
    giving T_a* = 1.1055 s. With (6.42) these values come out only with alpha and
    beta interchanged: (0.5 (0.21 + 0.01) + ln 1.04) / 0.21 = 0.7106 and
    (0.1 (0.04 + 0.01) + ln 1.04) / 0.04 = 1.1055, whereas the literal reading gives
    14.92 s and 4.42 s. Remark 5 agrees with the swap: mu and beta are chosen a priori
    (the common 0.01 is beta) and alpha is the bisected value (0.21, 0.04). The seed's
    "rate of less than 0.9046 Hz" is 1 / 1.1055 s. :data:`DEFAULT_SPECS` uses this
    reading.

Numerics
    cvxpy + Clarabel through :mod:`quad_control.synthesis.lmi`. The LMIs are invariant
    under a common change of state coordinates, so they are solved in balanced
    coordinates x = W z, W = X^(-1/2) with X the mean of the normalised Lyapunov
    solutions of the matched loops (closed loops of a quadcopter mix poles from
    0.1 to 100 rad/s, and Clarabel reports 'optimal_inaccurate' without it). Lyapunov
    variables are normalised I <= S_i <= kappa I there (the LMIs are homogeneous), the
    derivative LMIs are divided by the norm of their loop matrix, and every inequality,
    strict or not, is imposed with the margin :data:`lmi.MARGIN`. A bisection point
    counts as feasible only if the solver reports 'optimal' *and* the numpy
    re-verification (:func:`~quad_control.gains.switching_certificates.dwell_violations`,
    :func:`~quad_control.gains.switching_certificates.adt_violations`) of
    the matrices mapped back to the original coordinates passes, so a certificate is
    never more optimistic than its stored matrices.

Pipeline
    :func:`certify_switched_design` adds both certificates to a switched design (and
    their settings and solver records); its gain-file load-time verifier is
    :func:`quad_control.gains.switching_certificates.verify_switched_design`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov

from quad_control.gains.design import Design, DesignKind
from quad_control.gains.models import build_model
from quad_control.gains.switching_certificates import (
    AverageDwellTimeCertificate,
    CertificateError,
    DwellTimeCertificate,
    SwitchedLoops,
    adt_violations,
    as_loops,
    average_dwell_time_bound,
    check_adt_parameters,
    dwell_violations,
    mode_names,
    switched_loops,
)
from quad_control.synthesis import lmi
from quad_sim.params import VehicleParams

KAPPA = 1e4  # bound on the condition number of each Lyapunov matrix, in balanced coordinates

# Remark 5 grid: the seed's mu = 1.04 and beta = 0.01 first, then coarser values for loops
# whose mismatched controller destabilises the plant (beta must exceed twice its growth rate).
MU_GRID = (1.04, 1.5, 3.0, 10.0, 30.0, 100.0)
BETA_GRID = (0.01, 0.5, 2.0, 10.0, 50.0)

DEFAULT_SPECS: dict[str, dict[str, Any]] = {
    # Keyed by model name (Design.model). alpha is bisected (Remark 5); the seed's
    # values are kept as references with the alpha/beta reading documented above.
    "iloc_rotational": {
        "detection_delay_s": 0.5,
        "mu": list(MU_GRID),
        "beta": list(BETA_GRID),
        "alpha_min": 1e-3,
        "alpha_max": 1.0,
        "alpha_rtol": 1e-2,
        "dwell_tolerance_s": 1e-3,
        "dwell_initial_s": 1.0,
        "dwell_max_s": 60.0,
        "kappa": KAPPA,
        "seed_reference": {"dwell_time_s": 0.63, "average_dwell_time_s": 0.7106, "alpha": 0.21, "beta": 0.01, "mu": 1.04},
    },
    "ilom_rotational": {
        "detection_delay_s": 0.1,
        "mu": list(MU_GRID),
        "beta": list(BETA_GRID),
        "alpha_min": 1e-3,
        "alpha_max": 1.0,
        "alpha_rtol": 1e-2,
        "dwell_tolerance_s": 1e-3,
        "dwell_initial_s": 1.0,
        "dwell_max_s": 60.0,
        "kappa": KAPPA,
        "seed_reference": {"dwell_time_s": 0.85, "average_dwell_time_s": 1.1055, "alpha": 0.04, "beta": 0.01, "mu": 1.04},
    },
}


def minimum_dwell_time(
    closed_loops: Sequence[np.ndarray],
    *,
    modes: Sequence[str] | None = None,
    tolerance_s: float = 1e-3,
    initial_s: float = 1.0,
    max_s: float = 60.0,
    kappa: float = KAPPA,
) -> DwellTimeCertificate:
    """Smallest T_d (to `tolerance_s`) for which LMIs (6.27)-(6.28) are feasible, by bisection.

    Parameters
    ----------
    closed_loops : sequence of numpy.ndarray
        A_i = A_{i,i}, N >= 2 Hurwitz matrices of one shape (n, n).
    modes : sequence of str, optional
        Mode names (default ``"0"``, ``"1"``, ...).
    tolerance_s : float
        Stop when the bracket [infeasible, feasible] is at most this wide [s].
    initial_s : float
        First upper bracket [s]; doubled until feasible.
    max_s : float
        Give up above this T_d [s].
    kappa : float
        Condition-number bound of each S_i in balanced coordinates.

    Returns
    -------
    DwellTimeCertificate

    Raises
    ------
    ValueError
        A loop is not Hurwitz, shapes differ, fewer than two modes, bad settings.
    lmi.LmiInfeasible
        No certificate up to `max_s`.
    """
    loops = as_loops(closed_loops, "closed_loops")
    names = mode_names(modes, len(loops))
    for name, a in zip(names, loops):
        _require_hurwitz(a, f"closed loop of mode '{name}'")
    if not (0 < tolerance_s and 0 < initial_s <= max_s and np.isfinite(max_s)):
        raise ValueError(f"minimum_dwell_time: need 0 < tolerance_s, 0 < initial_s <= max_s < inf; got {tolerance_s}, {initial_s}, {max_s}")
    w, w_inv = _balancing(loops)
    steps = 0

    def attempt(t_d: float):
        nonlocal steps
        steps += 1
        return _dwell_lmi(loops, names, t_d, w, w_inv, kappa)

    lo, hi = 0.0, float(initial_s)
    found = attempt(hi)
    while found is None:
        if hi >= max_s:
            raise lmi.LmiInfeasible(f"minimum_dwell_time: LMIs (6.27)-(6.28) infeasible for every T_d tried up to max_s = {max_s} s (modes {list(names)})")
        lo, hi = hi, min(2.0 * hi, float(max_s))
        found = attempt(hi)
    while hi - lo > tolerance_s:
        mid = 0.5 * (lo + hi)
        result = attempt(mid)
        if result is None:
            lo = mid
        else:
            hi, found = mid, result
    s, stats = found
    return DwellTimeCertificate(
        modes=names,
        dwell_time_s=hi,
        lyapunov=s,
        bisection={
            "infeasible_below_s": lo,
            "tolerance_s": float(tolerance_s),
            "steps": steps,
            "initial_s": float(initial_s),
            "max_s": float(max_s),
            "kappa": float(kappa),
            "margin": lmi.MARGIN,
        },
        solver=lmi.solver_record(stats),
    )


def _dwell_lmi(loops, names, t_d, w, w_inv, kappa):
    import cvxpy as cp

    n = loops[0].shape[0]
    eye = np.eye(n)
    a_hat = [w_inv @ a @ w for a in loops]
    phi_hat = [w_inv @ expm(a * t_d) @ w for a in loops]
    s = [cp.Variable((n, n), symmetric=True, name=f"S_{m}") for m in names]
    cons = []
    for i, ai in enumerate(a_hat):
        cons += [s[i] >> eye, s[i] << kappa * eye]
        cons.append(lmi.sym(ai.T @ s[i] + s[i] @ ai) / np.linalg.norm(ai, 2) << -lmi.MARGIN * eye)  # (6.27)
        for j in range(len(loops)):
            if j != i:
                cons.append(lmi.sym(phi_hat[i].T @ s[j] @ phi_hat[i] - s[i]) << -lmi.MARGIN * eye)  # (6.28)
    try:
        stats = _quiet_solve(cp.Problem(cp.Minimize(0), cons), f"dwell time LMIs (6.27)-(6.28) at T_d = {t_d:.6g} s")
    except lmi.LmiInfeasible:
        return None
    mats = _normalised([w_inv.T @ v.value @ w_inv for v in s])
    try:
        dwell_violations(loops, mats, t_d, names)
    except CertificateError:
        return None
    return mats, stats


def average_dwell_time(
    matched: Sequence[np.ndarray],
    mismatched: Mapping[tuple[int, int], np.ndarray],
    detection_delay_s: float,
    *,
    mu: float,
    beta: float,
    alpha: float | None = None,
    modes: Sequence[str] | None = None,
    alpha_min: float = 1e-3,
    alpha_max: float = 1.0,
    alpha_rtol: float = 1e-2,
    kappa: float = KAPPA,
) -> AverageDwellTimeCertificate:
    """Theorem 6.4.2 certificate for given (mu, beta): LMIs (6.45)-(6.47) and T_a* of (6.42).

    With `alpha` given, checks that one point. Without it (Remark 5), bisects
    geometrically for the largest feasible alpha in [alpha_min, min(alpha_max,
    2 decay rate of the slowest matched loop)), which gives the smallest T_a*.

    Parameters
    ----------
    matched : sequence of numpy.ndarray
        A_i = A_{i,i}, N >= 2 Hurwitz matrices (n, n).
    mismatched : mapping of (int, int) to numpy.ndarray
        A_{i,j} for every i != j, (n, n).
    detection_delay_s : float
        T_D [s].
    mu, beta : float
        mu > 1, beta > 0 [1/s].
    alpha : float, optional
        0 < alpha < 1 [1/s]; None to bisect.
    modes : sequence of str, optional
    alpha_min, alpha_max : float
        Bisection bracket [1/s]; the theorem needs alpha < 1.
    alpha_rtol : float
        Stop when alpha_hi / alpha_lo <= 1 + alpha_rtol.
    kappa : float
        Condition-number bound of each P_i in balanced coordinates.

    Returns
    -------
    AverageDwellTimeCertificate

    Raises
    ------
    lmi.LmiInfeasible
        Infeasible at the given alpha, or already at `alpha_min`.
    ValueError
        Bad shapes, parameters or a non-Hurwitz matched loop.
    """
    loops = SwitchedLoops(mode_names(modes, len(matched)), tuple(matched), mismatched)
    for name, a in zip(loops.modes, loops.matched):
        _require_hurwitz(a, f"matched closed loop of mode '{name}'")
    check_adt_parameters(alpha, beta, mu, detection_delay_s)
    w, w_inv = _balancing(loops.matched)
    steps = 0

    def attempt(a: float):
        nonlocal steps
        steps += 1
        return _adt_lmi(loops, a, beta, mu, detection_delay_s, w, w_inv, kappa)

    where = f"(mu = {mu}, beta = {beta})"
    if alpha is not None:
        found = attempt(float(alpha))
        if found is None:
            raise lmi.LmiInfeasible(f"average dwell time LMIs (6.45)-(6.47) infeasible at alpha = {alpha} {where}, modes {list(loops.modes)}")
        best, search = float(alpha), {"alpha": "given"}
    else:
        decay = -max(np.linalg.eigvals(a).real.max() for a in loops.matched)
        hi = min(float(alpha_max), 2.0 * decay)
        if not (0 < alpha_min < hi <= 1.0 and alpha_rtol > 0):
            raise ValueError(
                f"average_dwell_time: need 0 < alpha_min < min(alpha_max, 2 x slowest decay = {2 * decay:.4g}) <= 1 "
                f"and alpha_rtol > 0; got alpha_min = {alpha_min}, alpha_max = {alpha_max}"
            )
        lo = float(alpha_min)
        found = attempt(lo)
        if found is None:
            raise lmi.LmiInfeasible(f"average dwell time LMIs (6.45)-(6.47) infeasible already at alpha_min = {alpha_min} {where}, modes {list(loops.modes)}")
        while hi / lo > 1.0 + alpha_rtol:
            mid = math.sqrt(lo * hi)
            result = attempt(mid)
            if result is None:
                hi = mid
            else:
                lo, found = mid, result
        best = lo
        search = {
            "alpha": "bisected",
            "alpha_min": float(alpha_min),
            "alpha_max": float(alpha_max),
            "alpha_upper": hi,
            "alpha_rtol": float(alpha_rtol),
            "bisection_steps": steps,
        }
    p, stats = found
    return AverageDwellTimeCertificate(
        modes=loops.modes,
        lyapunov=p,
        alpha=best,
        beta=float(beta),
        mu=float(mu),
        detection_delay_s=float(detection_delay_s),
        average_dwell_time_s=average_dwell_time_bound(best, beta, mu, detection_delay_s),
        settings={**search, "kappa": float(kappa), "margin": lmi.MARGIN},
        solver=lmi.solver_record(stats),
    )


def search_average_dwell_time(
    matched: Sequence[np.ndarray],
    mismatched: Mapping[tuple[int, int], np.ndarray],
    detection_delay_s: float,
    *,
    mus: Sequence[float],
    betas: Sequence[float],
    modes: Sequence[str] | None = None,
    alpha_min: float = 1e-3,
    alpha_max: float = 1.0,
    alpha_rtol: float = 1e-2,
    kappa: float = KAPPA,
) -> AverageDwellTimeCertificate:
    """Remark 5 over a grid: bisect alpha for every (mu, beta) and keep the smallest T_a*.

    Parameters are those of :func:`average_dwell_time`, with `mus` and `betas` the
    candidate values. Two facts prune the search without changing its result:
    the feasible set grows with mu and beta, so pairs are visited from the largest
    down and an alpha infeasible at (mu, beta) bounds the bisection of every pair
    below it; and T_a* falls with alpha, so a pair only needs bisecting above the
    alpha at which it would tie the best T_a* so far (one solve tells whether it can).
    The returned certificate's ``settings["grid"]`` lists every pair with its alpha
    and T_a*, or None and why not ("infeasible" at alpha_min, "not better").

    Raises
    ------
    lmi.LmiInfeasible
        No pair is feasible.
    """
    if not mus or not betas:
        raise ValueError("search_average_dwell_time: mus and betas must be non-empty")
    best, upper_of, grid = None, {}, []
    for mu, beta in sorted({(float(m), float(b)) for m in mus for b in betas}, reverse=True):
        upper = min([float(alpha_max)] + [u for (m, b), u in upper_of.items() if m >= mu and b >= beta])
        floor = float(alpha_min)
        if best is not None:  # T_a*(alpha) < best  <=>  alpha > (T_D beta + ln mu) / (best - T_D)
            floor = max(floor, (detection_delay_s * beta + math.log(mu)) / (best.average_dwell_time_s - detection_delay_s))
        cert, why = None, "infeasible" if upper <= alpha_min else "not better"
        if floor < upper:
            try:
                cert = average_dwell_time(
                    matched,
                    mismatched,
                    detection_delay_s,
                    mu=mu,
                    beta=beta,
                    modes=modes,
                    alpha_min=floor,
                    alpha_max=upper,
                    alpha_rtol=alpha_rtol,
                    kappa=kappa,
                )
            except lmi.LmiInfeasible:
                upper, why = floor, "infeasible" if floor == alpha_min else "not better"
        upper_of[mu, beta] = upper if cert is None else cert.settings["alpha_upper"]
        if cert is None:
            grid.append({"mu": mu, "beta": beta, "alpha": None, "average_dwell_time_s": None, "why": why})
        else:
            grid.append({"mu": mu, "beta": beta, "alpha": cert.alpha, "average_dwell_time_s": cert.average_dwell_time_s})
            best = cert
    if best is None:
        raise lmi.LmiInfeasible(
            f"search_average_dwell_time: LMIs (6.45)-(6.47) infeasible for every (mu, beta) in {list(mus)} x {list(betas)} at alpha >= {alpha_min}"
        )
    return dataclasses.replace(best, settings={**best.settings, "grid": grid})


def _adt_lmi(loops: SwitchedLoops, alpha, beta, mu, t_d, w, w_inv, kappa):
    import cvxpy as cp

    n = loops.matched[0].shape[0]
    eye = np.eye(n)
    p = [cp.Variable((n, n), symmetric=True, name=f"P_{m}") for m in loops.modes]
    cons = []
    for i, a in enumerate(loops.matched):
        ah = w_inv @ a @ w
        cons += [p[i] >> eye, p[i] << kappa * eye]
        cons.append(lmi.sym(ah.T @ p[i] + p[i] @ ah + alpha * p[i]) / np.linalg.norm(ah, 2) << -lmi.MARGIN * eye)  # (6.45)
    for (i, j), a in loops.mismatched.items():
        ah = w_inv @ a @ w
        cons.append(lmi.sym(ah.T @ p[i] + p[i] @ ah - beta * p[i]) / np.linalg.norm(ah, 2) << -lmi.MARGIN * eye)  # (6.46)
        cons.append(lmi.sym(p[i] - mu * p[j]) << -lmi.MARGIN * eye)  # (6.47)
    try:
        stats = _quiet_solve(
            cp.Problem(cp.Minimize(0), cons), f"average dwell time LMIs (6.45)-(6.47) at alpha = {alpha:.6g}, beta = {beta}, mu = {mu}, T_D = {t_d} s"
        )
    except lmi.LmiInfeasible:
        return None
    mats = _normalised([w_inv.T @ v.value @ w_inv for v in p])
    try:
        adt_violations(loops, mats, alpha, beta, mu)
    except CertificateError:
        return None
    return mats, stats


def certify_switched_design(design: Design, params: VehicleParams, spec: Mapping[str, Any] | None = None) -> Design:
    """Add the Theorem 6.4.1 and 6.4.2 certificates to a switched inner-loop design.

    The plant is rebuilt from ``design.model`` / ``design.model_args`` for `params`;
    the controllers are the design's (continuous) ones per mode.

    Parameters
    ----------
    design : Design
        Kind ``SWITCHED_OUTPUT_FEEDBACK``, two or more modes.
    params : VehicleParams
    spec : mapping, optional
        Keys of :data:`DEFAULT_SPECS` (``detection_delay_s``, ``mu`` and ``beta``
        lists, alpha bracket, dwell-time bisection settings, ``seed_reference``);
        default ``DEFAULT_SPECS[design.model]``.

    Returns
    -------
    Design
        A copy with ``certificates`` (both certificates' entries), ``achieved``
        (``dwell_time_s``, ``average_dwell_time_s``, ``adt_alpha``), ``seed_reference``,
        ``settings["switching_certificates"]`` and ``solver["switching_certificates"]``.
    """
    if design.kind is not DesignKind.SWITCHED_OUTPUT_FEEDBACK:
        raise ValueError(f"certify_switched_design: design {design.name} is {design.kind.value}, expected {DesignKind.SWITCHED_OUTPUT_FEEDBACK.value}")
    if spec is None:
        if design.model not in DEFAULT_SPECS:
            raise KeyError(f"certify_switched_design: no default spec for model {design.model!r}; known: {sorted(DEFAULT_SPECS)}")
        spec = DEFAULT_SPECS[design.model]
    spec = dict(spec)
    mode_set = build_model(design.model, params, **design.model_args)
    if tuple(design.modes) != tuple(mode_set.modes):
        raise ValueError(f"certify_switched_design: design modes {design.modes} differ from model {design.model} modes {mode_set.modes}")
    loops = switched_loops(mode_set, design.controllers)
    dwell = minimum_dwell_time(
        loops.matched,
        modes=loops.modes,
        tolerance_s=spec["dwell_tolerance_s"],
        initial_s=spec["dwell_initial_s"],
        max_s=spec["dwell_max_s"],
        kappa=spec["kappa"],
    )
    adt = search_average_dwell_time(
        loops.matched,
        loops.mismatched,
        spec["detection_delay_s"],
        mus=spec["mu"],
        betas=spec["beta"],
        modes=loops.modes,
        alpha_min=spec["alpha_min"],
        alpha_max=spec["alpha_max"],
        alpha_rtol=spec["alpha_rtol"],
        kappa=spec["kappa"],
    )
    seed = dict(spec.get("seed_reference", {}))
    return dataclasses.replace(
        design,
        certificates={**design.certificates, **dwell.entries(), **adt.entries()},
        achieved={
            **design.achieved,
            "dwell_time_s": dwell.dwell_time_s,
            "average_dwell_time_s": adt.average_dwell_time_s,
            "adt_alpha": adt.alpha,
            "adt_beta": adt.beta,
            "adt_mu": adt.mu,
        },
        seed_reference={**design.seed_reference, **{k if k.endswith("_s") else f"adt_{k}": v for k, v in seed.items()}},
        settings={
            **design.settings,
            "switching_certificates": {
                **{k: v for k, v in spec.items() if k != "seed_reference"},
                "dwell_time": dict(dwell.bisection),
                "average_dwell_time": dict(adt.settings),
            },
        },
        solver={**design.solver, "switching_certificates": {"dwell_time": dict(dwell.solver), "average_dwell_time": dict(adt.solver)}},
    )


# --- helpers -----------------------------------------------------------------------------------


def _quiet_solve(problem, name: str) -> lmi.SolveStats:
    """:func:`lmi.solve` without cvxpy's 'inaccurate' warning: near the feasibility edge of a
    bisection an inaccurate solve is expected, and it counts as no certificate."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
        return lmi.solve(problem, name)


def _require_hurwitz(a: np.ndarray, what: str) -> None:
    abscissa = float(np.linalg.eigvals(a).real.max())
    if abscissa >= 0:
        raise ValueError(f"{what} is not Hurwitz (largest real part of its eigenvalues {abscissa:.4g} >= 0); no dwell-time certificate exists")


def _balancing(loops: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """W = X^(-1/2) with X the mean of the unit-norm Lyapunov solutions A_i' X_i + X_i A_i = -I."""
    n = loops[0].shape[0]
    xs = [solve_continuous_lyapunov(a.T, -np.eye(n)) for a in loops]
    x = sum(0.5 * (m + m.T) / np.linalg.norm(m, 2) for m in xs) / len(xs)
    vals, vecs = np.linalg.eigh(x)
    return vecs @ np.diag(vals**-0.5) @ vecs.T, vecs @ np.diag(vals**0.5) @ vecs.T


def _normalised(mats: Sequence[np.ndarray]) -> tuple[np.ndarray, ...]:
    """Symmetrise and scale all matrices by one factor so the smallest eigenvalue is 1 (the LMIs are homogeneous)."""
    sym = [0.5 * (m + m.T) for m in mats]
    low = min(float(np.linalg.eigvalsh(m).min()) for m in sym)
    return tuple(m / low for m in sym) if low > 0 else tuple(sym)
