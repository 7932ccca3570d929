"""Outer velocity loop runtime: exact inversion (6.21)-(6.22), tilt limit with anti-windup, lost-motor yaw reference."""

import math

import numpy as np
import pytest

from quad_control.gains.design import StateSpace
from quad_control.outer_loop import VelocityLoop, lost_motor_yaw_rate_reference
from quad_sim.kinematics import rotation_body_to_world
from quad_sim.params import VehicleParams

P = VehicleParams()
DT = 0.004


def pi(kp=0.5, ki=0.2):
    """Discrete PI per axis: x+ = x + dt e, u = ki x + kp e (forward Euler integrator)."""
    eye = np.eye(3)
    return StateSpace(eye, DT * eye, ki * eye, kp * eye, dt=DT)


@pytest.mark.parametrize("psi", [0.0, 1.0, -2.5])
def test_setpoint_reproduces_the_virtual_input(psi):
    loop = VelocityLoop(pi(), P)
    sp = loop.step([0.3, -0.2, 0.1], [0.0, 0.0, 0.0], psi)
    thrust_vector = rotation_body_to_world(sp.roll, sp.pitch, psi) @ [0, 0, sp.thrust]
    np.testing.assert_allclose(thrust_vector - [0, 0, P.weight], sp.virtual_input, atol=1e-12)  # (6.12)-(6.14)
    assert not sp.saturated


def test_tilt_limit_freezes_the_integrator():
    loop = VelocityLoop(pi(kp=20.0), P, max_tilt=math.radians(10))
    sp = loop.step([5.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0)
    assert sp.saturated and sp.pitch == pytest.approx(math.radians(10))
    np.testing.assert_array_equal(loop.state, np.zeros(3))  # no wind-up
    # The thrust keeps the vertical force: u_f cos(phi) cos(theta) = m g + u_z.
    assert sp.thrust * math.cos(sp.pitch) == pytest.approx(P.weight + sp.virtual_input[2])


def test_integrator_removes_a_constant_error():
    loop = VelocityLoop(pi(kp=0.0, ki=1.0), P)
    for _ in range(250):
        sp = loop.step([0.0, 0.0, 0.1], [0.0, 0.0, 0.0], 0.0)
    assert sp.virtual_input[2] == pytest.approx(0.1 * 250 * DT * 1.0 - 0.1 * DT, rel=1e-9)


def test_lost_motor_yaw_reference_is_r_eq_at_hover():
    r_eq = -P.mass * P.gravity * P.yaw_moment_coefficient / P.rotational_drag
    assert lost_motor_yaw_rate_reference(0.0, P, 3) == pytest.approx(r_eq)
    assert lost_motor_yaw_rate_reference(0.0, P, 2) == pytest.approx(-r_eq)
    assert lost_motor_yaw_rate_reference(-0.5, P, 1) == pytest.approx(-(P.weight - 0.5) * P.yaw_moment_coefficient / P.rotational_drag)
    with pytest.raises(ValueError):
        lost_motor_yaw_rate_reference(0.0, P, 5)
