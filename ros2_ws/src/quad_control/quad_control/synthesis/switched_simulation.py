"""Exact simulation of the switched linear systems of seed section 6.4, (6.26) and (6.36)-(6.37).

Matrix exponentials per constant piece under a switching schedule (:func:`periodic_schedule`),
with V(t) from a certificate (:mod:`quad_control.gains.switching_certificates`), so a user can
see V fall from switch to switch (Theorem 6.4.1), stay under the envelope of Lemma 6.4.1
(:meth:`~quad_control.gains.switching_certificates.AverageDwellTimeCertificate.envelope`), and
switching that violates the bound diverge on a designed counterexample. Offline analysis: no
flight uses it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from quad_control.gains.switching_certificates import as_loops, as_matrices


@dataclass(frozen=True, eq=False)
class SwitchedTrajectory:
    """A simulated trajectory of (6.26) / (6.36), exact (matrix exponentials per constant piece).

    Attributes
    ----------
    t : numpy.ndarray, shape (K,)
        Times [s]: the sample grid plus every plant switching instant.
    x : numpy.ndarray, shape (K, n)
        Closed-loop state.
    plant_mode, controller_mode : numpy.ndarray of int, shape (K,)
        sigma(t) and sigma(t - T_D), right-continuous.
    lyapunov : numpy.ndarray, shape (K,)
        V(t) = x' L_sigma(t) x with the plant mode's Lyapunov matrix (right-continuous).
    switch_times : numpy.ndarray, shape (k,)
        Plant switching instants in (0, t_end].
    """

    t: np.ndarray
    x: np.ndarray
    plant_mode: np.ndarray
    controller_mode: np.ndarray
    lyapunov: np.ndarray
    switch_times: np.ndarray

    def switch_count(self) -> np.ndarray:
        """Number of plant switches N(t) in (0, t] at every sample, shape (K,)."""
        return np.searchsorted(self.switch_times, self.t, side="right")


def periodic_schedule(n_modes: int, dwell_s: float, t_end_s: float, first_mode: int = 0) -> tuple[tuple[float, int], ...]:
    """Switching signal cycling through `n_modes` modes, each held `dwell_s` [s], until `t_end_s` [s].

    Returns
    -------
    tuple of (float, int)
        (switching time [s], new mode index), the first at t = 0.
    """
    if not (dwell_s > 0 and t_end_s > 0 and n_modes >= 1):
        raise ValueError(f"periodic_schedule: need n_modes >= 1, dwell_s > 0, t_end_s > 0; got {n_modes}, {dwell_s}, {t_end_s}")
    count = int(math.floor(t_end_s / dwell_s + 1e-9)) + 1
    return tuple((k * dwell_s, (first_mode + k) % n_modes) for k in range(count) if k * dwell_s < t_end_s)


def simulate_switched(
    matched: Sequence[np.ndarray],
    schedule: Sequence[tuple[float, int]],
    x0: np.ndarray,
    *,
    t_end_s: float,
    lyapunov: Sequence[np.ndarray],
    dt_s: float = 0.01,
    mismatched: Mapping[tuple[int, int], np.ndarray] | None = None,
    detection_delay_s: float = 0.0,
) -> SwitchedTrajectory:
    """Simulate dx/dt = A_{sigma(t), sigma(t - T_D)} x under a switching schedule.

    With ``detection_delay_s = 0`` this is (6.26); otherwise (6.36)-(6.37): after the
    plant switches to i, controller j = sigma(t - T_D) stays on for T_D (A_{i,j}).

    Parameters
    ----------
    matched : sequence of numpy.ndarray
        A_i, each (n, n).
    schedule : sequence of (float, int)
        (time [s], plant mode) pairs, increasing times, the first at 0.
    x0 : numpy.ndarray, shape (n,)
    t_end_s : float
        Final time [s].
    lyapunov : sequence of numpy.ndarray
        L_i used for V(t) = x' L_sigma(t) x (a certificate's ``lyapunov``).
    dt_s : float
        Sample spacing [s].
    mismatched : mapping of (int, int) to numpy.ndarray, optional
        A_{i,j}; required when ``detection_delay_s > 0``.
    detection_delay_s : float
        T_D [s].

    Returns
    -------
    SwitchedTrajectory
    """
    loops = as_loops(matched, "matched")
    n = loops[0].shape[0]
    times = np.array([s[0] for s in schedule], float)
    modes = np.array([s[1] for s in schedule], int)
    if times.size == 0 or times[0] != 0.0 or np.any(np.diff(times) <= 0) or np.any((modes < 0) | (modes >= len(loops))):
        raise ValueError("simulate_switched: schedule must start at t = 0 with increasing times and mode indices < number of modes")
    if not (t_end_s > 0 and dt_s > 0 and detection_delay_s >= 0):
        raise ValueError(f"simulate_switched: need t_end_s > 0, dt_s > 0, detection_delay_s >= 0; got {t_end_s}, {dt_s}, {detection_delay_s}")
    if detection_delay_s > 0 and mismatched is None:
        raise ValueError("simulate_switched: detection_delay_s > 0 needs the mismatched loops A_ij")
    lyap = as_matrices(lyapunov, "simulate_switched.lyapunov")
    if len(lyap) != len(loops) or any(m.shape != (n, n) for m in lyap):
        raise ValueError(f"simulate_switched: expected {len(loops)} Lyapunov matrices of shape ({n}, {n})")
    pieces = dict(mismatched or {})
    pieces.update({(i, i): a for i, a in enumerate(loops)})

    def mode_at(t: float) -> int:
        return int(modes[np.searchsorted(times, t, side="right") - 1]) if t >= 0 else int(modes[0])

    switch_times = times[1:][times[1:] <= t_end_s]
    grid = np.unique(np.concatenate([np.arange(0.0, t_end_s + 0.5 * dt_s, dt_s), switch_times]))
    events = np.unique(np.concatenate([grid, switch_times + detection_delay_s]))
    events = events[events <= grid[-1]]
    x = np.asarray(x0, float).reshape(n)
    states, cache = {0.0: x.copy()}, {}
    for t_a, t_b in zip(events[:-1], events[1:]):
        key = (mode_at(t_a), mode_at(t_a - detection_delay_s), round(t_b - t_a, 12))
        if key not in cache:
            if key[:2] not in pieces:
                raise ValueError(f"simulate_switched: no closed loop for plant {key[0]} with controller {key[1]}")
            cache[key] = expm(pieces[key[:2]] * (t_b - t_a))
        x = cache[key] @ x
        states[float(t_b)] = x
    xs = np.array([states[float(t)] for t in grid])
    plant = np.array([mode_at(t) for t in grid])
    ctrl = np.array([mode_at(t - detection_delay_s) for t in grid])
    v = np.einsum("ki,kij,kj->k", xs, np.array(lyap)[plant], xs)
    return SwitchedTrajectory(grid, xs, plant, ctrl, v, switch_times)
