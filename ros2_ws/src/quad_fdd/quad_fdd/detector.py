"""Fault decisions from the observer's residuals (seed Remark 2) and the yaw-rate rule (Remark 3).

The residual of motor i is d_i [N], the input it delivers minus its command
(:mod:`quad_fdd.observer`). Per motor, a two-state machine with hysteresis:

- HEALTHY -> FAULTY when |d_i| >= the detection threshold continuously for
  ``persistence_s`` (Remark 2: "greater than a set threshold for longer than some
  minimum time"). The threshold adapts to the noise: ``max(threshold_n,
  noise_sigmas * rms_i)``, rms_i the residual's root mean square over the healthy
  samples (an exponential average over ``noise_time_constant_s``, from
  ``noise_rms_n``), so the sensors' noise can be larger than the observer was
  designed for without false alarms (but a fault whose residual grows slowly from 0,
  a motor stuck at its hover trim while the demand drifts away from it, is learned as
  noise with it and may go undetected: the shipped ILOC scenarios fly the seed's
  ideal detector with T_D); for ``guard_s`` after a recovery it is
  ``guard_factor`` times higher (the switch back to the healthy controller and the
  spin-down after a lost motor are the largest unmodelled transients, the more so
  with a measurement delay).
- FAULTY -> HEALTHY by a sequential test between two hypotheses: still faulty, the
  motor delivering what it delivered while the fault was evident (``delivered_i``, so
  d_i ~ e_i = delivered_i - demand_i), or back (d_i moving to 0). Its statistic is the
  return fraction ``rho_i = 1 - d_i / e_i`` (0 still faulty, 1 working), whose noise is
  rms_i / |e_i|; a CUSUM of the log-likelihood ratio for a return past
  ``clear_fraction`` reaches ``clear_evidence`` after a sample or two at the seed's noise
  and after several at three times it (a returning rotor spins up from rest: its force
  rises as (1 - e^(-t/tau))^2, so the residual takes ~0.1 s to come half way back; the
  test decides as soon as the noise allows, not at a fixed fraction). While rho_i is
  below ``clear_fraction`` the estimate ``delivered_i`` follows the residual (low-passed;
  after ``settle_s`` only as the fault grows clearly worse, and not for ``settle_s`` after a
  step of the demand, while the residual lags it). The two hypotheses must be told
  apart: ``|e_i| >= max(clear_threshold_n, clear_sigmas * rms_i)`` (the demand away from
  what the motor delivers). A motor stuck at F and demanded about F shows
  d ~ 0 whether it works or not (seed ILOC: the faulty controller leaves a stuck
  motor near its trim), so then the fault is held. A faulty-mode controller that
  commands a faulty motor a margin away from what it delivers (the probe of
  :mod:`quad_control.flight_controller`) makes every return visible. Or, with
  ``recovery = "yaw_rate"``, by Remark 3's rule.

Remark 3 (loss of a motor): the vehicle spins near r_eq when a motor is lost, so
|r| > J_th1 marks the fault and a drop of |r| by more than J_th2 within t_d marks
the motor's return. Here the onset is detected by the residual (faster: the spin
takes I_zz / k_r ~ 0.15 s to build) and |r| > J_th1 arms the recovery rule. The
rule is read directionally — the *magnitude* of the yaw rate must fall — because
the spin-up at the fault onset is itself a large change of r and must not count as
a recovery. It needs no probe, but it is slow: the spin decays with I_zz / k_r.

Isolation: while the estimates settle, a fault on M1 also shows (with the opposite
sign, smaller) on M3, since the pitch torque first reveals only f3 - f1. Only the
largest residual of the healthy motors (the first of equals) may start a
detection; with a motor already faulty, a second one only with a residual of the
same sign as the first's fault (two lost motors, or a lost and a weakened one),
held for ``second_persistence_s``, and up to ``max_faulty_motors``.

The published decision lags the decision machines by ``decision_delay_s`` for a
motor declared faulty and by ``recovery_delay_s`` (default: the same) for a motor
declared healthy again, each beyond its persistence time, through a delay line.
The changes are published in the order they were decided; a fault shorter than
the difference of the two delays is not published at all.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

from quad_fdd import detector_kernel, observer_kernel
from quad_fdd.detector_kernel import MOTOR_SETS, STALE, KernelState
from quad_sim.faults import MOTOR_COUNT

NS_PER_S = 1_000_000_000


class Recovery(Enum):
    """How a faulty motor is declared healthy again."""

    RESIDUAL = "residual"
    YAW_RATE = "yaw_rate"


#: Valid range of each :class:`DetectorConfig` number (inclusive), also the ROS parameters' ranges.
CONFIG_RANGES = {
    "threshold_n": (1e-3, 5.0),
    "noise_sigmas": (0.0, 20.0),
    "noise_rms_n": (0.0, 1.0),
    "noise_time_constant_s": (1e-3, 1000.0),
    "persistence_s": (0.0, 5.0),
    "second_persistence_s": (0.0, 5.0),
    "clear_threshold_n": (1e-3, 5.0),
    "clear_sigmas": (0.0, 20.0),
    "clear_fraction": (0.01, 0.95),
    "return_sigmas": (0.0, 50.0),
    "clear_evidence": (0.0, 1e6),
    "settle_s": (0.0, 10.0),
    "clear_persistence_s": (0.0, 5.0),
    "estimate_time_constant_s": (0.0, 10.0),
    "guard_s": (0.0, 10.0),
    "guard_factor": (1.0, 10.0),
    "decision_delay_s": (0.0, 10.0),
    "recovery_delay_s": (0.0, 10.0),
    "yaw_fault_rate": (1e-3, 100.0),
    "yaw_recovery_drop": (1e-3, 100.0),
    "yaw_window_s": (1e-3, 10.0),
}


@dataclass(frozen=True)
class DetectorConfig:
    """Decision thresholds and times (ranges: :data:`CONFIG_RANGES`).

    Parameters
    ----------
    threshold_n : float
        Least |residual| [N] that counts as faulty.
    noise_sigmas : float
        The detection threshold is at least this many residual rms (0: the fixed ``threshold_n``).
    noise_rms_n : float
        Residual rms [N] assumed before any is measured (the seed's sensor noise gives ~0.033 N).
    noise_time_constant_s : float
        Time constant [s] of the residual rms average over the healthy samples.
    persistence_s : float
        How long the threshold must be exceeded [s].
    second_persistence_s : float
        The same for a second faulty motor [s]: longer, since the faulty-mode controller's
        first commands step the healthy motors' demands by up to ~2 N, whose residuals then
        show a transient of the first fault's sign for ~0.07 s (a motor stuck at 0.5 m g / 4).
    clear_threshold_n : float
        Least return [N] that can show a recovery (<= threshold_n): a faulty motor whose
        expected residual e (still faulty) is smaller than this over ``1 - clear_fraction``
        is held faulty (no evidence either way).
    clear_sigmas : float
        The same in residual rms (the larger of the two counts).
    clear_fraction : float
        Least return fraction r0: the recovery evidence grows while the residual has come
        back from e towards 0 by more than r0 (``rho = 1 - d / e > r0``), shrinks below.
    return_sigmas : float
        r0 is at least this many times the noise of rho (rms / |e|): a large expected
        residual (a large probe) is seen returning early, a small one only once clear.
    clear_evidence : float
        Evidence h (a log-likelihood ratio) at which a faulty motor is declared working: the
        CUSUM ``S = max(0, S + (2 r0 / s^2) (rho - r0))``, s = rms / |e| the noise of rho, so a
        noisier residual needs more samples past r0, a quiet one hardly any.
    clear_persistence_s : float
        Least time [s] the evidence must have been growing, on top.
    estimate_time_constant_s : float
        Low-pass [s] of the delivered-input estimate of a faulty motor (0: the latest sample).
    settle_s : float
        For this long after its decision [s] the estimate follows the residual either way (it
        is still converging); afterwards only as the fault grows clearly worse: a motor coming
        back must not drag its own "still faulty" hypothesis with it. No recovery evidence is
        gathered for this long after the decision, nor after a step of its demand by
        ``clear_threshold_n`` or more (the residual of a motor that does not follow its demand
        steps with it, and the observer takes ~0.1 s to follow); after such a step (past the
        first ``settle_s``) the estimate holds still for as long (demand + lagging residual is
        off by the step: followed, it let a motor stuck at hover pass for recovered).
    guard_s : float
        How long after a recovery [s] the detection thresholds are raised.
    guard_factor : float
        By how much (>= 1). With a 20 ms measurement delay the de-spin after a lost motor's
        return gives residuals past twice the threshold on every motor; each false alarm then
        flies another motor's faulty controller, whose transient gives the next (the
        controller flies the motor the detector isolates): 4 keeps them below.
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
        How many motors may be declared faulty at once (1..4): 2 isolates two
        simultaneous faults (two opposite motors, which the chapter-6 schemes fly, or two
        adjacent ones, which no scheme does); 1 is the seed's single-fault assumption.
    """

    threshold_n: float = 0.2
    noise_sigmas: float = 5.0
    noise_rms_n: float = 0.035
    noise_time_constant_s: float = 2.0
    persistence_s: float = 0.02
    second_persistence_s: float = 0.15
    clear_threshold_n: float = 0.1
    clear_sigmas: float = 2.5
    clear_fraction: float = 0.1
    return_sigmas: float = 4.0
    clear_evidence: float = 40.0
    clear_persistence_s: float = 0.0
    estimate_time_constant_s: float = 0.02
    settle_s: float = 0.3
    guard_s: float = 0.5
    guard_factor: float = 4.0
    decision_delay_s: float = 0.0
    recovery_delay_s: float | None = None
    recovery: Recovery = Recovery.RESIDUAL
    yaw_fault_rate: float = 1.5
    yaw_recovery_drop: float = 0.5
    yaw_window_s: float = 0.1
    max_faulty_motors: int = 2

    def __post_init__(self) -> None:
        for name, (low, high) in CONFIG_RANGES.items():
            value = getattr(self, name)
            if name == "recovery_delay_s" and value is None:
                continue
            if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
                raise ValueError(f"DetectorConfig.{name} = {value!r}: expected a finite number in [{low:g}, {high:g}]")
        if self.clear_threshold_n > self.threshold_n:
            raise ValueError(f"DetectorConfig: clear_threshold_n = {self.clear_threshold_n} must not exceed threshold_n = {self.threshold_n} (hysteresis)")
        if isinstance(self.max_faulty_motors, bool) or self.max_faulty_motors not in (1, 2, 3, 4):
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

    `config` is read once, here: its times are turned into integer nanoseconds. Per sample the
    compiled kernel of :mod:`quad_fdd.detector_kernel` decides when ``detector_kernel.ENABLED``
    and ``observer_kernel.ENABLED`` (read here: one switch turns the detector's whole per-sample
    path readable); otherwise the readable form below (:meth:`_update_readable` and the methods
    it calls), which is the definition of the decisions: both give the same ones, and the same
    numbers, bit for bit.
    """

    def __init__(self, config: DetectorConfig | None = None) -> None:
        self.config = cfg = config or DetectorConfig()
        self._faulty = [False] * MOTOR_COUNT
        self._faulty_motors: tuple[int, ...] = ()  # the motors of _faulty, ascending (kept with it)
        self._delivered: list[float | None] = [None] * MOTOR_COUNT  # input [N] a faulty motor delivers (with commands)
        self._level: list[float] = [0.0] * MOTOR_COUNT  # residual [N] of a faulty motor while still faulty
        self._evidence = [0.0] * MOTOR_COUNT  # recovery CUSUM of each faulty motor
        self._decided_ns = [0] * MOTOR_COUNT  # when each motor was last declared faulty
        self._demand: list[float | None] = [None] * MOTOR_COUNT  # a faulty motor's demand last sample [N]
        self._stepped_ns = [0] * MOTOR_COUNT  # when a faulty motor's demand last stepped
        self._side = [0.0] * MOTOR_COUNT  # sign of its residual then (-1: it delivers less than demanded)
        self._sign = 0.0  # sign of the first faulty motor's residual at its decision
        self._variance = [cfg.noise_rms_n**2] * MOTOR_COUNT  # residual mean square over healthy samples [N^2]
        self._since: list[int | None] = [None] * MOTOR_COUNT  # ns when the current transition condition began
        self._armed = [False] * MOTOR_COUNT  # yaw-rate recovery: |r| has exceeded J_th1 in this fault
        self._yaw_history: deque[tuple[int, float]] = deque()
        # Decided changes waiting for their delay: (due [ns], motor index, faulty), due times non-decreasing.
        self._changes: deque[tuple[int, int, bool]] = deque()
        self._shown = [False] * MOTOR_COUNT  # the published verdict per motor
        self._shown_motors: tuple[int, ...] = ()
        self._last_ns: int | None = None
        self._guard_until = -1
        self._dt_s = 0.0
        self._delay_ns = round(cfg.decision_delay_s * NS_PER_S)
        self._recovery_delay_ns = self._delay_ns if cfg.recovery_delay_s is None else round(cfg.recovery_delay_s * NS_PER_S)
        self._window_ns = round(cfg.yaw_window_s * NS_PER_S)
        self._persistence_ns = round(cfg.persistence_s * NS_PER_S)
        self._second_ns = round(cfg.second_persistence_s * NS_PER_S)
        self._clear_persistence_ns = round(cfg.clear_persistence_s * NS_PER_S)
        self._guard_ns = round(cfg.guard_s * NS_PER_S)
        self._settle_ns = round(cfg.settle_s * NS_PER_S)
        self._yaw_recovery = cfg.recovery is Recovery.YAW_RATE
        self._kernel = self._kernel_state() if detector_kernel.ENABLED and observer_kernel.ENABLED else None

    def _kernel_state(self) -> KernelState:
        """The compiled form's state: the configuration's numbers and times as the readable form reads them."""
        cfg = self.config
        floats = (cfg.threshold_n, cfg.noise_sigmas, cfg.noise_time_constant_s, cfg.clear_threshold_n, cfg.clear_sigmas, cfg.clear_fraction) + (
            cfg.return_sigmas,
            cfg.clear_evidence,
            cfg.estimate_time_constant_s,
            cfg.guard_factor,
            cfg.yaw_fault_rate,
            cfg.yaw_recovery_drop,
        )
        ints = (self._delay_ns, self._recovery_delay_ns, self._window_ns, self._persistence_ns, self._second_ns, self._clear_persistence_ns) + (
            self._guard_ns,
            self._settle_ns,
            int(self._yaw_recovery),
            cfg.max_faulty_motors,
        )
        return KernelState(tuple(map(float, floats)), ints, float(cfg.noise_rms_n))

    def _variances(self) -> list[float]:
        """Residual mean square [N^2] per motor over the healthy samples, of whichever form runs."""
        return self._variance if self._kernel is None else self._kernel.variances()

    @property
    def residual_rms(self) -> tuple[float, ...]:
        """Residual root mean square [N] per motor over the healthy samples (what the thresholds scale with)."""
        return tuple(math.sqrt(v) for v in self._variances())

    @property
    def delivered(self) -> tuple[float | None, ...]:
        """Estimated input [N] each faulty motor delivers (None: healthy, or no commands given)."""
        if self._kernel is not None:
            return self._kernel.delivered()
        return tuple(d if f else None for d, f in zip(self._delivered, self._faulty))

    def threshold(self, motor: int) -> float:
        """The detection threshold of `motor` (1..4) now [N] (without the guard after a recovery)."""
        return max(self.config.threshold_n, self.config.noise_sigmas * math.sqrt(self._variances()[motor - 1]))

    def update(self, stamp_ns: int, residuals: Sequence[float], yaw_rate: float, commands: Sequence[float] | None = None) -> Decision:
        """Feed one sample: residuals d_1..d_4 [N] and the measured yaw rate r [rad/s].

        `commands` are the rotor demands f1..f4 [N] the residuals are relative to
        (the last ones the observer predicted with). With them, a faulty motor is
        expected to keep delivering its estimated input whatever it is demanded (see the
        module docstring); without them, to keep its residual.

        Returns the decision to publish at `stamp_ns` (changes delayed by
        ``decision_delay_s`` / ``recovery_delay_s``).
        """
        if len(residuals) != MOTOR_COUNT or (commands is not None and len(commands) != MOTOR_COUNT):
            raise ValueError(
                f"FaultDetector.update: expected {MOTOR_COUNT} residuals and commands, got {len(residuals)} and {None if commands is None else len(commands)}"
            )
        kernel = self._kernel
        if kernel is None:
            return self._update_readable(stamp_ns, residuals, yaw_rate, commands)
        # Tuples go to the kernel as they are (it takes their numbers as float() does); other sequences as floats.
        values = residuals if type(residuals) is tuple else tuple(map(float, residuals))
        demands = commands if commands is None or type(commands) is tuple else tuple(map(float, commands))
        code = kernel.update(stamp_ns, values, yaw_rate, demands)
        if code == STALE:
            raise ValueError(f"FaultDetector.update: stamp {stamp_ns} ns is not after the previous one {kernel.last_ns()} ns")
        return Decision(stamp_ns, MOTOR_SETS[code])

    def _update_readable(self, stamp_ns: int, residuals: Sequence[float], yaw_rate: float, commands: Sequence[float] | None) -> Decision:
        """:meth:`update` readably (the definition the compiled kernel follows), after the length check."""
        if self._last_ns is not None and stamp_ns <= self._last_ns:
            raise ValueError(f"FaultDetector.update: stamp {stamp_ns} ns is not after the previous one {self._last_ns} ns")
        if self._last_ns is not None:
            self._dt_s = (stamp_ns - self._last_ns) / NS_PER_S
        self._last_ns = stamp_ns
        spin_drop = self._yaw_drop(stamp_ns, yaw_rate)
        values = tuple(map(float, residuals))
        faulty = self._faulty
        guarded = stamp_ns < self._guard_until
        self._learn_noise(values, guarded)
        candidate = self._candidate(values)
        for i in range(MOTOR_COUNT):
            if faulty[i]:
                demand = None if commands is None else float(commands[i])
                self._step_faulty(i, stamp_ns, values[i], demand, abs(yaw_rate), spin_drop)
            elif i == candidate:
                self._step_healthy(i, stamp_ns, values[i], guarded)
            else:
                self._since[i] = None
        changes = self._changes
        if changes and changes[0][0] <= stamp_ns:
            while changes and changes[0][0] <= stamp_ns:
                _, i, faulty_now = changes.popleft()
                self._shown[i] = faulty_now
            self._shown_motors = tuple(m + 1 for m, f in enumerate(self._shown) if f)
        return Decision(stamp_ns, self._shown_motors)

    def _learn_noise(self, values: tuple[float, ...], guarded: bool) -> None:
        """Average d_i^2 over samples on which no motor is faulty or recovering and d_i is below its threshold."""
        if self._faulty_motors or guarded or self._dt_s <= 0.0:
            return
        gain = 1.0 - math.exp(-self._dt_s / self.config.noise_time_constant_s)
        for i, d in enumerate(values):
            if abs(d) < self.threshold(i + 1):
                self._variance[i] += gain * (d * d - self._variance[i])

    def _candidate(self, values: tuple[float, ...]) -> int | None:
        """The one healthy motor that may start a detection this sample (see the module docstring), or None."""
        if len(self._faulty_motors) >= self.config.max_faulty_motors:
            return None
        candidate, largest = None, -1.0
        for i in range(MOTOR_COUNT):
            if self._faulty[i]:
                continue
            if self._faulty_motors and values[i] * self._sign <= 0.0:
                continue  # a second fault shows with the sign of the first
            if abs(values[i]) > largest:
                candidate, largest = i, abs(values[i])
        return candidate

    def _yaw_drop(self, stamp_ns: int, yaw_rate: float) -> float:
        """Fall of |r| over the last yaw_window_s [rad/s] (positive when the spin slows)."""
        history = self._yaw_history
        start_ns = stamp_ns - self._window_ns
        history.append((stamp_ns, abs(yaw_rate)))
        while len(history) > 1 and history[1][0] <= start_ns:
            history.popleft()
        oldest_ns, oldest = history[0]
        return oldest - abs(yaw_rate) if oldest_ns <= start_ns else 0.0

    def _step_healthy(self, i: int, now_ns: int, residual: float, guarded: bool) -> None:
        threshold = self.threshold(i + 1) * (self.config.guard_factor if guarded else 1.0)
        hold_ns = self._second_ns if self._faulty_motors else self._persistence_ns
        if self._held(i, now_ns, abs(residual) >= threshold, hold_ns):
            side = 1.0 if residual > 0.0 else -1.0
            if not self._faulty_motors:
                self._sign = side
            self._side[i] = side
            self._decided_ns[i] = now_ns
            self._level[i] = residual
            self._delivered[i] = None
            self._change(i, now_ns, faulty=True)

    def _step_faulty(self, i: int, now_ns: int, residual: float, demand: float | None, spin: float, spin_drop: float) -> None:
        cfg = self.config
        if self._yaw_recovery:
            self._armed[i] = self._armed[i] or spin > cfg.yaw_fault_rate
            if self._held(i, now_ns, self._armed[i] and spin_drop > cfg.yaw_recovery_drop, 0):
                self._change(i, now_ns, faulty=False)
            return
        delivered, previous_demand = self._delivered[i], self._demand[i]
        expected = self._level[i] if demand is None or delivered is None else delivered - demand
        if demand is not None:
            if previous_demand is not None and abs(demand - previous_demand) >= cfg.clear_threshold_n:
                self._stepped_ns[i] = now_ns
            self._demand[i] = demand
        rms = math.sqrt(self._variance[i])
        informative = abs(expected) >= max(cfg.clear_threshold_n, cfg.clear_sigmas * rms)
        rho = 1.0 - residual / expected if informative else 0.0
        spread = max(rms, 1e-3) / abs(expected) if informative else 1.0
        r0 = min(0.5, max(cfg.clear_fraction, cfg.return_sigmas * spread))
        # No evidence while the residual is still converging: after the decision, and after a step of
        # the demand (the residual of a motor that does not follow it steps too, and the estimate lags).
        quiet = now_ns - max(self._decided_ns[i], self._stepped_ns[i]) >= self._settle_ns
        if rho < r0:  # still faulty: follow what it delivers
            self._follow(i, now_ns, residual, demand, expected, spread, quiet)
        self._evidence[i] = max(0.0, self._evidence[i] + 2.0 * r0 / (spread * spread) * (rho - r0)) if (informative and quiet) else 0.0
        if self._held(i, now_ns, self._evidence[i] > 0.0, self._clear_persistence_ns) and self._evidence[i] >= cfg.clear_evidence:
            self._change(i, now_ns, faulty=False)

    def _follow(self, i: int, now_ns: int, residual: float, demand: float | None, expected: float, spread: float, quiet: bool) -> None:
        """Low-pass the faulty motor's residual and, with its demand, the input it delivers.

        For ``settle_s`` after the decision either way (the estimate is converging); then not
        at all for ``settle_s`` after a step of the demand (not `quiet`: the observer's residual
        lags the step, so demand + residual is off by the step until it has followed), and
        otherwise only when the residual is beyond the expected one, away from 0, by more than
        three times its noise and half the expected residual (the fault grew worse): a motor
        coming back must not drag its own "still faulty" hypothesis with it, and noise must not
        ratchet it.
        """
        if now_ns - self._decided_ns[i] >= self._settle_ns:
            if not quiet:
                return
            beyond = (residual - expected) * self._side[i]
            if beyond <= max(3.0 * spread * abs(expected), 0.5 * abs(expected)):
                return
        tc = self.config.estimate_time_constant_s
        gain = 1.0 if tc <= 0.0 or self._dt_s <= 0.0 else 1.0 - math.exp(-self._dt_s / tc)
        self._level[i] += gain * (residual - self._level[i])
        if demand is not None:
            raw = max(0.0, demand + residual)  # a rotor delivers no negative force (a motor at rest hides its input from the observer)
            previous = self._delivered[i]
            self._delivered[i] = raw if previous is None else previous + gain * (raw - previous)

    def _held(self, i: int, now_ns: int, condition: bool, hold_ns: int) -> bool:
        """True once `condition` has held for `hold_ns` [ns] (its timer restarts when it fails)."""
        if not condition:
            self._since[i] = None
            return False
        since = self._since[i]
        if since is None:
            since = self._since[i] = now_ns
        return now_ns - since >= hold_ns

    def _change(self, i: int, now_ns: int, *, faulty: bool) -> None:
        """Decide motor i's new state and queue its publication after its delay."""
        self._faulty[i] = faulty
        self._faulty_motors = tuple(m + 1 for m, f in enumerate(self._faulty) if f)
        due_ns = now_ns + (self._delay_ns if faulty else self._recovery_delay_ns)
        if self._changes:
            due_ns = max(due_ns, self._changes[-1][0])  # in the order decided
        self._changes.append((due_ns, i, faulty))
        self._since[i] = None
        self._armed[i] = False
        self._evidence[i] = 0.0
        self._demand[i] = None
        if not faulty:
            self._delivered[i] = None
            self._guard_until = now_ns + self._guard_ns
