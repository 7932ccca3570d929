"""The campaign engine on Dask: same table from one or two workers, resume after kill -9, failures as rows.

Every cluster here is bound to 127.0.0.1 (the embedded LocalCluster, or a `dask scheduler`
and `dask worker` started by the test on loopback); the flights are 1 s harness flights.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from quad_bringup.campaign.cli import main as campaign_main
from quad_bringup.campaign.engine import dask_client, run_campaign
from quad_bringup.campaign.journal import Journal
from quad_bringup.campaign.spec import CampaignError, load_spec
from quad_msgs_py.isolation import bound_sockets, loopback_violations

# Each test starts one to three clusters (a worker process pays ~1 s of imports, several on a
# loaded machine) and flies 1 s flights: bounded at 10 min so that a hang fails, never stalls.
pytestmark = [pytest.mark.multiprocess, pytest.mark.slow, pytest.mark.timeout(600)]

#: 2 flown flights, 2 refused (no gain file for the design), 2 errors (the harness refuses a real-time flight).
SPEC = {
    "name": "ctest",
    "base": "default",
    "set": {"duration_s": 1.0, "reference": [[0, 0, 0, 0]], "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[0.3, 0.6]]}]},
    "axes": [
        {
            "name": "scheme",
            "points": [
                {"label": "ch6", "set": {"controller": "switched", "inner_design": "ch6_ilom_inner"}},
                {"label": "nogain", "set": {"inner_design": "ch6_no_such_design_inner"}},
                {"label": "realtime", "set": {"mode": "realtime"}},
            ],
        },
        {"name": "seed", "key": "seed", "values": [1, 2]},
    ],
}
#: Why a wait is bounded: a loaded 2-core machine starts a worker and flies a 1 s flight in well under this.
WAIT_S = 240.0


def write(tmp_path: Path, spec: dict, name: str) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    """The campaign flown by a one-worker LocalCluster: (directory, result)."""
    tmp = tmp_path_factory.mktemp("campaign")
    spec = load_spec(write(tmp, SPEC, "ctest"))
    return tmp / "one", run_campaign(spec, tmp / "one", workers=1, progress=False)


def test_a_failing_flight_and_a_refused_one_become_rows(one_worker):
    directory, result = one_worker
    rows = pq.read_table(directory / "campaign.parquet").to_pylist()
    assert [r["index"] for r in rows] == list(range(6))
    by_scheme = {s: [r for r in rows if r["axis.scheme"] == s] for s in ("ch6", "nogain", "realtime")}
    assert [r["status"] for r in by_scheme["ch6"]] == ["flown", "flown"]
    assert all(r["outcome"] == "completed" and r["vz_rms_m_s"] > 0 and r["events_total"] == 2 for r in by_scheme["ch6"])
    assert all(r["status"] == "refused" and "ch6_no_such_design_inner" in r["error"] and r["outcome"] is None for r in by_scheme["nogain"])
    assert all(r["status"] == "error" and "lockstep" in r["error"] for r in by_scheme["realtime"])
    assert result.by_status == {"error": 2, "flown": 2, "refused": 2} and result.flown == 6 and result.resumed == 0


def test_two_workers_give_the_same_table_as_one(one_worker, tmp_path):
    directory, _ = one_worker
    spec = load_spec(write(tmp_path, SPEC, "ctest"))
    result = run_campaign(spec, tmp_path / "two", workers=2, progress=False)
    assert result.workers == 2
    one = pq.read_table(directory / "campaign.parquet")
    two = pq.read_table(tmp_path / "two" / "campaign.parquet")
    assert one.equals(two)
    assert (directory / "campaign.parquet").read_bytes() == (tmp_path / "two" / "campaign.parquet").read_bytes()
    workers = {json.loads(line)["worker"] for line in (tmp_path / "two" / "journal.jsonl").read_text().splitlines() if '"worker"' in line}
    assert len(workers) >= 1  # which worker flew what is in the journal, not in the table
    # both workers warmed up (imports, kernels) before the fly phase, which is timed without it
    summary = json.loads((tmp_path / "two" / "summary.json").read_text())
    assert result.warmed_workers == summary["warmed_workers"] == 2 and result.warm_up_s > 0 and result.check_wall_s > 0
    assert summary["task_cpu_s_mean"] > 0


def test_checks_are_chunked_in_order_and_cover_every_flight():
    from quad_bringup.campaign.engine import CHECK_CHUNK, _chunks

    for n, workers in ((0, 2), (1, 2), (7, 2), (100, 1), (1000, 2), (33, 8)):
        chunks = _chunks(list(range(n)), workers)
        assert [i for c in chunks for i in c] == list(range(n))
        assert all(1 <= len(c) <= CHECK_CHUNK for c in chunks)
        assert n < 4 * workers or len(chunks) >= 4 * workers  # enough tasks to keep every worker busy


def test_a_rerun_flies_nothing_and_rewrites_the_same_table(one_worker):
    directory, _ = one_worker
    before = (directory / "campaign.parquet").read_bytes()
    lines = (directory / "journal.jsonl").read_text().splitlines()
    result = run_campaign(load_spec(directory.parent / "ctest.yaml"), directory, workers=1, progress=False)
    assert result.flown == 0 and result.resumed == 6 and result.workers == 0  # no cluster was even started
    assert (directory / "campaign.parquet").read_bytes() == before
    assert (directory / "journal.jsonl").read_text().splitlines() == lines


def test_resume_after_kill_9_flies_only_the_missing_flights(tmp_path):
    spec = {**SPEC, "name": "ckill", "axes": [{"name": "seed", "key": "seed", "range": {"start": 1, "stop": 9, "step": 1}}]}
    spec_path = write(tmp_path, spec, "ckill")
    directory = tmp_path / "kill"
    journal = directory / "journal.jsonl"
    process = subprocess.Popen(
        [sys.executable, "-m", "quad_bringup.campaign.cli", str(spec_path), "--out", str(directory), "--workers", "1", "--no-progress"],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + WAIT_S
        while time.monotonic() < deadline and (not journal.exists() or len(journal.read_text().splitlines()) < 2):
            assert process.poll() is None, "the campaign ended before it could be killed"
            time.sleep(0.05)
        assert journal.exists(), f"no flight finished within {WAIT_S} s"
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # the campaign, its nanny and its worker: the group this test started
        process.wait(timeout=30)
    done = Journal(directory).read().records
    assert 2 <= len(done) < 8, "kill -9 should land mid-campaign"
    first_lines = journal.read_text().splitlines()
    result = run_campaign(load_spec(spec_path), directory, workers=1, progress=False)
    assert result.resumed == len(done) and result.flown == 8 - len(done)
    lines = journal.read_text().splitlines()
    assert lines[: len(first_lines)] == first_lines and len(lines) == len(first_lines) + result.flown  # nothing flown twice
    rows = pq.read_table(directory / "campaign.parquet").to_pylist()
    assert [r["status"] for r in rows] == ["flown"] * 8
    # The resumed table is the table of an uninterrupted campaign.
    whole = run_campaign(load_spec(spec_path), tmp_path / "whole", workers=2, progress=False)
    assert whole.flown == 8
    assert pq.read_table(tmp_path / "whole" / "campaign.parquet").equals(pq.read_table(directory / "campaign.parquet"))


def test_an_invalid_flight_stops_the_campaign_before_anything_flies(tmp_path, capsys):
    spec = {**SPEC, "name": "cbad", "axes": [{"name": "motor", "key": "faults[0].motor", "values": [3, 7]}]}
    path = write(tmp_path, spec, "cbad")
    assert campaign_main([str(path), "--out", str(tmp_path / "bad"), "--workers", "1", "--no-progress"]) == 2
    error = capsys.readouterr().err.strip().splitlines()[-1]
    assert str(path) in error and "axis 'motor' = 7" in error and "motor 7 must be an integer 1..4" in error
    assert not (tmp_path / "bad" / "journal.jsonl").exists() or not Journal(tmp_path / "bad").read().records


def test_the_embedded_cluster_binds_loopback_only():
    before = set(bound_sockets(os.getpid()))
    with dask_client(2, None) as client:
        pids = client.run(os.getpid)
        assert len(pids) == 2 and all(address.startswith("tcp://127.0.0.1:") for address in pids)
        assert client.scheduler.address.startswith("tcp://127.0.0.1:")
        for pid in pids.values():
            assert loopback_violations(pid) == ()
        # This process hosts the scheduler and the nannies: their listening sockets are loopback, and there is no dashboard.
        info = client.scheduler_info()
        ports = {int(a.rsplit(":", 1)[1]) for a in [client.scheduler.address, *(w["nanny"] for w in info["workers"].values())]}
        # The scheduler's HTTP server (no dashboard pages without bokeh; health and metrics routes) is among them.
        ports |= set(info.get("services", {}).values())
        opened = set(bound_sockets(os.getpid())) - before
        assert {s.port for s in opened} >= ports and all(s.loopback for s in opened)


def test_a_campaign_runs_on_an_existing_cluster(one_worker, tmp_path):
    scheduler_file = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    processes = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(scheduler_file)],
            start_new_session=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        deadline = time.monotonic() + WAIT_S
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        processes.append(
            subprocess.Popen(
                [*dask, "worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--nworkers", "1", "--no-dashboard"],
                start_new_session=True,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
        )
        result = run_campaign(load_spec(write(tmp_path, SPEC, "ctest")), tmp_path / "remote", scheduler=address, progress=False)
        assert result.workers == 1 and result.flown == 6
        assert pq.read_table(tmp_path / "remote" / "campaign.parquet").equals(pq.read_table(one_worker[0] / "campaign.parquet"))
    finally:
        for process in reversed(processes):
            os.killpg(process.pid, signal.SIGTERM)
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=30)


def test_another_campaign_cannot_take_a_campaign_directory(one_worker):
    directory, _ = one_worker
    other = {**SPEC, "name": "someone_else"}
    with pytest.raises(CampaignError, match="holds campaign 'ctest'"):
        run_campaign(load_spec(write(directory.parent, other, "other")), directory, workers=1, progress=False)


def test_the_report_has_every_cell_and_names_the_failures(one_worker, tmp_path):
    from quad_bringup.campaign.report import main as report_main

    directory, _ = one_worker
    assert report_main([str(directory), "--out", str(tmp_path / "report")]) == 0
    text = (tmp_path / "report" / "report.md").read_text()
    assert "| loss_of_motor (lost) | 3 | 0% (0/6), 2 error, 2 refused |" in text  # one cell, its failures named
    document = json.loads((tmp_path / "report" / "report.json").read_text())
    (cell,) = document["recovery"]
    assert cell["flights"] == 6 and cell["failed"] == {"error": 2, "refused": 2}
    assert {p.name for p in (tmp_path / "report").glob("*.png")} == {"recovery.png", "kpis.png"}


@pytest.mark.ros
def test_reflight_flies_a_row_through_the_ros_graph_with_the_same_kpis(one_worker, tmp_path):
    from quad_bringup.campaign.reflight import main as reflight_main

    directory, _ = one_worker
    assert reflight_main([str(directory), "0", "--out", str(tmp_path / "run")]) == 0  # 1 on any KPI difference
    assert (tmp_path / "run" / "bag" / "metadata.yaml").is_file() and (tmp_path / "run" / "plots" / "flight.png").is_file()
    assert (directory / "reflights" / "ctest-00000.yaml").is_file()


def test_retable_rewrites_the_table_from_the_journal_with_its_own_keys(one_worker):
    from quad_bringup.campaign.engine import retable

    directory, _ = one_worker
    before = (directory / "campaign.parquet").read_bytes()
    assert retable(load_spec(directory.parent / "ctest.yaml"), directory) == 6
    assert (directory / "campaign.parquet").read_bytes() == before
    other = {**SPEC, "axes": [{"name": "seed", "key": "seed", "values": [5]}]}
    with pytest.raises(CampaignError, match="not the expansion"):
        retable(load_spec(write(directory.parent, other, "ctest_other")), directory)
