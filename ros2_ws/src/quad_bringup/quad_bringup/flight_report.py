"""The figure and the report ``quad run`` writes at the end of each flight."""

from __future__ import annotations

import json
from pathlib import Path

from quad_bringup.flight_log import FlightLog
from quad_bringup.kpi import FlightKpis, jsonable
from quad_bringup.report import cell, kpi_markdown


def plot_flight(log: FlightLog, path: Path, title: str):
    """Overview of one flight as a PNG at `path`; returns the figure.

    Four figures of :mod:`quad_bringup.figures` side by side: velocity tracking and
    Euler angles (left), rotor forces and the fault / controller-index figure
    (right; with the effectiveness profile after a loss of effectiveness).
    """
    from matplotlib.figure import Figure

    from quad_bringup import figures

    fig = Figure(figsize=(15, 11), layout="constrained")
    fig.suptitle(title)
    left, right = fig.subfigures(1, 2)
    velocity, euler = left.subfigures(2, 1)
    forces, fault = right.subfigures(2, 1, height_ratios=[2.2, 1])
    figures.velocity_tracking([log], fig=velocity)
    figures.euler_angles([log], fig=euler)
    figures.rotor_forces([log], fig=forces)
    figures.fault_and_controller([log], effectiveness=figures.effectiveness_profiles([log]), fig=fault)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return fig


def flight_summary(log: FlightLog) -> dict:
    """Bookkeeping of a flight: samples, rejected commands, final state, fault records, messages per topic.

    The outcome, duration and attitude extremes are KPIs (:func:`quad_bringup.kpi.flight_kpis`).
    """
    return {
        "samples": int(log.t.size),
        "commands_rejected": int(log.sim_status.get("commands_rejected", 0)),
        "final_velocity_m_s": [float(v) for v in log.truth[-1, 9:12]],
        "final_position_m": [float(v) for v in log.truth[-1, 6:9]],
        "fault_events": [{"t_s": t, "motors": list(k)} for t, k in log.fault_events],
        "messages": log.counts,
    }


def write_report(summary: dict, kpis: FlightKpis, scenario_name: str, notes: list[str], md_path: Path, json_path: Path) -> None:
    """Markdown and JSON report of one flight: its KPIs, then the `summary` of :func:`flight_summary`.

    The JSON holds ``scenario``, ``notes``, the `summary` keys and ``kpis``
    (:meth:`~quad_bringup.kpi.FlightKpis.to_dict`); non-finite numbers become null.
    """
    document = jsonable({"scenario": scenario_name, "notes": notes, **summary, "kpis": kpis})
    json_path.write_text(json.dumps(document, indent=2, allow_nan=False) + "\n")
    lines = [f"# Flight report: {scenario_name}", ""]
    lines += [f"> {n}" for n in notes] + [""]
    if kpis.verdict_lead_s is not None:
        when = "before" if kpis.verdict_lead_s >= 0.0 else "after"
        lines += [f"> The first unrecoverable verdict came {abs(kpis.verdict_lead_s):.3f} s {when} the vehicle was lost.", ""]
    lines += kpi_markdown(kpis) + ["", "## Run", "", "| quantity | value |", "|---|---|"]
    for key in ("samples", "commands_rejected", "final_velocity_m_s", "final_position_m", "wall_s", "real_time_factor"):
        if key in summary:
            lines.append(f"| {key} | {cell(summary[key])} |")
    lines += ["", "Fault records (motor 1..4 condition):", ""]
    lines += [f"- t = {e['t_s']:.3f} s: {', '.join(e['motors'])}" for e in summary["fault_events"]]
    lines += ["", "Messages per topic:", ""] + [f"- `{k}`: {v}" for k, v in summary["messages"].items()]
    md_path.write_text("\n".join(lines) + "\n")
