"""The outer translational-velocity PI of seed 6.3.3 as a gain file holds it: its controller, its closed forms, its check.

Per world axis the translational model (6.15)-(6.16) is ``dv/dt = -a v + b u_hat`` with
a = k_t / m [1/s] and b = 1 / m [1/kg]; the PI ``u_hat = K_p e + K_i int(e)``, e = v_ref - v,
closes it to

    T(s) = (c s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2),   c = b K_p = 2 zeta w_n - a,
    S(s) = s (s + a) / (s^2 + 2 zeta w_n s + w_n^2),       b K_i = w_n^2.

:func:`bandwidths` gives the -3 dB frequencies of T and S in closed form (a quadratic in
w^2); :func:`verify_outer_pi` re-checks a stored loop against its figures and settings on
every load. The design itself (w_n placed for the bandwidth separation) is
:mod:`quad_control.synthesis.outer_pi`'s.
"""

from __future__ import annotations

import math

import numpy as np

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.models import ModeSet
from quad_control.gains.registry import verify_modes_stable
from quad_sim.linearisation import LinearModel

# Load-time check (verify_outer_pi): the stored gains against the stored figures and settings.
# Both come from the same closed forms (the bandwidth from brentq at xtol 1e-14), so 1e-9 is
# far above round-off and far below any edit that changes the loop.
VERIFY_RTOL = 1e-9


def model_axis_coefficients(model: LinearModel) -> tuple[float, float]:
    """(a, b) of :func:`axis_coefficients` from the translational model itself (shapes (3, 3), (3, 3))."""
    a_mat, b_mat = np.asarray(model.a), np.asarray(model.b)
    a, b = -float(a_mat[0, 0]), float(b_mat[0, 0])
    if not (np.allclose(a_mat, -a * np.eye(3), atol=1e-9, rtol=1e-7) and np.allclose(b_mat, b * np.eye(3), atol=1e-9, rtol=1e-7)):
        raise ValueError(f"translational model is not diag(-a), diag(b) with equal axes: A = {a_mat.tolist()}, B = {b_mat.tolist()}")
    if not (a >= 0 and b > 0):
        raise ValueError(f"translational model: expected drag a >= 0 and input gain b > 0, got a = {a}, b = {b}")
    return a, b


def bandwidths(a: float, natural_frequency_rad_s: float, damping: float) -> tuple[float, float]:
    """(-3 dB frequency of T, frequency where |S| reaches -3 dB) [rad/s], closed form, for drag `a` [1/s]."""
    wn, z = float(natural_frequency_rad_s), float(damping)
    c = 2 * z * wn - a
    # |T|^2 = 1/2:  w^4 + ((4 zeta^2 - 2) w_n^2 - 2 c^2) w^2 - w_n^4 = 0
    # |S|^2 = 1/2:  w^4 + (2 a^2 + (2 - 4 zeta^2) w_n^2) w^2 - w_n^4 = 0
    bandwidth = math.sqrt(_positive_root((4 * z * z - 2) * wn * wn - 2 * c * c, -(wn**4)))
    s_bandwidth = math.sqrt(_positive_root(2 * a * a + (2 - 4 * z * z) * wn * wn, -(wn**4)))
    return bandwidth, s_bandwidth


def pi_controller(kp: float, ki: float) -> StateSpace:
    """3-axis PI as a state-space controller: x' = e, u_hat = K_i x + K_p e (inputs e = v_ref - v [m/s], outputs u_hat [N])."""
    eye = np.eye(3)
    return StateSpace(np.zeros((3, 3)), eye, ki * eye, kp * eye)


def verify_outer_pi(design: Design, modeset: ModeSet) -> None:
    """Load-time check of the outer PI (the registry's verifier signature); numpy and closed forms only.

    Beyond closed-loop stability (continuous and discrete, :func:`registry.verify_modes_stable`),
    which any positive PI gains on the drag-damped axis (6.15) pass, the stored loop must be
    the one its figures and settings describe: the controller is exactly
    :func:`pi_controller` of the stored ``achieved`` K_p, K_i; the damping they give on the
    stored model, ``zeta = (b K_p + a) / (2 w_n)`` with ``w_n^2 = b K_i``, is the setting's;
    and the -3 dB bandwidth of T is ``inner_bandwidth_rad_s / separation_ratio`` (the
    bandwidth separation of seed 6.3.3) and the stored ``bandwidth_rad_s``.

    Raises
    ------
    ValueError
        Naming the quantity, the stored and the recomputed value.
    """
    if design.kind is not DesignKind.PI or tuple(design.modes) != ("healthy",):
        raise ValueError(f"design {design.name}: expected a PI design with one mode 'healthy', got {design.kind.value} {list(design.modes)}")
    verify_modes_stable(design, modeset)
    a, b = model_axis_coefficients(modeset.models[0])
    try:
        kp, ki = float(design.achieved["kp"]), float(design.achieved["ki"])
        inner, ratio, damping = (float(design.settings[k]) for k in ("inner_bandwidth_rad_s", "separation_ratio", "damping"))
        stored_bandwidth, stored_ratio = float(design.achieved["bandwidth_rad_s"]), float(design.achieved["separation_ratio"])
    except KeyError as exc:
        raise ValueError(
            f"design {design.name}: missing {exc.args[0]!r} (achieved kp, ki, bandwidth_rad_s, separation_ratio; settings "
            "inner_bandwidth_rad_s, separation_ratio, damping)"
        ) from None
    if not (kp > 0 and ki > 0):
        raise ValueError(f"design {design.name}: achieved kp = {kp!r}, ki = {ki!r}: expected positive PI gains")
    expected = pi_controller(kp, ki)
    stored = design.controllers["healthy"]
    for key in "abcd":
        got, want = getattr(stored, key), getattr(expected, key)
        if got.shape != want.shape or not np.allclose(got, want, rtol=VERIFY_RTOL, atol=0.0):
            raise ValueError(f"controllers.healthy.{key} = {got.tolist()}: not the PI of achieved kp = {kp:.6g}, ki = {ki:.6g} ({want.tolist()})")
    wn = math.sqrt(b * ki)
    zeta = (b * kp + a) / (2.0 * wn)
    _require_close(zeta, damping, "closed-loop damping (b kp + a) / (2 w_n) of the stored gains", "settings.damping")
    bandwidth, _ = bandwidths(a, wn, zeta)
    _require_close(bandwidth, inner / ratio, "-3 dB bandwidth of T with the stored gains", "settings.inner_bandwidth_rad_s / settings.separation_ratio")
    _require_close(bandwidth, stored_bandwidth, "-3 dB bandwidth of T with the stored gains", "achieved.bandwidth_rad_s")
    _require_close(inner / bandwidth, stored_ratio, "inner / outer bandwidth with the stored gains", "achieved.separation_ratio")


def _require_close(recomputed: float, stored: float, what: str, key: str) -> None:
    if not math.isclose(recomputed, stored, rel_tol=VERIFY_RTOL, abs_tol=0.0):
        raise ValueError(f"{key} = {stored:.10g} but the {what} is {recomputed:.10g} (rtol {VERIFY_RTOL:g})")


def _positive_root(p: float, q: float) -> float:
    """Positive root of u^2 + p u + q = 0 for q < 0 (exactly one)."""
    return 0.5 * (-p + math.sqrt(p * p - 4 * q))
