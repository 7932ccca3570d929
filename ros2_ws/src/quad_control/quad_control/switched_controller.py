"""Runtime of a switched output-feedback controller with bumpless re-initialisation (seed 6.5).

Each mode has a discrete controller ``x+ = A_k x + B_k e, u = C_k x + D_k e`` at
the control rate. Switching from mode i to mode j at a sample with error e
either keeps the controller state (the assumption of the dwell-time theorems,
Remark 4: the controllers share one state) or re-initialises it by eq. (6.61)::

    x_j = C_j^+ (C_i x_i + D_i e - D_j e)

so the control output does not jump (C_j^+ is the Moore-Penrose inverse; the
seed's right inverse C'(CC')^-1 when C_j has full row rank). Remark 6: the
re-initialisation improves the transient but voids the dwell-time guarantee.

:meth:`SwitchedController.step` runs per sample: written here with numpy
(:meth:`~SwitchedController._step_numpy`), it runs compiled
(:func:`quad_control.kernels.state_space_step`, the same numbers bit for bit) whenever
the kernels are on and numpy would multiply every mode's matrices through BLAS. The
chapter-6 inner loop's kernel (:func:`quad_control.kernels.inner_step`) does the switch
and the step within its own sample, from :attr:`SwitchedController.kernel_pack`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from quad_control import kernels
from quad_control.gains.design import StateSpace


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
        # Per mode: (A, B, C, D, the dgemv arguments of A, B, C, D, C^+) for the kernel; None runs the numpy form.
        self._compiled = None
        #: For :func:`quad_control.kernels.inner_step`, which switches (6.61) and steps in place: (every mode's A, B, C, D, C^+
        #: in one flat array, each one's dgemv arguments and offset in it (shape (modes, 5, 5)), the index of each mode);
        #: None when the kernels are off or the modes' orders differ (the re-initialised state would change size).
        self.kernel_pack: tuple[np.ndarray, np.ndarray, dict[str, int]] | None = None
        if kernels.ENABLED:
            calls = {m: kernels.calls_for(c.a, c.b, c.c, c.d, self._pinv[m]) for m, c in self.controllers.items()}
            if all(call is not None for call in calls.values()):
                self._compiled = {m: (c.a, c.b, c.c, c.d, calls[m]) for m, c in self.controllers.items()}
                self._scratch = np.empty(max(c.shape[0] + 2 * c.order for c in self.controllers.values()))
                if len({c.order for c in self.controllers.values()}) == 1:
                    self.kernel_pack = self._pack(calls)
        self.mode = mode
        self.state = np.zeros(self.controllers[mode].order)
        self.switches = 0

    def _pack(self, calls: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, dict[str, int]]:
        """:attr:`kernel_pack`: each matrix copied whole (C order, so its dgemv arguments hold) at a multiple of 8 entries."""
        matrices = [(m, j, x) for m, c in self.controllers.items() for j, x in enumerate((c.a, c.b, c.c, c.d, self._pinv[m]))]
        offsets, size = [], 0
        for _, _, x in matrices:
            offsets.append(size)
            size += -(-x.size // 8) * 8
        pack = np.zeros(size)
        table = np.zeros((len(self.controllers), 5, 5), dtype=np.int64)
        index = {m: k for k, m in enumerate(self.controllers)}
        for (m, j, x), offset in zip(matrices, offsets):
            pack[offset : offset + x.size] = x.ravel()
            table[index[m], j] = (*calls[m][j], offset)
        pack.setflags(write=False)
        table.setflags(write=False)
        return pack, table, index

    def output(self, error: Sequence[float]) -> np.ndarray:
        """u = C x + D e of the active mode, without advancing."""
        k = self.controllers[self.mode]
        return k.c @ self.state + k.d @ np.asarray(error, dtype=float)

    def step(self, error: Sequence[float]) -> np.ndarray:
        """Output for this sample's error e, then advance the state one sample (:attr:`state`, in place)."""
        e = np.ascontiguousarray(error, dtype=float)
        if self._compiled is None:
            return self._step_numpy(e)
        return kernels.state_space_step(*self._compiled[self.mode], self.state, e, self._scratch)

    def _step_numpy(self, e: np.ndarray) -> np.ndarray:
        """:meth:`step` readably: ``u = C x + D e``, ``x = A x + B e``."""
        k = self.controllers[self.mode]
        u = k.c @ self.state + k.d @ e
        self.state[:] = k.a @ self.state + k.b @ e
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

    def switched_by_kernel(self, mode: str) -> None:
        """Make `mode` active after :func:`quad_control.kernels.inner_step` switched to it (re-initialising :attr:`state` in place)."""
        self.mode = mode
        self.switches += 1
