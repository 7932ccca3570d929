"""The two tasks a campaign runs on its Dask workers: check a flight, then fly it (rclpy-free).

:func:`check_flight` validates one scenario mapping with
:func:`quad_bringup.scenario.scenario_from_mapping`, exactly as ``quad run`` would, and
sorts the outcome:

* ``ok``: the flight can fly (the :class:`Checked` carries the validated scenario, a few
  kB pickled, to :func:`fly_checked`, which flies it without validating again);
* ``refused``: a controller has no (valid) gains for this case: the scenario's
  ``inner_design`` or ``fallback_design`` names a gain file that is missing, of the wrong
  kind, or refused on load (designed for another vehicle than its ``model``); or the
  scenario replaces a node (``node_modules``), which the harness cannot fly. The flight
  becomes a row (a failing cell), not an error;
* ``invalid``: anything else wrong with the scenario (a value out of range, an unknown
  key), or a worker whose code differs from the client's. The campaign stops before it
  flies anything;
* ``error``: the check itself raised something unexpected (a row, like a flight's error).

:func:`fly_checked` flies the scenario with :func:`quad_bringup.harness.fly` and computes
its KPIs with :func:`quad_bringup.kpi.flight_kpis`, audited against the certificate of the
flight's inner design exactly as ``quad run`` does (:func:`quad_bringup.report.certificate_for`).
It returns a small JSON-ready record (:func:`kpi_record`, the columns of
:mod:`quad_bringup.campaign.table`), never the arrays; any exception becomes a record with ``status: error`` and the message.
"""

from __future__ import annotations

import re
import time
import traceback
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from quad_bringup.campaign.identity import code_digest
from quad_bringup.kpi import FlightKpis, jsonable
from quad_bringup.scenario import Scenario, ScenarioError, scenario_from_mapping

#: Scenario keys whose refusal means "no gains for this case" (a row), not a broken spec.
REFUSABLE_KEYS = ("inner_design", "fallback_design")
_REFUSAL = re.compile(r": key '(" + "|".join(REFUSABLE_KEYS) + r")'")


@dataclass(frozen=True)
class Checked:
    """The outcome of :func:`check_flight`.

    Attributes
    ----------
    status : str
        ``ok``, ``refused``, ``invalid`` or ``error``.
    message : str
        Why, for every status but ``ok`` (one line).
    scenario : Scenario or None
        The validated scenario (``ok`` only).
    """

    status: str
    message: str = ""
    scenario: Scenario | None = None


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if not isinstance(exc, ScenarioError) else text


def check_flight(scenario: Mapping[str, Any], source: str, code: str) -> Checked:
    """Validate one flight's scenario mapping on this worker (see the module docstring).

    Parameters
    ----------
    scenario : mapping
        The complete scenario (plain data).
    source : str
        Prefix of every message (the spec file and the flight).
    code : str
        The client's :func:`~quad_bringup.campaign.identity.code_digest`; a worker whose own differs refuses.
    """
    try:
        mine = code_digest()
        if mine != code:
            return Checked(
                "invalid",
                f"{source}: this worker's code differs from the client's (digest {mine[:12]} != {code[:12]}); start the workers from the same checkout",
            )
        checked = scenario_from_mapping(dict(scenario), source)
        replaced = list(checked.replaced_nodes)
        if replaced:  # the harness would fly the default cores in their place
            return Checked("refused", f"{source}: key 'node_modules': {replaced} replaced; the harness flies the graph's own cores (fly it with quad run)")
        return Checked("ok", scenario=checked)
    except ScenarioError as exc:
        message = _one_line(exc)
        return Checked("refused" if _REFUSAL.search(message) else "invalid", message)
    except Exception as exc:  # noqa: BLE001 - a failure stays one row
        return Checked("error", f"{source}: {_one_line(exc)}")


def check_flights(flights: Sequence[tuple[Mapping[str, Any], str]], code: str) -> list[Checked]:
    """:func:`check_flight` of each (scenario, source) of `flights`: one task checks a few (the scheduler's cost is per task)."""
    return [check_flight(scenario, source, code) for scenario, source in flights]


def _verdicts(kpis: FlightKpis, violations: int | None) -> tuple[bool, bool]:
    tracked = kpis.outcome == "completed" and not kpis.unrecoverable and all(e.recovery == "recovered" for e in kpis.events)
    return tracked and not violations, tracked


def kpi_record(kpis: FlightKpis) -> dict[str, Any]:
    """The KPI part of a flown row (JSON-ready; the :data:`KPI_FIELDS` plus ``recovered`` and ``tracked``)."""
    head = kpis.headline()
    vel, att, sw = kpis.velocity_error or {}, kpis.attitude_error or {}, kpis.switching
    yaw = att.get("yaw") or att.get("yaw_rate")
    violations = sw.violations if sw is not None and sw.violations is not None else None
    by_kind = {
        k: sum(v.kind.value == k for v in violations) if violations is not None else None for k in ("dwell_time", "average_dwell_time", "detection_delay")
    }
    recoveries = [e.recovery_s for e in kpis.events if e.recovery_s is not None]
    alarms = []
    if kpis.detector is not None:
        alarms = sorted(
            [{"t_s": a.t_s, "motor": a.motor, "wrong_isolation": False} for a in kpis.detector.false_alarms]
            + [{"t_s": a.t_s, "motor": a.motor, "wrong_isolation": True} for a in kpis.detector.wrong_isolations],
            key=lambda a: (a["t_s"], a["motor"]),
        )
    recovered, tracked = _verdicts(kpis, head["violations"])
    record = {
        "recovered": recovered,
        "tracked": tracked,
        "outcome": kpis.outcome,
        "duration_s": kpis.duration_s,
        "lost_at_s": kpis.lost_at_s,
        "max_abs_roll_rad": kpis.max_abs_roll_rad,
        "max_abs_pitch_rad": kpis.max_abs_pitch_rad,
        "yaw_reference": kpis.yaw_reference,
        **{f"{a}_{s}_m_s": getattr(vel[a], s) if a in vel else None for a in ("vx", "vy", "vz") for s in ("rms", "peak")},
        **{f"{a}_{s}_rad": getattr(att[a], s) if att.get(a) else None for a in ("roll", "pitch") for s in ("rms", "peak")},
        "yaw_rms": yaw.rms if yaw else None,
        "yaw_peak": yaw.peak if yaw else None,
        "detection_latency_mean_s": head["detection_latency_mean_s"],
        "detection_latency_max_s": head["detection_latency_max_s"],
        "missed_detections": head["missed_detections"],
        "false_alarms": head["false_alarms"],
        "wrong_isolations": head["wrong_isolations"],
        "spurious_recoveries": head["spurious_recoveries"],
        "lost_reason": kpis.lost_reason,
        "unrecoverable": kpis.unrecoverable,
        "switches": head["switches"],
        "switches_per_s": sw.per_s if sw else None,
        "min_switch_interval_s": sw.min_interval_s if sw else None,
        "certificate": sw.certificate if sw else None,
        "violations": head["violations"],
        **{f"violations_{k}": n for k, n in by_kind.items()},
        "saturated_s": kpis.saturated_s,
        "saturated_fraction": kpis.saturated_fraction,
        "fallback_s": kpis.fallback_s,
        "events_total": len(kpis.events),
        "onsets": sum(e.event == "onset" for e in kpis.events),
        "events_recovered": sum(e.recovery == "recovered" for e in kpis.events),
        "not_recovered": head["not_recovered"],
        "recovery_mean_s": sum(recoveries) / len(recoveries) if recoveries else None,
        "recovery_max_s": head["recovery_max_s"],
        "band_m_s": kpis.band_m_s,
        "hold_s": kpis.hold_s,
        "events": [jsonable(e) for e in kpis.events],
        "violation_list": [{"kind": v.kind.value, "t_s": v.t_s, "observed": v.observed, "required": v.required} for v in violations or ()],
        "alarms": alarms,
    }
    return jsonable(record)


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def fly_checked(checked: Checked, band_m_s: float, hold_s: float) -> dict:
    """Fly a checked flight and return its record (``status``, ``error``, KPIs, ``wall_s``, ``cpu_s``, ``worker``).

    ``wall_s`` and ``cpu_s`` are the task's wall and process CPU time [s] (on a shared machine
    their ratio says how much the neighbours took); like ``worker`` they go to the journal, not the table.

    Never raises for the flight's own failures: they come back as ``status: error``.
    """
    from quad_bringup.harness import fly
    from quad_bringup.kpi import flight_kpis
    from quad_bringup.report import certificate_for

    started, cpu = time.perf_counter(), time.process_time()
    try:
        if checked.scenario is None:
            raise ValueError(f"flight not checked ok ({checked.status}: {checked.message})")
        flight = fly(checked.scenario)
        kpis = flight_kpis(flight.log, certificate_for(flight.log, Path.cwd()), band_m_s, hold_s)
        record = {"status": "flown", "error": None, **kpi_record(kpis)}
    except Exception as exc:  # noqa: BLE001 - one flight's exception is one row, not a dead campaign
        where = traceback.extract_tb(exc.__traceback__)[-1]
        record = {"status": "error", "error": f"{_one_line(exc)} ({Path(where.filename).name}:{where.lineno})"}
    record["wall_s"] = time.perf_counter() - started
    record["cpu_s"] = time.process_time() - cpu
    record["worker"] = _worker_name()
    return record
