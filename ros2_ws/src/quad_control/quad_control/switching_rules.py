"""State-dependent switching rules of seed chapter 7 (pure functions for the runtime controller).

- min-switching (7.12)/(7.69): ``sigma(x) = argmin_i x' P_i x``;
- relaxed min-switching (7.28)/(7.75): keep the active index i while
  ``x' P_i x <= mu min_j x' P_j x``, otherwise switch to the argmin;
- output feedback (7.42): the same rules on the controller state x_K with the
  matrices ``Y^_i = V' (Y - X_i^-1)^-1 V`` (certificates ``switching/<mode>``).

Ties go to the lowest index, so the rules are deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def lyapunov_values(x: np.ndarray, matrices: Sequence[np.ndarray]) -> np.ndarray:
    """``[x' P_1 x, ..., x' P_N x]`` for a state `x` (n,) and N symmetric (n, n) matrices."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or not matrices:
        raise ValueError(f"lyapunov_values: expected a state vector and at least one matrix, got x {x.shape}, {len(matrices)} matrices")
    values = []
    for k, p in enumerate(matrices):
        p = np.asarray(p, dtype=float)
        if p.shape != (x.size, x.size):
            raise ValueError(f"lyapunov_values: matrix {k} has shape {p.shape}, the state has {x.size} entries")
        values.append(float(x @ p @ x))
    return np.array(values)


def min_switching(x: np.ndarray, matrices: Sequence[np.ndarray]) -> int:
    """Seed (7.12): index (0-based) of the smallest ``x' P_i x``."""
    return int(np.argmin(lyapunov_values(x, matrices)))


def relaxed_min_switching(x: np.ndarray, matrices: Sequence[np.ndarray], active: int, mu: float) -> int:
    """Seed (7.28): the index to use now, given the `active` one (0-based) and ``mu >= 1``.

    The active index is kept while ``x' P_active x <= mu min_j x' P_j x``; then the
    rule switches to the argmin, so every switch lowers the Lyapunov value by the
    factor mu at least (this is what reduces chattering). ``mu = 1`` is min-switching
    with hysteresis only on exact ties.
    """
    if not (np.isfinite(mu) and mu >= 1.0):
        raise ValueError(f"relaxed_min_switching: mu = {mu!r}, expected a finite value >= 1")
    values = lyapunov_values(x, matrices)
    if not 0 <= active < values.size:
        raise ValueError(f"relaxed_min_switching: active = {active!r}, expected 0..{values.size - 1}")
    if values[active] <= mu * values.min():
        return int(active)
    return int(np.argmin(values))
