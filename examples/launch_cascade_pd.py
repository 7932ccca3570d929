"""Fly your own controller through quadft's graph from Python: the launcher API, step by step.

    PYTHONPATH=examples .venv/bin/python examples/launch_cascade_pd.py [RUN_DIR]

(the CLI flies the same from a scenario file: ``PYTHONPATH=examples ./quad run my_scenario.yaml``).

1. A scenario (here a mapping; ``load_scenario(path)`` reads a file) with ``controller:
   external`` names the command source (``cascade_pd:make_controller``, this directory). Loading
   it imports the factory, builds the controller and validates every other node's parameters.
2. :func:`quad_bringup.run.graph` turns it into :class:`quad_bringup.launcher.NodeSpec` s, one
   process per node: the recorder, the thesis's detector when the source reads decisions, the
   generic controller node ``quad_bringup.command_source_node`` (under the controller's name,
   ``quad_control``) and the simulator. Any NodeSpec can be replaced by your own node module
   on the contract topics (``dataclasses.replace(spec, module="my_pkg.my_node")``, or the
   scenario key ``node_modules``).
3. :class:`quad_bringup.launcher.Launch` starts them on a ROS domain of their own (loopback
   only), the simulator last, flies in lockstep and stops everything (``run()``).
4. The bag is read back (:func:`quad_bringup.flight_log.read_flight`) and scored with the same
   KPIs as the thesis's schemes (:func:`quad_bringup.kpi.flight_kpis`).

Prints one line per KPI; exit status 0 if the flight completed.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from quad_bringup.flight_log import read_flight
from quad_bringup.kpi import flight_kpis
from quad_bringup.launcher import Launch
from quad_bringup.run import graph
from quad_bringup.scenario import scenario_from_mapping

SCENARIO = {
    "name": "cascade_pd_heave",
    "description": "the cascade PD example: a heave step, then a lateral step",
    "duration_s": 6.0,
    "seed": 1,
    "controller": "external",
    "command_source": "cascade_pd:make_controller",
    "command_source_options": {"velocity": 1.2},
    "reference": [[0, 0, 0, 0], [0.5, 0, 0, 0.5], [3.0, 0.3, 0, 0]],
}


def main(argv: list[str]) -> int:
    run_dir = Path(argv[0]) if argv else Path(tempfile.mkdtemp(prefix="cascade_pd-"))
    scenario = scenario_from_mapping(SCENARIO, "launch_cascade_pd.py")
    bag = run_dir / "bag"
    nodes = graph(scenario, bag, run_dir)
    print("nodes: " + ", ".join(f"{n.name} ({n.module})" for n in nodes))
    result = Launch(nodes, primary="quad_sim", run_dir=run_dir, timeout_s=300.0).run()
    if not result.flew_to_the_end:
        print(f"the flight did not complete: {result}", file=sys.stderr)
        return 1
    kpis = flight_kpis(read_flight(bag))
    print(f"outcome: {kpis.outcome} after {kpis.duration_s:g} s simulated ({result.wall_s:.1f} s wall)")
    for axis, error in (kpis.velocity_error or {}).items():
        print(f"{axis} error: rms {error.rms:.3f}, peak {error.peak:.3f} {error.unit}")
    print(f"bag: {bag}")
    return 0 if kpis.outcome == "completed" else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
