"""Actuator fault models and schedules (seed 6.2.1, 6.2.2, 7.2).

A fault acts on a motor's *input*, the force demand that sets its desired speed,
between the thrust-limit clip and the rotor-speed lag (:mod:`quad_sim.dynamics`:
s_d = sqrt(u_eff), s' = (s_d - s) / tau, f = s^2), as the seed generates it
("multiplying its control inputs by a gain smaller than one", 6.2.1; the inputs
are the rotor forces, 6.3). The delivered force therefore stays continuous: a
motor spins down or up with the rotor time constant instead of jumping. For the
effective demand of motor i (``u`` = clipped command, N)::

    loss of effectiveness   u_eff = k_i(t) u,   0 <= k_i <= 1
    loss of control         u_eff = F_stuck     (whatever is commanded)
    loss of motor           u_eff = 0

Readings of the seed:

- *Loss of effectiveness* scales the force, not the speed: "the delivered action
  is 60 % of the nominal one" for k = 0.6 (7.2), and the linear models scale the
  force columns, B_g2 = B_g1 lambda_f (6.6), B Omega (7.1). In speed terms the
  desired speed becomes sqrt(k) w_d; the steady force is k u.
- *Loss of control*: the motor "has a constant input imposed that cannot be
  manipulated" and "the speed of the rotor is no longer controllable" (6.2.1): its
  desired speed is held at the one that delivers F_stuck, sqrt(F_stuck / k), and
  the rotor goes there with the lag.
- *Loss of motor*: the motor is "turned off" (6.6.2): w_d = 0, so the speed decays
  as e^(-t/tau) and the force as e^(-2t/tau); on its return it spins up from
  (near) rest, the force rising as u (1 - e^(-t/tau))^2.

When several faults on one motor are active, loss of motor wins over loss of
control, which wins over loss of effectiveness.

Motors are numbered 1..4 as in the seed (M1 front, M2 right, M3 rear, M4 left).
"""

from __future__ import annotations

import bisect
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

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
            raise ParameterError(f"Interval [{self.start!r}, {self.end!r}): end must be after start")


@dataclass(frozen=True)
class IntermittentSchedule:
    """When an on/off fault is active: sorted, non-overlapping intervals.

    Parameters
    ----------
    intervals : tuple of Interval
        Active periods, sorted by start time and disjoint.
    """

    intervals: tuple[Interval, ...]

    # Derived in __post_init__ (flat sorted breakpoints); not an argument, not compared.
    _edges: tuple[float, ...] = field(init=False, repr=False, compare=False)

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
            raise ParameterError(f"EffectivenessProfile: expected equally many (>= 1) times and values, got {len(times)} and {len(values)}")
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
    """Motor `motor` is demanded k(t) times its clipped command, so it delivers k(t) of it once settled (seed B_g2 = B_g1 lambda_f)."""

    motor: int
    profile: EffectivenessProfile

    def __post_init__(self) -> None:
        _check_motor(self.motor, type(self).__name__)


@dataclass(frozen=True)
class LossOfControl:
    """While active, motor `motor` is driven to the speed delivering a constant `force` [N], whatever is commanded (6.2.1)."""

    motor: int
    force: float
    schedule: IntermittentSchedule

    def __post_init__(self) -> None:
        _check_motor(self.motor, type(self).__name__)
        if not (math.isfinite(self.force) and self.force >= 0.0):
            raise ParameterError(f"LossOfControl(motor {self.motor}): force {self.force!r} must be finite and >= 0 N")


@dataclass(frozen=True)
class LossOfMotor:
    """While active, motor `motor` is off: its speed demand is 0 and its thrust decays as e^(-2t/tau) (intermittent loss of motor, 6.2.2)."""

    motor: int
    schedule: IntermittentSchedule

    def __post_init__(self) -> None:
        _check_motor(self.motor, type(self).__name__)


Fault = LossOfEffectiveness | LossOfControl | LossOfMotor


@dataclass(frozen=True)
class MotorFaultState:
    """Condition of one motor at one instant.

    Attributes
    ----------
    kind : FaultKind
        The dominant active fault.
    effectiveness : float
        Multiplier on the clipped force demand (0 for a lost or stuck motor).
    stuck_force : float
        Force demand imposed regardless of the command [N] (0 unless stuck or lost).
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
    # Derived in __post_init__ (each motor's faults); not an argument, not compared.
    _by_motor: tuple[tuple[Fault, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        loe_motors = [f.motor for f in self.faults if isinstance(f, LossOfEffectiveness)]
        for f in self.faults:
            if not isinstance(f, (LossOfEffectiveness, LossOfControl, LossOfMotor)):
                raise ParameterError(f"FaultSchedule: {f!r} is not a fault")
        duplicates = sorted({m for m in loe_motors if loe_motors.count(m) > 1})
        if duplicates:
            raise ParameterError(f"FaultSchedule: motor(s) {duplicates} have more than one loss-of-effectiveness profile; combine them into one profile")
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
        events = [(f.motor, t) for f in self.faults if not isinstance(f, LossOfEffectiveness) for t in f.schedule.onsets()]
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
        ``random: {seed, start, end, mean_on, mean_off, min_dwell}`` (at most
        :data:`MAX_RANDOM_PERIODS` periods of `min_dwell` in [start, end)).
        Every number is a YAML number (not a string, not a boolean).

        Overlap: the on/off faults of one motor (loss of motor, loss of control)
        must never be active at the same instant, whichever entries they come
        from: two of them active at once would leave it to a precedence rule
        which one flies, so an overlap is refused, naming both entries. A
        loss-of-effectiveness profile is not an event but the motor's
        effectiveness at every time (held beyond its knots): at most one per
        motor, and an on/off fault on the same motor may act on top of it (while
        active it overrides the profile: a degraded motor that then stops or sticks).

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
            except (TypeError, ValueError, KeyError, OverflowError) as exc:
                raise ParameterError(f"{where}: malformed fault entry {entry!r}: {exc}") from None
        _refuse_overlaps(faults, source)
        try:
            return cls(tuple(faults))
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from None


#: Most on/off periods a ``random`` schedule may hold ((end - start) / min_dwell): more is a typo, not a flight.
MAX_RANDOM_PERIODS = 100_000


def _refuse_overlaps(faults: Sequence[Fault], source: str) -> None:
    """Refuse two on/off faults of one motor active at one instant (see :meth:`FaultSchedule.from_config`)."""
    # Sorted by motor and start, an overlap shows between neighbours: whatever overlaps an
    # interval also overlaps every interval starting between the two.
    spans = sorted(
        (f.motor, iv.start, iv.end, index) for index, f in enumerate(faults) if not isinstance(f, LossOfEffectiveness) for iv in f.schedule.intervals
    )
    for (motor, _, end, i), (other, start, end2, j) in zip(spans, spans[1:]):
        if motor == other and start < end:
            a, b = sorted((i, j))
            raise ParameterError(
                f"{source}[{b}]: {_KIND[type(faults[b])]} of motor {motor} overlaps entry [{a}] ({_KIND[type(faults[a])]}) "
                f"on [{start:g}, {min(end, end2):g}) s: a motor takes one on/off fault at a time (separate or merge their intervals)"
            )


_KIND = {LossOfMotor: FaultKind.LOSS_OF_MOTOR.value, LossOfControl: FaultKind.LOSS_OF_CONTROL.value}


#: A number in exponent form without a '.' or an exponent sign (``1e9``, ``1.0e9``): YAML 1.2 reads it as a
#: number, PyYAML (YAML 1.1) as a string, so it is taken as the number it is.
_EXPONENT_NUMBER = re.compile(r"[-+]?[0-9][0-9_]*(\.[0-9_]*)?[eE][-+]?[0-9]+")


def _number(value: Any, where: str) -> float:
    """`value` as a float if it is a YAML number (not a boolean, nor a string but :data:`_EXPONENT_NUMBER`),
    else ParameterError naming `where`."""
    if isinstance(value, str) and _EXPONENT_NUMBER.fullmatch(value):
        return float(value.replace("_", ""))
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{where} = {value!r}: expected a number")
    return float(value)


def _pairs(value: Any, where: str, names: str) -> list[tuple[float, float]]:
    """A list of number pairs (``[[a, b], ...]``), or ParameterError naming `where` and the item."""
    if not isinstance(value, Sequence) or isinstance(value, (str, bytes)):
        raise ParameterError(f"{where} = {value!r}: expected a list of {names}")
    out = []
    for i, pair in enumerate(value):
        if not isinstance(pair, Sequence) or isinstance(pair, (str, bytes)) or len(pair) != 2:
            raise ParameterError(f"{where}[{i}] = {pair!r}: expected {names}")
        out.append((_number(pair[0], f"{where}[{i}][0]"), _number(pair[1], f"{where}[{i}][1]")))
    return out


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
        return IntermittentSchedule.from_pairs(_pairs(entry["intervals"], f"{where}.intervals", "[start, end] pairs [s]"))
    spec = entry["random"]
    if not isinstance(spec, Mapping):
        raise ParameterError(f"{where}: 'random' must be a mapping")
    keys = {"seed", "start", "end", "mean_on", "mean_off", "min_dwell"}
    _reject_unknown(spec, keys, f"{where}.random")
    missing = sorted(keys - set(spec))
    if missing:
        raise ParameterError(f"{where}.random: missing key(s) {missing}")
    seed = spec["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"{where}.random.seed = {seed!r}: expected an integer >= 0")
    start, end, mean_on, mean_off, min_dwell = (_number(spec[k], f"{where}.random.{k}") for k in ("start", "end", "mean_on", "mean_off", "min_dwell"))
    if min_dwell > 0 and math.isfinite(end) and (end - start) / min_dwell > MAX_RANDOM_PERIODS:
        raise ParameterError(
            f"{where}.random: [{start:g}, {end:g}) s in periods of min_dwell = {min_dwell:g} s: "
            f"more than {MAX_RANDOM_PERIODS} periods; expected a longer min_dwell or a shorter window"
        )
    return IntermittentSchedule.random(np.random.default_rng(seed), start, end, mean_on=mean_on, mean_off=mean_off, min_dwell=min_dwell)


def _profile_from_entry(profile: Any, where: str) -> EffectivenessProfile:
    if not isinstance(profile, Mapping) or len(profile) != 1:
        raise ParameterError(f"{where}.profile: expected exactly one of 'constant', 'steps', 'ramp', 'points'")
    ((form, spec),) = profile.items()
    at = f"{where}.profile.{form}"
    if form == "constant":
        return EffectivenessProfile.constant(_number(spec, at))
    if form in ("steps", "ramp") and not isinstance(spec, Mapping):
        raise ParameterError(f"{at} = {spec!r}: expected a mapping")
    if form == "steps":
        _reject_unknown(spec, {"initial", "steps"}, at)
        return EffectivenessProfile.steps(
            _number(spec.get("initial", 1.0), f"{at}.initial"), _pairs(_require(spec, "steps", at), f"{at}.steps", "[t, k] pairs")
        )
    if form == "ramp":
        keys = ("t_start", "t_end", "k_start", "k_end")
        _reject_unknown(spec, set(keys), at)
        return EffectivenessProfile.ramp(*(_number(_require(spec, k, at), f"{at}.{k}") for k in keys))
    if form == "points":
        return EffectivenessProfile.piecewise_linear(_pairs(spec, at, "[t, k] pairs"))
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
        return LossOfControl(motor, _number(_require(entry, "force", where), f"{where}.force"), _schedule_from_entry(entry, where))
    if kind == FaultKind.LOSS_OF_MOTOR.value:
        _reject_unknown(entry, {"type", "motor", "intervals", "random"}, where)
        return LossOfMotor(motor, _schedule_from_entry(entry, where))
    raise ParameterError(f"{where}: unknown fault type {kind!r}; expected one of {[k.value for k in FaultKind if k is not FaultKind.HEALTHY]}")
