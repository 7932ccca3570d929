"""Switching certificates of seed section 6.4: minimum dwell time and average dwell time.

Both certify the inner loop of chapter 6 while the plant and its controller switch
between the healthy and the faulty mode. Closed loops are generic matrices:
``matched[i]`` is A_i = A_{i,i} (plant i with controller i) and
``mismatched[(i, j)]`` is A_{i,j} (plant i still driven by controller j during the
detection delay), both built with :func:`quad_control.synthesis.models.closed_loop_matrix`
(seed 6.24); :func:`switched_loops` does that for a model and one controller per mode.
The controller state is kept across a switch (seed Remarks 4 and 6), so all loops have
the same dimension.

Theorem 6.4.1 (minimum dwell time, :func:`minimum_dwell_time`)
    Find S_i > 0 with A_i' S_i + S_i A_i < 0 (6.27) and
    exp(A_i' T_d) S_j exp(A_i T_d) - S_i < 0 for i != j (6.28). Feasibility is
    monotone in T_d (feasible at T_d implies feasible at every T >= T_d with the same
    S_i, since exp(A_i' t) S_i exp(A_i t) <= S_i), and T_d = 0 is never feasible for
    two or more modes (S_j < S_i and S_i < S_j), so bisection on [0, T_hi] finds the
    smallest certified T_d to a stated tolerance.

Theorem 6.4.2 with Lemma 6.4.1 (average dwell time with detection delay T_D, :func:`average_dwell_time`)
    For given 0 < alpha < 1, beta > 0, mu > 1 find P_i > 0 with
    A_i' P_i + P_i A_i + alpha P_i <= 0 (6.45), A_{i,j}' P_i + P_i A_{i,j} - beta P_i <= 0
    (6.46) and P_i - mu P_j <= 0 (6.47); then every switching signal with average dwell
    time T_a > T_a* = (T_D (alpha + beta) + ln mu) / alpha (6.42) is stable.
    Remark 5: choose mu and beta, bisect on alpha (feasibility is monotone: a smaller
    alpha keeps the same P_i feasible); :func:`search_average_dwell_time` repeats that
    over candidate (mu, beta) pairs and keeps the smallest T_a*.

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
    re-verification (:func:`verify_dwell_time`, :func:`verify_average_dwell_time`) of
    the matrices mapped back to the original coordinates passes, so a certificate is
    never more optimistic than its stored matrices.

Pipeline and meaning
    :func:`certify_switched_design` adds both certificates to a switched design (and
    their settings and solver records); :func:`verify_switched_design` is its gain-file
    load-time verifier (the registry's ``verify(design, mode_set)`` signature).
    :func:`simulate_switched` integrates (6.26) / (6.36) exactly under a
    :func:`periodic_schedule`, with V(t) from a certificate, so a user can see V fall
    from switch to switch (Theorem 6.4.1), stay under the envelope of Lemma 6.4.1
    (:meth:`AverageDwellTimeCertificate.envelope`), and switching that violates the
    bound diverge on a designed counterexample.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov

from quad_control.synthesis import lmi
from quad_control.synthesis.design import Design, DesignKind, StateSpace
from quad_control.synthesis.models import ModeSet, build_model, closed_loop_matrix
from quad_control.synthesis.registry import verify_modes_stable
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


class CertificateError(ValueError):
    """A certificate does not satisfy its inequalities; the message names which, the modes and the eigenvalue."""


# --- closed loops ----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SwitchedLoops:
    """Closed loops of a switched output-feedback design, seed (6.24)/(6.37).

    Attributes
    ----------
    modes : tuple of str
        Mode names, N >= 2.
    matched : tuple of numpy.ndarray
        A_i = A_{i,i}, each (n, n): plant i with controller i.
    mismatched : mapping of (int, int) to numpy.ndarray
        A_{i,j} for every i != j, each (n, n): plant i with controller j.
    """

    modes: tuple[str, ...]
    matched: tuple[np.ndarray, ...]
    mismatched: Mapping[tuple[int, int], np.ndarray]

    def __post_init__(self) -> None:
        matched = _loops(self.matched, "matched")
        mismatched = _mismatched(self.mismatched, len(matched), matched[0].shape[0])
        object.__setattr__(self, "modes", _mode_names(self.modes, len(matched)))
        object.__setattr__(self, "matched", matched)
        object.__setattr__(self, "mismatched", mismatched)


def switched_loops(mode_set: ModeSet, controllers: Mapping[str, StateSpace]) -> SwitchedLoops:
    """Matched and mismatched closed loops of `mode_set` with one controller per mode.

    Parameters
    ----------
    mode_set : ModeSet
        Plant per mode (e.g. :func:`quad_control.synthesis.models.iloc_rotational`).
    controllers : mapping of str to StateSpace
        Continuous controller per mode name, all of the same order (the controller
        state is kept across a switch), input e = r - y, output u (seed 6.23).

    Returns
    -------
    SwitchedLoops
    """
    missing = [m for m in mode_set.modes if m not in controllers]
    if missing:
        raise ValueError(f"switched_loops: no controller for mode(s) {missing} of model {mode_set.name}")
    ks = [controllers[m] for m in mode_set.modes]
    orders = {m: k.order for m, k in zip(mode_set.modes, ks)}
    if len(set(orders.values())) != 1:
        raise ValueError(f"switched_loops: controller orders differ {orders}; the switched loop keeps one controller state")
    for m, k in zip(mode_set.modes, ks):
        if k.dt is not None:
            raise ValueError(f"switched_loops: controller '{m}' is discrete (dt = {k.dt} s); certificates need the continuous design")
    n = len(ks)
    matched = tuple(closed_loop_matrix(mode_set.models[i], ks[i]) for i in range(n))
    mismatched = {(i, j): closed_loop_matrix(mode_set.models[i], ks[j]) for i in range(n) for j in range(n) if i != j}
    return SwitchedLoops(mode_set.modes, matched, mismatched)


# --- certificates ----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DwellTimeCertificate:
    """Theorem 6.4.1 certificate: switching with dwell time >= `dwell_time_s` is stable.

    Attributes
    ----------
    modes : tuple of str
    dwell_time_s : float
        T_d [s] at which (6.27)-(6.28) hold with `lyapunov`.
    lyapunov : tuple of numpy.ndarray
        S_i, each (n, n), symmetric positive definite, scaled so the smallest
        eigenvalue over all modes is 1.
    bisection : mapping
        How T_d was found: ``infeasible_below_s`` (largest T_d tried without a
        certificate; 0 always is one, so the minimum lies in
        [infeasible_below_s, dwell_time_s] up to the strictness margin),
        ``tolerance_s``, ``steps`` (LMI solves), ``initial_s``, ``max_s``, ``kappa``,
        ``margin``. Empty for a certificate read back from a gain file.
    solver : mapping
        :func:`lmi.solver_record` of the accepted solve.
    """

    modes: tuple[str, ...]
    dwell_time_s: float
    lyapunov: tuple[np.ndarray, ...]
    bisection: Mapping[str, Any] = field(default_factory=dict)
    solver: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "lyapunov", _matrices(self.lyapunov, "DwellTimeCertificate.lyapunov"))
        object.__setattr__(self, "modes", _mode_names(self.modes, len(self.lyapunov)))
        if not (np.isfinite(self.dwell_time_s) and self.dwell_time_s > 0):
            raise ValueError(f"DwellTimeCertificate.dwell_time_s = {self.dwell_time_s!r}: expected a finite T_d > 0 s")
        object.__setattr__(self, "bisection", MappingProxyType(dict(self.bisection)))
        object.__setattr__(self, "solver", MappingProxyType(dict(self.solver)))

    def entries(self) -> dict[str, Any]:
        """Gain-file certificate entries: ``dwell_time_s`` and ``dwell_time_lyapunov/<mode>``."""
        out: dict[str, Any] = {"dwell_time_s": float(self.dwell_time_s)}
        out.update({f"dwell_time_lyapunov/{m}": s for m, s in zip(self.modes, self.lyapunov)})
        return out

    @classmethod
    def from_entries(cls, entries: Mapping[str, Any], modes: Sequence[str]) -> DwellTimeCertificate:
        """Rebuild from :meth:`entries` (e.g. a gain file's ``certificates``), for :func:`verify_dwell_time`."""
        keys = ["dwell_time_s"] + [f"dwell_time_lyapunov/{m}" for m in modes]
        missing = [k for k in keys if k not in entries]
        if missing:
            raise KeyError(f"dwell-time certificate entries lack {missing}")
        return cls(tuple(modes), float(entries["dwell_time_s"]), tuple(entries[k] for k in keys[1:]))


@dataclass(frozen=True, eq=False)
class AverageDwellTimeCertificate:
    """Theorem 6.4.2 certificate: average dwell time > `average_dwell_time_s` is stable with delay T_D.

    Attributes
    ----------
    modes : tuple of str
    lyapunov : tuple of numpy.ndarray
        P_i, each (n, n), symmetric positive definite, scaled so min eigenvalue = 1.
    alpha, beta, mu : float
        Decay rate [1/s] of V with the matched controller, growth rate [1/s] with the
        mismatched one, jump bound of V at a switch; 0 < alpha < 1, beta > 0, mu > 1.
    detection_delay_s : float
        T_D [s], longest time the mismatched controller runs after a switch.
    average_dwell_time_s : float
        T_a* [s] of (6.42).
    settings : mapping
        Bisection on alpha (bracket, tolerance, steps), the (mu, beta) grid searched
        and its results, ``kappa``, ``margin``.
    solver : mapping
        :func:`lmi.solver_record` of the accepted solve.
    """

    modes: tuple[str, ...]
    lyapunov: tuple[np.ndarray, ...]
    alpha: float
    beta: float
    mu: float
    detection_delay_s: float
    average_dwell_time_s: float
    settings: Mapping[str, Any] = field(default_factory=dict)
    solver: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "lyapunov", _matrices(self.lyapunov, "AverageDwellTimeCertificate.lyapunov"))
        object.__setattr__(self, "modes", _mode_names(self.modes, len(self.lyapunov)))
        _adt_parameters(self.alpha, self.beta, self.mu, self.detection_delay_s)
        object.__setattr__(self, "settings", MappingProxyType(dict(self.settings)))
        object.__setattr__(self, "solver", MappingProxyType(dict(self.solver)))

    def entries(self) -> dict[str, Any]:
        """Gain-file certificate entries: T_a*, alpha, beta, mu, T_D and ``average_dwell_time_lyapunov/<mode>``."""
        out: dict[str, Any] = {
            "average_dwell_time_s": float(self.average_dwell_time_s),
            "adt_alpha": float(self.alpha),
            "adt_beta": float(self.beta),
            "adt_mu": float(self.mu),
            "detection_delay_s": float(self.detection_delay_s),
        }
        out.update({f"average_dwell_time_lyapunov/{m}": p for m, p in zip(self.modes, self.lyapunov)})
        return out

    @classmethod
    def from_entries(cls, entries: Mapping[str, Any], modes: Sequence[str]) -> AverageDwellTimeCertificate:
        """Rebuild from :meth:`entries` (e.g. a gain file's ``certificates``), for :func:`verify_average_dwell_time`."""
        keys = ["average_dwell_time_s", "adt_alpha", "adt_beta", "adt_mu", "detection_delay_s"]
        mats = [f"average_dwell_time_lyapunov/{m}" for m in modes]
        missing = [k for k in keys + mats if k not in entries]
        if missing:
            raise KeyError(f"average-dwell-time certificate entries lack {missing}")
        t_a, alpha, beta, mu, t_d = (float(entries[k]) for k in keys)
        return cls(tuple(modes), tuple(entries[k] for k in mats), alpha, beta, mu, t_d, t_a)

    def envelope(self, t: np.ndarray, switch_count: np.ndarray, v0: float) -> np.ndarray:
        """Bound on V of Lemma 6.4.1's proof: V(t) <= exp(-alpha t + N(t) [(alpha+beta) T_D + ln mu]) V(0).

        Parameters
        ----------
        t : numpy.ndarray, shape (K,)
            Times since the start [s].
        switch_count : numpy.ndarray, shape (K,)
            Number of plant switches N(t) in (0, t].
        v0 : float
            V at t = 0.

        Returns
        -------
        numpy.ndarray, shape (K,)
        """
        jump = (self.alpha + self.beta) * self.detection_delay_s + math.log(self.mu)
        return v0 * np.exp(-self.alpha * np.asarray(t, float) + jump * np.asarray(switch_count, float))


def average_dwell_time_bound(alpha: float, beta: float, mu: float, detection_delay_s: float) -> float:
    """T_a* = (T_D (alpha + beta) + ln mu) / alpha [s], seed (6.42).

    Parameters
    ----------
    alpha : float
        Decay rate of V with the matched controller [1/s], 0 < alpha < 1.
    beta : float
        Growth rate of V with the mismatched controller [1/s], > 0.
    mu : float
        Jump bound of V at a switch, > 1.
    detection_delay_s : float
        T_D [s], >= 0.
    """
    _adt_parameters(alpha, beta, mu, detection_delay_s)
    return (detection_delay_s * (alpha + beta) + math.log(mu)) / alpha


# --- Theorem 6.4.1 ---------------------------------------------------------------------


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
    loops = _loops(closed_loops, "closed_loops")
    names = _mode_names(modes, len(loops))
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
            "infeasible_below_s": lo, "tolerance_s": float(tolerance_s), "steps": steps,
            "initial_s": float(initial_s), "max_s": float(max_s), "kappa": float(kappa), "margin": lmi.MARGIN,
        },
        solver=lmi.solver_record(stats),
    )


def verify_dwell_time(cert: DwellTimeCertificate, closed_loops: Sequence[np.ndarray]) -> dict[str, float]:
    """Re-check a Theorem 6.4.1 certificate with numpy from its stored S_i and T_d only.

    Parameters
    ----------
    cert : DwellTimeCertificate
    closed_loops : sequence of numpy.ndarray
        A_i in the order of ``cert.modes``.

    Returns
    -------
    dict of str to float
        Largest eigenvalue of each inequality's left-hand side (all < 0), keyed
        e.g. ``"(6.27) healthy"``, ``"(6.28) healthy->faulty"``.

    Raises
    ------
    CertificateError
        Naming the violated inequality, the mode (pair) and the eigenvalue.
    """
    loops = _loops(closed_loops, "closed_loops")
    _same_shape(cert.lyapunov, loops, cert.modes)
    return _dwell_violations(loops, cert.lyapunov, cert.dwell_time_s, cert.modes)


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
        _dwell_violations(loops, mats, t_d, names)
    except CertificateError:
        return None
    return mats, stats


def _dwell_violations(loops, s, t_d, names) -> dict[str, float]:
    if not (np.isfinite(t_d) and t_d > 0):
        raise CertificateError(f"dwell time T_d = {t_d!r} s: expected a finite value > 0")
    _positive_definite(s, names, "S")
    margins = {}
    for i, (a, si) in enumerate(zip(loops, s)):
        margins[f"(6.27) {names[i]}"] = _negative(a.T @ si + si @ a, f"(6.27) A_i' S_i + S_i A_i < 0 for mode i = '{names[i]}'", strict=True)
        phi = expm(a * t_d)
        for j, sj in enumerate(s):
            if j != i:
                label = f"(6.28) exp(A_i' T_d) S_j exp(A_i T_d) - S_i < 0 at T_d = {t_d:.6g} s for i = '{names[i]}', j = '{names[j]}'"
                margins[f"(6.28) {names[i]}->{names[j]}"] = _negative(phi.T @ sj @ phi - si, label, strict=True)
    return margins


# --- Theorem 6.4.2 ---------------------------------------------------------------------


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
    loops = SwitchedLoops(_mode_names(modes, len(matched)), tuple(matched), mismatched)
    for name, a in zip(loops.modes, loops.matched):
        _require_hurwitz(a, f"matched closed loop of mode '{name}'")
    _adt_parameters(alpha, beta, mu, detection_delay_s)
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
            "alpha": "bisected", "alpha_min": float(alpha_min), "alpha_max": float(alpha_max),
            "alpha_upper": hi, "alpha_rtol": float(alpha_rtol), "bisection_steps": steps,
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
                    matched, mismatched, detection_delay_s, mu=mu, beta=beta, modes=modes,
                    alpha_min=floor, alpha_max=upper, alpha_rtol=alpha_rtol, kappa=kappa,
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
        raise lmi.LmiInfeasible(f"search_average_dwell_time: LMIs (6.45)-(6.47) infeasible for every (mu, beta) in {list(mus)} x {list(betas)} at alpha >= {alpha_min}")
    return dataclasses.replace(best, settings={**best.settings, "grid": grid})


def verify_average_dwell_time(
    cert: AverageDwellTimeCertificate, matched: Sequence[np.ndarray], mismatched: Mapping[tuple[int, int], np.ndarray]
) -> dict[str, float]:
    """Re-check a Theorem 6.4.2 certificate with numpy from its stored P_i, alpha, beta, mu, T_D only.

    Also checks that the stored T_a* is not below (6.42) at the stored parameters.

    Returns
    -------
    dict of str to float
        Largest eigenvalue of each inequality's left-hand side (all <= 0).

    Raises
    ------
    CertificateError
        Naming the violated inequality, the mode (pair) and the eigenvalue.
    """
    loops = SwitchedLoops(cert.modes, tuple(matched), mismatched)
    _same_shape(cert.lyapunov, loops.matched, cert.modes)
    bound = average_dwell_time_bound(cert.alpha, cert.beta, cert.mu, cert.detection_delay_s)
    if not cert.average_dwell_time_s >= bound * (1.0 - 1e-12):
        raise CertificateError(f"(6.42): stored T_a* = {cert.average_dwell_time_s:.6g} s is below (T_D (alpha + beta) + ln mu) / alpha = {bound:.6g} s")
    return _adt_violations(loops, cert.lyapunov, cert.alpha, cert.beta, cert.mu)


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
        stats = _quiet_solve(cp.Problem(cp.Minimize(0), cons), f"average dwell time LMIs (6.45)-(6.47) at alpha = {alpha:.6g}, beta = {beta}, mu = {mu}, T_D = {t_d} s")
    except lmi.LmiInfeasible:
        return None
    mats = _normalised([w_inv.T @ v.value @ w_inv for v in p])
    try:
        _adt_violations(loops, mats, alpha, beta, mu)
    except CertificateError:
        return None
    return mats, stats


def _adt_violations(loops: SwitchedLoops, p, alpha, beta, mu) -> dict[str, float]:
    names = loops.modes
    _positive_definite(p, names, "P")
    margins = {}
    for i, a in enumerate(loops.matched):
        label = f"(6.45) A_i' P_i + P_i A_i + alpha P_i <= 0 at alpha = {alpha:.6g} for mode i = '{names[i]}'"
        margins[f"(6.45) {names[i]}"] = _negative(a.T @ p[i] + p[i] @ a + alpha * p[i], label, strict=False)
    for (i, j), a in loops.mismatched.items():
        label = f"(6.46) A_ij' P_i + P_i A_ij - beta P_i <= 0 at beta = {beta:.6g} for plant i = '{names[i]}', controller j = '{names[j]}'"
        margins[f"(6.46) {names[i]},{names[j]}"] = _negative(a.T @ p[i] + p[i] @ a - beta * p[i], label, strict=False)
        label = f"(6.47) P_i - mu P_j <= 0 at mu = {mu:.6g} for i = '{names[i]}', j = '{names[j]}'"
        margins[f"(6.47) {names[i]},{names[j]}"] = _negative(p[i] - mu * p[j], label, strict=False)
    return margins


# --- the design-pipeline step ------------------------------------------------------------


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
        loops.matched, modes=loops.modes, tolerance_s=spec["dwell_tolerance_s"], initial_s=spec["dwell_initial_s"], max_s=spec["dwell_max_s"], kappa=spec["kappa"]
    )
    adt = search_average_dwell_time(
        loops.matched, loops.mismatched, spec["detection_delay_s"], mus=spec["mu"], betas=spec["beta"], modes=loops.modes,
        alpha_min=spec["alpha_min"], alpha_max=spec["alpha_max"], alpha_rtol=spec["alpha_rtol"], kappa=spec["kappa"],
    )
    seed = dict(spec.get("seed_reference", {}))
    return dataclasses.replace(
        design,
        certificates={**design.certificates, **dwell.entries(), **adt.entries()},
        achieved={
            **design.achieved, "dwell_time_s": dwell.dwell_time_s, "average_dwell_time_s": adt.average_dwell_time_s,
            "adt_alpha": adt.alpha, "adt_beta": adt.beta, "adt_mu": adt.mu,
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


def verify_switched_design(design: Design, mode_set: ModeSet) -> None:
    """Load-time check of a certified switched design (the registry's verifier signature).

    Every mode's loop must be stable (:func:`registry.verify_modes_stable`) and the
    stored Theorem 6.4.1 and 6.4.2 certificates must hold for the design's
    controllers on `mode_set` (:func:`verify_dwell_time`, :func:`verify_average_dwell_time`).

    Raises
    ------
    CertificateError
        A certificate is missing or violated.
    ValueError
        A mode's closed loop is unstable.
    """
    verify_modes_stable(design, mode_set)
    loops = switched_loops(mode_set, design.controllers)
    try:
        dwell = DwellTimeCertificate.from_entries(design.certificates, design.modes)
        adt = AverageDwellTimeCertificate.from_entries(design.certificates, design.modes)
    except KeyError as exc:
        raise CertificateError(f"design {design.name}: {exc.args[0]}") from None
    verify_dwell_time(dwell, loops.matched)
    verify_average_dwell_time(adt, loops.matched, loops.mismatched)


# --- simulation of the switched linear system -----------------------------------------------


@dataclass(frozen=True, eq=False)
class SwitchedTrajectory:
    """A simulated trajectory of (6.26) / (6.36), exact (matrix exponentials per constant piece).

    Attributes
    ----------
    t : numpy.ndarray, shape (K,)
        Times [s]: the sample grid plus every plant switching instant.
    x : numpy.ndarray, shape (K, n)
        Closed-loop state.
    plant_mode, controller_mode : numpy.ndarray of int, shape (K,)
        sigma(t) and sigma(t - T_D), right-continuous.
    lyapunov : numpy.ndarray, shape (K,)
        V(t) = x' L_sigma(t) x with the plant mode's Lyapunov matrix (right-continuous).
    switch_times : numpy.ndarray, shape (k,)
        Plant switching instants in (0, t_end].
    """

    t: np.ndarray
    x: np.ndarray
    plant_mode: np.ndarray
    controller_mode: np.ndarray
    lyapunov: np.ndarray
    switch_times: np.ndarray

    def switch_count(self) -> np.ndarray:
        """Number of plant switches N(t) in (0, t] at every sample, shape (K,)."""
        return np.searchsorted(self.switch_times, self.t, side="right")


def periodic_schedule(n_modes: int, dwell_s: float, t_end_s: float, first_mode: int = 0) -> tuple[tuple[float, int], ...]:
    """Switching signal cycling through `n_modes` modes, each held `dwell_s` [s], until `t_end_s` [s].

    Returns
    -------
    tuple of (float, int)
        (switching time [s], new mode index), the first at t = 0.
    """
    if not (dwell_s > 0 and t_end_s > 0 and n_modes >= 1):
        raise ValueError(f"periodic_schedule: need n_modes >= 1, dwell_s > 0, t_end_s > 0; got {n_modes}, {dwell_s}, {t_end_s}")
    count = int(math.floor(t_end_s / dwell_s + 1e-9)) + 1
    return tuple((k * dwell_s, (first_mode + k) % n_modes) for k in range(count) if k * dwell_s < t_end_s)


def simulate_switched(
    matched: Sequence[np.ndarray],
    schedule: Sequence[tuple[float, int]],
    x0: np.ndarray,
    *,
    t_end_s: float,
    lyapunov: Sequence[np.ndarray],
    dt_s: float = 0.01,
    mismatched: Mapping[tuple[int, int], np.ndarray] | None = None,
    detection_delay_s: float = 0.0,
) -> SwitchedTrajectory:
    """Simulate dx/dt = A_{sigma(t), sigma(t - T_D)} x under a switching schedule.

    With ``detection_delay_s = 0`` this is (6.26); otherwise (6.36)-(6.37): after the
    plant switches to i, controller j = sigma(t - T_D) stays on for T_D (A_{i,j}).

    Parameters
    ----------
    matched : sequence of numpy.ndarray
        A_i, each (n, n).
    schedule : sequence of (float, int)
        (time [s], plant mode) pairs, increasing times, the first at 0.
    x0 : numpy.ndarray, shape (n,)
    t_end_s : float
        Final time [s].
    lyapunov : sequence of numpy.ndarray
        L_i used for V(t) = x' L_sigma(t) x (a certificate's ``lyapunov``).
    dt_s : float
        Sample spacing [s].
    mismatched : mapping of (int, int) to numpy.ndarray, optional
        A_{i,j}; required when ``detection_delay_s > 0``.
    detection_delay_s : float
        T_D [s].

    Returns
    -------
    SwitchedTrajectory
    """
    loops = _loops(matched, "matched")
    n = loops[0].shape[0]
    times = np.array([s[0] for s in schedule], float)
    modes = np.array([s[1] for s in schedule], int)
    if times.size == 0 or times[0] != 0.0 or np.any(np.diff(times) <= 0) or np.any((modes < 0) | (modes >= len(loops))):
        raise ValueError("simulate_switched: schedule must start at t = 0 with increasing times and mode indices < number of modes")
    if not (t_end_s > 0 and dt_s > 0 and detection_delay_s >= 0):
        raise ValueError(f"simulate_switched: need t_end_s > 0, dt_s > 0, detection_delay_s >= 0; got {t_end_s}, {dt_s}, {detection_delay_s}")
    if detection_delay_s > 0 and mismatched is None:
        raise ValueError("simulate_switched: detection_delay_s > 0 needs the mismatched loops A_ij")
    lyap = _matrices(lyapunov, "simulate_switched.lyapunov")
    if len(lyap) != len(loops) or any(m.shape != (n, n) for m in lyap):
        raise ValueError(f"simulate_switched: expected {len(loops)} Lyapunov matrices of shape ({n}, {n})")
    pieces = dict(mismatched or {})
    pieces.update({(i, i): a for i, a in enumerate(loops)})

    def mode_at(t: float) -> int:
        return int(modes[np.searchsorted(times, t, side="right") - 1]) if t >= 0 else int(modes[0])

    switch_times = times[1:][times[1:] <= t_end_s]
    grid = np.unique(np.concatenate([np.arange(0.0, t_end_s + 0.5 * dt_s, dt_s), switch_times]))
    events = np.unique(np.concatenate([grid, switch_times + detection_delay_s]))
    events = events[events <= grid[-1]]
    x = np.asarray(x0, float).reshape(n)
    states, cache = {0.0: x.copy()}, {}
    for t_a, t_b in zip(events[:-1], events[1:]):
        key = (mode_at(t_a), mode_at(t_a - detection_delay_s), round(t_b - t_a, 12))
        if key not in cache:
            if key[:2] not in pieces:
                raise ValueError(f"simulate_switched: no closed loop for plant {key[0]} with controller {key[1]}")
            cache[key] = expm(pieces[key[:2]] * (t_b - t_a))
        x = cache[key] @ x
        states[float(t_b)] = x
    xs = np.array([states[float(t)] for t in grid])
    plant = np.array([mode_at(t) for t in grid])
    ctrl = np.array([mode_at(t - detection_delay_s) for t in grid])
    v = np.einsum("ki,kij,kj->k", xs, np.array(lyap)[plant], xs)
    return SwitchedTrajectory(grid, xs, plant, ctrl, v, switch_times)


# --- helpers -----------------------------------------------------------------------------------


def _quiet_solve(problem, name: str) -> lmi.SolveStats:
    """:func:`lmi.solve` without cvxpy's 'inaccurate' warning: near the feasibility edge of a
    bisection an inaccurate solve is expected, and it counts as no certificate."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
        return lmi.solve(problem, name)


def _loops(matrices: Sequence[np.ndarray], what: str) -> tuple[np.ndarray, ...]:
    loops = tuple(np.array(m, dtype=float) for m in matrices)
    if len(loops) < 2:
        raise ValueError(f"{what}: a switched system needs at least two modes, got {len(loops)}")
    shape = loops[0].shape
    for k, a in enumerate(loops):
        if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape != shape:
            raise ValueError(f"{what}[{k}]: expected a square matrix of shape {shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{what}[{k}] has non-finite entries")
        a.setflags(write=False)
    return loops


def _mismatched(matrices: Mapping[tuple[int, int], np.ndarray], n_modes: int, n: int) -> Mapping[tuple[int, int], np.ndarray]:
    expected = {(i, j) for i in range(n_modes) for j in range(n_modes) if i != j}
    keys = {tuple(k) for k in matrices}
    if keys != expected:
        raise ValueError(f"mismatched: expected closed loops A_ij for pairs {sorted(expected)}, got {sorted(keys)}")
    out = {}
    for key in sorted(expected):
        a = np.array(matrices[key], dtype=float)
        if a.shape != (n, n) or not np.all(np.isfinite(a)):
            raise ValueError(f"mismatched[{key}]: expected a finite ({n}, {n}) matrix, got shape {a.shape}")
        a.setflags(write=False)
        out[key] = a
    return MappingProxyType(out)


def _matrices(mats: Sequence[np.ndarray], what: str) -> tuple[np.ndarray, ...]:
    out = []
    for k, m in enumerate(mats):
        m = np.array(m, dtype=float)
        if m.ndim != 2 or m.shape[0] != m.shape[1] or not np.all(np.isfinite(m)):
            raise ValueError(f"{what}[{k}]: expected a finite square matrix, got shape {m.shape}")
        m.setflags(write=False)
        out.append(m)
    return tuple(out)


def _mode_names(modes: Sequence[str] | None, n: int) -> tuple[str, ...]:
    names = tuple(str(i) for i in range(n)) if modes is None else tuple(modes)
    if len(names) != n or len(set(names)) != n:
        raise ValueError(f"mode names {names}: expected {n} distinct names")
    return names


def _same_shape(mats, loops, names) -> None:
    if len(mats) != len(loops):
        raise CertificateError(f"certificate has {len(mats)} Lyapunov matrices for {len(loops)} closed loops (modes {list(names)})")
    for name, m, a in zip(names, mats, loops):
        if m.shape != a.shape:
            raise CertificateError(f"Lyapunov matrix of mode '{name}' has shape {m.shape}, its closed loop {a.shape}")


def _require_hurwitz(a: np.ndarray, what: str) -> None:
    abscissa = float(np.linalg.eigvals(a).real.max())
    if abscissa >= 0:
        raise ValueError(f"{what} is not Hurwitz (largest real part of its eigenvalues {abscissa:.4g} >= 0); no dwell-time certificate exists")


def _adt_parameters(alpha, beta, mu, t_d) -> None:
    """Theorem 6.4.2's hypotheses on the constants; `alpha` None when it is to be bisected."""
    if alpha is not None and not 0 < alpha < 1:
        raise ValueError(f"Theorem 6.4.2 needs 0 < alpha < 1; got alpha = {alpha}")
    if not (beta > 0 and mu > 1 and t_d >= 0 and all(np.isfinite([beta, mu, t_d]))):
        raise ValueError(f"Theorem 6.4.2 needs beta > 0, mu > 1, T_D >= 0 (finite); got beta = {beta}, mu = {mu}, T_D = {t_d}")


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


def _positive_definite(mats, names, symbol) -> None:
    for name, m in zip(names, mats):
        scale = max(1.0, float(np.abs(m).max()))
        if np.abs(m - m.T).max() > 1e-9 * scale:
            raise CertificateError(f"{symbol}_i > 0: {symbol} of mode '{name}' is not symmetric (max |{symbol} - {symbol}'| = {np.abs(m - m.T).max():.3g})")
        low = float(np.linalg.eigvalsh(m).min())
        if not low > 0:
            raise CertificateError(f"{symbol}_i > 0 violated for mode '{name}': smallest eigenvalue {low:.6g}")


def _negative(m: np.ndarray, label: str, strict: bool) -> float:
    top = lmi.max_eig(m)
    if (top >= 0) if strict else (top > 0):
        raise CertificateError(f"{label} violated: largest eigenvalue {top:.6g}")
    return top
