"""Benchmark: campaign throughput (flights/s) on 1 and 2 Dask workers, against ``quad run --in-process``.

Run:  .venv/bin/python bench/bench_campaign.py [--flights 12] [--duration 10] [--in-process 3] [--big 0] [--big-duration 30] [--json FILE]

The flights: the default ILOM scenario (chapter-6 switched scheme, ``ch6_ilom_inner``)
cut to ``--duration`` simulated seconds, motor 3 lost over its middle third, one flight
per noise seed. Measured in the same run:

- **campaign, 1 worker** and **campaign, 2 workers**: ``quad campaign`` on an embedded
  LocalCluster (:func:`quad_bringup.campaign.engine.run_campaign`), each in a fresh
  directory, from start to table (cluster start-up, the check phase and the table
  included), and its fly phase alone (first flight submitted to last result). Where the
  time goes: the check phase, the workers' warm-up, the fly phase, the rest (cluster start
  and stop, journal read, table); per flight, the worker's task (wall and CPU: flying, the
  KPIs) and the scheduling overhead (fly phase x workers / flights - task wall);
- **harness loop**: the same flights checked and flown one after the other in this
  process (:func:`~quad_bringup.campaign.flight.check_flight` +
  :func:`~quad_bringup.campaign.flight.fly_checked`, no Dask): what a campaign adds;
- **baseline**: ``quad run --in-process`` on the first ``--in-process`` of the same
  flights, one after the other in fresh processes (the whole command: start-up, the ROS
  graph on one executor, the bag, the plots and the report), the way a batch of flights
  was flown before campaigns.

Ratios: flights/s of each campaign over the baseline's, and 2 workers over 1. With
``--big N``, one more campaign of N flights of ``--big-duration`` s (default 30) on 2
workers (the 1000-flight figure of the README). Every number depends on the machine's load at the time:
the run prints the load average before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from quad_bringup.campaign.engine import run_campaign
from quad_bringup.campaign.flight import check_flight, fly_checked
from quad_bringup.campaign.identity import code_digest
from quad_bringup.campaign.spec import expand, load_spec


def spec(name: str, flights: int, duration: float) -> dict:
    third = duration / 3.0
    return {
        "name": name,
        "base": "default",
        "set": {
            "duration_s": duration,
            "reference": [[0, 0, 0, 0], [1, 0, 0, 0.5]],
            "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[round(third, 3), round(2 * third, 3)]]}],
        },
        "axes": [{"name": "seed", "key": "seed", "range": {"start": 1, "stop": flights + 1, "step": 1}}],
    }


def campaign(tmp: Path, data: dict, workers: int) -> dict:
    path = tmp / f"{data['name']}-{workers}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    started = time.perf_counter()
    out = tmp / f"{data['name']}-{workers}"
    result = run_campaign(load_spec(path), out, workers=workers, progress=False)
    wall = time.perf_counter() - started
    assert result.by_status == {"flown": result.flights}, result.by_status
    summary = json.loads((out / "summary.json").read_text())
    return {
        "workers": workers,
        "flights": result.flights,
        "wall_s": wall,
        "check_wall_s": result.check_wall_s,
        "warm_up_s": result.warm_up_s,
        "fly_wall_s": result.fly_wall_s,
        "rest_s": wall - result.check_wall_s - result.warm_up_s - result.fly_wall_s,
        "flights_per_s": result.flights / wall,
        "fly_flights_per_s": result.flights / result.fly_wall_s,
        "task_wall_s": summary["task_s_mean"],
        "task_cpu_s": summary["task_cpu_s_mean"],
        "overhead_per_flight_s": result.fly_wall_s * workers / result.flights - summary["task_s_mean"],
    }


def harness_loop(tmp: Path, data: dict) -> dict:
    """The same flights checked and flown in this process, one after the other (no Dask, no journal)."""
    path = tmp / "loop.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    flights = expand(load_spec(path))
    fly_checked(check_flight(flights[0].scenario, "warm-up", code_digest()), 0.1, 1.0)  # imports and kernels, as a campaign's warm-up
    started, cpu = time.perf_counter(), time.process_time()
    for flight in flights:
        record = fly_checked(check_flight(flight.scenario, flight.name, code_digest()), 0.1, 1.0)
        assert record["status"] == "flown", record["error"]
    wall = time.perf_counter() - started
    return {"flights": len(flights), "wall_s": wall, "cpu_s": time.process_time() - cpu, "flights_per_s": len(flights) / wall}


def in_process(tmp: Path, data: dict, count: int) -> dict:
    path = tmp / "baseline.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    flights = expand(load_spec(path))[:count]
    started = time.perf_counter()
    for flight in flights:
        scenario = tmp / f"{flight.name}.yaml"
        scenario.write_text(yaml.safe_dump(dict(flight.scenario), sort_keys=False))
        out = tmp / "runs" / flight.name
        rc = subprocess.call([sys.executable, "-m", "quad_bringup.cli", "run", str(scenario), "--in-process", "--out", str(out)], stdout=subprocess.DEVNULL)
        assert rc == 0, f"quad run --in-process {scenario}: exit {rc}"
    wall = time.perf_counter() - started
    return {"flights": count, "wall_s": wall, "flights_per_s": count / wall}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--flights", type=int, default=12, help="flights per campaign (default 12)")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per flight (default 10)")
    parser.add_argument("--in-process", type=int, default=3, dest="baseline", help="flights of the quad run --in-process baseline (default 3)")
    parser.add_argument("--big", type=int, default=0, help="also fly one campaign of this many flights on 2 workers")
    parser.add_argument("--big-duration", type=float, default=30.0, help="simulated seconds per flight of --big (default 30)")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_campaign_"))
    load_before = os.getloadavg()
    try:
        data = spec("bench", args.flights, args.duration)
        results = {"duration_s": args.duration, "load_before": load_before}
        results["harness_loop"] = harness_loop(tmp, data)
        results["campaign_1"] = campaign(tmp, data, 1)
        results["campaign_2"] = campaign(tmp, data, 2)
        results["in_process"] = in_process(tmp, data, args.baseline)
        if args.big:
            results["big"] = campaign(tmp, spec("big", args.big, args.big_duration), 2)
        results["load_after"] = os.getloadavg()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    base = results["in_process"]["flights_per_s"]
    one, two = results["campaign_1"], results["campaign_2"]
    print(f"flights of {args.duration:g} s simulated (ILOM, ch6_ilom_inner); load average {load_before[0]:.1f} -> {results['load_after'][0]:.1f}")
    print(f"{'':34s} {'flights':>8s} {'wall [s]':>9s} {'flights/s':>10s} {'per worker':>11s} {'x in-process':>13s}")
    print(
        f"{'quad run --in-process (baseline)':34s} {results['in_process']['flights']:8d} {results['in_process']['wall_s']:9.1f} "
        f"{base:10.3f} {base:11.3f} {1.0:13.2f}"
    )
    loop = results["harness_loop"]
    print(
        f"{'harness loop, this process':34s} {loop['flights']:8d} {loop['wall_s']:9.1f} {loop['flights_per_s']:10.3f} "
        f"{loop['flights_per_s']:11.3f} {loop['flights_per_s'] / base:13.2f}   (CPU {loop['cpu_s'] / loop['flights']:.3f} s per flight)"
    )
    for label, r in (("campaign, 1 worker", one), ("campaign, 2 workers", two)):
        print(
            f"{label:34s} {r['flights']:8d} {r['wall_s']:9.1f} {r['flights_per_s']:10.3f} "
            f"{r['flights_per_s'] / r['workers']:11.3f} {r['flights_per_s'] / base:13.2f}"
        )
        print(
            f"{'  fly phase only':34s} {r['flights']:8d} {r['fly_wall_s']:9.1f} {r['fly_flights_per_s']:10.3f} "
            f"{r['fly_flights_per_s'] / r['workers']:11.3f} {r['fly_flights_per_s'] / base:13.2f}"
        )
    print(
        f"2 workers / 1 worker: {two['flights_per_s'] / one['flights_per_s']:.2f} (whole), "
        f"{two['fly_flights_per_s'] / one['fly_flights_per_s']:.2f} (fly phase)"
    )
    print("where the time goes [s]: check phase, warm-up, fly phase, rest (cluster start/stop, journal, table); per flight: task wall, task CPU, scheduling")
    for label, r in (("1 worker", one), ("2 workers", two), *((("big, 2 workers", results["big"]),) if "big" in results else ())):
        print(
            f"  {label:16s} {r['check_wall_s']:7.1f} {r['warm_up_s']:7.1f} {r['fly_wall_s']:8.1f} {r['rest_s']:7.1f}   "
            f"{r['task_wall_s']:.3f} {r['task_cpu_s']:.3f} {r['overhead_per_flight_s']:+.3f}"
        )
    if "big" in results:
        big = results["big"]
        print(
            f"big campaign: {big['flights']} flights of {args.big_duration:g} s on 2 workers in {big['wall_s']:.0f} s "
            f"({big['flights_per_s']:.2f} flights/s; fly phase {big['fly_wall_s']:.0f} s)"
        )
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
