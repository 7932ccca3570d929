"""Linear models of the plant, by numerical Jacobian of the plant code itself.

No matrix is typed by hand: every model is the central-difference Jacobian of
:func:`quad_sim.dynamics.make_rigid_body_derivative` (or the full model with
the rotor-speed lag) at a trim point. The seed's design models take the rotor
forces as inputs (6.3), so the motor model does not enter them; the one model
with actuator dynamics (the detector's, seed Remark 2) is :func:`full_jacobians`,
where the speed lag s' = (sqrt(u) - s) / tau, f = s^2 linearises, at any
operating point with f > 0, to the seed's first-order force lag
(tau s + 1)^-1 with the same tau: in force coordinates
f' = 2 s s' = (2 / tau) (sqrt(f u) - f), whose Jacobians at u = f are -1/tau
and 1/tau. The seed's models are selections of these Jacobians:

===============================  ==============================================
seed                             here
===============================  ==============================================
(5.43)-(5.45) attitude+altitude  ``attitude_altitude_model(params)``
(6.5)/(6.6) ILOC rotational      ``rotational_model(params, effectiveness)``
(6.8) ILOM healthy               ``reduced_rotational_model(params)``
(6.10)/(6.11) ILOM faulty        ``reduced_rotational_model(params, lost_motor=3)``
(6.15)/(6.16) translational      ``translational_model(params)``
Remark 2 (with actuator lag)     ``full_jacobians(params, trim)``
===============================  ==============================================
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from quad_msgs_py.vectors import FloatVector
from quad_sim.dynamics import ROTOR_COUNT, STATE_SIZE, make_full_derivative, make_rigid_body_derivative, speeds_from_forces
from quad_sim.errors import ParameterError
from quad_sim.kinematics import attitude_from_virtual_input
from quad_sim.params import VehicleParams

# State indices, in the state order of quad_msgs_py/README.md, Conventions.
PHI, THETA, PSI, P, Q, R, X, Y, Z, VX, VY, VZ = range(STATE_SIZE)
STATE_NAMES = ("phi", "theta", "psi", "p", "q", "r", "x", "y", "z", "vx", "vy", "vz")

_STEP = 1e-6  # central-difference step; truncation error ~1e-12 on these smooth maps


@dataclass(frozen=True)
class TrimPoint:
    """An equilibrium of the rigid body.

    Attributes
    ----------
    state : numpy.ndarray, shape (12,)
        Trim state (yaw is arbitrary; the dynamics do not depend on position).
    forces : numpy.ndarray, shape (4,)
        Delivered rotor forces at trim [N].
    """

    state: np.ndarray
    forces: np.ndarray


@dataclass(frozen=True)
class LinearModel:
    """Continuous-time model ``dx = A dx + B du, y = C dx`` about a trim point.

    Attributes
    ----------
    a, b, c, d : numpy.ndarray
        Shapes (n, n), (n, m), (p, n), (p, m).
    states, inputs, outputs : tuple of str
        Names of the state, input and output channels.
    trim : TrimPoint
        Where the model was taken.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    trim: TrimPoint

    def __post_init__(self) -> None:
        n, m, p = len(self.states), len(self.inputs), len(self.outputs)
        for name, matrix, shape in (("a", self.a, (n, n)), ("b", self.b, (n, m)), ("c", self.c, (p, n)), ("d", self.d, (p, m))):
            if np.shape(matrix) != shape:
                raise ValueError(f"LinearModel.{name}: expected shape {shape}, got {np.shape(matrix)}")


def jacobian(f: Callable[[np.ndarray], FloatVector], x0: np.ndarray, step: float = _STEP) -> np.ndarray:
    """Central-difference Jacobian of `f` at `x0`, shape (len(f(x0)), len(x0))."""
    x0 = np.asarray(x0, dtype=float)
    columns = []
    for i in range(x0.size):
        e = np.zeros_like(x0)
        e[i] = step
        columns.append((np.asarray(f(x0 + e)) - np.asarray(f(x0 - e))) / (2.0 * step))
    return np.column_stack(columns)


def hover_trim(params: VehicleParams) -> TrimPoint:
    """Hover at rest, every rotor at m g / 4 (eqs. 5.41, 6.4)."""
    return TrimPoint(np.zeros(STATE_SIZE), np.full(ROTOR_COUNT, params.hover_force))


def lost_motor_trim(params: VehicleParams, lost_motor: int) -> TrimPoint:
    """Spinning equilibrium with motor `lost_motor` (1..4) off (seed 6.2.2).

    The opposite rotor is off too so the remaining torque about that arm
    balances; the other pair carries m g / 2 each, and the unbalanced reaction
    torque spins the vehicle at r_eq = d (f1 - f2 + f3 - f4) / k_r
    (= -m g d / k_r for M1 or M3 lost).
    """
    if lost_motor not in (1, 2, 3, 4):
        raise ParameterError(f"lost_motor_trim: lost_motor = {lost_motor!r}, expected 1..4")
    forces = np.zeros(ROTOR_COUNT)
    carriers = (1, 3) if lost_motor in (1, 3) else (0, 2)
    forces[list(carriers)] = params.weight / 2.0
    state = np.zeros(STATE_SIZE)
    f1, f2, f3, f4 = forces
    state[R] = params.yaw_moment_coefficient * (f1 - f2 + f3 - f4) / params.rotational_drag
    return TrimPoint(state, forces)


def rigid_body_jacobians(params: VehicleParams, trim: TrimPoint, effectiveness: Sequence[float] = (1.0,) * ROTOR_COUNT) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the 12-state rigid body with rotor forces as inputs.

    The input is the commanded force of each rotor; `effectiveness` k_i scales
    its effect (loss of effectiveness/control/motor: B = B_healthy diag(k)),
    as in B_g2 = B_g1 lambda_f (6.6). Shapes (12, 12) and (12, 4).
    """
    k = _effectiveness(effectiveness)
    f = make_rigid_body_derivative(params)
    x0, f0 = np.asarray(trim.state, float), np.asarray(trim.forces, float)
    a = jacobian(lambda x: f(x, f0), x0)
    b = jacobian(lambda u: f(x0, f0 + k * (u - f0)), f0)
    return a, b


def full_jacobians(params: VehicleParams, trim: TrimPoint, effectiveness: Sequence[float] = (1.0,) * ROTOR_COUNT) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the 16-state model with the rotor lag, in force coordinates; inputs = rotor force demands.

    State: the 12-state then the delivered forces f1..f4 [N] (what the detector's
    observer estimates, seed Remark 2). The plant integrates the rotor speeds
    s = sqrt(f) (:mod:`quad_sim.dynamics`); this is the Jacobian of its derivative
    pushed forward through f = s |s| (f' = 2 |s| s'), so at every trim with f > 0
    the rotor block is the first-order force lag, A = -I / tau, B = I / tau, as
    the seed's linear model with actuator dynamics has it. Shapes (16, 16) and (16, 4).

    Raises
    ------
    ParameterError
        A trim force <= 0: there the force is second order in the speed
        (df/ds = 2 s = 0) and the lag has no linearisation in force coordinates.
    """
    k = _effectiveness(effectiveness)
    forces = np.asarray(trim.forces, float)
    if forces.shape != (ROTOR_COUNT,) or not np.all(forces > 0.0):
        raise ParameterError(f"full_jacobians: trim forces {trim.forces!r} N: expected {ROTOR_COUNT} values > 0 (f = s^2 is flat at s = 0)")
    f = make_full_derivative(params)

    def in_forces(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        speeds = speeds_from_forces(x[STATE_SIZE:])
        dx = np.array(f(list(x[:STATE_SIZE]) + speeds, list(u)))
        dx[STATE_SIZE:] *= 2.0 * np.abs(speeds)
        return dx

    x0 = np.concatenate([np.asarray(trim.state, float), forces])
    a = jacobian(lambda x: in_forces(x, forces), x0)
    b = jacobian(lambda u: in_forces(x0, forces + k * (u - forces)), forces)
    return a, b


def _effectiveness(effectiveness: Sequence[float]) -> np.ndarray:
    k = np.asarray(effectiveness, dtype=float)
    if k.shape != (ROTOR_COUNT,) or not np.all((k >= 0.0) & (k <= 1.0)):
        raise ParameterError(f"effectiveness = {effectiveness!r}: expected {ROTOR_COUNT} values in [0, 1]")
    return k


def _select(params: VehicleParams, trim: TrimPoint, states: Sequence[int], outputs: Sequence[int], effectiveness: Sequence[float]) -> LinearModel:
    a, b = rigid_body_jacobians(params, trim, effectiveness)
    idx = list(states)
    c = np.zeros((len(outputs), len(idx)))
    for row, out in enumerate(outputs):
        c[row, idx.index(out)] = 1.0
    return LinearModel(
        a=a[np.ix_(idx, idx)],
        b=b[idx, :],
        c=c,
        d=np.zeros((len(outputs), ROTOR_COUNT)),
        states=tuple(STATE_NAMES[i] for i in idx),
        inputs=tuple(f"f{i + 1}" for i in range(ROTOR_COUNT)),
        outputs=tuple(STATE_NAMES[i] for i in outputs),
        trim=trim,
    )


def attitude_altitude_model(params: VehicleParams) -> LinearModel:
    """Eq. (5.43)-(5.45): x = [phi theta psi z p q r vz], y = [phi theta psi z], at hover."""
    return _select(params, hover_trim(params), (PHI, THETA, PSI, Z, P, Q, R, VZ), (PHI, THETA, PSI, Z), (1.0,) * ROTOR_COUNT)


def rotational_model(params: VehicleParams, effectiveness: Sequence[float] = (1.0,) * ROTOR_COUNT) -> LinearModel:
    """Eqs. (6.5)/(6.6), ILOC: x = [phi theta psi p q r], y = [phi theta psi], at hover.

    `effectiveness` = diag of lambda_f; (0, 1, 1, 1)-style vectors give B_g2.
    """
    return _select(params, hover_trim(params), (PHI, THETA, PSI, P, Q, R), (PHI, THETA, PSI), effectiveness)


def reduced_rotational_model(params: VehicleParams, lost_motor: int | None = None) -> LinearModel:
    """Eqs. (6.8)-(6.11), ILOM: x = [phi theta p q r], y = [phi theta r].

    Healthy (``lost_motor=None``): at hover. Faulty: at the spinning equilibrium
    of :func:`lost_motor_trim`, with the lost motor's input column zero.
    """
    if lost_motor is None:
        trim, k = hover_trim(params), (1.0,) * ROTOR_COUNT
    else:
        trim = lost_motor_trim(params, lost_motor)
        k = tuple(0.0 if i == lost_motor - 1 else 1.0 for i in range(ROTOR_COUNT))
    return _select(params, trim, (PHI, THETA, P, Q, R), (PHI, THETA, R), k)


def translational_model(params: VehicleParams, psi: float = 0.0) -> LinearModel:
    """Eqs. (6.15)/(6.16): x = [vx vy vz], u = virtual inputs [u_x u_y u_z] [N], at hover.

    The virtual input reaches the plant through :func:`attitude_from_virtual_input`
    (6.21)-(6.22), so this also checks that inverse against the plant's equations.
    """
    f = make_rigid_body_derivative(params)
    trim = hover_trim(params)

    def acceleration(velocity: np.ndarray, u_hat: np.ndarray) -> np.ndarray:
        phi, theta, thrust = attitude_from_virtual_input(u_hat[0], u_hat[1], u_hat[2], psi, params.weight)
        x = np.zeros(STATE_SIZE)
        x[[PHI, THETA, PSI]] = phi, theta, psi
        x[[VX, VY, VZ]] = velocity
        return np.array(f(x, [thrust / ROTOR_COUNT] * ROTOR_COUNT)[VX:])

    v0, u0 = np.zeros(3), np.zeros(3)
    return LinearModel(
        a=jacobian(lambda v: acceleration(v, u0), v0),
        b=jacobian(lambda u: acceleration(v0, u), u0),
        c=np.eye(3),
        d=np.zeros((3, 3)),
        states=("vx", "vy", "vz"),
        inputs=("u_x", "u_y", "u_z"),
        outputs=("vx", "vy", "vz"),
        trim=trim,
    )
