"""The campaign table: one Parquet row per flight, in expansion order (pyarrow).

Columns, in order:

``index``, ``name``, ``key``
    Position in the expansion, the flight's scenario name, its content hash
    (:func:`quad_bringup.campaign.identity.flight_key`).
``status``, ``error``
    ``flown``; ``refused`` (a controller has no gains for the case, :mod:`.flight`);
    ``error`` (the flight raised; ``error`` holds the message); ``lost`` (its worker died
    twice, an infrastructure failure a rerun retries); ``pending`` (not flown yet: the
    campaign was interrupted).
``axis.<name>``
    The point label of every axis.
``motor``, ``family``, ``severity``, ``scheme``, ``inner_design``, ``seed``, ``dwell_s``, ``shortest_period_s``
    Read from the flight's scenario whatever the axes were: the first faulty motor, the
    fault types (``+``-joined, ``none``), the first fault's severity (``lost``, ``stuck at F N``,
    ``k down to K``), the controller, the inner design, the noise seed;
    the nominal dwell of the first on/off fault (a random schedule's ``min_dwell``, else the
    shortest period of its intervals) and the shortest healthy or faulty period the flight
    actually had [s].
``cert_dwell_time_s``, ``cert_average_dwell_time_s``, ``cert_detection_delay_s``, ``cert_state_dependent``
    The inner design's switching certificate (T_d, T_a*, T_D; chapter-7 rules are state-dependent).
``param.<key>``
    Every scenario key an axis set (JSON text when the value is not a number or a string).
``recovered``, ``tracked``
    Flight-level verdicts (null unless flown): ``tracked`` = the simulator completed the
    flight and every fault event was recovered (velocity error back within the band for
    the hold, before the next fault change); ``recovered`` = tracked and no certificate
    violation. A flight without fault events is judged on completion (and violations).
the KPIs
    Every KPI ``quad report`` gives (:class:`quad_bringup.kpi.FlightKpis`): outcome, tracking
    error RMS and peak per axis, detection latencies, missed detections, false alarms, wrong
    isolations, switches, switching rate and shortest interval, violations (total and per
    kind), saturation, fallback, recovery times, the band and hold, plus the raw lists
    ``events`` (every fault event), ``violation_list`` and ``alarms``.
``scenario``
    The complete scenario as canonical JSON: ``quad campaign reflight`` flies it again.

The table holds nothing that depends on the machine or the schedule (no wall times, no
worker names; those go to the journal and ``summary.json``), so one spec gives one table
whatever the cluster.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from quad_bringup.campaign.identity import canonical_json

_EVENT = pa.struct(
    [
        ("motor", pa.int64()),
        ("t_s", pa.float64()),
        ("event", pa.string()),
        ("previous", pa.string()),
        ("kind", pa.string()),
        ("next_change_s", pa.float64()),
        ("detection", pa.string()),
        ("detected_t_s", pa.float64()),
        ("latency_s", pa.float64()),
        ("switch_latency_s", pa.float64()),
        ("recovery", pa.string()),
        ("recovery_s", pa.float64()),
    ]
)
_VIOLATION = pa.struct([("kind", pa.string()), ("t_s", pa.float64()), ("observed", pa.float64()), ("required", pa.float64())])
_ALARM = pa.struct([("t_s", pa.float64()), ("motor", pa.int64()), ("wrong_isolation", pa.bool_())])

#: KPI columns of a flown row and their types (the record of :func:`quad_bringup.campaign.flight.kpi_record`,
#: less ``recovered`` and ``tracked``).
KPI_FIELDS: tuple[tuple[str, pa.DataType], ...] = (
    ("outcome", pa.string()),
    ("duration_s", pa.float64()),
    ("lost_at_s", pa.float64()),
    ("max_abs_roll_rad", pa.float64()),
    ("max_abs_pitch_rad", pa.float64()),
    ("yaw_reference", pa.string()),
    *((f"{a}_{s}_m_s", pa.float64()) for a in ("vx", "vy", "vz") for s in ("rms", "peak")),
    *((f"{a}_{s}_rad", pa.float64()) for a in ("roll", "pitch") for s in ("rms", "peak")),
    ("yaw_rms", pa.float64()),
    ("yaw_peak", pa.float64()),
    ("detection_latency_mean_s", pa.float64()),
    ("detection_latency_max_s", pa.float64()),
    ("missed_detections", pa.int64()),
    ("false_alarms", pa.int64()),
    ("wrong_isolations", pa.int64()),
    ("spurious_recoveries", pa.int64()),
    ("lost_reason", pa.string()),
    ("unrecoverable", pa.string()),
    ("switches", pa.int64()),
    ("switches_per_s", pa.float64()),
    ("min_switch_interval_s", pa.float64()),
    ("certificate", pa.string()),
    ("violations", pa.int64()),
    ("violations_dwell_time", pa.int64()),
    ("violations_average_dwell_time", pa.int64()),
    ("violations_detection_delay", pa.int64()),
    ("saturated_s", pa.float64()),
    ("saturated_fraction", pa.float64()),
    ("fallback_s", pa.float64()),
    ("events_total", pa.int64()),
    ("onsets", pa.int64()),
    ("events_recovered", pa.int64()),
    ("not_recovered", pa.int64()),
    ("recovery_mean_s", pa.float64()),
    ("recovery_max_s", pa.float64()),
    ("band_m_s", pa.float64()),
    ("hold_s", pa.float64()),
    ("events", pa.list_(_EVENT)),
    ("violation_list", pa.list_(_VIOLATION)),
    ("alarms", pa.list_(_ALARM)),
)
_DESCRIPTORS: tuple[tuple[str, pa.DataType], ...] = (
    ("motor", pa.int64()),
    ("family", pa.string()),
    ("severity", pa.string()),
    ("scheme", pa.string()),
    ("inner_design", pa.string()),
    ("seed", pa.int64()),
    ("dwell_s", pa.float64()),
    ("shortest_period_s", pa.float64()),
    ("cert_dwell_time_s", pa.float64()),
    ("cert_average_dwell_time_s", pa.float64()),
    ("cert_detection_delay_s", pa.float64()),
    ("cert_state_dependent", pa.bool_()),
)
_ON_OFF = ("loss_of_motor", "loss_of_control")


# -- descriptors read from the scenario ----------------------------------------------------


def _periods(schedule, duration_s: float) -> list[float]:
    """Lengths [s] of the faulty periods and of the healthy gaps between them, inside the flight."""
    edges = [min(e, duration_s) for iv in schedule.intervals for e in (iv.start, iv.end) if iv.start < duration_s]
    return [b - a for a, b in zip(edges, edges[1:]) if b > a]


def describe_scenario(scenario: Mapping[str, Any]) -> dict[str, Any]:
    """The descriptor columns (motor, family, scheme, ...) of one flight's scenario mapping."""
    from quad_bringup.scenario import DEFAULT_INNER
    from quad_sim.errors import ParameterError
    from quad_sim.faults import FaultSchedule

    faults = scenario.get("faults") or []
    controller = str(scenario.get("controller", "switched"))
    entries = [f for f in faults if isinstance(f, Mapping)]
    on_off = [f for f in entries if f.get("type") in _ON_OFF]
    dwell = shortest = None
    if on_off:
        first = on_off[0]
        if isinstance(first.get("random"), Mapping):
            dwell = _float(first["random"].get("min_dwell"))
        duration = _float(scenario.get("duration_s", 10.0)) or 0.0
        try:
            schedule = FaultSchedule.from_config([first])
        except ParameterError:
            schedule = None
        if schedule is not None:
            periods = _periods(schedule.faults[0].schedule, duration)
            shortest = min(periods) if periods else None
            if dwell is None and "intervals" in first:
                nominal = _periods(schedule.faults[0].schedule, math.inf)
                dwell = min(nominal) if nominal and math.isfinite(min(nominal)) else None
    motor = entries[0].get("motor") if entries else None
    severity = _severity(entries[0]) if entries else None
    seed = scenario.get("seed", 1)
    return {
        "motor": motor if isinstance(motor, int) and not isinstance(motor, bool) else None,
        "family": "+".join(sorted({str(f.get("type")) for f in entries})) if entries else "none",
        "severity": severity,
        "scheme": controller,
        "inner_design": str(scenario.get("inner_design", DEFAULT_INNER.get(controller, ""))),
        "seed": seed if isinstance(seed, int) and not isinstance(seed, bool) else None,
        "dwell_s": dwell,
        "shortest_period_s": shortest,
    }


def _severity(entry: Mapping[str, Any]) -> str | None:
    """How bad the first fault is: ``lost``, ``stuck at F N`` or ``k down to K`` (the lowest effectiveness of its profile)."""
    kind = entry.get("type")
    if kind == "loss_of_motor":
        return "lost"
    if kind == "loss_of_control":
        force = _float(entry.get("force"))
        return f"stuck at {force:g} N" if force is not None else None
    profile = entry.get("profile")
    if kind != "loss_of_effectiveness" or not isinstance(profile, Mapping) or len(profile) != 1:
        return None
    ((form, spec),) = profile.items()
    if form == "constant":
        values = [spec]
    elif form == "steps" and isinstance(spec, Mapping):
        values = [spec.get("initial", 1.0), *(s[1] for s in spec.get("steps") or () if isinstance(s, list) and len(s) == 2)]
    elif form == "ramp" and isinstance(spec, Mapping):
        values = [spec.get("k_start"), spec.get("k_end")]
    elif form == "points" and isinstance(spec, list):
        values = [p[1] for p in spec if isinstance(p, list) and len(p) == 2]
    else:
        return None
    numbers = [v for v in map(_float, values) if v is not None]
    return f"k down to {min(numbers):g}" if numbers else None


def _float(value: Any) -> float | None:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def certificate_columns(inner_design: str) -> dict[str, Any]:
    """The cert_* columns of an inner design (nulls when its gain file is missing or refused)."""
    from quad_bringup.kpi import KpiError
    from quad_bringup.report import certificate_of

    try:
        cert = certificate_of(inner_design) if inner_design else None
    except KpiError:
        cert = None
    if cert is None:
        return {"cert_dwell_time_s": None, "cert_average_dwell_time_s": None, "cert_detection_delay_s": None, "cert_state_dependent": None}
    return {
        "cert_dwell_time_s": cert.dwell_time_s,
        "cert_average_dwell_time_s": cert.average_dwell_time_s,
        "cert_detection_delay_s": cert.detection_delay_s,
        "cert_state_dependent": cert.state_dependent,
    }


# -- the table ----------------------------------------------------------------------------


def _column_type(values: Sequence[Any]) -> pa.DataType:
    """bool, int64, float64 or string: the narrowest that holds every non-null value (JSON text otherwise)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.bool_()
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.int64()
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.float64()
    return pa.string()


def _cast(value: Any, kind: pa.DataType) -> Any:
    if value is None:
        return None
    if kind == pa.float64():
        return float(value)
    if kind == pa.string() and not isinstance(value, str):
        return canonical_json(value)
    return value


def build_table(flights: Sequence, results: Mapping[str, Mapping[str, Any]], keys: Sequence[str]) -> pa.Table:
    """The campaign table of `flights` (:class:`~quad_bringup.campaign.spec.PlannedFlight`, their `keys`)
    from `results` (the journal's records by key; a flight without one is ``pending``)."""
    axis_names = [name for name, _ in flights[0].labels] if flights else []
    param_keys: list[str] = []
    for flight in flights:
        for key, _ in flight.params:
            if key not in param_keys:
                param_keys.append(key)
    labels = {a: [dict(f.labels)[a] for f in flights] for a in axis_names}
    params = {k: [dict(f.params).get(k) for f in flights] for k in param_keys}
    fields = [("index", pa.int64()), ("name", pa.string()), ("key", pa.string()), ("status", pa.string()), ("error", pa.string())]
    fields += [(f"axis.{a}", _column_type(v)) for a, v in labels.items()]
    fields += [*_DESCRIPTORS]
    fields += [(f"param.{k}", _column_type(v)) for k, v in params.items()]
    fields += [("recovered", pa.bool_()), ("tracked", pa.bool_()), *KPI_FIELDS, ("scenario", pa.string())]
    schema = pa.schema(fields)
    types = dict(fields)
    certificates: dict[str, dict[str, Any]] = {}
    rows = []
    for flight, key in zip(flights, keys):
        result = results.get(key) or {"status": "pending", "error": None}
        described = describe_scenario(flight.scenario)
        design = described["inner_design"]
        if design not in certificates:
            certificates[design] = certificate_columns(design)
        row = {"index": flight.index, "name": flight.name, "key": key, "status": result["status"], "error": result.get("error")}
        row.update({f"axis.{a}": _cast(v, types[f"axis.{a}"]) for a, v in flight.labels})
        row.update(described)
        row.update(certificates[design])
        given = dict(flight.params)
        row.update({f"param.{k}": _cast(given.get(k), types[f"param.{k}"]) for k in param_keys})
        flown = result["status"] == "flown"
        row["recovered"] = result.get("recovered") if flown else None
        row["tracked"] = result.get("tracked") if flown else None
        row.update({name: result.get(name) if flown else None for name, _ in KPI_FIELDS})
        if not flown:
            row.update(events=[], violation_list=[], alarms=[])
        row["scenario"] = canonical_json(flight.scenario)
        rows.append(row)
    return pa.Table.from_pylist(rows, schema=schema)


def write_table(table: pa.Table, path: Path) -> None:
    """Write `table` to `path` as Parquet (zstd), atomically (a reader never sees half a file)."""
    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(table, tmp, compression="zstd")
    os.replace(tmp, path)


def read_table(path: Path) -> pa.Table:
    """The campaign table at `path` (a directory holding ``campaign.parquet``, or the file)."""
    path = Path(path)
    if path.is_dir():
        path = path / "campaign.parquet"
    return pq.read_table(path)


def row_scenario(row: Mapping[str, Any]) -> dict[str, Any]:
    """The scenario mapping of a table row."""
    return json.loads(row["scenario"])
