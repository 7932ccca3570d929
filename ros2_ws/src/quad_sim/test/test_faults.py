"""Fault profiles, schedules and their effect on the plant."""

import math

import numpy as np
import pytest

from quad_sim import (
    EffectivenessProfile,
    FaultKind,
    FaultSchedule,
    IntermittentSchedule,
    LossOfControl,
    LossOfEffectiveness,
    LossOfMotor,
    ParameterError,
    Plant,
    VehicleParams,
)

# The seed's ILOM schedule for motor 3 (Fig. 6.19).
ILOM = [[20, 39], [45, 60], [75, 85], [92, 104], [107, 110], [114, 120]]


def test_effectiveness_constant_steps_ramp_and_points():
    assert EffectivenessProfile.constant(0.5).value(123.0) == 0.5
    steps = EffectivenessProfile.steps(1.0, [(5.0, 0.5), (10.0, 0.8)])
    assert [steps.value(t) for t in (0.0, 4.999, 5.0, 9.0, 10.0, 50.0)] == [1.0, 1.0, 0.5, 0.5, 0.8, 0.8]
    ramp = EffectivenessProfile.ramp(2.0, 4.0, 1.0, 0.5)
    assert [ramp.value(t) for t in (0.0, 2.0, 3.0, 4.0, 9.0)] == pytest.approx([1.0, 1.0, 0.75, 0.5, 0.5])
    pts = EffectivenessProfile.piecewise_linear([(0, 1), (10, 0.5), (20, 0.5), (20, 1.0)])
    assert [pts.value(t) for t in (5.0, 15.0, 19.99, 20.0)] == pytest.approx([0.75, 0.5, 0.5, 1.0])
    assert EffectivenessProfile.steps(1.0, [(0.0, 0.3)]).value(0.0) == 0.3


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(times=(0.0,), values=(1.2,)), "outside"),
        (dict(times=(1.0, 0.5), values=(1.0, 1.0)), "non-decreasing"),
        (dict(times=(1.0, 1.0, 1.0), values=(1.0, 0.5, 0.2)), "more than twice"),
        (dict(times=(), values=()), "equally many"),
    ],
)
def test_bad_profiles_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        EffectivenessProfile(**kwargs)


def test_intermittent_schedule_is_closed_open():
    sched = IntermittentSchedule.from_pairs(ILOM)
    assert not sched.active(19.999) and sched.active(20.0) and sched.active(38.9) and not sched.active(39.0)
    assert sched.active(119.0) and not sched.active(120.0)
    assert sched.onsets() == (20, 45, 75, 92, 107, 114)
    with pytest.raises(ParameterError, match="overlaps"):
        IntermittentSchedule.from_pairs([[0, 10], [5, 12]])
    with pytest.raises(ParameterError, match="end must be after start"):
        IntermittentSchedule.from_pairs([[5, 5]])


def test_random_schedule_is_seeded_and_respects_min_dwell():
    def make(seed: int) -> IntermittentSchedule:
        return IntermittentSchedule.random(np.random.default_rng(seed), 0.0, 200.0, mean_on=4.0, mean_off=6.0, min_dwell=1.5)

    a, b, c = make(7), make(7), make(8)
    assert a == b and a != c
    edges = [0.0] + [e for iv in a.intervals for e in (iv.start, iv.end)]
    durations = np.diff(edges)
    assert len(a.intervals) > 10
    assert np.all(durations[:-1] >= 1.5 - 1e-12)  # the last one may be cut by the window
    with pytest.raises(ParameterError, match="numpy.random.Generator"):
        IntermittentSchedule.random(7, 0, 10, 2, 2, 1)


def test_fault_precedence_and_states():
    faults = FaultSchedule(
        (
            LossOfEffectiveness(3, EffectivenessProfile.constant(0.6)),
            LossOfControl(3, 1.0, IntermittentSchedule.from_pairs([[5, 10]])),
            LossOfMotor(3, IntermittentSchedule.from_pairs([[8, 9]])),
        )
    )
    kinds = [faults.motor_state(3, t).kind for t in (1.0, 6.0, 8.5)]
    assert kinds == [FaultKind.LOSS_OF_EFFECTIVENESS, FaultKind.LOSS_OF_CONTROL, FaultKind.LOSS_OF_MOTOR]
    assert faults.motor_state(3, 6.0).stuck_force == 1.0
    assert all(s.kind is FaultKind.HEALTHY for s in faults.states(6.0)[:2])
    for t in (0.0, 5.0, 6.0, 8.0, 8.5, 9.0, 12.0):
        assert faults.states(t) == tuple(faults.motor_state(m, t) for m in (1, 2, 3, 4))
    assert faults.onsets() == ((3, 5.0), (3, 8.0))
    with pytest.raises(ParameterError, match="more than one loss-of-effectiveness"):
        FaultSchedule((LossOfEffectiveness(1, EffectivenessProfile.constant(0.5)),) * 2)
    with pytest.raises(ParameterError, match="motor 5 must be an integer 1..4"):
        LossOfMotor(5, IntermittentSchedule.always())


def test_faults_act_on_the_force_demand_through_the_speed_lag():
    # Each fault sets the motor's force demand u_eff, hence its desired speed sqrt(u_eff);
    # the speed s lags it with tau and the delivered force is s^2 (dynamics module docstring).
    p = VehicleParams()
    h = p.hover_force
    faults = FaultSchedule(
        (
            LossOfEffectiveness(1, EffectivenessProfile.constant(0.5)),
            LossOfControl(2, 0.3, IntermittentSchedule.always()),
            LossOfMotor(3, IntermittentSchedule.always(start=0.1)),
        )
    )
    plant = Plant(faults=faults)
    for _ in range(50):
        plant.step([h] * 4, 0.004)  # 0.2 s = one rotor time constant
    decay = math.exp(-1.0)

    def lagged(target):  # the force after one tau, from hover towards `target` [N]
        return (math.sqrt(target) + (math.sqrt(h) - math.sqrt(target)) * decay) ** 2

    f = plant.rotor_forces
    assert f[0] == pytest.approx(lagged(0.5 * h), rel=1e-9)  # half the force demand (7.2: 50 % of the action)
    assert f[1] == pytest.approx(lagged(0.3), rel=1e-9)  # driven to the stuck force
    assert f[2] == pytest.approx(h * math.exp(-2.0 * 0.1 / p.rotor_time_constant), rel=1e-9)  # off from 0.1 s: e^(-2t/tau)
    assert f[3] == pytest.approx(h, rel=1e-12)
    for _ in range(1500):  # 30 tau; the body tumbles under these forces: keep it level, the rotors do not depend on it
        plant.step([h] * 4, 0.004)
        plant.reset(rotor_forces=plant.rotor_forces, time=plant.time)
    np.testing.assert_allclose(plant.rotor_forces, [0.5 * h, 0.3, 0.0, h], rtol=1e-9, atol=1e-9)  # the steady states


def test_faults_changing_inside_a_control_period_act_from_their_sub_step():
    # A 4 ms step integrates 4 sub-steps; a fault that starts, ramps or ends between them
    # must act from its own sub-step, as if the period were flown in 1 ms steps.
    faults = FaultSchedule(
        (
            LossOfEffectiveness(1, EffectivenessProfile.ramp(0.0015, 0.0065, 1.0, 0.4)),
            LossOfMotor(2, IntermittentSchedule.from_pairs([[0.002, 0.007]])),
            LossOfControl(4, 0.2, IntermittentSchedule.from_pairs([[0.003, 0.005]])),
        )
    )
    coarse, fine = Plant(faults=faults), Plant(faults=faults)
    commands = [1.0, 1.4, 0.9, 1.2]
    for k in range(3):
        coarse.time = fine.time = k * 0.004
        coarse.step(commands, 0.004)
        for i in range(4):
            fine.time = k * 0.004 + i * 0.001
            fine.step(commands, 0.001)
    np.testing.assert_allclose(coarse.rotor_forces, fine.rotor_forces, rtol=0, atol=1e-15)
    np.testing.assert_allclose(coarse.state, fine.state, rtol=0, atol=1e-15)


def test_steady_until_bounds_where_the_motor_states_stay_the_same():
    # The plant integrates every sub-step before steady_until(t) with the states at t.
    faults = FaultSchedule(
        (
            LossOfEffectiveness(1, EffectivenessProfile.piecewise_linear([[1.0, 1.0], [1.0, 0.7], [2.0, 0.7], [3.0, 0.4]])),
            LossOfMotor(3, IntermittentSchedule.from_pairs(ILOM)),
            LossOfControl(4, 0.2, IntermittentSchedule.from_pairs([[0.5, 0.75]])),
        )
    )
    assert faults.steady_until(0.1) == 0.5 and faults.steady_until(0.5) == 0.75
    assert faults.steady_until(0.8) == 1.0 and faults.steady_until(1.5) == 2.0
    assert faults.steady_until(2.5) == 2.5  # on the ramp: no promise beyond now
    assert faults.steady_until(3.0) == 20.0 and faults.steady_until(39.0) == 45.0
    assert faults.steady_until(120.0) == math.inf and FaultSchedule().steady_until(0.0) == math.inf
    rng = np.random.default_rng(4)
    for t in np.r_[rng.uniform(0.0, 125.0, 300), [0.5, 0.75, 1.0, 2.0, 3.0, 20.0, 39.0]]:
        until = min(faults.steady_until(t), 130.0)
        for s in np.r_[t, rng.uniform(t, until, 5), np.nextafter(until, -math.inf)]:
            if t <= s < until:
                assert faults.states(s) == faults.states(t), (t, s, until)


def test_plant_steps_are_the_sub_step_by_sub_step_integration_even_when_time_goes_back():
    # Plant.step integrates the sub-steps between fault changes in one call and reuses the
    # motor states while they hold; the reference evaluates the faults at every sub-step.
    from quad_sim.dynamics import effective_inputs, make_full_derivative, rk4_step, validate_rotor_command
    from quad_sim.kinematics import wrap_angle

    p = VehicleParams()
    derivative = make_full_derivative(p)
    rng = np.random.default_rng(11)
    faults = FaultSchedule(
        (
            LossOfEffectiveness(1, EffectivenessProfile.piecewise_linear([[0.0, 1.0], [0.0105, 1.0], [0.0185, 0.6], [0.03, 0.6], [0.03, 0.3]])),
            LossOfMotor(2, IntermittentSchedule.from_pairs([[0.002, 0.007], [0.012, 0.0121], [0.024, 0.05]])),
            LossOfControl(4, 0.2, IntermittentSchedule.from_pairs([[0.003, 0.016]])),
        )
    )
    plant = Plant(p, faults)
    x = list(plant.full_state)
    for k, dt in enumerate([0.004, 0.003, 0.0025, 0.001, 0.0041] * 3):
        if k == 7:  # back in time: the states held for a later span must not be reused
            plant.time = 0.001
        t0 = plant.time
        commands = (p.hover_force * rng.uniform(0.8, 1.2, 4)).tolist()
        plant.step(commands, dt)
        n = math.ceil(dt / 1e-3 - 1e-9)
        u = validate_rotor_command(commands)
        for i in range(n):
            x = rk4_step(derivative, x, effective_inputs(u, faults.states(t0 + i * (dt / n)), p), dt / n)
        x[2] = wrap_angle(x[2])
        assert list(plant.full_state) == x, (k, t0, dt)


def test_fault_config_parsing_and_errors():
    config = [
        {"type": "loss_of_motor", "motor": 3, "intervals": ILOM},
        {"type": "loss_of_control", "motor": 3, "force": 1.15, "intervals": [[125, float("inf")]]},  # after the ILOM intervals: one on/off fault at a time
        {"type": "loss_of_effectiveness", "motor": 2, "profile": {"points": [[0, 1], [10, 0.5]]}},
        {"type": "loss_of_effectiveness", "motor": 1, "profile": {"ramp": {"t_start": 1, "t_end": 2, "k_start": 1, "k_end": 0}}},
        {"type": "loss_of_effectiveness", "motor": 4, "profile": {"steps": {"initial": 1, "steps": [[3, 0.2]]}}},
        {"type": "loss_of_motor", "motor": 1, "random": {"seed": 3, "start": 0, "end": 50, "mean_on": 3, "mean_off": 5, "min_dwell": 1}},
    ]
    faults = FaultSchedule.from_config(config)
    assert len(faults.faults) == 6
    assert faults.motor_state(2, 5.0).effectiveness == pytest.approx(0.75)
    assert FaultSchedule.from_config(None).is_empty
    bad = [
        ([{"type": "loss_of_thrust", "motor": 1}], r"faults\[0\]: unknown fault type 'loss_of_thrust'"),
        ([{"type": "loss_of_motor", "motor": 0, "intervals": []}], r"faults\[0\]: LossOfMotor: motor 0"),
        ([config[0], {"type": "loss_of_motor", "motor": 2}], r"faults\[1\]: expected exactly one of 'intervals' or 'random'"),
        ([{"type": "loss_of_control", "motor": 2, "intervals": []}], r"faults\[0\]: missing key 'force'"),
        ([{"type": "loss_of_effectiveness", "motor": 2, "profile": {"cubic": 1}}], r"unknown form 'cubic'"),
        ([{"type": "loss_of_motor", "motor": 2, "intervals": [], "colour": "red"}], r"unknown key\(s\) \['colour'\]"),
        ({"type": "loss_of_motor"}, "expected a list of faults"),
    ]
    for entries, match in bad:
        with pytest.raises(ParameterError, match=match):
            FaultSchedule.from_config(entries)
