"""The ``Odometry`` round trip of a 12-state, compiled with Numba (bit for bit :mod:`quad_msgs_py.conversions`).

A sensor reading or a ground-truth state crosses the graph as an ``Odometry``: the
simulator encodes it (:func:`~quad_msgs_py.conversions.odometry_fields`: position, the
quaternion of the Euler angles, the velocity rotated into the body frame) and every node
decodes it (:func:`~quad_msgs_py.conversions.state_from_odometry_fields`: the unit-norm
check, the Euler angles of the quaternion, the velocity rotated back). The harness
applies that round trip three times per sample (the controller's and detector's
reading, then truth and reading for the flight log); in Python each costs ~10 us, here
well under one.

:func:`round_trip` does the readable functions' operations in their order: the same
products summed left to right, ``math.sin``/``cos``/``atan2``/``asin`` from the same libm
(Numba compiles without ``fastmath``), ``min``/``max`` with Python's semantics, the same
norm test. A state the readable code would refuse (a non-finite entry, a quaternion off
the unit sphere) or that leaves anything non-finite is reported, not converted: the
caller then runs the readable code, which raises its own error. ``test_compiled_golden.py``
checks the kernel against the readable round trip over random states.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

_F8 = types.float64
_ROW = types.Array(_F8, 1, "C")
_ROWS = types.Array(_F8, 2, "C")
# the states, only read: a caller's read-only array is accepted too
_STATE, _STATES = types.Array(_F8, 1, "C", readonly=True), types.Array(_F8, 2, "C", readonly=True)


@njit(cache=True)
def _rotation(phi, theta, psi):  # pragma: no cover - compiled; quad_msgs_py.conversions._rotation
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return (
        ct * cp,
        cp * st * sf - cf * sp,
        cf * cp * st + sf * sp,
        ct * sp,
        st * sf * sp + cf * cp,
        cf * st * sp - cp * sf,
        -st,
        ct * sf,
        ct * cf,
    )


@njit(cache=True)
def _one(s, out):  # pragma: no cover - compiled
    """Round trip of the 12-state `s` into `out`; False (out undefined) where the readable code would not return."""
    for i in range(12):
        if not math.isfinite(s[i]):
            return False
    phi, theta, psi, p, q, r, x, y, z, vx, vy, vz = s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11]
    # odometry_fields: R^T v, then euler_to_quaternion
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation(phi, theta, psi)
    bx, by, bz = r00 * vx + r10 * vy + r20 * vz, r01 * vx + r11 * vy + r21 * vz, r02 * vx + r12 * vy + r22 * vz
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    ox = sf * ct * cp - cf * st * sp
    oy = cf * st * cp + sf * ct * sp
    oz = cf * ct * sp - sf * st * cp
    ow = cf * ct * cp + sf * st * sp
    # state_from_odometry_fields: the norm check, quaternion_to_euler, R v_body
    norm = math.sqrt(ox * ox + oy * oy + oz * oz + ow * ow)
    if not (abs(norm - 1.0) < 1e-6):
        return False
    phi = math.atan2(2.0 * (ow * ox + oy * oz), 1.0 - 2.0 * (ox * ox + oy * oy))
    sine = 2.0 * (ow * oy - oz * ox)
    sine = sine if sine < 1.0 else 1.0  # min(1.0, sine)
    sine = sine if sine > -1.0 else -1.0  # max(-1.0, ...)
    theta = math.asin(sine)
    psi = math.atan2(2.0 * (ow * oz + ox * oy), 1.0 - 2.0 * (oy * oy + oz * oz))
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation(phi, theta, psi)
    out[0], out[1], out[2], out[3], out[4], out[5] = phi, theta, psi, p, q, r
    out[6], out[7], out[8] = x, y, z
    out[9], out[10], out[11] = r00 * bx + r01 * by + r02 * bz, r10 * bx + r11 * by + r12 * bz, r20 * bx + r21 * by + r22 * bz
    for i in range(12):
        if not math.isfinite(out[i]):
            return False
    return True


@njit(types.boolean(_STATE, _ROW), cache=True)
def round_trip(state, out):  # pragma: no cover - compiled
    """``out`` (12,) = the 12-state `state` (12,) as a node decodes it; False: run the readable code (it raises)."""
    return _one(state, out)


@njit(types.int64(_STATES, _ROWS), cache=True)
def round_trips(states, out):  # pragma: no cover - compiled
    """Row by row :func:`round_trip` of `states` (N, 12) into `out`; the first row that fails, or -1."""
    for k in range(states.shape[0]):
        if not _one(states[k], out[k]):
            return k
    return -1


def wire_states(states: np.ndarray, fallback) -> np.ndarray:
    """:func:`round_trips` of `states` (N, 12), with ``fallback(row)`` (the readable round trip) from the first row that fails."""
    states = np.ascontiguousarray(states, dtype=float).reshape(-1, 12)
    out = np.empty_like(states)
    failed = round_trips(states, out)
    if failed >= 0:
        out[failed:] = [fallback(row) for row in states[failed:]]
    return out
