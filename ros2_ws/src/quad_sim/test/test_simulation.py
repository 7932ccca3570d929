"""The ROS-free simulation loop: lockstep/real-time command rules, end of run, vehicle loss."""

import math

import numpy as np
import pytest

from quad_sim import FaultSchedule, ParameterError, VehicleParams
from quad_sim.envelope import FlightEnvelope
from quad_sim.sensors import NoiseSpec
from quad_sim.simulation import Outcome, RejectReason, SimConfig, SimMode, Simulation

H = VehicleParams().hover_force
PERIOD = 4_000_000


def test_lockstep_requires_the_current_stamp_exactly_once():
    sim = Simulation(SimConfig(duration_s=0.012))
    assert sim.waiting_for_command
    assert sim.submit(PERIOD, [H] * 4) is RejectReason.FUTURE
    assert sim.submit(0, [H] * 4) is None
    assert not sim.waiting_for_command
    assert sim.submit(0, [H] * 4) is RejectReason.STALE  # a second answer to the same sample
    assert sim.advance() is Outcome.RUNNING and sim.stamp_ns == PERIOD
    assert sim.submit(0, [H] * 4) is RejectReason.STALE
    for k in (1, 2):
        assert sim.submit(k * PERIOD, [H] * 4) is None
        outcome = sim.advance()
    assert outcome is Outcome.COMPLETED and sim.stamp_ns == 12_000_000
    assert sim.submit(sim.stamp_ns, [H] * 4) is RejectReason.FINISHED
    assert sim.accepted == 3 and sim.rejected == {RejectReason.FUTURE: 1, RejectReason.STALE: 2}
    with pytest.raises(RuntimeError, match="has ended"):
        sim.advance()


def test_realtime_holds_the_newest_command_and_refuses_older_ones():
    sim = Simulation(SimConfig(mode=SimMode.REALTIME, initial_command=(1.0, 1.0, 1.0, 1.0)))
    assert sim.command == (1.0,) * 4
    for _ in range(3):
        sim.advance()
    assert sim.submit(PERIOD, [2.0] * 4) is None  # late answer to an old sample: still newer
    assert sim.submit(0, [3.0] * 4) is RejectReason.STALE
    assert sim.command == (2.0,) * 4
    assert sim.submit(4 * PERIOD, [2.0] * 4) is RejectReason.FUTURE


def test_integer_clock_and_exact_fault_onsets():
    faults = FaultSchedule.from_config([{"type": "loss_of_motor", "motor": 2, "intervals": [[20.0, 21.0]]}])
    sim = Simulation(SimConfig(faults=faults, noise=NoiseSpec.noiseless()))
    while sim.stamp_ns < 20 * 10**9:
        sim.submit(sim.stamp_ns, [H] * 4)
        sim.advance()
    assert sim.stamp_ns == 20 * 10**9  # 5000 periods, no drift
    assert sim.sample().fault_states[1].kind.value == "loss_of_motor"


def flip(config: SimConfig) -> Simulation:
    """Full pitch torque (flips within a second) until the run ends."""
    sim = Simulation(config)
    for _ in range(1000):
        sim.submit(sim.stamp_ns, [0.0, H, 5.0, H])
        if sim.advance() is not Outcome.RUNNING:
            break
    return sim


def test_vehicle_lost_ends_the_run():
    sim = flip(SimConfig(envelope=FlightEnvelope(max_tilt_deg=89.0)))  # the widest envelope: about the Euler singularity
    assert sim.outcome is Outcome.VEHICLE_LOST and sim.lost_reason and sim.finished
    with pytest.raises(RuntimeError, match="has ended"):
        sim.advance()


def test_the_envelope_loses_the_vehicle_where_full_thrust_no_longer_holds_its_weight():
    params = VehicleParams()
    limit = FlightEnvelope().tilt_limit_rad(params)
    assert math.degrees(limit) == pytest.approx(math.degrees(math.acos(0.468 * 9.81 / 20.0)))  # 76.7 deg, Table 4.1
    assert FlightEnvelope().tilt_limit_rad(VehicleParams(max_rotor_force=1.2)) < math.radians(17.0)  # little thrust to spare
    sim = flip(SimConfig())
    stamp = sim.stamp_ns
    assert sim.outcome is Outcome.VEHICLE_LOST and "beyond the envelope's 76.7 deg" in sim.lost_reason
    assert math.hypot(*sim.plant.state[:2]) > limit and stamp == sim.stamp_ns  # the last sample is the last inside
    assert flip(SimConfig(envelope=FlightEnvelope(max_tilt_deg=30.0))).stamp_ns < stamp


def test_the_envelope_loses_a_vehicle_that_falls_or_climbs_away():
    for forces, speed in (((0.0,) * 4, 3.0), ((5.0,) * 4, 4.0)):  # rotors off: falls; full thrust: climbs
        sim = Simulation(SimConfig(envelope=FlightEnvelope(max_speed_m_s=speed)))
        while sim.outcome is Outcome.RUNNING:
            sim.submit(sim.stamp_ns, forces)
            sim.advance()
        assert sim.outcome is Outcome.VEHICLE_LOST and f"beyond the envelope's {speed:g} m/s" in sim.lost_reason
        assert np.linalg.norm(sim.plant.state[9:12]) > speed > np.linalg.norm(sim.sample().true_state[9:12]) - 0.5


@pytest.mark.parametrize("kwargs", [{"max_tilt_deg": 0.0}, {"max_tilt_deg": 90.0}, {"max_speed_m_s": 0.0}, {"max_speed_m_s": math.inf}])
def test_a_bad_envelope_is_refused(kwargs):
    with pytest.raises(ParameterError, match="FlightEnvelope"):
        FlightEnvelope(**kwargs)


def test_sensor_delay_in_whole_periods():
    sim = Simulation(SimConfig(noise=NoiseSpec.noiseless(), sensor_delay_s=0.008, initial_state=(0.0,) * 9 + (1.0, 0.0, 0.0)))
    readings = []
    for _ in range(4):
        readings.append(sim.sample())
        sim.submit(sim.stamp_ns, [H] * 4)
        sim.advance()
    vx_true = [s.true_state[9] for s in readings]
    vx_meas = [s.measured[9] for s in readings]
    assert vx_meas[2:] == vx_true[:2] and vx_meas[0] == vx_meas[1] == 1.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(control_rate_hz=300), "whole number of nanoseconds"),
        (dict(physics_rate_hz=500), ">= 1000 Hz"),
        (dict(sensor_delay_s=0.005), "whole number of control periods"),
        (dict(duration_s=0.0), "duration_s"),
        (dict(initial_state=(0.0,) * 11), "12 finite values"),
        (dict(initial_command=(1.0, -1.0, 1.0, 1.0)), "negative"),
        (dict(seed=-3), "seed"),
    ],
)
def test_bad_configs_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        SimConfig(**kwargs)


def test_samples_are_reproducible_from_the_seed():
    def readings(seed):
        sim = Simulation(SimConfig(seed=seed))
        out = []
        for _ in range(20):
            out.append(sim.sample().measured)
            sim.submit(sim.stamp_ns, [H] * 4)
            sim.advance()
        return np.array(out)

    np.testing.assert_array_equal(readings(1), readings(1))
    assert not np.array_equal(readings(1), readings(2))
    assert math.isclose(readings(1)[:, 9].std(), 1e-2, rel_tol=0.6)
