"""Run a campaign on a Dask cluster: check every flight, fly the missing ones, write the table.

:func:`run_campaign` expands the spec, keys every flight by its content hash, reads the
journal, and hands what is missing to Dask (:mod:`distributed`): by default an embedded
``LocalCluster`` with one single-threaded worker process per core, bound to 127.0.0.1
with its dashboards off; with ``scheduler`` an existing cluster (``dask scheduler`` /
``dask worker``, dask-jobqueue, dask-kubernetes, ...). Two phases:

1. check: :func:`~quad_bringup.campaign.flight.check_flights` tasks validate the scenarios
   on the workers, a few flights per task (:func:`_chunks`: a task costs the scheduler about
   a millisecond, a check ~15 ms); the client gathers the :class:`~quad_bringup.campaign.flight.Checked`
   outcomes (a few kB each). An ``invalid`` flight stops the campaign before anything flies
   (one line naming the spec, the flight, the axis and the value); ``refused`` and ``error``
   become rows. Then every worker warms up (:func:`_warm_up`): it imports the flight's code and
   flies a short cut of a checked flight, on one worker first, so that what Numba compiles
   is compiled once and cached, and loaded by the others, before any flight is timed.
2. fly: one :func:`~quad_bringup.campaign.flight.fly_checked` task per checked flight,
   handed its checked scenario (no second validation; any worker may take it); results
   stream back through ``as_completed`` and each is journaled before the next is taken, so
   a killed campaign loses nothing that had finished.

A flight whose worker dies twice (Dask's ``KilledWorker``) becomes a ``lost`` row in the
table but not in the journal, so a rerun retries it; any other failure is the flight's and
stays a row. Progress (done/total, failures, ETA) goes to stderr through tqdm.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import re
import sys
import time
from collections import Counter
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from quad_bringup.campaign.flight import Checked, check_flights, fly_checked
from quad_bringup.campaign.identity import code_digest, flight_key, git_commit
from quad_bringup.campaign.journal import Journal
from quad_bringup.campaign.spec import CampaignError, CampaignSpec, PlannedFlight, expand
from quad_bringup.campaign.table import build_table, write_table

#: Attempts Dask gives a task whose worker dies before calling it lost (the first retry
#: covers an unlucky worker; a flight that kills every worker it lands on is not retried forever).
ALLOWED_FAILURES = 1
#: Most flights one check task validates (fewer when there are few flights per worker, see :func:`_chunks`).
CHECK_CHUNK = 16
#: Simulated seconds of a worker's warm-up flight (:func:`_warm_up`): enough to run every per-sample call.
WARM_UP_S = 0.1
#: Longest wait for a group of warm-ups [s]: compiling the kernels anew takes ~10 s, a minute on a loaded
#: machine; past it (a worker gone, its restricted task stuck) the campaign flies without the warm-up.
WARM_UP_TIMEOUT_S = 300
_KEYED = re.compile(r"key '([A-Za-z_][A-Za-z0-9_]*)'")


@dataclass(frozen=True)
class CampaignResult:
    """What one invocation of :func:`run_campaign` did.

    Attributes
    ----------
    directory : pathlib.Path
    flights : int
        Flights in the spec.
    resumed : int
        Distinct flights already in the journal.
    flown : int
        Flights flown (or failed) by this invocation.
    by_status : mapping of str to int
        Rows of the table by status.
    workers : int
    wall_s : float
        Whole invocation [s].
    fly_wall_s : float
        From the first flight submitted to the last result [s].
    interrupted : bool
    check_wall_s, warm_up_s : float
        The check phase and the workers' warm-up (before the fly phase) [s].
    warmed_workers : int
        Workers that flew the warm-up.
    """

    directory: Path
    flights: int
    resumed: int
    flown: int
    by_status: Mapping[str, int]
    workers: int
    wall_s: float
    fly_wall_s: float
    interrupted: bool = False
    check_wall_s: float = 0.0
    warm_up_s: float = 0.0
    warmed_workers: int = 0


@contextlib.contextmanager
def dask_client(workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """A :class:`distributed.Client`: on `scheduler`, or on an embedded loopback LocalCluster of `workers` processes.

    Raises
    ------
    CampaignError
        No worker joined an existing cluster within 60 s, or the scheduler is unreachable.
    """
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout="30s")
            except OSError as exc:
                raise CampaignError(f"--scheduler {scheduler}: cannot connect: {exc}") from None
            with client:
                try:
                    client.wait_for_workers(1, timeout=60)
                except (TimeoutError, OSError):
                    raise CampaignError(f"--scheduler {scheduler}: no worker joined within 60 s") from None
                yield client
            return
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            scheduler_port=0,
            dashboard_address=None,
            worker_dashboard_address=None,
            silence_logs=logging.CRITICAL,
            # No dashboard; the scheduler's remaining HTTP routes (health, metrics) on loopback too, on any free port.
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        )
        with cluster, Client(cluster) as client:
            client.wait_for_workers(n, timeout=120)
            yield client


def _blame(spec: CampaignSpec, flight: PlannedFlight, message: str) -> str:
    """`message` with the axis that set the key it names, when one did."""
    match = _KEYED.search(message)
    if match:
        top = match.group(1)
        for axis, (name, label) in zip(spec.axes, flight.labels):
            point = next(p for p in axis.points if p.label == label)
            if any(re.split(r"[.\[]", key)[0] == top for key, _ in point.assignments):
                return f"{spec.source}: axis '{name}' = {label!r}: {message}"
    return f"{spec.source}: {message}"


def _progress(total: int, initial: int, name: str, enabled: bool, stream: TextIO):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=name, unit="flight", file=stream, disable=not enabled, dynamic_ncols=True, smoothing=0.1)


def _chunks(items: Sequence[Any], workers: int) -> list[Sequence[Any]]:
    """`items` in consecutive chunks of at most :data:`CHECK_CHUNK`, at least four per worker when there are enough."""
    size = max(1, min(CHECK_CHUNK, len(items) // (4 * max(1, workers))))
    return [items[i : i + size] for i in range(0, len(items), size)]


def _check(
    client, spec: CampaignSpec, todo: Sequence[tuple[str, PlannedFlight]], code: str, workers: int, progress: bool, stream: TextIO
) -> dict[str, Checked]:
    """Phase 1: the :class:`Checked` outcome of every flight by key; stops at the first invalid flight."""
    from distributed import as_completed

    checks = {
        # Messages name the campaign, not the spec's path: the table must not depend on where the spec lies.
        client.submit(
            check_flights, [(flight.scenario, f"{spec.name}: {flight.describe()}") for _, flight in chunk], code, key=f"check-{chunk[0][0]}", pure=False
        ): chunk
        for chunk in _chunks(todo, workers)
    }
    outcome: dict[str, Checked] = {}
    flights = dict(todo)
    with _progress(len(todo), 0, f"{spec.name} checked", progress, stream) as bar:
        for future in as_completed(checks):
            for (key, _), checked in zip(checks[future], future.result()):
                outcome[key] = checked
                if checked.status == "invalid":
                    client.cancel(list(checks))
                    raise CampaignError(_blame(spec, flights[key], checked.message))
            bar.update(len(checks[future]))
    return outcome


def _warm_up(client, checked: Sequence[Checked], band_m_s: float, hold_s: float) -> tuple[float, int]:
    """Fly a :data:`WARM_UP_S` cut of the first lockstep flight of each controller on every worker; returns (wall time [s], workers warmed).

    One worker first, then the others: a kernel whose cached compilation is missing or stale
    is compiled once and saved, then loaded (a worker that joins later compiles what it lacks
    on its first flight, or loads it).
    """
    import dataclasses

    from distributed import wait

    started = time.perf_counter()
    samples: dict[str, Checked] = {}
    for c in checked:
        if c.scenario is not None and c.scenario.sim.mode.value == "lockstep":
            samples.setdefault(c.scenario.controller, c)
    if not samples:
        return 0.0, 0
    cuts = [
        Checked("ok", scenario=dataclasses.replace(c.scenario, sim=dataclasses.replace(c.scenario.sim, duration_s=min(WARM_UP_S, c.scenario.sim.duration_s))))
        for c in samples.values()
        if c.scenario is not None
    ]
    addresses = sorted(client.scheduler_info()["workers"])
    warmed = 0
    for group in (addresses[:1], addresses[1:]):
        futures = [
            client.submit(fly_checked, cut, band_m_s, hold_s, workers=[address], allow_other_workers=False, pure=False, key=f"warm-up-{i}-{address}")
            for address in group
            for i, cut in enumerate(cuts)
        ]
        try:
            wait(futures, timeout=WARM_UP_TIMEOUT_S)
        except TimeoutError:
            client.cancel(futures)
            break
        warmed += len(group)
    return time.perf_counter() - started, warmed


def run_campaign(
    spec: CampaignSpec,
    directory: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    stream: TextIO = sys.stderr,
) -> CampaignResult:
    """Fly every flight of `spec` that `directory`'s journal lacks, then write its table (see the module docstring).

    Raises
    ------
    CampaignError
        The spec does not expand, a flight is invalid, the directory belongs to another
        campaign or another campaign runs in it, or the cluster cannot be reached.
    KeyboardInterrupt
        After the table (with ``pending`` rows) and the summary are written.
    """
    started = time.perf_counter()
    flights = expand(spec)
    code_digest.cache_clear()  # the code as it is now: the workers about to start hash it too
    code = code_digest()
    kpi = {"band_m_s": spec.kpi.band_m_s, "hold_s": spec.kpi.hold_s}
    keys = [flight_key(f.scenario, kpi, code) for f in flights]
    directory.mkdir(parents=True, exist_ok=True)
    journal = Journal(directory)
    journal.lock()
    try:
        _claim(directory, spec)
        records = dict(journal.read().records)
        todo: dict[str, PlannedFlight] = {}
        for key, flight in zip(keys, flights):
            if key not in records:
                todo.setdefault(key, flight)
        resumed = len({k for k in keys if k in records})
        lost: dict[str, dict] = {}
        n_workers, fly_wall, interrupted, timing = 0, 0.0, False, {"check_wall_s": 0.0, "warm_up_s": 0.0, "warmed_workers": 0}
        try:
            if todo:
                with dask_client(workers, scheduler) as client:
                    n_workers = len(client.scheduler_info()["workers"])
                    fly_wall = _fly(client, spec, todo, code, records, lost, journal, resumed, len(set(keys)), progress, stream, timing)
        except KeyboardInterrupt:
            interrupted = True
        results = {**records, **lost}
        write_table(build_table(flights, results, keys), directory / "campaign.parquet")
        by_status = Counter((results.get(k) or {"status": "pending"})["status"] for k in keys)
        result = CampaignResult(
            directory=directory,
            flights=len(flights),
            resumed=resumed,
            flown=sum(k in records or k in lost for k in todo),
            by_status=dict(sorted(by_status.items())),
            workers=n_workers,
            wall_s=time.perf_counter() - started,
            fly_wall_s=fly_wall,
            interrupted=interrupted,
            **timing,
        )
        _write_summary(directory, spec, result, records, todo, scheduler, code)
    finally:
        journal.close()
    if interrupted:
        raise KeyboardInterrupt
    return result


def retable(spec: CampaignSpec, directory: Path) -> int:
    """Rewrite `directory`'s table from its journal with the keys the table already has (flies nothing).

    For a change of the table's layout (a new column) after the code the flights were flown
    with has moved on: the keys are then no longer those of the current code, but each row's
    scenario says which flight it is. Returns the number of rows.

    Raises
    ------
    CampaignError
        No table, or one whose flights are not this spec's expansion.
    """
    from quad_bringup.campaign.identity import canonical_json
    from quad_bringup.campaign.table import read_table

    path = directory / "campaign.parquet"
    if not path.is_file():
        raise CampaignError(f"{directory}: no campaign.parquet to rewrite")
    old = read_table(path).select(["index", "key", "scenario"]).to_pylist()
    flights = expand(spec)
    if [(r["index"], r["scenario"]) for r in old] != [(f.index, canonical_json(f.scenario)) for f in flights]:
        raise CampaignError(f"{directory}: its table is not the expansion of {spec.source}")
    journal = Journal(directory)
    journal.lock()
    try:
        write_table(build_table(flights, journal.read().records, [r["key"] for r in old]), path)
    finally:
        journal.close()
    return len(flights)


def _fly(client, spec, todo, code, records, lost, journal, resumed, distinct, progress, stream, timing) -> float:
    """Phases 1 and 2 (see the module docstring); returns the fly phase's wall time [s] (the warm-up's into ``timing``)."""
    from distributed import as_completed

    checking = time.perf_counter()
    outcome = _check(client, spec, list(todo.items()), code, len(client.scheduler_info()["workers"]), progress, stream)
    timing["check_wall_s"] = time.perf_counter() - checking
    for key, checked in outcome.items():
        if checked.status != "ok":
            records[key] = {"status": checked.status, "error": checked.message}
            journal.append(key, records[key])
    ready = [key for key in todo if outcome[key].status == "ok"]
    timing["warm_up_s"], timing["warmed_workers"] = _warm_up(client, [outcome[key] for key in ready], spec.kpi.band_m_s, spec.kpi.hold_s)
    started = time.perf_counter()
    futures = {client.submit(fly_checked, outcome.pop(key), spec.kpi.band_m_s, spec.kpi.hold_s, key=f"fly-{key}", pure=False): key for key in ready}
    failed = sum(r["status"] != "flown" for k, r in records.items() if k in todo)
    with _progress(distinct, resumed + len(todo) - len(ready), spec.name, progress, stream) as bar:
        bar.set_postfix(failed=failed, refresh=False)
        try:
            for future in as_completed(futures):
                key = futures.pop(future)
                try:
                    record = future.result()
                except Exception as exc:  # noqa: BLE001 - the worker died (KilledWorker) or the task was cancelled
                    lost[key] = {"status": "lost", "error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"}
                    failed += 1
                else:
                    journal.append(key, record)
                    records[key] = record
                    failed += record["status"] != "flown"
                bar.set_postfix(failed=failed, refresh=False)
                bar.update(1)
        finally:
            client.cancel(list(futures))
    return time.perf_counter() - started


def _claim(directory: Path, spec: CampaignSpec) -> None:
    """Record the spec in `directory`, refusing a directory of another campaign."""
    summary = directory / "summary.json"
    if summary.exists():
        try:
            owner = json.loads(summary.read_text()).get("campaign")
        except (OSError, json.JSONDecodeError):
            owner = None
        if owner not in (None, spec.name):
            raise CampaignError(f"{directory}: holds campaign {owner!r}, not {spec.name!r}; choose another --out")
    text = Path(spec.source).read_text(encoding="utf-8") if Path(spec.source).is_file() else json.dumps({"name": spec.name})
    (directory / "spec.yaml").write_text(text, encoding="utf-8")


def _write_summary(directory: Path, spec: CampaignSpec, result: CampaignResult, records, todo, scheduler, code) -> None:
    flown_now = [records[k] for k in todo if k in records and "wall_s" in records[k]]
    cpu = sum(r["wall_s"] for r in flown_now)
    simulated = sum(r.get("duration_s") or 0.0 for r in flown_now)
    invocation = {
        "flown_now": len(flown_now),
        "interrupted": result.interrupted,
        "workers": result.workers,
        "scheduler": scheduler or "embedded LocalCluster (127.0.0.1)",
        "wall_s": result.wall_s,
        "check_wall_s": result.check_wall_s,
        "warm_up_s": result.warm_up_s,
        "warmed_workers": result.warmed_workers,
        "fly_wall_s": result.fly_wall_s,
        "flights_per_s": len(flown_now) / result.fly_wall_s if result.fly_wall_s > 0 else None,
        "flights_per_s_per_worker": len(flown_now) / result.fly_wall_s / result.workers if result.fly_wall_s > 0 and result.workers else None,
        "task_s_mean": cpu / len(flown_now) if flown_now else None,
        "task_cpu_s_mean": sum(r.get("cpu_s", 0.0) for r in flown_now) / len(flown_now) if flown_now else None,
        "simulated_s_per_task_s": simulated / cpu if cpu > 0 else None,
        "code_digest": code,
        "git": git_commit(Path(__file__).parent),
    }
    path = directory / "summary.json"
    try:
        history = json.loads(path.read_text()).get("history", []) if path.exists() else []
    except (OSError, json.JSONDecodeError, AttributeError):
        history = []
    document = {
        "campaign": spec.name,
        "spec": spec.source,
        "base": spec.base_source,
        "flights": result.flights,
        "by_status": result.by_status,
        "resumed": result.resumed,
        "kpi": {"band_m_s": spec.kpi.band_m_s, "hold_s": spec.kpi.hold_s},
        **invocation,
        "history": [*history, invocation],  # every invocation that flew something, or not, in order
    }
    (directory / "summary.json").write_text(json.dumps(document, indent=2) + "\n")
