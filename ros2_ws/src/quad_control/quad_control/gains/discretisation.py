"""Explicit discretisation of continuous controllers for the control rate, and its check.

Every controller is designed in continuous time (seed chapters 5-7) and runs in a node
at a fixed rate; the method, sample time and prewarp frequency are recorded in the gain
file (:meth:`Discretisation.record`).

Methods
    ``tustin``: bilinear map s = c (z - 1) / (z + 1) with c = 2 / dt, or, with a prewarp
    frequency w_p, c = w_p / tan(w_p dt / 2) so the discrete frequency response equals the
    continuous one exactly at w_p. Implemented as the bilinear state-space formulas at the
    effective step h = 2 / c: A_d = (I - h A/2)^-1 (I + h A/2), B_d = (I - h A/2)^-1 h B,
    C_d = C (I - h A/2)^-1, D_d = D + C B_d / 2.
    ``zoh``: exact for piecewise-constant inputs (the controller's input held over a step):
    [[A_d, B_d], [0, I]] = expm([[A, B], [0, 0]] dt).

Both are the formulas (and the LAPACK calls) of ``scipy.signal.cont2discrete``, bit for bit
(the tests compare them); they are written out here because importing ``scipy.signal`` costs
0.5-1 s, which every process loading a gain file paid for this one function
(:func:`verify_discretisation` re-derives the discrete controllers on every load).

The check (:func:`discrete_closed_loop_radius`) closes the discrete controller around the
plant discretised by zero-order hold at the same step (the rotor commands are held
between control updates), with the seed's (6.24) sign convention and no extra
computation delay, and returns the spectral radius of that closed loop.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import linalg

from quad_control.gains.design import Design, StateSpace
from quad_control.gains.models import StateMatrices, build_model, closed_loop_matrix
from quad_sim.params import VehicleParams

METHODS = ("tustin", "zoh")

DEFAULT_SPECS: dict[str, dict[str, Any]] = {
    # Inner attitude loops and the detector: 250 Hz.
    "inner": {"method": "tustin", "dt_s": 0.004, "prewarp_rad_s": None},
    # Outer velocity PI: 50 Hz, far above its ~0.7 rad/s bandwidth, an integer divisor of 250 Hz.
    "outer": {"method": "tustin", "dt_s": 0.02, "prewarp_rad_s": None},
}


class DiscretisationError(ArithmeticError):
    """A discretised closed loop is not stable (spectral radius >= 1); the message names the mode."""


@dataclass(frozen=True)
class Discretisation:
    """A discretised controller and how it was obtained.

    Attributes
    ----------
    controller : StateSpace
        Discrete controller, ``dt`` = `dt_s`.
    method : str
        ``"tustin"`` or ``"zoh"``.
    dt_s : float
        Sample time [s].
    prewarp_rad_s : float or None
        Tustin prewarp frequency [rad/s], None for the plain bilinear map.
    """

    controller: StateSpace
    method: str
    dt_s: float
    prewarp_rad_s: float | None

    def record(self) -> dict[str, Any]:
        """What a gain file stores about the discretisation."""
        return {"method": self.method, "dt_s": self.dt_s, "prewarp_rad_s": self.prewarp_rad_s}


def discretise(controller: StateSpace, dt_s: float = 0.004, method: str = "tustin", prewarp_rad_s: float | None = None) -> Discretisation:
    """Discretise a continuous controller at sample time `dt_s` [s].

    Parameters
    ----------
    controller : StateSpace
        Continuous (``dt is None``), shapes (n, n), (n, m), (p, n), (p, m).
    dt_s : float
        Sample time [s] (default 0.004 s = 250 Hz).
    method : {"tustin", "zoh"}
    prewarp_rad_s : float, optional
        Tustin only: frequency [rad/s] matched exactly, 0 < w_p < pi / dt_s.

    Returns
    -------
    Discretisation
    """
    if controller.dt is not None:
        raise ValueError(f"discretise: controller is already discrete (dt = {controller.dt} s)")
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"discretise: dt_s = {dt_s!r}: expected a sample time > 0 s")
    if method not in METHODS:
        raise ValueError(f"discretise: method = {method!r}: expected one of {METHODS}")
    if prewarp_rad_s is not None:
        if method != "tustin":
            raise ValueError(f"discretise: prewarp_rad_s is only meaningful for 'tustin', not {method!r}")
        if not 0 < prewarp_rad_s < math.pi / dt_s:
            raise ValueError(f"discretise: prewarp_rad_s = {prewarp_rad_s!r}: expected 0 < w_p < pi / dt = {math.pi / dt_s:.6g} rad/s (Nyquist)")
        prewarp_rad_s = float(prewarp_rad_s)
    if controller.order == 0:
        return Discretisation(StateSpace.gain(controller.d, dt_s), method, float(dt_s), prewarp_rad_s)
    if method == "zoh":
        a, b, c, d = _zoh(controller.a, controller.b, controller.c, controller.d, dt_s)
    else:
        step = dt_s if prewarp_rad_s is None else 2.0 * math.tan(prewarp_rad_s * dt_s / 2.0) / prewarp_rad_s
        a, b, c, d = _bilinear(controller.a, controller.b, controller.c, controller.d, step)
    return Discretisation(StateSpace(a, b, c, d, dt_s), method, float(dt_s), prewarp_rad_s)


def _zoh(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, dt_s: float) -> tuple[np.ndarray, ...]:
    """Zero-order hold at step `dt_s` [s], as ``scipy.signal.cont2discrete(..., method="zoh")``."""
    n, m = a.shape[0], b.shape[1]
    block = np.vstack((np.hstack((a, b)), np.zeros((m, n + m))))
    top = linalg.expm(dt_s * block)[:n, :]
    return top[:, :n], top[:, n:], c, d


def _bilinear(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, step_s: float) -> tuple[np.ndarray, ...]:
    """Bilinear map at step `step_s` [s], as ``scipy.signal.cont2discrete(..., method="bilinear")`` (gbt, alpha 1/2)."""
    alpha = 0.5
    ima = np.eye(a.shape[0]) - alpha * step_s * a
    ad = linalg.solve(ima, np.eye(a.shape[0]) + (1.0 - alpha) * step_s * a)
    bd = linalg.solve(ima, step_s * b)
    cd = linalg.solve(ima.transpose(), c.transpose()).transpose()
    dd = d + alpha * np.dot(c, bd)
    return ad, bd, cd, dd


def zoh_plant(plant: StateMatrices, dt_s: float) -> StateSpace:
    """Zero-order-hold discretisation of a plant with attributes a, b, c, d (e.g. a LinearModel), step `dt_s` [s]."""
    a, b, c, d = (np.asarray(m, dtype=float) for m in (plant.a, plant.b, plant.c, plant.d))
    a_d, b_d, c_d, d_d = _zoh(a, b, c, d, dt_s)
    return StateSpace(a_d, b_d, c_d, d_d, dt_s)


def discrete_closed_loop_radius(plant: StateMatrices, controller: StateSpace) -> float:
    """Spectral radius of the ZOH plant in closed loop with a discrete controller (stable iff < 1).

    Parameters
    ----------
    plant
        Continuous plant with attributes a, b, c (and d = 0), e.g. a LinearModel.
    controller : StateSpace
        Discrete controller (``dt`` set), input e = r - y, output u (seed 6.23).
    """
    if controller.dt is None:
        raise ValueError("discrete_closed_loop_radius: controller is continuous; discretise it first")
    if np.any(np.asarray(plant.d) != 0):
        raise ValueError("discrete_closed_loop_radius: plant has a feedthrough D != 0 (algebraic loop)")
    closed = closed_loop_matrix(zoh_plant(plant, controller.dt), controller)
    return float(np.abs(np.linalg.eigvals(closed)).max())


def discretise_design(design: Design, params: VehicleParams, spec: Mapping[str, Any] | None = None) -> Design:
    """Discretise every controller of a design for its control rate and check each mode's discrete loop.

    Parameters
    ----------
    design : Design
        Continuous controllers per mode; ``design.model`` / ``model_args`` rebuild the plant.
    params : VehicleParams
    spec : mapping, optional
        ``method``, ``dt_s``, ``prewarp_rad_s`` (default ``DEFAULT_SPECS["inner"]``).

    Returns
    -------
    Design
        A copy with ``discrete_controllers`` (the continuous ``controllers`` are kept),
        ``settings["discretisation"]`` (the record) and
        ``achieved["discrete_spectral_radius/<mode>"]``.

    Raises
    ------
    DiscretisationError
        A mode's discrete closed loop has spectral radius >= 1.
    """
    spec = dict(DEFAULT_SPECS["inner"] if spec is None else spec)
    mode_set = build_model(design.model, params, **design.model_args)
    if tuple(design.modes) != tuple(mode_set.modes):
        raise ValueError(f"discretise_design: design {design.name} modes {design.modes} differ from model {design.model} modes {mode_set.modes}")
    controllers, radii, record = {}, {}, None
    for mode in design.modes:
        result = discretise(design.controllers[mode], dt_s=spec["dt_s"], method=spec["method"], prewarp_rad_s=spec.get("prewarp_rad_s"))
        radius = discrete_closed_loop_radius(mode_set[mode], result.controller)
        if not radius < 1.0:
            raise DiscretisationError(
                f"discretise_design: {design.name} mode '{mode}' is unstable after {result.method} discretisation "
                f"at dt = {result.dt_s} s (spectral radius {radius:.6f} >= 1)"
            )
        controllers[mode], radii[f"discrete_spectral_radius/{mode}"], record = result.controller, radius, result.record()
    return dataclasses.replace(
        design, discrete_controllers=controllers, achieved={**design.achieved, **radii}, settings={**design.settings, "discretisation": record}
    )


# Stored vs re-derived discrete controllers. The same code on the same inputs gives the same
# bits; 1e-9 of the matrix's scale leaves room for another BLAS, and is far below any edit
# (a swapped pair of modes, a scaled gain) that changes what flies.
REDERIVE_RTOL = 1e-9


def verify_discretisation(design: Design) -> None:
    """The flown discrete controllers are the recorded discretisation of the certified continuous ones.

    Re-derives every mode's discrete controller from ``design.controllers[mode]`` with
    ``settings["discretisation"]`` (method, dt_s, prewarp_rad_s) and compares each matrix
    with the stored one: ``max |stored - derived| <= REDERIVE_RTOL * max(1, max |derived|)``.
    A design with no discrete controllers must record no discretisation, and vice versa.

    Raises
    ------
    ValueError
        Naming the mode, the matrix and the difference.
    """
    record = design.settings.get("discretisation")
    if not design.discrete_controllers:
        if record is not None:
            raise ValueError(f"settings.discretisation = {dict(record)!r} but the file has no discrete_controllers")
        return
    if not isinstance(record, Mapping) or not {"method", "dt_s"} <= set(record):
        raise ValueError("discrete_controllers are stored without settings.discretisation {method, dt_s, prewarp_rad_s}: they cannot be re-derived")
    for mode in design.modes:
        stored = design.discrete_controllers[mode]
        try:
            derived = discretise(design.controllers[mode], dt_s=record["dt_s"], method=record["method"], prewarp_rad_s=record.get("prewarp_rad_s")).controller
        except (TypeError, ValueError) as exc:
            raise ValueError(f"settings.discretisation = {dict(record)!r}: {exc}") from None
        if stored.dt != derived.dt:
            raise ValueError(f"discrete_controllers.{mode}.dt = {stored.dt!r} s: settings.discretisation.dt_s is {derived.dt!r} s")
        for key in "abcd":
            got, want = getattr(stored, key), getattr(derived, key)
            if got.shape != want.shape:
                raise ValueError(f"discrete_controllers.{mode}.{key}: shape {got.shape}, the discretisation of controllers.{mode} has {want.shape}")
            error = float(np.abs(got - want).max()) if got.size else 0.0
            bound = REDERIVE_RTOL * max(1.0, float(np.abs(want).max()) if want.size else 0.0)
            if not error <= bound:
                raise ValueError(
                    f"discrete_controllers.{mode}.{key} is not the {record['method']} discretisation of controllers.{mode} at dt = {derived.dt} s "
                    f"(max difference {error:.3g} > {bound:.1g}): the flown controller is not the certified one"
                )
