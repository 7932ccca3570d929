"""``quad plot BAG [BAG ...]``: PNG figures of recorded flights, several bags overlaid.

Writes one PNG per figure (:mod:`quad_bringup.figures`) into ``--out``, by
default the ``plots/`` directory of the first bag's run (``quad run`` writes
``RUN/bag``), or ``./plots`` for a bag elsewhere, and prints each path. A
missing or corrupt bag, bad options or an unusable ``--out`` end it with status 2
and a one-line error naming the file, before any figure is written.

Examples
--------
``quad plot runs/switched/bag runs/healthy/bag --labels switched healthy-only``
    The seed's comparisons of Figs. 6.14-6.17 in five PNGs.
``quad plot runs/a/bag runs/b/bag --figures velocity,fault``
    Only the velocity tracking and the fault / controller-index figures.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from quad_bringup import figures
from quad_bringup.cli import EXIT_USAGE, output_dir_problem
from quad_bringup.flight_log import FlightLog, FlightLogError, read_flight

#: Figure names accepted by ``--figures``, in the order they are written; each is ``<name>.png``.
FIGURE_NAMES = ("velocity", "euler", "yaw_rate", "forces", "fault")
DPI = 120


def default_out_dir(bag: Path) -> Path:
    """``plots/`` of the run holding `bag` when it is a ``quad run`` bag (``RUN/bag``), else ``./plots``."""
    return bag.parent / "plots" if bag.name == "bag" else Path.cwd() / "plots"


def build(name: str, logs: list[FlightLog], labels: list[str] | None, args: argparse.Namespace):
    """The figure `name` of `logs`, with the options of the command line."""
    if name == "velocity":
        return figures.velocity_tracking(logs, labels)
    if name == "euler":
        return figures.euler_angles(logs, labels, yaw_reference=args.yaw_reference)
    if name == "yaw_rate":
        return figures.yaw_rate(logs, labels, yaw_reference=args.yaw_reference)
    if name == "forces":
        return figures.rotor_forces(logs, labels)
    return figures.fault_and_controller(logs, labels, motor=args.motor, effectiveness=figures.effectiveness_profiles(logs))


def _figure_list(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = sorted(set(names) - set(FIGURE_NAMES))
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"unknown figure(s) {unknown}; choose from {','.join(FIGURE_NAMES)}")
    return [n for n in FIGURE_NAMES if n in names]


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``quad plot``; returns the exit status (0 written, 2 bad arguments or bag)."""
    parser = argparse.ArgumentParser(prog="quad plot", description=__doc__.splitlines()[0])
    parser.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="bag directories to overlay")
    parser.add_argument("--out", type=Path, default=None, help="output directory (default: RUN/plots of the first bag, or ./plots)")
    parser.add_argument("--labels", nargs="+", default=None, metavar="NAME", help="legend name of each bag (default: its run directory)")
    parser.add_argument("--figures", type=_figure_list, default=list(FIGURE_NAMES), help=f"comma-separated subset of {','.join(FIGURE_NAMES)} (default: all)")
    parser.add_argument(
        "--yaw-reference",
        choices=figures.YAW_REFERENCES,
        default=None,
        help="what the controller's yaw_ref is: rate (ILOM) or angle (ILOC, chapter 7); default: each bag's own controller status",
    )
    parser.add_argument("--motor", type=int, choices=(1, 2, 3, 4), default=None, help="motor of the fault figure (default: the first faulty one)")
    args = parser.parse_args(argv)
    if args.labels is not None and len(args.labels) != len(args.bags):
        parser.error(f"--labels: {len(args.labels)} names for {len(args.bags)} bags")
    out = args.out or default_out_dir(args.bags[0])
    problem = output_dir_problem(out)
    if problem:
        return _refuse(f"--out {problem}")
    try:
        logs = [read_flight(bag) for bag in args.bags]
        built = [(name, build(name, logs, args.labels, args)) for name in args.figures]
    except FlightLogError as exc:
        return _refuse(str(exc))
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, fig in built:
            path = out / f"{name}.png"
            fig.savefig(path, dpi=DPI)
            print(path)
    except OSError as exc:
        return _refuse(f"--out {out}: cannot write the figures: {exc.strerror or exc}")
    return 0


def _refuse(message: str) -> int:
    """Print `message` as the one error line of ``quad plot``; the bad-input status."""
    print(f"quad plot: {' '.join(message.split())}", file=sys.stderr)
    return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
