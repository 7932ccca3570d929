"""Benchmark: campaign throughput (flights/s) on 1 and 2 Dask workers, against ``quad run --in-process``.

Run:  .venv/bin/python bench/bench_campaign.py [--flights 12] [--duration 10] [--in-process 3] [--big 0] [--json FILE]

The flights: the default ILOM scenario (chapter-6 switched scheme, ``ch6_ilom_inner``)
cut to ``--duration`` simulated seconds, motor 3 lost over its middle third, one flight
per noise seed. Measured in the same run:

- **campaign, 1 worker** and **campaign, 2 workers**: ``quad campaign`` on an embedded
  LocalCluster (:func:`quad_bringup.campaign.engine.run_campaign`), each in a fresh
  directory, from start to table (cluster start-up, the check phase and the table
  included), and its fly phase alone (first flight submitted to last result);
- **baseline**: ``quad run --in-process`` on the first ``--in-process`` of the same
  flights, one after the other in fresh processes (the whole command: start-up, the ROS
  graph on one executor, the bag, the plots and the report), the way a batch of flights
  was flown before campaigns.

Ratios: flights/s of each campaign over the baseline's, and 2 workers over 1. With
``--big N``, one more campaign of N flights of ``--big-duration`` s on 2 workers (the
1000-flight figure of the README). Every number depends on the machine's load at the time:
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
    result = run_campaign(load_spec(path), tmp / f"{data['name']}-{workers}", workers=workers, progress=False)
    wall = time.perf_counter() - started
    assert result.by_status == {"flown": result.flights}, result.by_status
    return {
        "workers": workers,
        "flights": result.flights,
        "wall_s": wall,
        "fly_wall_s": result.fly_wall_s,
        "flights_per_s": result.flights / wall,
        "fly_flights_per_s": result.flights / result.fly_wall_s,
    }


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
    parser.add_argument("--big-duration", type=float, default=5.0, help="simulated seconds per flight of --big (default 5)")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_campaign_"))
    load_before = os.getloadavg()
    try:
        data = spec("bench", args.flights, args.duration)
        results = {"duration_s": args.duration, "load_before": load_before}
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
