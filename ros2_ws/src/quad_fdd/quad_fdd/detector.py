"""Fault decisions from the observer's residuals (seed Remark 2) and the yaw-rate rule (Remark 3).

Per motor, a two-state machine with hysteresis:

- HEALTHY -> FAULTY when |residual| >= ``threshold_n`` continuously for
  ``persistence_s`` (Remark 2: "greater than a set threshold for longer than
  some minimum time");
- FAULTY -> HEALTHY when |residual| < ``clear_threshold_n`` for ``clear_persistence_s``,
  or, with ``recovery = "yaw_rate"``, by Remark 3's rule.

Remark 3 (loss of a motor): the vehicle spins near r_eq when a motor is lost,
so |r| > J_th1 marks the fault and a drop of |r| by more than J_th2 within t_d
marks the motor's return. Here the onset is detected by the residual (faster:
the spin takes I_zz / k_r ~ 0.15 s to build) and |r| > J_th1 arms the recovery rule. The rule is read directionally — the *magnitude* of
the yaw rate must fall — because the spin-up at the fault onset is itself a
large change of r and must not count as a recovery. Residual-based recovery
cannot see a lost motor come back while the faulty-mode controller commands it
to zero; the yaw rule can.

The published decision lags the decision machines by ``decision_delay_s`` for a
motor declared faulty and by ``recovery_delay_s`` (default: the same) for a motor
declared healthy again, each beyond its persistence time, through a delay line:
the seed's detection delay T_D is the latency of the whole detector, and a lost
motor's return takes the residual longer to show than its loss (the rotor has to
spin up and the estimate to follow), so one delay cannot put both near T_D. The
changes are published in the order they were decided; a fault shorter than the
difference of the two delays is not published at all.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

from quad_sim.faults import MOTOR_COUNT

NS_PER_S = 1_000_000_000


class Recovery(Enum):
    """How a faulty motor is declared healthy again."""

    RESIDUAL = "residual"
    YAW_RATE = "yaw_rate"


@dataclass(frozen=True)
class DetectorConfig:
    """Decision thresholds and times.

    Parameters
    ----------
    threshold_n : float
        |residual| [N] that counts as faulty.
    persistence_s : float
        How long it must hold [s].
    clear_threshold_n : float
        |residual| [N] below which a faulty motor counts as recovered (<= threshold_n).
    clear_persistence_s : float
        How long that must hold [s].
    latch_settle_s : float
        How long after a motor is declared faulty [s] the input it delivers (demand +
        residual, what its demand is compared with before a small residual counts as a
        recovery) keeps being re-estimated, on the samples whose |residual| is still
        >= ``threshold_n``. At the decision the residual is still converging (a lost
        rotor spins down over ~0.2 s); the estimate is taken once it has settled.
    decision_delay_s : float
        Extra latency of a published fault [s] (healthy -> faulty); with the
        detection latency of the residual it makes the seed's T_D.
    recovery_delay_s : float or None
        Extra latency of a published recovery [s] (faulty -> healthy); None: as
        `decision_delay_s`.
    recovery : Recovery
        Residual-based or Remark 3's yaw-rate rule.
    yaw_fault_rate : float
        J_th1 [rad/s]: |r| above it confirms the lost motor's spin; only then is the
        yaw-rate recovery rule armed (yaw-rate recovery only).
    yaw_recovery_drop : float
        J_th2 [rad/s]: fall of |r| within `yaw_window_s` that marks recovery.
    yaw_window_s : float
        t_d [s] of Remark 3.
    max_faulty_motors : int
        How many motors may be declared faulty at once (1..4); 1 is the seed's
        single-fault assumption and gives the cleanest isolation.
    """

    threshold_n: float = 0.2
    persistence_s: float = 0.02
    clear_threshold_n: float = 0.1
    clear_persistence_s: float = 0.05
    latch_settle_s: float = 0.25
    decision_delay_s: float = 0.0
    recovery_delay_s: float | None = None
    recovery: Recovery = Recovery.RESIDUAL
    yaw_fault_rate: float = 1.5
    yaw_recovery_drop: float = 0.5
    yaw_window_s: float = 0.1
    max_faulty_motors: int = 1

    def __post_init__(self) -> None:
        for name in ("threshold_n", "clear_threshold_n", "yaw_fault_rate", "yaw_recovery_drop", "yaw_window_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"DetectorConfig.{name} = {value!r}: expected a finite value > 0")
        for name in ("persistence_s", "clear_persistence_s", "latch_settle_s", "decision_delay_s", "recovery_delay_s"):
            value = getattr(self, name)
            if name == "recovery_delay_s" and value is None:
                continue
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"DetectorConfig.{name} = {value!r}: expected a finite time >= 0 s")
        if self.clear_threshold_n > self.threshold_n:
            raise ValueError(
                f"DetectorConfig: clear_threshold_n = {self.clear_threshold_n} must not exceed threshold_n = {self.threshold_n} (hysteresis)"
            )
        if self.max_faulty_motors not in (1, 2, 3, 4):
            raise ValueError(f"DetectorConfig.max_faulty_motors = {self.max_faulty_motors!r}: expected 1..4")
        if not isinstance(self.recovery, Recovery):
            raise ValueError(f"DetectorConfig.recovery = {self.recovery!r}: expected a Recovery")


class Decision(NamedTuple):
    """The detector's verdict at one sample (a named tuple: one per sample, it costs half a frozen dataclass).

    Attributes
    ----------
    stamp_ns : int
        Time of the sample the verdict is published at [ns].
    faulty_motors : tuple of int
        Motors (1..4) currently declared faulty, ascending.
    """

    stamp_ns: int
    faulty_motors: tuple[int, ...]

    @property
    def healthy(self) -> bool:
        """True when no motor is declared faulty."""
        return not self.faulty_motors


class FaultDetector:
    """Runs the per-motor decision machines; call :meth:`update` once per sample, in time order.

    `config` is read once, here: its times are turned into integer nanoseconds.
    """

    def __init__(self, config: DetectorConfig | None = None) -> None:
        self.config = cfg = config or DetectorConfig()
        self._faulty = [False] * MOTOR_COUNT
        self._faulty_motors: tuple[int, ...] = ()  # the motors of _faulty, ascending (kept with it)
        self._latched: list[float | None] = [None] * MOTOR_COUNT  # input [N] the motor delivers while faulty (settled estimate)
        self._latched_until: list[int] = [0] * MOTOR_COUNT  # ns up to which the latched input is still re-estimated
        self._since: list[int | None] = [None] * MOTOR_COUNT  # ns when the current transition condition began
        self._armed = [False] * MOTOR_COUNT  # yaw-rate recovery: |r| has exceeded J_th1 in this fault
        self._yaw_history: deque[tuple[int, float]] = deque()
        # Decided changes waiting for their delay: (due [ns], motor index, faulty), due times non-decreasing.
        self._changes: deque[tuple[int, int, bool]] = deque()
        self._shown = [False] * MOTOR_COUNT  # the published verdict per motor
        self._shown_motors: tuple[int, ...] = ()
        self._last_ns: int | None = None
        self._delay_ns = round(cfg.decision_delay_s * NS_PER_S)
        self._recovery_delay_ns = self._delay_ns if cfg.recovery_delay_s is None else round(cfg.recovery_delay_s * NS_PER_S)
        self._window_ns = round(cfg.yaw_window_s * NS_PER_S)
        self._persistence_ns = round(cfg.persistence_s * NS_PER_S)
        self._clear_persistence_ns = round(cfg.clear_persistence_s * NS_PER_S)
        self._latch_settle_ns = round(cfg.latch_settle_s * NS_PER_S)
        self._yaw_recovery = cfg.recovery is Recovery.YAW_RATE

    def update(self, stamp_ns: int, residuals: Sequence[float], yaw_rate: float, commands: Sequence[float] | None = None) -> Decision:
        """Feed one sample: residuals d_1..d_4 [N] and the measured yaw rate r [rad/s].

        `commands` are the rotor demands f1..f4 [N] the residuals are relative to
        (the last ones the observer predicted with). With them, a motor declared
        faulty is cleared by the residual rule only while its demand is
        *informative*: at least ``threshold_n`` away from the input it was delivering
        when declared faulty (demand + residual, re-estimated over ``latch_settle_s``
        while the residual stays evident). A motor stuck at F and demanded
        about F shows a zero residual whether it works or not (seed ILOC: the faulty
        controller leaves a stuck motor near its trim), so a small residual alone is
        no evidence of recovery and the fault is held. Without `commands` every small
        residual counts.

        Returns the decision to publish at `stamp_ns` (changes delayed by
        ``decision_delay_s`` / ``recovery_delay_s``).
        """
        if len(residuals) != MOTOR_COUNT or (commands is not None and len(commands) != MOTOR_COUNT):
            raise ValueError(f"FaultDetector.update: expected {MOTOR_COUNT} residuals and commands, got {len(residuals)} and {None if commands is None else len(commands)}")
        if self._last_ns is not None and stamp_ns <= self._last_ns:
            raise ValueError(f"FaultDetector.update: stamp {stamp_ns} ns is not after the previous one {self._last_ns} ns")
        self._last_ns = stamp_ns
        spin_drop = self._yaw_drop(stamp_ns, yaw_rate)
        values = tuple(map(float, residuals))
        faulty = self._faulty
        # Single-fault isolation: while the estimates settle, a fault on M1 also shows
        # (with the opposite sign, smaller) on M3, since the pitch torque first reveals
        # only f3 - f1. Only the largest healthy residual (the first of equals) may start
        # a detection, and only while fewer than max_faulty_motors are faulty.
        candidate = None
        if len(self._faulty_motors) < self.config.max_faulty_motors:
            largest = 0.0
            for i in range(MOTOR_COUNT):
                if not faulty[i] and (candidate is None or abs(values[i]) > largest):
                    candidate, largest = i, abs(values[i])
        for i in range(MOTOR_COUNT):
            if faulty[i] or i == candidate:
                demand = None if commands is None else float(commands[i])
                self._step_motor(i, stamp_ns, values[i], demand, abs(yaw_rate), spin_drop)
            else:
                self._since[i] = None
        changes = self._changes
        if changes and changes[0][0] <= stamp_ns:
            while changes and changes[0][0] <= stamp_ns:
                _, i, faulty_now = changes.popleft()
                self._shown[i] = faulty_now
            self._shown_motors = tuple(m + 1 for m, f in enumerate(self._shown) if f)
        return Decision(stamp_ns, self._shown_motors)

    def _yaw_drop(self, stamp_ns: int, yaw_rate: float) -> float:
        """Fall of |r| over the last yaw_window_s [rad/s] (positive when the spin slows)."""
        history = self._yaw_history
        start_ns = stamp_ns - self._window_ns
        history.append((stamp_ns, abs(yaw_rate)))
        while len(history) > 1 and history[1][0] <= start_ns:
            history.popleft()
        oldest_ns, oldest = history[0]
        return oldest - abs(yaw_rate) if oldest_ns <= start_ns else 0.0

    def _step_motor(self, i: int, now_ns: int, residual: float, demand: float | None, spin: float, spin_drop: float) -> None:
        cfg = self.config
        magnitude = abs(residual)
        if not self._faulty[i]:
            condition, hold_ns = magnitude >= cfg.threshold_n, self._persistence_ns
        elif self._yaw_recovery:
            self._armed[i] = self._armed[i] or spin > cfg.yaw_fault_rate
            condition, hold_ns = self._armed[i] and spin_drop > cfg.yaw_recovery_drop, 0
        else:
            latched = self._latched[i]
            if demand is not None and now_ns <= self._latched_until[i] and magnitude >= cfg.threshold_n:
                latched = self._latched[i] = demand + residual  # still settling; only while the fault is evident
            informative = demand is None or latched is None or abs(demand - latched) >= cfg.threshold_n
            condition, hold_ns = magnitude < cfg.clear_threshold_n and informative, self._clear_persistence_ns
        if not condition:
            self._since[i] = None
            return
        if self._since[i] is None:
            self._since[i] = now_ns
        if now_ns - self._since[i] >= hold_ns:
            self._faulty[i] = not self._faulty[i]
            self._faulty_motors = tuple(m + 1 for m, f in enumerate(self._faulty) if f)
            due_ns = now_ns + (self._delay_ns if self._faulty[i] else self._recovery_delay_ns)
            if self._changes:
                due_ns = max(due_ns, self._changes[-1][0])  # in the order decided
            self._changes.append((due_ns, i, self._faulty[i]))
            self._since[i] = None
            self._armed[i] = False
            self._latched[i] = demand + residual if self._faulty[i] and demand is not None else None
            self._latched_until[i] = now_ns + self._latch_settle_ns
