"""``quad campaign report DIR [--out OUT]``: the markdown report and figures of a campaign table.

Written to OUT (default ``DIR/report``): ``report.md``, ``report.json`` (the aggregates) and

* ``recovery.png``: recovery rate per motor x fault family and severity, one panel per scheme;
* ``kpis.png``: distributions of the main KPIs per scheme;
* ``boundary.png``: per design, the share of flights that survive, track and recover
  against the fault's dwell, with the design's certified T_a* and T_d.

Verdicts (columns of :mod:`quad_bringup.campaign.table`): a flight is *recovered* when
the simulator completed it, every fault event was recovered (velocity error inf-norm back
within the band for the hold, before the next fault change) and the switching broke no
certificate; *tracked* is the same without the certificate condition; *survived* is
completed. A refused flight (no gains for the case), an error and a lost flight count as
not recovered: they make a failing cell, never a missing one.

The empirical boundary of a design is the shortest swept dwell from which on every flight
at that dwell and at every longer one is tracked (or survived, for the survival boundary):
the shortest dwell at which the intermittent faults are still recovered, as the campaign
found it. Tracked, not recovered: the boundary is compared with the certificate, so the
certificate is not part of its definition.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter, defaultdict
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from quad_bringup.report import cell

#: KPIs whose distribution the report shows: (column, label).
DISTRIBUTED_KPIS = (
    ("vz_rms_m_s", "vz RMS [m/s]"),
    ("vx_rms_m_s", "vx RMS [m/s]"),
    ("vy_rms_m_s", "vy RMS [m/s]"),
    ("events_total", "fault events"),
    ("events_recovered", "events recovered"),
    ("recovery_max_s", "recovery max [s]"),
    ("detection_latency_mean_s", "detection mean [s]"),
    ("switches", "switches"),
    ("violations", "violations"),
    ("max_abs_roll_rad", "max abs roll [rad]"),
    ("saturated_fraction", "saturated fraction"),
)
_FAILED = ("refused", "error", "lost", "pending")
_WORST = 8


def _rate(rows: Sequence[Mapping[str, Any]], verdict: str) -> tuple[int, int]:
    """(flights with `verdict` True, all flights); `survived` is outcome completed."""
    if verdict == "survived":
        return sum(r["outcome"] == "completed" for r in rows), len(rows)
    return sum(bool(r[verdict]) for r in rows), len(rows)


def _fraction(k: int, n: int) -> str:
    return f"{100.0 * k / n:.0f}% ({k}/{n})" if n else "n/a"


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(v if isinstance(v, str) else cell(v) for v in row) + " |" for row in rows]


def _failures(rows: Sequence[Mapping[str, Any]]) -> str:
    counts = Counter(r["status"] for r in rows if r["status"] in _FAILED)
    return ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))


def fault_label(row: Mapping[str, Any]) -> str:
    """``loss_of_control (stuck at 1.148 N)``: the family and the severity of a row's fault."""
    return row["family"] + (f" ({row['severity']})" if row.get("severity") else "")


def recovery_cells(rows: Sequence[Mapping[str, Any]]) -> dict[tuple[str, Any, str], list[Mapping[str, Any]]]:
    """Rows by (fault family and severity, motor, scheme)."""
    cells: dict[tuple[str, Any, str], list] = defaultdict(list)
    for r in rows:
        cells[(fault_label(r), r["motor"], r["scheme"])].append(r)
    return dict(cells)


def _sort_key(value: Any) -> tuple:
    return (value is None, str(type(value)), value if value is not None else 0)


def _recovery_section(rows, schemes, families, motors) -> list[str]:
    cells = recovery_cells(rows)
    lines = []
    for verdict, title in (
        ("recovered", "Recovered"),
        ("tracked", "Tracked (recovered, the certificate aside)"),
        ("survived", "Survived (completed, vehicle not lost)"),
    ):
        lines += [f"### {title}", ""]
        body = []
        for family in families:
            for motor in motors:
                if not any((family, motor, s) in cells for s in schemes):
                    continue
                entries = []
                for scheme in schemes:
                    group = cells.get((family, motor, scheme), [])
                    flown = [r for r in group if r["status"] == "flown"]
                    k, _ = _rate(flown, verdict)
                    text = _fraction(k, len(group)) if group else "-"
                    failed = _failures(group)
                    entries.append(text + (f", {failed}" if failed else ""))
                body.append([family, "n/a" if motor is None else str(motor), *entries])
        lines += _table(["fault (severity)", "motor", *schemes], body) + [""]
    return lines


def _quantiles(values: Sequence[float]) -> list[float | None]:
    import numpy as np

    if not values:
        return [None] * 5
    return [float(v) for v in np.quantile(np.asarray(values, dtype=float), [0.0, 0.1, 0.5, 0.9, 1.0])]


def _kpi_section(rows, schemes) -> list[str]:
    lines = []
    for scheme in schemes:
        flown = [r for r in rows if r["scheme"] == scheme and r["status"] == "flown"]
        lines += [f"### {scheme} ({len(flown)} flown)", ""]
        body = []
        for column, label in DISTRIBUTED_KPIS:
            values = [r[column] for r in flown if r[column] is not None]
            body.append([label, len(values), *_quantiles(values)])
        lines += _table(["KPI", "n", "min", "p10", "median", "p90", "max"], body) + [""]
    return lines


def _boundary(points: Sequence[tuple[float, bool]]) -> float | None:
    """The shortest dwell from which on every flight (at it and every longer dwell) passes; None if the longest fails."""
    boundary = None
    for dwell in sorted({d for d, _ in points}, reverse=True):
        if all(ok for d, ok in points if d >= dwell):
            boundary = dwell
        else:
            break
    return boundary


def boundaries(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per design with at least two swept dwells: the dwell table and the empirical boundaries vs the certificate."""
    by_design: dict[str, list] = defaultdict(list)
    for r in rows:
        if r["dwell_s"] is not None:
            by_design[r["inner_design"]].append(r)
    out = []
    for design, group in sorted(by_design.items()):
        dwells = sorted({r["dwell_s"] for r in group})
        if len(dwells) < 2:
            continue
        per_dwell = []
        for dwell in dwells:
            at = [r for r in group if r["dwell_s"] == dwell]
            per_dwell.append(
                {
                    "dwell_s": dwell,
                    "flights": len(at),
                    "survived": _rate([r for r in at if r["status"] == "flown"], "survived")[0],
                    "tracked": _rate([r for r in at if r["status"] == "flown"], "tracked")[0],
                    "recovered": _rate([r for r in at if r["status"] == "flown"], "recovered")[0],
                    "violations_mean": _mean([r["violations"] for r in at if r["violations"] is not None]),
                    "vz_rms_median": _median([r["vz_rms_m_s"] for r in at if r["vz_rms_m_s"] is not None]),
                }
            )
        first = group[0]
        out.append(
            {
                "design": design,
                "schemes": sorted({r["scheme"] for r in group}),
                "families": sorted({r["family"] for r in group}),
                "cert_dwell_time_s": first["cert_dwell_time_s"],
                "cert_average_dwell_time_s": first["cert_average_dwell_time_s"],
                "cert_detection_delay_s": first["cert_detection_delay_s"],
                "cert_state_dependent": first["cert_state_dependent"],
                "survival_boundary_s": _boundary(_passed(group, "survived")),
                "tracking_boundary_s": _boundary(_passed(group, "tracked")),
                "per_dwell": per_dwell,
            }
        )
    return out


def _passed(group: Sequence[Mapping[str, Any]], verdict: str) -> list[tuple[float, bool]]:
    """(dwell, passed) per flight of a design's dwell sweep: `survived` = completed, else the row's `verdict` flag."""

    def ok(r: Mapping[str, Any]) -> bool:
        return r["status"] == "flown" and (r["outcome"] == "completed" if verdict == "survived" else bool(r[verdict]))

    return [(r["dwell_s"], ok(r)) for r in group]


def _mean(values: Sequence[float]) -> float | None:
    return sum(values) / len(values) if values else None


def _median(values: Sequence[float]) -> float | None:
    return _quantiles(values)[2] if values else None


def _boundary_section(found: Sequence[Mapping[str, Any]]) -> list[str]:
    if not found:
        return ["No design was flown at two or more dwells of an on/off fault: no boundary to find.", ""]
    lines = _table(
        ["design", "fault", "certified T_d [s]", "certified T_a* [s]", "T_D [s]", "survives from [s]", "recovers from [s]", "recovers from / T_a*"],
        [
            [
                b["design"],
                ", ".join(b["families"]),
                b["cert_dwell_time_s"],
                "state-dependent (any switching)" if b["cert_state_dependent"] else b["cert_average_dwell_time_s"],
                b["cert_detection_delay_s"],
                b["survival_boundary_s"] if b["survival_boundary_s"] is not None else "not within the sweep",
                b["tracking_boundary_s"] if b["tracking_boundary_s"] is not None else "not within the sweep",
                (b["tracking_boundary_s"] / b["cert_average_dwell_time_s"]) if b["tracking_boundary_s"] and b["cert_average_dwell_time_s"] else None,
            ]
            for b in found
        ],
    )
    lines += ["", "Per dwell (flights surviving / tracking / recovered out of flown):", ""]
    for b in found:
        lines += [f"#### {b['design']}", ""]
        lines += _table(
            ["dwell [s]", "flights", "survived", "tracked", "recovered", "violations (mean)", "vz RMS (median) [m/s]"],
            [[p["dwell_s"], p["flights"], p["survived"], p["tracked"], p["recovered"], p["violations_mean"], p["vz_rms_median"]] for p in b["per_dwell"]],
        ) + [""]
    return lines


def _figures(rows, schemes, families, motors, found, out: Path) -> list[str]:
    """Write the PNGs; returns their file names."""
    import numpy as np
    from matplotlib.figure import Figure

    written = []
    cells = recovery_cells(rows)
    fig = Figure(figsize=(4.2 * len(schemes) + 1, 0.55 * len(families) + 2.2), layout="constrained")
    axes = fig.subplots(1, len(schemes), squeeze=False)[0]
    motor_labels = ["n/a" if m is None else f"M{m}" for m in motors]
    for ax, scheme in zip(axes, schemes):
        grid = np.full((len(families), len(motors)), np.nan)
        for i, family in enumerate(families):
            for j, motor in enumerate(motors):
                group = cells.get((family, motor, scheme), [])
                if not group:
                    continue
                k, _ = _rate([r for r in group if r["status"] == "flown"], "recovered")
                grid[i, j] = k / len(group)
                refused = sum(r["status"] == "refused" for r in group)
                text = f"{k}/{len(group)}" + ("\nrefused" if refused == len(group) else "")
                ax.text(j, i, text, ha="center", va="center", fontsize=8)
        image = ax.imshow(grid, vmin=0.0, vmax=1.0, cmap="RdYlGn", aspect="auto")
        ax.set_xticks(range(len(motors)), motor_labels)
        ax.set_yticks(range(len(families)), families, fontsize=8)
        ax.set_title(scheme)
    fig.colorbar(image, ax=list(axes), label="recovered fraction")
    fig.savefig(out / "recovery.png", dpi=100)
    written.append("recovery.png")

    shown = [(c, label) for c, label in DISTRIBUTED_KPIS if any(r[c] is not None for r in rows if r["status"] == "flown")]
    if shown:
        columns = 3
        fig = Figure(figsize=(13, 3.2 * math.ceil(len(shown) / columns)), layout="constrained")
        axes = fig.subplots(math.ceil(len(shown) / columns), columns, squeeze=False).ravel()
        for ax, (column, label) in zip(axes, shown):
            data = [[r[column] for r in rows if r["scheme"] == s and r["status"] == "flown" and r[column] is not None] for s in schemes]
            ax.boxplot([d if d else [np.nan] for d in data], tick_labels=schemes)
            ax.set_title(label, fontsize=10)
            ax.tick_params(axis="x", labelsize=8)
        for ax in axes[len(shown) :]:
            ax.set_visible(False)
        fig.savefig(out / "kpis.png", dpi=100)
        written.append("kpis.png")

    if found:
        fig = Figure(figsize=(5.5 * len(found), 4.2), layout="constrained")
        axes = fig.subplots(1, len(found), squeeze=False)[0]
        for ax, b in zip(axes, found):
            dwell = [p["dwell_s"] for p in b["per_dwell"]]
            for key, style in (("survived", "o-"), ("tracked", "s--"), ("recovered", "^:")):
                ax.plot(dwell, [p[key] / p["flights"] for p in b["per_dwell"]], style, label=key)
            for value, name, colour in ((b["cert_average_dwell_time_s"], "T_a*", "tab:red"), (b["cert_dwell_time_s"], "T_d", "tab:purple")):
                if value and not b["cert_state_dependent"]:
                    ax.axvline(value, color=colour, linestyle="-.", label=f"certified {name} = {value:.3g} s")
            if b["tracking_boundary_s"] is not None:
                ax.axvline(b["tracking_boundary_s"], color="k", alpha=0.4, label=f"recovers from {b['tracking_boundary_s']:g} s")
            ax.set_xscale("log")
            ax.set_ylim(-0.05, 1.05)
            ax.set_xlabel("dwell of each healthy / faulty period [s]")
            ax.set_ylabel("fraction of flights")
            ax.set_title(b["design"] + (" (state-dependent)" if b["cert_state_dependent"] else ""))
            ax.legend(fontsize=7, loc="lower right")
        fig.savefig(out / "boundary.png", dpi=100)
        written.append("boundary.png")
    return written


def write_report(directory: Path, out: Path, command: str) -> Path:
    """Write the report of the campaign in `directory` to `out`; returns the markdown's path.

    Raises
    ------
    FileNotFoundError
        `directory` holds no ``campaign.parquet``.
    """
    from quad_bringup.campaign.table import read_table

    table = read_table(directory)
    rows = table.to_pylist()
    summary_path = directory / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    out.mkdir(parents=True, exist_ok=True)
    schemes = sorted({r["scheme"] for r in rows})
    families = sorted({fault_label(r) for r in rows})
    motors = sorted({r["motor"] for r in rows}, key=_sort_key)
    found = boundaries(rows)
    statuses = Counter(r["status"] for r in rows)
    flown = [r for r in rows if r["status"] == "flown"]
    outcomes = Counter(r["outcome"] for r in flown)
    lines = [
        f"# Campaign `{summary.get('campaign', directory.name)}`",
        "",
        f"Generated by `{command}` from `{Path(summary.get('spec', '?')).name}` "
        f"(base scenario `{Path(summary.get('base', '?')).name}`; code digest `{str(summary.get('code_digest', '?'))[:12]}`, "
        f"git `{summary.get('git')}`).",
        "",
        "## Flights",
        "",
        *_table(
            ["rows", "flown", "completed", "vehicle lost", "recovered", "tracked", "refused", "error", "lost", "pending"],
            [
                [
                    len(rows),
                    statuses["flown"],
                    outcomes["completed"],
                    outcomes["vehicle_lost"],
                    sum(bool(r["recovered"]) for r in flown),
                    sum(bool(r["tracked"]) for r in flown),
                    statuses["refused"],
                    statuses["error"],
                    statuses["lost"],
                    statuses["pending"],
                ]
            ],
        ),
        "",
        f"Recovery band {cell(flown[0]['band_m_s']) if flown else '?'} m/s held {cell(flown[0]['hold_s']) if flown else '?'} s. "
        "*Recovered*: completed (inside the flight envelope, not diverged), no unrecoverable verdict, every fault event "
        "recovered (velocity error inf-norm back within the band for the hold, before the next fault change), no certificate violation. "
        "*Tracked*: the same without the certificate condition. "
        "*Survived*: completed. Refused (no gains for the case), error and lost flights count as not recovered.",
        "",
    ]
    flying = [h for h in summary.get("history", []) if h.get("flights_per_s")]
    if flying:
        lines += ["Invocations that flew flights (throughput of the flight phase; the machine's load at the time included):", ""]
        lines += _table(
            ["flown", "workers", "fly phase [s]", "flights/s", "per worker", "task s per flight", "simulated s per task s", "interrupted"],
            [
                [
                    h["flown_now"],
                    h["workers"],
                    h["fly_wall_s"],
                    h["flights_per_s"],
                    h["flights_per_s_per_worker"],
                    h["task_s_mean"],
                    h["simulated_s_per_task_s"],
                    str(h["interrupted"]),
                ]
                for h in flying
            ],
        ) + [""]
    lines += ["## Recovery rate per motor x fault family x scheme", "", "![recovery](recovery.png)", ""]
    lines += _recovery_section(rows, schemes, families, motors)
    lines += ["## KPI distributions", "", "![kpis](kpis.png)", ""]
    lines += _kpi_section(rows, schemes)
    lines += ["## Switching-rate boundary against the certificates", ""]
    if found:
        lines += ["![boundary](boundary.png)", ""]
    lines += _boundary_section(found)
    failures = [r for r in rows if r["status"] in _FAILED]
    lines += ["## Refused and failed flights", ""]
    if failures:
        reasons = Counter((r["status"], r["error"].split(": ", 2)[-1] if r["error"] else "") for r in failures)
        lines += _table(["status", "count", "reason"], [[s, n, m] for (s, m), n in reasons.most_common(20)]) + [""]
    else:
        lines += ["None.", ""]
    worst = sorted((r for r in flown if r["vz_rms_m_s"] is not None), key=lambda r: -r["vz_rms_m_s"])[:_WORST]
    lines += ["## Worst flights (vz RMS)", "", f"Fly one again through the ROS graph: `quad campaign reflight {directory} ROW`.", ""]
    lines += _table(
        ["row", "axes", "outcome", "vz RMS [m/s]", "not recovered", "violations"],
        [
            [r["index"], ", ".join(f"{k[5:]}={r[k]}" for k in r if k.startswith("axis.")), r["outcome"], r["vz_rms_m_s"], r["not_recovered"], r["violations"]]
            for r in worst
        ],
    )
    figures = _figures(rows, schemes, families, motors, found, out)
    md = out / "report.md"
    md.write_text("\n".join(lines) + "\n")
    cells = recovery_cells(rows)
    document = {
        "campaign": summary.get("campaign"),
        "rows": len(rows),
        "statuses": dict(statuses),
        "recovery": [
            {
                "fault": f,
                "motor": m,
                "scheme": s,
                "flights": len(g),
                "recovered": _rate([r for r in g if r["status"] == "flown"], "recovered")[0],
                "survived": _rate([r for r in g if r["status"] == "flown"], "survived")[0],
                "failed": dict(Counter(r["status"] for r in g if r["status"] in _FAILED)),
            }
            for (f, m, s), g in sorted(cells.items(), key=lambda kv: tuple(_sort_key(x) for x in kv[0]))
        ],
        "boundaries": found,
        "figures": figures,
    }
    (out / "report.json").write_text(json.dumps(document, indent=2, allow_nan=False) + "\n")
    return md


def main(argv: list[str]) -> int:
    """Entry point of ``quad campaign report``; 2 when DIR holds no table."""
    parser = argparse.ArgumentParser(prog="quad campaign report", description="Markdown report and figures of a campaign's table.")
    parser.add_argument("directory", type=Path, metavar="DIR", help="campaign directory (holding campaign.parquet)")
    parser.add_argument("--out", type=Path, default=None, help="output directory (default DIR/report)")
    args = parser.parse_args(argv)
    if not (args.directory / "campaign.parquet").is_file():
        print(f"quad campaign report: {args.directory}: no campaign.parquet (run quad campaign SPEC --out {args.directory} first)", file=sys.stderr)
        return 2
    out = args.out or args.directory / "report"
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"quad campaign report: --out {out}: cannot be used: {exc.strerror or exc}", file=sys.stderr)
        return 2
    command = "quad campaign report " + " ".join(argv)
    import pyarrow

    try:
        md = write_report(args.directory, out, command)
    except (OSError, pyarrow.ArrowException) as exc:
        print(f"quad campaign report: {args.directory / 'campaign.parquet'}: unreadable: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    print(f"quad campaign report: {md} (+ report.json, figures)")
    return 0
