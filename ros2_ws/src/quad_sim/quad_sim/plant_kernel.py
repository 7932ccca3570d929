"""The simulator's per-period path, compiled: a span of a plant step (clip, fault inputs, RK4, yaw wrap, loss check, forces), the sensor reading.

:meth:`quad_sim.dynamics.Plant.step` spends a control period (four RK4 sub-steps at
1 kHz) in one call of :func:`advance` per span of sub-steps over which the motor
conditions hold (one span per period but where a fault changes). In Python the
clip and fault inputs (:func:`~quad_sim.dynamics.effective_inputs`), the list and
tuple conversions around :func:`quad_sim.rk4_kernel.make_rk4_integrator`'s kernel,
the yaw wrap and the loss check cost ~5 us per period, twice the integration
itself; here they cost a fraction of a microsecond.

The arithmetic is the readable code's, operation for operation: ``effectiveness *
clip(u, f_min, f_max) + stuck_force`` with :func:`~quad_sim.kinematics.clip`'s
comparisons, the same compiled RK4 (:func:`quad_sim.rk4_kernel._integrate`), the yaw
wrapped as :func:`~quad_sim.kinematics.wrap_angle` does (Numba's float ``%`` has
Python's semantics, the sign of the divisor), the finiteness of the left-to-right sum
of the 16 states as ``sum`` takes it, and the delivered forces ``s |s|`` of
:func:`~quad_sim.dynamics.forces_from_speeds`. Numba compiles without ``fastmath``
(no reassociation, no fused multiply-adds), so the state is the same bit for bit
(``test_plant_kernel.py``; ``test_compiled_golden.py`` flies whole flights both ways).

:func:`noisy_reading` is :meth:`quad_sim.sensors.SensorModel.measure`'s last step, the
true state plus the drawn noise with the yaw wrapped (~1 us of numpy calls per sample).

:data:`ENABLED` (read by each :class:`~quad_sim.dynamics.Plant` and
:class:`~quad_sim.sensors.SensorModel` at construction) switches the kernels off: they
then run the readable path, the golden tests' reference.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numpy.typing import NDArray

from quad_sim.rk4_kernel import _integrate

#: Build new plants on the kernel (True) or on the readable Python path (False; the golden tests' reference).
ENABLED = True
#: Length of the buffer :func:`advance` reads and writes: the 16-state (12 states, 4 scaled rotor speeds), then the 4 delivered forces [N].
BUFFER_SIZE = 20
#: :func:`advance`'s verdicts.
OK, LOST = 0, 1

_THETA_LIMIT = math.radians(89.0)  # quad_sim.dynamics._THETA_LIMIT, the same float
_PI, _TWO_PI = math.pi, 2.0 * math.pi
_F8 = types.float64
_QUAD = types.UniTuple(_F8, 4)
_BUFFER = types.Array(_F8, 1, "C")
_STATE = types.Array(_F8, 1, "A", readonly=True)  # only read: any 12-vector of float64 (a caller's view, a read-only array)
_SIGNATURE = types.int64(_BUFFER, _BUFFER, _QUAD, _QUAD, _QUAD, _F8, _F8, _F8, types.int64, types.boolean, _BUFFER)


@njit(cache=True)
def _clip(value: float, low: float, high: float) -> float:  # pragma: no cover - compiled; quad_sim.kinematics.clip
    return low if value < low else (high if value > high else value)


@njit(_SIGNATURE, cache=True)
def advance(
    c: NDArray[np.float64],
    x: NDArray[np.float64],
    u: tuple[float, ...],
    effectiveness: tuple[float, ...],
    stuck: tuple[float, ...],
    low: float,
    high: float,
    h: float,
    steps: int,
    finish: bool,
    out: NDArray[np.float64],
) -> int:  # pragma: no cover - compiled
    """`steps` RK4 steps of size `h` [s] from ``x[:16]`` into ``out[:16]`` (`x` may be `out`).

    `c` are :func:`quad_sim.rk4_kernel.model_constants`, `u` the validated command [N],
    `effectiveness` and `stuck` the motors' conditions over the span, `low`/`high` the
    thrust limits [N]. With `finish` (the step's last span): the yaw wrapped to
    [-pi, pi), the delivered forces into ``out[16:20]`` [N], and the verdict, :data:`LOST`
    when the state is not finite, |theta| >= 89 deg or the vehicle is inverted, else
    :data:`OK` (always OK without `finish`).
    """
    u_eff = (
        effectiveness[0] * _clip(u[0], low, high) + stuck[0],
        effectiveness[1] * _clip(u[1], low, high) + stuck[1],
        effectiveness[2] * _clip(u[2], low, high) + stuck[2],
        effectiveness[3] * _clip(u[3], low, high) + stuck[3],
    )
    x16 = (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12], x[13], x[14], x[15])
    y = _integrate(c, x16, u_eff, h, steps)
    for i in range(16):
        out[i] = y[i]
    if not finish:
        return OK
    out[2] = (y[2] + _PI) % _TWO_PI - _PI
    total = 0.0
    for i in range(16):
        total += out[i]
    for i in range(12, 16):
        out[i + 4] = out[i] * abs(out[i])
    if not math.isfinite(total) or abs(out[1]) >= _THETA_LIMIT or math.cos(out[0]) * math.cos(out[1]) <= 0.0:
        return LOST
    return OK


@njit(types.void(_STATE, _BUFFER), cache=True)
def noisy_reading(state: NDArray[np.float64], noise: NDArray[np.float64]) -> None:  # pragma: no cover - compiled
    """``noise`` (12,) = `state` (12,) + ``noise``, its yaw then wrapped to [-pi, pi) (:func:`~quad_sim.kinematics.wrap_angle`)."""
    for i in range(12):
        noise[i] = state[i] + noise[i]
    noise[2] = (noise[2] + _PI) % _TWO_PI - _PI
