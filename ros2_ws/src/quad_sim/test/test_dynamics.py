"""Plant dynamics against the seed's equations (4.36)-(4.44) and closed-form solutions."""

import math

import numpy as np
import pytest

from quad_sim import CommandError, FaultSchedule, IntermittentSchedule, LossOfMotor, Plant, SingularAttitudeError, VehicleParams
from quad_sim.dynamics import forces_from_speeds, make_full_derivative, make_rigid_body_derivative, rk4_step, speeds_from_forces
from quad_sim.rk4_kernel import make_rk4_integrator

P = VehicleParams()


def fly(plant, commands, duration, dt=0.004):
    for _ in range(round(duration / dt)):
        state = plant.step(commands, dt)
    return state


def test_hover_equilibrium_holds_for_ten_seconds():
    plant = Plant()
    state = fly(plant, [P.hover_force] * 4, 10.0)
    assert np.max(np.abs(state)) < 1e-9
    assert np.allclose(plant.rotor_forces, P.hover_force, atol=1e-12)
    assert plant.time == pytest.approx(10.0)


def test_translational_free_decay_has_time_constant_m_over_kt():
    plant = Plant()
    v0 = np.array([1.0, -0.5, 0.3])
    plant.reset(state=np.r_[np.zeros(9), v0])
    tau = P.mass / P.translational_drag  # 8.07 s
    for t_end in (1.0, 4.0):
        state = fly(plant, [P.hover_force] * 4, t_end - plant.time)
        np.testing.assert_allclose(state[9:12], v0 * math.exp(-t_end / tau), rtol=1e-9)


@pytest.mark.parametrize("axis, inertia", [(3, P.inertia_xx), (4, P.inertia_yy), (5, P.inertia_zz)])
def test_rotational_free_decay_has_time_constant_i_over_kr(axis, inertia):
    plant = Plant()
    x0 = np.zeros(12)
    x0[axis] = 0.4
    plant.reset(state=x0)
    state = fly(plant, [P.hover_force] * 4, 0.2)
    assert state[axis] == pytest.approx(0.4 * math.exp(-0.2 * P.rotational_drag / inertia), rel=1e-9)


def test_lost_motor_three_with_balanced_pair_spins_at_r_eq():
    # M3 lost, M1 off to balance pitch, M2 and M4 carry half the weight each (seed 6.2.2).
    faults = FaultSchedule((LossOfMotor(3, IntermittentSchedule.always()),))
    plant = Plant(faults=faults)
    half = P.weight / 2
    state = fly(plant, [0.0, half, 3.0, half], 6.0)
    r_eq = -P.mass * P.gravity * P.yaw_moment_coefficient / P.rotational_drag
    assert r_eq == pytest.approx(-3.0024, abs=1e-4)  # the thesis's 172 deg/s
    assert state[5] == pytest.approx(r_eq, abs=1e-6)
    assert np.max(np.abs(state[[0, 1, 3, 4]])) < 1e-12  # roll/pitch stay level by symmetry
    # Weight balanced: the rotors deliver m g, so the heave velocity the spin-up/spin-down
    # transient left (the speed lag is not linear in force) only decays with the drag, m / k_t.
    assert plant.rotor_forces.sum() == pytest.approx(P.weight, rel=1e-9)
    v6 = state[11]
    v7 = fly(plant, [0.0, half, 3.0, half], 1.0)[11]
    assert v6 < -0.1 and v7 == pytest.approx(v6 * math.exp(-P.translational_drag / P.mass), rel=1e-6)
    assert plant.rotor_forces[2] == pytest.approx(0.0, abs=1e-12)


def test_rotor_speed_lags_the_demanded_speed_with_tau_and_the_force_is_its_square():
    # Below eq. (4.44): f = k w^2, w = w_d / (tau s + 1); the plant's speed is s = sqrt(k) w = sqrt(f).
    tau, h = P.rotor_time_constant, P.hover_force
    plant = Plant()
    plant.step([2.0, h, h, h], 0.2)
    decay = math.exp(-0.2 / tau)
    speed = math.sqrt(2.0) + (math.sqrt(h) - math.sqrt(2.0)) * decay
    assert plant.rotor_speeds[0] == pytest.approx(speed, rel=1e-10)  # RK4 at 1 kHz on a linear lag
    assert plant.rotor_forces[0] == pytest.approx(speed**2, rel=1e-10)
    force_lag = 2.0 + (h - 2.0) * decay  # what a first-order force lag would deliver
    assert abs(plant.rotor_forces[0] - force_lag) > 0.02
    np.testing.assert_allclose(plant.rotor_forces[1:], h, rtol=1e-15)


def spin_rotors(plant, commands, duration, dt=0.004):
    """Fly `commands`, keeping the body level at the origin: the rotors alone (they do not depend on it)."""
    for _ in range(round(duration / dt)):
        plant.step(commands, dt)
        plant.reset(rotor_forces=plant.rotor_forces, time=plant.time)


@pytest.mark.parametrize("t", [0.048, 0.2, 0.6])
def test_a_rotor_stopped_decays_as_exp_minus_2t_over_tau_and_restarts_as_the_square(t):
    tau, h, u = P.rotor_time_constant, P.hover_force, 2.0
    stopping, starting = Plant(), Plant()
    starting.reset(rotor_forces=[h, h, 0.0, h])
    spin_rotors(stopping, [h, h, 0.0, h], t)
    spin_rotors(starting, [h, h, u, h], t)
    assert stopping.rotor_forces[2] == pytest.approx(h * math.exp(-2.0 * t / tau), rel=1e-10)
    assert starting.rotor_forces[2] == pytest.approx(u * (1.0 - math.exp(-t / tau)) ** 2, rel=1e-10)


def test_reset_takes_forces_and_refuses_negative_ones():
    plant = Plant()
    plant.reset(rotor_forces=[0.0, 1.0, 2.25, 4.0])
    np.testing.assert_array_equal(plant.rotor_speeds, [0.0, 1.0, 1.5, 2.0])
    np.testing.assert_array_equal(plant.rotor_forces, [0.0, 1.0, 2.25, 4.0])
    with pytest.raises(ValueError, match="must be >= 0"):
        plant.reset(rotor_forces=[1.0, -0.1, 1.0, 1.0])


def test_commands_are_clipped_to_thrust_limits():
    plant = Plant()
    state = fly(plant, [50.0] * 4, 3.0)
    np.testing.assert_allclose(plant.rotor_forces, P.max_rotor_force, atol=1e-5)
    # Climb acceleration with the clipped thrust: 4 f_max / m - g, minus drag.
    assert state[11] > 0 and state[11] < 3.0 * (4 * P.max_rotor_force / P.mass - P.gravity)


def test_derivative_matches_seed_equations_at_a_generic_state():
    # Eqs. (4.36)-(4.44) typed from the seed (with R33 = cos(theta)cos(phi), (Iyy - Ixx) in 4.41).
    x = np.array([0.1, -0.2, 0.7, 0.3, -0.4, 0.5, 1.0, 2.0, 3.0, 0.6, -0.7, 0.8])
    f = np.array([1.0, 1.5, 0.8, 1.2])
    phi, th, psi, p, q, r = x[:6]
    uf = f.sum()
    m, L, d, kr, kt, g = P.mass, P.arm_length, P.yaw_moment_coefficient, P.rotational_drag, P.translational_drag, P.gravity
    ixx, iyy, izz = P.inertia_xx, P.inertia_yy, P.inertia_zz
    expected = [
        p + q * math.sin(phi) * math.tan(th) + r * math.cos(phi) * math.tan(th),
        q * math.cos(phi) - r * math.sin(phi),
        q * math.sin(phi) / math.cos(th) + r * math.cos(phi) / math.cos(th),
        (L * (f[3] - f[1]) - q * r * (izz - iyy) - kr * p) / ixx,
        (L * (f[2] - f[0]) - p * r * (ixx - izz) - kr * q) / iyy,
        (d * (f[0] - f[1] + f[2] - f[3]) - p * q * (iyy - ixx) - kr * r) / izz,
        x[9],
        x[10],
        x[11],
        uf / m * (math.cos(phi) * math.cos(psi) * math.sin(th) + math.sin(phi) * math.sin(psi)) - kt / m * x[9],
        uf / m * (math.cos(phi) * math.sin(th) * math.sin(psi) - math.cos(psi) * math.sin(phi)) - kt / m * x[10],
        uf / m * math.cos(th) * math.cos(phi) - kt / m * x[11] - g,
    ]
    np.testing.assert_allclose(make_rigid_body_derivative(P)(x, f), expected, rtol=1e-13, atol=1e-13)


def test_rk4_converges_at_fourth_order():
    def final(dt):
        plant = Plant(max_step=dt)
        plant.reset(state=[0.2, -0.1, 0.3, 1.0, -1.0, 2.0, 0, 0, 0, 0.5, 0.2, -0.1])
        return fly(plant, [1.0, 1.6, 0.7, 1.3], 0.4, dt=0.008)

    ref = final(1e-4)
    e1 = np.max(np.abs(final(2e-3) - ref))
    e2 = np.max(np.abs(final(1e-3) - ref))
    assert 12.0 < e1 / e2 < 20.0  # 2^4 = 16


@pytest.mark.parametrize("params", [P, VehicleParams(mass=0.9, inertia_zz=0.02, arm_length=0.3, rotor_time_constant=0.1)])
def test_compiled_rk4_is_the_generic_one_bit_for_bit(params):
    # The plant and the observer run the compiled kernel; it must be the same arithmetic as the readable form.
    rng = np.random.default_rng(3)
    integrate, derivative = make_rk4_integrator(params), make_full_derivative(params)
    for h in (1e-3, 2e-3, 0.004 / 3):
        for _ in range(200):
            # speeds up to sqrt(f_max), some negative (an observer's corrected estimate may be), demands from 0
            x = np.r_[rng.uniform(-1.5, 1.5, 12), rng.uniform(-0.3, 2.3, 4)].tolist()
            # demands from 0 to past f_max, one negative (the odd extension an observer may reach)
            u = np.r_[rng.uniform(0.0, 5.5, 2), -rng.uniform(0.0, 0.5), 0.0].tolist()
            assert list(integrate(x, u, h)) == rk4_step(derivative, x, u, h)
        steps = rk4_step(derivative, rk4_step(derivative, rk4_step(derivative, x, u, h), u, h), u, h)
        assert list(integrate(x, u, h, 3)) == steps  # several steps in one call: the same as one at a time


def test_full_derivative_is_the_speed_lag_of_the_seed():
    # s' = (sqrt(u) - s) / tau and the rigid body sees f = s^2; odd beyond zero (s_d = -sqrt(-u), f = s |s|).
    x = np.r_[0.1, -0.2, 0.7, 0.3, -0.4, 0.5, 1.0, 2.0, 3.0, 0.6, -0.7, 0.8, 1.0, 1.2, 0.5, -0.2].tolist()
    u = [1.0, 0.0, 4.0, -0.25]
    dx = make_full_derivative(P)(x, u)
    tau = P.rotor_time_constant
    np.testing.assert_allclose(dx[12:], [0.0, -1.2 / tau, 1.5 / tau, -0.3 / tau], rtol=1e-15)
    np.testing.assert_allclose(dx[:12], make_rigid_body_derivative(P)(x, [1.0, 1.44, 0.25, -0.04]), rtol=1e-15)
    forces = [-2.0, -0.0, 0.0, 1e-300, 0.3, 4.0]
    np.testing.assert_allclose(forces_from_speeds(speeds_from_forces(forces)), forces, rtol=1e-15)


def test_yaw_is_wrapped_and_state_is_a_copy():
    plant = Plant()
    plant.reset(state=[0, 0, 3.1, 0, 0, 1.0, 0, 0, 0, 0, 0, 0])
    state = plant.step([P.hover_force] * 4, 0.1)
    assert -math.pi <= state[2] < math.pi and state[2] < 0  # crossed +pi
    state[0] = 99.0
    assert plant.state[0] != 99.0


@pytest.mark.parametrize(
    "command, match",
    [
        ([1.0, 1.0, 1.0], "3 entries"),
        ([1.0, 1.0, 1.0, 1.0, 1.0], "5 entries"),
        ([1.0, float("nan"), 1.0, 1.0], "f2 = nan is not finite"),
        ([1.0, 1.0, float("inf"), 1.0], "f3 = inf is not finite"),
        ([1.0, 1.0, 1.0, -0.1], "f4 = -0.1 N is negative"),
        (["a", 1.0, 1.0, 1.0], "expected 4 numbers"),
    ],
)
def test_bad_commands_raise_and_do_not_touch_the_state(command, match):
    plant = Plant()
    before = plant.state
    with pytest.raises(CommandError, match=match):
        plant.step(command, 0.004)
    np.testing.assert_array_equal(plant.state, before)
    assert plant.time == 0.0


def test_flipping_over_raises_singular_attitude():
    plant = Plant()
    plant.reset(state=[0, 1.5, 0, 0, 5.0, 0, 0, 0, 0, 0, 0, 0])
    with pytest.raises(SingularAttitudeError, match="vehicle lost"):
        fly(plant, [P.hover_force] * 4, 1.0)


def test_step_subdivides_long_periods():
    coarse, fine = Plant(), Plant(max_step=1e-3)
    commands = [1.0, 1.4, 0.9, 1.2]
    a = coarse.step(commands, 0.004)
    for _ in range(4):
        b = fine.step(commands, 0.001)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)
