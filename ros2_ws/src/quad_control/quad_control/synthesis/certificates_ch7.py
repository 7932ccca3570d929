"""Numerical re-verification of the chapter-7 certificates, and the solver's coordinates.

A chapter-7 design is accepted only if numpy confirms, at the matrices stored in
the design (never by re-solving), that the theorem's LMIs hold and that every
frozen closed loop (controller i on vertex j) is stable. Failures raise
:class:`CertificateError` naming the design, the LMI and the offending eigenvalue.

The LMIs are solved, and re-checked, in scaled coordinates ``x = T x_s``,
``u = U u_s`` (:class:`Preconditioner`): the seed's plant mixes angles, rates
of ~10 rad/s, integrals and rotor forces acting with gains of ~50 rad/s^2/N, and
without scaling Clarabel stalls short of its tolerances. The scaling is a
congruence of every LMI, so feasibility and the achieved rho/J are unchanged;
only the strictness margin :data:`~quad_control.synthesis.lmi.MARGIN` lives in
the scaled coordinates, which is why the checks are made there.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from quad_control.synthesis import lmi
from quad_control.synthesis.augmented_model import WeightedPolytope
from quad_sim.linearisation import LinearModel

# An LMI imposed as M <= -MARGIN I must still show max eig(M) <= -VERIFY_MARGIN when
# rebuilt from the stored matrices: the difference absorbs Clarabel's feasibility
# tolerance (1e-9) and the round-off of storing P = S^-1 instead of S.
VERIFY_MARGIN = 0.1 * lmi.MARGIN
STABILITY_MARGIN = 1e-6  # [1/s]; frozen closed loops need Re(eig) < -STABILITY_MARGIN
RATE_STATES = ("p", "q", "r")
INTEGRAL_PREFIX = "int_"
# Bandwidths [rad/s] of the solver scaling, tried in order (see solve_preconditioned).
FALLBACK_BANDWIDTHS = (10.0, 14.0, 7.0, 20.0, 5.0)

Solution = TypeVar("Solution")


class CertificateError(ValueError):
    """A stored chapter-7 design does not satisfy the theorem it claims."""


@dataclass(frozen=True)
class Preconditioner:
    """Diagonal change of coordinates for the solver: ``x = T x_s``, ``u = U u_s``.

    Attributes
    ----------
    state_scale : tuple of float
        Diagonal of T, one per state: 1 for angles, `bandwidth` for rates,
        1 / `bandwidth` for integrated errors.
    input_scale : float
        U = input_scale I; 1 / max |B| (rotor forces in units of the largest
        force-to-acceleration gain).
    """

    state_scale: tuple[float, ...]
    input_scale: float

    def __post_init__(self) -> None:
        if not self.state_scale or not all(np.isfinite(s) and s > 0 for s in self.state_scale):
            raise ValueError(f"Preconditioner.state_scale = {self.state_scale!r}: expected positive numbers")
        if not (np.isfinite(self.input_scale) and self.input_scale > 0):
            raise ValueError(f"Preconditioner.input_scale = {self.input_scale!r}: expected a positive number")

    @classmethod
    def for_model(cls, model: LinearModel, bandwidth: float = 10.0) -> Preconditioner:
        """Scaling from the state names of `model` and the size of its input matrix; `bandwidth` in rad/s."""
        scale = []
        for name in model.states:
            if name in RATE_STATES:
                scale.append(bandwidth)
            elif name.startswith(INTEGRAL_PREFIX):
                scale.append(1.0 / bandwidth)
            else:
                scale.append(1.0)
        return cls(tuple(scale), 1.0 / float(np.abs(model.b).max()))

    @classmethod
    def from_settings(cls, settings: Mapping) -> Preconditioner:
        """Inverse of :meth:`to_settings`."""
        return cls(tuple(float(s) for s in settings["state_scale"]), float(settings["input_scale"]))

    def to_settings(self) -> dict:
        """Plain form for a design's settings."""
        return {"state_scale": list(self.state_scale), "input_scale": self.input_scale}

    @property
    def t(self) -> np.ndarray:
        """T, shape (n, n)."""
        return np.diag(self.state_scale)

    def polytope(self, poly: WeightedPolytope) -> WeightedPolytope:
        """The plant in solver coordinates (A_s = T^-1 A T, B_s = T^-1 B U, H_s = T^-1 H, E_s = E T, F_s = F U, C_s = C T)."""
        if len(self.state_scale) != poly.n:
            raise ValueError(f"Preconditioner has {len(self.state_scale)} state scales, the plant {poly.n} states")
        t, ti, u = self.t, np.diag(1.0 / np.asarray(self.state_scale)), self.input_scale
        return WeightedPolytope(
            modes=poly.modes,
            a=ti @ poly.a @ t,
            b=tuple(ti @ b * u for b in poly.b),
            h=ti @ poly.h,
            e=tuple(e @ t for e in poly.e),
            f=tuple(f * u for f in poly.f),
            g=poly.g,
            c=None if poly.c is None else poly.c @ t,
            d=poly.d,
        )

    def gain_to_physical(self, k_s: np.ndarray) -> np.ndarray:
        """K = U K_s T^-1 (u = K x)."""
        return self.input_scale * np.asarray(k_s) / np.asarray(self.state_scale)[None, :]

    def gain_to_solver(self, k: np.ndarray) -> np.ndarray:
        """K_s = U^-1 K T."""
        return np.asarray(k) * np.asarray(self.state_scale)[None, :] / self.input_scale

    def lyapunov_to_physical(self, p_s: np.ndarray) -> np.ndarray:
        """P = T^-1 P_s T^-1 (x' P x = x_s' P_s x_s), symmetrised; a larger P_s (controller states) keeps its extra block."""
        scale = self._padded(np.shape(p_s)[0])
        p = np.asarray(p_s) / np.outer(scale, scale)
        return 0.5 * (p + p.T)

    def lyapunov_to_solver(self, p: np.ndarray) -> np.ndarray:
        """P_s = T P T."""
        scale = self._padded(np.shape(p)[0])
        return np.asarray(p) * np.outer(scale, scale)

    def _padded(self, size: int) -> np.ndarray:
        scale = np.ones(size)
        scale[: len(self.state_scale)] = self.state_scale
        return scale


def candidate_scalings(model: LinearModel, bandwidths: Sequence[float] = FALLBACK_BANDWIDTHS, identity_first: bool = False) -> tuple[Preconditioner, ...]:
    """The solver scalings :func:`solve_preconditioned` tries, in order: one per bandwidth (optionally no scaling first)."""
    scalings = [Preconditioner.for_model(model, bandwidth) for bandwidth in bandwidths]
    if identity_first:
        scalings.insert(0, Preconditioner((1.0,) * len(model.states), 1.0))
    return tuple(scalings)


def solve_preconditioned(solve: Callable[[Preconditioner], Solution], candidates: Sequence[Preconditioner]) -> Solution:
    """``solve(pre)`` with the first scaling of `candidates` for which Clarabel reports 'optimal'.

    The seed's weights leave some directions almost free (the unpenalised
    yaw-force combination; P~ of the output feedback has a condition number
    ~1e7), so some problems sit at the edge of Clarabel's 1e-9 tolerances and
    whether it reports 'optimal' or 'almost solved' depends on the scaling. The
    scalings are exact congruences of the same LMIs, so trying a fixed list in
    order is deterministic and changes nothing but the solver's numerics; every
    accepted solution is still re-verified with numpy.

    Raises
    ------
    LmiInfeasible
        The last failure, if no scaling gives a certified solution.
    """
    failure: lmi.LmiInfeasible | None = None
    for pre in candidates:
        try:
            with warnings.catch_warnings():  # cvxpy warns on 'optimal_inaccurate'; lmi.solve refuses it anyway
                warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
                return solve(pre)
        except lmi.LmiInfeasible as exc:
            failure = exc
    raise lmi.LmiInfeasible(f"{failure} (and with every one of the {len(candidates)} solver scalings)")


def require_negative_definite(matrix: np.ndarray, what: str, margin: float = VERIFY_MARGIN) -> float:
    """Raise unless ``max eig(sym(matrix)) <= -margin``; return that eigenvalue."""
    worst = lmi.max_eig(matrix)
    if not worst <= -margin:
        raise CertificateError(f"{what}: largest eigenvalue {worst:.3e}, expected <= {-margin:.1e} (LMI not satisfied)")
    return worst


def require_positive_definite(matrix: np.ndarray, what: str) -> None:
    """Raise unless `matrix` is finite, symmetric and positive definite."""
    matrix = np.asarray(matrix, dtype=float)
    if not (np.all(np.isfinite(matrix)) and lmi.is_pd(matrix)):
        raise CertificateError(f"{what}: expected a finite symmetric positive definite matrix")


def require_hurwitz(a: np.ndarray, what: str) -> float:
    """Raise unless every eigenvalue of `a` has ``Re < -STABILITY_MARGIN``; return the largest real part."""
    worst = float(np.linalg.eigvals(a).real.max())
    if not worst < -STABILITY_MARGIN:
        raise CertificateError(f"{what}: closed loop not stable (max Re(eig) = {worst:.4g} 1/s)")
    return worst


def require_in_disk(a: np.ndarray, radius: float, what: str) -> float:
    """Raise unless every eigenvalue of `a` lies in ``|s| < radius`` [rad/s]; return the largest modulus."""
    worst = float(np.abs(np.linalg.eigvals(a)).max())
    if not worst < radius:
        raise CertificateError(f"{what}: closed-loop pole of modulus {worst:.4g} rad/s outside the disk of radius {radius:g}")
    return worst


def require_equal(stored: float, expected: float, what: str, rtol: float = 1e-9) -> None:
    """Raise unless two recorded scalars agree to `rtol`."""
    if not np.isclose(stored, expected, rtol=rtol, atol=0.0):
        raise CertificateError(f"{what}: stored {stored!r} disagrees with {expected!r}")


def certificate_matrix(certificates: Mapping, key: str, shape: tuple[int, int], design: str) -> np.ndarray:
    """A stored certificate matrix, checked for presence, shape and finiteness."""
    if key not in certificates:
        raise CertificateError(f"{design}: certificates.{key} missing")
    value = np.asarray(certificates[key], dtype=float)
    if value.shape != shape or not np.all(np.isfinite(value)):
        raise CertificateError(f"{design}: certificates.{key}: expected a finite {shape} matrix, got shape {value.shape}")
    return value


def certificate_scalar(certificates: Mapping, key: str, design: str) -> float:
    """A stored certificate scalar, checked for presence and finiteness."""
    if key not in certificates:
        raise CertificateError(f"{design}: certificates.{key} missing")
    value = float(certificates[key])
    if not np.isfinite(value):
        raise CertificateError(f"{design}: certificates.{key} = {value!r} is not finite")
    return value
