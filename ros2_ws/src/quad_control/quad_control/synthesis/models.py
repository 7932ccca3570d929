"""Plant models the designs are synthesised for, all derived from quad_sim's plant code.

Nothing here is typed by hand: each model is a selection of the numerical
Jacobian of :mod:`quad_sim.dynamics` (see :mod:`quad_sim.linearisation`), so a
change of vehicle parameters changes every design model consistently. The faulty
motor is a parameter everywhere (the seed uses motor 3).

:data:`MODELS` maps a model name (stored in each gain file) to its function;
a gain-file loader rebuilds the model from the name, its arguments and the
vehicle parameters and re-checks the stored controllers against it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from quad_sim.linearisation import (
    LinearModel,
    attitude_altitude_model,
    reduced_rotational_model,
    rotational_model,
    translational_model,
)
from quad_sim.params import VehicleParams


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


# --- chapter 7 models are registered below this line ---------------------------------

from quad_control.synthesis.augmented_model import integral_augmented, vertex_effectiveness  # noqa: E402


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


def build_model(name: str, params: VehicleParams | None = None, **kwargs) -> ModeSet:
    """Build model `name` with `kwargs` for vehicle `params` (Table 4.1 by default)."""
    if name not in MODELS:
        raise KeyError(f"unknown model {name!r}; known: {sorted(MODELS)}")
    return MODELS[name](params or VehicleParams(), **kwargs)


def closed_loop_matrix(plant: LinearModel, controller, negative_feedback: bool = True) -> np.ndarray:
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
