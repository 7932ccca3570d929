"""H-infinity norms that are cross-checked, and the fast peak-gain routine of the optimiser.

:func:`hinf_norm` is the trusted evaluation used for every reported number:

1. internal stability is decided on the realisation as given (hidden unstable
   modes make the norm infinite, even if the transfer matrix is stable);
2. python-control's L-infinity norm (SLICOT ``AB13DD``) is taken on a minimal
   realisation (``minreal`` first: on a non-minimal closed loop the raw call was
   seen to return a wrong value);
3. a dense logarithmic frequency sweep of the maximum singular value of the
   realisation as given, refined around its largest local maxima, gives an
   independent value;
4. the two must agree to `rtol`, else :class:`HinfNormMismatch` is raised.

:func:`peak_gain` is the level-set (Hamiltonian) algorithm of Bruinsma and
Steinbuch (1990) on raw matrices; the structured optimiser calls it thousands of
times, and every result it leads to is re-checked by :func:`hinf_norm`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

SWEEP_POINTS_PER_DECADE = 200
STABILITY_TOL = 1e-13  # ~450 eps, relative to 1 + ||A||_1: poles with Re >= -tol (1 + ||A||_1) count as unstable


class HinfNormMismatch(ArithmeticError):
    """The library norm and the frequency sweep disagree beyond the tolerance."""


@dataclass(frozen=True)
class HinfNorm:
    """A cross-checked H-infinity norm.

    Attributes
    ----------
    value : float
        The norm: the larger of `library_value` and `sweep_value` once they agree;
        ``inf`` for an unstable realisation.
    peak_frequency : float
        Where the sweep found the peak [rad/s] (``inf``: the peak is the feed-through
        at infinite frequency; ``nan`` if unstable).
    library_value, library_frequency : float
        python-control ``linfnorm`` on the ``minreal`` realisation [-], [rad/s].
    sweep_value : float
        Refined peak of the frequency sweep on the realisation as given [-].
    spectral_abscissa : float
        max Re of the eigenvalues of A [1/s].
    order, minimal_order : int
        States of the realisation as given, and after ``minreal``.
    """

    value: float
    peak_frequency: float
    library_value: float
    library_frequency: float
    sweep_value: float
    spectral_abscissa: float
    order: int
    minimal_order: int

    @property
    def stable(self) -> bool:
        """Whether the realisation was internally stable."""
        return bool(np.isfinite(self.value))

    @property
    def value_db(self) -> float:
        """The norm in dB."""
        return float(20.0 * np.log10(self.value))


def _as_matrices(system) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of a design.StateSpace, a python-control StateSpace or a 4-tuple."""
    if isinstance(system, tuple):
        mats = system
    elif all(hasattr(system, k) for k in ("a", "b", "c", "d")):
        mats = (system.a, system.b, system.c, system.d)
    elif all(hasattr(system, k) for k in ("A", "B", "C", "D")):
        mats = (system.A, system.B, system.C, system.D)
    else:
        raise TypeError(f"expected a state-space system or an (A, B, C, D) tuple, got {type(system).__name__}")
    a, b, c, d = (np.array(m, dtype=float, ndmin=2) for m in mats)
    n = a.shape[0] if a.size else 0
    p, m = d.shape
    a, b, c = a.reshape(n, n), b.reshape(n, m), c.reshape(p, n)
    for name, mat in zip("ABCD", (a, b, c, d)):
        if not np.all(np.isfinite(mat)):
            raise ValueError(f"hinf_norm: {name} has non-finite entries")
    return a, b, c, d


def spectral_abscissa(a: np.ndarray) -> float:
    """max Re(eig(a)), ``-inf`` for an empty matrix."""
    return float(np.linalg.eigvals(a).real.max()) if a.size else -np.inf


def is_stable(a: np.ndarray, tol: float = STABILITY_TOL) -> bool:
    """Whether every eigenvalue of `a` has Re < -tol (1 + ||a||_1)."""
    return spectral_abscissa(a) < -tol * (1.0 + (np.abs(a).sum(axis=0).max() if a.size else 0.0))


def frequency_response(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """``C (j w I - A)^{-1} B + D`` at each `omega` [rad/s]; shape (len(omega), p, m), complex."""
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    n = a.shape[0]
    if n == 0:
        return np.broadcast_to(d.astype(complex), (omega.size, *d.shape)).copy()
    pencil = 1j * omega[:, None, None] * np.eye(n) - a
    return c @ np.linalg.solve(pencil, np.broadcast_to(b.astype(complex), (omega.size, *b.shape))) + d


def max_singular_value(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Largest singular value of the frequency response at each `omega`; shape (len(omega),)."""
    return np.linalg.svd(frequency_response(a, b, c, d, omega), compute_uv=False)[:, 0]


def sweep_grid(a: np.ndarray, points_per_decade: int = SWEEP_POINTS_PER_DECADE) -> np.ndarray:
    """Log grid two decades beyond the pole magnitudes, plus every pole's |lambda| and |Im lambda| [rad/s]."""
    poles = np.linalg.eigvals(a) if a.size else np.zeros(0)
    mags = np.abs(poles[np.abs(poles) > 0])
    lo = min(1e-4, 1e-2 * mags.min()) if mags.size else 1e-4
    hi = max(1e3, 1e2 * mags.max()) if mags.size else 1e3
    n = int(np.ceil(points_per_decade * np.log10(hi / lo))) + 1
    extra = np.concatenate([mags, np.abs(poles.imag[poles.imag != 0])])
    return np.unique(np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), n), extra]))


def sweep_peak(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, points_per_decade: int = SWEEP_POINTS_PER_DECADE, refine: int = 5, extra: tuple[float, ...] = ()
) -> tuple[float, float]:
    """Peak of the max singular value over a dense grid, refined around the `refine` best local maxima.

    Each refinement resamples the bracket of a grid maximum 64 times and then
    runs Brent's method (on log frequency) around the best sample. `extra`
    frequencies [rad/s] are added to the grid.

    Returns
    -------
    value : float
        Peak gain [-] (a lower bound of the L-infinity norm, tight once refined).
    omega : float
        Its frequency [rad/s]; ``inf`` if the feed-through ``sigma_max(D)`` dominates.
    """
    grid = np.unique(np.concatenate([sweep_grid(a, points_per_decade), np.asarray(extra, dtype=float)]))
    gains = max_singular_value(a, b, c, d, grid)
    best, where = float(gains.max()), float(grid[gains.argmax()])
    interior = np.flatnonzero((gains[1:-1] >= gains[:-2]) & (gains[1:-1] >= gains[2:])) + 1
    for i in interior[np.argsort(gains[interior])[::-1][:refine]]:
        fine = np.geomspace(max(grid[i - 1], 1e-12), grid[i + 1], 64)
        fine_gains = max_singular_value(a, b, c, d, fine)
        j = int(fine_gains.argmax())
        lo, hi = np.log(fine[max(j - 1, 0)]), np.log(fine[min(j + 1, fine.size - 1)])
        res = minimize_scalar(lambda t: -max_singular_value(a, b, c, d, [np.exp(t)])[0], bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
        for value, omega in ((float(fine_gains[j]), float(fine[j])), (float(-res.fun), float(np.exp(res.x)))):
            if value > best:
                best, where = value, omega
    d_gain = float(np.linalg.norm(d, 2)) if d.size else 0.0
    if d_gain > best:
        best, where = d_gain, np.inf
    return best, where


def hinf_norm(system, rtol: float = 1e-4, minreal_tol: float = 0.0) -> HinfNorm:
    """Cross-checked H-infinity norm of a continuous-time system (see module docstring).

    Parameters
    ----------
    system : StateSpace (design or python-control) or tuple (A, B, C, D)
        Continuous time.
    rtol : float
        Largest accepted relative gap between the library norm and the sweep.
    minreal_tol : float
        Tolerance of ``minreal`` (SLICOT ``TB01PD``; 0 = its default).

    Returns
    -------
    HinfNorm

    Raises
    ------
    HinfNormMismatch
        If the library value and the sweep differ by more than `rtol` (relative).
    """
    import control

    if getattr(system, "dt", None):
        raise ValueError("hinf_norm: continuous-time systems only")
    a, b, c, d = _as_matrices(system)
    alpha = spectral_abscissa(a)
    if not is_stable(a):
        return HinfNorm(np.inf, np.nan, np.inf, np.nan, np.inf, alpha, a.shape[0], a.shape[0])
    reduced = control.ss(a, b, c, d).minreal(minreal_tol) if a.size else control.ss([], [], [], d)
    lib_value, lib_freq = control.linfnorm(reduced, tol=1e-10) if reduced.nstates else (float(np.linalg.norm(d, 2)), 0.0)
    sweep_value, sweep_freq = sweep_peak(a, b, c, d, extra=(float(lib_freq),) if np.isfinite(lib_freq) else ())
    lib_value = float(lib_value)
    gap = abs(lib_value - sweep_value) / max(lib_value, sweep_value, 1e-300)
    if gap > rtol:
        raise HinfNormMismatch(
            f"hinf_norm: python-control gives {lib_value:.6g} at {float(lib_freq):.4g} rad/s (minimal order {reduced.nstates} of {a.shape[0]}), "
            f"the frequency sweep {sweep_value:.6g} at {sweep_freq:.4g} rad/s: relative gap {gap:.2e} > {rtol:.1e}"
        )
    return HinfNorm(max(lib_value, sweep_value), sweep_freq, lib_value, float(lib_freq), sweep_value, alpha, a.shape[0], reduced.nstates)


@dataclass(frozen=True)
class Peak:
    """Result of :func:`peak_gain`.

    Attributes
    ----------
    value : float
        L-infinity norm, to the requested relative accuracy [-].
    frequency : float
        Where it is attained [rad/s] (``inf``: at infinite frequency).
    local_maxima : tuple of float
        Frequencies of the largest local maxima met (gain within 5 % of the peak)
        [rad/s]: good hints for the next call on a nearby system.
    """

    value: float
    frequency: float
    local_maxima: tuple[float, ...]


_HINT_OFFSETS = np.linspace(-0.1, 0.1, 5)  # bracket around each hint, in log frequency


def _refine_hints(a, b, c, d, hint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gains on a 5-point log bracket around each hint and at one parabolic step per bracket; (frequencies, gains).

    A lower bound this good often lets the level-set iteration stop after one Hamiltonian.
    """
    freqs = (hint[:, None] * np.exp(_HINT_OFFSETS)).ravel()
    gains = max_singular_value(a, b, c, d, freqs)
    g = gains.reshape(-1, 5)
    j = np.clip(g.argmax(axis=1), 1, 3)
    rows = np.arange(hint.size)
    lo, mid, hi = g[rows, j - 1], g[rows, j], g[rows, j + 1]
    curv = lo - 2.0 * mid + hi
    step = _HINT_OFFSETS[1] - _HINT_OFFSETS[0]
    shift = np.where(curv < 0.0, 0.5 * step * (lo - hi) / np.where(curv < 0.0, curv, -1.0), 0.0)
    vertex = freqs.reshape(-1, 5)[rows, j] * np.exp(np.clip(shift, -step, step))
    return np.concatenate([freqs, vertex]), np.concatenate([gains, max_singular_value(a, b, c, d, vertex)])


def peak_gain(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, rtol: float = 1e-7, hint: tuple[float, ...] = (), max_iter: int = 60) -> Peak:
    """L-infinity norm by the Bruinsma-Steinbuch level-set iteration.

    The caller ensures stability (this is the L-infinity norm). The lower bound
    starts from the gains at 0, infinity and around the `hint` frequencies
    [rad/s] (without a hint: at every pole magnitude). Each iteration finds the
    imaginary eigenvalues j w_i of the Hamiltonian at level
    ``gamma = (1 + 2 rtol) gamma_lb``, raises the lower bound to the largest gain
    at the w_i and at the midpoints of consecutive w_i, and stops when there are
    none: then ``gamma_lb <= ||G||_inf < (1 + 2 rtol) gamma_lb``, whatever the hint.
    """
    n = a.shape[0]
    d_gain = float(np.linalg.norm(d, 2)) if d.size else 0.0
    if n == 0:
        return Peak(d_gain, np.inf, ())
    hint_arr = np.asarray([h for h in hint if np.isfinite(h) and h > 0], dtype=float)
    if hint_arr.size:
        freqs, gains = _refine_hints(a, b, c, d, hint_arr)
        freqs, gains = np.append(freqs, 0.0), np.append(gains, max_singular_value(a, b, c, d, [0.0]))
    else:
        freqs = np.concatenate([[0.0], np.abs(np.linalg.eigvals(a))])
        gains = max_singular_value(a, b, c, d, freqs)
    lower, where = float(gains.max()), float(freqs[gains.argmax()])
    if d_gain >= lower:
        lower, where = d_gain, np.inf
    if lower == 0.0:
        return Peak(0.0, 0.0, ())
    eye_m, eye_p = np.eye(d.shape[1]), np.eye(d.shape[0])
    for _ in range(max_iter):
        gamma = (1.0 + 2.0 * rtol) * lower
        r_inv = np.linalg.inv(gamma**2 * eye_m - d.T @ d)
        a_h = a + b @ r_inv @ d.T @ c
        ham = np.block([[a_h, b @ r_inv @ b.T], [-c.T @ (eye_p + d @ r_inv @ d.T) @ c, -a_h.T]])
        eig = np.linalg.eigvals(ham)
        on_axis = np.abs(eig.real) <= 1e-10 * np.abs(ham).sum(axis=0).max() + 1e-7 * np.abs(eig)
        crossings = np.sort(eig.imag[on_axis & (eig.imag >= 0.0)])
        if crossings.size == 0:
            break
        mids = np.concatenate([np.sqrt(crossings[:-1] * crossings[1:]), crossings])
        mid_gains = max_singular_value(a, b, c, d, mids)
        freqs, gains = np.concatenate([freqs, mids]), np.concatenate([gains, mid_gains])
        best = float(mid_gains.max())
        if best <= lower:
            break
        lower, where = best, float(mids[mid_gains.argmax()])
    near = np.flatnonzero((gains >= 0.95 * lower) & (freqs > 0))
    near = near[np.argsort(gains[near])[::-1]]
    maxima: list[float] = []
    for f in freqs[near]:
        if all(abs(np.log(f / m)) > 0.05 for m in maxima):
            maxima.append(float(f))
            if len(maxima) == 3:
                break
    return Peak(lower, where, tuple(maxima))
