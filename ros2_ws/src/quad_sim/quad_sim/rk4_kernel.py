"""RK4 integration of the 16-state model, compiled with Numba.

The plant (1 kHz, four steps per control period) and the detector's observer
(two steps per period) integrate eqs. (4.36)-(4.44) plus the rotor-speed lags
(:mod:`quad_sim.dynamics`) on every sample; in plain Python those six steps were
~60 us, a third of a sample's whole budget at 20x real time. Compiled, they are ~4 us.

The arithmetic is :func:`quad_sim.dynamics.rk4_step` applied to
:func:`quad_sim.dynamics.make_full_derivative`'s model, operation for operation
and in the same order, so the result is the same bit for bit (``test_dynamics.py``
checks it): Numba compiles without ``fastmath``, so LLVM neither reassociates nor
contracts to fused multiply-adds, and ``math.sin`` / ``math.cos`` call the same
libm as CPython; ``math.sqrt`` is correctly rounded on both sides (IEEE 754), so
the desired speeds, taken once per call here and once per stage there, are the
same numbers. The positions, which no derivative reads, are only summed at the
end (their stage derivatives are the stage velocities).

Compiled code is cached next to this file (``__pycache__``): importing this
module costs a process ~0.4 s for Numba and ~0.1 s to load the cached code
(once per machine, ~2 s to compile it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numba import njit, types
from numpy.typing import NDArray

from quad_sim.params import VehicleParams

#: ``integrate(x16, u_eff, h, steps) -> x16``: `steps` RK4 steps of size `h` [s] (see :func:`make_rk4_integrator`).
Rk4Integrator = Callable[[Sequence[float], Sequence[float], float, int], tuple[float, ...]]


def model_constants(params: VehicleParams) -> np.ndarray:
    """The model's constants in the kernel's order, shape (13,), each computed as the derivative computes it."""
    ixx, iyy, izz = params.inertia_xx, params.inertia_yy, params.inertia_zz
    inv_m = 1.0 / params.mass
    return np.array(
        [
            ixx,
            iyy,
            izz,
            params.arm_length,
            params.yaw_moment_coefficient,
            params.rotational_drag,
            inv_m,
            params.gravity,
            params.translational_drag * inv_m,  # the k_t inv_m product of (4.42)-(4.44), evaluated first there too
            (izz - iyy) / ixx,
            (ixx - izz) / iyy,
            (iyy - ixx) / izz,
            1.0 / params.rotor_time_constant,
        ]
    )


@njit(cache=True)
def _rates(
    c: NDArray[np.float64],
    phi: float,
    theta: float,
    psi: float,
    p: float,
    q: float,
    r: float,
    vx: float,
    vy: float,
    vz: float,
    f1: float,
    f2: float,
    f3: float,
    f4: float,
) -> tuple[float, ...]:  # pragma: no cover - compiled
    # Eqs. (4.36)-(4.44) as in make_rigid_body_derivative, without the position rows.
    ixx, iyy, izz, arm, d, kr, inv_m, g, drag, c_p, c_q, c_r = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11]
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)
    turn = q * sf + r * cf
    thrust = (f1 + f2 + f3 + f4) * inv_m
    return (
        p + turn * st / ct,
        q * cf - r * sf,
        turn / ct,
        (arm * (f4 - f2) - kr * p) / ixx - c_p * q * r,
        (arm * (f3 - f1) - kr * q) / iyy - c_q * p * r,
        (d * (f1 - f2 + f3 - f4) - kr * r) / izz - c_r * p * q,
        thrust * (cf * cp * st + sf * sp) - drag * vx,
        thrust * (cf * st * sp - cp * sf) - drag * vy,
        thrust * ct * cf - drag * vz - g,
    )


# An explicit signature: compiled (or loaded from the cache) at import, not on a flight's first
# sample, and integer inputs are converted rather than compiled for anew.
_SIGNATURE = types.UniTuple(types.float64, 16)(
    types.float64[::1],
    types.UniTuple(types.float64, 16),
    types.UniTuple(types.float64, 4),
    types.float64,
    types.int64,
)


@njit(_SIGNATURE, cache=True)
def _integrate(c: NDArray[np.float64], x: tuple[float, ...], u: tuple[float, ...], h: float, steps: int) -> tuple[float, ...]:  # pragma: no cover - compiled
    inv_tau = c[12]
    phi, theta, psi, p, q, r, px, py, pz, vx, vy, vz, s1, s2, s3, s4 = (
        x[0],
        x[1],
        x[2],
        x[3],
        x[4],
        x[5],
        x[6],
        x[7],
        x[8],
        x[9],
        x[10],
        x[11],
        x[12],
        x[13],
        x[14],
        x[15],
    )
    # desired scaled speeds s_d = sign(u) sqrt(|u|), held over the steps
    w1, w2, w3, w4 = (
        math.copysign(math.sqrt(abs(u[0])), u[0]),
        math.copysign(math.sqrt(abs(u[1])), u[1]),
        math.copysign(math.sqrt(abs(u[2])), u[2]),
        math.copysign(math.sqrt(abs(u[3])), u[3]),
    )
    hh = 0.5 * h
    h6 = h / 6.0
    for _ in range(steps):
        # k1 at x (a*: rigid-body rates, l*: rotor-speed rates; forces f = s |s|)
        a0, a1, a2, a3, a4, a5, a6, a7, a8 = _rates(c, phi, theta, psi, p, q, r, vx, vy, vz, s1 * abs(s1), s2 * abs(s2), s3 * abs(s3), s4 * abs(s4))
        l1, l2, l3, l4 = (w1 - s1) * inv_tau, (w2 - s2) * inv_tau, (w3 - s3) * inv_tau, (w4 - s4) * inv_tau
        # k2 at x + h/2 k1 (b*, m*; vx2.. the stage velocities = its position rates, g* the stage speeds)
        vx2, vy2, vz2 = vx + hh * a6, vy + hh * a7, vz + hh * a8
        g1, g2, g3, g4 = s1 + hh * l1, s2 + hh * l2, s3 + hh * l3, s4 + hh * l4
        b0, b1, b2, b3, b4, b5, b6, b7, b8 = _rates(
            c,
            phi + hh * a0,
            theta + hh * a1,
            psi + hh * a2,
            p + hh * a3,
            q + hh * a4,
            r + hh * a5,
            vx2,
            vy2,
            vz2,
            g1 * abs(g1),
            g2 * abs(g2),
            g3 * abs(g3),
            g4 * abs(g4),
        )
        m1, m2, m3, m4 = (w1 - g1) * inv_tau, (w2 - g2) * inv_tau, (w3 - g3) * inv_tau, (w4 - g4) * inv_tau
        # k3 at x + h/2 k2 (c*, n*)
        vx3, vy3, vz3 = vx + hh * b6, vy + hh * b7, vz + hh * b8
        g1, g2, g3, g4 = s1 + hh * m1, s2 + hh * m2, s3 + hh * m3, s4 + hh * m4
        c0, c1, c2, c3, c4, c5, c6, c7, c8 = _rates(
            c,
            phi + hh * b0,
            theta + hh * b1,
            psi + hh * b2,
            p + hh * b3,
            q + hh * b4,
            r + hh * b5,
            vx3,
            vy3,
            vz3,
            g1 * abs(g1),
            g2 * abs(g2),
            g3 * abs(g3),
            g4 * abs(g4),
        )
        n1, n2, n3, n4 = (w1 - g1) * inv_tau, (w2 - g2) * inv_tau, (w3 - g3) * inv_tau, (w4 - g4) * inv_tau
        # k4 at x + h k3 (e*, o*)
        vx4, vy4, vz4 = vx + h * c6, vy + h * c7, vz + h * c8
        g1, g2, g3, g4 = s1 + h * n1, s2 + h * n2, s3 + h * n3, s4 + h * n4
        e0, e1, e2, e3, e4, e5, e6, e7, e8 = _rates(
            c,
            phi + h * c0,
            theta + h * c1,
            psi + h * c2,
            p + h * c3,
            q + h * c4,
            r + h * c5,
            vx4,
            vy4,
            vz4,
            g1 * abs(g1),
            g2 * abs(g2),
            g3 * abs(g3),
            g4 * abs(g4),
        )
        o1, o2, o3, o4 = (w1 - g1) * inv_tau, (w2 - g2) * inv_tau, (w3 - g3) * inv_tau, (w4 - g4) * inv_tau
        phi, theta, psi, p, q, r, px, py, pz, vx, vy, vz, s1, s2, s3, s4 = (
            phi + h6 * (a0 + 2.0 * (b0 + c0) + e0),
            theta + h6 * (a1 + 2.0 * (b1 + c1) + e1),
            psi + h6 * (a2 + 2.0 * (b2 + c2) + e2),
            p + h6 * (a3 + 2.0 * (b3 + c3) + e3),
            q + h6 * (a4 + 2.0 * (b4 + c4) + e4),
            r + h6 * (a5 + 2.0 * (b5 + c5) + e5),
            px + h6 * (vx + 2.0 * (vx2 + vx3) + vx4),
            py + h6 * (vy + 2.0 * (vy2 + vy3) + vy4),
            pz + h6 * (vz + 2.0 * (vz2 + vz3) + vz4),
            vx + h6 * (a6 + 2.0 * (b6 + c6) + e6),
            vy + h6 * (a7 + 2.0 * (b7 + c7) + e7),
            vz + h6 * (a8 + 2.0 * (b8 + c8) + e8),
            s1 + h6 * (l1 + 2.0 * (m1 + n1) + o1),
            s2 + h6 * (l2 + 2.0 * (m2 + n2) + o2),
            s3 + h6 * (l3 + 2.0 * (m3 + n3) + o3),
            s4 + h6 * (l4 + 2.0 * (m4 + n4) + o4),
        )
    return (phi, theta, psi, p, q, r, px, py, pz, vx, vy, vz, s1, s2, s3, s4)


def make_rk4_integrator(params: VehicleParams) -> Rk4Integrator:
    """Return ``integrate(x16, u_eff, h, steps) -> x16`` for the model of `params`.

    `x16` is the 12-state followed by the four scaled rotor speeds [sqrt(N)] (a
    tuple or a sequence of 16 floats), `u_eff` the four effective force demands
    [N] held over the steps, `h` the step [s] and `steps` >= 1 how many.
    Returns a tuple of 16 floats, the same bit for bit as `steps` calls of
    ``rk4_step(make_full_derivative(params), ...)``.
    """
    constants = model_constants(params)

    def integrate(x: Sequence[float], u_eff: Sequence[float], h: float, steps: int = 1) -> tuple[float, ...]:
        # Numba reflects lists slowly (and deprecates them): hand it tuples.
        return _integrate(constants, tuple(x), tuple(u_eff), float(h), int(steps))

    return integrate
