"""Outer translational-velocity PI loop, seed section 6.3.3 (Fig. 6.1, Fig. 6.8).

The plant is the translational model (6.15)-(6.16): per world axis
``dv/dt = -a v + b u_hat`` with a = k_t / m [1/s] and b = 1 / m [1/kg], driven by the
virtual input u_hat [N] that (6.21)-(6.22) turn into attitude set-points. The same PI
``u_hat = K_p e + K_i int(e)``, e = v_ref - v, acts on each axis, so the closed loop is

    T(s) = (c s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2),   c = b K_p = 2 zeta w_n - a,
    S(s) = s (s + a) / (s^2 + 2 zeta w_n s + w_n^2),       b K_i = w_n^2.

The seed asks for an outer bandwidth "sufficiently smaller" than the inner loop's and
states no number; here the separation is an explicit setting: the outer bandwidth
(-3 dB frequency of T, the closed-loop transfer function) is placed at
``inner_bandwidth_rad_s / separation_ratio`` exactly, by choosing w_n. The inner
bandwidth is an input; its default 3.5 rad/s is the lowest frequency the seed quotes
for its inner loops (ILOC: disturbances amplified from about 3.5 rad/s, section 6.3.1;
ILOM's minimum closed-loop bandwidth is about 5 rad/s), and the default ratio is 5.
The -3 dB frequencies of T and S follow in closed form from a quadratic in w^2
(:func:`quad_control.gains.outer_pi.bandwidths`, with the PI controller and the load-time
check of the stored loop, :func:`quad_control.gains.outer_pi.verify_outer_pi`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy

from quad_control.gains.design import Design, DesignKind
from quad_control.gains.models import closed_loop_matrix, translational
from quad_control.gains.outer_pi import bandwidths, model_axis_coefficients, pi_controller
from quad_sim.params import VehicleParams

DEFAULT_SPECS: dict[str, dict[str, Any]] = {
    "ch6_outer_pi": {
        "inner_bandwidth_rad_s": 3.5,
        "separation_ratio": 5.0,
        # Below 1/sqrt(2) so |S| has a finite-frequency peak (at and above it |S| -> 0 dB from below).
        "damping": 0.7,
    },
}


@dataclass(frozen=True)
class PiLoop:
    """Frequency-domain figures of the outer loop (per axis).

    Attributes
    ----------
    kp : float
        Proportional gain [N s/m].
    ki : float
        Integral gain [N/m].
    natural_frequency_rad_s : float
        w_n of the closed-loop poles [rad/s].
    bandwidth_rad_s : float
        -3 dB frequency of T [rad/s].
    sensitivity_bandwidth_rad_s : float
        Frequency where |S| first reaches -3 dB from below [rad/s].
    sensitivity_peak_db : float
        max |S(jw)| [dB].
    sensitivity_peak_rad_s : float
        Where that peak is [rad/s].
    """

    kp: float
    ki: float
    natural_frequency_rad_s: float
    bandwidth_rad_s: float
    sensitivity_bandwidth_rad_s: float
    sensitivity_peak_db: float
    sensitivity_peak_rad_s: float


def axis_coefficients(params: VehicleParams) -> tuple[float, float]:
    """(a, b) of one axis of the translational model, dv/dt = -a v + b u_hat [1/s, 1/kg].

    Raises ValueError unless the model (derived from the plant code) is diagonal with
    equal axes, which the per-axis PI design assumes.
    """
    return model_axis_coefficients(translational(params).models[0])


def pi_loop(a: float, b: float, natural_frequency_rad_s: float, damping: float) -> PiLoop:
    """Gains and figures of the PI loop with closed-loop poles s^2 + 2 zeta w_n s + w_n^2.

    Parameters
    ----------
    a, b : float
        Axis model dv/dt = -a v + b u_hat [1/s, 1/kg].
    natural_frequency_rad_s : float
        w_n [rad/s]; must exceed a / (2 zeta) so that K_p > 0.
    damping : float
        zeta, 0 < zeta < 1/sqrt(2).
    """
    wn, z = float(natural_frequency_rad_s), float(damping)
    if not 0 < z < 1 / math.sqrt(2):
        raise ValueError(f"outer PI damping = {damping!r}: expected 0 < zeta < 1/sqrt(2) = 0.7071 (|S| then has a finite peak)")
    from scipy.optimize import minimize_scalar  # lazy: scipy.optimize costs ~0.5 s to import, the loader's check needs none of it

    c = 2 * z * wn - a
    if not c > 0:
        raise ValueError(f"outer PI: w_n = {wn:.4g} rad/s gives K_p <= 0 (need w_n > a / (2 zeta) = {a / (2 * z):.4g} rad/s)")
    bandwidth, s_bandwidth = bandwidths(a, wn, z)

    def s_mag2(w: float) -> float:
        return w * w * (w * w + a * a) / ((wn * wn - w * w) ** 2 + 4 * z * z * wn * wn * w * w)

    grid = np.geomspace(1e-3 * wn, 1e3 * wn, 4001)
    k = int(np.argmax([s_mag2(w) for w in grid]))
    if k in (0, grid.size - 1):
        raise ValueError(f"outer PI: |S| peak not inside [{grid[0]:.3g}, {grid[-1]:.3g}] rad/s (damping {z})")
    peak = minimize_scalar(lambda lw: -s_mag2(math.exp(lw)), bounds=(math.log(grid[k - 1]), math.log(grid[k + 1])), method="bounded", options={"xatol": 1e-10})
    w_peak = math.exp(peak.x)
    return PiLoop(
        kp=c / b,
        ki=wn * wn / b,
        natural_frequency_rad_s=wn,
        bandwidth_rad_s=bandwidth,
        sensitivity_bandwidth_rad_s=s_bandwidth,
        sensitivity_peak_db=10 * math.log10(s_mag2(w_peak)),
        sensitivity_peak_rad_s=w_peak,
    )


def pi_for_bandwidth(a: float, b: float, bandwidth_rad_s: float, damping: float) -> PiLoop:
    """The PI loop whose T has its -3 dB frequency at `bandwidth_rad_s` [rad/s] (w_n by root finding)."""
    from scipy.optimize import brentq  # lazy, see pi_loop

    if not bandwidth_rad_s > 0:
        raise ValueError(f"outer PI bandwidth = {bandwidth_rad_s!r} rad/s: expected > 0")
    w_low = a / (2 * damping) * (1 + 1e-9) + 1e-12

    def gap(wn: float) -> float:
        return pi_loop(a, b, wn, damping).bandwidth_rad_s - bandwidth_rad_s

    w_high = 2 * bandwidth_rad_s + w_low
    while gap(w_high) < 0:
        w_high *= 2
    if gap(w_low) > 0:
        raise ValueError(f"outer PI: bandwidth {bandwidth_rad_s} rad/s is below what a positive K_p reaches on this plant (a = {a:.4g} 1/s)")
    wn = brentq(gap, w_low, w_high, xtol=1e-14, rtol=1e-13)
    return pi_loop(a, b, wn, damping)


def design_outer_pi(params: VehicleParams, spec: Mapping[str, Any] | None = None) -> Design:
    """Outer-loop PI gains with the outer bandwidth = inner bandwidth / separation ratio (seed 6.3.3).

    Parameters
    ----------
    params : VehicleParams
    spec : mapping, optional
        Default ``DEFAULT_SPECS["ch6_outer_pi"]``. ``inner_bandwidth_rad_s`` [rad/s] (the inner loop's, an input),
        ``separation_ratio`` (inner / outer bandwidth, > 1) and ``damping`` zeta of the
        outer closed-loop poles (0 < zeta < 1/sqrt(2)).

    Returns
    -------
    Design
        Kind ``PI``, model ``translational``, one mode ``healthy``; ``achieved`` holds
        the gains, the bandwidths of T and S, the |S| peak (cf. Fig. 6.8) and the
        achieved separation ratio.
    """
    spec = DEFAULT_SPECS["ch6_outer_pi"] if spec is None else spec
    missing = sorted({"inner_bandwidth_rad_s", "separation_ratio", "damping"} - set(spec))
    if missing:
        raise KeyError(f"design_outer_pi: spec lacks {missing}")
    inner, ratio, damping = float(spec["inner_bandwidth_rad_s"]), float(spec["separation_ratio"]), float(spec["damping"])
    if not (inner > 0 and ratio > 1):
        raise ValueError(f"design_outer_pi: need inner_bandwidth_rad_s > 0 and separation_ratio > 1, got {inner}, {ratio}")
    a, b = axis_coefficients(params)
    loop = pi_for_bandwidth(a, b, inner / ratio, damping)
    controller = pi_controller(loop.kp, loop.ki)
    model = translational(params)
    poles = np.linalg.eigvals(closed_loop_matrix(model.models[0], controller))
    if not poles.real.max() < 0:
        raise ArithmeticError(f"design_outer_pi: closed loop unstable (poles {np.sort_complex(poles)})")
    return Design(
        name="ch6_outer_pi",
        kind=DesignKind.PI,
        description="Outer translational-velocity PI loop, bandwidth-separated from the inner loop (seed 6.3.3)",
        model=model.name,
        model_args={},
        modes=model.modes,
        controllers={model.modes[0]: controller},
        achieved={
            "kp": loop.kp,
            "ki": loop.ki,
            "natural_frequency_rad_s": loop.natural_frequency_rad_s,
            "bandwidth_rad_s": loop.bandwidth_rad_s,
            "sensitivity_bandwidth_rad_s": loop.sensitivity_bandwidth_rad_s,
            "sensitivity_peak_db": loop.sensitivity_peak_db,
            "sensitivity_peak_rad_s": loop.sensitivity_peak_rad_s,
            "separation_ratio": inner / loop.bandwidth_rad_s,
        },
        settings={"inner_bandwidth_rad_s": inner, "separation_ratio": ratio, "damping": damping, "bandwidth_definition": "-3 dB frequency of T = L / (1 + L)"},
        solver={"method": "analytic pole placement; w_n by scipy.optimize.brentq", "scipy_version": scipy.__version__},
    )
