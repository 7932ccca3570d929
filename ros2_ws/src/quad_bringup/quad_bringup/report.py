"""``quad report BAG [BAG ...]``: the KPI table of recorded flights, in markdown and JSON.

Each BAG is a bag directory or a run directory holding ``bag/``. Its KPIs
(:mod:`quad_bringup.kpi`) are computed from the bag alone, the switching audited
against the certificate of the inner design the flight used (see
:func:`certificate_for`). The cross-run table (one row per bag) is printed, and
``report.md`` (the table, then every run's KPI sections) and ``report.json``
(``{"runs": [{"label", "bag", "headline", "kpis"}]}``) are written to ``--out``.

Example::

    quad report runs/ilom_switched-*/ runs/ilom_healthy-*/ --labels switched healthy --out /tmp/cmp
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter
from functools import cache
from pathlib import Path

import yaml

from quad_bringup.cli import EXIT_USAGE, output_dir_problem
from quad_bringup.flight_log import FlightLog, FlightLogError, read_flight
from quad_bringup.kpi import DEFAULT_BAND_M_S, DEFAULT_HOLD_S, HEADLINE_HEADERS, FlightKpis, KpiError, flight_kpis, jsonable
from quad_control.switching_supervisor import SwitchingCertificate

#: Violation messages listed per run in the markdown (all are in the JSON).
_LISTED_VIOLATIONS = 10


def bag_path(path: Path) -> Path:
    """`path` itself, or its ``bag/`` when `path` is a run directory."""
    return path / "bag" if (path / "bag").is_dir() and not (path / "metadata.yaml").exists() else path


def _run_parameters(run_dir: Path) -> tuple[Path, dict]:
    """The run's ``params/quad_control.yaml`` and its ``ros__parameters`` ({} when there is no such file).

    Raises
    ------
    KpiError
        The file exists but cannot be read or is not a ``quad_control: ros__parameters:`` mapping.
    """
    path = run_dir / "params" / "quad_control.yaml"
    if not path.is_file():
        return path, {}
    try:
        parameters = yaml.safe_load(path.read_text(encoding="utf-8"))["quad_control"]["ros__parameters"]
    except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise KpiError(f"{path}: not a quad_control parameter file ({' '.join(str(exc).split())})") from None
    if not isinstance(parameters, dict):
        raise KpiError(f"{path}: key quad_control.ros__parameters = {parameters!r}: expected a mapping")
    return path, parameters


def design_stem(log: FlightLog, run_dir: Path) -> str | None:
    """The inner design a flight used: the controller's status ``inner_design``, else the run's ``params/quad_control.yaml``.

    Raises
    ------
    KpiError
        The parameter file exists but has no ``quad_control.ros__parameters.inner_design`` string.
    """
    status = log.node_status.get("quad_control", {})
    stem = status.get("inner_design")
    if stem:
        return stem
    path, parameters = _run_parameters(run_dir)
    if not parameters or status.get("command_source") or parameters.get("command_source"):
        return None  # no controller, or an external one (quad_bringup.command_source): no gain file, no certificate
    stem = parameters.get("inner_design")
    if not isinstance(stem, str):
        raise KpiError(f"{path}: key quad_control.ros__parameters.inner_design = {stem!r}: expected a gain-file stem")
    return stem


def gains_dir_of(run_dir: Path) -> Path:
    """The gain directory the run's controller read (its ``gains_dir`` parameter), else the committed one.

    Raises
    ------
    KpiError
        The run's parameter file is unreadable or its ``gains_dir`` is no string.
    """
    from quad_control.gains.catalogue import GAINS_DIR

    path, parameters = _run_parameters(run_dir)
    gains_dir = parameters.get("gains_dir", "")
    if not isinstance(gains_dir, str):
        raise KpiError(f"{path}: key quad_control.ros__parameters.gains_dir = {gains_dir!r}: expected a directory")
    return Path(gains_dir) if gains_dir else GAINS_DIR


@cache
def certificate_of(stem: str, gains_dir: Path | None = None) -> SwitchingCertificate:
    """The switching certificate of the design named `stem` in `gains_dir` (default: the committed gain files),
    state-dependent for the chapter-7 ``ch7_*`` designs. `stem` comes from the bag: a name, never a path.

    Raises
    ------
    KpiError
        `stem` is not a design name, there is no such gain file, or it does not load.
    """
    from quad_control.configuration import design_path
    from quad_control.gains.catalogue import GAINS_DIR
    from quad_control.gains.gainfile import GainFileError, load_gain_file
    from quad_sim.errors import ParameterError

    try:
        path = design_path(stem, gains_dir or GAINS_DIR, "the flight", "inner_design")
        design = load_gain_file(path)
    except ParameterError as exc:
        raise KpiError(f"{exc}, cannot audit the switching") from None
    except GainFileError as exc:
        raise KpiError(str(exc)) from None
    return SwitchingCertificate.from_design(design, state_dependent=stem.startswith("ch7_"))


def certificate_for(log: FlightLog, run_dir: Path) -> SwitchingCertificate | None:
    """The certificate to audit `log` against: None for a flight without controller state or a known design.

    Raises
    ------
    KpiError
        Naming the bag, when the design is known but its gain file is missing or broken.
    """
    if log.control.shape[0] == 0:
        return None
    try:
        stem = design_stem(log, run_dir)
        return None if stem is None else certificate_of(stem, gains_dir_of(run_dir))
    except KpiError as exc:
        raise KpiError(f"{log.source}: {exc}") from None


def bag_kpis(path: Path, band_m_s: float = DEFAULT_BAND_M_S, hold_s: float = DEFAULT_HOLD_S) -> FlightKpis:
    """KPIs of the bag (or run directory) `path`.

    Raises
    ------
    FlightLogError, KpiError
        Naming the bag.
    """
    bag = bag_path(path)
    log = read_flight(bag)
    return flight_kpis(log, certificate_for(log, bag.parent), band_m_s, hold_s)


def cell(value) -> str:
    """A markdown table cell: n/a for None, 4 significant digits for floats, lists comma-separated."""
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(cell(v) for v in value)
    return str(value)


def _table(header: list[str], rows: list[list]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]


def comparison_markdown(labels: list[str], runs: list[FlightKpis]) -> list[str]:
    """The cross-run table: one row per run, the :data:`~quad_bringup.kpi.HEADLINE_HEADERS` columns."""
    rows = [[label, *k.headline().values()] for label, k in zip(labels, runs)]
    return _table(["run", *HEADLINE_HEADERS.values()], rows)


def _status_or(value: float | None, status: str) -> str:
    return cell(value) if value is not None else status


def kpi_markdown(kpis: FlightKpis, heading: str = "##") -> list[str]:
    """Markdown sections of one run's KPIs (flight, tracking, fault events, detector, switching)."""
    lines = [f"{heading} Flight", ""]
    lines += _table(
        ["quantity", "value"],
        [
            ["outcome", kpis.outcome],
            ["duration [s]", kpis.duration_s],
            ["vehicle lost at [s]", kpis.lost_at_s],
            *([["why lost", kpis.lost_reason]] if kpis.lost_reason else []),
            *([["unrecoverable", kpis.unrecoverable]] if kpis.unrecoverable else []),
            ["max abs roll [rad]", kpis.max_abs_roll_rad],
            ["max abs pitch [rad]", kpis.max_abs_pitch_rad],
            ["time saturated [s]", kpis.saturated_s],
            ["fraction saturated", kpis.saturated_fraction],
            ["fallback flown [s]", kpis.fallback_s],
        ],
    )
    lines += ["", f"{heading} Tracking error (truth - reference)", ""]
    if kpis.velocity_error is None:
        lines.append("n/a: the bag has no controller state (/quad/control/state).")
    else:
        axes = {**kpis.velocity_error, **kpis.attitude_error}
        lines += _table(["axis", "RMS", "peak", "unit"], [[a, e.rms, e.peak, e.unit] if e else [a, None, None, None] for a, e in axes.items()])
    lines += ["", f"{heading} Fault events", ""]
    if kpis.events:
        lines += _table(
            ["t [s]", "motor", "change", "detection latency [s]", "controller switch latency [s]", "recovery time [s]"],
            [
                [e.t_s, e.motor, f"{e.previous} -> {e.kind}", _status_or(e.latency_s, e.detection), e.switch_latency_s, _status_or(e.recovery_s, e.recovery)]
                for e in kpis.events
            ],
        )
        lines += ["", f"Recovery: velocity error inf-norm within {kpis.band_m_s:g} m/s for {kpis.hold_s:g} s, before the next fault change."]
    else:
        lines.append("No fault changes.")
    lines += ["", f"{heading} Detector", ""]
    if kpis.detector is None:
        lines.append("n/a: the bag has no detector decisions.")
    else:
        for name, alarms in (
            ("False alarms", kpis.detector.false_alarms),
            ("Wrong isolations", kpis.detector.wrong_isolations),
            ("Spurious recoveries", kpis.detector.spurious_recoveries),
        ):
            listed = ", ".join(f"M{a.motor} at {a.t_s:.3f} s" for a in alarms)
            lines.append(f"- {name}: {len(alarms)}" + (f" ({listed})" if alarms else ""))
    lines += ["", f"{heading} Switching", ""]
    sw = kpis.switching
    if sw is None:
        lines.append("n/a: the bag has no controller state.")
        return lines
    lines += _table(
        ["quantity", "value"],
        [
            ["controller switches", sw.count],
            ["switches per second", sw.per_s],
            ["shortest interval [s]", sw.min_interval_s],
            ["certificate", sw.certificate or "none (not audited)"],
            ["violations", None if sw.violations is None else len(sw.violations)],
        ],
    )
    if sw.violations:
        by_kind = Counter(v.kind.value for v in sw.violations)
        lines += ["", "Violations by kind: " + ", ".join(f"{k} {n}" for k, n in sorted(by_kind.items())), ""]
        lines += [f"- {v.message}" for v in sw.violations[:_LISTED_VIOLATIONS]]
        if len(sw.violations) > _LISTED_VIOLATIONS:
            lines.append(f"- ... {len(sw.violations) - _LISTED_VIOLATIONS} more in report.json")
    return lines


def _label(path: Path) -> str:
    path = path.resolve()
    return path.parent.name if path.name == "bag" else path.name


def main(argv: list[str]) -> int:
    """Entry point of ``quad report``; returns the exit status (2: unreadable bag or bad arguments)."""
    parser = argparse.ArgumentParser(prog="quad report", description="The KPI table of recorded flights, printed and written as report.md and report.json.")
    parser.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="bag directory or run directory (with bag/)")
    parser.add_argument("--labels", nargs="+", help="one name per BAG for the table (default: the run directory's name)")
    parser.add_argument("--out", type=Path, default=None, help="directory for report.md and report.json (default: current directory)")
    parser.add_argument("--band", type=float, default=DEFAULT_BAND_M_S, help=f"recovery band of the velocity error [m/s] (default {DEFAULT_BAND_M_S:g})")
    parser.add_argument("--hold", type=float, default=DEFAULT_HOLD_S, help=f"time the error must stay in the band [s] (default {DEFAULT_HOLD_S:g})")
    args = parser.parse_args(argv)
    labels = args.labels or [_label(b) for b in args.bags]
    if len(labels) != len(args.bags):
        return _refuse(f"{len(labels)} labels for {len(args.bags)} bags")
    if not (math.isfinite(args.band) and args.band > 0 and math.isfinite(args.hold) and args.hold >= 0):
        return _refuse(f"--band {args.band:g} must be finite and > 0 and --hold {args.hold:g} finite and >= 0")
    out = args.out or Path.cwd()
    problem = output_dir_problem(out)
    if problem:
        return _refuse(f"--out {problem}")
    runs = []
    for path in args.bags:
        try:
            runs.append(bag_kpis(path, args.band, args.hold))
        except (FlightLogError, KpiError) as exc:
            return _refuse(str(exc))
    table = comparison_markdown(labels, runs)
    print("\n".join(table))
    md = ["# Flight KPIs", "", *table]
    for label, kpis in zip(labels, runs):
        md += ["", f"## {label}", "", f"Bag: `{kpis.source}`", "", *kpi_markdown(kpis, heading="###")]
    document = {"runs": [{"label": label, "bag": k.source, "headline": jsonable(k.headline()), "kpis": k.to_dict()} for label, k in zip(labels, runs)]}
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / "report.md").write_text("\n".join(md) + "\n")
        (out / "report.json").write_text(json.dumps(document, indent=2, allow_nan=False) + "\n")
    except OSError as exc:
        return _refuse(f"--out {out}: cannot write the report: {exc.strerror or exc}")
    print(f"quad report: {out / 'report.md'} (+ report.json)")
    return 0


def _refuse(message: str) -> int:
    """Print `message` as the one error line of ``quad report``; the bad-input status."""
    print(f"quad report: {' '.join(message.split())}", file=sys.stderr)
    return EXIT_USAGE
