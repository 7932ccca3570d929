"""Runtime of a switched output-feedback controller with bumpless re-initialisation (seed 6.5).

Each mode has a discrete controller ``x+ = A_k x + B_k e, u = C_k x + D_k e`` at
the control rate. Switching from mode i to mode j at a sample with error e
either keeps the controller state (the assumption of the dwell-time theorems,
Remark 4: the controllers share one state) or re-initialises it by eq. (6.61)::

    x_j = C_j^+ (C_i x_i + D_i e - D_j e)

so the control output does not jump (C_j^+ is the Moore-Penrose inverse; the
seed's right inverse C'(CC')^-1 when C_j has full row rank). Remark 6: the
re-initialisation improves the transient but voids the dwell-time guarantee.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from quad_control.synthesis.design import StateSpace


class SwitchedController:
    """Mode-switched discrete LTI controller.

    Parameters
    ----------
    controllers : mapping of str to StateSpace
        Discrete controllers per mode, all with the same input and output sizes
        and one sample time.
    mode : str
        Initial mode.
    reinitialise : bool
        Apply (6.61) at each switch; otherwise keep the state (then every mode
        must have the same order).
    """

    def __init__(self, controllers: Mapping[str, StateSpace], mode: str, reinitialise: bool = True) -> None:
        if not controllers:
            raise ValueError("SwitchedController: no controllers")
        shapes = {c.shape for c in controllers.values()}
        steps = {c.dt for c in controllers.values()}
        if len(shapes) != 1:
            raise ValueError(f"SwitchedController: controllers map different input/output sizes {sorted(shapes)}")
        if len(steps) != 1 or None in steps:
            raise ValueError(f"SwitchedController: expected discrete controllers with one sample time, got {sorted(map(str, steps))}")
        if not reinitialise and len({c.order for c in controllers.values()}) != 1:
            raise ValueError("SwitchedController: without re-initialisation every mode must have the same order (shared state)")
        if mode not in controllers:
            raise ValueError(f"SwitchedController: unknown mode {mode!r}; modes are {sorted(controllers)}")
        self.controllers = dict(controllers)
        self.reinitialise = reinitialise
        self.dt = steps.pop()
        self._pinv = {m: np.linalg.pinv(c.c) for m, c in self.controllers.items()}
        self.mode = mode
        self.state = np.zeros(self.controllers[mode].order)
        self.switches = 0

    def output(self, error: Sequence[float]) -> np.ndarray:
        """u = C x + D e of the active mode, without advancing."""
        k = self.controllers[self.mode]
        return k.c @ self.state + k.d @ np.asarray(error, dtype=float)

    def step(self, error: Sequence[float]) -> np.ndarray:
        """Output for this sample's error e, then advance the state one sample."""
        e = np.asarray(error, dtype=float)
        k = self.controllers[self.mode]
        u = k.c @ self.state + k.d @ e
        self.state = k.a @ self.state + k.b @ e
        return u

    def switch(self, mode: str, error: Sequence[float]) -> None:
        """Make `mode` active at this sample (before :meth:`step`), re-initialising per (6.61)."""
        if mode not in self.controllers:
            raise ValueError(f"SwitchedController.switch: unknown mode {mode!r}; modes are {sorted(self.controllers)}")
        if mode == self.mode:
            return
        if self.reinitialise:
            e = np.asarray(error, dtype=float)
            old, new = self.controllers[self.mode], self.controllers[mode]
            u_old = old.c @ self.state + old.d @ e
            self.state = self._pinv[mode] @ (u_old - new.d @ e)
        self.mode = mode
        self.switches += 1
