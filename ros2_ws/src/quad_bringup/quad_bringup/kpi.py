"""Key performance indicators of one closed-loop flight, computed from its :class:`FlightLog`.

Pure numpy (no rclpy); :func:`flight_kpis` returns a :class:`FlightKpis`, whose
:meth:`~FlightKpis.to_dict` is the JSON form (SI units, ``null`` for n/a) and whose
:meth:`~FlightKpis.headline` is one row of the cross-run table.

Definitions
-----------
Samples
    The controller's samples are the ``/quad/control/state`` stamps ``control_t``;
    each is paired with the ground-truth sample of the same stamp (to the
    nanosecond); one with no such sample is dropped. ``dt`` is the median spacing of
    the paired samples. KPIs that need the controller's state are ``None`` when
    the bag has none (open-loop runs); those that need the detector's decisions are
    ``None`` without a detector.
Tracking error (per axis)
    ``e_k = truth_k - reference_k`` over all paired samples; ``rms = sqrt(mean(e_k^2))``,
    ``peak = max |e_k|``. Velocity axes vx, vy, vz: world velocity minus
    ``v*_ref`` [m/s]. Attitude axes roll, pitch: Euler angle minus ``roll_ref`` /
    ``pitch_ref`` [rad]; the third channel follows the controller's status key
    ``yaw_reference``: ``"angle"`` gives ``yaw`` = ``psi - yaw_ref`` wrapped to
    [-pi, pi) [rad], ``"rate"`` gives ``yaw_rate`` = ``r - yaw_ref`` [rad/s];
    without the key the channel is ``yaw`` = None.
Fault events
    The true condition of motor m at time t is its kind in the last
    ``/quad/fault_state`` record at or before t ("healthy" before the first). Every
    change of a motor's kind is an event at the record's time ``t_c``: ``"onset"``
    when the new kind is not healthy, ``"recovery"`` when it is healthy (a change
    between two faulty kinds is an onset of the new kind). The event's window runs
    from ``t_c`` to the next change of any motor's kind (``next_change_s``) or the
    end of the flight.

    * detection latency: ``t_d - t_c``, ``t_d`` the first decision stamp in the
      window, at or after ``t_c``, whose flag for motor m equals the new condition
      (True for an onset, False for a recovery); none in the window: ``"missed"``.
    * controller switch latency: time from ``t_c`` to the first change of the
      controller index in the window (None if none).
    * recovery time: ``t_r - t_c``, ``t_r`` the first paired sample in the window
      from which the velocity error's inf-norm ``max(|e_vx|, |e_vy|, |e_vz|)``
      stays within ``band_m_s`` (default 0.1 m/s) on every sample for at least
      ``hold_s`` (default 1 s), the hold ending inside the window. Otherwise
      ``"not_recovered"``, or ``"lost"`` if the window ends with the loss of the
      vehicle.
False alarms, wrong isolations and spurious recoveries
    A rising edge of motor m's decision flag (False to True; a flag True at the
    first decision counts as one) while motor m is healthy is a *false alarm* if
    every motor is healthy then, and a *wrong isolation* if another motor is
    faulty then. Rising edges on a faulty motor are detections. A falling edge
    (True to False) while motor m is still faulty is a *spurious recovery*: the
    controller goes back to its healthy design in the middle of the fault.
Switching
    A switch is a change of the controller index between consecutive controller
    samples: their number (chattering), the number per second of the controller
    samples' span, and the shortest interval between two consecutive switches.
    With a :class:`~quad_control.switching_supervisor.SwitchingCertificate`, the
    violations of :func:`~quad_control.switching_supervisor.audit_switching`, with
    the plant mode 2 ("faulty") on samples where any motor is not healthy and 1
    otherwise (not compared for a state-dependent, chapter-7 certificate).
Saturation and fallback
    ``saturated_s``: ``dt`` times the number of controller samples with at least
    one rotor demand clipped at a force limit (``saturated > 0``);
    ``saturated_fraction``: that number over the number of controller samples;
    ``fallback_s``: ``dt`` times the number of samples on which the detector-free
    fallback flew (``fallback > 0.5``).
Flight
    ``outcome``: the simulator's status value (``completed``, ``vehicle_lost``,
    ``running`` if it stopped early, ``unknown`` without a status), except that a
    flight that *diverged* is ``vehicle_lost`` too: the simulator ends a flight
    whose state leaves its envelope (tilt, speed: ``quad_sim.envelope``), and a
    flight inside it whose velocity error's inf-norm stays above
    ``divergence_m_s`` (default 1 m/s, twice the largest reference step of the
    shipped scenarios) on every controller sample for ``divergence_for_s``
    (default 10 s, the outer loop's settling time of such a step several times
    over) is lost at the start of that stretch.
    ``duration_s``: the last sample's time; ``lost_at_s``: the simulator's
    ``sim_time_s`` when the vehicle was lost, or the start of the diverged
    stretch; ``lost_reason``: why, in one line ("" when not lost);
    ``max_abs_roll_rad``, ``max_abs_pitch_rad``: the largest true |phi|, |theta|;
    ``unrecoverable``: the controller's unrecoverable verdicts (its status key
    ``unrecoverable``: a set of faulty motors no scheme of the flight recovers,
    with the motors and why), "" when none.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, fields, is_dataclass
from enum import Enum

import numpy as np

from quad_bringup.flight_log import FlightLog
from quad_control.switching_supervisor import SwitchingCertificate, SwitchingViolation, audit_switching
from quad_msgs_py.topics import CONTROL_STATE_FIELDS
from quad_sim.faults import FaultKind

#: Settling band of the velocity error's inf-norm [m/s] and how long it must hold [s].
DEFAULT_BAND_M_S = 0.1
DEFAULT_HOLD_S = 1.0
#: Sustained tracking-error bound: the velocity error's inf-norm [m/s] above which, held this long [s], a flight diverged.
DEFAULT_DIVERGENCE_M_S = 1.0
DEFAULT_DIVERGENCE_FOR_S = 10.0

HEALTHY = FaultKind.HEALTHY.value
VELOCITY_AXES = ("vx", "vy", "vz")
_KINDS = frozenset(k.value for k in FaultKind)
_COLUMN = {name: i for i, name in enumerate(CONTROL_STATE_FIELDS)}
_STAMP_NS = 1e9
#: Slack [s] of time comparisons (stamps are whole nanoseconds, read back as float seconds).
_EPS_S = 1e-9
#: The time of each verdict in the controller's ``unrecoverable`` status (quad_control.fault_verdict.Verdict.describe).
_VERDICT_TIME = re.compile(r"(?:^|; )t = (-?[0-9.]+) s: ")


#: Columns of :meth:`FlightKpis.headline` (the cross-run table) and their headers.
HEADLINE_HEADERS = {
    "outcome": "outcome",
    "vz_rms_m_s": "vz RMS [m/s]",
    "vz_peak_m_s": "vz peak [m/s]",
    "vx_rms_m_s": "vx RMS [m/s]",
    "vy_rms_m_s": "vy RMS [m/s]",
    "detection_latency_mean_s": "detection mean [s]",
    "detection_latency_max_s": "detection max [s]",
    "missed_detections": "missed",
    "false_alarms": "false alarms",
    "wrong_isolations": "wrong isolations",
    "spurious_recoveries": "spurious recoveries",
    "switches": "switches",
    "violations": "violations",
    "saturated_s": "saturated [s]",
    "fallback_s": "fallback [s]",
    "recovery_max_s": "recovery max [s]",
    "not_recovered": "not recovered",
}


class KpiError(ValueError):
    """The flight's data cannot give KPIs (inconsistent stamps, unknown values)."""


@dataclass(frozen=True)
class AxisError:
    """Tracking error of one axis.

    Attributes
    ----------
    rms, peak : float
        Root mean square and largest magnitude of the error, in `unit`.
    unit : str
    """

    rms: float
    peak: float
    unit: str


@dataclass(frozen=True)
class FaultEvent:
    """One change of a motor's true condition and how the loop answered it.

    Attributes
    ----------
    motor : int
        1..4.
    t_s : float
        Time of the change [s].
    event : str
        ``"onset"`` (new kind not healthy) or ``"recovery"`` (back to healthy).
    previous, kind : str
        Fault kind before and after.
    next_change_s : float or None
        End of the event's window: the next change of any motor [s] (None: end of flight).
    detection : str
        ``"detected"``, ``"missed"`` or ``"n/a"`` (no detector).
    detected_t_s, latency_s : float or None
        First matching decision stamp [s] and its delay after `t_s` [s].
    switch_latency_s : float or None
        Delay of the first controller-index change [s].
    recovery : str
        ``"recovered"``, ``"not_recovered"``, ``"lost"`` or ``"n/a"`` (no controller state).
    recovery_s : float or None
        Recovery time [s].
    """

    motor: int
    t_s: float
    event: str
    previous: str
    kind: str
    next_change_s: float | None
    detection: str
    detected_t_s: float | None
    latency_s: float | None
    switch_latency_s: float | None
    recovery: str
    recovery_s: float | None


@dataclass(frozen=True)
class Alarm:
    """An edge of a detector flag no fault explains: rising on a healthy motor, or falling on a faulty one.

    Attributes
    ----------
    t_s : float
        Decision stamp [s].
    motor : int
        Flagged motor 1..4.
    faulty_motors : tuple of int
        Motors truly faulty then (empty for a false alarm, not for a wrong isolation).
    """

    t_s: float
    motor: int
    faulty_motors: tuple[int, ...]


@dataclass(frozen=True)
class DetectorKpis:
    """Alarms of the detector that no fault explains.

    Attributes
    ----------
    false_alarms, wrong_isolations : tuple of Alarm
    spurious_recoveries : tuple of Alarm
        The flag of a faulty motor dropped while it was still faulty (``faulty_motors``:
        every motor faulty then).
    """

    false_alarms: tuple[Alarm, ...]
    wrong_isolations: tuple[Alarm, ...]
    spurious_recoveries: tuple[Alarm, ...] = ()


@dataclass(frozen=True)
class SwitchingKpis:
    """The controller's switching signal.

    Attributes
    ----------
    count : int
        Controller-index changes.
    per_s : float or None
        `count` over the controller samples' span [1/s] (None for a zero span).
    min_interval_s : float or None
        Shortest time between consecutive switches [s] (None for fewer than two).
    certificate : str or None
        The audited certificate (:meth:`SwitchingCertificate.describe`), None without one.
    violations : tuple of SwitchingViolation or None
        Audit result, None without a certificate.
    """

    count: int
    per_s: float | None
    min_interval_s: float | None
    certificate: str | None
    violations: tuple[SwitchingViolation, ...] | None


@dataclass(frozen=True)
class FlightKpis:
    """Every KPI of one flight (definitions in the module docstring).

    Attributes
    ----------
    source : str
        The bag.
    outcome : str
    duration_s : float
    lost_at_s : float or None
    max_abs_roll_rad, max_abs_pitch_rad : float
    yaw_reference : str or None
        ``"angle"``, ``"rate"`` or None (unknown).
    velocity_error : mapping of str to AxisError, or None
        By axis vx, vy, vz [m/s].
    attitude_error : mapping of str to AxisError or None, or None
        By axis roll, pitch and yaw [rad] or yaw_rate [rad/s].
    events : tuple of FaultEvent
    detector : DetectorKpis or None
    switching : SwitchingKpis or None
    saturated_s, saturated_fraction, fallback_s : float or None
    band_m_s, hold_s : float
        Recovery band [m/s] and hold time [s] used.
    lost_reason : str
        Why the vehicle was lost ("" when it was not).
    unrecoverable : str
        The controller's unrecoverable verdicts, "; "-separated ("" when none).
    """

    source: str
    outcome: str
    duration_s: float
    lost_at_s: float | None
    max_abs_roll_rad: float
    max_abs_pitch_rad: float
    yaw_reference: str | None
    velocity_error: Mapping[str, AxisError] | None
    attitude_error: Mapping[str, AxisError | None] | None
    events: tuple[FaultEvent, ...]
    detector: DetectorKpis | None
    switching: SwitchingKpis | None
    saturated_s: float | None
    saturated_fraction: float | None
    fallback_s: float | None
    band_m_s: float
    hold_s: float
    lost_reason: str = ""
    unrecoverable: str = ""

    def to_dict(self) -> dict:
        """JSON-ready form: nested dicts and lists, ``None`` for n/a and non-finite numbers."""
        return jsonable(self)

    @property
    def verdict_lead_s(self) -> float | None:
        """How long [s] before the vehicle was lost the first unrecoverable verdict came (negative: after); None without both."""
        times = verdict_times(self.unrecoverable)
        return None if not times or self.lost_at_s is None else self.lost_at_s - times[0]

    def headline(self) -> dict:
        """The cross-run table's row, keys :data:`HEADLINE_HEADERS` in order (None for n/a).

        Detection latencies (mean, max) and the recovery time (max) aggregate over
        every event, onset or recovery, that has one; ``missed_detections`` and
        ``not_recovered`` (including ``lost``) count events.
        """
        latencies = [e.latency_s for e in self.events if e.latency_s is not None]
        recoveries = [e.recovery_s for e in self.events if e.recovery_s is not None]
        vel, sw, det = self.velocity_error, self.switching, self.detector
        return {
            "outcome": self.outcome,
            "vz_rms_m_s": vel["vz"].rms if vel else None,
            "vz_peak_m_s": vel["vz"].peak if vel else None,
            "vx_rms_m_s": vel["vx"].rms if vel else None,
            "vy_rms_m_s": vel["vy"].rms if vel else None,
            "detection_latency_mean_s": float(np.mean(latencies)) if latencies else None,
            "detection_latency_max_s": max(latencies) if latencies else None,
            "missed_detections": sum(e.detection == "missed" for e in self.events) if det else None,
            "false_alarms": len(det.false_alarms) if det else None,
            "wrong_isolations": len(det.wrong_isolations) if det else None,
            "spurious_recoveries": len(det.spurious_recoveries) if det else None,
            "switches": sw.count if sw else None,
            "violations": len(sw.violations) if sw and sw.violations is not None else None,
            "saturated_s": self.saturated_s,
            "fallback_s": self.fallback_s,
            "recovery_max_s": max(recoveries) if recoveries else None,
            "not_recovered": sum(e.recovery in ("not_recovered", "lost") for e in self.events) if vel else None,
        }


def verdict_times(unrecoverable: str) -> list[float]:
    """The times [s] of the verdicts in an ``unrecoverable`` status ("; "-separated ``t = ... s: ...`` lines), in order."""
    return [float(t) for t in _VERDICT_TIME.findall(unrecoverable or "")]


def jsonable(value):
    """`value` with dataclasses and mappings as dicts, tuples as lists, enums as values, inf/nan as None."""
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: jsonable(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


@dataclass(frozen=True)
class _Paired:
    """Controller samples paired with the truth of the same stamp.

    Attributes
    ----------
    t : numpy.ndarray, shape (k,)
        Stamps [s].
    truth : numpy.ndarray, shape (k, 12)
    control : numpy.ndarray, shape (k, 10)
    velocity_error : numpy.ndarray, shape (k, 3)
        True minus reference world velocity [m/s].
    dt : float
        Median spacing [s] (0 for one sample).
    """

    t: np.ndarray
    truth: np.ndarray
    control: np.ndarray
    velocity_error: np.ndarray
    dt: float

    def column(self, name: str) -> np.ndarray:
        """One column of the controller state by its contract name."""
        return self.control[:, _COLUMN[name]]


def _paired(log: FlightLog) -> _Paired | None:
    if log.control.shape[0] == 0:
        return None
    ns_truth = np.round(log.t * _STAMP_NS).astype(np.int64)
    ns_control = np.round(log.control_t * _STAMP_NS).astype(np.int64)
    _, i_truth, i_control = np.intersect1d(ns_truth, ns_control, return_indices=True)
    if i_truth.size == 0:
        raise KpiError(f"{log.source}: no /quad/control/state stamp matches a ground-truth sample")
    t, truth, control = log.t[i_truth], log.truth[i_truth], log.control[i_control]
    velocity_error = truth[:, 9:12] - control[:, [_COLUMN[f"{a}_ref"] for a in VELOCITY_AXES]]
    return _Paired(t, truth, control, velocity_error, _to_ns(float(np.median(np.diff(t)))) if t.size > 1 else 0.0)


def _axis_error(error: np.ndarray, unit: str) -> AxisError:
    return AxisError(rms=float(np.sqrt(np.mean(error**2))), peak=float(np.max(np.abs(error))), unit=unit)


def _yaw_reference(log: FlightLog) -> str | None:
    value = log.node_status.get("quad_control", {}).get("yaw_reference")
    if value not in (None, "angle", "rate"):
        raise KpiError(f"{log.source}: quad_control status key 'yaw_reference' = {value!r}: expected 'angle' or 'rate'")
    return value


def _attitude_error(p: _Paired, yaw_reference: str | None) -> dict[str, AxisError | None]:
    errors = {
        "roll": _axis_error(p.truth[:, 0] - p.column("roll_ref"), "rad"),
        "pitch": _axis_error(p.truth[:, 1] - p.column("pitch_ref"), "rad"),
    }
    if yaw_reference == "angle":
        wrapped = np.mod(p.truth[:, 2] - p.column("yaw_ref") + math.pi, 2 * math.pi) - math.pi
        errors["yaw"] = _axis_error(wrapped, "rad")
    elif yaw_reference == "rate":
        errors["yaw_rate"] = _axis_error(p.truth[:, 5] - p.column("yaw_ref"), "rad/s")
    else:
        errors["yaw"] = None
    return errors


@dataclass(frozen=True)
class _Conditions:
    """The true fault condition over time, from the fault records.

    Attributes
    ----------
    times : numpy.ndarray, shape (E,)
        Record times [s].
    kinds : numpy.ndarray of str, shape (E + 1, 4)
        Kind of motors 1..4 before the first record (healthy) and from each record on.
    """

    times: np.ndarray
    kinds: np.ndarray

    @classmethod
    def of(cls, log: FlightLog) -> _Conditions:
        kinds = [(HEALTHY,) * 4]
        for t, motors in log.fault_events:
            if len(motors) != 4 or not set(motors) <= _KINDS:
                raise KpiError(f"{log.source}: fault state at t = {t:.3f} s is {motors!r}: expected 4 of {sorted(_KINDS)}")
            kinds.append(tuple(motors))
        return cls(np.array([t for t, _ in log.fault_events], dtype=float), np.array(kinds))

    def at(self, t: np.ndarray) -> np.ndarray:
        """Kind of motors 1..4 at each time `t` [s], shape (len(t), 4)."""
        return self.kinds[np.searchsorted(self.times, t + _EPS_S, side="right")]

    def changes(self) -> list[tuple[float, int, str, str]]:
        """(time [s], motor, previous kind, new kind) of every change of a motor's kind."""
        k = self.kinds
        return [(float(self.times[e]), m + 1, str(k[e, m]), str(k[e + 1, m])) for e in range(self.times.size) for m in range(4) if k[e + 1, m] != k[e, m]]


def _inside(stamps: np.ndarray, start: float, end: float) -> np.ndarray:
    """Mask of the stamps in [start, end) [s]."""
    return (stamps >= start - _EPS_S) & (stamps < end - _EPS_S)


def _first(stamps: np.ndarray, start: float, end: float) -> float | None:
    """The first of the increasing `stamps` in [start, end) [s], None if there is none."""
    found = stamps[_inside(stamps, start, end)]
    return float(found[0]) if found.size else None


def _to_ns(seconds: float) -> float:
    """`seconds` rounded to whole nanoseconds (stamps are; this drops float noise of differences)."""
    return round(seconds, 9)


def _since(t: float | None, start: float) -> float | None:
    return None if t is None else _to_ns(t - start)


def _recovery_s(t: np.ndarray, error_inf: np.ndarray, start: float, end: float, band: float, hold: float) -> float | None:
    """Delay after `start` from which `error_inf` stays within `band` for `hold` [s], all inside [start, end)."""
    inside = _inside(t, start, end)
    t, ok = t[inside], error_inf[inside] <= band
    edges = np.flatnonzero(np.diff(np.concatenate(([0], ok.astype(np.int8), [0]))))
    for first, stop in zip(edges[::2], edges[1::2]):  # runs ok[first:stop]
        if t[stop - 1] - t[first] >= hold - _EPS_S:
            return _to_ns(float(t[first] - start))
    return None


def _switch_times(p: _Paired) -> np.ndarray:
    index = p.column("controller")
    return p.t[1:][index[1:] != index[:-1]]


def _detection(log: FlightLog, motor: int, faulty: bool, start: float, end: float) -> tuple[str, float | None]:
    """(status, stamp [s]) of the first decision in [start, end) whose flag for `motor` equals `faulty`."""
    if not log.decisions.shape[0]:
        return "n/a", None
    detected = _first(log.decision_t[log.decisions[:, motor - 1] == faulty], start, end)
    return ("missed" if detected is None else "detected"), detected


def _recovery(t: np.ndarray, error_inf: np.ndarray, start: float, end: float, lost: bool, band: float, hold: float) -> tuple[str, float | None]:
    """(status, recovery time [s]) of an event window [start, end); `lost`: the window ends with the vehicle's loss."""
    recovery = _recovery_s(t, error_inf, start, end, band, hold)
    if recovery is not None:
        return "recovered", recovery
    return ("lost" if lost else "not_recovered"), None


def _events(log: FlightLog, conditions: _Conditions, p: _Paired | None, lost: bool, band: float, hold: float) -> tuple[FaultEvent, ...]:
    changes = conditions.changes()
    change_times = np.unique([t for t, *_ in changes])
    if p is not None:
        switches = _switch_times(p)
        error_inf = np.max(np.abs(p.velocity_error), axis=1)
    events = []
    for t_c, motor, previous, kind in changes:
        later = change_times[change_times > t_c + _EPS_S]
        end = float(later[0]) if later.size else math.inf
        faulty = kind != HEALTHY
        detection, detected = _detection(log, motor, faulty, t_c, end)
        switched, (recovery, recovery_s) = None, ("n/a", None)
        if p is not None:
            switched = _first(switches, t_c, end)
            recovery, recovery_s = _recovery(p.t, error_inf, t_c, end, lost and not later.size, band, hold)
        events.append(
            FaultEvent(
                motor=motor,
                t_s=t_c,
                event="onset" if faulty else "recovery",
                previous=previous,
                kind=kind,
                next_change_s=float(later[0]) if later.size else None,
                detection=detection,
                detected_t_s=detected,
                latency_s=_since(detected, t_c),
                switch_latency_s=_since(switched, t_c),
                recovery=recovery,
                recovery_s=recovery_s,
            )
        )
    return tuple(events)


def _detector(log: FlightLog, conditions: _Conditions) -> DetectorKpis | None:
    if not log.decisions.shape[0]:
        return None
    flags = log.decisions
    before = np.vstack([np.zeros((1, 4), bool), flags[:-1]])
    rising, falling = flags & ~before, ~flags & before
    truth = conditions.at(log.decision_t)

    def faulty(k: int) -> tuple[int, ...]:
        return tuple(int(i) + 1 for i in np.flatnonzero(truth[k] != HEALTHY))

    false_alarms, wrong = [], []
    for k, m in zip(*np.nonzero(rising)):
        if truth[k, m] == HEALTHY:
            (wrong if faulty(k) else false_alarms).append(Alarm(float(log.decision_t[k]), int(m) + 1, faulty(k)))
    spurious = [Alarm(float(log.decision_t[k]), int(m) + 1, faulty(k)) for k, m in zip(*np.nonzero(falling)) if truth[k, m] != HEALTHY]
    return DetectorKpis(tuple(false_alarms), tuple(wrong), tuple(spurious))


def _switching(p: _Paired, conditions: _Conditions, certificate: SwitchingCertificate | None) -> SwitchingKpis:
    times = _switch_times(p)
    span = float(p.t[-1] - p.t[0])
    violations = None
    if certificate is not None:
        plant_mode = None
        if not certificate.state_dependent:
            plant_mode = np.where((conditions.at(p.t) != HEALTHY).any(axis=1), 2, 1)
        violations = audit_switching(p.t, p.column("controller").astype(int), certificate, plant_mode)
    return SwitchingKpis(
        count=int(times.size),
        per_s=times.size / span if span > 0 else None,
        min_interval_s=_to_ns(float(np.min(np.diff(times)))) if times.size > 1 else None,
        certificate=certificate.describe() if certificate is not None else None,
        violations=violations,
    )


def flight_kpis(
    log: FlightLog,
    certificate: SwitchingCertificate | None = None,
    band_m_s: float = DEFAULT_BAND_M_S,
    hold_s: float = DEFAULT_HOLD_S,
    divergence_m_s: float = DEFAULT_DIVERGENCE_M_S,
    divergence_for_s: float = DEFAULT_DIVERGENCE_FOR_S,
) -> FlightKpis:
    """Every KPI of `log` (definitions in the module docstring).

    Parameters
    ----------
    log : FlightLog
    certificate : SwitchingCertificate, optional
        The inner design's switching certificate; without it no audit.
    band_m_s : float
        Recovery band of the velocity error's inf-norm [m/s], > 0.
    hold_s : float
        How long the error must stay in the band [s], >= 0.
    divergence_m_s, divergence_for_s : float
        Sustained tracking-error bound [m/s] and how long it must be exceeded [s] for the
        flight to count as diverged (lost), both > 0.

    Raises
    ------
    KpiError
        No samples, controller stamps matching no sample, an unknown fault kind or
        ``yaw_reference``; the message names the bag.
    """
    if not (band_m_s > 0 and hold_s >= 0):
        raise ValueError(f"flight_kpis: band_m_s = {band_m_s!r} must be > 0 and hold_s = {hold_s!r} >= 0")
    if not (divergence_m_s > 0 and divergence_for_s > 0):
        raise ValueError(f"flight_kpis: divergence_m_s = {divergence_m_s!r} and divergence_for_s = {divergence_for_s!r} must be > 0")
    if log.t.size == 0:
        raise KpiError(f"{log.source}: no state samples")
    outcome = log.sim_status.get("outcome", "unknown")
    lost = outcome == "vehicle_lost"
    lost_at = float(log.sim_status.get("sim_time_s", log.t[-1])) if lost else None
    lost_reason = log.sim_status.get("reason", "") if lost else ""
    conditions = _Conditions.of(log)
    p = _paired(log)
    diverged = None if p is None or lost else _diverged_at(p, divergence_m_s, divergence_for_s)
    if diverged is not None:
        outcome, lost, lost_at = "vehicle_lost", True, diverged
        lost_reason = (
            f"diverged: the velocity error stayed above {divergence_m_s:g} m/s for {divergence_for_s:g} s "
            f"from t = {diverged:.3f} s (the sustained tracking-error bound)"
        )
    yaw_reference = _yaw_reference(log)
    usage = {}
    if p is not None:
        saturated = p.column("saturated") > 0
        usage = {
            "saturated_s": p.dt * int(saturated.sum()),
            "saturated_fraction": float(saturated.mean()),
            "fallback_s": p.dt * int((p.column("fallback") > 0.5).sum()),
        }
    return FlightKpis(
        source=log.source,
        outcome=outcome,
        duration_s=float(log.t[-1]),
        lost_at_s=lost_at,
        max_abs_roll_rad=float(np.max(np.abs(log.truth[:, 0]))),
        max_abs_pitch_rad=float(np.max(np.abs(log.truth[:, 1]))),
        yaw_reference=yaw_reference,
        velocity_error=None if p is None else {a: _axis_error(e, "m/s") for a, e in zip(VELOCITY_AXES, p.velocity_error.T)},
        attitude_error=None if p is None else _attitude_error(p, yaw_reference),
        events=_events(log, conditions, p, lost, band_m_s, hold_s),
        detector=_detector(log, conditions),
        switching=None if p is None else _switching(p, conditions, certificate),
        saturated_s=usage.get("saturated_s"),
        saturated_fraction=usage.get("saturated_fraction"),
        fallback_s=usage.get("fallback_s"),
        band_m_s=band_m_s,
        hold_s=hold_s,
        lost_reason=lost_reason,
        unrecoverable=log.node_status.get("quad_control", {}).get("unrecoverable", ""),
    )


def _diverged_at(p: _Paired, bound_m_s: float, for_s: float) -> float | None:
    """Start [s] of the first stretch of controller samples whose velocity error's inf-norm exceeds `bound_m_s` throughout `for_s`."""
    above = np.abs(p.velocity_error).max(axis=1) > bound_m_s
    edges = np.flatnonzero(np.diff(np.concatenate(([0], above.astype(np.int8), [0]))))
    for first, stop in zip(edges[::2], edges[1::2]):  # runs above[first:stop]
        if p.t[stop - 1] - p.t[first] >= for_s - _EPS_S:
            return float(p.t[first])
    return None
