"""Typed results of a synthesis: state-space controllers and the design record.

A :class:`Design` holds everything a gain file stores: the controllers per mode,
the model they were designed for, the numbers achieved beside the seed's, the
certificates (Lyapunov matrices, dwell times) and the settings that produced them.
Solver wall time is deliberately not part of it (it goes to the synthesis report),
so that re-running an unchanged design reproduces its gain file byte for byte.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from types import MappingProxyType
from typing import Any

import numpy as np


class DesignKind(Enum):
    """What a design's controllers are."""

    OUTPUT_FEEDBACK = "output_feedback"  # one dynamic controller (A, B, C, D)
    SWITCHED_OUTPUT_FEEDBACK = "switched_output_feedback"  # one dynamic controller per mode
    STATE_FEEDBACK = "state_feedback"  # u = K x (D only)
    SWITCHED_STATE_FEEDBACK = "switched_state_feedback"  # u = K_sigma x, sigma from Lyapunov matrices
    PI = "pi"  # outer-loop PI gains as a state-space controller


@dataclass(frozen=True)
class StateSpace:
    """A linear system ``x' = A x + B u, y = C x + D u`` (continuous, or discrete with step `dt`).

    A static gain K is ``StateSpace.gain(K)``: zero states, D = K.

    Attributes
    ----------
    a, b, c, d : numpy.ndarray
        Shapes (n, n), (n, m), (p, n), (p, m); stored read-only.
    dt : float or None
        Sample time [s] for a discrete system; None for continuous time.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    dt: float | None = None

    def __post_init__(self) -> None:
        mats = [np.array(m, dtype=float, ndmin=2) for m in (self.a, self.b, self.c, self.d)]
        a, b, c, d = mats
        if a.size == 0:
            a = a.reshape(0, 0)
        n = a.shape[0]
        p, m = d.shape
        b = b.reshape(n, m) if b.size == 0 else b
        c = c.reshape(p, n) if c.size == 0 else c
        expected = {"a": (n, n), "b": (n, m), "c": (p, n), "d": (p, m)}
        for name, mat in zip("abcd", (a, b, c, d)):
            if mat.shape != expected[name]:
                raise ValueError(f"StateSpace.{name}: expected shape {expected[name]}, got {mat.shape}")
            if not np.all(np.isfinite(mat)):
                raise ValueError(f"StateSpace.{name} has non-finite entries")
            mat.setflags(write=False)
        if self.dt is not None and not (np.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"StateSpace.dt = {self.dt!r}: expected a sample time > 0 s or None")
        for name, mat in zip("abcd", (a, b, c, d)):
            object.__setattr__(self, name, mat)

    @classmethod
    def gain(cls, k: np.ndarray, dt: float | None = None) -> StateSpace:
        """A static gain ``y = K u``."""
        k = np.array(k, dtype=float, ndmin=2)
        return cls(np.zeros((0, 0)), np.zeros((0, k.shape[1])), np.zeros((k.shape[0], 0)), k, dt)

    @property
    def order(self) -> int:
        """Number of states."""
        return int(self.a.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        """(outputs, inputs)."""
        return self.d.shape


def _frozen(mapping: Mapping[str, Any] | None) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping or {}))


@dataclass(frozen=True)
class Design:
    """One synthesised design, as stored in its gain file.

    Attributes
    ----------
    name : str
        Unique id, also the gain file's stem (e.g. ``ch7_switched_hinf_min``).
    kind : DesignKind
    description : str
        One line, with the seed section it implements.
    model : str
        Key of the plant model in :data:`quad_control.gains.models.MODELS`.
    model_args : mapping
        Arguments of that model function (e.g. ``{"faulty_motor": 3}``).
    modes : tuple of str
        Mode / vertex names, in the order of the model's list.
    controllers : mapping of str to StateSpace
        Controller per mode (a single-mode design uses one key), continuous time.
    discrete_controllers : mapping of str to StateSpace
        The same, discretised for the control rate (empty for designs not flown yet).
    achieved : mapping of str to float
        What the design reached (``gamma``, ``rho``, ``J``, ``hinf_norm``, ...).
    seed_reference : mapping of str to float
        The seed's reported value of the same quantities, where it gives one.
    certificates : mapping of str to array or float
        E.g. ``lyapunov/<mode>`` matrices, ``dwell_time_s``, ``average_dwell_time_s``.
    settings : mapping
        Everything that determined the result (weights, orders, gamma grids, seeds,
        solver tolerances, discretisation).
    solver : mapping
        Solver name, version and status (no timings).
    """

    name: str
    kind: DesignKind
    description: str
    model: str
    model_args: Mapping[str, Any]
    modes: tuple[str, ...]
    controllers: Mapping[str, StateSpace]
    discrete_controllers: Mapping[str, StateSpace] = field(default_factory=dict)
    achieved: Mapping[str, float] = field(default_factory=dict)
    seed_reference: Mapping[str, float] = field(default_factory=dict)
    certificates: Mapping[str, Any] = field(default_factory=dict)
    settings: Mapping[str, Any] = field(default_factory=dict)
    solver: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").isalnum() or not self.name.islower():
            raise ValueError(f"Design.name = {self.name!r}: expected lower-case letters, digits and '_'")
        missing = [m for m in self.modes if m not in self.controllers]
        extra = [m for m in self.controllers if m not in self.modes]
        if missing or extra or not self.modes:
            raise ValueError(f"Design {self.name}: controllers {list(self.controllers)} do not match modes {list(self.modes)}")
        if self.discrete_controllers and set(self.discrete_controllers) != set(self.modes):
            raise ValueError(f"Design {self.name}: discrete controllers {list(self.discrete_controllers)} do not match modes {list(self.modes)}")
        for attr in ("model_args", "controllers", "discrete_controllers", "achieved", "seed_reference", "certificates", "settings", "solver"):
            object.__setattr__(self, attr, _frozen(getattr(self, attr)))
