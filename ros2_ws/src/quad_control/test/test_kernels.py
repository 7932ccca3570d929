"""The controllers' compiled per-sample arithmetic is their numpy form bit for bit, over long random sequences."""

import math

import numpy as np
import pytest

from quad_control import kernels
from quad_control.gains.catalogue import load_design
from quad_control.gains.design import StateSpace
from quad_control.min_switching import MinSwitchingInnerLoop, MinSwitchingOptions
from quad_control.outer_loop import AttitudeSetpoint, VelocityLoop
from quad_control.switched_controller import SwitchedController
from quad_sim.params import VehicleParams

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
