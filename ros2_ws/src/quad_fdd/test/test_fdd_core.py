"""Observer and detector against the simulated plant: estimates, latency, isolation, no false alarms."""

import numpy as np
import pytest

from quad_fdd.detector import DetectorConfig, FaultDetector, Recovery
from quad_fdd.observer import ActuatorObserver, ObserverTuning
from quad_fdd.pipeline import MAX_PENDING, DetectorPipeline, RejectedInput
from quad_sim import FaultSchedule, Plant, VehicleParams
from quad_sim.sensors import NoiseSpec, SensorModel

P = VehicleParams()
H = P.hover_force
DT = 0.004


def fly(faults, seconds, seed=0, commands=None, config=None, tuning=None, pass_commands=False):
    """Open-loop flight at the hover command; returns times, residuals, force estimates, true forces, decisions.

    With `pass_commands` the detector also gets the command the observer last predicted with (as the node does).
    """
    plant = Plant(P, FaultSchedule.from_config(faults))
    sensors = SensorModel(NoiseSpec(), np.random.default_rng(seed))
    observer = ActuatorObserver(P, NoiseSpec(), DT, tuning)
    detector = FaultDetector(config)
    out = {"t": [], "res": [], "est": [], "true": [], "faulty": []}
    applied = None
    for k in range(round(seconds / DT)):
        u = commands(k * DT) if commands else [H] * 4
        y = sensors.measure(plant.state)
        estimate = observer.update(y, u)
        decision = detector.update(k * 4_000_000, estimate.residuals, y[5], applied if pass_commands else None)
        applied = u
        out["t"].append(k * DT)
        out["res"].append(estimate.residuals)
        out["est"].append(estimate.rotor_forces)
        out["true"].append(plant.rotor_forces)
        out["faulty"].append(decision.faulty_motors)
        plant.step(u, DT)
    return {k: (np.array(v) if k != "faulty" else v) for k, v in out.items()}


def first_time(run, predicate):
    return next((t for t, f in zip(run["t"], run["faulty"]) if predicate(f)), None)


@pytest.mark.parametrize(
    "fault, expected_residual",
    [
        ({"type": "loss_of_effectiveness", "motor": 3, "profile": {"steps": {"initial": 1, "steps": [[0.3, 0.5]]}}}, -0.5 * H),
        ({"type": "loss_of_motor", "motor": 2, "intervals": [[0.3, 9.0]]}, -H),
        ({"type": "loss_of_control", "motor": 4, "force": 0.4, "intervals": [[0.3, 9.0]]}, 0.4 - H),
    ],
)
def test_observer_estimates_the_delivered_force_and_isolates_the_motor(fault, expected_residual):
    run = fly([fault], 0.76)  # open loop: with motor 2 lost the vehicle turns over at ~0.8 s
    motor = fault["motor"]
    late = run["t"] > 0.6
    residual = run["res"][late].mean(axis=0)
    assert residual[motor - 1] == pytest.approx(expected_residual, abs=0.05)
    others = np.delete(residual, motor - 1)
    assert np.all(np.abs(others) < 0.05)
    # The force estimate follows the true (lagged, faulty) delivered force.
    np.testing.assert_allclose(run["est"][late], run["true"][late], atol=0.08)
    assert first_time(run, lambda f: f == (motor,)) == pytest.approx(0.3 + 0.05, abs=0.04)


def test_decision_delay_adds_exactly_t_d():
    fault = [{"type": "loss_of_motor", "motor": 3, "intervals": [[0.3, 9.0]]}]
    base = first_time(fly(fault, 0.76), lambda f: f == (3,))  # open loop: turned over at ~0.8 s
    delayed = first_time(fly(fault, 0.76, config=DetectorConfig(decision_delay_s=0.1)), lambda f: f == (3,))
    assert delayed - base == pytest.approx(0.1, abs=1e-9)


def test_no_false_alarm_in_a_noisy_healthy_flight():
    run = fly([], 20.0, seed=11)
    assert all(not f for f in run["faulty"])
    assert np.abs(run["res"]).max() < DetectorConfig().threshold_n


def test_residual_recovery_when_the_motor_comes_back():
    fault = [{"type": "loss_of_control", "motor": 1, "force": 0.3, "intervals": [[0.2, 0.5]]}]
    run = fly(fault, 1.2)
    onset = first_time(run, lambda f: f == (1,))
    cleared = next(t for t, f in zip(run["t"], run["faulty"]) if t > onset and not f)
    # Cleared ~0.72 s: spinning up from 0.3 N, the rotor's force answers its demand with
    # s / s_d = sqrt(0.3 / (m g / 4)) ~ half the gain it has at hover (the speed lag,
    # f = s^2), so the fault estimate needs longer to see the return than a force lag's 0.69 s.
    assert 0.2 < onset < 0.3 and 0.5 < cleared < 0.75


def test_a_stuck_motor_demanded_near_its_stuck_force_is_held_faulty():
    # M2 stuck at hover from 0.2 s. Demanded 0.5 N above hover until 1.0 s (detected), then
    # at hover (zero residual: no evidence either way), then 0.5 N below hover from 2.0 s
    # while the fault clears at 2.5 s.
    def commands(t):
        f2 = H + 0.5 if t < 1.0 else (H if t < 2.0 else H - 0.5)
        return [H, f2, H, H]

    fault = [{"type": "loss_of_control", "motor": 2, "force": H, "intervals": [[0.2, 2.5]]}]
    held = fly(fault, 3.2, commands=commands, pass_commands=True)
    onset = first_time(held, lambda f: f == (2,))
    assert 0.2 < onset < 0.3
    assert all(f == (2,) for t, f in zip(held["t"], held["faulty"]) if onset < t < 2.5)  # held through 1.0-2.0 s
    cleared = next(t for t, f in zip(held["t"], held["faulty"]) if t > 2.5 and not f)
    assert cleared < 3.0  # the informative demand shows the recovery
    assert held["faulty"][round(1.5 / DT)] == (2,)
    naive = fly(fault, 3.2, commands=commands)  # without the demands: the zero residual clears the fault
    assert any(not f for t, f in zip(naive["t"], naive["faulty"]) if 1.0 < t < 2.0)


def test_a_lost_motor_probed_after_the_decision_is_seen_to_return():
    # M3 lost 0.2 - 1.0 s. Once it is declared faulty the controller keeps a 0.3 N probe on it
    # (M1 off, M2/M4 carrying the weight, as the ILOM faulty mode does). At the decision the
    # residual is still converging (the rotor spins down over ~0.2 s, and the demand steps to the
    # probe): for settle_s the delivered-input estimate follows it and no recovery evidence is
    # gathered, so the probe is informative once it has settled (~0 N delivered) and the return
    # is seen. Without the settle window the converging residual passes for a return: spurious
    # recoveries while the motor is still lost.
    def commands(t):
        return [0.0, P.weight / 2, 0.3, P.weight / 2] if t >= 0.26 else [H] * 4

    fault = [{"type": "loss_of_motor", "motor": 3, "intervals": [[0.2, 1.0]]}]
    settled = fly(fault, 1.4, commands=commands, pass_commands=True)
    unsettled = fly(fault, 1.4, commands=commands, pass_commands=True, config=DetectorConfig(settle_s=0.0))
    for run in (settled, unsettled):
        assert 0.2 < first_time(run, lambda f: f == (3,)) < 0.26
    assert all(f == (3,) for t, f in zip(settled["t"], settled["faulty"]) if 0.26 < t < 1.0)
    cleared = next(t for t, f in zip(settled["t"], settled["faulty"]) if t > 1.0 and not f)
    assert cleared < 1.3  # 0.14 s: the probe's force rises as 0.3 (1 - e^(-t/tau))^2 from rest
    assert any(not f for t, f in zip(unsettled["t"], unsettled["faulty"]) if 0.26 < t < 1.0)  # measured: cleared at 0.288 s


def test_yaw_rate_rule_recovers_a_lost_motor_commanded_to_zero():
    # M3 lost 0.2 - 2.0 s; M1 switched off and M2/M4 carry the weight while it is lost,
    # as a faulty-mode controller would (the residual of a motor commanded to 0 is 0).
    def commands(t):
        return [0.0, P.weight / 2, 0.0, P.weight / 2] if 0.25 <= t < 2.0 else [H] * 4

    config = DetectorConfig(recovery=Recovery.YAW_RATE)
    run = fly([{"type": "loss_of_motor", "motor": 3, "intervals": [[0.2, 2.0]]}], 3.0, commands=commands, config=config)
    onset = first_time(run, lambda f: 3 in f)
    assert onset < 0.25
    # Spinning with M1 and M3 at zero: still faulty although the residuals vanish.
    assert all(3 in f for t, f in zip(run["t"], run["faulty"]) if 0.3 < t < 2.0)
    cleared = next(t for t, f in zip(run["t"], run["faulty"]) if t > 2.0 and 3 not in f)
    assert cleared < 2.5


def test_detector_rejects_bad_input_and_config():
    detector = FaultDetector()
    detector.update(10, [0.0] * 4, 0.0)
    with pytest.raises(ValueError, match="not after the previous"):
        detector.update(10, [0.0] * 4, 0.0)
    with pytest.raises(ValueError, match="expected 4 residuals"):
        detector.update(20, [0.0] * 3, 0.0)
    with pytest.raises(ValueError, match="hysteresis"):
        DetectorConfig(threshold_n=0.1, clear_threshold_n=0.2)
    with pytest.raises(ValueError, match="fault_rate"):
        ObserverTuning(fault_rate=0.0)


def test_pipeline_decides_on_the_reading_and_predicts_on_the_command_whatever_their_order():
    rng = np.random.default_rng(5)
    ms = 4_000_000
    reading = {k: rng.normal(0.0, 0.01, 12) for k in range(1, 5)}
    command = {k: tuple(H + rng.normal(0.0, 0.05, 4)) for k in range(1, 5)}
    pipeline = DetectorPipeline(ActuatorObserver(P, NoiseSpec(), DT), FaultDetector())
    done = []
    assert pipeline.add_command(1 * ms, command[1]) == []  # waits for its reading
    done += pipeline.add_sensor(1 * ms, reading[1])  # decided at once, then predicted with the waiting command
    done += pipeline.add_sensor(2 * ms, reading[2])  # decided before its command (which never comes)
    assert pipeline.add_sensor(4 * ms, reading[4]) == []  # wait: sample 2 awaits its command
    assert pipeline.add_sensor(3 * ms, reading[3]) == []
    assert [s.stamp_ns for s in done] == [1 * ms, 2 * ms]
    three_and_four = pipeline.add_command(3 * ms, command[3])  # command 2 was lost: sample 2 holds command 1
    assert [s.stamp_ns for s in three_and_four] == [3 * ms, 4 * ms]
    done += three_and_four
    with pytest.raises(RejectedInput, match="stale"):
        pipeline.add_command(2 * ms, command[2])
    with pytest.raises(RejectedInput, match="not newer"):
        pipeline.add_sensor(3 * ms, reading[3])
    with pytest.raises(RejectedInput, match="not finite"):
        pipeline.add_command(4 * ms, (H, float("nan"), H, H))
    assert pipeline.add_command(4 * ms, command[4]) == []
    assert pipeline.processed == 4 and pipeline.last_ns == 4 * ms
    # The same through the observer and the detector directly: sample 2 predicted with command 1, held.
    observer, detector, applied = ActuatorObserver(P, NoiseSpec(), DT), FaultDetector(), None
    for sample, k, predicted_with in zip(done, (1, 2, 3, 4), (command[1], command[1], command[3], command[4])):
        estimate = observer.correct(reading[k])
        assert sample.estimate == estimate
        assert sample.decision == detector.update(k * ms, estimate.residuals, reading[k][5], applied)
        observer.predict(predicted_with)
        applied = predicted_with


def test_in_lockstep_order_each_decision_comes_with_its_reading():
    # The graph's order: reading k, then its command. The decision on k must not wait for the command.
    pipeline = DetectorPipeline(ActuatorObserver(P, NoiseSpec(), DT), FaultDetector())
    for k in range(1, 50):
        assert [s.stamp_ns for s in pipeline.add_sensor(k, np.zeros(12))] == [k]
        assert pipeline.add_command(k, (H,) * 4) == []


def test_pipeline_keeps_the_newest_waiting_readings():
    pipeline = DetectorPipeline(ActuatorObserver(P, NoiseSpec(), DT), FaultDetector())
    assert [s.stamp_ns for s in pipeline.add_sensor(1, np.zeros(12))] == [1]
    for k in range(2, MAX_PENDING + 4):
        assert pipeline.add_sensor(k, np.zeros(12)) == []  # sample 1 awaits its command
    # Its command: the oldest readings kept (the first two were dropped) are decided as their commands come.
    assert [s.stamp_ns for s in pipeline.add_command(1, (H,) * 4)] == [4]
    assert [s.stamp_ns for s in pipeline.add_command(4, (H,) * 4)] == [5]


def _published_changes(config, pulses, seconds=1.0):
    """Feed residual pulses [(start, end) s] of 1 N on motor 2; return [(t, faulty motors)] at each published change."""
    detector = FaultDetector(config)
    changes, last = [], ()
    for k in range(round(seconds / DT)):
        t = k * DT
        r = 1.0 if any(a <= t < b for a, b in pulses) else 0.0
        faulty = detector.update(k * 4_000_000, (0.0, r, 0.0, 0.0), 0.0).faulty_motors
        if faulty != last:
            changes.append((round(t, 6), faulty))
            last = faulty
    return changes


def test_recovery_delay_is_separate_from_the_fault_delay_and_keeps_the_order():
    # No settle window: these residual pulses come without commands and are back to 0 at once (the
    # window is for the observer's convergence; test_a_lost_motor_probed_... shows it).
    cfg = dict(persistence_s=0.02, clear_persistence_s=0.0, settle_s=0.0)
    raw = _published_changes(DetectorConfig(**cfg), [(0.2, 0.6)])
    assert raw == [(0.22, (2,)), (0.6, ())]  # persistence on the onset, none on the clear
    same = _published_changes(DetectorConfig(decision_delay_s=0.1, **cfg), [(0.2, 0.6)])
    assert same == [(0.32, (2,)), (0.7, ())]  # by default a recovery waits as long as a fault
    split = _published_changes(DetectorConfig(decision_delay_s=0.1, recovery_delay_s=0.02, **cfg), [(0.2, 0.6)])
    assert split == [(0.32, (2,)), (0.62, ())]
    # A fault shorter than the difference of the delays: its recovery falls due with its
    # onset, so nothing is published.
    assert _published_changes(DetectorConfig(decision_delay_s=0.1, recovery_delay_s=0.0, **cfg), [(0.2, 0.24)]) == []
    with pytest.raises(ValueError, match="recovery_delay_s"):
        DetectorConfig(recovery_delay_s=-0.1)


def _healthy_residuals(config, rms, seconds=20.0, seed=4):
    """Feed residuals of `rms` [N] on every motor, low-passed over 20 ms as the observer's are; return the
    detector and whether it ever declared a fault."""
    rng = np.random.default_rng(seed)
    a = np.exp(-DT / 0.02)
    detector, alarmed, d = FaultDetector(config), False, np.zeros(4)
    for k in range(round(seconds / DT)):
        d = a * d + np.sqrt(1.0 - a * a) * rng.normal(0.0, rms, 4)
        alarmed |= bool(detector.update(k * 4_000_000, d, 0.0).faulty_motors)
    return detector, alarmed


def test_the_detection_threshold_follows_the_residual_noise():
    # Residuals 3x the seed's (~0.035 N rms): the fixed 0.2 N threshold alarms, the learnt one (5 rms) does not.
    rms = 3 * 0.035
    fixed, fixed_alarmed = _healthy_residuals(DetectorConfig(noise_sigmas=0.0), rms)
    learnt, learnt_alarmed = _healthy_residuals(DetectorConfig(), rms)
    assert fixed_alarmed and not learnt_alarmed
    assert learnt.residual_rms == pytest.approx((rms,) * 4, rel=0.15)
    assert learnt.threshold(1) == pytest.approx(5 * learnt.residual_rms[0])
    assert fixed.threshold(1) == DetectorConfig().threshold_n


def test_the_lockstep_shortcut_decides_as_the_waiting_inputs_do():
    # Lockstep order (reading k, command k) takes the pipeline's shortcut; each reading one sample early
    # (reading k+1 before command k) makes every input wait and go through the general loop. Same samples.
    rng = np.random.default_rng(8)
    readings = [rng.normal(0.0, 0.05, 12) for _ in range(300)]
    commands = [tuple(H + rng.normal(0.0, 0.2, 4)) for _ in range(300)]
    lockstep, early = (DetectorPipeline(ActuatorObserver(P, NoiseSpec(), DT), FaultDetector()) for _ in range(2))
    fast, waited = [], early.add_sensor(4_000_000, readings[0])
    for k in range(300):
        stamp = (k + 1) * 4_000_000
        fast += lockstep.add_sensor(stamp, readings[k])
        assert lockstep.add_command(stamp, commands[k]) == []
        if k + 1 < 300:
            assert early.add_sensor(stamp + 4_000_000, readings[k + 1]) == []  # waits for command k
        waited += early.add_command(stamp, commands[k])
    assert len(fast) == len(waited) == 300 and fast == waited
