"""``quad campaign``: fly a campaign, report it, or fly one of its rows through the ROS graph.

::

    quad campaign SPEC [--workers N] [--scheduler ADDRESS] [--out DIR] [--no-progress] [--retable]
    quad campaign report DIR [--out OUT]
    quad campaign reflight DIR ROW [--out RUN_DIR] [quad run options]

SPEC is a campaign file or a shipped campaign's name (``ros2_ws/src/quad_bringup/campaigns``).
DIR defaults to ``runs/campaigns/<name>``; rerunning the same spec there flies only what
the journal lacks. Exit statuses: 0 every flight has its row (whatever the flights' own
outcomes), 1 some flights were lost to dead workers (a rerun retries them), 2 a bad spec,
flight or argument (nothing flew), 130 interrupted (the table has ``pending`` rows).
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

EXIT_OK = 0
EXIT_LOST = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


def campaigns_dir() -> Path:
    """Directory of the shipped campaign specs: ``campaigns/`` of the source package, or of
    ``share/quad_bringup`` in the ament index (:func:`quad_msgs_py.package_data.package_share`)."""
    from quad_msgs_py.package_data import package_share

    return package_share("quad_bringup", Path(__file__).resolve().parents[2]) / "campaigns"


def resolve_spec(arg: str) -> Path:
    """A spec path, or the file of a shipped campaign named `arg`."""
    path = Path(arg)
    if path.suffix in (".yaml", ".yml") or path.is_file():
        return path
    return campaigns_dir() / f"{arg}.yaml"


def _shipped() -> str:
    names = sorted(p.stem for p in campaigns_dir().glob("*.yaml")) if campaigns_dir().is_dir() else []
    return "shipped campaigns: " + (", ".join(names) or "none")


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="quad campaign",
        description="Fly every flight of a campaign spec on a Dask cluster and write its Parquet table.",
        epilog=f"{_shipped()}. Also: quad campaign report DIR, quad campaign reflight DIR ROW. Exit status: 0 every flight has its row, "
        "1 flights lost to dead workers (rerun), 2 a bad spec, flight or argument (nothing flew), 130 interrupted.",
    )
    parser.add_argument("spec", metavar="SPEC", help="campaign spec file or shipped campaign name")
    parser.add_argument("--workers", type=int, default=None, help="worker processes of the embedded LocalCluster (default: one per core)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run on an existing Dask cluster (tcp://HOST:PORT) instead")
    parser.add_argument("--out", type=Path, default=None, help="campaign directory (default runs/campaigns/<name>)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.add_argument(
        "--retable", action="store_true", help="only rewrite DIR's table from its journal, with the keys it has (after a table layout change; flies nothing)"
    )
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers {args.workers}: expected >= 1")
    if args.workers is not None and args.scheduler is not None:
        parser.error("--workers applies to the embedded cluster; an existing cluster (--scheduler) has its own workers")
    from quad_bringup.campaign.engine import retable, run_campaign
    from quad_bringup.campaign.spec import CampaignError, load_spec

    try:
        spec = load_spec(resolve_spec(args.spec))
    except CampaignError as exc:
        print(f"quad campaign: {exc}", file=sys.stderr)
        return EXIT_USAGE
    directory = args.out or Path.cwd() / "runs" / "campaigns" / spec.name
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"quad campaign: --out {directory}: cannot be used as the campaign directory: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    if args.retable:
        try:
            print(f"quad campaign: {directory / 'campaign.parquet'}: {retable(spec, directory)} rows rewritten")
        except CampaignError as exc:
            print(f"quad campaign: {exc}", file=sys.stderr)
            return EXIT_USAGE
        return EXIT_OK
    print(f"quad campaign: {spec.name}: {spec.size} flights -> {directory}", file=sys.stderr)
    try:
        result = run_campaign(spec, directory, workers=args.workers, scheduler=args.scheduler, progress=not args.no_progress)
    except CampaignError as exc:
        print(f"quad campaign: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"quad campaign: interrupted; finished flights are in {directory / 'journal.jsonl'}, rerun to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    statuses = ", ".join(f"{n} {s}" for s, n in result.by_status.items())
    rate = f", {result.flown / result.fly_wall_s:.2f} flights/s on {result.workers} worker(s)" if result.fly_wall_s > 0 else ""
    print(f"quad campaign: {result.flights} rows ({statuses}); {result.resumed} from the journal, {result.flown} flown in {result.wall_s:.1f} s{rate}")
    print(f"  table:   {directory / 'campaign.parquet'}")
    print(f"  report:  quad campaign report {directory}")
    return EXIT_LOST if result.by_status.get("lost") else EXIT_OK


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``quad campaign``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    # SIGTERM ends a campaign like Ctrl-C: the cluster is closed and the table written.
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    if argv and argv[0] == "report":
        from quad_bringup.campaign.report import main as report_main

        return report_main(argv[1:])
    if argv and argv[0] == "reflight":
        from quad_bringup.campaign.reflight import main as reflight_main

        return reflight_main(argv[1:])
    return _run(argv)


if __name__ == "__main__":
    sys.exit(main())
