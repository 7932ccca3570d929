"""``quad campaign reflight DIR ROW``: fly one row of a campaign through the ROS graph.

ROW is a row index, a flight name (``fault_space-00012``) or a prefix (>= 8 characters)
of a flight's key. The row's scenario (the table's ``scenario`` column) is written to
``DIR/reflights/<name>.yaml`` and flown by ``quad run`` (:func:`quad_bringup.run.main`),
which writes the bag, plots and report to ``--out`` (default
``DIR/reflights/<name>-<time>``); every other option goes to ``quad run`` (``--in-process``,
``--pin``, ``--timeout``, ...). The harness flies the graph's own flight bit for bit, so the
run's KPIs are then compared with the row's: a difference is reported and exits 1.
Otherwise the exit status is ``quad run``'s.
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

#: KPIs compared between the row and the reflight (none depends on the recovery band, which a spec may change).
COMPARED = (
    ("outcome", ("outcome",)),
    ("duration_s", ("duration_s",)),
    ("vz_rms_m_s", ("velocity_error", "vz", "rms")),
    ("vx_rms_m_s", ("velocity_error", "vx", "rms")),
    ("vy_rms_m_s", ("velocity_error", "vy", "rms")),
    ("max_abs_roll_rad", ("max_abs_roll_rad",)),
    ("switches", ("switching", "count")),
    ("saturated_fraction", ("saturated_fraction",)),
)


def find_row(rows: list[Mapping[str, Any]], selector: str) -> Mapping[str, Any]:
    """The row `selector` names (index, flight name or key prefix).

    Raises
    ------
    LookupError
        No row, or an ambiguous key prefix.
    """
    if selector.isdigit():
        index = int(selector)
        for row in rows:
            if row["index"] == index:
                return row
        raise LookupError(f"no row {index} (the table has rows 0..{len(rows) - 1})")
    named = [r for r in rows if r["name"] == selector]
    if named:
        return named[0]
    if len(selector) >= 8:
        keyed = [r for r in rows if r["key"].startswith(selector)]
        if len(keyed) == 1:
            return keyed[0]
        if len(keyed) > 1:
            raise LookupError(f"key prefix {selector!r} matches {len(keyed)} rows")
    raise LookupError(f"no row named {selector!r} (give an index, a flight name or a key prefix)")


def _dig(document: Mapping[str, Any], path: tuple[str, ...]) -> Any:
    value: Any = document
    for part in path:
        if not isinstance(value, Mapping):
            return None
        value = value.get(part)
    return value


def differences(row: Mapping[str, Any], kpis: Mapping[str, Any]) -> list[str]:
    """The :data:`COMPARED` KPIs on which the reflight's report (``kpis`` of report.json) differs from the row."""
    out = []
    for column, path in COMPARED:
        expected, got = row.get(column), _dig(kpis, path)
        if expected != got:  # exact: the harness is the graph's flight bit for bit
            out.append(f"{column}: row {expected!r}, reflight {got!r}")
    return out


def main(argv: list[str]) -> int:
    """Entry point of ``quad campaign reflight``."""
    parser = argparse.ArgumentParser(
        prog="quad campaign reflight", description="Fly one campaign row through the ROS graph (quad run); other options go to quad run."
    )
    parser.add_argument("directory", type=Path, metavar="DIR", help="campaign directory")
    parser.add_argument("row", metavar="ROW", help="row index, flight name or key prefix")
    parser.add_argument("--out", type=Path, default=None, help="run directory (default DIR/reflights/<name>-<time>)")
    args, run_args = parser.parse_known_args(argv)
    import pyarrow

    from quad_bringup.campaign.table import read_table, row_scenario

    try:
        rows = read_table(args.directory).to_pylist()
        row = find_row(rows, args.row)
    except (OSError, LookupError, pyarrow.ArrowException) as exc:
        print(f"quad campaign reflight: {args.directory}: {exc}", file=sys.stderr)
        return 2
    if row["status"] != "flown":
        print(f"quad campaign reflight: note: row {row['index']} is {row['status']} in the campaign ({row['error']})", file=sys.stderr)
    reflights = args.directory / "reflights"
    reflights.mkdir(parents=True, exist_ok=True)
    scenario_path = reflights / f"{row['name']}.yaml"
    scenario_path.write_text(
        f"# Row {row['index']} of campaign {args.directory} (key {row['key']}), written by quad campaign reflight.\n"
        + yaml.safe_dump(row_scenario(row), sort_keys=False, default_flow_style=None)
    )
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    run_dir = args.out or reflights / f"{row['name']}-{stamp}"
    from quad_bringup.run import EXIT_COMPLETED, EXIT_VEHICLE_LOST
    from quad_bringup.run import main as run_main

    status = run_main([str(scenario_path), "--out", str(run_dir), *run_args])
    report = run_dir / "report.json"
    if status not in (EXIT_COMPLETED, EXIT_VEHICLE_LOST) or row["status"] != "flown" or not report.is_file():
        return status
    diffs = differences(row, json.loads(report.read_text())["kpis"])
    if diffs:
        print("quad campaign reflight: the ROS graph's flight differs from the campaign row:\n  " + "\n  ".join(diffs), file=sys.stderr)
        return 1
    print(f"quad campaign reflight: row {row['index']}: the ROS graph's KPIs equal the campaign row's ({', '.join(c for c, _ in COMPARED)})")
    return status
