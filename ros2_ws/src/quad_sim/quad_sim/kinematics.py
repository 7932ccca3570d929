"""Attitude kinematics shared by the plant, its linearisation and the outer loop.

Conventions (quad_msgs_py/README.md, Conventions): world frame z up (gravity along -z), body FLU, ZYX
Euler angles ``(phi, theta, psi)`` [rad] with R = Rz(psi) Ry(theta) Rx(phi)
mapping body to world (eq. 4.3; R33 = cos(theta) cos(phi), as in eq. 4.44).
"""

from __future__ import annotations

import math

import numpy as np


def rotation_body_to_world(phi: float, theta: float, psi: float) -> np.ndarray:
    """R_{B->I} of eq. (4.4) with the seed's R33 typo fixed, shape (3, 3)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [ct * cp, cp * st * sf - cf * sp, cf * cp * st + sf * sp],
            [ct * sp, st * sf * sp + cf * cp, cf * st * sp - cp * sf],
            [-st, ct * sf, ct * cf],
        ]
    )


#: Largest |theta| [rad] of the flight envelope: near the ZYX singularity 1/cos(theta) in
#: (4.36)/(4.38) makes the Euler rates meaningless (at 89 deg it is already 57).
THETA_LIMIT_RAD = math.radians(89.0)


def attitude_in_envelope(phi: float, theta: float) -> bool:
    """True while |theta| < 89 deg and the vehicle is not inverted (cos(phi) cos(theta) > 0, seed 4.2) [rad]."""
    return abs(theta) < THETA_LIMIT_RAD and math.cos(phi) * math.cos(theta) > 0.0


def clip(value: float, low: float, high: float) -> float:
    """`value` limited to ``[low, high]`` (``low <= high``): ``min(max(value, low), high)``, the same float.

    Written as conditional expressions because the per-sample loops clip a dozen
    scalars each period: a fifth of the cost of min/max, a tenth of ``numpy.clip``'s.
    """
    return low if value < low else (high if value > high else value)


def wrap_angle(angle: float) -> float:
    """Wrap an angle to [-pi, pi) [rad]."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def attitude_from_virtual_input(u_x: float, u_y: float, u_z: float, psi: float, weight: float) -> tuple[float, float, float]:
    """Desired roll, pitch and total thrust for virtual inputs (eqs. 6.12-6.14, 6.21-6.22).

    Exact inverse of ``u_hat = R(phi, theta, psi) e3 u_f - m g e3`` at the given yaw.

    Parameters
    ----------
    u_x, u_y, u_z : float
        Virtual inputs u_hat [N] in the world frame; ``u_z + weight`` must be > 0.
    psi : float
        Current yaw angle [rad].
    weight : float
        m g [N].

    Returns
    -------
    phi_d, theta_d : float
        Desired roll and pitch [rad].
    u_f : float
        Total thrust f1 + f2 + f3 + f4 [N].
    """
    lift = u_z + weight
    if not lift > 0.0:
        raise ValueError(f"attitude_from_virtual_input: u_z + m g = {lift:g} N must be > 0 (no inverted flight)")
    cp, sp = math.cos(psi), math.sin(psi)
    theta_d = math.atan((u_x * cp + u_y * sp) / lift)
    phi_d = math.atan(math.cos(theta_d) / lift * (u_x * sp - u_y * cp))
    return phi_d, theta_d, lift / (math.cos(phi_d) * math.cos(theta_d))
