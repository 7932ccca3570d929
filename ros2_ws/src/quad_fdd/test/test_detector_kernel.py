"""The detector's compiled decisions are its readable form's, bit for bit: sample by sample over random and faulty
sequences (every state the decision logic has: detection, isolation, the adaptive threshold, the recovery test, the
yaw-rate rule, the delay line), the pipeline on the plant, and whole closed-loop flights with faults."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_fdd import detector_kernel, observer_kernel
from quad_fdd.detector import DetectorConfig, FaultDetector, Recovery
from quad_fdd.observer import ActuatorObserver
from quad_fdd.pipeline import DetectorPipeline
from quad_sim import FaultSchedule, Plant, VehicleParams
from quad_sim.errors import SingularAttitudeError
from quad_sim.sensors import NoiseSpec, SensorModel

P = VehicleParams()
H = P.hover_force
DT = 0.004
MS = 1_000_000


@pytest.fixture
def readable(monkeypatch):
    """Detectors built inside ``with readable():`` run the readable form."""

    class Switch:
        def __enter__(self):
            monkeypatch.setattr(detector_kernel, "ENABLED", False)

        def __exit__(self, *exc):
            monkeypatch.setattr(detector_kernel, "ENABLED", True)

    return Switch


def pair(readable, config=None):
    compiled = FaultDetector(config)
    with readable():
        reference = FaultDetector(config)
    assert compiled._kernel is not None and reference._kernel is None
    return compiled, reference


def same_state(a: FaultDetector, b: FaultDetector) -> None:
    assert np.array(a.residual_rms).tobytes() == np.array(b.residual_rms).tobytes()
    assert [None if d is None else np.float64(d).tobytes() for d in a.delivered] == [None if d is None else np.float64(d).tobytes() for d in b.delivered]
    assert [np.float64(a.threshold(m)).tobytes() for m in (1, 2, 3, 4)] == [np.float64(b.threshold(m)).tobytes() for m in (1, 2, 3, 4)]


def feed(compiled, reference, stamp, residuals, yaw_rate, commands, k):
    a = compiled.update(stamp, residuals, yaw_rate, commands)
    b = reference.update(stamp, residuals, yaw_rate, commands)
    assert a == b and type(a.faulty_motors) is tuple, k
    return a


def random_config(rng):
    """A configuration anywhere in the useful part of its ranges (times of a few samples to a second)."""
    threshold = rng.uniform(0.05, 0.6)
    delay = float(rng.choice([0.0, 0.02, 0.1]))
    return DetectorConfig(
        threshold_n=threshold,
        noise_sigmas=float(rng.choice([0.0, 3.0, 5.0])),
        noise_rms_n=rng.uniform(0.0, 0.08),
        noise_time_constant_s=rng.uniform(0.05, 3.0),
        persistence_s=float(rng.choice([0.0, 0.004, 0.02, 0.05])),
        second_persistence_s=float(rng.choice([0.0, 0.02, 0.15])),
        clear_threshold_n=threshold * rng.uniform(0.1, 1.0),
        clear_sigmas=rng.uniform(0.0, 4.0),
        clear_fraction=rng.uniform(0.02, 0.5),
        return_sigmas=rng.uniform(0.0, 6.0),
        clear_evidence=float(rng.choice([0.0, 5.0, 40.0, 400.0])),
        clear_persistence_s=float(rng.choice([0.0, 0.004, 0.05])),
        estimate_time_constant_s=float(rng.choice([0.0, 0.02, 0.2])),
        settle_s=float(rng.choice([0.0, 0.05, 0.3])),
        guard_s=float(rng.choice([0.0, 0.5])),
        guard_factor=rng.uniform(1.0, 5.0),
        decision_delay_s=delay,
        recovery_delay_s=None if rng.random() < 0.5 else float(rng.choice([0.0, 0.01, 0.3])),
        recovery=Recovery.YAW_RATE if rng.random() < 0.3 else Recovery.RESIDUAL,
        yaw_fault_rate=rng.uniform(0.2, 2.0),
        yaw_recovery_drop=rng.uniform(0.05, 1.0),
        yaw_window_s=float(rng.choice([0.004, 0.1, 0.5, 2.0])),  # 2 s: more samples than the kernel's first yaw buffer
        max_faulty_motors=int(rng.integers(1, 5)),
    )


@pytest.mark.parametrize("seed", range(12))
def test_random_sequences_give_the_same_decisions_and_state(seed, readable):
    # Residual noise at a few levels, pulses and ramps of either sign on random motors (one or
    # several at once, overlapping), demands that step, a spinning and slowing yaw rate, irregular
    # sample intervals with gaps, and now and then no commands: every branch of the logic is taken.
    rng = np.random.default_rng(seed)
    compiled, reference = pair(readable, random_config(rng))
    stamp, noise, events = 0, 0.03, []
    decided = set()
    demands = [H] * 4
    for k in range(4000):
        stamp += int(rng.choice([4 * MS, 4 * MS, 4 * MS, 1 * MS, 7 * MS, 150 * MS], p=[0.5, 0.2, 0.15, 0.05, 0.05, 0.05]))
        if k % 400 == 0:
            noise = float(rng.choice([0.0, 0.01, 0.035, 0.1]))
        if rng.random() < 0.01:  # a fault event: motor, sign, size, length in samples, ramp or step
            events.append((int(rng.integers(4)), rng.choice([-1.0, 1.0]) * rng.uniform(0.1, 1.5), k, k + int(rng.integers(2, 300)), rng.random() < 0.3))
        residuals = rng.normal(0.0, noise, 4) if noise else np.zeros(4)
        for motor, size, start, end, ramp in events:
            if start <= k < end:
                residuals[motor] += size * min(1.0, (k - start) / 50.0) if ramp else size
        if rng.random() < 0.05:
            demands[int(rng.integers(4))] = rng.uniform(0.0, 2.5)
        yaw = float(-3.0 * math.exp(-((k % 700) / 150.0)) + rng.normal(0.0, 0.05))
        commands = None if rng.random() < 0.05 else tuple(demands)
        decision = feed(compiled, reference, stamp, tuple(residuals.tolist()), yaw, commands, k)
        decided.update(decision.faulty_motors)
        same_state(compiled, reference)
    assert decided  # faults were declared (and the state compared through them)


def test_other_input_types_are_the_same_numbers(readable):
    compiled, reference = pair(readable)
    for k in range(1, 200):
        r = [0.5 if k > 50 else 0.0, 0.01 * (k % 3), -0.02, 0.0]
        for j, (residuals, commands) in enumerate(((r, [H] * 4), (np.array(r), np.array([H] * 4)), (tuple(r), (1, 1, 1, 1)), ((1, 0, 0, 0), None))):
            feed(compiled, reference, (4 * k + j) * MS, residuals, np.float64(0.1 * k), commands, k)
        same_state(compiled, reference)


def test_bad_input_is_refused_alike_and_leaves_the_state(readable):
    for detector in pair(readable):
        detector.update(10, (0.0,) * 4, 0.0)
        for stamp, residuals, commands, match in (
            (10, (0.0,) * 4, None, "not after the previous one 10 ns"),
            (20, (0.0,) * 3, None, "expected 4"),
            (20, (0.0,) * 4, (1.0,) * 5, "expected 4"),
        ):
            with pytest.raises(ValueError, match=match):
                detector.update(stamp, residuals, 0.0, commands)
        assert detector.update(11, (0.0,) * 4, 0.0).stamp_ns == 11


def test_the_delay_line_and_yaw_history_grow_as_needed(readable):
    # Faults flapping every few samples with a 10 s delay: hundreds of changes queued; a 10 s yaw window.
    config = DetectorConfig(persistence_s=0.0, settle_s=0.0, clear_evidence=0.0, decision_delay_s=10.0, recovery_delay_s=10.0, yaw_window_s=10.0)
    compiled, reference = pair(readable, config)
    published = []
    for k in range(6000):
        r = 1.0 if (k // 3) % 2 else 0.0
        published.append(feed(compiled, reference, k * 4 * MS, (r, 0.0, 0.0, 0.0), 0.001 * k, (H,) * 4, k).faulty_motors)
    assert len(compiled._kernel.changes) > 512 and len(compiled._kernel.yaw_t) >= 2048  # grown from 16 and 64
    assert published.count((1,)) > 1000


def test_the_readable_switches_reach_the_detector(monkeypatch):
    assert FaultDetector()._kernel is not None
    monkeypatch.setattr(observer_kernel, "ENABLED", False)  # the switch the flight golden tests and benchmarks turn
    assert FaultDetector()._kernel is None
    monkeypatch.setattr(observer_kernel, "ENABLED", True)
    monkeypatch.setattr(detector_kernel, "ENABLED", False)
    assert FaultDetector()._kernel is None


def plant_flight(faults, seconds, commands, config, noise_scale=1.0):
    """Open-loop flight through a DetectorPipeline; every output of every sample (until the vehicle turns over)."""
    plant = Plant(P, FaultSchedule.from_config(faults))
    noise = NoiseSpec(**{k: v * noise_scale**2 for k, v in dataclasses.asdict(NoiseSpec()).items()})
    sensors = SensorModel(noise, np.random.default_rng(3))
    pipeline = DetectorPipeline(ActuatorObserver(P, NoiseSpec(), DT), FaultDetector(config))
    out = []
    for k in range(round(seconds / DT)):
        u = commands(k * DT)
        for sample in pipeline.add_sensor(k * 4 * MS, sensors.measure(plant.state)):
            out.append((sample, pipeline.detector.residual_rms, pipeline.detector.delivered))
        pipeline.add_command(k * 4 * MS, u)
        try:
            plant.step(u, DT)
        except SingularAttitudeError:
            break
    return out


def probe(motor, from_s, level=0.3):
    def commands(t):
        if t < from_s:
            return [H] * 4
        u = [H] * 4
        u[motor - 1] = level
        return u

    return commands


CASES = {
    "lost motor, probed back": ([{"type": "loss_of_motor", "motor": 3, "intervals": [[0.2, 1.0]]}], 1.4, probe(3, 0.26), None, 1.0),
    "stuck motor": ([{"type": "loss_of_control", "motor": 2, "force": H, "intervals": [[0.2, 1.2]]}], 1.6, probe(2, 0.1, H + 0.4), None, 1.0),
    "loss of effectiveness": (
        [{"type": "loss_of_effectiveness", "motor": 1, "profile": {"steps": {"initial": 1, "steps": [[0.3, 0.5], [0.9, 1.0]]}}}],
        1.3,
        probe(1, 2.0),
        None,
        1.0,
    ),
    "two motors": (
        [{"type": "loss_of_motor", "motor": 1, "intervals": [[0.2, 9.0]]}, {"type": "loss_of_motor", "motor": 3, "intervals": [[0.25, 9.0]]}],
        0.7,
        probe(1, 2.0),
        None,
        1.0,
    ),
    "adaptive threshold, noisy": ([{"type": "loss_of_motor", "motor": 4, "intervals": [[1.5, 9.0]]}], 1.8, probe(4, 9.0), None, 3.0),
    "yaw-rate recovery": (
        [{"type": "loss_of_motor", "motor": 2, "intervals": [[0.2, 0.9]]}],
        1.4,
        probe(2, 0.25, 0.0),
        DetectorConfig(recovery=Recovery.YAW_RATE),
        1.0,
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_pipeline_on_the_plant_gives_the_same_samples(case, readable):
    faults, seconds, commands, config, noise_scale = CASES[case]
    compiled = plant_flight(faults, seconds, commands, config, noise_scale)
    with readable():
        reference = plant_flight(faults, seconds, commands, config, noise_scale)
    assert len(compiled) == len(reference) > 0.3 / DT
    assert compiled == reference  # estimates, decisions, residual rms and delivered-input estimates, every sample
    assert any(sample.decision.faulty_motors for sample, _, _ in compiled)


SCENARIOS = Path(__file__).resolve().parents[2] / "quad_bringup" / "scenarios"
#: Closed-loop flights (the shipped default, ILOM with the switched scheme on the detector's decisions, and variants):
#: (faults, detector overrides, sensor noise scale, seconds).
FLIGHTS = {
    "lost motor and its return": (None, {}, 1.0, 40.0),
    "stuck motor": ([{"type": "loss_of_control", "motor": 3, "force": 0.7, "intervals": [[2, 6]]}], {}, 1.0, 7.0),
    "loss of effectiveness": (
        [{"type": "loss_of_effectiveness", "motor": 2, "profile": {"steps": {"initial": 1, "steps": [[2.0, 0.4], [5.0, 1.0]]}}}],
        {},
        1.0,
        7.0,
    ),
    "two motors": (
        [{"type": "loss_of_motor", "motor": 1, "intervals": [[2, 9]]}, {"type": "loss_of_motor", "motor": 3, "intervals": [[2.5, 9]]}],
        {},
        1.0,
        4.0,
    ),
    "noisy sensors": ([{"type": "loss_of_motor", "motor": 4, "intervals": [[4, 6]]}], {}, 2.0, 7.0),
    "yaw-rate recovery": ([{"type": "loss_of_motor", "motor": 3, "intervals": [[2, 4]]}], {"recovery": "yaw_rate"}, 1.0, 6.0),
}


@pytest.mark.slow
@pytest.mark.parametrize("flight", list(FLIGHTS))
def test_whole_flights_give_the_same_streams(flight, readable):
    harness = pytest.importorskip("quad_bringup.harness")
    from quad_bringup.scenario import scenario_from_mapping

    faults, detector, noise_scale, seconds = FLIGHTS[flight]
    path = SCENARIOS / "default.yaml"
    data = yaml.safe_load(path.read_text())
    data["duration_s"] = seconds
    if faults is not None:
        data["faults"] = faults
    data["detector"] = {**data.get("detector", {}), **detector}
    if noise_scale != 1.0:
        data["noise"] = {k: v * noise_scale**2 for k, v in dataclasses.asdict(NoiseSpec()).items()}
    sc = scenario_from_mapping(data, str(path), base_dir=path.parent)
    compiled = harness.fly(sc)
    with readable():
        reference = harness.fly(sc)
    assert compiled.streams.differing(reference.streams) == ()  # every stream, new ones included
    assert any(compiled.streams.faulty)
