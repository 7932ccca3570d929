"""Explicit discretisation of continuous controllers for the control rate, and its check.

Every controller is designed in continuous time (seed chapters 5-7) and runs in a node
at a fixed rate; the method, sample time and prewarp frequency are recorded in the gain
file (:meth:`Discretisation.record`).

Methods
    ``tustin``: bilinear map s = c (z - 1) / (z + 1) with c = 2 / dt, or, with a prewarp
    frequency w_p, c = w_p / tan(w_p dt / 2) so the discrete frequency response equals the
    continuous one exactly at w_p. Implemented as the bilinear state-space formulas
    (scipy.signal.cont2discrete 'bilinear') at the effective step 2 / c.
    ``zoh``: exact for piecewise-constant inputs (the controller's input held over a step).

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
from scipy.signal import cont2discrete

from quad_control.synthesis.design import Design, StateSpace
from quad_control.synthesis.models import build_model, closed_loop_matrix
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
        a, b, c, d, _ = cont2discrete((controller.a, controller.b, controller.c, controller.d), dt_s, method="zoh")
    else:
        step = dt_s if prewarp_rad_s is None else 2.0 * math.tan(prewarp_rad_s * dt_s / 2.0) / prewarp_rad_s
        a, b, c, d, _ = cont2discrete((controller.a, controller.b, controller.c, controller.d), step, method="bilinear")
    return Discretisation(StateSpace(a, b, c, d, dt_s), method, float(dt_s), prewarp_rad_s)


def zoh_plant(plant, dt_s: float) -> StateSpace:
    """Zero-order-hold discretisation of a plant with attributes a, b, c, d (e.g. a LinearModel)."""
    a, b, c, d, _ = cont2discrete((np.asarray(plant.a), np.asarray(plant.b), np.asarray(plant.c), np.asarray(plant.d)), dt_s, method="zoh")
    return StateSpace(a, b, c, d, dt_s)


def discrete_closed_loop_radius(plant, controller: StateSpace) -> float:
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
    return dataclasses.replace(design, discrete_controllers=controllers, achieved={**design.achieved, **radii}, settings={**design.settings, "discretisation": record})
