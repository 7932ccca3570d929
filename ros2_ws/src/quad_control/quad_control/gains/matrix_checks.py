"""Numpy predicates on symmetric matrices, for re-verifying stored certificates (no solver).

A certificate is trusted only after these hold on the matrices stored in a gain file
(:mod:`quad_control.synthesis.lmi` re-exports them for the synthesis side, which checks
its own solutions the same way).
"""

from __future__ import annotations

import numpy as np


def max_eig(m: np.ndarray) -> float:
    """Largest eigenvalue of the symmetric part of `m` (square, any units)."""
    m = np.asarray(m, dtype=float)
    return float(np.linalg.eigvalsh(0.5 * (m + m.T)).max())


def is_pd(m: np.ndarray, tol: float = 0.0) -> bool:
    """Whether `m` is symmetric (to 1e-9 relative) and positive definite beyond `tol`."""
    m = np.asarray(m, dtype=float)
    if m.ndim != 2 or m.shape[0] != m.shape[1]:
        return False
    scale = max(1.0, float(np.abs(m).max()))
    if np.abs(m - m.T).max() > 1e-9 * scale:
        return False
    return float(np.linalg.eigvalsh(m).min()) > tol
