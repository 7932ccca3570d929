"""Actuator fault models and schedules (seed 6.2.1, 6.2.2, 7.2).

A fault acts on a motor's *input*, between the thrust-limit clip and the rotor
lag, as the seed generates it ("multiplying its control inputs by a gain smaller
than one", 6.2.1). The delivered force therefore stays continuous: a lost motor
spins down with the rotor time constant instead of vanishing instantly. For the
effective input of motor i (``u`` = clipped command, N)::

    loss of effectiveness   u_eff = k_i(t) u,   0 <= k_i <= 1
    loss of control         u_eff = F_stuck     (whatever is commanded)
    loss of motor           u_eff = 0

When several faults on one motor are active, loss of motor wins over loss of
control, which wins over loss of effectiveness.

Motors are numbered 1..4 as in the seed (M1 front, M2 right, M3 rear, M4 left).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any, Union

import numpy as np

from quad_sim.errors import ParameterError

MOTOR_COUNT = 4


class FaultKind(Enum):
    """What is wrong with one motor at one instant."""

    HEALTHY = "healthy"
    LOSS_OF_EFFECTIVENESS = "loss_of_effectiveness"
    LOSS_OF_CONTROL = "loss_of_control"
    LOSS_OF_MOTOR = "loss_of_motor"


@dataclass(frozen=True)
class Interval:
    """A closed-open time interval [start, end) [s]; ``end`` may be ``inf``."""

    start: float
    end: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start) and self.start >= 0.0):
            raise ParameterError(f"Interval start = {self.start!r}: expected a finite time >= 0 s")
        if math.isnan(self.end) or self.end <= self.start:
            raise ParameterError(
                f"Interval [{self.start!r}, {self.end!r}): end must be after start"
            )


@dataclass(frozen=True)
class IntermittentSchedule:
    """When an on/off fault is active: sorted, non-overlapping intervals.

    Parameters
    ----------
    intervals : tuple of Interval
        Active periods, sorted by start time and disjoint.
    """

    intervals: tuple[Interval, ...]

    def __post_init__(self) -> None:
        for previous, current in zip(self.intervals, self.intervals[1:]):
            if current.start < previous.end:
                raise ParameterError(
                    f"IntermittentSchedule: interval [{current.start:g}, {current.end:g}) "
                    f"overlaps or precedes [{previous.start:g}, {previous.end:g}); "
                    "expected sorted disjoint intervals"
                )
        # Flat sorted breakpoints: t is active iff an odd number of them are <= t.
        edges = tuple(e for iv in self.intervals for e in (iv.start, iv.end))
        object.__setattr__(self, "_edges", edges)

    @classmethod
    def from_pairs(cls, pairs: Iterable[Sequence[float]]) -> IntermittentSchedule:
        """Build from ``[[start, end], ...]`` in seconds."""
        intervals = []
        for pair in pairs:
            if len(pair) != 2:
                raise ParameterError(f"IntermittentSchedule: expected [start, end], got {pair!r}")
            intervals.append(Interval(float(pair[0]), float(pair[1])))
        return cls(tuple(intervals))

    @classmethod
    def always(cls, start: float = 0.0) -> IntermittentSchedule:
        """Permanently active from `start` [s]."""
        return cls((Interval(start, math.inf),))

    @classmethod
    def random(
        cls,
        rng: np.random.Generator,
        start: float,
        end: float,
        mean_on: float,
        mean_off: float,
        min_dwell: float,
    ) -> IntermittentSchedule:
        """Seeded random on/off schedule over [start, end).

        Healthy and faulty periods alternate, beginning healthy; each duration is
        ``min_dwell + Exp(mean - min_dwell)`` so no period is shorter than
        `min_dwell` [s] (a switched controller's dwell-time certificate can then
        be checked against it). A last period cut by `end` may be shorter.

        Parameters
        ----------
        rng : numpy.random.Generator
            Source of randomness; the schedule is a pure function of its state.
        start, end : float
            Time window [s].
        mean_on, mean_off : float
            Mean faulty / healthy durations [s], each >= `min_dwell`.
        min_dwell : float
            Minimum duration of any period [s], > 0.
        """
        if not isinstance(rng, np.random.Generator):
            raise ParameterError("IntermittentSchedule.random: rng must be a numpy.random.Generator")
        if not (0.0 <= start < end and math.isfinite(end)):
            raise ParameterError(f"IntermittentSchedule.random: expected 0 <= start < end < inf, got [{start}, {end})")
        if not min_dwell > 0.0 or mean_on < min_dwell or mean_off < min_dwell:
            raise ParameterError(
                "IntermittentSchedule.random: expected min_dwell > 0 and mean_on, mean_off >= min_dwell, "
                f"got min_dwell={min_dwell}, mean_on={mean_on}, mean_off={mean_off}"
            )
        intervals = []
        t = start
        faulty = False
        while t < end:
            mean = mean_on if faulty else mean_off
            duration = min_dwell + rng.exponential(mean - min_dwell) if mean > min_dwell else min_dwell
            t_next = min(t + duration, end)
            if faulty:
                intervals.append(Interval(t, t_next))
            t, faulty = t_next, not faulty
        return cls(tuple(intervals))

    def active(self, t: float) -> bool:
        """Whether the fault is active at time `t` [s]."""
        return bisect.bisect_right(self._edges, t) % 2 == 1

    def steady_until(self, t: float) -> float:
        """The first edge after `t` [s] (inf if none): :meth:`active` is the same on [t, steady_until(t))."""
        i = bisect.bisect_right(self._edges, t)
        return self._edges[i] if i < len(self._edges) else math.inf

    def onsets(self) -> tuple[float, ...]:
        """Start times of the active periods [s]."""
        return tuple(iv.start for iv in self.intervals)


@dataclass(frozen=True)
class EffectivenessProfile:
    """Piecewise-linear effectiveness k(t) in [0, 1], held constant beyond its ends.

    Repeating a time gives a step there (the later value holds from that time on),
    so constants, steps, ramps and general piecewise-linear shapes (seed Fig. 7.10)
    share one representation.

    Parameters
    ----------
    times : tuple of float
        Non-decreasing knot times [s]; a time may appear at most twice.
    values : tuple of float
        Effectiveness at each knot, in [0, 1] (1 = healthy, 0 = no thrust).
    """

    times: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        times = tuple(float(t) for t in self.times)
        values = tuple(float(v) for v in self.values)
        if not times or len(times) != len(values):
            raise ParameterError(
                f"EffectivenessProfile: expected equally many (>= 1) times and values, got {len(times)} and {len(values)}"
            )
        for t in times:
            if not (math.isfinite(t) and t >= 0.0):
                raise ParameterError(f"EffectivenessProfile: time {t!r} must be finite and >= 0 s")
        for v in values:
            if not (0.0 <= v <= 1.0):
                raise ParameterError(f"EffectivenessProfile: effectiveness {v!r} outside [0, 1]")
        for i in range(1, len(times)):
            if times[i] < times[i - 1]:
                raise ParameterError(f"EffectivenessProfile: times must be non-decreasing, got {times}")
            if i >= 2 and times[i] == times[i - 2]:
                raise ParameterError(f"EffectivenessProfile: time {times[i]:g} appears more than twice")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    @classmethod
    def constant(cls, value: float) -> EffectivenessProfile:
        """k(t) = `value` for all t."""
        return cls((0.0,), (value,))

    @classmethod
    def steps(cls, initial: float, steps: Iterable[Sequence[float]]) -> EffectivenessProfile:
        """Piecewise-constant: `initial`, then ``[(t, k), ...]`` from each t [s] on."""
        times, values = [0.0], [float(initial)]
        for t, k in steps:
            t, k = float(t), float(k)
            if t == times[-1]:
                values[-1] = k  # a step at an existing knot replaces its later value
            else:
                times += [t, t]
                values += [values[-1], k]
        return cls(tuple(times), tuple(values))

    @classmethod
    def ramp(cls, t_start: float, t_end: float, k_start: float, k_end: float) -> EffectivenessProfile:
        """`k_start` until `t_start`, linear to `k_end` at `t_end`, held after."""
        return cls((t_start, t_end), (k_start, k_end))

    @classmethod
    def piecewise_linear(cls, points: Iterable[Sequence[float]]) -> EffectivenessProfile:
        """From ``[(t, k), ...]`` knots."""
        points = [tuple(p) for p in points]
        return cls(tuple(p[0] for p in points), tuple(p[1] for p in points))

    def steady_until(self, t: float) -> float:
        """Until when [s] :meth:`value` keeps its value at `t`: the next knot on a flat segment, inf beyond the last, `t` on a slope."""
        times = self.times
        i = bisect.bisect_right(times, t)
        if i == len(times):
            return math.inf
        if i == 0 or self.values[i - 1] == self.values[i]:
            return times[i]
        return t

    def value(self, t: float) -> float:
        """k(t) (right-continuous at steps)."""
        times, values = self.times, self.values
        i = bisect.bisect_right(times, t)
        if i == 0:
            return values[0]
        if i == len(times):
            return values[-1]
        t0, t1 = times[i - 1], times[i]
        return values[i - 1] + (values[i] - values[i - 1]) * (t - t0) / (t1 - t0)


@dataclass(frozen=True)
class LossOfEffectiveness:
    """Motor `motor` delivers k(t) times its clipped command (seed B_g2 = B_g1 lambda_f)."""

    motor: int
    profile: EffectivenessProfile

    def __post_init__(self) -> None:
        _check_motor(self.motor, type(self).__name__)


@dataclass(frozen=True)
class LossOfControl:
    """While active, motor `motor` is driven to a constant `force` [N] whatever is commanded (6.2.1)."""

    motor: int
    force: float
    schedule: IntermittentSchedule

    def __post_init__(self) -> None:
        _check_motor(self.motor, type(self).__name__)
        if not (math.isfinite(self.force) and self.force >= 0.0):
            raise ParameterError(f"LossOfControl(motor {self.motor}): force {self.force!r} must be finite and >= 0 N")


@dataclass(frozen=True)
class LossOfMotor:
    """While active, motor `motor` produces no thrust (intermittent loss of motor, 6.2.2)."""

    motor: int
    schedule: IntermittentSchedule

    def __post_init__(self) -> None:
        _check_motor(self.motor, type(self).__name__)


Fault = Union[LossOfEffectiveness, LossOfControl, LossOfMotor]


@dataclass(frozen=True)
class MotorFaultState:
    """Condition of one motor at one instant.

    Attributes
    ----------
    kind : FaultKind
        The dominant active fault.
    effectiveness : float
        Multiplier on the clipped command (0 for a lost or stuck motor).
    stuck_force : float
        Force the input is driven to regardless of the command [N] (0 unless stuck or lost).
    """

    kind: FaultKind
    effectiveness: float
    stuck_force: float


_HEALTHY = MotorFaultState(FaultKind.HEALTHY, 1.0, 0.0)
_LOST = MotorFaultState(FaultKind.LOSS_OF_MOTOR, 0.0, 0.0)


@dataclass(frozen=True)
class FaultSchedule:
    """Every fault of a flight; any motor, several at once.

    Parameters
    ----------
    faults : tuple of Fault
        At most one LossOfEffectiveness per motor; on/off faults may be combined.
    """

    faults: tuple[Fault, ...] = ()

    def __post_init__(self) -> None:
        loe_motors = [f.motor for f in self.faults if isinstance(f, LossOfEffectiveness)]
        for f in self.faults:
            if not isinstance(f, (LossOfEffectiveness, LossOfControl, LossOfMotor)):
                raise ParameterError(f"FaultSchedule: {f!r} is not a fault")
        duplicates = sorted({m for m in loe_motors if loe_motors.count(m) > 1})
        if duplicates:
            raise ParameterError(
                f"FaultSchedule: motor(s) {duplicates} have more than one loss-of-effectiveness profile; "
                "combine them into one profile"
            )
        by_motor = tuple(tuple(f for f in self.faults if f.motor == m) for m in range(1, MOTOR_COUNT + 1))
        object.__setattr__(self, "_by_motor", by_motor)

    @property
    def is_empty(self) -> bool:
        """True when no fault is configured (the plant then skips fault evaluation)."""
        return not self.faults

    def motor_state(self, motor: int, t: float) -> MotorFaultState:
        """State of motor `motor` (1..4) at time `t` [s]."""
        stuck = None
        effectiveness = None
        for fault in self._by_motor[motor - 1]:
            if isinstance(fault, LossOfMotor):
                if fault.schedule.active(t):
                    return _LOST
            elif isinstance(fault, LossOfControl):
                if fault.schedule.active(t):
                    stuck = fault.force
            else:
                effectiveness = fault.profile.value(t)
        if stuck is not None:
            return MotorFaultState(FaultKind.LOSS_OF_CONTROL, 0.0, stuck)
        if effectiveness is not None and effectiveness < 1.0:
            return MotorFaultState(FaultKind.LOSS_OF_EFFECTIVENESS, effectiveness, 0.0)
        return _HEALTHY

    def states(self, t: float) -> tuple[MotorFaultState, ...]:
        """States of motors 1..4 at time `t` [s]."""
        # Evaluated on every physics sub-step of a faulty flight: a motor without faults is
        # healthy with no schedule to look up.
        return tuple([self.motor_state(m, t) if faults else _HEALTHY for m, faults in enumerate(self._by_motor, start=1)])

    def steady_until(self, t: float) -> float:
        """Until when [s] :meth:`states` keeps its value at `t` (`t` itself while an effectiveness varies, inf if never)."""
        return min((f.profile if isinstance(f, LossOfEffectiveness) else f.schedule).steady_until(t) for f in self.faults) if self.faults else math.inf

    def onsets(self) -> tuple[tuple[int, float], ...]:
        """(motor, time [s]) of every scheduled on/off fault onset, sorted by time."""
        events = [
            (f.motor, t)
            for f in self.faults
            if not isinstance(f, LossOfEffectiveness)
            for t in f.schedule.onsets()
        ]
        return tuple(sorted(events, key=lambda e: (e[1], e[0])))

    @classmethod
    def from_config(cls, entries: Any, source: str = "faults") -> FaultSchedule:
        """Parse the scenario-file form of a fault list.

        Each entry is a mapping with ``type`` (``loss_of_effectiveness``,
        ``loss_of_control``, ``loss_of_motor``) and ``motor`` (1..4), plus:

        - loss_of_effectiveness: ``profile`` with one of ``constant: k``,
          ``steps: {initial: k0, steps: [[t, k], ...]}``,
          ``ramp: {t_start, t_end, k_start, k_end}``, ``points: [[t, k], ...]``;
        - loss_of_control: ``force`` [N] and a schedule;
        - loss_of_motor: a schedule.

        A schedule is ``intervals: [[start, end], ...]`` (``.inf`` allowed) or
        ``random: {seed, start, end, mean_on, mean_off, min_dwell}``.

        Raises
        ------
        ParameterError
            Naming `source`, the entry index and the offending key.
        """
        if entries is None:
            return cls()
        if not isinstance(entries, Sequence) or isinstance(entries, (str, bytes)):
            raise ParameterError(f"{source}: expected a list of faults, got {type(entries).__name__}")
        faults = []
        for index, entry in enumerate(entries):
            where = f"{source}[{index}]"
            try:
                faults.append(_fault_from_entry(entry, where))
            except ParameterError as exc:
                message = str(exc)
                raise ParameterError(message if message.startswith(where) else f"{where}: {message}") from None
            except (TypeError, ValueError, KeyError) as exc:
                raise ParameterError(f"{where}: malformed fault entry {entry!r}: {exc}") from None
        try:
            return cls(tuple(faults))
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from None


def _check_motor(motor: Any, owner: str) -> None:
    if isinstance(motor, bool) or not isinstance(motor, int) or not 1 <= motor <= MOTOR_COUNT:
        raise ParameterError(f"{owner}: motor {motor!r} must be an integer 1..{MOTOR_COUNT} (M1 front, M2 right, M3 rear, M4 left)")


def _require(entry: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in entry:
        raise ParameterError(f"{where}: missing key '{key}'")
    return entry[key]


def _reject_unknown(entry: Mapping[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted(set(entry) - allowed)
    if unknown:
        raise ParameterError(f"{where}: unknown key(s) {unknown}; expected some of {sorted(allowed)}")


def _schedule_from_entry(entry: Mapping[str, Any], where: str) -> IntermittentSchedule:
    if ("intervals" in entry) == ("random" in entry):
        raise ParameterError(f"{where}: expected exactly one of 'intervals' or 'random'")
    if "intervals" in entry:
        return IntermittentSchedule.from_pairs(entry["intervals"])
    spec = entry["random"]
    if not isinstance(spec, Mapping):
        raise ParameterError(f"{where}: 'random' must be a mapping")
    keys = {"seed", "start", "end", "mean_on", "mean_off", "min_dwell"}
    _reject_unknown(spec, keys, f"{where}.random")
    missing = sorted(keys - set(spec))
    if missing:
        raise ParameterError(f"{where}.random: missing key(s) {missing}")
    return IntermittentSchedule.random(
        np.random.default_rng(int(spec["seed"])),
        float(spec["start"]),
        float(spec["end"]),
        mean_on=float(spec["mean_on"]),
        mean_off=float(spec["mean_off"]),
        min_dwell=float(spec["min_dwell"]),
    )


def _profile_from_entry(profile: Any, where: str) -> EffectivenessProfile:
    if not isinstance(profile, Mapping) or len(profile) != 1:
        raise ParameterError(f"{where}.profile: expected exactly one of 'constant', 'steps', 'ramp', 'points'")
    (form, spec), = profile.items()
    if form == "constant":
        return EffectivenessProfile.constant(float(spec))
    if form == "steps":
        _reject_unknown(spec, {"initial", "steps"}, f"{where}.profile.steps")
        return EffectivenessProfile.steps(float(spec.get("initial", 1.0)), _require(spec, "steps", f"{where}.profile.steps"))
    if form == "ramp":
        keys = {"t_start", "t_end", "k_start", "k_end"}
        _reject_unknown(spec, keys, f"{where}.profile.ramp")
        return EffectivenessProfile.ramp(*(float(_require(spec, k, f"{where}.profile.ramp")) for k in ("t_start", "t_end", "k_start", "k_end")))
    if form == "points":
        return EffectivenessProfile.piecewise_linear(spec)
    raise ParameterError(f"{where}.profile: unknown form '{form}'; expected 'constant', 'steps', 'ramp' or 'points'")


def _fault_from_entry(entry: Any, where: str) -> Fault:
    if not isinstance(entry, Mapping):
        raise ParameterError(f"{where}: expected a mapping, got {entry!r}")
    kind = _require(entry, "type", where)
    motor = _require(entry, "motor", where)
    if kind == FaultKind.LOSS_OF_EFFECTIVENESS.value:
        _reject_unknown(entry, {"type", "motor", "profile"}, where)
        return LossOfEffectiveness(motor, _profile_from_entry(_require(entry, "profile", where), where))
    if kind == FaultKind.LOSS_OF_CONTROL.value:
        _reject_unknown(entry, {"type", "motor", "force", "intervals", "random"}, where)
        return LossOfControl(motor, float(_require(entry, "force", where)), _schedule_from_entry(entry, where))
    if kind == FaultKind.LOSS_OF_MOTOR.value:
        _reject_unknown(entry, {"type", "motor", "intervals", "random"}, where)
        return LossOfMotor(motor, _schedule_from_entry(entry, where))
    raise ParameterError(
        f"{where}: unknown fault type {kind!r}; expected one of "
        f"{[k.value for k in FaultKind if k is not FaultKind.HEALTHY]}"
    )
