"""The compiled period of the simulator (quad_sim.plant_kernel) is the readable Python path, bit for bit."""

import math

import numpy as np
import pytest

from quad_sim import plant_kernel
from quad_sim.dynamics import Plant
from quad_sim.errors import SingularAttitudeError
from quad_sim.faults import (
    EffectivenessProfile,
    FaultSchedule,
    IntermittentSchedule,
    LossOfControl,
    LossOfEffectiveness,
    LossOfMotor,
)
from quad_sim.kinematics import wrap_angle
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec, SensorModel

P = VehicleParams()
FAULTS = {
    "healthy": FaultSchedule(),
    # changes inside control periods (spans of 1-3 sub-steps), a ramp (new conditions every sub-step), a stuck motor
    "mixed": FaultSchedule(
        (
            LossOfEffectiveness(1, EffectivenessProfile.piecewise_linear([[0.0, 1.0], [0.0105, 1.0], [0.0185, 0.6], [0.03, 0.6], [0.03, 0.3]])),
            LossOfMotor(2, IntermittentSchedule.from_pairs([[0.002, 0.007], [0.012, 0.0121], [0.024, 0.05]])),
            LossOfControl(4, 0.2, IntermittentSchedule.from_pairs([[0.003, 0.016]])),
        )
    ),
}


def plant_pair(monkeypatch, faults, params=P):
    compiled = Plant(params, faults)
    monkeypatch.setattr(plant_kernel, "ENABLED", False)
    readable = Plant(params, faults)
    monkeypatch.setattr(plant_kernel, "ENABLED", True)
    assert compiled._compiled and not readable._compiled  # the switch swaps the code that runs
    return compiled, readable


@pytest.mark.parametrize("name", list(FAULTS))
@pytest.mark.parametrize("params", [P, VehicleParams(mass=0.9, inertia_zz=0.02, arm_length=0.3, rotor_time_constant=0.1)])
def test_the_compiled_plant_is_the_readable_one_bit_for_bit(monkeypatch, name, params):
    rng = np.random.default_rng(5)
    compiled, readable = plant_pair(monkeypatch, FAULTS[name], params)
    start = [0.3, -0.2, 3.1, 0.5, -0.4, 2.0, 1.0, 2.0, 3.0, 0.1, -0.2, 0.3]  # yawing through +pi
    compiled.reset(state=start)
    readable.reset(state=start)
    for k in range(400):
        if k == 200:  # back in time: a span held for a later time must not be reused
            compiled.time = readable.time = 0.001
        dt = [0.004, 0.003, 0.0025, 0.001, 0.0041][k % 5]
        # from 0 to past f_max (the clip), some exactly at the limits
        commands = np.r_[rng.uniform(0.0, 1.2 * params.max_rotor_force, 3), rng.choice([0.0, params.max_rotor_force, params.hover_force])].tolist()
        outcomes = []
        for plant in (compiled, readable):
            try:
                outcomes.append(plant.step(commands, dt).tobytes())
            except SingularAttitudeError as exc:  # flipped over by the random commands: both alike, then again from the start
                outcomes.append(str(exc))
                plant.reset(state=start, time=plant.time)
        assert outcomes[0] == outcomes[1], k
        assert compiled.full_state == readable.full_state and compiled.rotor_forces.tobytes() == readable.rotor_forces.tobytes(), k
        assert compiled.time == readable.time


def test_a_lost_vehicle_raises_alike_and_keeps_its_last_state(monkeypatch):
    compiled, readable = plant_pair(monkeypatch, FaultSchedule())
    messages = []
    for plant in (compiled, readable):
        plant.reset(state=[0, 1.5, 0, 0, 5.0, 0, 0, 0, 0, 0, 0, 0])
        before = plant.full_state
        with pytest.raises(SingularAttitudeError, match="vehicle lost") as caught:
            for _ in range(1000):
                before = plant.full_state
                plant.step([P.hover_force] * 4, 0.004)
        assert plant.full_state == before  # the state that failed the check is not taken
        messages.append(str(caught.value))
    assert messages[0] == messages[1]
    assert compiled.rotor_forces.tobytes() == readable.rotor_forces.tobytes()


def test_the_compiled_yaw_wrap_is_wrap_angle():
    # Python's float % takes the sign of the divisor, C's fmod that of the dividend: the kernel must do the former.
    rng = np.random.default_rng(9)
    angles = np.r_[
        rng.uniform(-50.0, 50.0, 20000), [math.pi, -math.pi, 3 * math.pi, -3 * math.pi, 0.0, -0.0, np.nextafter(math.pi, 0.0), np.nextafter(-math.pi, 0.0)]
    ]
    for angle in angles:
        state = np.zeros(12)
        state[2] = angle
        out = np.zeros(12)
        plant_kernel.noisy_reading(state, out)
        assert out[2] == wrap_angle(float(angle)) and math.copysign(1.0, out[2]) == math.copysign(1.0, wrap_angle(float(angle))), angle


@pytest.mark.parametrize("delay", [0, 3])
def test_the_compiled_sensor_reading_is_the_readable_one(monkeypatch, delay):
    rng = np.random.default_rng(2)
    compiled = SensorModel(NoiseSpec(), np.random.default_rng(4), delay_samples=delay)
    monkeypatch.setattr(plant_kernel, "ENABLED", False)
    readable = SensorModel(NoiseSpec(), np.random.default_rng(4), delay_samples=delay)
    assert compiled._compiled and not readable._compiled
    for _ in range(700):  # past two noise blocks
        state = rng.uniform(-4.0, 4.0, 12)
        a, b = compiled.measure(state), readable.measure(state)
        assert a.tobytes() == b.tobytes()
    view = np.arange(24.0)[::2]  # a strided view is read as it is
    assert compiled.measure(view).tobytes() == readable.measure(view).tobytes()
