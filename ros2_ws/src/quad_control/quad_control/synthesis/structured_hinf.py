"""Fixed-order / structured H-infinity synthesis by nonsmooth optimisation (the role of hinfstruct / HIFOO).

Problem (seed 5.14): over the free parameters x of a controller K(x) of given order
and structure, minimise ``max_i ||F_l(P_i, K(x))||_inf`` over several generalised
plants P_i (multi-model: one controller, the worst plant counts), subject to a
minimum decay rate of every plant/controller loop.

Algorithm (the HIFOO / HANSO scheme of seed 5.3.1):

1. **Stabilisation**: from each start, BFGS on the spectral abscissa
   ``max_i alpha(A_loop,i(x))`` until it is below ``-2 min_decay``;
2. **H-infinity phase**: BFGS with the weak-Wolfe line search of Lewis and
   Overton (2013) on ``f(x) = max_i ||T_i(x)||_inf (1 + rho max(0, alpha(x) + delta) / delta)``
   with ``delta = min_decay`` and ``alpha = max_i alpha(A_loop,i)``: an exact
   (nonsmooth) penalty of the decay constraint, and ``f = inf`` for an unstable
   loop. (A barrier ``f = inf`` at ``alpha > -delta`` would not do: the norm can
   fall as a nearly uncontrollable mode slows down, and BFGS then stalls on the
   barrier, where it has no gradient information.) The norm is the
   Bruinsma-Steinbuch level-set value; its gradient comes from the singular
   vectors at the peak frequency:
   ``d sigma = Re(u^H T_zu(jw) dK T_yw(jw) v)`` with ``K`` as a static gain on the
   plant augmented by the controller states;
3. **Gradient sampling** (Burke, Lewis and Overton 2005) from the best start:
   gradients at seeded random points in a shrinking ball, the min-norm element
   of their convex hull as descent direction.

Starts are the given initial controllers and seeded random points
(``numpy.random.SeedSequence(seed)``, never the global RNG), so a result is
deterministic given the seed. Every reported norm is re-checked by
:func:`quad_control.synthesis.hinf_norm.hinf_norm` (library + frequency sweep).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from scipy.optimize import nnls

from quad_control.gains.design import StateSpace
from quad_control.synthesis.hinf_norm import HinfNorm, hinf_norm, peak_gain
from quad_control.synthesis.weights import GeneralisedPlant

STRUCTURES = ("full", "tridiag")


@dataclass(frozen=True)
class Parametrisation:
    """Free entries of the controller ``K = [[D_K, C_K], [B_K, A_K]]`` (an affine map x -> K).

    Attributes
    ----------
    order : int
        Controller states n_K >= 0.
    n_in : int
        Controller inputs (measured errors).
    n_out : int
        Controller outputs (plant inputs).
    structure : str
        ``"full"`` (every entry of A_K free, as HIFOO) or ``"tridiag"`` (A_K
        tridiagonal, the default of MATLAB's ``tunableSS``; every real matrix with
        distinct eigenvalues is similar to a tridiagonal one, e.g. its real modal form).
    zero_outputs : tuple of int
        Controller outputs fixed at zero (rows of C_K and D_K), e.g. a motor that
        no longer responds.
    strictly_proper : bool
        D_K fixed at zero.
    """

    order: int
    n_in: int
    n_out: int
    structure: str = "full"
    zero_outputs: tuple[int, ...] = ()
    strictly_proper: bool = False
    mask: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.structure not in STRUCTURES:
            raise ValueError(f"Parametrisation.structure = {self.structure!r}: expected one of {STRUCTURES}")
        if self.order < 0 or self.n_in < 1 or self.n_out < 1:
            raise ValueError(f"Parametrisation: order {self.order}, n_in {self.n_in}, n_out {self.n_out}: expected order >= 0, n_in, n_out >= 1")
        bad = [i for i in self.zero_outputs if not 0 <= i < self.n_out]
        if bad:
            raise ValueError(f"Parametrisation.zero_outputs {bad}: expected indices in 0..{self.n_out - 1}")
        nk, m, p = self.order, self.n_out, self.n_in
        mask = np.ones((m + nk, p + nk), dtype=bool)
        if self.structure == "tridiag":
            i, j = np.indices((nk, nk))
            mask[m:, p:] = np.abs(i - j) <= 1
        if self.strictly_proper:
            mask[:m, :p] = False
        mask[list(self.zero_outputs), :] = False
        mask.setflags(write=False)
        object.__setattr__(self, "zero_outputs", tuple(int(i) for i in self.zero_outputs))
        object.__setattr__(self, "mask", mask)

    @property
    def n_params(self) -> int:
        """Number of free parameters."""
        return int(self.mask.sum())

    def khat(self, x: np.ndarray) -> np.ndarray:
        """``[[D_K, C_K], [B_K, A_K]]`` for parameters `x`; shape (n_out + order, n_in + order)."""
        k = np.zeros(self.mask.shape)
        k[self.mask] = x
        return k

    def controller(self, x: np.ndarray) -> StateSpace:
        """The controller of parameters `x` (continuous time)."""
        k, m, p = self.khat(x), self.n_out, self.n_in
        return StateSpace(k[m:, p:], k[m:, :p], k[:m, p:], k[:m, :p])

    def parameters(self, controller: StateSpace, project: bool = False) -> np.ndarray:
        """Parameters of `controller`, brought into this structure first.

        For ``"tridiag"`` the controller is put in real modal (block-diagonal) form.
        Entries outside the structure (e.g. the rows of `zero_outputs`) raise a
        ValueError, or are dropped if `project`.
        """
        if controller.order != self.order or controller.shape != (self.n_out, self.n_in):
            raise ValueError(
                f"Parametrisation.parameters: controller of order {controller.order} and shape {controller.shape}, expected {self.order} and "
                f"{(self.n_out, self.n_in)}"
            )
        a, b, c = controller.a, controller.b, controller.c
        if self.structure == "tridiag" and self.order:
            w, v = np.linalg.eig(a)
            if np.linalg.cond(v) > 1e8:
                raise ValueError("Parametrisation.parameters: A_K is (nearly) defective; no real modal form")
            wr, vr = scipy.linalg.cdf2rdf(w, v)
            t = np.linalg.inv(vr)
            a, b, c = wr, t @ b, c @ vr
        k = np.block([[controller.d, c], [b, a]])
        outside = np.abs(k[~self.mask]).max(initial=0.0)
        if not project and outside > 1e-9 * (1.0 + np.abs(k).max()):
            raise ValueError(f"Parametrisation.parameters: controller has entries of size {outside:.3g} outside the {self.structure} structure")
        return k[self.mask].copy()

    def as_dict(self) -> dict:
        """Settings record."""
        return {
            "order": self.order,
            "structure": self.structure,
            "zero_outputs": list(self.zero_outputs),
            "strictly_proper": self.strictly_proper,
            "n_params": self.n_params,
        }


@dataclass(frozen=True)
class StructuredOptions:
    """Settings of :func:`synthesise` (all of them go to the gain file).

    Attributes
    ----------
    seed : int
        Seed of the random starts and of gradient sampling.
    random_starts : int
        Random starting points, besides any initial controllers given.
    init_scale : float
        Standard deviation of the random starting parameters.
    min_decay : float
        Every plant/controller loop must have spectral abscissa <= -min_decay [1/s].
    decay_penalty : float
        rho of the exact penalty on ``alpha + min_decay > 0`` (relative: at
        ``alpha = 0`` the objective is ``(1 + rho)`` times the norm).
    stabilisation_iterations, bfgs_iterations : int
        BFGS iteration limits of the two phases, per start.
    polish_iterations : int
        Further H-infinity BFGS iterations for the best start (continuing its
        inverse-Hessian estimate): short runs from every start, a long one from the best.
    sampling_iterations : int
        Gradient-sampling iteration limit (best start only; 0 skips the phase).
    sampling_points : int
        Gradients sampled per gradient-sampling iteration (0: n_params + 1, as the
        convergence theory asks).
    sampling_radius : float
        Initial sampling radius, relative to 1 + ||x||.
    norm_rtol : float
        Relative accuracy of the level-set norm inside the optimisation.
    tol : float
        Stationarity tolerance (norm of the min-norm convex combination of nearby gradients).
    """

    seed: int = 0
    random_starts: int = 4
    init_scale: float = 1.0
    min_decay: float = 1e-2
    decay_penalty: float = 10.0
    stabilisation_iterations: int = 200
    bfgs_iterations: int = 100
    polish_iterations: int = 300
    sampling_iterations: int = 10
    sampling_points: int = 0
    sampling_radius: float = 1e-3
    norm_rtol: float = 1e-7
    tol: float = 1e-6

    def __post_init__(self) -> None:
        counts = (self.random_starts, self.bfgs_iterations, self.polish_iterations, self.sampling_iterations, self.sampling_points)
        if min(counts) < 0 or self.stabilisation_iterations < 1:
            raise ValueError(f"StructuredOptions: counts must be >= 0 (stabilisation_iterations >= 1): {self}")
        for name in ("init_scale", "min_decay", "decay_penalty", "sampling_radius", "norm_rtol", "tol"):
            if not getattr(self, name) > 0:
                raise ValueError(f"StructuredOptions.{name} = {getattr(self, name)!r}: expected > 0")

    def as_dict(self) -> dict:
        """Settings record."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    @classmethod
    def from_spec(cls, spec: Mapping) -> StructuredOptions:
        """The options named in a design spec (other keys of `spec` are ignored; absent ones take defaults)."""
        return cls(**{k: type(getattr(cls, k))(spec[k]) for k in cls.__dataclass_fields__ if k in spec})


@dataclass(frozen=True)
class StartRecord:
    """What one start achieved.

    Attributes
    ----------
    origin : str
        ``"initial"`` (a given controller) or ``"random"``.
    stabilised : bool
        Whether phase 1 reached the decay target.
    norm : float
        Worst-plant norm after the BFGS phase (``inf`` if not stabilised).
    stabilisation_iterations, iterations, evaluations : int
        BFGS iterations of phase 1 and 2, objective evaluations of both.
    stop : str
        Why phase 2 (or phase 1, if it failed) stopped.
    """

    origin: str
    stabilised: bool
    norm: float
    stabilisation_iterations: int
    iterations: int
    evaluations: int
    stop: str


@dataclass(frozen=True)
class StructuredResult:
    """Outcome of :func:`synthesise`.

    Attributes
    ----------
    controller : StateSpace
        Best controller (continuous time), ``u = K (r - y)``.
    parameters : numpy.ndarray
        Its free parameters.
    norm : float
        Worst-plant closed-loop H-infinity norm, cross-checked (:func:`hinf_norm`).
    norms : tuple of HinfNorm
        Per plant.
    loop_abscissa : tuple of float
        Spectral abscissa of each plant/controller loop [1/s].
    starts : tuple of StartRecord
    best_start : int
        Index into `starts` of the start that led to `controller`.
    polish_iterations : int
        BFGS iterations continued from the best start.
    polish_stop : str
        Why they stopped (``"skipped"`` if the start was already stationary).
    sampling_iterations : int
        Gradient-sampling iterations done.
    sampling_stop : str
        Why they stopped (``"skipped"`` if the phase was off).
    evaluations : int
        Objective evaluations in total.
    """

    controller: StateSpace
    parameters: np.ndarray
    norm: float
    norms: tuple[HinfNorm, ...]
    loop_abscissa: tuple[float, ...]
    starts: tuple[StartRecord, ...]
    best_start: int
    polish_iterations: int
    polish_stop: str
    sampling_iterations: int
    sampling_stop: str
    evaluations: int

    def record(self) -> dict:
        """Solver provenance for a gain file: algorithm, versions, per-start outcome (no timings)."""
        import scipy

        return {
            "solver": "quad_control.synthesis.structured_hinf",
            "method": "spectral-abscissa BFGS, H-infinity BFGS (Lewis-Overton weak Wolfe), gradient sampling",
            "numpy_version": np.__version__,
            "scipy_version": scipy.__version__,
            "status": "stabilised",
            "best_start": self.best_start,
            "polish_iterations": self.polish_iterations,
            "polish_stop": self.polish_stop,
            "sampling_iterations": self.sampling_iterations,
            "sampling_stop": self.sampling_stop,
            "evaluations": self.evaluations,
            "starts": [
                {"origin": s.origin, "stabilised": s.stabilised, "norm": s.norm, "iterations": s.iterations, "evaluations": s.evaluations, "stop": s.stop}
                for s in self.starts
            ],
        }


class StabilisationFailed(ArithmeticError):
    """No start reached a stabilising controller."""


@dataclass(frozen=True)
class _Augmented:
    """Generalised plant with the controller states appended, so that K acts as a static gain."""

    a: np.ndarray
    b1: np.ndarray
    b2: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    d11: np.ndarray
    d12: np.ndarray
    d21: np.ndarray
    loop_a: np.ndarray
    loop_b: np.ndarray
    loop_c: np.ndarray

    @classmethod
    def build(cls, plant: GeneralisedPlant, order: int) -> _Augmented:
        n_w, n_u, n_z, n_v = plant.dims
        la, lb, lc = plant.loop()
        eye = np.eye(order)
        return cls(
            a=scipy.linalg.block_diag(plant.a, np.zeros((order, order))),
            b1=np.vstack([plant.b1, np.zeros((order, n_w))]),
            b2=scipy.linalg.block_diag(plant.b2, eye),
            c1=np.hstack([plant.c1, np.zeros((n_z, order))]),
            c2=scipy.linalg.block_diag(plant.c2, eye),
            d11=plant.d11,
            d12=np.hstack([plant.d12, np.zeros((n_z, order))]),
            d21=np.vstack([plant.d21, np.zeros((order, n_w))]),
            loop_a=scipy.linalg.block_diag(la, np.zeros((order, order))),
            loop_b=scipy.linalg.block_diag(lb, eye),
            loop_c=scipy.linalg.block_diag(lc, eye),
        )

    def abscissa(self, k: np.ndarray) -> tuple[float, np.ndarray]:
        """Spectral abscissa of the loop and its gradient with respect to K (simple-eigenvalue formula)."""
        acl = self.loop_a + self.loop_b @ k @ self.loop_c
        w, vl, vr = scipy.linalg.eig(acl, left=True, right=True)
        i = int(np.argmax(w.real))
        left, right = vl[:, i], vr[:, i]
        row = left.conj() @ self.loop_b  # u^H B
        col = self.loop_c @ right  # C v
        return float(w[i].real), np.real(np.outer(row, col) / (left.conj() @ right))

    def loop_abscissa(self, k: np.ndarray) -> float:
        """Spectral abscissa of the loop only."""
        return float(np.linalg.eigvals(self.loop_a + self.loop_b @ k @ self.loop_c).real.max())

    def closed_loop(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of F_l(P, K)."""
        return (
            self.a + self.b2 @ k @ self.c2,
            self.b1 + self.b2 @ k @ self.d21,
            self.c1 + self.d12 @ k @ self.c2,
            self.d11 + self.d12 @ k @ self.d21,
        )

    def hinf(self, k: np.ndarray, rtol: float, hint: tuple[float, ...] = ()) -> tuple[float, tuple[float, ...], np.ndarray]:
        """H-infinity norm of F_l(P, K), its largest local maxima [rad/s] and its gradient with respect to K (top singular pair at the peak)."""
        a, b, c, d = self.closed_loop(k)
        peak = peak_gain(a, b, c, d, rtol, hint)
        value, omega = peak.value, peak.frequency
        if np.isfinite(omega):
            sol = np.linalg.solve(1j * omega * np.eye(a.shape[0]) - a, np.hstack([self.b2, b]).astype(complex))
            n_in = self.b2.shape[1]
            t = c @ sol[:, n_in:] + d
            t_zu = c @ sol[:, :n_in] + self.d12
            t_yw = self.c2 @ sol[:, n_in:] + self.d21
        else:
            t, t_zu, t_yw = d, self.d12, self.d21
        u, _, vh = np.linalg.svd(t)
        left = t_zu.T @ u[:, 0].conj()
        right = t_yw @ vh[0].conj()
        return value, peak.local_maxima, np.real(np.outer(left, right))


class Objective:
    """The functions :func:`synthesise` minimises, of the parameters x of `param`.

    Each returns ``(value, gradient)`` with the gradient in parameter space
    (shape (n_params,)); ``evaluations`` counts the calls. The level-set search
    of each plant starts from the peak frequencies of the previous call, so the
    values depend on the call sequence within ``norm_rtol`` only.
    """

    def __init__(self, plants: Sequence[GeneralisedPlant], param: Parametrisation, options: StructuredOptions) -> None:
        self.augmented = [_Augmented.build(p, param.order) for p in plants]
        self.param = param
        self.options = options
        self.evaluations = 0
        self._peaks: list[tuple[float, ...]] = [() for _ in plants]  # last peak frequency per plant, to start the level-set search

    def abscissa(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        """Worst-plant spectral abscissa of the plant/controller loops [1/s] (phase 1)."""
        self.evaluations += 1
        k = self.param.khat(x)
        values = [aug.abscissa(k) for aug in self.augmented]
        i = int(np.argmax([v for v, _ in values]))
        return values[i][0], values[i][1][self.param.mask]

    def hinf(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        """Penalised worst-plant norm (module docstring) and its gradient; ``inf`` if a loop is unstable."""
        self.evaluations += 1
        k = self.param.khat(x)
        alphas = [aug.loop_abscissa(k) for aug in self.augmented] if np.all(np.isfinite(k)) else [np.inf]
        if not max(alphas) < 0.0:
            return np.inf, np.full(x.shape, np.nan)
        values = [aug.hinf(k, self.options.norm_rtol, hint) for aug, hint in zip(self.augmented, self._peaks)]
        self._peaks = [maxima for _, maxima, _ in values]
        i = int(np.argmax([v for v, _, _ in values]))
        value, grad = values[i][0], values[i][2]
        delta, rho = self.options.min_decay, self.options.decay_penalty
        excess = max(alphas) + delta
        if excess > 0.0:
            _, grad_alpha = self.augmented[int(np.argmax(alphas))].abscissa(k)
            factor = 1.0 + rho * excess / delta
            value, grad = value * factor, grad * factor + value * (rho / delta) * grad_alpha
        return value, grad[self.param.mask]

    def norm(self, x: np.ndarray) -> float:
        """Worst-plant level-set norm without penalty (``inf`` if a loop is unstable)."""
        k = self.param.khat(x)
        if not max(aug.loop_abscissa(k) for aug in self.augmented) < 0.0:
            return np.inf
        return max(peak_gain(*aug.closed_loop(k), self.options.norm_rtol).value for aug in self.augmented)


Function = Callable[[np.ndarray], tuple[float, np.ndarray]]


@dataclass(frozen=True)
class _Run:
    x: np.ndarray
    f: float
    g: np.ndarray
    iterations: int
    stop: str
    h: np.ndarray | None = None  # inverse-Hessian estimate, to continue the run


def min_norm_element(gradients: np.ndarray) -> np.ndarray:
    """Smallest-norm point of the convex hull of the rows of `gradients`.

    With ``mu >= 0`` minimising ``||G' mu||^2 + (1' mu - 1)^2`` (NNLS), ``mu / sum(mu)``
    is exactly the min-norm convex combination: for ``mu = c lambda`` the objective
    is ``c^2 ||G' lambda||^2 + (c - 1)^2``, minimised over lambda independently of c.
    """
    g = np.atleast_2d(gradients)
    scale = max(1.0, float(np.abs(g).max()))
    mat = np.vstack([g.T / scale, np.ones(g.shape[0])])
    rhs = np.concatenate([np.zeros(g.shape[1]), [1.0]])
    mu, _ = nnls(mat, rhs, maxiter=50 * g.shape[0])
    return (mu / mu.sum()) @ g


def _weak_wolfe(fun: Function, x: np.ndarray, f: float, g: np.ndarray, p: np.ndarray, c1: float = 1e-4, c2: float = 0.9, max_steps: int = 40):
    """Bisection/doubling weak-Wolfe line search (Lewis-Overton); returns (x, f, g) or None if no decrease found."""
    slope = float(g @ p)
    lo, hi, t = 0.0, np.inf, 1.0
    armijo_point = None
    for _ in range(max_steps):
        x1 = x + t * p
        f1, g1 = fun(x1)
        if not (f1 < f + c1 * t * slope):
            hi = t
        elif float(g1 @ p) < c2 * slope:
            lo, armijo_point = t, (x1, f1, g1)
        else:
            return x1, f1, g1
        t = 0.5 * (lo + hi) if np.isfinite(hi) else 2.0 * lo
    return armijo_point


def _bfgs(fun: Function, x0: np.ndarray, max_iter: int, tol: float, target: float = -np.inf, h0: np.ndarray | None = None) -> _Run:
    """BFGS for nonsmooth functions (Lewis-Overton 2013) with a HANSO-style stationarity test.

    Stops at `target`, when the min-norm convex combination of the gradients of
    the last iterates within a small neighbourhood is below `tol`, when the line
    search finds no decrease, or after `max_iter` iterations.
    """
    x = np.array(x0, dtype=float)
    f, g = fun(x)
    if not np.isfinite(f):
        return _Run(x, f, g, 0, "infeasible start")
    n = x.size
    h = np.eye(n) if h0 is None else h0
    recent: list[tuple[np.ndarray, np.ndarray]] = [(x, g)]
    for it in range(1, max_iter + 1):
        if f <= target:
            return _Run(x, f, g, it - 1, "target reached", h)
        p = -h @ g
        if not float(p @ g) < 0.0:
            h, p = np.eye(n), -g
        step = _weak_wolfe(fun, x, f, g, p)
        if step is None and not np.array_equal(p, -g):
            h, p = np.eye(n), -g
            step = _weak_wolfe(fun, x, f, g, p)
        if step is None:
            return _Run(x, f, g, it, "line search found no decrease", h)
        x1, f1, g1 = step
        s, y = x1 - x, g1 - g
        sy = float(s @ y)
        if sy > 0.0:
            if it == 1 and h0 is None:
                h = (sy / float(y @ y)) * np.eye(n)
            rho = 1.0 / sy
            hy = h @ y
            h = h - rho * (np.outer(s, hy) + np.outer(hy, s)) + (rho * rho * float(y @ hy) + rho) * np.outer(s, s)
        x, f, g = x1, f1, g1
        radius = 1e-4 * (1.0 + np.linalg.norm(x))
        recent = [(xr, gr) for xr, gr in recent[-(n + 1) :] if np.linalg.norm(xr - x) <= radius] + [(x, g)]
        if np.linalg.norm(min_norm_element(np.array([gr for _, gr in recent]))) <= tol:
            return _Run(x, f, g, it, "stationary", h)
    return _Run(x, f, g, max_iter, "iteration limit", h)


def _gradient_sampling(fun: Function, x0: np.ndarray, rng: np.random.Generator, max_iter: int, points: int, radius: float, tol: float) -> _Run:
    """Gradient sampling with a shrinking radius (relative to 1 + ||x||): `points` gradients per iteration.

    The radius shrinks tenfold whenever the min-norm element of the sampled
    gradients' hull is below `tol` or no Armijo step along it is found; the run
    ends after `max_iter` iterations or when the radius fell by 1e6.
    """
    x = np.array(x0, dtype=float)
    f, g = fun(x)
    n = x.size
    radius *= 1.0 + np.linalg.norm(x)
    min_radius = 1e-6 * radius
    it = 0
    while it < max_iter and radius >= min_radius:
        it += 1
        directions = rng.standard_normal((points, n))
        directions *= (rng.random(points) ** (1.0 / n) / np.linalg.norm(directions, axis=1))[:, None]  # uniform in the unit ball
        grads = [g]
        for sample in x + radius * directions:
            fs, gs = fun(sample)
            if np.isfinite(fs):
                grads.append(gs)
        d = -min_norm_element(np.array(grads))
        dd = float(d @ d)
        if np.sqrt(dd) <= tol:
            radius *= 0.1
            continue
        t, moved = 1.0, False
        for _ in range(30):
            f1, g1 = fun(x + t * d)
            if f1 < f - 1e-6 * t * dd:
                x, f, g, moved = x + t * d, f1, g1, True
                break
            t *= 0.5
        if not moved:
            radius *= 0.1
    return _Run(x, f, g, it, "iteration limit" if it == max_iter else "radius below 1e-6 of the initial")


def synthesise(
    plants: Sequence[GeneralisedPlant], param: Parametrisation, options: StructuredOptions = StructuredOptions(), initial: Sequence[StateSpace] = ()
) -> StructuredResult:
    """Structured H-infinity controller minimising the worst closed-loop norm over `plants`.

    Parameters
    ----------
    plants : sequence of GeneralisedPlant
        Same input/output dimensions; the controller maps v (n_v) to u (n_u).
    param : Parametrisation
        Order and structure of the controller; ``n_in = n_v``, ``n_out = n_u``.
    options : StructuredOptions
    initial : sequence of StateSpace
        Controllers to start from (before the random starts), projected onto the
        structure (entries outside it dropped).

    Returns
    -------
    StructuredResult

    Raises
    ------
    StabilisationFailed
        If no start gives loops decaying faster than ``min_decay``.
    """
    if not plants:
        raise ValueError("synthesise: no plants")
    for p in plants:
        n_w, n_u, n_z, n_v = p.dims
        if (n_u, n_v) != (param.n_out, param.n_in):
            raise ValueError(f"synthesise: plant has {n_u} controls / {n_v} measurements, parametrisation {param.n_out} / {param.n_in}")
    objective = Objective(plants, param, options)
    start_seq, sampling_seq = np.random.SeedSequence(options.seed).spawn(2)
    start_rng = np.random.default_rng(start_seq)
    starts = [("initial", param.parameters(k, project=True)) for k in initial]
    starts += [("random", options.init_scale * start_rng.standard_normal(param.n_params)) for _ in range(options.random_starts)]
    records, runs = [], []
    for origin, x0 in starts:
        before = objective.evaluations
        stab = _bfgs(objective.abscissa, x0, options.stabilisation_iterations, tol=0.0, target=-2.0 * options.min_decay)
        if stab.f > -options.min_decay:
            records.append(StartRecord(origin, False, np.inf, stab.iterations, 0, objective.evaluations - before, f"not stabilised ({stab.stop})"))
            runs.append(None)
            continue
        run = _bfgs(objective.hinf, stab.x, options.bfgs_iterations, options.tol)
        records.append(StartRecord(origin, True, objective.norm(run.x), stab.iterations, run.iterations, objective.evaluations - before, run.stop))
        runs.append(run)
    feasible = [i for i, r in enumerate(runs) if r is not None and np.isfinite(r.f)]
    if not feasible:
        raise StabilisationFailed(f"synthesise: none of {len(starts)} starts reached a loop decay rate of {options.min_decay} 1/s: {[r.stop for r in records]}")
    best = min(feasible, key=lambda i: runs[i].f)
    x, polish = runs[best].x, _Run(runs[best].x, runs[best].f, runs[best].g, 0, "skipped")
    if options.polish_iterations and runs[best].stop != "stationary":
        polish = _bfgs(objective.hinf, x, options.polish_iterations, options.tol, h0=runs[best].h)
        x = polish.x
    sampled = _Run(x, np.nan, np.zeros(0), 0, "skipped")
    if options.sampling_iterations:
        points = options.sampling_points or param.n_params + 1
        sampled = _gradient_sampling(
            objective.hinf, x, np.random.default_rng(sampling_seq), options.sampling_iterations, points, options.sampling_radius, options.tol
        )
        x = sampled.x
    k = param.khat(x)
    norms = tuple(hinf_norm(aug.closed_loop(k)) for aug in objective.augmented)
    return StructuredResult(
        controller=param.controller(x),
        parameters=x,
        norm=max(h.value for h in norms),
        norms=norms,
        loop_abscissa=tuple(aug.loop_abscissa(k) for aug in objective.augmented),
        starts=tuple(records),
        best_start=best,
        polish_iterations=polish.iterations,
        polish_stop=polish.stop,
        sampling_iterations=sampled.iterations,
        sampling_stop=sampled.stop,
        evaluations=objective.evaluations,
    )
