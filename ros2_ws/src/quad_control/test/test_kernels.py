"""The controllers' compiled per-sample arithmetic is their numpy form bit for bit, over long random sequences and whole flights."""

import math

import numpy as np
import pytest

from quad_control import kernels
from quad_control.configuration import build_controller_pipeline, controller_config_from_parameters
from quad_control.gains.catalogue import designs_by_motor, load_design
from quad_control.gains.design import StateSpace
from quad_control.inner_loop import FAULTY, HEALTHY, InnerLoop, InnerLoopOptions, opposite
from quad_control.min_switching import MinSwitchingInnerLoop, MinSwitchingOptions
from quad_control.outer_loop import AttitudeSetpoint, VelocityLoop
from quad_control.switched_controller import SwitchedController
from quad_sim.faults import FaultKind, FaultSchedule, IntermittentSchedule, LossOfControl, LossOfMotor
from quad_sim.params import VehicleParams
from quad_sim.simulation import Outcome, SimConfig, Simulation

P = VehicleParams()


def test_the_kernels_are_on():
    assert kernels.ENABLED


@pytest.mark.parametrize("name", ["ch6_ilom_inner", "ch6_iloc_inner", "ch6_ilom_inner_m2"])
@pytest.mark.parametrize("reinitialise", [True, False])
def test_switched_controller(name, reinitialise):
    controllers = dict(load_design(name, P).discrete_controllers)
    compiled, readable = SwitchedController(controllers, "healthy", reinitialise), SwitchedController(controllers, "healthy", reinitialise)
    readable._compiled = None
    assert compiled._compiled is not None
    rng = np.random.default_rng(3)
    for k in range(5000):
        e = tuple((rng.normal(0.0, 0.3, 3) * 10.0 ** rng.integers(-3, 2)).tolist())
        if k % 61 == 0:
            mode = "faulty" if compiled.mode == "healthy" else "healthy"
            compiled.switch(mode, e)
            readable.switch(mode, e)
        assert compiled.step(e).tobytes() == readable.step(e).tobytes(), k
        assert compiled.state.tobytes() == readable.state.tobytes(), k


def test_a_controller_numpy_multiplies_without_blas_runs_its_numpy_form():
    one = StateSpace(np.array([[0.5]]), np.ones((1, 3)), np.ones((4, 1)), np.ones((4, 3)), dt=0.004)  # order 1: no dgemv
    ctl = SwitchedController({"healthy": one, "faulty": one}, "healthy")
    assert ctl._compiled is None
    np.testing.assert_array_equal(ctl.step((1.0, 2.0, 3.0)), [6.0] * 4)


def test_read_only_inputs_are_accepted():
    controllers = dict(load_design("ch6_ilom_inner", P).discrete_controllers)
    compiled, readable = SwitchedController(controllers, "healthy"), SwitchedController(controllers, "healthy")
    readable._compiled = None
    pi = load_design("ch6_outer_pi", P).discrete_controllers["healthy"]
    outer, outer_readable = VelocityLoop(pi, P), VelocityLoop(pi, P)
    outer_readable._compiled = None
    e = np.array([0.01, -0.02, 0.03])
    e.setflags(write=False)  # e.g. a view of a message buffer
    assert compiled.step(e).tobytes() == readable.step(e).tobytes()
    assert outer.step(e, e, 0.1) == outer_readable.step(e, e, 0.1)


def test_a_fortran_ordered_controller_runs_its_numpy_form():
    # The kernels are compiled for C-ordered matrices; numpy multiplies a Fortran-ordered one with other dgemv arguments.
    rng = np.random.default_rng(1)
    a, b, c, d = (np.asfortranarray(rng.normal(0.0, 0.3, shape)) for shape in ((3, 3), (3, 3), (4, 3), (4, 3)))
    ss = StateSpace(a, b, c, d, dt=0.004)
    assert not ss.a.flags.c_contiguous
    ctl = SwitchedController({"healthy": ss, "faulty": ss}, "healthy")
    assert ctl._compiled is None and kernels.calls_for(ss.a) is None
    x = np.zeros(3)
    for _ in range(20):
        e = rng.normal(0.0, 1.0, 3)
        u = ss.c @ x + ss.d @ e
        x = ss.a @ x + ss.b @ e
        assert ctl.step(e).tobytes() == u.tobytes()


def test_velocity_loop():
    pi = load_design("ch6_outer_pi", P).discrete_controllers["healthy"]
    compiled, readable = VelocityLoop(pi, P), VelocityLoop(pi, P)
    readable._compiled = None
    assert compiled._compiled is not None
    rng = np.random.default_rng(5)
    saturated = 0
    for k in range(10000):
        scale = 10.0 ** rng.integers(-3, 2)  # from tiny errors to ones that saturate tilt and lift
        v_ref = tuple((rng.normal(0.0, 1.0, 3) * scale).tolist())
        v_measured = rng.normal(0.0, 1.0, 12)[9:12] * scale
        psi = rng.uniform(-4.0, 4.0)
        a, b = compiled.step(v_ref, v_measured, psi), readable.step(v_ref, v_measured, psi)
        assert a == b, k
        assert compiled.state.tobytes() == readable.state.tobytes(), k
        saturated += a.saturated
        if k % 500 == 499:
            compiled.state, readable.state = np.zeros(3), np.zeros(3)
    assert 500 < saturated < 9500  # both branches ran


def test_velocity_loop_refuses_a_non_finite_error_as_the_numpy_form_does():
    pi = load_design("ch6_outer_pi", P).discrete_controllers["healthy"]
    compiled, readable = VelocityLoop(pi, P), VelocityLoop(pi, P)
    readable._compiled = None
    for loop in (compiled, readable):
        with pytest.raises(ValueError, match="must be > 0"):
            loop.step((0.0, 0.0, math.nan), (0.0, 0.0, 0.0), 0.0)
        assert loop.state.tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    "name, rule",
    [
        ("ch7_switched_hinf_min", None),
        ("ch7_switched_hinf_relaxed", None),
        ("ch7_switched_hinf_relaxed", "min"),
        ("ch7_switched_h2_relaxed_m1", None),
        ("ch7_robust_h2_constant", None),
    ],
)
def test_min_switching(name, rule):
    design = load_design(name, P)
    options = MinSwitchingOptions(rule=rule)
    compiled, readable = MinSwitchingInnerLoop(design, P, options), MinSwitchingInnerLoop(design, P, options)
    readable._compiled = None
    assert compiled._compiled is not None
    rng = np.random.default_rng(9)
    for k in range(3000):
        setpoint = AttitudeSetpoint(*rng.normal(0.0, 0.2, 2).tolist(), float(rng.uniform(4.0, 14.0)), (0.0, 0.0, 0.0), False)
        measured = rng.normal(0.0, 0.3, 12)
        measured[2] = rng.uniform(-4.0, 4.0)
        assert compiled.step(setpoint, measured) == readable.step(setpoint, measured), k
        assert compiled.integrals.tobytes() == readable.integrals.tobytes(), k
    assert compiled.switches == readable.switches
    if design.modes != ("healthy",) and rule != "constant" and "constant" not in name:
        assert compiled.switches > 0  # the rule chose both gains


# --- the chapter-6 inner loop (kernels.inner_step) ---------------------------------------------------------------


def command_bits(command):
    """An InnerCommand as bytes: every float bit for bit (-0.0 and NaN included), then the mode, count and motor."""
    floats = np.array([*command.forces, *command.reference, *command.error, *command.deviation], dtype=float)
    return floats.tobytes(), command.mode, command.saturated, type(command.saturated), command.motor


def random_faulty_inputs(rng, loop):
    """A faulty sample's (motor, delivered, held): every kind of estimate the flight controller gives, and some it never does."""
    motor = int(rng.choice(loop.motors))
    pair = (motor, opposite(motor))
    delivered = held = None
    kind = rng.integers(5)
    if kind >= 1:  # one or both motors of the pair estimated: within limits, negative, above what the thrust allows, NaN
        forces = rng.choice([rng.uniform(-0.5, 6.0), 0.0, -0.0, 20.0, np.nan], size=2, p=[0.85, 0.05, 0.03, 0.05, 0.02])
        delivered = {m: float(f) for m, f in zip(pair[: 1 + (kind >= 3)], forces)}
    if kind >= 2:
        held = {m: float(rng.uniform(-1.0, 7.0)) for m in pair[: 1 + (kind == 4)]}
    return motor, delivered, held


INNER_CASES = {
    "ilom": ("ch6_ilom_inner", InnerLoopOptions()),
    "ilom_no_reinit": ("ch6_ilom_inner", InnerLoopOptions(reinitialise=False)),
    "ilom_uncompensated_step_r_ref": ("ch6_ilom_inner", InnerLoopOptions(rotor_lag_compensation_s=None, yaw_rate_reference_time_constant_s=None)),
    "ilom_every_motor": ("every ch6_ilom_inner", InnerLoopOptions()),
    "iloc": ("ch6_iloc_inner", InnerLoopOptions(heading=0.3)),
    "iloc_every_motor_uncompensated": ("every ch6_iloc_inner", InnerLoopOptions(rotor_lag_compensation_s=None)),
}


def inner_design(name):
    return designs_by_motor(name.split()[1], P) if name.startswith("every ") else load_design(name, P)


@pytest.mark.parametrize("case", list(INNER_CASES))
def test_inner_loop(case):
    name, options = INNER_CASES[case]
    design = inner_design(name)
    compiled, readable = InnerLoop(design, P, options), InnerLoop(design, P, options)
    readable._kernel = None
    assert compiled._kernel is not None
    rng = np.random.default_rng(11)
    mode, faulty_samples, switches = HEALTHY, 0, 0
    for k in range(6000):
        if rng.random() < 0.03:
            mode = FAULTY if mode == HEALTHY else HEALTHY
        motor, delivered, held = random_faulty_inputs(rng, compiled) if mode == FAULTY else (None, None, None)
        if mode == FAULTY and rng.random() < 0.05:
            motor = None  # the motor flown last
        scale = 10.0 ** rng.integers(-3, 1)  # from tiny errors to ones that saturate every rotor
        thrust = float(rng.choice([rng.uniform(4.0, 18.0), rng.uniform(0.0, 1.0)], p=[0.9, 0.1]))
        setpoint = AttitudeSetpoint(*(rng.normal(0.0, 0.3, 2) * scale).tolist(), thrust, tuple(rng.normal(0.0, 2.0, 3).tolist()), False)
        measured = rng.normal(0.0, 1.0, 12) * scale
        measured[2] = rng.uniform(-7.0, 7.0)  # any heading, across the wrap
        a = compiled.step(setpoint, measured, mode, motor, delivered, held)
        b = readable.step(setpoint, measured, mode, motor, delivered, held)
        assert command_bits(a) == command_bits(b), k
        assert compiled.controller.state.tobytes() == readable.controller.state.tobytes(), k
        assert (compiled.controller.mode, compiled.controller.switches, compiled.faulty_motor) == (
            readable.controller.mode,
            readable.controller.switches,
            readable.faulty_motor,
        ), k
        assert np.array([compiled._r_ref]).tobytes() == np.array([readable._r_ref]).tobytes(), k
        assert np.array(compiled.delivered_estimate or []).tobytes() == np.array(readable.delivered_estimate or []).tobytes(), k
        faulty_samples += mode == FAULTY
        switches = compiled.controller.switches
    assert 1000 < faulty_samples < 5000 and switches > 50  # both modes flew, through many re-initialisations


def test_inner_loop_with_controllers_of_different_orders_runs_its_readable_form():
    # Re-initialised across orders, the state changes size: the kernel (which switches in place) is not used.
    healthy, faulty = (load_design(n, P).discrete_controllers["healthy"] for n in ("ch6_ilom_inner", "ch6_iloc_inner"))
    ctl = SwitchedController({"healthy": healthy, "faulty": faulty}, "healthy")
    assert ctl._compiled is not None and ctl.kernel_pack is None
    ctl.switch("faulty", (0.1, 0.2, 0.3))
    assert ctl.state.shape == (faulty.order,)


def test_the_kernel_pack_holds_each_matrix_as_numpy_multiplies_it():
    loop = InnerLoop(designs_by_motor("ch6_ilom_inner", P), P)
    pack, calls, index = loop.controller.kernel_pack
    assert not pack.flags.writeable and not calls.flags.writeable
    for mode, k in index.items():
        c = loop.controller.controllers[mode]
        for j, matrix in enumerate((c.a, c.b, c.c, c.d, loop.controller._pinv[mode])):
            order, rows, cols, lda, offset = calls[k, j].tolist()
            assert offset % 8 == 0 and (order, rows, cols, lda) == tuple(kernels.calls_for(matrix)[0].tolist())
            assert pack[offset : offset + matrix.size].reshape(matrix.shape).tobytes() == matrix.tobytes()


# --- whole closed-loop flights --------------------------------------------------------------------------------------


def fly_closed_loop(values, faults, duration_s, *, kernels_on):
    """Fly the controller pipeline of `values` on the plant, its decisions the true faulty motors of each sample.

    The residuals are what each motor delivered minus its command two samples back (the detector's
    convention), so the faulty motors' estimates, held commands and trims run as in a flight.
    Returns every answer's forces and state, and the verdicts.
    """
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(kernels, "ENABLED", kernels_on)
        pipeline = build_controller_pipeline(controller_config_from_parameters(values))
    assert (pipeline.controller.inner._kernel is not None) is kernels_on
    sim = Simulation(SimConfig(faults=FaultSchedule(faults), seed=4, duration_s=duration_s))
    forces_out, states, sent = [], [], []
    while True:
        sample = sim.sample()
        answers = pipeline.add_sensor(sample.stamp_ns, sample.measured)
        faulty = tuple(m for m, s in enumerate(sample.fault_states, start=1) if s.kind is not FaultKind.HEALTHY)
        residuals = tuple((sample.rotor_forces - np.asarray(sent[-2])).tolist()) if len(sent) >= 2 else None
        answers += pipeline.add_decision(sample.stamp_ns, faulty, residuals)
        (answer,) = answers
        forces_out.append(answer.output.forces)
        states.append(answer.output.state)
        sent.append(answer.output.forces)
        if sim.finished:
            break
        sim.submit(sample.stamp_ns, answer.output.forces)
        if sim.advance() is Outcome.VEHICLE_LOST:
            break
    core = pipeline.controller
    return np.array(forces_out), np.array(states), [v.describe() for v in core.verdicts], core.switches


MANOEUVRE = "[[0, 0, 0, 0], [0.5, 0.3, -0.2, 0.5], [2.8, -0.4, 0.0, -0.3]]"  # tracking in x, y and z through the faults
ILOM_PROBED = {"inner_design": "ch6_ilom_inner", "lost_motor_probe_n": 1.15, "reference": MANOEUVRE}
FLIGHTS = {
    "ilom_intermittent_m3": (ILOM_PROBED, (LossOfMotor(3, IntermittentSchedule.from_pairs([(1.0, 2.5), (3.2, 4.0)])),)),
    "ilom_m1_then_m2_no_reinit": (
        {**ILOM_PROBED, "reinitialise": False},
        (LossOfMotor(1, IntermittentSchedule.from_pairs([(0.8, 2.0)])), LossOfMotor(2, IntermittentSchedule.from_pairs([(2.6, 4.0)]))),
    ),
    "iloc_stuck_m2": (
        {"inner_design": "ch6_iloc_inner", "reference": MANOEUVRE},
        (LossOfControl(2, 1.6, IntermittentSchedule.from_pairs([(1.0, 2.2), (3.0, 4.5)])),),
    ),
    "adjacent_motors_lost": (ILOM_PROBED, (LossOfMotor(3, IntermittentSchedule.always(1.0)), LossOfMotor(4, IntermittentSchedule.always(1.5)))),
}


@pytest.mark.parametrize("flight", list(FLIGHTS))
def test_closed_loop_flights_are_the_readable_code_s_bit_for_bit(flight):
    values, faults = FLIGHTS[flight]
    forces, states, verdicts, switches = fly_closed_loop(values, faults, 5.0, kernels_on=True)
    reference = fly_closed_loop(values, faults, 5.0, kernels_on=False)
    assert forces.shape == reference[0].shape and forces.tobytes() == reference[0].tobytes()
    assert states.tobytes() == reference[1].tobytes()
    assert (verdicts, switches) == reference[2:]
    assert switches >= 1 and len(forces) > 250  # the faults were flown (adjacent motors lose the vehicle at ~2 s)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_held_command_for_no_motor_is_refused_by_both_forms(compiled):
    loop = InnerLoop(load_design("ch6_ilom_inner", P), P)
    if not compiled:
        loop._kernel = None
    setpoint = AttitudeSetpoint(0.0, 0.0, 9.0, (0.0, 0.0, 0.0), False)
    with pytest.raises(ValueError, match=r"held commands for motors \[0, 3\]"):
        loop.step(setpoint, np.zeros(12), FAULTY, 3, None, {3: 1.0, 0: 1.0})
    assert loop.controller.state.tolist() == [0.0] * loop.controller.state.size and loop.controller.switches == 0


@pytest.mark.parametrize("compiled", [True, False])
def test_an_infinite_heading_is_refused_by_both_forms_as_math_remainder_does(compiled):
    loop = InnerLoop(load_design("ch6_iloc_inner", P), P)
    if not compiled:
        loop._kernel = None
    measured = np.zeros(12)
    measured[2] = math.inf
    with pytest.raises(ValueError, match="math domain error"):
        loop.step(AttitudeSetpoint(0.0, 0.0, 9.0, (0.0, 0.0, 0.0), False), measured, HEALTHY)
    assert loop.controller.state.tolist() == [0.0] * loop.controller.state.size
    measured[2] = math.nan  # NaN passes through both as NaN
    a = loop.step(AttitudeSetpoint(0.0, 0.0, 9.0, (0.0, 0.0, 0.0), False), measured, HEALTHY)
    assert math.isnan(a.error[2])


def test_a_held_command_holds_its_sample_only_even_after_a_refusal():
    compiled, readable = InnerLoop(load_design("ch6_iloc_inner", P), P), InnerLoop(load_design("ch6_iloc_inner", P), P)
    readable._kernel = None
    measured = np.zeros(12)
    for loop in (compiled, readable):  # a negative thrust with nothing delivered: the trim divides by zero
        with pytest.raises(ZeroDivisionError):
            loop.step(AttitudeSetpoint(0.0, 0.0, -1.0, (0.0, 0.0, 0.0), False), measured, FAULTY, 3, {3: 0.0}, {3: 4.0})
    setpoint = AttitudeSetpoint(0.0, 0.0, 9.0, (0.0, 0.0, 0.0), False)
    for held in (None, {3: 4.0}, None):
        a, b = (loop.step(setpoint, measured, FAULTY, 3, None, held) for loop in (compiled, readable))
        assert command_bits(a) == command_bits(b)
        assert (a.forces[2] == 4.0) is (held is not None)
