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
import os
import shutil
import sys
from pathlib import Path

from quad_bringup.launcher import Launch, LaunchError, NodeSpec, pinned
from quad_msgs_py import topics
from quad_msgs_py.runtime import EXECUTOR_ENV, EXECUTORS
from quad_bringup.scenario import Scenario, ScenarioError, load_scenario

NOT_BUILT = (
    "Open-loop feed-forward: the rotors get the hover thrust m g / 4 and nothing corrects a fault or a disturbance."
)


def scenarios_dir() -> Path:
    """Directory of the shipped scenario files."""
    here = Path(__file__).resolve().parent.parent / "scenarios"
    if here.is_dir():
        return here
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory("quad_bringup")) / "scenarios"


def resolve_scenario(arg: str | None) -> Path:
    """A path, or the name of a shipped scenario (``default`` when omitted)."""
    if arg is None:
        return scenarios_dir() / "default.yaml"
    path = Path(arg)
    if path.suffix in (".yaml", ".yml") or path.is_file():
        return path
    return scenarios_dir() / f"{arg}.yaml"


def graph(scenario: Scenario, bag: Path | None) -> list[NodeSpec]:
    """The node processes flying `scenario`, recording to `bag` (the simulator held to the bag's pace,
    see :data:`quad_bringup.scenario.RECORDER_LAG_S`); with `bag` None, the flight alone (benchmarks)."""
    params = {name: p["ros__parameters"] for name, p in scenario.node_parameters(recording=bag is not None).items()}
    modules = {"feedforward": "quad_bringup.feedforward_node", "quad_fdd": "quad_fdd.node", "quad_control": "quad_control.node"}
    others = [NodeSpec(name, module, params[name]) for name, module in modules.items() if name in params]
    flight = others + [NodeSpec("quad_sim", "quad_sim.node", params["quad_sim"])]
    if bag is None:
        return flight
    # The recorder must have matched every publisher of the other nodes before the simulator
    # (which itself waits for the recorder on its own topics) produces the first sample.
    published = {
        "feedforward": [topics.ROTOR_COMMANDS],
        "quad_control": [topics.ROTOR_COMMANDS, topics.CONTROL_STATE],
        "quad_fdd": [topics.FDD_DECISION, topics.FDD_RESIDUALS],
    }
    expected = sorted({t.name for n in others for t in published[n.name]})
    # No use_sim_time: the recorder stamps from the messages, and a second /clock reader
    # in its process (rclpy's time source) was seen to coincide with a lost /clock tail.
    recorder = {"output": str(bag), "use_sim_time": False, "expected_topics": expected, "ready_file": str(bag.parent / "recorder.ready")}
    nodes = [NodeSpec("recorder", "quad_bringup.recorder", recorder, ready_file=recorder["ready_file"], finishes_itself=True)]
    return nodes + flight


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="quad run", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", help="scenario file or shipped scenario name (default: default)")
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: runs/<name>-<time>)")
    parser.add_argument("--timeout", type=float, default=600.0, help="wall-clock limit [s] (default 600)")
    placement = parser.add_mutually_exclusive_group()
    placement.add_argument("--in-process", action="store_true", help="every node in this process on one executor (tests, batch runs)")
    placement.add_argument("--pin", action="store_true", help="one process per node, placed on CPUs for lockstep (simulator and controller on one, detector on another; launcher.pinned)")
    parser.add_argument("--executor", choices=EXECUTORS, default=None, help=f"executor of the lockstep nodes (default ${EXECUTOR_ENV} or events)")
    args = parser.parse_args(argv)
    if args.executor:
        os.environ[EXECUTOR_ENV] = args.executor  # inherited by the node processes
    path = resolve_scenario(args.scenario)
    try:
        scenario = load_scenario(path)
    except ScenarioError as exc:
        print(f"quad run: {exc}", file=sys.stderr)
        return 2
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    run_dir = args.out or Path.cwd() / "runs" / f"{scenario.name}-{stamp}"
    if run_dir.exists() and any(run_dir.iterdir()):
        print(f"quad run: {run_dir} exists and is not empty; choose another --out", file=sys.stderr)
        return 2
    bag = run_dir / "bag"
    where = "in this process" if args.in_process else "one process per node"
    print(f"quad run: flying '{scenario.name}' ({scenario.sim.duration_s:g} s simulated, {where}) -> {run_dir}")
    if scenario.controller == "feedforward":
        print(f"quad run: NOTE {NOT_BUILT}")
    run_dir.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(path, run_dir / "scenario.yaml")
    if args.in_process:
        from quad_bringup.in_process import InProcessLaunch

        launch = InProcessLaunch(graph(scenario, bag), primary="quad_sim", run_dir=run_dir, timeout_s=args.timeout)
    else:
        nodes = graph(scenario, bag)
        try:
            nodes = pinned(nodes) if args.pin else nodes
        except LaunchError as exc:
            print(f"quad run: --pin: {exc}", file=sys.stderr)
            return 2
        launch = Launch(nodes, primary="quad_sim", run_dir=run_dir, timeout_s=args.timeout)
    try:
        result = launch.run()
    except LaunchError as exc:
        print(f"quad run: FAILED: {exc}", file=sys.stderr)
        return 1
    if result.interrupted:
        print("quad run: interrupted; every node stopped", file=sys.stderr)
        return 130
    return _finish(scenario, run_dir, bag, result.wall_s)


def _finish(scenario: Scenario, run_dir: Path, bag: Path, wall_s: float) -> int:
    from quad_bringup.flight_log import FlightLogError, read_flight
    from quad_bringup.flight_report import flight_summary, plot_flight, write_report
    from quad_bringup.kpi import KpiError, flight_kpis
    from quad_bringup.report import certificate_for

    try:
        log = read_flight(bag)
        kpis = flight_kpis(log, certificate_for(log, run_dir))
    except (FlightLogError, KpiError) as exc:
        print(f"quad run: FAILED: {exc}", file=sys.stderr)
        return 1
    summary = flight_summary(log)
    summary["wall_s"] = wall_s
    summary["real_time_factor"] = kpis.duration_s / wall_s if wall_s > 0 else 0.0
    plot = run_dir / "plots" / "flight.png"
    plot_flight(log, plot, f"{scenario.name}: {scenario.description}".strip(": "))
    report_md, report_json = run_dir / "report.md", run_dir / "report.json"
    notes = [NOT_BUILT] if scenario.controller == "feedforward" else [f"controller: {scenario.controller} ({scenario.inner_design}, re-initialisation {scenario.reinitialise})"]
    write_report(summary, kpis, scenario.name, notes, report_md, report_json)
    print(
        f"quad run: {kpis.outcome} after {kpis.duration_s:.2f} s simulated in {wall_s:.1f} s wall "
        f"({summary['real_time_factor']:.1f}x real time)"
    )
    print(f"  bag:    {bag}")
    print(f"  plots:  {plot}")
    print(f"  report: {report_md} (+ {report_json.name})")
    return 0

if __name__ == "__main__":
    sys.exit(main())
