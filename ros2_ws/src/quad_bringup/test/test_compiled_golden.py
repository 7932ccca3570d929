"""Golden test of the compiled per-sample path: every stream of a flight is the readable code's, bit for bit.

The harness flies each scenario twice in this process: as it runs (the observer, controller,
plant/sensor and Odometry kernels of :mod:`quad_fdd.observer_kernel`, :mod:`quad_control.kernels`,
:mod:`quad_sim.plant_kernel`, :mod:`quad_bringup.wire_kernel`), and with every kernel switched off (the numpy and Python
forms the kernels are written against). Every per-sample stream and every array of the
flight log must be the same bytes. (The harness is the multi-process graph's flight byte
for byte, ``test_harness.py``, so this holds for the graph too.)
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_bringup import harness, wire_kernel
from quad_bringup.scenario import scenario_from_mapping
from quad_control import kernels
from quad_fdd import observer_kernel
from quad_sim import plant_kernel
from quad_sim.sim_parameters import sim_config_from_parameters
from quad_sim.simulation import Simulation

SCENARIOS = Path(harness.__file__).resolve().parents[1] / "scenarios"
#: Shipped scenarios cut past their first fault: chapter 6 (ILOM, ILOC, the detector switching) and
#: chapter 7 (min-switching, relaxed, the constant gain; no detector), and a fault-free one.
CASES = {"default": 24.0, "iloc_switched": 9.0, "loe_min_switching": 14.0, "loe_relaxed": 14.0, "loe_constant_h2": 12.0, "healthy_tracking": 4.0}


def scenario(name: str, duration: float):
    path = SCENARIOS / f"{name}.yaml"
    data = yaml.safe_load(path.read_text())
    data["duration_s"] = duration
    return scenario_from_mapping(data, str(path), base_dir=path.parent)


@pytest.fixture
def readable(monkeypatch):
    """Every kernel off: the cores built from here on run their numpy form, the harness the nodes' conversions."""

    def off() -> None:
        monkeypatch.setattr(observer_kernel, "ENABLED", False)
        monkeypatch.setattr(kernels, "ENABLED", False)
        monkeypatch.setattr(plant_kernel, "ENABLED", False)
        monkeypatch.setattr(harness, "wire_state", harness._wire_state_readable)
        monkeypatch.setattr(wire_kernel, "wire_states", lambda states, fallback: np.array([fallback(x) for x in states]).reshape(-1, 12))

    return off


def assert_same_flight(a: harness.HarnessFlight, b: harness.HarnessFlight) -> None:
    assert a.streams.differing(b.streams) == ()  # every stream, new ones included
    for name in ("t", "truth", "measured", "rotor_forces", "commands", "control", "decisions", "residuals"):
        assert getattr(a.log, name).tobytes() == getattr(b.log, name).tobytes(), name
    assert a.log.fault_events == b.log.fault_events and a.log.node_status == b.log.node_status


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_every_stream_is_the_readable_code_s(name, readable):
    sc = scenario(name, CASES[name])
    compiled = harness.fly(sc)
    readable()
    reference = harness.fly(sc)
    assert len(reference.streams.stamps_ns) == round(CASES[name] * 250) + 1  # flown to the end
    assert_same_flight(compiled, reference)


def test_the_readable_switch_reaches_the_cores(readable):
    # The golden test compares something only if the switch really swaps the code that runs.
    sc = scenario("default", 0.1)
    from quad_control.configuration import build_controller_pipeline, controller_config_from_parameters
    from quad_fdd.pipeline import cores_from_parameters

    params = {n: p["ros__parameters"] for n, p in sc.node_parameters(recording=False).items()}
    observer, _ = cores_from_parameters(params["quad_fdd"], "test")
    inner = build_controller_pipeline(controller_config_from_parameters(params["quad_control"])).controller.inner
    assert observer._gain_call is not None and inner.controller._compiled is not None
    sim = Simulation(sim_config_from_parameters(params["quad_sim"]))
    assert sim.plant._compiled and sim.sensors._compiled
    readable()
    observer, _ = cores_from_parameters(params["quad_fdd"], "test")
    inner = build_controller_pipeline(controller_config_from_parameters(params["quad_control"])).controller.inner
    assert observer._gain_call is None and inner.controller._compiled is None
    sim = Simulation(sim_config_from_parameters(params["quad_sim"]))
    assert not sim.plant._compiled and not sim.sensors._compiled
    assert harness.wire_state is harness._wire_state_readable


def test_the_wire_kernel_is_the_nodes_round_trip():
    rng = np.random.default_rng(17)
    states = rng.normal(0.0, 1.0, (20000, 12)) * 10.0 ** rng.integers(-4, 3, size=(20000, 1))
    states[::3, :3] = rng.uniform(-4.0, 4.0, (len(states[::3]), 3))  # any attitude, across the yaw wrap
    states[::7, 1] = rng.choice([np.pi / 2, -np.pi / 2, np.nextafter(np.pi / 2, 0.0)], len(states[::7]))  # gimbal lock
    readable = np.array([harness._wire_state_readable(x) for x in states])
    assert wire_kernel.wire_states(states, harness._wire_state_readable).tobytes() == readable.tobytes()
    assert np.array([harness.wire_state(x) for x in states[:2000]]).tobytes() == readable[:2000].tobytes()
    states.setflags(write=False)  # read-only states (a view of a message buffer) are converted alike
    assert wire_kernel.wire_states(states, harness._wire_state_readable).tobytes() == readable.tobytes()
    assert harness.wire_state(states[0]).tobytes() == readable[0].tobytes()


def refusal(convert, state):
    try:
        convert(state)
    except ValueError as exc:
        return type(exc), str(exc)
    return None


@pytest.mark.parametrize("bad", [[np.nan] + [0.0] * 11, [np.inf] + [0.0] * 11, [0.0] * 11 + [-np.inf], [0.0] * 9 + [1e308, -1e308, 1e308]])
def test_the_wire_kernel_leaves_refusals_to_the_readable_code(bad):
    state = np.array(bad)
    expected = refusal(harness._wire_state_readable, state)
    assert refusal(harness.wire_state, state) == expected
    assert refusal(lambda x: wire_kernel.wire_states(np.array([x]), harness._wire_state_readable), state) == expected
    if expected is None:  # converted: the same numbers
        assert harness.wire_state(state).tobytes() == harness._wire_state_readable(state).tobytes()


def test_differing_names_every_stream_that_differs():
    def streams(**change):
        base = {f.name: np.zeros((2, 4)) for f in dataclasses.fields(harness.FlightStreams)} | {"faulty": ((), (3,))}
        return harness.FlightStreams(**(base | change))

    assert streams().differing(streams()) == ()
    assert streams().differing(streams(commands=np.array([[0.0, 0, 0, 1e-300], [0, 0, 0, 0]]))) == ("commands",)
    assert streams().differing(streams(control=np.zeros((2, 4), dtype=np.float32))) == ("control",)  # dtype counts
    assert streams().differing(streams(truth=np.zeros((4, 2)), faulty=((), (1,)))) == ("truth", "faulty")
