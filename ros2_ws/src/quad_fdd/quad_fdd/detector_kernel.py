"""The fault detector's per-sample decision logic, compiled with Numba (bit for bit :class:`~quad_fdd.detector.FaultDetector`'s readable form).

:meth:`FaultDetector.update <quad_fdd.detector.FaultDetector.update>` is written readably
with Python floats, lists and deques (seed Remarks 2 and 3, see :mod:`quad_fdd.detector`);
per sample that costs ~6 us of interpreter overhead around well under one of arithmetic.
:func:`step` does the same operations in the same order on the detector's state held in
flat arrays (:class:`KernelState`): the residual rms learning, the adaptive threshold, the
choice of the one candidate motor, the persistence timers, the recovery test (the return
fraction's CUSUM, the delivered-input estimate), Remark 3's yaw-rate rule and the decision
delay line. What was None in the readable form is a flag here (``HAS_*``).

Numba compiles without ``fastmath`` (no reassociation, no fused multiply-adds), its
``math.exp`` calls the libm CPython's does, ``math.sqrt`` is correctly rounded, and
``max``/``min`` are written out as CPython's builtins decide (the first argument unless the
second is strictly larger / smaller, whatever NaNs do); an int64 stamp difference is divided
as CPython divides ints below 2**53 ns (104 days), so every number and decision is the
readable code's (``test_detector_kernel.py`` compares them sample by sample over long random
and faulty sequences and whole flights). The kernel calls no compiled function of another
file, so its on-disk cache never outlives a change of the code it runs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numpy.typing import NDArray

#: True when :class:`~quad_fdd.detector.FaultDetector` runs this kernel (read at construction; the
#: readable form runs when it, or :data:`quad_fdd.observer_kernel.ENABLED`, is False).
ENABLED = True

NS_PER_S = 1_000_000_000
MOTORS = 4

# Float state ``f``: the configuration's numbers, then the state (per motor: 4 entries from the offset).
THRESHOLD_N, NOISE_SIGMAS, NOISE_TIME_CONSTANT_S, CLEAR_THRESHOLD_N, CLEAR_SIGMAS, CLEAR_FRACTION = 0, 1, 2, 3, 4, 5
RETURN_SIGMAS, CLEAR_EVIDENCE, ESTIMATE_TIME_CONSTANT_S, GUARD_FACTOR, YAW_FAULT_RATE, YAW_RECOVERY_DROP = 6, 7, 8, 9, 10, 11
SIGN, DT_S = 12, 13  # sign of the first fault's residual; the last sample interval [s]
DELIVERED, LEVEL, EVIDENCE, DEMAND, SIDE, VARIANCE = 14, 18, 22, 26, 30, 34  # per motor
FLOAT_SIZE = 38
# Integer state ``n``: the configuration's times [ns] and switches, then the state.
DELAY_NS, RECOVERY_DELAY_NS, WINDOW_NS, PERSISTENCE_NS, SECOND_NS, CLEAR_PERSISTENCE_NS, GUARD_NS, SETTLE_NS = 0, 1, 2, 3, 4, 5, 6, 7
YAW_RECOVERY, MAX_FAULTY = 8, 9
HAS_LAST, LAST_NS, GUARD_UNTIL_NS, YAW_HEAD, YAW_COUNT, CHANGES_HEAD, CHANGES_COUNT = 10, 11, 12, 13, 14, 15, 16
FAULTY, HAS_DELIVERED, DECIDED_NS, HAS_DEMAND, STEPPED_NS, HAS_SINCE, SINCE_NS, ARMED, SHOWN = 17, 21, 25, 29, 33, 37, 41, 45, 49  # per motor
INT_SIZE = 53

#: :func:`step`'s codes besides a published mask (0..15, bit m-1 set: motor m faulty).
STALE, FULL = -1, -2

_F8, _I8 = types.float64, types.int64
_FLOATS, _INTS = types.Array(_F8, 1, "C"), types.Array(_I8, 1, "C")
_STEP = _I8(_FLOATS, _INTS, _INTS, _FLOATS, types.Array(_I8, 2, "C"), _I8, types.UniTuple(_F8, 4), _F8, types.boolean, types.UniTuple(_F8, 4))

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


def _max(a: float, b: float) -> float:  # pragma: no cover - compiled; the builtin max(a, b)
    return b if b > a else a


def _min(a: float, b: float) -> float:  # pragma: no cover - compiled; the builtin min(a, b)
    return b if b < a else a


def _faulty_count(n: Ints) -> int:  # pragma: no cover - compiled
    return int(n[FAULTY] + n[FAULTY + 1] + n[FAULTY + 2] + n[FAULTY + 3])


def _threshold(f: Floats, i: int) -> float:  # pragma: no cover - compiled; FaultDetector.threshold(i + 1)
    return _max(f[THRESHOLD_N], f[NOISE_SIGMAS] * math.sqrt(f[VARIANCE + i]))


def _yaw_drop(n: Ints, yaw_t: Ints, yaw_v: Floats, stamp: int, yaw_rate: float) -> float:  # pragma: no cover - compiled
    cap = yaw_t.shape[0]
    start = stamp - n[WINDOW_NS]
    tail = (n[YAW_HEAD] + n[YAW_COUNT]) % cap
    yaw_t[tail], yaw_v[tail] = stamp, abs(yaw_rate)
    n[YAW_COUNT] += 1
    while n[YAW_COUNT] > 1 and yaw_t[(n[YAW_HEAD] + 1) % cap] <= start:
        n[YAW_HEAD] = (n[YAW_HEAD] + 1) % cap
        n[YAW_COUNT] -= 1
    head = n[YAW_HEAD]
    return yaw_v[head] - abs(yaw_rate) if yaw_t[head] <= start else 0.0


def _learn_noise(f: Floats, n: Ints, r: tuple[float, ...], guarded: bool) -> None:  # pragma: no cover - compiled
    if _faulty_count(n) > 0 or guarded or f[DT_S] <= 0.0:
        return
    gain = 1.0 - math.exp(-f[DT_S] / f[NOISE_TIME_CONSTANT_S])
    for i in range(MOTORS):
        d = r[i]
        if abs(d) < _threshold(f, i):
            f[VARIANCE + i] += gain * (d * d - f[VARIANCE + i])


def _candidate(f: Floats, n: Ints, r: tuple[float, ...]) -> int:  # pragma: no cover - compiled; -1: none
    count = _faulty_count(n)
    if count >= n[MAX_FAULTY]:
        return -1
    candidate, largest = -1, -1.0
    for i in range(MOTORS):
        if n[FAULTY + i]:
            continue
        if count > 0 and r[i] * f[SIGN] <= 0.0:
            continue
        if abs(r[i]) > largest:
            candidate, largest = i, abs(r[i])
    return candidate


def _held(n: Ints, i: int, now: int, condition: bool, hold_ns: int) -> bool:  # pragma: no cover - compiled
    if not condition:
        n[HAS_SINCE + i] = 0
        return False
    if not n[HAS_SINCE + i]:
        n[HAS_SINCE + i], n[SINCE_NS + i] = 1, now
    return bool(now - n[SINCE_NS + i] >= hold_ns)


def _change(f: Floats, n: Ints, changes: Ints, i: int, now: int, faulty: bool) -> None:  # pragma: no cover - compiled
    n[FAULTY + i] = 1 if faulty else 0
    due = now + (n[DELAY_NS] if faulty else n[RECOVERY_DELAY_NS])
    cap = changes.shape[0]
    if n[CHANGES_COUNT] > 0:
        last = changes[(n[CHANGES_HEAD] + n[CHANGES_COUNT] - 1) % cap, 0]
        due = last if last > due else due
    tail = (n[CHANGES_HEAD] + n[CHANGES_COUNT]) % cap
    changes[tail, 0], changes[tail, 1], changes[tail, 2] = due, i, 1 if faulty else 0
    n[CHANGES_COUNT] += 1
    n[HAS_SINCE + i] = 0
    n[ARMED + i] = 0
    f[EVIDENCE + i] = 0.0
    n[HAS_DEMAND + i] = 0
    if not faulty:
        n[HAS_DELIVERED + i] = 0
        n[GUARD_UNTIL_NS] = now + n[GUARD_NS]


def _step_healthy(f: Floats, n: Ints, changes: Ints, i: int, now: int, residual: float, guarded: bool) -> None:  # pragma: no cover - compiled
    threshold = _threshold(f, i) * (f[GUARD_FACTOR] if guarded else 1.0)
    first = _faulty_count(n) == 0
    hold_ns = n[PERSISTENCE_NS] if first else n[SECOND_NS]
    if _held(n, i, now, abs(residual) >= threshold, hold_ns):
        side = 1.0 if residual > 0.0 else -1.0
        if first:
            f[SIGN] = side
        f[SIDE + i] = side
        n[DECIDED_NS + i] = now
        f[LEVEL + i] = residual
        n[HAS_DELIVERED + i] = 0
        _change(f, n, changes, i, now, True)


def _follow(
    f: Floats, n: Ints, i: int, now: int, residual: float, has_demand: bool, demand: float, expected: float, spread: float, quiet: bool
) -> None:  # pragma: no cover - compiled
    if now - n[DECIDED_NS + i] >= n[SETTLE_NS]:
        if not quiet:
            return
        beyond = (residual - expected) * f[SIDE + i]
        if beyond <= _max(3.0 * spread * abs(expected), 0.5 * abs(expected)):
            return
    tc = f[ESTIMATE_TIME_CONSTANT_S]
    gain = 1.0 if tc <= 0.0 or f[DT_S] <= 0.0 else 1.0 - math.exp(-f[DT_S] / tc)
    f[LEVEL + i] += gain * (residual - f[LEVEL + i])
    if has_demand:
        raw = _max(0.0, demand + residual)
        if n[HAS_DELIVERED + i]:
            previous = f[DELIVERED + i]
            f[DELIVERED + i] = previous + gain * (raw - previous)
        else:
            f[DELIVERED + i] = raw
            n[HAS_DELIVERED + i] = 1


def _step_faulty(
    f: Floats, n: Ints, changes: Ints, i: int, now: int, residual: float, has_demand: bool, demand: float, spin: float, spin_drop: float
) -> None:  # pragma: no cover - compiled
    if n[YAW_RECOVERY]:
        n[ARMED + i] = 1 if (n[ARMED + i] or spin > f[YAW_FAULT_RATE]) else 0
        if _held(n, i, now, bool(n[ARMED + i]) and spin_drop > f[YAW_RECOVERY_DROP], 0):
            _change(f, n, changes, i, now, False)
        return
    if not has_demand or not n[HAS_DELIVERED + i]:
        expected = f[LEVEL + i]
    else:
        expected = f[DELIVERED + i] - demand
    if has_demand:
        if n[HAS_DEMAND + i] and abs(demand - f[DEMAND + i]) >= f[CLEAR_THRESHOLD_N]:
            n[STEPPED_NS + i] = now
        f[DEMAND + i], n[HAS_DEMAND + i] = demand, 1
    rms = math.sqrt(f[VARIANCE + i])
    informative = abs(expected) >= _max(f[CLEAR_THRESHOLD_N], f[CLEAR_SIGMAS] * rms)
    rho = 1.0 - residual / expected if informative else 0.0
    spread = _max(rms, 1e-3) / abs(expected) if informative else 1.0
    r0 = _min(0.5, _max(f[CLEAR_FRACTION], f[RETURN_SIGMAS] * spread))
    decided, stepped = n[DECIDED_NS + i], n[STEPPED_NS + i]
    quiet = now - (stepped if stepped > decided else decided) >= n[SETTLE_NS]
    if rho < r0:
        _follow(f, n, i, now, residual, has_demand, demand, expected, spread, quiet)
    f[EVIDENCE + i] = _max(0.0, f[EVIDENCE + i] + 2.0 * r0 / (spread * spread) * (rho - r0)) if (informative and quiet) else 0.0
    if _held(n, i, now, f[EVIDENCE + i] > 0.0, n[CLEAR_PERSISTENCE_NS]) and f[EVIDENCE + i] >= f[CLEAR_EVIDENCE]:
        _change(f, n, changes, i, now, False)


def _step(
    f: Floats,
    n: Ints,
    yaw_t: Ints,
    yaw_v: Floats,
    changes: Ints,
    stamp: int,
    r: tuple[float, ...],
    yaw_rate: float,
    has_commands: bool,
    commands: tuple[float, ...],
) -> int:  # pragma: no cover - compiled
    if n[YAW_COUNT] == yaw_t.shape[0] or n[CHANGES_COUNT] + MOTORS > changes.shape[0]:
        return FULL  # before any change: the caller grows the buffers and calls again
    if n[HAS_LAST]:
        if stamp <= n[LAST_NS]:
            return STALE
        f[DT_S] = (stamp - n[LAST_NS]) / NS_PER_S
    n[HAS_LAST], n[LAST_NS] = 1, stamp
    spin_drop = _yaw_drop(n, yaw_t, yaw_v, stamp, yaw_rate)
    guarded = stamp < n[GUARD_UNTIL_NS]
    _learn_noise(f, n, r, guarded)
    candidate = _candidate(f, n, r)
    for i in range(MOTORS):
        if n[FAULTY + i]:
            _step_faulty(f, n, changes, i, stamp, r[i], has_commands, commands[i], abs(yaw_rate), spin_drop)
        elif i == candidate:
            _step_healthy(f, n, changes, i, stamp, r[i], guarded)
        else:
            n[HAS_SINCE + i] = 0
    cap = changes.shape[0]
    while n[CHANGES_COUNT] > 0 and changes[n[CHANGES_HEAD], 0] <= stamp:
        head = n[CHANGES_HEAD]
        n[SHOWN + changes[head, 1]] = changes[head, 2]
        n[CHANGES_HEAD] = (head + 1) % cap
        n[CHANGES_COUNT] -= 1
    return int(n[SHOWN] + 2 * n[SHOWN + 1] + 4 * n[SHOWN + 2] + 8 * n[SHOWN + 3])


_max = njit(cache=True)(_max)
_min = njit(cache=True)(_min)
_faulty_count = njit(cache=True)(_faulty_count)
_threshold = njit(cache=True)(_threshold)
_yaw_drop = njit(cache=True)(_yaw_drop)
_learn_noise = njit(cache=True)(_learn_noise)
_candidate = njit(cache=True)(_candidate)
_held = njit(cache=True)(_held)
_change = njit(cache=True)(_change)
_step_healthy = njit(cache=True)(_step_healthy)
_follow = njit(cache=True)(_follow)
_step_faulty = njit(cache=True)(_step_faulty)
#: ``step(f, n, yaw_t, yaw_v, changes, stamp_ns, residuals, yaw_rate, has_commands, commands) -> code``: one
#: sample of :meth:`FaultDetector.update <quad_fdd.detector.FaultDetector.update>` on a :class:`KernelState`'s arrays;
#: the published mask, :data:`STALE` (nothing changed) or :data:`FULL` (nothing changed: grow the buffers).
step = njit(_STEP, cache=True)(_step)


#: The faulty motors (1..4, ascending) of each published mask.
MOTOR_SETS: tuple[tuple[int, ...], ...] = tuple(tuple(m + 1 for m in range(MOTORS) if mask >> m & 1) for mask in range(1 << MOTORS))


class KernelState:
    """A detector's state for :func:`step`: flat arrays, the configuration's numbers in front.

    Parameters
    ----------
    floats : tuple of 12 float
        threshold_n, noise_sigmas, noise_time_constant_s [s], clear_threshold_n, clear_sigmas,
        clear_fraction, return_sigmas, clear_evidence, estimate_time_constant_s [s],
        guard_factor, yaw_fault_rate, yaw_recovery_drop (:class:`~quad_fdd.detector.DetectorConfig`).
    ints : tuple of 10 int
        The delays and times [ns] decision, recovery, yaw window, persistence, second
        persistence, clear persistence, guard, settle; the yaw-rate recovery switch (0/1),
        max_faulty_motors.
    noise_rms_n : float
        Initial residual rms [N].
    """

    def __init__(self, floats: tuple[float, ...], ints: tuple[int, ...], noise_rms_n: float) -> None:
        if len(floats) != SIGN or len(ints) != HAS_LAST:
            raise ValueError(f"KernelState: expected {SIGN} numbers and {HAS_LAST} integers, got {len(floats)} and {len(ints)}")
        self.f = np.zeros(FLOAT_SIZE)
        self.f[:SIGN] = floats
        self.f[VARIANCE : VARIANCE + MOTORS] = noise_rms_n**2  # the readable form's cfg.noise_rms_n**2
        self.n = np.zeros(INT_SIZE, dtype=np.int64)
        self.n[:HAS_LAST] = ints
        self.n[GUARD_UNTIL_NS] = -1
        self.yaw_t, self.yaw_v = np.zeros(64, dtype=np.int64), np.zeros(64)  # ring buffers, grown as needed
        self.changes = np.zeros((16, 3), dtype=np.int64)  # (due [ns], motor index, faulty) ring

    def grow(self) -> None:
        """Double whichever ring buffer :func:`step` found full (its entries kept in order, from index 0)."""
        n = self.n
        if n[YAW_COUNT] == len(self.yaw_t):
            order = (n[YAW_HEAD] + np.arange(n[YAW_COUNT])) % len(self.yaw_t)
            self.yaw_t = np.concatenate([self.yaw_t[order], np.zeros(len(order), dtype=np.int64)])
            self.yaw_v = np.concatenate([self.yaw_v[order], np.zeros(len(order))])
            n[YAW_HEAD] = 0
        if n[CHANGES_COUNT] + MOTORS > len(self.changes):
            order = (n[CHANGES_HEAD] + np.arange(n[CHANGES_COUNT])) % len(self.changes)
            self.changes = np.concatenate([self.changes[order], np.zeros((2 * len(self.changes) - len(order), 3), dtype=np.int64)])
            n[CHANGES_HEAD] = 0

    def update(self, stamp_ns: int, residuals: tuple[float, ...], yaw_rate: float, commands: tuple[float, ...] | None) -> int:
        """One sample (see :func:`step`): the published mask, or :data:`STALE`."""
        has, demands = (False, residuals) if commands is None else (True, commands)  # the kernel's demands are read only if `has`
        code: int = step(self.f, self.n, self.yaw_t, self.yaw_v, self.changes, stamp_ns, residuals, yaw_rate, has, demands)
        while code == FULL:
            self.grow()
            code = step(self.f, self.n, self.yaw_t, self.yaw_v, self.changes, stamp_ns, residuals, yaw_rate, has, demands)
        return code

    def variances(self) -> list[float]:
        """Residual mean square [N^2] per motor over the healthy samples."""
        values: list[float] = self.f[VARIANCE : VARIANCE + MOTORS].tolist()
        return values

    def delivered(self) -> tuple[float | None, ...]:
        """Estimated input [N] each faulty motor delivers (None: healthy, or none estimated)."""
        f, n = self.f, self.n
        return tuple(float(f[DELIVERED + i]) if n[FAULTY + i] and n[HAS_DELIVERED + i] else None for i in range(MOTORS))

    def last_ns(self) -> int | None:
        """Stamp of the last sample taken [ns] (None before the first)."""
        return int(self.n[LAST_NS]) if self.n[HAS_LAST] else None
