"""Outer translational-velocity loop (seed 6.3.2-6.3.3): velocity error -> virtual inputs -> attitude set-point.

A discrete PI controller (from the ``ch6_outer_pi`` gain file) turns the world
velocity error into virtual inputs u_hat = [u_x, u_y, u_z] [N] (6.12)-(6.14);
:func:`quad_sim.kinematics.attitude_from_virtual_input` inverts them exactly into
the desired roll and pitch (6.21)-(6.22) and the total thrust u_f. The tilt is
limited, and the PI state is frozen while the set-point saturates (conditional
integration) so the loop does not wind up during a fault.

With a lost motor the heave is controlled through the yaw rate: the inner loop
tracks r_ref = -(m g + u_z) d / k_r (6.3.1, Case B) — the spin rate at which the
remaining pair carries m g + u_z.

:meth:`VelocityLoop.step` is written with numpy (:meth:`~VelocityLoop._step_numpy`) and
runs compiled (:func:`quad_control.kernels.velocity_step`, the same numbers bit for bit)
whenever the kernels are on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from quad_control import kernels
from quad_control.gains.design import StateSpace
from quad_sim.kinematics import attitude_from_virtual_input, clip
from quad_sim.params import VehicleParams


class AttitudeSetpoint(NamedTuple):
    """What the outer loop asks of the inner loop (a named tuple, like the inner loop's commands).

    Attributes
    ----------
    roll, pitch : float
        Desired phi_d, theta_d [rad].
    thrust : float
        Total thrust u_f = f1 + f2 + f3 + f4 [N].
    virtual_input : tuple of float
        u_hat = (u_x, u_y, u_z) [N] after limiting.
    saturated : bool
        True when the tilt or thrust limit was active.
    """

    roll: float
    pitch: float
    thrust: float
    virtual_input: tuple[float, float, float]
    saturated: bool


def lost_motor_yaw_rate_reference(u_z: float, params: VehicleParams, lost_motor: int) -> float:
    """r_ref [rad/s] that makes the remaining pair lift m g + u_z (seed 6.3.1, Case B).

    Negative (= -(m g + u_z) d / k_r) with M1 or M3 lost, positive with M2 or M4 lost.
    """
    if lost_motor not in (1, 2, 3, 4):
        raise ValueError(f"lost_motor = {lost_motor!r}: expected 1..4")
    sign = -1.0 if lost_motor in (1, 3) else 1.0
    return sign * (params.weight + u_z) * params.yaw_moment_coefficient / params.rotational_drag


class VelocityLoop:
    """The outer loop at the control rate.

    Parameters
    ----------
    pi : StateSpace
        Discrete PI controller, 3 inputs (world velocity error [m/s]) -> 3 outputs (u_hat [N]).
    params : VehicleParams
        Vehicle (m g for the inversion, thrust limits).
    max_tilt : float
        Limit on |phi_d| and |theta_d| [rad] (default 30 deg).
    """

    def __init__(self, pi: StateSpace, params: VehicleParams, max_tilt: float = math.radians(30.0)) -> None:
        if pi.dt is None or pi.shape != (3, 3):
            raise ValueError(f"VelocityLoop: expected a discrete 3x3 PI controller, got shape {pi.shape}, dt {pi.dt}")
        if not (0.0 < max_tilt < 0.5 * math.pi):
            raise ValueError(f"VelocityLoop: max_tilt = {max_tilt!r} rad, expected (0, pi/2)")
        self.pi = pi
        self.params = params
        self.max_tilt = float(max_tilt)
        self.state = np.zeros(pi.order)
        # The lift can never exceed what four saturated rotors give, nor drop below zero.
        self._uz_range = (-params.weight + 1e-3, 4.0 * params.max_rotor_force - params.weight)
        calls = kernels.calls_for(pi.a, pi.b, pi.c, pi.d) if kernels.ENABLED else None
        self._compiled = None if calls is None else (pi.a, pi.b, pi.c, pi.d, calls)
        self._limits = np.array([params.weight, self.max_tilt, *self._uz_range])
        self._limits.setflags(write=False)
        self._out = np.empty(7)  # the kernel's (phi_d, theta_d, u_f, u_x, u_y, u_z, saturated)

    def step(self, v_ref: Sequence[float], v_measured: Sequence[float], psi: float) -> AttitudeSetpoint:
        """One sample: world velocity reference and measurement [m/s], current yaw [rad]."""
        if self._compiled is not None:
            vx, vy, vz = v_ref
            mx, my, mz = v_measured
            a, b, c, d, calls = self._compiled
            v = float(vx), float(vy), float(vz), float(mx), float(my), float(mz)
            if kernels.velocity_step(a, b, c, d, calls, self.state, self._limits, *v, float(psi), self._out):
                phi, theta, thrust, u_x, u_y, u_z, saturated = self._out.tolist()
                return AttitudeSetpoint(phi, theta, thrust, (u_x, u_y, u_z), saturated != 0.0)
        # the numpy form (and its refusal of u_z + m g <= 0, which the kernel leaves to it)
        return self._step_numpy(v_ref, v_measured, psi)

    def _step_numpy(self, v_ref: Sequence[float], v_measured: Sequence[float], psi: float) -> AttitudeSetpoint:
        """:meth:`step` readably."""
        pi = self.pi
        e = np.asarray(v_ref, dtype=float) - np.asarray(v_measured, dtype=float)
        u_x, u_y, u_wanted = (pi.c @ self.state + pi.d @ e).tolist()
        u_z = clip(u_wanted, *self._uz_range)
        phi, theta, thrust = attitude_from_virtual_input(u_x, u_y, u_z, psi, self.params.weight)
        tilt = self.max_tilt
        limited_phi, limited_theta = clip(phi, -tilt, tilt), clip(theta, -tilt, tilt)
        saturated = limited_phi != phi or limited_theta != theta or u_z != u_wanted
        if saturated:
            thrust = (u_z + self.params.weight) / (math.cos(limited_phi) * math.cos(limited_theta))
        else:
            self.state = pi.a @ self.state + pi.b @ e  # conditional integration (anti-windup)
        return AttitudeSetpoint(limited_phi, limited_theta, thrust, (u_x, u_y, u_z), saturated)
