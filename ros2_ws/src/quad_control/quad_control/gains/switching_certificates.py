"""Switching certificates of seed section 6.4 as values, and their numpy checks (no solver).

A certificate is what a gain file stores: the Lyapunov matrices and constants of the
minimum-dwell-time (Theorem 6.4.1) or average-dwell-time (Theorem 6.4.2) theorem for the
inner loop of chapter 6 while plant and controller switch between the healthy and the
faulty mode. This module holds the values (:class:`DwellTimeCertificate`,
:class:`AverageDwellTimeCertificate`), the closed loops they are about (:class:`SwitchedLoops`)
and the re-checks run when a gain file loads (:func:`verify_switched_design`), all with
numpy and scipy only; finding a certificate (the LMI search, cvxpy) is
:mod:`quad_control.synthesis.dwell_time`, simulating the switched system
:mod:`quad_control.synthesis.switched_simulation`.

Closed loops are generic matrices: ``matched[i]`` is A_i = A_{i,i} (plant i with
controller i) and ``mismatched[(i, j)]`` is A_{i,j} (plant i still driven by controller j
during the detection delay), both built with
:func:`quad_control.gains.models.closed_loop_matrix` (seed 6.24); :func:`switched_loops`
does that for a model and one controller per mode. The controller state is kept across a
switch (seed Remarks 4 and 6), so all loops have the same dimension.

Theorem 6.4.1 (minimum dwell time, :func:`verify_dwell_time`)
    S_i > 0 with A_i' S_i + S_i A_i < 0 (6.27) and
    exp(A_i' T_d) S_j exp(A_i T_d) - S_i < 0 for i != j (6.28): switching with dwell
    time >= T_d is stable.

Theorem 6.4.2 with Lemma 6.4.1 (average dwell time with detection delay T_D, :func:`verify_average_dwell_time`)
    For 0 < alpha < 1, beta > 0, mu > 1, P_i > 0 with A_i' P_i + P_i A_i + alpha P_i <= 0
    (6.45), A_{i,j}' P_i + P_i A_{i,j} - beta P_i <= 0 (6.46) and P_i - mu P_j <= 0 (6.47):
    every switching signal with average dwell time T_a > T_a* =
    (T_D (alpha + beta) + ln mu) / alpha (6.42) is stable (:func:`average_dwell_time_bound`).

Chapter 7, a hysteresis band on min-switching (:func:`verify_hysteresis_band`)
    For state feedbacks K_i with P_i on the LOE polytope: every x' P_i x decays on the
    region where the rule "keep i while x' P_i x <= mu_h min_k x' P_k x" may hold i
    (S-procedure, the stability part of (7.29)/(7.77) at mu_h): the rule is then stable.

Each check recomputes the largest eigenvalue of every inequality's left-hand side from
the stored matrices alone and raises :class:`CertificateError` naming the inequality, the
mode (pair) and the eigenvalue.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from scipy.linalg import expm

from quad_control.gains.design import Design, StateSpace
from quad_control.gains.matrix_checks import max_eig
from quad_control.gains.models import ModeSet, closed_loop_matrix
from quad_control.gains.registry import verify_modes_stable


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
        matched = as_loops(self.matched, "matched")
        mismatched = _mismatched(self.mismatched, len(matched), matched[0].shape[0])
        object.__setattr__(self, "modes", mode_names(self.modes, len(matched)))
        object.__setattr__(self, "matched", matched)
        object.__setattr__(self, "mismatched", mismatched)


def switched_loops(mode_set: ModeSet, controllers: Mapping[str, StateSpace]) -> SwitchedLoops:
    """Matched and mismatched closed loops of `mode_set` with one controller per mode.

    Parameters
    ----------
    mode_set : ModeSet
        Plant per mode (e.g. :func:`quad_control.gains.models.iloc_rotational`).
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
        :func:`quad_control.synthesis.lmi.solver_record` of the accepted solve.
    """

    modes: tuple[str, ...]
    dwell_time_s: float
    lyapunov: tuple[np.ndarray, ...]
    bisection: Mapping[str, Any] = field(default_factory=dict)
    solver: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "lyapunov", as_matrices(self.lyapunov, "DwellTimeCertificate.lyapunov"))
        object.__setattr__(self, "modes", mode_names(self.modes, len(self.lyapunov)))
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
        :func:`quad_control.synthesis.lmi.solver_record` of the accepted solve.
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
        object.__setattr__(self, "lyapunov", as_matrices(self.lyapunov, "AverageDwellTimeCertificate.lyapunov"))
        object.__setattr__(self, "modes", mode_names(self.modes, len(self.lyapunov)))
        check_adt_parameters(self.alpha, self.beta, self.mu, self.detection_delay_s)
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
    check_adt_parameters(alpha, beta, mu, detection_delay_s)
    return (detection_delay_s * (alpha + beta) + math.log(mu)) / alpha


# --- Theorem 6.4.1 ---------------------------------------------------------------------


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
    loops = as_loops(closed_loops, "closed_loops")
    _same_shape(cert.lyapunov, loops, cert.modes)
    return dwell_violations(loops, cert.lyapunov, cert.dwell_time_s, cert.modes)


def dwell_violations(loops: Sequence[np.ndarray], s: Sequence[np.ndarray], t_d: float, names: Sequence[str]) -> dict[str, float]:
    """Largest eigenvalue of each side of (6.27)-(6.28) for loops A_i (n, n), S_i (n, n) and T_d [s]; raises :class:`CertificateError` on a violation."""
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
    return adt_violations(loops, cert.lyapunov, cert.alpha, cert.beta, cert.mu)


def adt_violations(loops: SwitchedLoops, p: Sequence[np.ndarray], alpha: float, beta: float, mu: float) -> dict[str, float]:
    """Largest eigenvalue of each side of (6.45)-(6.47) for `loops`, P_i (n, n), alpha, beta [1/s] and mu; raises :class:`CertificateError` on a violation."""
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


# --- chapter 7: a hysteresis band on the min-switching rule ------------------------------------

#: Smallest certified decay rate [1/s] of the active Lyapunov function on its band (strictness margin of the check).
HYSTERESIS_DECAY_MARGIN = 1e-6
#: Iterations of the golden-section search on the S-procedure multiplier (the interval shrinks by 0.618 each).
_GOLDEN_STEPS = 80


@dataclass(frozen=True)
class HysteresisCertificate:
    """Result of :func:`verify_hysteresis_band`: the band certified and the decay rate it guarantees.

    Attributes
    ----------
    band : float
        mu_h >= 1 of the rule "keep the active i while x' P_i x <= mu_h min_j x' P_j x, else the argmin".
    decay_rate : float
        alpha [1/s]: on its band the active V_i decays at least as exp(-alpha t), on every vertex.
    multipliers : mapping of str to float
        S-procedure multiplier tau >= 0 found per ``"<gain i>@<vertex j>"``.
    rates : mapping of str to float
        Certified decay rate [1/s] per ``"<gain i>@<vertex j>"`` (the smallest is `decay_rate`).
    """

    band: float
    decay_rate: float
    multipliers: Mapping[str, float]
    rates: Mapping[str, float]


def band_decay_rate(closed_loop: np.ndarray, p_active: np.ndarray, others: Sequence[np.ndarray], band: float) -> tuple[float, float]:
    """Best decay rate of ``V_i = x' P_i x`` along ``x' = A x`` on the band ``{x : x' P_i x <= band x' P_k x for all k != i}``.

    The S-procedure: if ``A' P_i + P_i A + tau C + alpha P_i <= 0`` with
    ``C = sum_k (band P_k - P_i)`` and ``tau >= 0``, then ``V_i' <= -alpha V_i`` wherever
    every ``x' (band P_k - P_i) x >= 0``, i.e. on the band. With two modes (one k) the
    S-lemma makes this exact. The largest alpha over tau is ``-max_tau lambda_max(L^-1 (M +
    tau C) L^-T)`` (``P_i = L L'``, ``M = A' P_i + P_i A``), a concave function of tau
    searched by golden section on ``[0, tau_max]``, beyond which the positive part of C dominates.
    tau = 0 is the robust case: ``P_i`` certifies the loop for every state.

    Parameters
    ----------
    closed_loop : numpy.ndarray, shape (n, n)
        ``A + B_j K_i`` [1/s] (vertex j, gain i).
    p_active : numpy.ndarray, shape (n, n)
        P_i, symmetric positive definite.
    others : sequence of numpy.ndarray, each (n, n)
        P_k of the other modes.
    band : float
        mu_h >= 1.

    Returns
    -------
    (float, float)
        alpha [1/s] (certified iff > 0) and the multiplier tau achieving it.
    """
    chol = np.linalg.cholesky(p_active)
    inv = np.linalg.inv(chol)
    m = inv @ (closed_loop.T @ p_active + p_active @ closed_loop) @ inv.T
    c = inv @ sum(band * pk - p_active for pk in others) @ inv.T

    def top(tau: float) -> float:
        return max_eig(m + tau * c)

    positive = float(np.linalg.eigvalsh(0.5 * (c + c.T)).max())
    # Past tau_max, tau * lambda_max(C) outweighs M: lambda_max(M + tau C) >= lambda_min(M) + tau lambda_max(C) > |top(0)|.
    # (C <= 0, a band reduced to C's null space, has no such bound; 1e6 then stands for "large".)
    low, high = 0.0, (2.0 * (abs(top(0.0)) + float(np.linalg.norm(m, 2))) / positive + 1.0) if positive > 0.0 else 1e6
    ratio = 0.5 * (math.sqrt(5.0) - 1.0)
    a, b = high - ratio * (high - low), low + ratio * (high - low)
    fa, fb = top(a), top(b)
    for _ in range(_GOLDEN_STEPS):
        if fa <= fb:
            high, b, fb = b, a, fa
            a = high - ratio * (high - low)
            fa = top(a)
        else:
            low, a, fa = a, b, fb
            b = low + ratio * (high - low)
            fb = top(b)
    candidates = [(top(0.0), 0.0), (fa, a), (fb, b)]
    best, tau = min(candidates)
    return -best, tau


def verify_hysteresis_band(
    gains: Sequence[np.ndarray],
    lyapunov: Sequence[np.ndarray],
    vertices: Sequence[tuple[np.ndarray, np.ndarray]],
    band: float,
    modes: Sequence[str] | None = None,
    what: str = "design",
) -> HysteresisCertificate:
    """Certify the min-switching rule with a relative hysteresis band mu_h for state feedbacks on a polytope (seed 7.3, 7.4).

    The rule keeps the active gain i while ``x' P_i x <= mu_h min_k x' P_k x`` and otherwise
    takes the argmin (the form of the relaxed rule (7.28)/(7.75), applied to any design).
    Then (i) at a switch ``V_sigma = x' P_sigma x`` drops by the factor mu_h at least (the rule
    leaves i only for the argmin k, with ``mu_h V_k < V_i``), and (ii) if on every vertex j of the polytope the active V_i decays on its band
    (:func:`band_decay_rate` > 0 for every ``A + B_j K_i``), it decays for every convex
    combination (the condition is affine in the vertex weights) and for any time-varying
    lambda(t). So ``V_sigma(x(t)) <= exp(-alpha t) V_sigma(x(0))``: globally exponentially
    stable. This is the stability part of the relaxed Lyapunov-Metzler inequality (7.29)/(7.77)
    with a multiplier free per (i, j) in place of gamma_i; with mu_h = 1 it is the
    min-switching one (7.18)/(7.68). The design's H-inf / H2 bound is not re-established
    by this check (its LMI was solved for the design's own mu).

    Parameters
    ----------
    gains : sequence of numpy.ndarray, each (m, n)
        K_i, ``u = K_i x``.
    lyapunov : sequence of numpy.ndarray, each (n, n)
        P_i of the rule, symmetric positive definite.
    vertices : sequence of (numpy.ndarray (n, n), numpy.ndarray (n, m))
        (A_j, B_j) of the polytope's vertices.
    band : float
        mu_h >= 1.
    modes : sequence of str, optional
        Names of the gains (in errors and keys).
    what : str
        Names the design in errors.

    Returns
    -------
    HysteresisCertificate

    Raises
    ------
    CertificateError
        Some gain's V_i does not decay on its band on some vertex (names both, the band and the rate).
    ValueError
        Bad shapes or a band < 1.
    """
    if not (isinstance(band, (int, float)) and math.isfinite(band) and band >= 1.0):
        raise ValueError(f"{what}: hysteresis band = {band!r}: expected a finite value >= 1")
    ps = as_matrices(lyapunov, f"{what}: lyapunov")
    names = mode_names(modes, len(ps))
    if len(gains) != len(ps) or len(ps) < 2:
        raise ValueError(f"{what}: expected one gain per Lyapunov matrix and at least two modes, got {len(gains)} gains, {len(ps)} matrices")
    _positive_definite(ps, names, "P")
    multipliers, rates = {}, {}
    for i, k in enumerate(gains):
        k = np.asarray(k, dtype=float)
        for j, (a, b) in enumerate(vertices):
            a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
            if k.shape != (b.shape[1], a.shape[0]) or ps[i].shape != a.shape:
                raise ValueError(f"{what}: gain {names[i]} {k.shape}, P {ps[i].shape} do not fit vertex {j} (A {a.shape}, B {b.shape})")
            key = f"{names[i]}@{j}"
            rates[key], multipliers[key] = band_decay_rate(a + b @ k, ps[i], [p for n, p in enumerate(ps) if n != i], float(band))
            if not rates[key] >= HYSTERESIS_DECAY_MARGIN:
                raise CertificateError(
                    f"{what}: hysteresis band mu_h = {band:g} not certified: on vertex {j} gain {names[i]}'s x' P_i x does not decay on its band "
                    f"(best rate {rates[key]:.6g} 1/s at tau = {multipliers[key]:.6g}; needs >= {HYSTERESIS_DECAY_MARGIN:g})"
                )
    return HysteresisCertificate(float(band), min(rates.values()), MappingProxyType(multipliers), MappingProxyType(rates))


# --- the gain-file load-time check -----------------------------------------------------------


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


# --- helpers -----------------------------------------------------------------------------------


def as_loops(matrices: Sequence[np.ndarray], what: str) -> tuple[np.ndarray, ...]:
    """At least two finite square closed-loop matrices of one shape (n, n), read-only copies; `what` names them in errors."""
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


def as_matrices(mats: Sequence[np.ndarray], what: str) -> tuple[np.ndarray, ...]:
    """Finite square matrices (e.g. Lyapunov matrices), read-only copies; `what` names them in errors."""
    out = []
    for k, m in enumerate(mats):
        m = np.array(m, dtype=float)
        if m.ndim != 2 or m.shape[0] != m.shape[1] or not np.all(np.isfinite(m)):
            raise ValueError(f"{what}[{k}]: expected a finite square matrix, got shape {m.shape}")
        m.setflags(write=False)
        out.append(m)
    return tuple(out)


def mode_names(modes: Sequence[str] | None, n: int) -> tuple[str, ...]:
    """`n` distinct mode names (default ``"0"``, ``"1"``, ...)."""
    names = tuple(str(i) for i in range(n)) if modes is None else tuple(modes)
    if len(names) != n or len(set(names)) != n:
        raise ValueError(f"mode names {names}: expected {n} distinct names")
    return names


def _same_shape(mats: Sequence[np.ndarray], loops: Sequence[np.ndarray], names: Sequence[str]) -> None:
    if len(mats) != len(loops):
        raise CertificateError(f"certificate has {len(mats)} Lyapunov matrices for {len(loops)} closed loops (modes {list(names)})")
    for name, m, a in zip(names, mats, loops):
        if m.shape != a.shape:
            raise CertificateError(f"Lyapunov matrix of mode '{name}' has shape {m.shape}, its closed loop {a.shape}")


def check_adt_parameters(alpha: float | None, beta: float, mu: float, t_d: float) -> None:
    """Theorem 6.4.2's hypotheses on the constants; `alpha` None when it is to be bisected."""
    if alpha is not None and not 0 < alpha < 1:
        raise ValueError(f"Theorem 6.4.2 needs 0 < alpha < 1; got alpha = {alpha}")
    if not (beta > 0 and mu > 1 and t_d >= 0 and all(np.isfinite([beta, mu, t_d]))):
        raise ValueError(f"Theorem 6.4.2 needs beta > 0, mu > 1, T_D >= 0 (finite); got beta = {beta}, mu = {mu}, T_D = {t_d}")


def _positive_definite(mats: Sequence[np.ndarray], names: Sequence[str], symbol: str) -> None:
    for name, m in zip(names, mats):
        scale = max(1.0, float(np.abs(m).max()))
        if np.abs(m - m.T).max() > 1e-9 * scale:
            raise CertificateError(f"{symbol}_i > 0: {symbol} of mode '{name}' is not symmetric (max |{symbol} - {symbol}'| = {np.abs(m - m.T).max():.3g})")
        low = float(np.linalg.eigvalsh(m).min())
        if not low > 0:
            raise CertificateError(f"{symbol}_i > 0 violated for mode '{name}': smallest eigenvalue {low:.6g}")


def _negative(m: np.ndarray, label: str, strict: bool) -> float:
    top = max_eig(m)
    if (top >= 0) if strict else (top > 0):
        raise CertificateError(f"{label} violated: largest eigenvalue {top:.6g}")
    return top
