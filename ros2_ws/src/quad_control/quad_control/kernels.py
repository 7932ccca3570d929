"""The controllers' per-sample arithmetic, compiled with Numba (bit for bit their readable numpy form).

Each controller core is written readably with numpy (``k.c @ x + k.d @ e``) and runs that
form when these kernels are off (``ENABLED`` False, read at construction). A sample of
the readable form costs microseconds of numpy call overhead around nanoseconds of
arithmetic; the kernels do the same operations in the same order:

- :func:`state_space_step`: one sample of a discrete LTI controller,
  ``u = C x + D e``, ``x+ = A x + B e`` (:class:`~quad_control.switched_controller.SwitchedController`);
- :func:`velocity_step`: one sample of the outer velocity PI with the exact attitude
  inversion (6.12)-(6.14), (6.21)-(6.22), the tilt and lift limits and the conditional
  integration (:class:`~quad_control.outer_loop.VelocityLoop`);
- :func:`min_switching_step`: the chapter-7 augmented state, the Lyapunov values
  ``x' P_i x``, the (relaxed) min-switching choice and ``K_sigma x``
  (:class:`~quad_control.min_switching.MinSwitchingInnerLoop`).

Every matrix product goes through numpy's own ``cblas_dgemv`` / ``cblas_ddot`` with the
arguments numpy passes (:mod:`quad_sim.blas_kernel`), so the sums are numpy's to the
last bit; the rest is IEEE arithmetic that Numba, compiling without ``fastmath``, does as
CPython does, and ``math.sin``/``cos``/``atan`` call the same libm. ``test_kernels.py``
compares each kernel with the readable form over long random sequences. The kernels
call no compiled function of another file, so their on-disk cache never outlives a
change of the code they run.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from quad_sim import blas_kernel
from quad_sim.blas_kernel import DDOT, DGEMV, TRANS

#: True when the controller cores run these kernels (numpy's BLAS bound, see :mod:`quad_sim.blas_kernel`).
ENABLED = blas_kernel.AVAILABLE

_F8 = types.float64
_VECTOR = types.Array(_F8, 1, "C")
_INPUT = types.Array(_F8, 1, "C", readonly=True)  # only read: a caller's read-only array is accepted too
_MATRIX = types.Array(_F8, 2, "C", readonly=True)
_CALLS = types.Array(types.int64, 2, "C")
_STATE_SPACE = _VECTOR(_MATRIX, _MATRIX, _MATRIX, _MATRIX, _CALLS, _VECTOR, _INPUT, _VECTOR)
_VELOCITY = types.Tuple((types.UniTuple(_F8, 6), types.boolean, _VECTOR))(
    _MATRIX,
    _MATRIX,
    _MATRIX,
    _MATRIX,
    _CALLS,
    _VECTOR,
    _INPUT,
    _INPUT,
    _F8,
    types.UniTuple(_F8, 4),
)
_MIN_SWITCHING = types.Tuple((_VECTOR, types.int64, _VECTOR, _VECTOR))(
    types.Array(_F8, 3, "C"),
    _CALLS,
    types.Array(_F8, 3, "C"),
    _CALLS,
    _VECTOR,
    _VECTOR,
    types.UniTuple(_F8, 3),
    _F8,
    types.int64,
    types.boolean,
    _F8,
)


def calls_for(*matrices: np.ndarray, transposed: bool = False) -> np.ndarray | None:
    """The ``dgemv`` arguments of each matrix (:func:`quad_sim.blas_kernel.gemv_call`), shape (k, 4).

    None if one has none, or is not C-ordered: the kernels are compiled for C-ordered
    matrices only (a Fortran-ordered one runs the numpy form).
    """
    if not all(isinstance(m, np.ndarray) and m.flags.c_contiguous for m in matrices):
        return None
    calls = [blas_kernel.gemv_call(m, transposed=transposed) for m in matrices]
    return None if any(c is None for c in calls) else np.array(calls, dtype=np.int64)


def _gemv(call, a, x, out):  # pragma: no cover - compiled; out = a @ x as numpy computes it
    DGEMV(call[0], TRANS, call[1], call[2], 1.0, a.ctypes, call[3], x.ctypes, 1, 0.0, out.ctypes, 1)


def _affine(calls, i, a, x, j, b, e):  # pragma: no cover - compiled; a @ x + b @ e as numpy computes it
    first, second = np.empty(a.shape[0]), np.empty(b.shape[0])
    _gemv(calls[i], a, x, first)
    _gemv(calls[j], b, e, second)
    return first + second


def _state_space_step(a, b, c, d, calls, x, e, scratch):  # pragma: no cover - compiled
    n, p = a.shape[0], c.shape[0]
    u, du, dx = np.empty(p), scratch[:p], scratch[p : p + n]
    _gemv(calls[2], c, x, u)
    _gemv(calls[3], d, e, du)
    for i in range(p):
        u[i] = u[i] + du[i]
    _gemv(calls[1], b, e, dx)
    _gemv(calls[0], a, x, scratch[p + n : p + 2 * n])
    for i in range(n):
        x[i] = scratch[p + n + i] + dx[i]
    return u


def _clip(value, low, high):  # pragma: no cover - compiled; quad_sim.kinematics.clip
    return low if value < low else (high if value > high else value)


def _velocity_step(a, b, c, d, calls, x, v_ref, v_measured, psi, limits):  # pragma: no cover - compiled
    weight, tilt, uz_low, uz_high = limits
    e = np.empty(3)
    for i in range(3):
        e[i] = v_ref[i] - v_measured[i]
    u = _affine(calls, 2, c, x, 3, d, e)
    u_x, u_y, u_wanted = u[0], u[1], u[2]
    u_z = _clip(u_wanted, uz_low, uz_high)
    # quad_sim.kinematics.attitude_from_virtual_input
    lift = u_z + weight
    if not lift > 0.0:  # the readable form raises; nothing has changed yet
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0), False, x[:0]
    cp, sp = math.cos(psi), math.sin(psi)
    theta = math.atan((u_x * cp + u_y * sp) / lift)
    phi = math.atan(math.cos(theta) / lift * (u_x * sp - u_y * cp))
    thrust = lift / (math.cos(phi) * math.cos(theta))
    limited_phi, limited_theta = _clip(phi, -tilt, tilt), _clip(theta, -tilt, tilt)
    saturated = limited_phi != phi or limited_theta != theta or u_z != u_wanted
    if saturated:
        thrust = (u_z + weight) / (math.cos(limited_phi) * math.cos(limited_theta))
        x_next = x
    else:
        x_next = _affine(calls, 0, a, x, 1, b, e)  # conditional integration (anti-windup)
    return (limited_phi, limited_theta, thrust, u_x, u_y, u_z), saturated, x_next


def _min_switching_step(gains, gain_calls, lyapunov, lyapunov_calls, integrals, state, error, dt, active, relaxed, mu):  # pragma: no cover - compiled
    vertices = lyapunov.shape[0]
    values = np.empty(vertices)
    scratch = np.empty(9)
    for k in range(vertices):  # x' P_k x = (x @ P_k) @ x, as quad_control.switching_rules.lyapunov_values
        _gemv(lyapunov_calls[k], lyapunov[k], state, scratch)
        values[k] = 0.0 + DDOT(9, scratch.ctypes, 1, state.ctypes, 1)
    best = 0
    for k in range(vertices):  # numpy's argmin: the first minimum, or the first NaN
        if values[k] != values[k]:
            best = k
            break
        if values[k] < values[best]:
            best = k
    if vertices and relaxed and active >= 0 and values[active] <= mu * values[best]:
        best = active
    deviation = np.empty(4)
    _gemv(gain_calls[best], gains[best], state, deviation)
    step = np.empty(3)
    for i in range(3):
        step[i] = dt * error[i]
    return values, best, deviation, integrals + step


_gemv = njit(cache=True)(_gemv)
_affine = njit(cache=True)(_affine)
_clip = njit(cache=True)(_clip)
if ENABLED:  # compiled (or loaded from the cache) at import, with numpy's BLAS bound
    #: ``state_space_step(a, b, c, d, calls, x, e, scratch) -> u``, x advanced in place; `calls` = :func:`calls_for`
    #: (a, b, c, d), `scratch` of p + 2 n entries.
    state_space_step = njit(_STATE_SPACE, cache=True)(_state_space_step)
    #: ``velocity_step(a, b, c, d, calls, x, v_ref, v_measured, psi, (weight, tilt, uz_low, uz_high))
    #: -> ((phi_d, theta_d, u_f, u_x, u_y, u_z), saturated, x_next)``; an empty x_next: u_z + m g <= 0 (nothing done).
    velocity_step = njit(_VELOCITY, cache=True)(_velocity_step)
    #: ``min_switching_step(gains, gain_calls, lyapunov, lyapunov_calls, integrals, x~, error, dt, active, relaxed, mu)
    #: -> (values, index, deviation, integrals_next)`` (`active` -1 before the first sample).
    min_switching_step = njit(_MIN_SWITCHING, cache=True)(_min_switching_step)
