"""``quad run [SCENARIO]``: fly a scenario through the ROS graph and write bag, plots and report.

Every node runs in its own process on a private ROS domain (see
:mod:`quad_bringup.launcher`), or with ``--in-process`` all in this process on
one executor (:mod:`quad_bringup.in_process`; same flight, sample for sample);
the simulator runs lockstep to the end of the scenario; the recorder writes
``bag/``; then ``plots/``, ``report.md`` and ``report.json`` are made from the
bag alone. The scenario file is copied to ``scenario.yaml`` in the run directory.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from quad_bringup.cli import output_dir_problem
from quad_bringup.completeness import PUBLISHED
from quad_bringup.launcher import Launch, LaunchError, LaunchResult, NodeSpec, pinned
from quad_bringup.recording import COMPRESSIONS, DEFAULT_COMPRESSION, STORAGES
from quad_bringup.scenario import Scenario, ScenarioError, dump_resolved, load_scenario
from quad_msgs_py import topics
from quad_msgs_py.runtime import EXECUTOR_ENV, EXECUTORS

NOT_BUILT = "Open-loop feed-forward: the rotors get the hover thrust m g / 4 and nothing corrects a fault or a disturbance."

#: Exit statuses of ``quad run`` (documented in the README).
EXIT_COMPLETED = 0  # flown to the end, every sample in the bag
EXIT_FAILED = 1  # the run could not be made or checked: launch failure, samples lost, unreadable bag
EXIT_USAGE = 2  # bad arguments or a bad scenario; nothing was started
EXIT_VEHICLE_LOST = 3  # the vehicle was lost: out of the flight envelope, or diverged (quad_bringup.kpi)
EXIT_UNRECOVERABLE = 4  # the controller declared the fault unrecoverable (whatever happened to the vehicle then)
EXIT_ABORTED = 5  # a node the flight needs ended, a foreign publisher stopped it, or --timeout ran out
EXIT_INTERRUPTED = 130  # SIGINT / SIGTERM
DEFAULT_FOXGLOVE_PORT = 8765  # Foxglove's own default


def scenarios_dir() -> Path:
    """Directory of the shipped scenario files: ``scenarios/`` of the source package, or of
    ``share/quad_bringup`` in the ament index (:func:`quad_msgs_py.package_data.package_share`)."""
    from quad_msgs_py.package_data import package_share

    return package_share("quad_bringup", Path(__file__).resolve().parents[1]) / "scenarios"


def resolve_scenario(arg: str | None) -> Path:
    """A path, or the name of a shipped scenario (``default`` when omitted)."""
    if arg is None:
        return scenarios_dir() / "default.yaml"
    path = Path(arg)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    return scenarios_dir() / f"{arg}.yaml"


@dataclass(frozen=True)
class LiveView:
    """``quad run --foxglove``: where the live view (:mod:`quad_bringup.foxglove_bridge`) serves the flight.

    Attributes
    ----------
    port : int
        TCP port of its WebSocket server (0: any free port).
    host : str
        Address it binds: loopback by default, so no other host can connect.
    wait_for_client : bool
        The flight starts once a Foxglove client has subscribed (within the launch's connect timeout).
    """

    port: int = DEFAULT_FOXGLOVE_PORT
    host: str = "127.0.0.1"
    wait_for_client: bool = False


def graph(
    scenario: Scenario,
    bag: Path | None,
    run_dir: Path | None = None,
    *,
    storage: str = "mcap",
    compression: str | None = None,
    live_view: LiveView | None = None,
) -> list[NodeSpec]:
    """The node processes flying `scenario`, recording to `bag` (the simulator held to the bag's pace,
    see :data:`quad_bringup.scenario.RECORDER_LAG_S`); with `bag` None, the flight alone (benchmarks).
    `storage` and `compression` (None: the storage's default) are the recorder's. With `live_view`,
    the Foxglove bridge too: a node of its own, off the lockstep loop, not essential to the flight,
    connected (serving) before the simulator starts.

    The detector, when there is one, is started and connected before the simulator (its ready
    file in `run_dir`, default the bag's directory): a detector that cannot start fails the
    launch before t = 0. It is the one node a flight survives losing, when a fallback design
    takes over from it (``essential`` False).
    """
    params = {name: p["ros__parameters"] for name, p in scenario.node_parameters(recording=bag is not None).items()}
    ready_dir = run_dir if run_dir is not None else (bag.parent if bag is not None else None)
    others = []
    for name, module in scenario.node_modules.items():
        if name not in params or name == "quad_sim":
            continue
        ready = ""
        if name == "quad_fdd" and ready_dir is not None:
            ready = str(ready_dir / "quad_fdd.ready")
            params[name]["ready_file"] = ready
        essential = not (name == "quad_fdd" and params.get("quad_control", {}).get("fallback_design"))
        others.append(NodeSpec(name, module, params[name], ready_file=ready, essential=essential))
    recording = bag is not None
    trusted = trusted_publishers(params, recording)
    params["quad_sim"]["trusted_publishers"] = trusted
    if "quad_control" in params:
        params["quad_control"]["trusted_publishers"] = trusted
    start = ""
    if ready_dir is not None:  # the simulator loads while the others connect; it flies once they have (NodeSpec.start_file)
        start = params["quad_sim"]["start_file"] = str(ready_dir / "quad_sim.start")
    flight = others + [NodeSpec("quad_sim", scenario.node_modules["quad_sim"], params["quad_sim"], start_file=start)]
    if bag is None:
        return flight
    # The recorder must have matched every publisher of the other nodes before the simulator
    # (which itself waits for the recorder on its own topics) produces the first sample.
    expected = sorted({t.name for n in others for t in PUBLISHED[n.name]})
    # No use_sim_time: the recorder stamps from the messages, and a second /clock reader
    # in its process (rclpy's time source) was seen to coincide with a lost /clock tail.
    recorder = {
        "output": str(bag),
        "use_sim_time": False,
        "expected_topics": expected,
        "ready_file": str(bag.parent / "recorder.ready"),
        "storage": storage,
        "compression": compression or DEFAULT_COMPRESSION.get(storage, ""),
        "closing_file": str(bag.parent / "recorder.closing"),  # the launcher waits while it exists (Launch.stop)
    }
    nodes = [NodeSpec("recorder", "quad_bringup.recorder", recorder, ready_file=recorder["ready_file"], finishes_itself=True)]
    if live_view is not None:
        bridge = {
            "host": live_view.host,
            "port": live_view.port,
            "wait_for_client": live_view.wait_for_client,
            "ready_file": str(bag.parent / "foxglove_bridge.ready"),
        }
        nodes.append(
            NodeSpec("foxglove_bridge", "quad_bringup.foxglove_bridge", bridge, ready_file=bridge["ready_file"], finishes_itself=True, essential=False)
        )
    return nodes + flight


def trusted_publishers(params: dict, recording: bool) -> list[str]:
    """The ``trusted_publishers`` parameter of the flight's nodes: who may publish each topic the vehicle depends on.

    The sensors and ``/clock`` come from the simulator, the rotor commands from the command
    source, the decisions from the detector, the recorder's progress from the recorder.
    """
    source = "/feedforward" if "feedforward" in params else "/quad_control"
    table = {
        topics.SENSORS.name: "/quad_sim",
        topics.CLOCK.name: "/quad_sim",
        topics.ROTOR_COMMANDS.name: source,
        **({topics.FDD_DECISION.name: "/quad_fdd"} if "quad_fdd" in params else {}),
        **({topics.RECORDER_PROGRESS.name: "/recorder"} if recording else {}),
    }
    return [f"{topic}={node}" for topic, node in table.items()]


def shipped_scenarios() -> dict[str, str]:
    """Every shipped scenario's name (as ``quad run NAME`` takes it) and its description, shortened to one line."""
    import textwrap

    import yaml

    root = scenarios_dir()
    out = {}
    for path in sorted(root.rglob("*.yaml")):
        try:
            data = yaml.safe_load(path.read_text())
        except (OSError, UnicodeDecodeError, yaml.YAMLError):
            data = None
        text = " ".join(str(data.get("description", "")).split()) if isinstance(data, dict) else ""
        out[path.relative_to(root).with_suffix("").as_posix()] = textwrap.shorten(text, 110, placeholder=" ...")
    return out


def _controller_note(scenario: Scenario) -> str:
    """The report's first note: what flew (the thesis's scheme and its gain file, or the scenario's command source)."""
    if scenario.controller == "feedforward":
        return NOT_BUILT
    if scenario.controller == "external":
        return f"controller: external (command source {scenario.controller_parameters['command_source']})"
    return f"controller: {scenario.controller} ({scenario.inner_design}, re-initialisation {scenario.reinitialise})"


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a TCP port 0..65535 (0: any free port)")
    return port


def main(argv: list[str] | None = None) -> int:
    names = ", ".join(shipped_scenarios())
    parser = argparse.ArgumentParser(
        prog="quad run", description=__doc__.splitlines()[0], epilog=f"shipped scenarios: {names} (quad run --list says what each flies)"
    )
    parser.add_argument("scenario", nargs="?", help="scenario file or shipped scenario name (default: default)")
    parser.add_argument("--list", action="store_true", help="list the shipped scenarios with what each flies, and exit")
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: runs/<name>-<time>)")
    parser.add_argument(
        "--timeout",
        type=float,
        default=600.0,
        help="wall-clock limit of the flight [s] from the simulator's start (default 600); a flight it stops is reported as aborted, with its report",
    )
    placement = parser.add_mutually_exclusive_group()
    placement.add_argument("--in-process", action="store_true", help="every node in this process on one executor (tests, batch runs)")
    placement.add_argument(
        "--pin",
        action="store_true",
        help="one process per node, placed on CPUs for lockstep (simulator and controller on one, detector on another; launcher.pinned)",
    )
    parser.add_argument("--executor", choices=EXECUTORS, default=None, help=f"executor of the lockstep nodes (default ${EXECUTOR_ENV} or events)")
    parser.add_argument("--storage", choices=STORAGES, default="mcap", help="bag storage (default mcap)")
    parser.add_argument("--compression", choices=COMPRESSIONS, default=None, help="MCAP chunk compression (default zstd; sqlite3 bags are uncompressed)")
    parser.add_argument(
        "--check",
        action="store_true",
        help="validate the scenario (and --out) completely and print what it resolves to "
        "(every node's parameters, the gain files, simulated and design vehicle, the faults); start nothing. Exit 0 valid, 2 not",
    )
    parser.add_argument(
        "--foxglove",
        nargs="?",
        type=_port,
        const=DEFAULT_FOXGLOVE_PORT,
        default=None,
        metavar="PORT",
        help=f"serve the live flight to Foxglove (WebSocket, default port {DEFAULT_FOXGLOVE_PORT}; layouts/ has a layout for it)",
    )
    parser.add_argument("--foxglove-host", default="127.0.0.1", metavar="HOST", help="address the live view binds (default 127.0.0.1: this machine only)")
    parser.add_argument("--foxglove-wait", action="store_true", help="start the flight once a Foxglove client subscribes (within 120 s)")
    parser.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="a progress bar (simulated time, real-time factor, ETA) with faults and switches as they happen (default: when stderr is a terminal)",
    )
    args = parser.parse_args(argv)
    if args.list:
        for name, description in shipped_scenarios().items():
            print(f"{name:26s} {description}")
        return EXIT_COMPLETED
    if args.foxglove is None and (args.foxglove_wait or args.foxglove_host != "127.0.0.1"):
        parser.error("argument --foxglove-host/--foxglove-wait: only with --foxglove")
    if args.foxglove is not None and args.in_process:
        parser.error("argument --foxglove: the live view runs in a process of its own, off the flight; not with --in-process")
    live_view = None if args.foxglove is None else LiveView(args.foxglove, args.foxglove_host, args.foxglove_wait)
    if not (math.isfinite(args.timeout) and args.timeout > 0):
        parser.error(f"argument --timeout: {args.timeout:g}: expected a finite number of seconds > 0")
    if args.storage == "sqlite3" and args.compression not in (None, "none"):
        parser.error(f"argument --compression: {args.compression!r}: sqlite3 bags are not compressed (use --storage mcap, or --compression none)")
    if args.executor:
        os.environ[EXECUTOR_ENV] = args.executor  # inherited by the node processes
    path = resolve_scenario(args.scenario)
    try:
        scenario = load_scenario(path)
    except ScenarioError as exc:
        print(f"quad run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    run_dir = args.out or Path.cwd() / "runs" / f"{scenario.name}-{stamp}"
    problem = output_dir_problem(run_dir, must_be_empty=True)
    if problem:
        print(f"quad run: --out {problem}", file=sys.stderr)
        return EXIT_USAGE
    if args.check:
        return _check(scenario, run_dir, args)
    bag = run_dir / "bag"
    where = "in this process" if args.in_process else "one process per node"
    print(f"quad run: flying '{scenario.name}' ({scenario.sim.duration_s:g} s simulated, {where}) -> {run_dir}")
    if scenario.controller == "feedforward":
        print(f"quad run: NOTE {NOT_BUILT}")
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, run_dir / "scenario.yaml")
    except OSError as exc:
        print(f"quad run: --out {run_dir}: cannot write the run directory: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    show_progress = args.progress or (args.progress is None and sys.stderr.isatty())
    if args.in_process:
        from quad_bringup.in_process import InProcessLaunch

        nodes = graph(scenario, bag, run_dir, storage=args.storage, compression=args.compression)
        if show_progress:  # the bar as one more node of the graph (quad_bringup.progress_monitor)
            from quad_bringup.progress_monitor import progress_node

            nodes.append(progress_node(scenario.sim.duration_s))
        launch = InProcessLaunch(nodes, primary="quad_sim", run_dir=run_dir, timeout_s=args.timeout)
    else:
        nodes = graph(scenario, bag, run_dir, storage=args.storage, compression=args.compression, live_view=live_view)
        try:
            nodes = pinned(nodes) if args.pin else nodes
        except LaunchError as exc:
            print(f"quad run: --pin: {exc}", file=sys.stderr)
            return EXIT_USAGE
        launch = Launch(nodes, primary="quad_sim", run_dir=run_dir, timeout_s=args.timeout)
    progress = None
    if not args.in_process and show_progress:
        from quad_bringup.progress_monitor import FlightProgress

        progress = FlightProgress(launch, scenario.sim.duration_s, sys.stderr)
        progress.start()
    try:
        result = launch.run()
    except LaunchError as exc:
        print(f"quad run: FAILED: {exc}", file=sys.stderr)
        return EXIT_FAILED
    finally:
        if progress is not None:
            progress.stop()
    if result.interrupted:
        print("quad run: interrupted; every node stopped", file=sys.stderr)
        return EXIT_INTERRUPTED
    return _finish(scenario, run_dir, bag, result, args.timeout)


def _check(scenario: Scenario, run_dir: Path, args: argparse.Namespace) -> int:
    """``--check``: the resolved configuration as YAML on stdout, every node's parameters as a run writes them; nothing is started."""
    nodes = graph(scenario, run_dir / "bag", run_dir, storage=args.storage, compression=args.compression)
    document = {
        **scenario.resolved(),
        "run_directory": str(run_dir),
        "nodes": {n.name: {"module": n.module, "ros__parameters": n.parameters} for n in nodes},
    }
    print(f"# quad run --check: {scenario.source} is valid; nothing was started")
    print(dump_resolved(document), end="")
    return EXIT_COMPLETED


def _flight_end(result: LaunchResult, timeout_s: float, last_t_s: float) -> str:
    """The outcome of a flight the launch stopped, or "" when it flew to the end."""
    if result.aborted is not None:
        return f"aborted: {result.aborted.describe()} at t = {last_t_s:.3f} s"
    if result.timed_out:
        return f"aborted: not finished within --timeout {timeout_s:g} s of wall time (flown to t = {last_t_s:.3f} s)"
    return ""


def _readable_bag(bag: Path, result: LaunchResult) -> Path:
    """`bag`, or the bag rebuilt from it when the recorder was killed before closing it."""
    from quad_bringup.recording import RecorderError, recover_bag

    if not any(e.node == "recorder" for e in result.exits) or not bag.is_dir():
        return bag
    try:
        return recover_bag(bag, overwrite=True)
    except RecorderError:
        return bag  # reading it then says what is wrong


def _nothing_flown(run_dir: Path, bag: Path, result: LaunchResult, timeout_s: float, why: str) -> int:
    """A bag with no flight in it: the simulator's own reason if it stopped before t = 0 (a minimal report), else a failure."""
    import json

    from quad_bringup.flight_log import read_statuses

    sim = read_statuses(bag).get("quad_sim", {}) if bag.is_dir() else {}
    end = _flight_end(result, timeout_s, 0.0)
    if sim.get("outcome") == "aborted":
        end = f"aborted before t = 0: {sim.get('reason') or 'by the simulator'}"
    if not end:
        print(f"quad run: FAILED: {why}", file=sys.stderr)
        return EXIT_FAILED
    (run_dir / "report.md").write_text(f"# Flight report\n\n| quantity | value |\n|---|---|\n| outcome | {end} |\n")
    (run_dir / "report.json").write_text(json.dumps({"kpis": {"outcome": end}, "node_exits": [e.describe() for e in result.exits]}, indent=2) + "\n")
    print(f"quad run: {end}", file=sys.stderr)
    print(f"  report: {run_dir / 'report.md'}")
    return EXIT_ABORTED


def _finish(scenario: Scenario, run_dir: Path, bag: Path, result: LaunchResult, timeout_s: float) -> int:
    from dataclasses import replace

    from quad_bringup.completeness import losses, stream_counts
    from quad_bringup.flight_log import FlightLogError, read_flight
    from quad_bringup.flight_report import flight_summary, plot_flight, write_report
    from quad_bringup.kpi import KpiError, flight_kpis
    from quad_bringup.report import certificate_for

    bag = _readable_bag(bag, result)
    try:
        log = read_flight(bag)
        kpis = flight_kpis(log, certificate_for(log, run_dir))
    except (FlightLogError, KpiError) as exc:
        return _nothing_flown(run_dir, bag, result, timeout_s, str(exc))
    end = _flight_end(result, timeout_s, float(log.t[-1]))
    if not end and kpis.outcome == "aborted":  # the simulator stopped the flight itself and says why
        end = f"aborted: {log.sim_status.get('reason') or 'by the simulator'} (at t = {float(log.t[-1]):.3f} s)"
    if end:
        kpis = replace(kpis, outcome=end)
    nodes = [n.name for n in graph(scenario, None)]
    counts = stream_counts(log, nodes, ended=[e.node for e in result.exits])
    lost = losses(counts) if not end else ()
    summary = flight_summary(log)
    summary["wall_s"] = result.wall_s
    summary["real_time_factor"] = kpis.duration_s / result.wall_s if result.wall_s > 0 else 0.0
    summary["streams"] = [{"topic": c.topic, "expected": c.expected, "recorded": c.recorded, "lost": c.lost} for c in counts]
    summary["node_exits"] = [e.describe() for e in result.exits]
    plot = run_dir / "plots" / "flight.png"
    plot_flight(log, plot, f"{scenario.name}: {scenario.description}".strip(": "))
    report_md, report_json = run_dir / "report.md", run_dir / "report.json"
    notes = [_controller_note(scenario)]
    notes += [f"node ended during the flight: {e.describe()}" for e in result.exits if result.aborted is None or e != result.aborted]
    notes += [f"VEHICLE LOST: {kpis.lost_reason}"] if kpis.lost_reason else []
    notes += [f"UNRECOVERABLE: {v}" for v in kpis.unrecoverable.split("; ") if v]
    notes += [f"SAMPLES LOST: {c.describe()}" for c in lost]
    notes += [f"FOREIGN PUBLISHER: {f}" for f in log.sim_status.get("foreign_publishers", "").split("; ") if f]
    notes += [f"messages left out of {topic} (foreign, malformed or duplicated): {n}" for topic, n in sorted(log.rejected.items())]
    write_report(summary, kpis, scenario.name, notes, report_md, report_json)
    print(f"quad run: {kpis.outcome} after {kpis.duration_s:.2f} s simulated in {result.wall_s:.1f} s wall ({summary['real_time_factor']:.1f}x real time)")
    print(f"  bag:    {bag}")
    print(f"  plots:  {plot}")
    print(f"  report: {report_md} (+ {report_json.name})")
    for line in notes[1:]:
        print(f"  {line}", file=sys.stderr)
    if end:
        return EXIT_ABORTED
    if lost:
        print(f"quad run: FAILED: {len(lost)} stream(s) lost samples (see {report_md})", file=sys.stderr)
        return EXIT_FAILED
    if kpis.unrecoverable:
        return EXIT_UNRECOVERABLE
    return EXIT_VEHICLE_LOST if kpis.outcome == "vehicle_lost" else EXIT_COMPLETED


if __name__ == "__main__":
    sys.exit(main())
