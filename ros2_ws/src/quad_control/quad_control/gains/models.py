"""The plant's linear design models, all derived from quad_sim's plant code: what a gain file is designed for.

Nothing here is typed by hand: each model is a selection of the numerical
Jacobian of :mod:`quad_sim.dynamics` (see :mod:`quad_sim.linearisation`), so a
change of vehicle parameters changes every design model consistently. The faulty
motor is a parameter everywhere (the seed uses motor 3).

:data:`MODELS` maps a model name (stored in each gain file) to its function;
the gain-file loader (:mod:`quad_control.gains.gainfile`) rebuilds the model from
the name, its arguments and the vehicle parameters and re-checks the stored
controllers against it; :mod:`quad_control.synthesis` designs for the same models.

Chapter 7's plant: the time-varying loss of effectiveness (LOE) of one motor is the
polytope (7.2) with two vertices Omega_1 = I (healthy) and Omega_2 = diag(k) with
k_f = 0.5 on the faulty motor (seed 7.2: k_{3,1} = 1, k_{3,2} = 0.5), ``B_j = B
diag(Omega_j)`` with A common (:func:`vertex_effectiveness`). State feedback (7.5.1,
7.5.2) uses the rotational model augmented with the integrals of the attitude errors,
(7.83)/(7.84) (:func:`integral_augmented`)::

    x~ = [phi theta psi p q r  e_phi e_theta e_psi]   (e = integral of (r_ref - angle))
    A~ = [[A, 0], [-[I3 0], 0]],  B~_j = [B_j; 0],  H~ = [H; 0]

Output feedback (7.5.4) uses the plain 6-state model, y = [phi theta psi]. The
performance weights of the chapter-7 designs are synthesis's
(:mod:`quad_control.synthesis.augmented_model`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from quad_sim.linearisation import (
    LinearModel,
    attitude_altitude_model,
    reduced_rotational_model,
    rotational_model,
    translational_model,
)
from quad_sim.params import VehicleParams

ANGLES = ("phi", "theta", "psi")
INTEGRAL_STATES = ("int_e_phi", "int_e_theta", "int_e_psi")


class StateMatrices(Protocol):
    """Anything with the matrices of ``x' = A x + B u, y = C x + D u``: a plant (``LinearModel``) or a controller (``StateSpace``).

    Shapes (n, n), (n, m), (p, n), (p, m).
    """

    @property
    def a(self) -> np.ndarray: ...
    @property
    def b(self) -> np.ndarray: ...
    @property
    def c(self) -> np.ndarray: ...
    @property
    def d(self) -> np.ndarray: ...


@dataclass(frozen=True)
class ModeSet:
    """Linear models of one plant in each operating mode (or polytope vertex).

    Attributes
    ----------
    name : str
        Model name (key of :data:`MODELS`).
    modes : tuple of str
        Mode names, e.g. ``("healthy", "faulty")``.
    models : tuple of LinearModel
        One per mode, same state/input/output dimensions.
    """

    name: str
    modes: tuple[str, ...]
    models: tuple[LinearModel, ...]

    def __post_init__(self) -> None:
        if len(self.modes) != len(self.models) or not self.modes:
            raise ValueError(f"ModeSet {self.name}: {len(self.modes)} mode names for {len(self.models)} models")
        shapes = {(m.a.shape, m.b.shape, m.c.shape) for m in self.models}
        if len(shapes) != 1:
            raise ValueError(f"ModeSet {self.name}: modes have different dimensions {sorted(shapes)}")

    def __getitem__(self, mode: str) -> LinearModel:
        return self.models[self.modes.index(mode)]


def _lost(motor: int) -> tuple[float, ...]:
    if motor not in (1, 2, 3, 4):
        raise ValueError(f"faulty_motor = {motor!r}: expected 1..4")
    return tuple(0.0 if i == motor - 1 else 1.0 for i in range(4))


def attitude_altitude(params: VehicleParams) -> ModeSet:
    """Seed (5.43)-(5.45): [phi theta psi z p q r vz], outputs [phi theta psi z], at hover."""
    return ModeSet("attitude_altitude", ("healthy",), (attitude_altitude_model(params),))


def iloc_rotational(params: VehicleParams, faulty_motor: int = 3) -> ModeSet:
    """Seed (6.5)/(6.6): [phi theta psi p q r] -> [phi theta psi]; faulty = no control of one motor."""
    return ModeSet(
        "iloc_rotational",
        ("healthy", "faulty"),
        (rotational_model(params), rotational_model(params, effectiveness=_lost(faulty_motor))),
    )


def ilom_rotational(params: VehicleParams, faulty_motor: int = 3) -> ModeSet:
    """Seed (6.8)-(6.11): [phi theta p q r] -> [phi theta r]; faulty = motor lost, spinning at r_eq."""
    return ModeSet(
        "ilom_rotational",
        ("healthy", "faulty"),
        (reduced_rotational_model(params), reduced_rotational_model(params, lost_motor=faulty_motor)),
    )


def translational(params: VehicleParams) -> ModeSet:
    """Seed (6.15)/(6.16): world velocities driven by the virtual inputs."""
    return ModeSet("translational", ("healthy",), (translational_model(params),))


# --- chapter 7: the LOE polytope (7.2) and its integral augmentation (7.83) -------------


def vertex_effectiveness(faulty_motor: int, effectiveness: float) -> tuple[float, ...]:
    """Diagonal of Omega_2 (7.2): 1 for every motor, `effectiveness` for `faulty_motor` (1..4)."""
    if faulty_motor not in (1, 2, 3, 4):
        raise ValueError(f"faulty_motor = {faulty_motor!r}: expected 1..4")
    if not (0.0 <= effectiveness < 1.0):
        raise ValueError(f"degraded_effectiveness = {effectiveness!r}: expected a value in [0, 1) (1 is the healthy vertex)")
    return tuple(float(effectiveness) if i == faulty_motor - 1 else 1.0 for i in range(4))


def integral_augmented(model: LinearModel) -> LinearModel:
    """Append the integrals of the attitude errors to a rotational model, seed (7.83).

    Parameters
    ----------
    model : LinearModel
        States ``[phi theta psi p q r]`` (shapes (6, 6), (6, 4)).

    Returns
    -------
    LinearModel
        9 states ``[phi theta psi p q r int_e_phi int_e_theta int_e_psi]`` with
        ``d/dt int_e = r_ref - angles`` (r_ref = 0 in the design), full-state
        output (C = I9), same inputs and trim.
    """
    if model.states[:3] != ANGLES or model.a.shape != (6, 6):
        raise ValueError(f"integral_augmented: expected states (phi, theta, psi, p, q, r), got {model.states}")
    n, m = 9, model.b.shape[1]
    a = np.zeros((n, n))
    a[:6, :6] = model.a
    a[6:, :3] = -np.eye(3)
    b = np.zeros((n, m))
    b[:6] = model.b
    states = tuple(model.states) + INTEGRAL_STATES
    return LinearModel(a=a, b=b, c=np.eye(n), d=np.zeros((n, m)), states=states, inputs=model.inputs, outputs=states, trim=model.trim)


def ch7_rotational(params: VehicleParams, faulty_motor: int = 3, degraded_effectiveness: float = 0.5) -> ModeSet:
    """Seed (7.2)/(7.92): LOE polytope of [phi theta psi p q r] -> [phi theta psi]; vertex 2 has k = 0.5 on one motor."""
    return ModeSet(
        "ch7_rotational",
        ("healthy", "degraded"),
        (rotational_model(params), rotational_model(params, effectiveness=vertex_effectiveness(faulty_motor, degraded_effectiveness))),
    )


def ch7_augmented_rotational(params: VehicleParams, faulty_motor: int = 3, degraded_effectiveness: float = 0.5) -> ModeSet:
    """Seed (7.83)/(7.84): :func:`ch7_rotational` plus integrated attitude errors, full-state output (9 states)."""
    base = ch7_rotational(params, faulty_motor, degraded_effectiveness)
    return ModeSet("ch7_augmented_rotational", base.modes, tuple(integral_augmented(m) for m in base.models))


MODELS: dict[str, Callable[..., ModeSet]] = {
    "attitude_altitude": attitude_altitude,
    "iloc_rotational": iloc_rotational,
    "ilom_rotational": ilom_rotational,
    "translational": translational,
    "ch7_rotational": ch7_rotational,
    "ch7_augmented_rotational": ch7_augmented_rotational,
}


def build_model(name: str, params: VehicleParams | None = None, **kwargs: Any) -> ModeSet:
    """Build model `name` with `kwargs` for vehicle `params` (Table 4.1 by default)."""
    if name not in MODELS:
        raise KeyError(f"unknown model {name!r}; known: {sorted(MODELS)}")
    return MODELS[name](params or VehicleParams(), **kwargs)


def closed_loop_matrix(plant: StateMatrices, controller: StateMatrices, negative_feedback: bool = True) -> np.ndarray:
    """Evolution matrix of plant + output-feedback controller, seed (6.24).

    With ``u = -(C_k x_k + D_k y)``-style sign convention of (6.24) when
    `negative_feedback` (controller input e = r - y), else ``u = C_k x_k + D_k y``.
    State order: plant states then controller states.
    """
    a, b, c = plant.a, plant.b, plant.c
    ak, bk, ck, dk = controller.a, controller.b, controller.c, controller.d
    s = -1.0 if negative_feedback else 1.0
    top = np.hstack([a + s * b @ dk @ c, b @ ck])
    bottom = np.hstack([s * bk @ c, ak])
    return np.vstack([top, bottom])
