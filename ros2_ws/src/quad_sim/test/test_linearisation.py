"""Jacobians of the plant code equal the seed's printed models (5.44), (6.5)-(6.11), (6.16)."""

import numpy as np
import pytest

from quad_sim import ParameterError, VehicleParams
from quad_sim.linearisation import (
    attitude_altitude_model,
    full_jacobians,
    hover_trim,
    lost_motor_trim,
    reduced_rotational_model,
    rotational_model,
    translational_model,
)

P = VehicleParams()
m, L, d, kr, kt = P.mass, P.arm_length, P.yaw_moment_coefficient, P.rotational_drag, P.translational_drag
ixx, iyy, izz = P.inertia_xx, P.inertia_yy, P.inertia_zz
TOL = dict(rtol=1e-7, atol=1e-7)

# The rows of the healthy input matrix that (6.9) prints, reused by (5.43)/(6.5).
B_P = [0, -L / ixx, 0, L / ixx]
B_Q = [-L / iyy, 0, L / iyy, 0]
B_R = [d / izz, -d / izz, d / izz, -d / izz]
DAMP = [-kr / ixx, -kr / iyy, -kr / izz]


def test_attitude_altitude_model_matches_eq_5_44():
    a = np.zeros((8, 8))
    a[0:4, 4:8] = np.eye(4)
    a[4:8, 4:8] = np.diag(DAMP + [-kt / m])  # the seed prints -k_r/m in the last row; k_t is meant
    b = np.array([[0] * 4] * 4 + [B_P, B_Q, B_R, [1 / m] * 4])
    model = attitude_altitude_model(P)
    np.testing.assert_allclose(model.a, a, **TOL)
    np.testing.assert_allclose(model.b, b, **TOL)
    np.testing.assert_array_equal(model.c, np.hstack([np.eye(4), np.zeros((4, 4))]))  # (5.45)
    assert model.states == ("phi", "theta", "psi", "z", "p", "q", "r", "vz")  # (5.29)


@pytest.mark.parametrize("motor", [1, 2, 3, 4])
def test_iloc_models_match_eqs_6_5_and_6_6(motor):
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    a[3:6, 3:6] = np.diag(DAMP)
    b_g1 = np.array([[0] * 4] * 3 + [B_P, B_Q, B_R])
    healthy = rotational_model(P)
    np.testing.assert_allclose(healthy.a, a, **TOL)
    np.testing.assert_allclose(healthy.b, b_g1, **TOL)
    lam = np.ones(4)
    lam[motor - 1] = 0.0  # total loss of control of that motor
    faulty = rotational_model(P, effectiveness=lam)
    np.testing.assert_allclose(faulty.a, a, **TOL)  # A_g1 = A_g2
    np.testing.assert_allclose(faulty.b, b_g1 @ np.diag(lam), **TOL)  # B_g2 = B_g1 lambda_f
    partial = rotational_model(P, effectiveness=[1, 1, 0.5, 1])
    np.testing.assert_allclose(partial.b[:, 2], 0.5 * b_g1[:, 2], **TOL)


def test_ilom_healthy_model_matches_eq_6_9():
    a = np.zeros((5, 5))
    a[0, 2] = a[1, 3] = 1.0
    a[2:5, 2:5] = np.diag(DAMP)
    b = np.array([[0] * 4] * 2 + [B_P, B_Q, B_R])
    model = reduced_rotational_model(P)
    np.testing.assert_allclose(model.a, a, **TOL)
    np.testing.assert_allclose(model.b, b, **TOL)
    assert model.outputs == ("phi", "theta", "r")


def test_ilom_faulty_model_matches_eq_6_11_at_r_eq():
    r_eq = -m * P.gravity * d / kr
    a = np.array(
        [
            [0, r_eq, 1, 0, 0],
            [-r_eq, 0, 0, 1, 0],
            [0, 0, -kr / ixx, -r_eq * (izz - iyy) / ixx, 0],
            [0, 0, -r_eq * (ixx - izz) / iyy, -kr / iyy, 0],
            [0, 0, 0, 0, -kr / izz],
        ]
    )
    b = np.array([[0] * 4] * 2 + [[0, -L / ixx, 0, L / ixx], [-L / iyy, 0, 0, 0], [d / izz, -d / izz, 0, -d / izz]])
    model = reduced_rotational_model(P, lost_motor=3)
    assert model.trim.state[5] == pytest.approx(r_eq, rel=1e-12)
    np.testing.assert_allclose(model.trim.forces, [0, m * P.gravity / 2, 0, m * P.gravity / 2])
    np.testing.assert_allclose(model.a, a, **TOL)
    np.testing.assert_allclose(model.b, b, **TOL)


def test_lost_motor_trim_is_an_equilibrium_for_every_motor():
    from quad_sim.dynamics import make_rigid_body_derivative

    f = make_rigid_body_derivative(P)
    for motor in (1, 2, 3, 4):
        trim = lost_motor_trim(P, motor)
        assert trim.forces[motor - 1] == 0.0
        dx = np.array(f(trim.state, trim.forces))
        dx[2] = 0.0  # yaw angle advances at r_eq: the reduced models drop psi
        np.testing.assert_allclose(dx, 0.0, atol=1e-12)
        assert abs(trim.state[5]) == pytest.approx(abs(P.lost_motor_yaw_rate))


@pytest.mark.parametrize("psi", [0.0, 0.9, -2.5])
def test_translational_model_matches_eq_6_16_at_any_yaw(psi):
    model = translational_model(P, psi=psi)
    np.testing.assert_allclose(model.a, -kt / m * np.eye(3), **TOL)
    np.testing.assert_allclose(model.b, np.eye(3) / m, **TOL)


def test_full_model_carries_rotor_lag_states():
    a, b = full_jacobians(P, hover_trim(P))
    tau = P.rotor_time_constant
    np.testing.assert_allclose(a[12:, 12:], -np.eye(4) / tau, **TOL)
    np.testing.assert_allclose(b[12:], np.eye(4) / tau, **TOL)
    np.testing.assert_allclose(b[:12], 0.0, atol=1e-9)  # commands act only through the rotors
    rigid = attitude_altitude_model(P)
    np.testing.assert_allclose(a[3:6, 12:], rigid.b[4:7], **TOL)  # the force columns are the rigid-body B


@pytest.mark.parametrize("forces", [[0.2, 1.0, 2.5, 4.9], [P.hover_force] * 4])
def test_the_speed_lag_linearises_to_the_seeds_force_lag_at_any_operating_point(forces):
    # f' = 2 s s' = (2 / tau) (sqrt(f u) - f): at u = f its Jacobians are -1/tau and 1/tau
    # whatever f > 0, so the detector's model keeps the seed's (tau s + 1)^-1 actuator.
    from quad_sim.dynamics import make_full_derivative
    from quad_sim.linearisation import TrimPoint

    tau = P.rotor_time_constant
    trim = TrimPoint(np.zeros(12), np.array(forces))
    a, b = full_jacobians(P, trim, effectiveness=[1.0, 0.5, 1.0, 0.0])
    np.testing.assert_allclose(a[12:, 12:], -np.eye(4) / tau, **TOL)
    np.testing.assert_allclose(b[12:], np.diag([1.0, 0.5, 1.0, 0.0]) / tau, **TOL)  # B lambda_f
    # ... while the large signals differ: the plant's force rate is the closed form above,
    # e.g. -2 f / tau (twice the force lag's) when the demand drops to zero.
    f, u = np.array(forces), np.array([0.0, 0.3, 4.0, 2.0])
    speeds = np.sqrt(f)
    ds = np.array(make_full_derivative(P)(np.r_[np.zeros(12), speeds].tolist(), u.tolist())[12:])
    np.testing.assert_allclose(2.0 * speeds * ds, 2.0 / tau * (np.sqrt(f * u) - f), rtol=1e-13)
    assert 2.0 * speeds[0] * ds[0] == pytest.approx(-2.0 * f[0] / tau, rel=1e-13)


def test_full_model_has_no_force_coordinates_at_a_stopped_rotor():
    with pytest.raises(ParameterError, match="values > 0"):
        full_jacobians(P, lost_motor_trim(P, 3))


def test_a_heavier_vehicle_changes_the_models():
    heavy = VehicleParams(mass=0.9)
    assert translational_model(heavy).b[0, 0] == pytest.approx(1 / 0.9, rel=1e-7)
    assert reduced_rotational_model(heavy, 3).trim.state[5] == pytest.approx(heavy.lost_motor_yaw_rate)
