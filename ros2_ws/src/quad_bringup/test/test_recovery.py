"""The seed's recovery claims, flown through the ROS graph (in-process, lockstep) from the shipped scenarios.

Every flight is the whole graph of ``quad run --in-process``: simulator, detector
(where the scenario has one), controller and recorder on one executor; the
assertions read the recorded bag. The flights run two at a time in worker
processes (each on its own leased ROS domain), since each graph is single-threaded.
Thresholds come from the recorded data: one scheme against its comparison.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from quad_bringup.flight_log import read_flight
from quad_bringup.report import bag_kpis
from quad_bringup.run import resolve_scenario

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(900)]

#: Shipped scenarios flown, with the simulated duration [s] when shorter than the file's (to keep the
#: suite short): the ILOM pair stops at 62 s, after its first two recoveries (39 and 60 s; the
#: seed's t = 110 s comparison is checked on the whole schedule by the ROS-free flights of
#: the harness flights of
#: quad_bringup/test/test_flight_ch6.py, and `quad run default` flies all 125 s); the healthy
#: flight stops after its x and y levels.
SCENARIOS = {
    "default": 62.0,
    "ilom_no_reinit": 62.0,
    "iloc_switched": None,
    "iloc_healthy_only": None,
    "ilom_healthy_only": None,
    "loe_min_switching": None,
    "loe_relaxed": None,
    "loe_constant_h2": None,
    "healthy_tracking": 26.0,
    "default:small_probe": 62.0,
    "ilom_no_reinit:small_probe": 62.0,
    "loe_min_switching:monitored": None,
}
#: Variants of a shipped scenario (``name:variant``): the ILOM pair with a 0.3 N probe on the lost motor and the
#: detector's 40 ms decision delay (the default until the hover-force probe), whose returns are abrupt.
VARIANTS = {
    "small_probe": {
        "controller_options": {"lost_motor_probe_n": 0.3},
        "detector": {"decision_delay_s": 0.04, "recovery_delay_s": 0.0, "clear_persistence_s": 0.004},
    },
    # The chapter-7 loop with the detector beside it, for the unrecoverable verdict (quad_control.fault_verdict).
    "monitored": {"controller_options": {"monitor_detector": True}},
}


def fly(name: str, out: str, duration_s: float | None) -> str:
    """Worker: fly shipped scenario `name` in-process into `out`; returns the bag path."""
    import yaml

    from quad_bringup.in_process import InProcessLaunch
    from quad_bringup.run import graph
    from quad_bringup.scenario import scenario_from_mapping

    shipped, _, variant = name.partition(":")
    path = resolve_scenario(shipped)
    mapping = {**yaml.safe_load(path.read_text()), **VARIANTS.get(variant, {})}
    if duration_s is not None:
        mapping["duration_s"] = duration_s
    scenario = scenario_from_mapping(mapping, str(path))
    bag = Path(out) / "bag"
    InProcessLaunch(graph(scenario, bag), primary="quad_sim", run_dir=Path(out), timeout_s=800).run()
    return str(bag)


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    root = tmp_path_factory.mktemp("recovery")
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        jobs = {name: pool.submit(fly, name, str(root / name.replace(":", "_")), duration) for name, duration in SCENARIOS.items()}
        bags = {name: job.result(timeout=850) for name, job in jobs.items()}
    return {name: (read_flight(bag), bag_kpis(Path(bag))) for name, bag in bags.items()}


def window(log, t0: float, width: float) -> np.ndarray:
    return (log.t >= t0) & (log.t < t0 + width)


def heave_error(log) -> np.ndarray:
    return log.truth[:, 11] - log.control[:, 2]


def tilt_deg(log) -> np.ndarray:
    return np.degrees(np.hypot(log.truth[:, 0], log.truth[:, 1]))


def test_iloc_switched_scheme_tracks_where_the_healthy_controller_cannot(flights):
    (switched, k_sw), (alone, k_alone) = flights["iloc_switched"], flights["iloc_healthy_only"]
    assert k_sw.outcome == "completed"
    assert [(e.motor, e.event) for e in k_sw.events] == [(3, "onset")]
    # Ends of the climb (5-15 s) and of the descent (30-40 s) of Fig. 6.14.
    for t in (14.0, 39.0):
        tracked = abs(heave_error(switched)[window(switched, t, 1.0)].mean())
        assert tracked < 0.1
        if alone.t[-1] > t + 1.0:
            assert abs(heave_error(alone)[window(alone, t, 1.0)].mean()) > max(0.25, 3.0 * tracked)
    horizontal = {k: np.abs(log.truth[:, 9:11]).max() for k, log in (("switched", switched), ("alone", alone))}
    assert k_alone.outcome == "vehicle_lost" or horizontal["alone"] > 1.5 * horizontal["switched"]  # seed: x' to -11 m/s
    assert tilt_deg(switched).max() < 5.0


def test_ilom_switched_scheme_keeps_attitude_bounded_and_tracks_heave(flights):
    log, kpis = flights["default"]
    assert kpis.outcome == "completed" and log.t[-1] == pytest.approx(SCENARIOS["default"])
    assert np.degrees(np.abs(log.truth[:, :2])).max() < 30.0
    assert kpis.velocity_error["vz"].rms < 0.2
    onsets = [e for e in kpis.events if e.event == "onset"]
    assert [round(e.t_s) for e in onsets] == [20, 45]
    assert all(e.detection == "detected" and e.latency_s < 0.1 for e in onsets)  # the design's T_D = 0.1 s
    # Every decision, onset and return, within T_D with a margin (measured 56-60 ms and 68-80 ms): the returns are
    # seen fast because the lost motor is commanded the hover force (default.yaml); the ADT certificate holds.
    assert all(e.latency_s < 0.085 for e in kpis.events) and kpis.switching.violations == ()
    assert kpis.switching.count == 4 and not kpis.detector.false_alarms and not kpis.detector.wrong_isolations
    lost, k_lost = flights["ilom_healthy_only"]
    assert k_lost.outcome == "vehicle_lost" and 20.0 < k_lost.lost_at_s < 30.0


def recovery_tilts(log) -> dict[float, float]:
    """Peak tilt [deg] over 0.8 s after each faulty -> healthy switch, by switch time."""
    index = log.control[:, 7]
    switches = np.flatnonzero(np.diff(index) != 0) + 1
    tilt = tilt_deg(log)
    return {round(float(log.t[i]), 1): float(tilt[window(log, log.t[i], 0.8)].max()) for i in switches if index[i] == 1}


def test_reinitialisation_makes_every_recovery_transient_smaller(flights):
    # With the small probe the return is an abrupt switch, which (6.61) is for; with the default's hover-force
    # probe the restarting rotor already delivers what the healthy controller asks of it, and the transients of
    # both are ~9 deg (measured 8.9 and 9.3 with (6.61), 8.8 and 9.1 without): nothing left to re-initialise.
    with_61, shared = recovery_tilts(flights["default:small_probe"][0]), recovery_tilts(flights["ilom_no_reinit:small_probe"][0])
    assert sorted(with_61) == sorted(shared) and len(with_61) == 2  # the recoveries at 39 and 60 s
    # Measured 8.2 vs 11.1 and 6.7 vs 10.0 deg (a lockstep flight is a pure function of its scenario, so these
    # numbers do not move from run to run); over the six recoveries of the whole flight 0.74. The seed quotes ~70 %
    # better at 110 s: under the thesis's rotor-speed lag (4.44) most of the transient is the rotors' own lag,
    # which no controller-state re-initialisation removes.
    assert all(with_61[t] < 0.8 * shared[t] for t in with_61)
    ratio = np.mean(list(with_61.values())) / np.mean(list(shared.values()))
    assert ratio < 0.8


def test_min_switching_tracks_the_loss_of_effectiveness_without_a_detector(flights):
    for name in ("loe_min_switching", "loe_relaxed"):
        log, kpis = flights[name]
        assert kpis.outcome == "completed" and log.counts["/quad/fdd/decision"] == 0
        assert kpis.velocity_error["vz"].rms < 0.2 and np.abs(log.truth[:, 9:11]).max() < 0.3
        assert tilt_deg(log).max() < 5.0
    minimum, relaxed = flights["loe_min_switching"][1], flights["loe_relaxed"][1]
    assert relaxed.switching.count < 0.2 * minimum.switching.count  # the relaxed rule (7.28) switches far less
    constant = flights["loe_constant_h2"][1]
    # One robust H2 gain (healthy-mode weights with the thrust-row tuning, see designs.yaml) holds the attitude and the
    # lift under each loss of effectiveness: measured vz RMS 0.162 m/s against 0.174 for the worse switched rule
    # (with the seed's thrust rows it lost the lift: 0.878 m/s).
    switched = max(minimum.velocity_error["vz"].rms, relaxed.velocity_error["vz"].rms)
    assert constant.outcome == "completed" and constant.velocity_error["vz"].rms < 1.1 * switched


def test_no_false_alarm_and_no_switch_in_a_healthy_flight(flights):
    log, kpis = flights["healthy_tracking"]
    assert kpis.outcome == "completed" and not kpis.detector.false_alarms and kpis.switching.count == 0
    assert log.decisions.shape[0] == log.t.size and not log.decisions.any()
    error = log.truth[:, 9:12] - log.control[:, :3]
    for end in (14.0, 26.0):  # the ends of the x and y levels
        assert np.abs(error[window(log, end - 0.5, 0.5)].mean(axis=0)).max() < 0.15  # within 30 % of a 0.5 m/s step


def test_no_unrecoverable_verdict_in_a_flight_a_scheme_recovers(flights):
    # Healthy, the default ILOM schedule, ILOC, chapter 7 on its own polytope (k = 0.6, 0.9, 0.5 of motor 3) beside a detector.
    assert {name: kpis.unrecoverable for name, (_, kpis) in flights.items()} == dict.fromkeys(flights, "")


def test_the_detector_beside_the_chapter_7_loop_judges_it_and_changes_nothing_it_flies(flights):
    (alone, _), (monitored, kpis) = flights["loe_min_switching"], flights["loe_min_switching:monitored"]
    assert kpis.outcome == "completed" and monitored.counts["/quad/fdd/decision"] == monitored.t.size and monitored.decisions[:, 2].any()
    assert np.array_equal(monitored.commands, alone.commands) and np.array_equal(monitored.truth, alone.truth)
