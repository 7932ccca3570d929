"""Chapter-6 inner loop (seed 6.6) without flying it: why ILOM needs the rotor-lag compensation, and the loop's parts.

A linear test first shows *why* ILOM needs the rotor-lag compensation (the spinning
loop linearised in the yaw-rotating frame); the rest checks the compensator, the
trims, the yaw references and the refusals. The seed's flights themselves (ILOC,
ILOM, each compensation needed) fly through the graph's cores in
quad_bringup/test/test_flight_ch6.py.
"""

import math

import numpy as np
import pytest

from quad_control.gains.catalogue import GAINS_DIR
from quad_control.gains.gainfile import load_gain_file
from quad_control.gains.models import ilom_rotational
from quad_control.inner_loop import InnerLoop, InnerLoopOptions, Problem, RotorLagCompensator
from quad_control.outer_loop import AttitudeSetpoint
from quad_sim.params import VehicleParams

P = VehicleParams()
DT = 0.004


# --- why: the spinning loop, linearised in the yaw-rotating frame --------------------------


def outer_pi():
    pi = load_gain_file(GAINS_DIR / "ch6_outer_pi.yaml", P).controllers["healthy"]
    # x' = e, u = ki x + kp e on each axis alike (isotropic in x, y: the loop can be rotated)
    assert np.allclose(pi.a, 0.0) and np.allclose(pi.b, np.eye(3))
    assert np.allclose(pi.c, pi.c[0, 0] * np.eye(3)) and np.allclose(pi.d, pi.d[0, 0] * np.eye(3))
    return pi


def spinning_loop_matrix(rotor_time_constant):
    """Outer PI + ILOM faulty inner loop + rotor lag about the spinning trim (r = r_eq), continuous time.

    In a frame turning with psi the loop is time-invariant: world velocities and the
    outer integrators are rotated by -psi (which adds -r J to their dynamics), and the
    (6.21)-(6.22) inverse becomes phi_d = -u_y / (m g), theta_d = u_x / (m g); r_ref
    moves by -u_z d / k_r. State: [v (3), PI (3), plant (5), delivered forces (4), controller].
    """
    plant = ilom_rotational(P, 3)["faulty"]
    k = load_gain_file(GAINS_DIR / "ch6_ilom_inner.yaml", P).controllers["faulty"]
    pi = outer_pi()
    r = plant.a[0, 1]  # phi' = p + r theta at the trim: r = r_eq
    spin = r * np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    m, g, tau = P.mass, P.gravity, rotor_time_constant
    n = 15 + k.order
    v, xi, x, f, xk = slice(0, 3), slice(3, 6), slice(6, 11), slice(11, 15), slice(15, n)
    reference_of_u = np.array([[0.0, -1.0 / (m * g), 0.0], [1.0 / (m * g), 0.0, 0.0], [0.0, 0.0, -P.yaw_moment_coefficient / P.rotational_drag]])
    a = np.zeros((n, n))
    # error of the inner loop e = M (C_pi xi - D_pi v) - C x, as a row block over the whole state
    e = np.zeros((3, n))
    e[:, xi], e[:, v], e[:, x] = reference_of_u @ pi.c, -reference_of_u @ pi.d, -plant.c
    a[v, v] = -spin - P.translational_drag / m * np.eye(3)
    a[0, x], a[1, x], a[2, f] = g * plant.c[1], -g * plant.c[0], 1.0 / m  # g theta, -g phi, sum f / m
    a[xi, xi], a[xi, v] = -spin, -np.eye(3)
    a[x, x], a[x, f] = plant.a, plant.b
    a[f] = k.d @ e / tau
    a[f, f] -= np.eye(4) / tau
    a[f, xk] += k.c / tau
    a[xk] = k.b @ e
    a[xk, xk] += k.a
    return a


def test_rotor_lag_destabilises_the_spinning_loop_and_its_compensation_restores_it():
    pi = outer_pi()
    nominal = np.roots([P.mass, P.translational_drag + pi.d[0, 0], pi.c[0, 0]]).real.max()  # ideal inner loop
    uncompensated = np.linalg.eigvals(spinning_loop_matrix(P.rotor_time_constant)).real.max()
    compensated = np.linalg.eigvals(spinning_loop_matrix(InnerLoopOptions().rotor_lag_compensation_s)).real.max()
    assert uncompensated > 0.1  # +0.21: the seed's scheme on the plant's 0.2 s rotors diverges
    assert compensated < 0.9 * nominal  # -0.28 vs the outer PI's -0.29 on an ideal inner loop
    assert nominal == pytest.approx(-0.29, abs=0.01)


# --- the inner loop's parts ----------------------------------------------------------------


@pytest.fixture(scope="module")
def designs():
    return {p: load_gain_file(GAINS_DIR / f"ch6_{p}_inner.yaml", P) for p in ("iloc", "ilom")}


def hover_setpoint(u_z=0.0):
    return AttitudeSetpoint(0.0, 0.0, P.weight + u_z, (0.0, 0.0, u_z), False)


def test_lag_compensator_makes_the_rotor_follow_the_target_time_constant():
    tau_c = 0.05
    comp = RotorLagCompensator(P, tau_c, DT, [P.hover_force] * 4)
    decay = math.exp(-DT / P.rotor_time_constant)
    speed = math.sqrt(P.hover_force)
    for k in range(1, 101):
        u = comp.command([1.6] * 4)[0][0]  # (towards 2 N the first demand, (s + g (sqrt(2) - s))^2 = 5.8 N, would be clipped)
        speed = math.sqrt(u) + (speed - math.sqrt(u)) * decay  # the plant's rotor speed, exactly, under zero-order hold
        target = math.sqrt(1.6) - (math.sqrt(1.6) - math.sqrt(P.hover_force)) * math.exp(-k * DT / tau_c)
        assert speed == pytest.approx(target, abs=1e-12)  # the speed lags with tau_c instead of tau ...
        assert comp.estimate[0] == pytest.approx(speed**2, abs=1e-12)  # ... and the estimate is the delivered force s^2
    identity = RotorLagCompensator(P, P.rotor_time_constant, DT, [1.0] * 4)
    assert identity.command([1.5, 0.2, 7.0, -1.0]) == (pytest.approx([1.5, 0.2, 5.0, 0.0]), 2)  # two demands clipped


def test_lag_compensator_stays_in_the_rotor_limits_without_winding_up():
    comp = RotorLagCompensator(P, 0.05, DT, [P.hover_force] * 4)
    for _ in range(500):
        assert comp.command([10.0, 10.0, -3.0, P.hover_force])[0] == pytest.approx([5.0, 5.0, 0.0, P.hover_force])
    assert comp.estimate[:3] == pytest.approx([5.0, 5.0, 0.0], abs=1e-3)  # tracks what was really sent
    assert comp.command([P.hover_force] * 4)[0][0] == 0.0  # comes straight back down: nothing wound up
    with pytest.raises(ValueError, match="target time constant"):
        RotorLagCompensator(P, 0.5, DT, [0.0] * 4)


def test_ilom_trim_and_yaw_rate_reference(designs):
    tc = 0.25
    inner = InnerLoop(designs["ilom"], P, InnerLoopOptions(yaw_rate_reference_time_constant_s=tc))
    assert inner.problem is Problem.ILOM and inner.faulty_motor == 3
    assert inner.trim("faulty", 4.0) == (0.0, 2.0, 0.0, 2.0)  # the spinning trim: M1 opposite the lost M3 off
    assert inner.trim("healthy", 4.0) == (1.0, 1.0, 1.0, 1.0)
    r_eq = P.lost_motor_yaw_rate
    command = inner.step(hover_setpoint(), np.zeros(12), "faulty")
    assert command.reference[2] == pytest.approx(r_eq * (1.0 - math.exp(-DT / tc)))
    for _ in range(1000):
        command = inner.step(hover_setpoint(-0.5), np.zeros(12), "faulty")
    assert command.reference[2] == pytest.approx(-(P.weight - 0.5) * P.yaw_moment_coefficient / P.rotational_drag)
    assert command.error[2] == command.reference[2]
    assert inner.controller.switches == 1 and command.mode == "faulty"
    assert all(P.min_rotor_force <= f <= P.max_rotor_force for f in command.forces)
    step = InnerLoop(designs["ilom"], P, InnerLoopOptions(yaw_rate_reference_time_constant_s=None))
    assert step.step(hover_setpoint(), np.zeros(12), "faulty").reference[2] == pytest.approx(r_eq)  # the seed's step


def test_iloc_yaw_reference_switches_to_the_measured_heading(designs):
    inner = InnerLoop(designs["iloc"], P, InnerLoopOptions(heading=-3.0))
    assert inner.problem is Problem.ILOC and inner.trim("faulty", 4.0) == (1.0, 1.0, 1.0, 1.0)
    y = np.zeros(12)
    y[2] = 3.0
    healthy = inner.step(hover_setpoint(), y, "healthy")
    assert healthy.reference[2] == -3.0 and healthy.error[2] == pytest.approx(2.0 * math.pi - 6.0)  # wrapped
    faulty = inner.step(hover_setpoint(), y, "faulty")
    assert faulty.reference[2] == 3.0 and faulty.error[2] == 0.0


def test_inner_loop_refuses_bad_input(designs):
    inner = InnerLoop(designs["ilom"], P)
    with pytest.raises(ValueError, match="mode 'broken'"):
        inner.step(hover_setpoint(), np.zeros(12), "broken")
    with pytest.raises(ValueError, match="not a chapter-6 inner-loop model"):
        InnerLoop(load_gain_file(GAINS_DIR / "ch6_outer_pi.yaml", P), P)
    with pytest.raises(ValueError, match="rotor_lag_compensation_s"):
        InnerLoopOptions(rotor_lag_compensation_s=-0.1)
