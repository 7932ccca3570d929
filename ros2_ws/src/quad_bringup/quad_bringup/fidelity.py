"""Every quantitative flight claim of the thesis's 6.6.1, 6.6.2 and 7.6, measured on our flights (pure numpy).

A :class:`Claim` is one statement of the thesis's text or figures: the number it
prints (or None for a qualitative statement), how we measure the same quantity on
the flights of ``scenarios/thesis/`` (:data:`CLAIMS`, each ``measure`` reads the
:class:`Flight` records by scenario name) and the :class:`Target` that turns the
two into a verdict:

- ``reproduced``: ours meets the target (within the tolerance of the thesis's
  number, or on the right side of a bound);
- ``beaten``: ours is better than the thesis's number in the claim's favourable
  direction, beyond the tolerance;
- ``not reached``: neither; the claim's ``explanation`` says why.

:func:`measure_all` evaluates every claim into plain numbers (the committed
``docs/fidelity.json``, written by ``quad thesis``); :func:`fidelity_markdown`
renders the table ``docs/fidelity.md`` from those numbers and the definitions
here, so the table can be regenerated, and checked current, without flying.

Definitions used by the measures (times [s], velocities [m/s], angles [deg]):

- *switch*: a change of the controller index (``/quad/control/state``
  ``controller``); the *transient IAE* of a switch is the integral of |error|
  over the second after it, for the heave error (vz - vz_ref) and the lateral
  error (|vx - vx_ref| + |vy - vy_ref|);
- *heave loss* at a fault step t_f: the largest change of the heave error over
  ``[t_f, t_f + 4 s)`` from its mean over the second before, in per cent of the
  heave demand at t_f (the thesis's "tracking deteriorates by 10 %");
- *recovery*: :func:`quad_bringup.kpi.flight_kpis` (velocity error inf-norm back
  inside 0.1 m/s for 1 s, from the fault change);
- *chattering*: controller-index changes per second over the fault-free time.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from quad_bringup.flight_log import FlightLog
from quad_bringup.kpi import FlightKpis
from quad_msgs_py.topics import CONTROL_STATE_FIELDS

_COLUMN = {name: i for i, name in enumerate(CONTROL_STATE_FIELDS)}
#: Width of the transient window after a switch [s] (the issue's "IAE over the second after each switch").
TRANSIENT_S = 1.0
#: Window of the heave loss after a fault step [s].
HEAVE_LOSS_S = 4.0
#: Hover force m g / 4 of Table 4.1 [N] (the thesis's "1.15 N" of Fig. 6.18).
HOVER_FORCE_N = 0.468 * 9.81 / 4.0


@dataclass(frozen=True)
class Flight:
    """One flown thesis scenario.

    Attributes
    ----------
    log : FlightLog
        The flight (harness, the graph's cores).
    kpis : FlightKpis
        Its KPIs (:func:`quad_bringup.kpi.flight_kpis`).
    effectiveness : tuple of (float, float)
        Knots ``(t [s], k)`` of the faulty motor's true effectiveness (empty if it has none).
    """

    log: FlightLog
    kpis: FlightKpis
    effectiveness: tuple[tuple[float, float], ...] = ()

    @property
    def lost_at(self) -> float | None:
        """Time the vehicle was lost [s], None if it flew to the end."""
        return self.kpis.lost_at_s


Flights = Mapping[str, Flight]


class Verdict(Enum):
    """How our number compares with the thesis's (see the module docstring)."""

    REPRODUCED = "reproduced"
    BEATEN = "beaten"
    NOT_REACHED = "not reached"


@dataclass(frozen=True)
class Target:
    """When a measured value counts as reproducing a claim.

    Attributes
    ----------
    kind : str
        ``"within"``: ``|ours - thesis| <= rel |thesis| + abs_tol``; ``"at_most"`` /
        ``"at_least"``: ``ours <= bound`` / ``ours >= bound``.
    rel, abs_tol : float
        Tolerances of ``"within"``.
    bound : float
        Bound of ``"at_most"`` / ``"at_least"``.
    better : str or None
        ``"lower"`` / ``"higher"``: a value beyond the tolerance on this side of the
        thesis's number is ``beaten``; None: never.
    """

    kind: str
    rel: float = 0.0
    abs_tol: float = 0.0
    bound: float = math.nan
    better: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("within", "at_most", "at_least"):
            raise ValueError(f"Target.kind = {self.kind!r}: expected 'within', 'at_most' or 'at_least'")
        if self.better not in (None, "lower", "higher"):
            raise ValueError(f"Target.better = {self.better!r}: expected None, 'lower' or 'higher'")

    def verdict(self, ours: float | None, thesis: float | None) -> Verdict:
        """The verdict for our value `ours` (None: not measurable) against the thesis's `thesis`."""
        if ours is None or not math.isfinite(ours):
            return Verdict.NOT_REACHED
        if self.kind == "within":
            if thesis is None:
                raise ValueError("Target 'within' needs a thesis value")
            if abs(ours - thesis) <= self.rel * abs(thesis) + self.abs_tol:
                return Verdict.REPRODUCED
        elif (ours <= self.bound) if self.kind == "at_most" else (ours >= self.bound):
            met = Verdict.REPRODUCED
            if thesis is not None and self.better is not None and (ours < thesis if self.better == "lower" else ours > thesis):
                tol = self.rel * abs(thesis) + self.abs_tol
                if abs(ours - thesis) > tol:
                    met = Verdict.BEATEN
            return met
        if thesis is not None and self.better == "lower" and ours < thesis:
            return Verdict.BEATEN
        if thesis is not None and self.better == "higher" and ours > thesis:
            return Verdict.BEATEN
        return Verdict.NOT_REACHED

    def describe(self, unit: str) -> str:
        """The target as table text, e.g. ``"within 20 %"``, ``"<= 3 s"``."""
        u = f" {unit}" if unit else ""
        if self.kind == "within":
            parts = ([f"{100 * self.rel:g} %"] if self.rel else []) + ([f"{self.abs_tol:g}{u}"] if self.abs_tol else [])
            text = f"within {' + '.join(parts)}"
        else:
            text = f"{'<=' if self.kind == 'at_most' else '>='} {self.bound:g}{u}"
        return text + (f" ({self.better} beats)" if self.better else "")


@dataclass(frozen=True)
class Claim:
    """One flight claim of the thesis.

    Attributes
    ----------
    key : str
        Stable identifier (the key of ``docs/fidelity.json``).
    section : str
        ``"6.6.1"``, ``"6.6.2"`` or ``"7.6"``.
    figure : str
        The thesis's figure(s) it reads from.
    statement : str
        What the thesis says, briefly.
    thesis : float or None
        Its number (None: a qualitative statement, judged by `target` alone).
    unit : str
    measure : callable
        ``flights -> float | None``: our value (None when it cannot be measured,
        e.g. on a flight lost before the time the claim is about).
    target : Target
    how : str
        How `measure` reads our flights (the definition, for the table).
    explanation : str
        Why the claim is not reached, or what the reading assumes (shown when not
        reproduced or beaten).
    """

    key: str
    section: str
    figure: str
    statement: str
    thesis: float | None
    unit: str
    measure: Callable[[Flights], float | None]
    target: Target
    how: str
    explanation: str = ""


# --- series and windows ------------------------------------------------------------------


def _window(t: np.ndarray, start: float, end: float) -> np.ndarray:
    return (t >= start - 1e-9) & (t < end - 1e-9)


def control(log: FlightLog, field: str) -> np.ndarray:
    """Column `field` of the controller state (:data:`CONTROL_STATE_FIELDS`), one per sample."""
    return log.control[:, _COLUMN[field]]


def velocity_error(log: FlightLog) -> np.ndarray:
    """World velocity minus its reference, shape (n, 3) [m/s] (controller samples = state samples)."""
    return log.truth[: log.control.shape[0], 9:12] - log.control[:, 0:3]


def switch_times(log: FlightLog) -> np.ndarray:
    """Times [s] of the controller-index changes."""
    index = control(log, "controller")
    return log.control_t[np.flatnonzero(np.diff(index) != 0) + 1]


def transient_iae(log: FlightLog, start: float) -> tuple[float, float]:
    """(heave, lateral) IAE [m] of the velocity error over :data:`TRANSIENT_S` from `start` [s]."""
    e = velocity_error(log)
    w = _window(log.control_t, start, start + TRANSIENT_S)
    dt = float(np.median(np.diff(log.control_t)))
    return float(np.abs(e[w, 2]).sum() * dt), float(np.abs(e[w, 0:2]).sum() * dt)


def transient_cut(with_: FlightLog, without: FlightLog, which: int, only: Sequence[float] | None = None) -> float | None:
    """Per cent by which `with_` cuts the summed transient IAE (0 heave, 1 lateral) of `without`, switch by switch.

    The switches are `with_`'s; `only` keeps those within 0.5 s after the given times [s].
    """
    times = [t for t in switch_times(with_) if only is None or any(0.0 <= t - s < 0.5 for s in only)]
    if not times:
        return None
    a = sum(transient_iae(with_, t)[which] for t in times)
    b = sum(transient_iae(without, t)[which] for t in times)
    return 100.0 * (1.0 - a / b) if b > 0 else None


def signed_peak(log: FlightLog, column: int, start: float, end: float) -> tuple[float, float] | None:
    """(value, time) of the largest |truth[:, column]| over [start, end) [s]; None if the flight ended before."""
    w = _window(log.t, start, end)
    if not w.any() or log.t[-1] < end - 0.01:
        return None
    values = log.truth[w, column]
    i = int(np.argmax(np.abs(values)))
    return float(values[i]), float(log.t[w][i])


def extreme(log: FlightLog, column: int, end: float, lowest: bool = True, scale: float = 1.0) -> float:
    """min (or max) of ``scale * truth[:, column]`` up to `end` [s] (or the loss)."""
    values = scale * log.truth[log.t < end, column]
    return float(values.min() if lowest else values.max())


def heave_loss(log: FlightLog, t_fault: float) -> float | None:
    """Heave loss [%] at a fault step `t_fault` [s] (see the module docstring)."""
    e = velocity_error(log)[:, 2]
    t = log.control_t
    before, after = _window(t, t_fault - 1.0, t_fault), _window(t, t_fault, t_fault + HEAVE_LOSS_S)
    if not after.any() or t[-1] < t_fault + HEAVE_LOSS_S - 0.01:
        return None
    demand = control(log, "vz_ref")[after][0]
    if demand == 0.0:
        raise ValueError(f"{log.source}: no heave demand at the fault step t = {t_fault} s")
    return float(100.0 * np.abs(e[after] - e[before].mean()).max() / abs(demand))


def level_end_errors(log: FlightLog, after: float = 0.0) -> list[float]:
    """|mean heave error| [m/s] over the last second of every heave level that ends after `after` [s]."""
    ref = control(log, "vz_ref")
    t = log.control_t
    changes = list(t[np.flatnonzero(np.diff(ref) != 0) + 1]) + [float(t[-1]) + 0.004]
    e = velocity_error(log)[:, 2]
    return [abs(float(e[_window(t, end - 1.0, end)].mean())) for end in changes if end > after and end > 1.0]


def fault_intervals(flight: Flight, motor: int = 3) -> list[tuple[float, float]]:
    """Intervals [s] over which `motor` is truly not healthy."""
    out, start = [], None
    end = float(flight.log.t[-1])
    for t, kinds in flight.log.fault_events:
        faulty = kinds[motor - 1] != "healthy"
        if faulty and start is None:
            start = t
        elif not faulty and start is not None:
            out.append((start, t))
            start = None
    if start is not None:
        out.append((start, end))
    return out


def faulty_mean(flight: Flight, values: np.ndarray, settle: float, min_length: float = 0.0) -> float:
    """Mean of per-sample `values` over every fault interval of motor 3 at least `min_length` long, `settle` [s] after its start."""
    t = flight.log.t[: values.shape[0]]
    mask = np.zeros(t.shape, dtype=bool)
    for start, end in fault_intervals(flight):
        if end - start >= min_length:
            mask |= _window(t, start + settle, end)
    return float(values[mask].mean())


def fault_free_switch_rate(flight: Flight) -> float:
    """Controller-index changes per second over the fault-free time of motor 3."""
    t = flight.log.control_t
    free = np.ones(t.shape, dtype=bool)
    for start, end in fault_intervals(flight):
        free &= ~_window(t, start, end)
    times = switch_times(flight.log)
    inside = sum(1 for s in times if free[int(np.searchsorted(t, s))])
    dt = float(np.median(np.diff(t)))
    return inside / (free.sum() * dt)


def latencies(flight: Flight, event: str, switch: bool = True) -> list[float | None]:
    """Controller-switch (or, with `switch` False, detector-decision) latency [s] of every `event` ("onset", "recovery")."""
    return [e.switch_latency_s if switch else e.latency_s for e in flight.kpis.events if e.event == event]


def worst(values: Sequence[float | None]) -> float | None:
    """The largest value, None if any is None (a missed event) or there is none."""
    if not values or any(v is None for v in values):
        return None
    return float(max(values))


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def command_activity(flight: Flight, motor: int) -> float:
    """RMS sample-to-sample change of `motor`'s demand over the fault intervals [N] (chattering on the force)."""
    log = flight.log
    diff = np.abs(np.diff(log.commands[:, motor - 1]))
    t = log.command_t[1:]
    mask = np.zeros(t.shape, dtype=bool)
    for start, end in fault_intervals(flight):
        mask |= _window(t, start, end)
    return rms(diff[mask])


# --- the claims -------------------------------------------------------------------------------

ILOC, ILOC_NONE, ILOC_HEALTHY, ILOC_FDD = "iloc_switched", "iloc_no_reinit", "iloc_healthy_only", "iloc_detector"
ILOM, ILOM_NONE = "ilom_switched", "ilom_no_reinit"
HINF, H2, CONSTANT = "loe_hinf_min", "loe_h2_min", "loe_constant_h2"
HINF_RELAXED, H2_RELAXED, OUTPUT = "loe_hinf_relaxed", "loe_h2_relaxed", "loe_output_feedback"
# The min-switching flights with the plain rule (no hysteresis band): the relaxed rule's reference (Figs. 7.15-7.16).
HINF_PLAIN, H2_PLAIN = "loe_hinf_min_plain", "loe_h2_min_plain"
#: The thesis's T_D [s] (6.4.2).
T_D = {"iloc": 0.5, "ilom": 0.1}


def _log(flights: Flights, name: str) -> FlightLog:
    return flights[name].log


def _peak_magnitude(flights: Flights, name: str, column: int, start: float, end: float) -> float | None:
    peak = signed_peak(_log(flights, name), column, start, end)
    return None if peak is None else abs(peak[0])


def _before_loss(flights: Flights, name: str, column: int, end: float, scale: float = 1.0) -> float:
    return extreme(_log(flights, name), column, end, lowest=True, scale=scale)


def _tilt_max(flights: Flights, name: str) -> float:
    log = _log(flights, name)
    return float(np.degrees(np.hypot(log.truth[:, 0], log.truth[:, 1])).max())


def _yaw_rate_ratio(flights: Flights) -> float:
    """Mean |psi'| while climbing or landing under LOC over mean |psi'| while hovering under LOC (switched ILOC)."""
    flight = flights[ILOC]
    r = np.abs(np.degrees(flight.log.truth[:, 5]))
    t = flight.log.t
    moving = _window(t, 6.0, 15.0) | _window(t, 32.0, 40.0)
    hover = _window(t, 17.0, 21.0) | _window(t, 25.0, 28.0)
    return float(r[moving].mean() / r[hover].mean())


def _force_mean(flights: Flights, name: str, motors: Sequence[int], start: float, end: float) -> float:
    log = _log(flights, name)
    return float(log.rotor_forces[_window(log.t, start, end)][:, [m - 1 for m in motors]].mean())


def _f1_f3_gap(flights: Flights) -> float:
    log = _log(flights, ILOC)
    w = _window(log.t, 6.0, 15.0)
    return float(abs(log.rotor_forces[w, 0].mean() - log.rotor_forces[w, 2].mean()))


def _recovery_worst(flights: Flights) -> float | None:
    events = flights[ILOM].kpis.events
    return worst([e.recovery_s for e in events])


def _spin(flights: Flights) -> float:
    flight = flights[ILOM]
    r = np.degrees(flight.log.truth[:, 5])
    t = flight.log.t
    mask = np.zeros(t.shape, dtype=bool)
    for start, end in fault_intervals(flight):
        if end - start >= 5.0:
            mask |= _window(t, end - 2.0, end)
    return float(abs(r[mask].mean()))


def _lateral_rms_ratio(flights: Flights, a: str, b: str, start: float = 0.0, end: float = math.inf) -> float:
    la, lb = _log(flights, a), _log(flights, b)
    wa, wb = _window(la.control_t, start, end), _window(lb.control_t, start, end)
    return rms(velocity_error(la)[wa, 0]) / rms(velocity_error(lb)[wb, 0])


def _at(flights: Flights, name: str, column: int, t0: float, half: float = 0.5) -> float | None:
    log = _log(flights, name)
    if log.t[-1] < t0 + half:
        return None
    return float(np.abs(log.truth[_window(log.t, t0 - half, t0 + half), column]).mean())


def _switch_ratio(flights: Flights, a: str, b: str) -> float | None:
    ka, kb = flights[a].kpis.switching, flights[b].kpis.switching
    if ka is None or kb is None or kb.count == 0:
        return None
    return ka.count / kb.count


def _y_peak_ratio(flights: Flights) -> float | None:
    a, b = _peak_magnitude(flights, ILOM, 10, 114.0, 116.0), _peak_magnitude(flights, ILOM_NONE, 10, 114.0, 116.0)
    return None if a is None or b is None else a / b


def _f3_chatter_ratio(flights: Flights, name: str) -> float:
    others = np.mean([command_activity(flights[name], m) for m in (1, 2, 4)])
    return command_activity(flights[name], 3) / others


def _time_of_x_peak(flights: Flights) -> float | None:
    log = _log(flights, ILOM)
    w = _window(log.t, 20.0, 22.0)
    if not w.any():
        return None
    return float(log.t[w][int(np.argmin(log.truth[w, 9]))])


def _x_min_onset(flights: Flights) -> float:
    log = _log(flights, ILOM)
    return float(log.truth[_window(log.t, 20.0, 22.0), 9].min())


_FIGURE = "Fig."
_HEALTHY_HOLDS = (
    "Our healthy-mode controller alone holds the vehicle with motor 3 stuck at its hover force: the stuck motor "
    "keeps its trim, and the healthy loop tolerates the lost authority at this reference (see the healthy-only "
    "flight below and Fig. 6.17). The thesis's divergence is not reproduced."
)
_CHATTER = (
    "The plain rule (7.12)/(7.69) picks, every period, the gain of the smaller Lyapunov value of the measured state; "
    "near the origin the values are close and the sensor noise flips the choice (~90 and ~16 switches/s). The shipped "
    "flights run it with the hysteresis band of their ch7_switching_hysteresis, certified when the design loads "
    "(quad_control.min_switching); a band that no longer meets the target needs widening, if its certificate allows "
    "(quad_bringup/test/test_flight_ch7.py)."
)
_NOT_FLOWN = (
    "Not flown: the flight controller runs chapter-6 output feedback on its own models and chapter-7 state feedback; "
    "this design's controller poles (-22136 and -3606 rad/s) are far beyond the 250 Hz loop's Nyquist rate "
    "(785 rad/s), and its sampled loop with the rotor lag is unstable (quad_control/test/test_ch7_inner_loop.py)."
)
_WITHIN_20 = Target("within", rel=0.2)

CLAIMS: tuple[Claim, ...] = (
    # --- 6.6.1: intermittent loss of control of motor 3, T_D = 500 ms --------------------------------
    Claim(
        "iloc_switch_delay",
        "6.6.1",
        "6.13",
        "the controller follows the LOC mode T_D = 500 ms late (ideal FDD)",
        0.5,
        "s",
        lambda f: worst(latencies(f[ILOC], "onset") + latencies(f[ILOC], "recovery")),
        Target("within", abs_tol=0.005),
        "largest controller-switch latency over every LOC change, ideal FDD with T_D = 0.5 s",
    ),
    Claim(
        "iloc_decision_delay",
        "6.6.1",
        "6.13",
        "fault information is available T_D = 500 ms after each LOC change",
        0.5,
        "s",
        lambda f: worst(latencies(f[ILOC_FDD], "onset", switch=False) + latencies(f[ILOC_FDD], "recovery", switch=False)),
        Target("at_most", bound=0.5, better="lower"),
        "largest decision latency of the residual detector over every LOC change (a change never decided counts as missed)",
        "A motor stuck at its hover force delivers what a healthy one would at hover, so its residual stays small "
        "until the demand moves away from it: the residual detector misses, or decides late, the LOC changes of "
        "this profile. Needed from the detector: a stuck motor decided within T_D, and its return (e.g. by probing "
        "the stuck motor's demand, as ILOM's probe force does for a lost one).",
    ),
    Claim(
        "iloc_heave_tracking",
        "6.6.1",
        "6.14",
        "switched recovery: perfect heave tracking",
        None,
        "m/s",
        lambda f: max(level_end_errors(_log(f, ILOC))),
        Target("at_most", bound=0.05),
        "largest |mean heave error| over the last second of each heave level, switched",
    ),
    Claim(
        "iloc_x_tracking",
        "6.6.1",
        "6.15",
        "switched recovery tracks the zero x' demand effectively",
        None,
        "m/s",
        lambda f: float(np.abs(velocity_error(_log(f, ILOC))[:, 0]).max()),
        Target("at_most", bound=0.5),
        "largest |x'| of the switched flight (the thesis's healthy-only reaches 11 m/s)",
    ),
    Claim(
        "iloc_healthy_x",
        "6.6.1",
        "6.15",
        "healthy-only: x' reaches -11 m/s at t = 20 s",
        -11.0,
        "m/s",
        lambda f: _before_loss(f, ILOC_HEALTHY, 9, 20.0),
        Target("at_most", bound=-11.0 * 0.8),
        "lowest x' of the healthy-only flight up to 20 s (or its loss)",
        _HEALTHY_HOLDS,
    ),
    Claim(
        "iloc_healthy_pitch",
        "6.6.1",
        "6.17(b)",
        "healthy-only: pitch reaches -60 deg at t = 20 s, would crash",
        -60.0,
        "deg",
        lambda f: _before_loss(f, ILOC_HEALTHY, 1, 20.0, scale=180.0 / math.pi),
        Target("at_most", bound=-60.0 * 0.8),
        "lowest pitch of the healthy-only flight up to 20 s (or its loss)",
        _HEALTHY_HOLDS,
    ),
    Claim(
        "iloc_healthy_y17",
        "6.6.1",
        "6.16",
        "healthy-only: y' reaches 1.1 m/s at t = 17 s (1 at 21 s, -1.3 at 33 s)",
        1.1,
        "m/s",
        lambda f: _at(f, ILOC_HEALTHY, 10, 17.0),
        _WITHIN_20,
        "mean |y'| of the healthy-only flight over 16.5-17.5 s",
        _HEALTHY_HOLDS,
    ),
    Claim(
        "iloc_switched_tilt",
        "6.6.1",
        "6.17(a-b)",
        "switched recovery: roll and pitch remain small",
        None,
        "deg",
        lambda f: _tilt_max(f, ILOC),
        Target("at_most", bound=5.0),
        "largest tilt sqrt(phi^2 + theta^2) of the switched flight",
    ),
    Claim(
        "iloc_psi_with_heave",
        "6.6.1",
        "6.17(c)",
        "psi rotates as the heave velocity changes and settles when z' = 0",
        None,
        "-",
        _yaw_rate_ratio,
        Target("at_least", bound=3.0),
        "mean |r| while climbing or landing under LOC over mean |r| while hovering under LOC, switched",
    ),
    Claim(
        "iloc_f24_climb",
        "6.6.1",
        "6.18",
        "f2 and f4 above 1.15 N between 5 and 16 s (climb under LOC)",
        1.15,
        "N",
        lambda f: _force_mean(f, ILOC, (2, 4), 6.0, 15.0),
        Target("at_least", bound=HOVER_FORCE_N),
        "mean delivered f2, f4 over 6-15 s, switched",
    ),
    Claim(
        "iloc_f1_f3",
        "6.6.1",
        "6.18",
        "f1 equalised to f3 between 5 and 16 s",
        0.0,
        "N",
        _f1_f3_gap,
        Target("at_most", bound=0.02),
        "|mean f1 - mean f3| over 6-15 s, switched",
    ),
    Claim(
        "iloc_f24_land",
        "6.6.1",
        "6.18",
        "f2 and f4 below 1.15 N from t = 30 s (landing under LOC)",
        1.15,
        "N",
        lambda f: _force_mean(f, ILOC, (2, 4), 32.0, 40.0),
        Target("at_most", bound=HOVER_FORCE_N),
        "mean delivered f2, f4 over 32-40 s, switched",
    ),
    # --- 6.6.2: intermittent loss of motor 3, T_D = 100 ms --------------------------------------------
    Claim(
        "ilom_no_reinit_stable",
        "6.6.2",
        "6.19(a)",
        "without (6.61) the switched scheme still preserves stability",
        None,
        "deg",
        lambda f: None if f[ILOM_NONE].lost_at is not None else _tilt_max(f, ILOM_NONE),
        Target("at_most", bound=30.0),
        "largest tilt of the flight without (6.61) (None if lost)",
    ),
    Claim(
        "ilom_heave_110",
        "6.6.2",
        "6.19",
        "(6.61) improves the heave response by 70 % at t = 110 s",
        70.0,
        "%",
        lambda f: transient_cut(_log(f, ILOM), _log(f, ILOM_NONE), 0, only=(110.0,)),
        Target("at_least", bound=50.0, rel=0.2, better="higher"),
        "cut of the heave IAE over the second after the switch following the return at 110 s, with vs without (6.61)",
        "The heave dip at a return is the rotors' (the seed's rotor-speed lag): the two rotors that carried the "
        "vehicle lose force fast while the other two restart from rest, whatever the controller state. (6.61) "
        "as specified matches the controller outputs, i.e. the force deviations about each mode's trim, not the "
        "delivered forces (trim included), which is what the rotors' lag acts on.",
    ),
    Claim(
        "ilom_heave_all",
        "6.6.2",
        "6.19",
        "similar improvements during the other switching transients (heave)",
        70.0,
        "%",
        lambda f: transient_cut(_log(f, ILOM), _log(f, ILOM_NONE), 0),
        Target("at_least", bound=50.0, rel=0.2, better="higher"),
        "cut of the summed heave IAE over the second after every switch, with vs without (6.61)",
        "As at 110 s: at a loss the transient is the lost rotor's torque during the detection delay (the opposite "
        "rotor cannot be stopped faster than its speed lag), the same for any controller state; at a return, the "
        "rotor asymmetry above.",
    ),
    Claim(
        "ilom_lateral_all",
        "6.6.2",
        "6.20-6.21",
        "(6.61) improves the switching transients (x', y')",
        70.0,
        "%",
        lambda f: transient_cut(_log(f, ILOM), _log(f, ILOM_NONE), 1),
        Target("at_least", bound=50.0, rel=0.2, better="higher"),
        "cut of the summed lateral IAE (|x'| + |y'| error) over the second after every switch, with vs without (6.61)",
        "See the two rows above: the lateral transient follows the tilt impulse of the loss, set by the detection "
        "delay and the rotor lag, not by the controller state.",
    ),
    Claim(
        "ilom_x_onset",
        "6.6.2",
        "6.20(b)",
        "x' reaches -0.5 m/s at t = 20.7 s (with (6.61))",
        -0.5,
        "m/s",
        _x_min_onset,
        _WITHIN_20,
        "lowest x' over 20-22 s, with (6.61)",
    ),
    Claim("ilom_x_onset_time", "6.6.2", "6.20(b)", "... at t = 20.7 s", 20.7, "s", _time_of_x_peak, Target("within", abs_tol=0.2), "time of that lowest x'"),
    Claim(
        "ilom_x_no_reinit_oscillation",
        "6.6.2",
        "6.20(a)",
        "without (6.61) switching causes larger x' oscillations",
        None,
        "-",
        lambda f: _lateral_rms_ratio(f, ILOM_NONE, ILOM),
        Target("at_least", bound=1.0),
        "RMS x' error without (6.61) over RMS x' error with it",
    ),
    Claim(
        "ilom_y_114",
        "6.6.2",
        "6.21(b)",
        "y' reaches -0.4 m/s at t = 114.7 s with (6.61)",
        0.4,
        "m/s",
        lambda f: _peak_magnitude(f, ILOM, 10, 114.0, 116.0),
        Target("within", rel=0.2, better="lower"),
        "largest |y'| over 114-116 s, with (6.61) (its sign depends on the heading at the loss, which the spin before it sets)",
    ),
    Claim(
        "ilom_y_114_none",
        "6.6.2",
        "6.21(a)",
        "... instead of -0.96 m/s without (6.61)",
        0.96,
        "m/s",
        lambda f: _peak_magnitude(f, ILOM_NONE, 10, 114.0, 116.0),
        _WITHIN_20,
        "largest |y'| over 114-116 s, without (6.61)",
        "Our flight without (6.61) is as good as with it at this loss: the transient is set by the physics of the "
        "loss (see the IAE rows), so the comparison baseline does not degrade as the thesis's does.",
    ),
    Claim(
        "ilom_y_ratio",
        "6.6.2",
        "6.21",
        "(6.61) reduces that y' peak to 0.4 / 0.96 = 0.42 of its value",
        0.42,
        "-",
        _y_peak_ratio,
        Target("within", rel=0.2, better="lower"),
        "ratio of the two peaks above",
    ),
    Claim(
        "ilom_spin",
        "6.6.2",
        "6.23(c)",
        "r tracks r_ref switching between 0 and 172 deg/s",
        172.0,
        "deg/s",
        _spin,
        Target("within", rel=0.05),
        "mean |r| over the last 2 s of every loss lasting >= 5 s",
    ),
    Claim(
        "ilom_onset_delay",
        "6.6.2",
        "6.22",
        "the controller switches 40 ms after a loss (zoom of Fig. 6.22; T_D = 100 ms)",
        0.04,
        "s",
        lambda f: worst(latencies(f[ILOM], "onset")),
        Target("at_most", bound=T_D["ilom"], rel=0.2, better="lower"),
        "largest controller-switch latency after a loss",
    ),
    Claim(
        "ilom_recovery_delay",
        "6.6.2",
        "6.22",
        "the controller switches 90 ms after a return (T_D = 100 ms)",
        0.09,
        "s",
        lambda f: worst(latencies(f[ILOM], "recovery")),
        Target("at_most", bound=T_D["ilom"], rel=0.2, better="lower"),
        "largest controller-switch latency after a return",
        "The residual detector decides a return once the restarting rotor's force has risen (its speed lags by "
        "0.2 s) and its estimate followed: 120-170 ms. Needed from the detector: returns decided within T_D.",
    ),
    Claim(
        "ilom_f1_zero",
        "6.6.2",
        "6.24",
        "f1 is reduced to zero when M3 fails",
        0.0,
        "N",
        lambda f: faulty_mean(f[ILOM], f[ILOM].log.rotor_forces[:, 0], 1.0),
        Target("at_most", bound=0.05),
        "mean delivered f1 over every loss, from 1 s after it",
    ),
    Claim(
        "ilom_f24_carry",
        "6.6.2",
        "6.24",
        "M2 and M4 compensate for the weight",
        1.0,
        "-",
        lambda f: faulty_mean(f[ILOM], f[ILOM].log.rotor_forces[:, [1, 3]].sum(axis=1), 1.0) / (4.0 * HOVER_FORCE_N),
        Target("within", rel=0.05),
        "mean (f2 + f4) / (m g) over every loss, from 1 s after it",
    ),
    Claim(
        "ilom_roll_pitch_zero",
        "6.6.2",
        "6.23(a-b)",
        "roll and pitch oscillate about zero",
        0.0,
        "deg",
        lambda f: max(abs(faulty_mean(f[ILOM], np.degrees(f[ILOM].log.truth[:, i]), 2.0)) for i in (0, 1)),
        Target("at_most", bound=1.0),
        "largest |mean phi|, |mean theta| over every loss, from 2 s after it",
    ),
    Claim(
        "ilom_recovery",
        "6.6.2",
        "6.19-6.21",
        "overall tracking performance is maintained",
        None,
        "s",
        _recovery_worst,
        Target("at_most", bound=3.0),
        "largest time from a fault change until the velocity error stays within 0.1 m/s for 1 s (a change never "
        "recovered from before the next counts as not reached)",
        "After a loss the vehicle starts to spin at 3 rad/s with a tilt the detection delay has put in; the outer "
        "loop (bandwidth-separated from the inner loop, 6.3.3) takes several seconds to bring the velocity error "
        "inside 0.1 m/s.",
    ),
    # --- 7.6: time-varying loss of effectiveness of motor 3, no detector ------------------------------
    Claim(
        "ch7_constant_032",
        "7.6",
        "7.11(a)",
        "constant H2: the small fault LOE 0.1 at t = 32 s degrades heave by 4 %",
        4.0,
        "%",
        lambda f: heave_loss(_log(f, CONSTANT), 32.0),
        Target("within", rel=0.2, abs_tol=1.0, better="lower"),
        "heave loss at 32 s, constant H2",
        "Our constant gain is not the thesis's: the weights that reproduce its H2 norm 2.82 give a gain that turns "
        "the sensor noise into bang-bang on motor 3 and loses the vehicle 2.1 s into the flight, so the committed "
        "one uses the healthy-mode weights (quad_control/gains/REPORT.md). It holds the attitude, but under each "
        "loss of effectiveness the rotors do not deliver the thrust the outer loop asks for (0.7-1.1 N short): on "
        "the shipped loe_* scenarios its heave error RMS is 0.88 m/s, the switched designs' 0.15 m/s.",
    ),
    Claim(
        "ch7_hinf_010",
        "7.6",
        "7.11(a)",
        "switched H-inf: zero deterioration at t = 10 s (LOE 0.4)",
        0.0,
        "%",
        lambda f: heave_loss(_log(f, HINF), 10.0),
        Target("at_most", bound=10.0),
        "heave loss at 10 s, switched H-inf (min)",
    ),
    Claim(
        "ch7_h2_010",
        "7.6",
        "7.11(a)",
        "switched H2: zero deterioration at t = 10 s (LOE 0.4)",
        0.0,
        "%",
        lambda f: heave_loss(_log(f, H2), 10.0),
        Target("at_most", bound=10.0),
        "heave loss at 10 s, switched H2 (min)",
    ),
    Claim(
        "ch7_hinf_040",
        "7.6",
        "7.11(a)",
        "switched H-inf: very small degradation at LOE 0.5 (t = 40 s)",
        None,
        "%",
        lambda f: heave_loss(_log(f, HINF), 40.0),
        Target("at_most", bound=10.0),
        "heave loss at 40 s, switched H-inf (min)",
    ),
    Claim(
        "ch7_h2_040",
        "7.6",
        "7.11(a)",
        "switched H2: very small degradation at LOE 0.5 (t = 40 s)",
        None,
        "%",
        lambda f: heave_loss(_log(f, H2), 40.0),
        Target("at_most", bound=10.0),
        "heave loss at 40 s, switched H2 (min)",
    ),
    Claim(
        "ch7_constant_x",
        "7.6",
        "7.11(b)",
        "constant H2: x' reaches 0.2 m/s (t = 44 s)",
        0.2,
        "m/s",
        lambda f: _peak_magnitude(f, CONSTANT, 9, 40.0, 48.0),
        Target("within", rel=0.2, better="lower"),
        "largest |x'| over 40-48 s, constant H2",
    ),
    Claim(
        "ch7_hinf_x",
        "7.6",
        "7.11(b)",
        "switched H-inf: x' reaches 0.01 m/s at t = 44 s",
        0.01,
        "m/s",
        lambda f: _at(f, HINF, 9, 44.0),
        Target("within", rel=0.2, abs_tol=0.005, better="lower"),
        "mean |x'| over 43.5-44.5 s, switched H-inf (min)",
    ),
    Claim(
        "ch7_constant_y",
        "7.6",
        "7.11(c)",
        "constant H2: y' reaches 0.03 m/s at t = 10 s",
        0.03,
        "m/s",
        lambda f: _peak_magnitude(f, CONSTANT, 10, 10.0, 12.0),
        Target("within", rel=0.2, abs_tol=0.005, better="lower"),
        "largest |y'| over 10-12 s, constant H2",
    ),
    Claim(
        "ch7_hinf_vs_h2_y",
        "7.6",
        "7.11(c)",
        "switched H-inf tracks y' better than switched H2 (almost zero error)",
        None,
        "-",
        lambda f: _lateral_rms_ratio_axis(f, HINF, H2, 1),
        Target("at_most", bound=1.0),
        "RMS y' error of switched H-inf over that of switched H2",
    ),
    Claim(
        "ch7_hinf_chatter_free",
        "7.6",
        "7.12",
        "switched H-inf (min): not much chattering in the fault-free case",
        None,
        "1/s",
        lambda f: fault_free_switch_rate(f[HINF]),
        Target("at_most", bound=1.0),
        "switches per second over the fault-free time (the scenario's rule: min with its ch7_switching_hysteresis band)",
        _CHATTER,
    ),
    Claim(
        "ch7_h2_chatter_free",
        "7.6",
        "7.13",
        "switched H2 (min): not much chattering in the fault-free case",
        None,
        "1/s",
        lambda f: fault_free_switch_rate(f[H2]),
        Target("at_most", bound=1.0),
        "switches per second over the fault-free time (the scenario's rule: min with its ch7_switching_hysteresis band)",
        _CHATTER,
    ),
    Claim(
        "ch7_f3_chatter",
        "7.6",
        "7.12-7.13",
        "with faults, motor 3's output chatters more than the others",
        None,
        "-",
        lambda f: _f3_chatter_ratio(f, HINF),
        Target("at_least", bound=1.0),
        "RMS sample-to-sample change of the f3 demand over that of f1, f2, f4 (mean), during the LOE, switched H-inf",
    ),
    Claim(
        "ch7_relaxed_hinf_010",
        "7.6",
        "7.14(a)",
        "relaxed H-inf: heave deteriorates by 10 % at t = 10 s (LOE 0.4)",
        10.0,
        "%",
        lambda f: heave_loss(_log(f, HINF_RELAXED), 10.0),
        Target("within", rel=0.2, better="lower"),
        "heave loss at 10 s",
    ),
    Claim(
        "ch7_relaxed_hinf_040",
        "7.6",
        "7.14(a)",
        "... and by 10 % at t = 40 s (LOE 0.5)",
        10.0,
        "%",
        lambda f: heave_loss(_log(f, HINF_RELAXED), 40.0),
        Target("within", rel=0.2, better="lower"),
        "heave loss at 40 s",
    ),
    Claim(
        "ch7_relaxed_h2_010",
        "7.6",
        "7.14(a)",
        "relaxed H2: deterioration below 6 % at t = 10 s",
        6.0,
        "%",
        lambda f: heave_loss(_log(f, H2_RELAXED), 10.0),
        Target("at_most", bound=6.0, rel=0.2, better="lower"),
        "heave loss at 10 s",
    ),
    Claim(
        "ch7_relaxed_h2_040",
        "7.6",
        "7.14(a)",
        "... and below 6 % at t = 40 s",
        6.0,
        "%",
        lambda f: heave_loss(_log(f, H2_RELAXED), 40.0),
        Target("at_most", bound=6.0, rel=0.2, better="lower"),
        "heave loss at 40 s",
    ),
    Claim(
        "ch7_relaxed_h2_x",
        "7.6",
        "7.14(b)",
        "relaxed H2: x' oscillates around 0.05 m/s",
        0.05,
        "m/s",
        lambda f: rms(velocity_error(_log(f, H2_RELAXED))[_window(_log(f, H2_RELAXED).control_t, 10.0, 50.0), 0]),
        Target("within", rel=0.2, abs_tol=0.01, better="lower"),
        "RMS x' error over 10-50 s, relaxed H2",
    ),
    Claim(
        "ch7_relaxed_x_order",
        "7.6",
        "7.14(b)",
        "relaxed H-inf regulates x' better than relaxed H2",
        None,
        "-",
        lambda f: _lateral_rms_ratio(f, HINF_RELAXED, H2_RELAXED, 10.0, 50.0),
        Target("at_most", bound=1.0),
        "RMS x' error of relaxed H-inf over relaxed H2, 10-50 s",
    ),
    Claim(
        "ch7_relaxed_chatter_hinf",
        "7.6",
        "7.15",
        "the relaxed rule significantly reduces the chattering (H-inf)",
        None,
        "-",
        lambda f: _switch_ratio(f, HINF_RELAXED, HINF_PLAIN),
        Target("at_most", bound=0.5),
        "switches of relaxed H-inf over switches of min-switching H-inf with the plain rule (7.12), no hysteresis band",
    ),
    Claim(
        "ch7_relaxed_chatter_h2",
        "7.6",
        "7.16",
        "the relaxed rule significantly reduces the chattering (H2)",
        None,
        "-",
        lambda f: _switch_ratio(f, H2_RELAXED, H2_PLAIN),
        Target("at_most", bound=0.5),
        "switches of relaxed H2 over switches of min-switching H2 with the plain rule (7.69), no hysteresis band",
    ),
    Claim(
        "ch7_output_heave",
        "7.6",
        "7.17(a)",
        "output feedback: the heave velocity is tracked well",
        None,
        "m/s",
        lambda f: max(level_end_errors(_log(f, OUTPUT))),
        Target("at_most", bound=0.1),
        "largest |mean heave error| over the last second of each heave level, output feedback",
        _NOT_FLOWN,
    ),
    Claim(
        "ch7_output_x",
        "7.6",
        "7.17(b)",
        "output feedback: x' tracking somewhat worse than state feedback",
        None,
        "-",
        lambda f: _lateral_rms_ratio(f, OUTPUT, HINF),
        Target("at_least", bound=1.0),
        "RMS x' error of output feedback over switched H-inf state feedback",
        _NOT_FLOWN,
    ),
    Claim(
        "ch7_output_y",
        "7.6",
        "7.17(c)",
        "output feedback: the y' demand is tracked well",
        None,
        "m/s",
        lambda f: float(np.abs(velocity_error(_log(f, OUTPUT))[:, 1]).max()),
        Target("at_most", bound=0.1),
        "largest |y'| error, output feedback",
        _NOT_FLOWN,
    ),
    Claim(
        "ch7_output_chatter",
        "7.6",
        "7.18",
        "output feedback: chattering on the forces (min-switching)",
        None,
        "1/s",
        lambda f: (lambda k: None if k is None else k.per_s)(f[OUTPUT].kpis.switching),
        Target("at_least", bound=0.1),
        "switches per second of the output-feedback flight",
        _NOT_FLOWN,
    ),
)


def _lateral_rms_ratio_axis(flights: Flights, a: str, b: str, axis: int) -> float:
    la, lb = _log(flights, a), _log(flights, b)
    return rms(velocity_error(la)[:, axis]) / rms(velocity_error(lb)[:, axis])


#: The readings of what the thesis leaves unprinted (each scenario file repeats its own).
READINGS = (
    "Fig. 6.13's LOC profile: motor 3 stuck at its hover force m g / 4 over 5-21, 24-28 and 31-40 s. The linear model "
    "(6.6) has B_g2 = B_g1 lambda_f with k_3 = 0, so the stuck motor keeps its trim; the text has the fault acting "
    "through the climb (5-16 s) and the landing (from 30 s), the healthy-only vehicle diverging from 5 s to 20 s; "
    "the gaps are 3 s and the average dwell 7 s, above T_a*.",
    "Fig. 6.14's heave demand: climb at 0.5 m/s over 5-15 s, hover, land at -0.5 m/s from 30 s (6.6.1 gives 0.5 m/s "
    "and the times 5, 15/16 and 30 s). The FDD of the flight claims is the thesis's assumption (6.4.2): the true "
    "fault, T_D = 0.5 s late (`ideal_detector_delay_s`); the detection claim is flown with our residual detector.",
    "Fig. 6.22's profile is the one 6.6.2 prints (motor 3 off 20-39, 45-60, 75-85, 92-104, 107-110, 114-120 s). "
    "The FDD is our residual detector, publishing a decision as soon as it is made (a loss in 25-30 ms, the "
    "thesis's zoom shows 40 ms).",
    "Fig. 6.19's heave demand: levels of 0 and +-0.5 m/s (the magnitude of 6.6.1), changing at 10, 30, 50, 70, 89 "
    "and 100 s: climb over the losses at 20 and 92 s, descend over the return at 60 s, hover elsewhere; no level "
    "changes within 3 s after a fault switch.",
    "Fig. 7.10's LOE profile: steps LOE 0.4 at 10 s, 0 from 25 s, 0.1 at 32 s, 0.5 from 40 s to the end (7.6 names "
    "the three levels and times; the return to fault-free at 25 s is ours: 0.1 at 32 s is called a new small "
    "fault).",
    "Fig. 7.11(a)'s heave demand: +0.5 m/s from 2 s, -0.5 m/s from 17 s, +0.5 m/s from 28 s, hover from 46 s, so "
    "every fault step meets a demand held for >= 4 s; a heave loss is the largest change of the heave error over "
    "4 s after the step, in per cent of the demand.",
    "Chapter-6 weights (not printed): 5.2.1's first-order weights, orders within the thesis's (4 for ILOC, 8 for "
    "ILOM); see quad_control/designs.yaml and gains/REPORT.md.",
)

#: Scenario names every claim reads.
SCENARIOS = (ILOC, ILOC_NONE, ILOC_HEALTHY, ILOC_FDD, ILOM, ILOM_NONE, HINF, H2, CONSTANT, HINF_RELAXED, H2_RELAXED, OUTPUT)


def measure_all(flights: Flights) -> dict[str, float | None]:
    """Our value of every claim (None where it cannot be measured, or a flight it reads is missing)."""
    out: dict[str, float | None] = {}
    for claim in CLAIMS:
        try:
            value = claim.measure(flights)
        except KeyError:  # a scenario that could not be flown
            value = None
        out[claim.key] = None if value is None or not math.isfinite(value) else float(value)
    return out


def verdicts(values: Mapping[str, float | None]) -> dict[str, Verdict]:
    """The verdict of every claim for `values` (:func:`measure_all`)."""
    return {c.key: c.target.verdict(values.get(c.key), c.thesis) for c in CLAIMS}


def _number(value: float | None, unit: str) -> str:
    if value is None:
        return "n/a"
    text = f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return f"{text} {unit}" if unit and unit != "-" else text


def _cell(text: str) -> str:
    """`text` as one markdown table cell: its ``|`` (as in ``|x'|``) escaped, so it cannot split the row."""
    return text.replace("|", "\\|")


def fidelity_markdown(values: Mapping[str, float | None], flights: Mapping[str, Mapping[str, object]], readings: Sequence[str], header: str) -> str:
    """The fidelity table: claim | thesis | ours | verdict, by section, then the readings and the flights.

    Parameters
    ----------
    values : mapping
        Our value per claim key (:func:`measure_all`).
    flights : mapping
        Per scenario: ``outcome``, ``duration_s``, ``lost_at_s`` and ``description``.
    readings : sequence of str
        The readings of what the thesis leaves unprinted.
    header : str
        Text above the table (how it was generated).
    """
    judged = verdicts(values)
    counts = {v: sum(1 for k in judged.values() if k is v) for v in Verdict}
    lines = [
        "# Fidelity to the thesis's flight results",
        "",
        header,
        "",
        f"{len(CLAIMS)} claims: " + ", ".join(f"{counts[v]} {v.value}" for v in Verdict) + ".",
        "",
    ]
    titles = {
        "6.6.1": "6.6.1 Intermittent loss of control (ILOC)",
        "6.6.2": "6.6.2 Intermittent loss of motor (ILOM)",
        "7.6": "7.6 Time-varying loss of effectiveness",
    }
    for section, title in titles.items():
        lines += [f"## {title}", "", "| claim | fig. | thesis | ours | target | verdict | measured as |", "|---|---|---|---|---|---|---|"]
        for c in (c for c in CLAIMS if c.section == section):
            verdict = judged[c.key]
            thesis = _number(c.thesis, c.unit) if c.thesis is not None else "(qualitative)"
            note = c.how + (f". **Why:** {c.explanation}" if verdict is Verdict.NOT_REACHED and c.explanation else "")
            cells = (c.statement, c.figure, thesis, _number(values.get(c.key), c.unit), c.target.describe(c.unit if c.unit != "-" else ""), verdict.value, note)
            lines.append("| " + " | ".join(_cell(x) for x in cells) + " |")
        lines.append("")
    lines += ["## Readings of what the thesis does not print", ""] + [f"- {r}" for r in readings] + [""]
    lines += ["## Flights", "", "| scenario | outcome | flown [s] | what |", "|---|---|---|---|"]
    for name, info in flights.items():
        if "error" in info:
            lines.append(f"| `thesis/{name}` | not flown: {_cell(info['error'])} | | {_cell(info['description'])} |")
            continue
        lost = info.get("lost_at_s")
        outcome = f"{info['outcome']}" + (f" at {lost:.2f} s" if lost is not None else "")
        lines.append(f"| `thesis/{name}` | {_cell(outcome)} | {info['duration_s']:.1f} | {_cell(info['description'])} |")
    return "\n".join(lines) + "\n"
