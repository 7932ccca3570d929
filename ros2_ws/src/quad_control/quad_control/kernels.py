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
  (:class:`~quad_control.min_switching.MinSwitchingInnerLoop`);
- :func:`inner_step`: one whole sample of the chapter-6 inner loop
  (:meth:`~quad_control.inner_loop.InnerLoop.step`): the trim, ILOM's filtered ``r_ref``
  or ILOC's wrapped yaw error, the switch with the re-initialisation (6.61), the
  controller's ``u = C x + D e``, ``x+ = A x + B e``, the rotor-lag compensation, the held
  commands and the clip to the rotor limits.

Every matrix product goes through numpy's own ``cblas_dgemv`` / ``cblas_ddot`` with the
arguments numpy passes (:mod:`quad_sim.blas_kernel`), so the sums are numpy's to the
last bit; the rest is IEEE arithmetic that Numba, compiling without ``fastmath``, does as
CPython does, and ``math.sin``/``cos``/``atan``/``sqrt`` call the same libm (``math.remainder``,
which Numba lacks, is libm's ``remainder`` bound by name). :func:`inner_step` and
:func:`velocity_step` write into the caller's arrays and take scalars rather than tuples:
a call's cost is mostly the unboxing of its arguments (~0.1 us an array, more for a tuple)
and the boxing of what it returns.
``test_kernels.py`` compares each kernel with the readable form over long random sequences,
and whole closed-loop flights with the kernels on and off. The kernels call no compiled
function of another file, so their on-disk cache never outlives a change of the code they run.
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
_VELOCITY = types.boolean(_MATRIX, _MATRIX, _MATRIX, _MATRIX, _CALLS, _VECTOR, _INPUT, *(_F8,) * 7, _VECTOR)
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
_INNER = types.void(
    _INPUT,
    types.Array(types.int64, 3, "C", readonly=True),
    types.int64,
    types.int64,
    types.boolean,
    _VECTOR,
    _VECTOR,
    _VECTOR,
    _INPUT,
    *(_F8,) * 9,
    types.boolean,
    types.int64,
    _F8,
    types.boolean,
    _F8,
    types.boolean,
    types.boolean,
)
#: libm's ``remainder`` by symbol name (numba has no ``math.remainder``): the exact IEEE 754 remainder, as CPython's own
#: implementation of ``math.remainder`` computes it for finite arguments.
_REMAINDER = types.ExternalFunction("remainder", _F8(_F8, _F8))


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


def _velocity_step(a, b, c, d, calls, x, limits, vx, vy, vz, mx, my, mz, psi, out):  # pragma: no cover - compiled
    weight, tilt, uz_low, uz_high = limits[0], limits[1], limits[2], limits[3]
    e = np.empty(3)
    e[0], e[1], e[2] = vx - mx, vy - my, vz - mz
    u = _affine(calls, 2, c, x, 3, d, e)
    u_x, u_y, u_wanted = u[0], u[1], u[2]
    u_z = _clip(u_wanted, uz_low, uz_high)
    # quad_sim.kinematics.attitude_from_virtual_input
    lift = u_z + weight
    if not lift > 0.0:  # the readable form raises; nothing has changed yet
        return False
    cp, sp = math.cos(psi), math.sin(psi)
    theta = math.atan((u_x * cp + u_y * sp) / lift)
    phi = math.atan(math.cos(theta) / lift * (u_x * sp - u_y * cp))
    thrust = lift / (math.cos(phi) * math.cos(theta))
    limited_phi, limited_theta = _clip(phi, -tilt, tilt), _clip(theta, -tilt, tilt)
    saturated = limited_phi != phi or limited_theta != theta or u_z != u_wanted
    if saturated:
        thrust = (u_z + weight) / (math.cos(limited_phi) * math.cos(limited_theta))
    else:
        x_next = _affine(calls, 0, a, x, 1, b, e)  # conditional integration (anti-windup)
        for i in range(x.shape[0]):
            x[i] = x_next[i]
    out[0], out[1], out[2], out[3], out[4], out[5], out[6] = limited_phi, limited_theta, thrust, u_x, u_y, u_z, saturated
    return True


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


def _trim(faulty, motor, thrust, given_m, has_o, given_o):  # pragma: no cover - compiled; quad_control.inner_loop.InnerLoop.trim
    if not faulty:
        quarter = 0.25 * thrust
        return quarter, quarter, quarter, quarter
    o = (motor + 1) % 4 + 1
    f_m = given_m if given_m > 0.0 else 0.0  # max(0.0, F): 0.0 for -0.0 and NaN too
    f_o = given_o if has_o else f_m
    f_o = f_o if f_o > 0.0 else 0.0
    if f_m + f_o > thrust:
        scale = (thrust if not 0.0 > thrust else 0.0) / (f_m + f_o)  # max(thrust, 0.0)
        f_m, f_o = f_m * scale, f_o * scale
    pair = 0.5 * (thrust - f_m - f_o)
    return (
        f_m if motor == 1 else f_o if o == 1 else pair,
        f_m if motor == 2 else f_o if o == 2 else pair,
        f_m if motor == 3 else f_o if o == 3 else pair,
        f_m if motor == 4 else f_o if o == 4 else pair,
    )


def _packed_gemv(pack, calls, k, j, x, out):  # pragma: no cover - compiled; out = (matrix j of mode k) @ x, as numpy computes it
    call = calls[k, j]
    DGEMV(call[0], TRANS, call[1], call[2], 1.0, pack[call[4] :].ctypes, call[3], x.ctypes, 1, 0.0, out.ctypes, 1)


def _inner_step(
    pack, calls, old, new, reinitialise, x, speeds, io, constants,
    roll, pitch, thrust, u_z, phi, theta, psi, r, r_ref, faulty, motor, given_m, has_o, given_o, ilom, compensated,
):  # fmt: skip  # pragma: no cover - compiled
    weight, yaw_moment, drag, heading, r_gain, lag_gain, decay, low, high = constants
    held, is_held = (io[0], io[1], io[2], io[3]), (io[4] != 0.0, io[5] != 0.0, io[6] != 0.0, io[7] != 0.0)
    io[4], io[5], io[6], io[7] = 0.0, 0.0, 0.0, 0.0  # read: the next sample holds only what it is given
    trim = _trim(faulty, motor, thrust, given_m, has_o, given_o)
    if ilom:  # quad_control.inner_loop.spin_rate_reference, filtered
        raw = 0.0
        if faulty:
            sign = -1.0 if motor == 1 or motor == 3 else 1.0
            raw = sign * (weight + u_z - 2.0 * (trim[motor - 1] + trim[(motor + 1) % 4])) * yaw_moment / drag
        r_ref += r_gain * (raw - r_ref)
        third_ref = r_ref
        third_err = third_ref - r
    else:
        third_ref = psi if faulty else heading
        if math.isinf(third_ref - psi):  # math.remainder refuses it (libm's gives NaN); nothing has changed yet
            raise ValueError("math domain error")
        third_err = _REMAINDER(third_ref - psi, 2.0 * math.pi)
    e = np.empty(3)
    e[0], e[1], e[2] = roll - phi, pitch - theta, third_err
    n = x.shape[0]
    first, second = np.empty(4), np.empty(4)
    if reinitialise:  # quad_control.switched_controller.SwitchedController.switch, eq. (6.61): x = C_new^+ (C_old x + D_old e - D_new e)
        _packed_gemv(pack, calls, old, 2, x, first)
        _packed_gemv(pack, calls, old, 3, e, second)
        for i in range(4):
            first[i] = first[i] + second[i]
        _packed_gemv(pack, calls, new, 3, e, second)
        for i in range(4):
            first[i] = first[i] - second[i]
        _packed_gemv(pack, calls, new, 4, first, x)
    # quad_control.switched_controller.SwitchedController.step: u = C x + D e, x = A x + B e
    _packed_gemv(pack, calls, new, 2, x, first)
    _packed_gemv(pack, calls, new, 3, e, second)
    deviation = np.empty(4)
    for i in range(4):
        deviation[i] = first[i] + second[i]
    ax, bx = np.empty(n), np.empty(n)
    _packed_gemv(pack, calls, new, 0, x, ax)
    _packed_gemv(pack, calls, new, 1, e, bx)
    for i in range(n):
        x[i] = ax[i] + bx[i]
    clipped = 0
    for i in range(4):
        wanted = trim[i] + deviation[i]
        if compensated:  # quad_control.inner_loop.RotorLagCompensator.command
            target = math.copysign(math.sqrt(abs(wanted)), wanted)
            s = speeds[i] + lag_gain * (target - speeds[i])
            wanted = s * abs(s)
        force = _clip(wanted, low, high)
        clipped += force != wanted
        if is_held[i]:
            force = _clip(held[i], low, high)
        io[8 + i] = force
    if compensated:
        for i in range(4):
            sent = math.copysign(math.sqrt(abs(io[8 + i])), io[8 + i])
            speeds[i] = sent + (speeds[i] - sent) * decay
    for i in range(3):
        io[12 + i] = e[i]
    for i in range(4):
        io[15 + i] = deviation[i]
    io[19], io[20], io[21] = third_ref, clipped, r_ref


_gemv = njit(cache=True)(_gemv)
_affine = njit(cache=True)(_affine)
_clip = njit(cache=True)(_clip)
_trim = njit(cache=True)(_trim)
_packed_gemv = njit(cache=True)(_packed_gemv)
if ENABLED:  # compiled (or loaded from the cache) at import, with numpy's BLAS bound
    #: ``state_space_step(a, b, c, d, calls, x, e, scratch) -> u``, x advanced in place; `calls` = :func:`calls_for`
    #: (a, b, c, d), `scratch` of p + 2 n entries.
    state_space_step = njit(_STATE_SPACE, cache=True)(_state_space_step)
    #: ``velocity_step(a, b, c, d, calls, x, (weight, tilt, uz_low, uz_high), vx_ref, vy_ref, vz_ref, vx, vy, vz, psi, out) -> done``:
    #: out = (phi_d, theta_d, u_f, u_x, u_y, u_z, saturated), x advanced in place; False: u_z + m g <= 0 (nothing done).
    velocity_step = njit(_VELOCITY, cache=True)(_velocity_step)
    #: ``min_switching_step(gains, gain_calls, lyapunov, lyapunov_calls, integrals, x~, error, dt, active, relaxed, mu)
    #: -> (values, index, deviation, integrals_next)`` (`active` -1 before the first sample).
    min_switching_step = njit(_MIN_SWITCHING, cache=True)(_min_switching_step)
    #: ``inner_step(pack, calls, old, new, reinitialise, x, speeds, io, constants, phi_d, theta_d, u_f, u_z, phi, theta, psi, r,
    #: r_ref, faulty, motor, F_m, has_opposite, F_o, ilom, compensated)``: one sample of the chapter-6 inner loop
    #: (:meth:`quad_control.inner_loop.InnerLoop._step_compiled` describes the arguments), x and the speeds advanced in place.
    inner_step = njit(_INNER, cache=True)(_inner_step)
