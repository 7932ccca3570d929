"""Flight KPIs on synthetic logs with known answers, ``quad report`` on synthetic bags, and a real run's report."""

import array
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from quad_bringup.flight_log import FlightLog
from quad_bringup.kpi import HEADLINE_HEADERS, KpiError, flight_kpis, verdict_times
from quad_bringup.report import kpi_markdown
from quad_bringup.report import main as report_main
from quad_control.switching_supervisor import SwitchingCertificate, ViolationKind
from quad_msgs_py.topics import CONTROL_STATE_FIELDS

DT = 0.01
COL = {name: i for i, name in enumerate(CONTROL_STATE_FIELDS)}
LOM = "loss_of_motor"


def fault_events(changes):
    """Fault records from (t, motor, kind) changes, starting healthy at t = 0."""
    kinds, events = ["healthy"] * 4, [(0.0, ("healthy",) * 4)]
    for t, motor, kind in changes:
        kinds[motor - 1] = kind
        events.append((t, tuple(kinds)))
    return tuple(events)


def make_log(duration_s=10.0, changes=(), control=True, detector=True, outcome="completed", yaw_reference="angle", dt=DT):
    """A hovering flight: zero state, zero references, controller 1, no flags; tests edit the arrays."""
    n = round(duration_s / dt) + 1
    t = np.arange(n) * dt
    k, j = (n if control else 0), (n if detector else 0)
    controller = np.zeros((k, len(CONTROL_STATE_FIELDS)))
    controller[:, COL["controller"]] = 1.0
    return FlightLog(
        t=t,
        truth=np.zeros((n, 12)),
        measured=np.full((n, 12), 9.0),
        rotor_forces=np.ones((n, 4)),
        command_t=t,
        commands=np.ones((n, 4)),
        fault_events=fault_events(changes),
        sim_status={"outcome": outcome, "sim_time_s": f"{t[-1] + dt:.6f}"},
        counts={},
        control_t=t[:k].copy(),
        control=controller,
        decision_t=t[:j].copy(),
        decisions=np.zeros((j, 4), bool),
        residual_t=np.zeros(0),
        residuals=np.zeros((0, 4)),
        node_status={"quad_control": {"yaw_reference": yaw_reference}} if yaw_reference else {},
        source="synthetic.bag",
    )


def span(log, start, stop):
    """Mask of samples with start <= t < stop."""
    return (log.t >= start - 1e-9) & (log.t < stop - 1e-9)


def test_a_constant_vz_error_has_equal_rms_and_peak_and_uses_the_true_velocity():
    log = make_log()
    log.control[:, COL["vz_ref"]] = -0.2
    kpis = flight_kpis(log)
    assert kpis.velocity_error["vz"].rms == pytest.approx(0.2)
    assert kpis.velocity_error["vz"].peak == pytest.approx(0.2)
    assert kpis.velocity_error["vx"].rms == 0.0 and kpis.velocity_error["vy"].peak == 0.0  # measured (9 m/s) is not used
    assert kpis.headline()["vz_rms_m_s"] == pytest.approx(0.2)


def test_rms_and_peak_of_an_error_on_part_of_the_flight():
    log = make_log(duration_s=1.0)  # 101 samples
    log.truth[:25, 9] = 0.4
    log.truth[25:26, 9] = -1.0
    kpis = flight_kpis(log)
    assert kpis.velocity_error["vx"].rms == pytest.approx(math.sqrt((25 * 0.16 + 1.0) / 101))
    assert kpis.velocity_error["vx"].peak == pytest.approx(1.0)


def test_yaw_error_is_wrapped_for_an_angle_reference_and_a_rate_error_for_a_rate_reference():
    log = make_log()
    log.truth[:, 2], log.control[:, COL["yaw_ref"]] = 3.1, -3.1
    log.truth[:, 0], log.control[:, COL["roll_ref"]] = 0.05, 0.02
    angle = flight_kpis(log).attitude_error
    assert angle["yaw"].peak == pytest.approx(2 * math.pi - 6.2) and angle["yaw"].unit == "rad"
    assert angle["roll"].rms == pytest.approx(0.03)
    log.truth[:, 5], log.control[:, COL["yaw_ref"]] = 0.5, 0.2
    rate = flight_kpis(replace(log, node_status={"quad_control": {"yaw_reference": "rate"}})).attitude_error
    assert "yaw" not in rate and rate["yaw_rate"].rms == pytest.approx(0.3) and rate["yaw_rate"].unit == "rad/s"
    assert flight_kpis(replace(log, node_status={})).attitude_error["yaw"] is None
    with pytest.raises(KpiError, match=r"synthetic.bag: quad_control status key 'yaw_reference' = 'heading'"):
        flight_kpis(replace(log, node_status={"quad_control": {"yaw_reference": "heading"}}))


def test_detection_latency_of_an_onset_and_of_the_return_to_healthy():
    log = make_log(changes=[(5.0, 3, LOM), (8.0, 3, "healthy")])
    log.decisions[span(log, 5.1, 8.3), 2] = True
    onset, recovery = flight_kpis(log).events
    assert (onset.motor, onset.event, onset.previous, onset.kind, onset.next_change_s) == (3, "onset", "healthy", LOM, 8.0)
    assert onset.detection == "detected" and onset.detected_t_s == pytest.approx(5.1) and onset.latency_s == pytest.approx(0.1)
    assert (recovery.event, recovery.next_change_s) == ("recovery", None)
    assert recovery.latency_s == pytest.approx(0.3)
    assert flight_kpis(log).headline()["detection_latency_max_s"] == pytest.approx(0.3)


def test_a_flag_that_comes_only_after_the_next_change_is_a_missed_detection():
    log = make_log(changes=[(5.0, 3, LOM), (5.5, 3, "healthy")])
    log.decisions[span(log, 6.0, 7.0), 2] = True  # after motor 3 is healthy again
    onset, recovery = flight_kpis(log).events
    assert (onset.detection, onset.latency_s) == ("missed", None)
    assert recovery.latency_s == 0.0  # the flag was down at 5.5 s
    headline = flight_kpis(log).headline()
    assert headline["missed_detections"] == 1 and headline["false_alarms"] == 1  # the rising edge at 6 s


def test_a_rising_edge_without_a_fault_is_one_false_alarm():
    log = make_log()
    log.decisions[span(log, 2.0, 2.4), 0] = True
    detector = flight_kpis(log).detector
    assert [(a.t_s, a.motor, a.faulty_motors) for a in detector.false_alarms] == [(pytest.approx(2.0), 1, ())]
    assert detector.wrong_isolations == ()


def test_flagging_the_faulty_motor_is_no_alarm_and_flagging_another_is_a_wrong_isolation():
    log = make_log(changes=[(5.0, 3, LOM)])
    log.decisions[span(log, 5.1, 10.1), 2] = True
    log.decisions[span(log, 6.0, 6.5), 0] = True
    detector = flight_kpis(log).detector
    assert detector.false_alarms == ()
    assert [(a.t_s, a.motor, a.faulty_motors) for a in detector.wrong_isolations] == [(pytest.approx(6.0), 1, (3,))]


def chattering(log, start=1.0, stop=2.0, period=0.2):
    """Controller index toggling 1 -> 2 -> 1 ... every `period` on [start, stop]."""
    times = np.arange(start, stop + 1e-9, period)
    for k, t in enumerate(times):
        log.control[log.t >= t - 1e-9, COL["controller"]] = 2.0 if k % 2 == 0 else 1.0
    return times


def test_switches_closer_than_the_dwell_time_are_dwell_time_violations():
    log = make_log()
    times = chattering(log)
    switching = flight_kpis(log, SwitchingCertificate("test", dwell_time_s=0.5)).switching
    assert switching.count == len(times) == 6
    assert switching.min_interval_s == pytest.approx(0.2) and switching.per_s == pytest.approx(0.6)
    assert [v.kind for v in switching.violations] == [ViolationKind.DWELL_TIME] * 5
    assert "T_d = 0.5 s" in switching.certificate
    assert flight_kpis(log, SwitchingCertificate("ch7", state_dependent=True)).switching.violations == ()
    assert flight_kpis(log).switching.violations is None and flight_kpis(log).headline()["violations"] is None


def test_a_controller_lagging_the_true_mode_beyond_T_D_violates_the_detection_delay():
    certificate = SwitchingCertificate("test", detection_delay_s=0.5)
    for lag, expected in ((0.8, [ViolationKind.DETECTION_DELAY]), (0.3, [])):
        log = make_log(changes=[(5.0, 3, LOM)])
        log.control[log.t >= 5.0 + lag - 1e-9, COL["controller"]] = 2.0
        kpis = flight_kpis(log, certificate)
        assert [v.kind for v in kpis.switching.violations] == expected
        assert kpis.events[0].switch_latency_s == pytest.approx(lag)


def test_time_in_saturation_and_on_the_fallback():
    log = make_log()  # 1001 samples
    log.control[100:130, COL["saturated"]] = 2.0
    log.control[500:550, COL["fallback"]] = 1.0
    kpis = flight_kpis(log)
    assert kpis.saturated_s == pytest.approx(0.3) and kpis.saturated_fraction == pytest.approx(30 / 1001)
    assert kpis.fallback_s == pytest.approx(0.5)


def test_recovery_time_is_when_the_velocity_error_settles_and_holds_within_the_band():
    log = make_log(changes=[(5.0, 3, LOM), (8.0, 3, "healthy")])
    log.truth[span(log, 5.0, 6.5), 11] = 0.5
    log.truth[span(log, 6.5, 6.52), 11] = 0.08  # inside the band
    onset, recovery = flight_kpis(log).events
    assert (onset.recovery, onset.recovery_s) == ("recovered", pytest.approx(1.5))
    assert (recovery.recovery, recovery.recovery_s) == ("recovered", 0.0)
    assert flight_kpis(log, hold_s=0.5).events[0].recovery_s == pytest.approx(1.5)
    # The hold must end before the next fault change (8 s).
    assert flight_kpis(log, hold_s=2.0).events[0].recovery == "not_recovered"
    assert flight_kpis(log, band_m_s=0.05).events[0].recovery_s == pytest.approx(1.52)


def test_a_fault_that_ends_with_the_vehicle_lost_is_reported_lost():
    log = make_log(duration_s=6.0, changes=[(5.0, 3, LOM)], outcome="vehicle_lost")
    log.truth[span(log, 5.5, 7.0), 11] = -3.0
    kpis = flight_kpis(log)
    assert kpis.events[0].recovery == "lost" and kpis.lost_at_s == pytest.approx(6.01)
    assert kpis.outcome == "vehicle_lost" and kpis.headline()["not_recovered"] == 1


def test_a_flag_dropped_while_the_motor_is_still_faulty_is_a_spurious_recovery():
    log = make_log(changes=[(2.0, 3, LOM), (6.0, 3, "healthy")])
    log.decisions[span(log, 2.05, 4.0), 2] = True
    log.decisions[span(log, 4.2, 6.05), 2] = True  # dropped for 0.2 s mid-fault; dropped again 50 ms after the fault ends
    detector = flight_kpis(log).detector
    assert [(a.t_s, a.motor, a.faulty_motors) for a in detector.spurious_recoveries] == [(pytest.approx(4.0), 3, (3,))]
    assert not detector.false_alarms and flight_kpis(log).headline()["spurious_recoveries"] == 1
    assert "Spurious recoveries: 1 (M3 at 4.000 s)" in "\n".join(kpi_markdown(flight_kpis(log)))


def test_the_controllers_unrecoverable_verdict_is_a_kpi_and_in_the_report():
    log = make_log()
    verdict = "t = 5.092 s: motors 2, 3: two adjacent motors faulty"
    log = replace(log, node_status={"quad_control": {"yaw_reference": "angle", "unrecoverable": verdict}})
    kpis = flight_kpis(log)
    assert kpis.unrecoverable == verdict and f"| unrecoverable | {verdict} |" in "\n".join(kpi_markdown(kpis))
    assert flight_kpis(make_log()).unrecoverable == ""
    assert kpis.verdict_lead_s is None  # the vehicle was not lost
    lost = replace(kpis, outcome="vehicle_lost", lost_at_s=6.0, unrecoverable=f"{verdict}; t = 5.500 s: motor 1: stuck")
    assert verdict_times(lost.unrecoverable) == [5.092, 5.5] and lost.verdict_lead_s == pytest.approx(0.908)


def test_a_flight_whose_tracking_error_stays_above_the_bound_diverged_and_is_lost():
    log = make_log(duration_s=31.0)
    log.truth[span(log, 12.0, 31.1), 9] = 1.5  # drifts away in x from 12 s, never comes back
    kpis = flight_kpis(log)
    assert (kpis.outcome, kpis.lost_at_s) == ("vehicle_lost", pytest.approx(12.0)) and "diverged" in kpis.lost_reason
    assert flight_kpis(log, divergence_m_s=2.0).outcome == "completed"
    log.truth[span(log, 20.0, 20.01), 9] = 0.5  # one sample back inside the bound: two stretches of 8 and 11 s
    assert flight_kpis(log).lost_at_s == pytest.approx(20.01)
    assert flight_kpis(log, divergence_for_s=11.5).outcome == "completed"
    assert "why lost" in "\n".join(kpi_markdown(flight_kpis(log)))
    with pytest.raises(ValueError, match="divergence_m_s"):
        flight_kpis(log, divergence_m_s=0.0)


def test_an_open_loop_flight_without_detector_gives_n_a_not_a_crash():
    log = make_log(changes=[(0.5, 2, LOM), (0.7, 2, "healthy")], control=False, detector=False, yaw_reference=None)
    log.truth[:, 1] = -0.3
    kpis = flight_kpis(log)
    assert kpis.velocity_error is None and kpis.attitude_error is None and kpis.switching is None and kpis.detector is None
    assert kpis.saturated_s is None and kpis.fallback_s is None
    assert [(e.detection, e.recovery, e.latency_s, e.switch_latency_s) for e in kpis.events] == [("n/a", "n/a", None, None)] * 2
    assert kpis.max_abs_pitch_rad == pytest.approx(0.3) and kpis.duration_s == pytest.approx(10.0)
    headline = kpis.headline()
    assert list(headline) == list(HEADLINE_HEADERS)
    assert headline["outcome"] == "completed" and all(v is None for k, v in headline.items() if k != "outcome")
    json.dumps(kpis.to_dict(), allow_nan=False)
    markdown = "\n".join(kpi_markdown(kpis))
    assert "| outcome | completed |" in markdown and "n/a: the bag has no controller state" in markdown


def test_to_dict_is_strict_json_with_violations_and_nulls():
    log = make_log(changes=[(5.0, 3, LOM)])
    chattering(log)
    document = flight_kpis(log, SwitchingCertificate("test", dwell_time_s=0.5)).to_dict()
    text = json.dumps(document, allow_nan=False)
    assert json.loads(text)["switching"]["violations"][0]["kind"] == "dwell_time"
    assert document["events"][0]["next_change_s"] is None and document["lost_at_s"] is None
    assert document["velocity_error"]["vz"] == {"rms": 0.0, "peak": 0.0, "unit": "m/s"}


def test_controller_stamps_that_match_no_sample_are_an_error_naming_the_bag():
    log = make_log()
    with pytest.raises(KpiError, match=r"synthetic.bag: no /quad/control/state stamp matches"):
        flight_kpis(replace(log, control_t=log.control_t + DT / 2))


# --- quad report on bags -------------------------------------------------------------------


def to_rosbags(msg, store):
    """An rclpy message (from the contract's conversion helpers) as the rosbags message of the same type."""
    cls = type(msg)
    typename = f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"

    def value(v):
        if hasattr(v, "get_fields_and_field_types"):
            return to_rosbags(v, store)
        if isinstance(v, list) and v and hasattr(v[0], "get_fields_and_field_types"):
            return [to_rosbags(x, store) for x in v]
        if isinstance(v, (array.array, np.ndarray)):
            return np.asarray(v, dtype=np.float64)
        return v[0] if isinstance(v, bytes) else v  # uint8 fields arrive as bytes

    return store.types[typename](**{name: value(getattr(msg, name)) for name in msg.get_fields_and_field_types()})


def write_bag(path, log: FlightLog, control_status: dict):
    """Record `log` (truth, control state, decisions, fault records, statuses) as a quadft bag."""
    from rosbags.rosbag2 import Writer

    from quad_msgs_py import conversions as cv
    from quad_msgs_py import topics
    from quad_msgs_py.bag import jazzy_typestore

    store = jazzy_typestore()
    ns = [round(t * 1e9) for t in log.t]
    messages = []
    for k, stamp in enumerate(ns):
        odom = cv.state_to_odometry(log.truth[k], stamp)
        messages += [(topics.GROUND_TRUTH, odom), (topics.SENSORS, odom), (topics.ROTOR_FORCES, cv.forces_to_joint_state(log.rotor_forces[k], stamp))]
        messages += [(topics.CONTROL_STATE, cv.control_state_to_joint_state(log.control[k], stamp))]
        messages += [(topics.FDD_DECISION, cv.decision_to_diagnostics([m + 1 for m in np.flatnonzero(log.decisions[k])], [0.0] * 4, stamp))]
    for t, kinds in log.fault_events:
        messages.append((topics.FAULT_STATE, cv.motor_conditions_to_diagnostics([(kind, 1.0, 0.0) for kind in kinds], round(t * 1e9))))
    messages.append((topics.DIAGNOSTICS, cv.status_message("quad_sim", 0, "completed", log.sim_status, ns[-1])))
    messages.append((topics.DIAGNOSTICS, cv.status_message("quad_control", 0, "running", control_status, ns[-1])))
    with Writer(path, version=9) as writer:
        connections = {t.name: writer.add_connection(t.name, t.type_name, typestore=store) for t in topics.ALL_TOPICS}
        for topic, msg in sorted(messages, key=lambda m: m[1].header.stamp.sec * 10**9 + m[1].header.stamp.nanosec):
            stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            writer.write(connections[topic.name], stamp, store.serialize_cdr(to_rosbags(msg, store), topic.type_name))


def test_quad_report_tables_two_bags_and_names_a_bad_one(tmp_path, capsys):
    import yaml

    fast = make_log(duration_s=2.0, changes=[(1.0, 3, LOM)], dt=0.02)
    fast.control[:, COL["vz_ref"]] = -0.2
    fast.decisions[span(fast, 1.06, 3.0), 2] = True
    fast.control[span(fast, 1.1, 3.0), COL["controller"]] = 2.0
    slow = make_log(duration_s=2.0, changes=[(1.0, 3, LOM)], dt=0.02)
    slow.decisions[span(slow, 1.5, 3.0), 2] = True
    write_bag(tmp_path / "a" / "bag", fast, {"inner_design": "ch6_ilom_inner", "yaw_reference": "rate"})
    write_bag(tmp_path / "b" / "bag", slow, {"yaw_reference": "rate"})
    (tmp_path / "b" / "params").mkdir()  # design from the run's parameter file instead
    (tmp_path / "b" / "params" / "quad_control.yaml").write_text(yaml.safe_dump({"quad_control": {"ros__parameters": {"inner_design": "ch6_iloc_inner"}}}))
    out = tmp_path / "out"
    assert report_main([str(tmp_path / "a"), str(tmp_path / "b" / "bag"), "--labels", "fast", "slow", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    rows = [line for line in printed.splitlines() if line.startswith("| fast") or line.startswith("| slow")]
    assert len(rows) == 2 and "| fast | completed | 0.2 | 0.2 |" in rows[0]
    runs = json.loads((out / "report.json").read_text())["runs"]
    assert [r["label"] for r in runs] == ["fast", "slow"]
    assert runs[0]["headline"]["detection_latency_max_s"] == pytest.approx(0.06) and runs[1]["headline"]["detection_latency_max_s"] == pytest.approx(0.5)
    assert runs[0]["kpis"]["switching"]["certificate"].startswith("ch6_ilom_inner: ")
    assert runs[1]["kpis"]["switching"]["certificate"].startswith("ch6_iloc_inner: ")
    assert runs[1]["headline"]["violations"] == 1  # controller never left mode 1 during the 1 s fault; T_D = 0.5 s
    assert "yaw_rate" in runs[0]["kpis"]["attitude_error"]
    assert "## slow" in (out / "report.md").read_text()

    assert report_main([str(tmp_path / "a"), str(tmp_path / "missing")]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1 and str(tmp_path / "missing") in error
    assert report_main([str(tmp_path / "a"), "--labels", "x", "y"]) == 2


# --- a real flight --------------------------------------------------------------------------


@pytest.mark.ros
@pytest.mark.multiprocess
@pytest.mark.slow
@pytest.mark.timeout(90)
def test_quad_run_reports_kpis_of_a_switched_flight_through_a_lost_motor(tmp_path):
    import yaml

    from quad_bringup.run import main as run_main

    scenario = {
        "name": "kpi_smoke",
        "controller": "switched",
        "inner_design": "ch6_ilom_inner",
        "duration_s": 3.0,
        "seed": 3,
        "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[1.0, 2.0]]}],
    }
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(scenario))
    assert run_main([str(path), "--out", str(tmp_path / "run")]) == 0
    report = json.loads((tmp_path / "run" / "report.json").read_text())
    kpis = report["kpis"]
    assert kpis["outcome"] == "completed" and kpis["duration_s"] == pytest.approx(3.0)
    assert [(e["motor"], e["event"], e["t_s"]) for e in kpis["events"]] == [(3, "onset", 1.0), (3, "recovery", 2.0)]
    assert kpis["events"][0]["detection"] == "detected" and 0 <= kpis["events"][0]["latency_s"] < 0.5
    assert kpis["velocity_error"]["vz"]["peak"] < 1.0
    assert kpis["switching"]["count"] >= 1 and kpis["switching"]["certificate"].startswith("ch6_ilom_inner: ")
    assert "| outcome | completed |" in (tmp_path / "run" / "report.md").read_text()
