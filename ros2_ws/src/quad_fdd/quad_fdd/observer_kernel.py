"""The observer's per-sample arithmetic, compiled with Numba (bit for bit :class:`~quad_fdd.observer.ActuatorObserver`'s numpy form).

:meth:`ActuatorObserver.correct <quad_fdd.observer.ActuatorObserver.correct>` and
:meth:`~quad_fdd.observer.ActuatorObserver.predict` are written readably with numpy and
Python floats; run per sample that costs ~10 us, of which the arithmetic is well under
one. These kernels do the same operations in the same order on the 20-entry estimate
``z = [x (12), f (4), d (4)]`` held in a float64 array:

- :func:`correct`: ``z += K (y - z[:12])`` with the yaw innovation wrapped, the gain
  product through numpy's own ``cblas_dgemv`` (:mod:`quad_sim.blas_kernel`), so the sum
  is numpy's to the last bit;
- :func:`predict`: the whole prediction in one call: the clipped command plus the input
  faults, the rotor forces as scaled speeds ``s = sign(f) sqrt(|f|)``, the RK4 integration of
  :mod:`quad_sim.rk4_kernel` (its compiled function itself), and back ``f = s |s|``, the yaw wrapped.

Numba compiles without ``fastmath`` (no reassociation, no fused multiply-adds), its float
``%`` is CPython's (``fmod`` and the same sign fix-up), and ``math.sqrt`` is correctly
rounded, so every number is the readable code's (``test_observer_kernel.py`` compares them over
long random sequences). Numba's on-disk cache checks only the stamp of the file a function
is in, not of the compiled functions it calls: :func:`predict`, which calls
:mod:`quad_sim.rk4_kernel`'s, is built as a closure over :data:`DEPENDENCY_DIGEST`, the digest of
that file, and numba keys its cache on a closure's contents too, so a change of the integration
recompiles the prediction rather than loading a stale one.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numba import njit, types
from numpy.typing import NDArray

from quad_sim import blas_kernel, rk4_kernel
from quad_sim.blas_kernel import DGEMV, TRANS

#: True when the observer runs these kernels (numpy's BLAS bound, see :mod:`quad_sim.blas_kernel`).
ENABLED = blas_kernel.AVAILABLE

#: sha256 of the source of the compiled functions the kernels call from other files (:mod:`quad_sim.rk4_kernel`).
DEPENDENCY_DIGEST = hashlib.sha256(Path(rk4_kernel.__file__).read_bytes()).hexdigest()

#: The kernels' arguments, as numpy arrays (numba types them from the signatures below).
Vector = NDArray[np.float64]
Matrix = NDArray[np.float64]
IntVector = NDArray[np.int64]

_F8 = types.float64
_VECTOR = types.Array(_F8, 1, "C")
_INPUT = types.Array(_F8, 1, "C", readonly=True)  # the measurement, only read: a read-only array is accepted too
_CORRECT = types.UniTuple(_F8, 20)(types.Array(_F8, 2, "C", readonly=True), types.Array(types.int64, 1, "C"), _VECTOR, _INPUT, _VECTOR, _VECTOR)
_PREDICT = types.boolean(_VECTOR, types.UniTuple(_F8, 4), _F8, _F8, _VECTOR, _F8, types.int64)


def _wrap(angle: float) -> float:  # pragma: no cover - compiled; quad_sim.kinematics.wrap_angle
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _clip(value: float, low: float, high: float) -> float:  # pragma: no cover - compiled; quad_sim.kinematics.clip
    return low if value < low else (high if value > high else value)


def _correct(gain: Matrix, call: IntVector, z: Vector, y: Vector, innovation: Vector, correction: Vector) -> tuple[float, ...]:  # pragma: no cover - compiled
    for i in range(12):
        innovation[i] = y[i] - z[i]
    innovation[2] = _wrap(innovation[2])
    DGEMV(call[0], TRANS, call[1], call[2], 1.0, gain.ctypes, call[3], innovation.ctypes, 1, 0.0, correction.ctypes, 1)
    for i in range(20):
        z[i] = z[i] + correction[i]
    return (z[0], z[1], z[2], z[3], z[4], z[5], z[6], z[7], z[8], z[9], z[10], z[11], z[12], z[13], z[14], z[15], z[16], z[17], z[18], z[19])


def _predictor(digest: str) -> Callable[..., bool]:
    """The prediction kernel, a closure over `digest` (:data:`DEPENDENCY_DIGEST`: part of its cache key)."""

    def _predict(
        z: Vector, command: tuple[float, ...], low: float, high: float, constants: Vector, h: float, steps: int
    ) -> bool:  # pragma: no cover - compiled
        if len(digest) == 0:  # never: the digest is read only to be part of the closure numba caches by
            return False
        u0, u1, u2, u3 = _clip(command[0], low, high), _clip(command[1], low, high), _clip(command[2], low, high), _clip(command[3], low, high)
        if not (math.isfinite(u0) and math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3)):
            return False
        x = (
            z[0],
            z[1],
            z[2],
            z[3],
            z[4],
            z[5],
            z[6],
            z[7],
            z[8],
            z[9],
            z[10],
            z[11],
            math.copysign(math.sqrt(abs(z[12])), z[12]),
            math.copysign(math.sqrt(abs(z[13])), z[13]),
            math.copysign(math.sqrt(abs(z[14])), z[14]),
            math.copysign(math.sqrt(abs(z[15])), z[15]),
        )
        ahead = rk4_kernel._integrate(constants, x, (u0 + z[16], u1 + z[17], u2 + z[18], u3 + z[19]), h, steps)
        for i in range(12):
            z[i] = ahead[i]
        z[2] = _wrap(ahead[2])
        for i in range(4):
            s = ahead[12 + i]
            z[12 + i] = s * abs(s)
        return True

    return _predict


_wrap = njit(cache=True)(_wrap)
_clip = njit(cache=True)(_clip)
if ENABLED:  # compiled (or loaded from the cache) at import, with numpy's BLAS bound
    #: ``correct(gain, call, z, y, innovation, correction) -> z (20-tuple)``; updates `z` in place
    #: (`innovation` (12,), `correction` (20,) are scratch; `call` from :func:`quad_sim.blas_kernel.gemv_call`).
    correct = njit(_CORRECT, cache=True)(_correct)
    #: ``predict(z, command, low, high, constants, h, steps) -> finite``: one sample ahead in place (the
    #: clipped `command` (4) [N] plus d, `steps` RK4 steps of `h` [s] on the model `constants` of
    #: :func:`quad_sim.rk4_kernel.model_constants`); False, `z` untouched, if a clipped force is not finite.
    predict = njit(_PREDICT, cache=True)(_predictor(DEPENDENCY_DIGEST))
