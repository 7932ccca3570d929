"""Mixed-sensitivity weights (seed 5.9)-(5.11) and the S/KS/T generalised plant (5.1)-(5.6).

Per output channel ``i`` the seed's first-order weights are

.. math::

    W_1(s) = \\frac{s/M_S + \\omega_{BS}^*}{s + \\omega_{BS}^* A_S}, \\qquad
    W_2 = \\text{const}, \\qquad
    W_3(s) = \\frac{s/\\omega_{BT}^* + 1/M_T}{A_T s/\\omega_{BT}^* + 1},

so ``|W_1|`` falls from ``1/A_S`` at DC to ``1/M_S`` at high frequency (``1/|W_1|``
bounds S), and ``|W_3|`` rises from ``1/M_T`` to ``1/A_T`` (``1/|W_3|`` bounds T).
``A_S, A_T > 0`` keep both weights proper and stable (the seed's rank-condition
remark below (5.12)).

The generalised plant is the one of python-control's ``augw`` (and MATLAB's
``augw``/``mixsyn``), with w the reference, u the plant input, v = w - y the
controller input and z = [W1 (w - y); W2 u; W3 y]; its closed loop with u = K v is
``[W1 S; W2 K S; W3 T]`` (5.6) and ``u = K (r - y)`` is the sign convention of
(6.24) / :func:`quad_control.gains.models.closed_loop_matrix`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from quad_control.gains.models import closed_loop_matrix
from quad_control.synthesis.hinf_norm import hinf_norm, spectral_abscissa
from quad_sim.linearisation import LinearModel


def _first_order(pole: float, residue: float, feedthrough: float) -> tuple[float, float, float, float]:
    """``residue / (s + pole) + feedthrough`` as (a, b, c, d) with |b| = |c| (balanced, well scaled for LMIs)."""
    gain = np.sqrt(abs(residue))
    return -pole, gain, float(np.sign(residue)) * gain, feedthrough


@dataclass(frozen=True)
class ChannelWeights:
    """First-order weights of one output channel (one row of seed Table 5.2).

    Attributes
    ----------
    a_s : float
        A_S > 0, ``1/|W1(0)|``: allowed steady-state sensitivity [-].
    a_t : float
        A_T > 0, ``1/|W3(inf)|``: allowed high-frequency complementary sensitivity [-].
    m_s : float
        M_S > 0, allowed peak of |S| [-].
    m_t : float
        M_T > 0, allowed peak of |T| [-].
    omega_bs : float
        omega*_BS > 0, bandwidth required of S [rad/s].
    omega_bt : float
        omega*_BT > 0, frequency above which T must roll off [rad/s].
    """

    a_s: float
    a_t: float
    m_s: float
    m_t: float
    omega_bs: float
    omega_bt: float

    def __post_init__(self) -> None:
        for name in ("a_s", "a_t", "m_s", "m_t", "omega_bs", "omega_bt"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"ChannelWeights.{name} = {value!r}: expected a finite number > 0")
            object.__setattr__(self, name, float(value))
        if self.a_s * self.m_s >= 1.0:
            raise ValueError(f"ChannelWeights: A_S M_S = {self.a_s * self.m_s} must be < 1 (|W1| must fall with frequency)")
        if self.a_t * self.m_t >= 1.0:
            raise ValueError(f"ChannelWeights: A_T M_T = {self.a_t * self.m_t} must be < 1 (|W3| must rise with frequency)")

    def w1(self) -> tuple[float, float, float, float]:
        """(a, b, c, d) of a balanced first-order realisation of W1 (5.9), scalars."""
        pole = self.omega_bs * self.a_s
        return _first_order(pole, self.omega_bs * (1.0 - self.a_s / self.m_s), 1.0 / self.m_s)

    def w3(self) -> tuple[float, float, float, float]:
        """(a, b, c, d) of a balanced first-order realisation of W3 (5.11), scalars."""
        pole = self.omega_bt / self.a_t
        return _first_order(pole, pole * (1.0 / self.m_t - 1.0 / self.a_t), 1.0 / self.a_t)

    def w1_response(self, omega: np.ndarray) -> np.ndarray:
        """W1(j omega), complex, same shape as `omega` [rad/s]."""
        s = 1j * np.asarray(omega, dtype=float)
        return (s / self.m_s + self.omega_bs) / (s + self.omega_bs * self.a_s)

    def w3_response(self, omega: np.ndarray) -> np.ndarray:
        """W3(j omega), complex, same shape as `omega` [rad/s]."""
        s = 1j * np.asarray(omega, dtype=float)
        return (s / self.omega_bt + 1.0 / self.m_t) / (self.a_t * s / self.omega_bt + 1.0)

    def as_dict(self) -> dict[str, float]:
        """The parameters under their Table 5.2 names (for gain-file settings)."""
        return {"A_S": self.a_s, "A_T": self.a_t, "M_S": self.m_s, "M_T": self.m_t, "omega_BS": self.omega_bs, "omega_BT": self.omega_bt}

    @classmethod
    def from_dict(cls, entry: Mapping[str, float]) -> ChannelWeights:
        """Inverse of :meth:`as_dict`; raises naming a missing or unknown key."""
        keys = {"A_S": "a_s", "A_T": "a_t", "M_S": "m_s", "M_T": "m_t", "omega_BS": "omega_bs", "omega_BT": "omega_bt"}
        unknown = sorted(set(entry) - set(keys))
        missing = sorted(set(keys) - set(entry))
        if unknown or missing:
            raise ValueError(f"channel weights {dict(entry)!r}: missing keys {missing}, unknown keys {unknown}")
        return cls(**{keys[k]: entry[k] for k in keys})


@dataclass(frozen=True)
class MixedSensitivityWeights:
    """W1 and W3 per output channel, W2 per input channel (diagonal weights).

    Attributes
    ----------
    channels : tuple of ChannelWeights
        One per plant output, in the model's output order.
    w2 : tuple of float
        Constant control weight per plant input [1/N for force inputs].
    """

    channels: tuple[ChannelWeights, ...]
    w2: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.channels or not all(isinstance(c, ChannelWeights) for c in self.channels):
            raise ValueError("MixedSensitivityWeights.channels: expected a non-empty tuple of ChannelWeights")
        w2 = tuple(float(v) for v in self.w2)
        if not w2 or not all(np.isfinite(v) and v > 0 for v in w2):
            raise ValueError(f"MixedSensitivityWeights.w2 = {self.w2!r}: expected positive finite numbers (D12 must have full rank)")
        object.__setattr__(self, "channels", tuple(self.channels))
        object.__setattr__(self, "w2", w2)

    @property
    def order(self) -> int:
        """Number of weight states (one for W1 and one for W3 per channel)."""
        return 2 * len(self.channels)


def weights_from_spec(channels: Sequence[Mapping[str, float]], w2: float | Sequence[float], n_inputs: int) -> MixedSensitivityWeights:
    """Weights from a spec: Table 5.2-style dicts per output and a scalar or per-input W2."""
    w2_values = (float(w2),) * n_inputs if np.isscalar(w2) else tuple(float(v) for v in w2)
    if len(w2_values) != n_inputs:
        raise ValueError(f"w2 = {w2!r}: expected a scalar or {n_inputs} values, one per plant input")
    return MixedSensitivityWeights(tuple(ChannelWeights.from_dict(c) for c in channels), w2_values)


#: Seed Table 5.2 (roll, pitch, yaw, height), W2 = 1 on every rotor force.
TABLE_5_2: dict[str, dict[str, float]] = {
    "phi": {"A_S": 3e-4, "A_T": 0.05, "M_S": 2.0, "M_T": 2.0, "omega_BS": 1.0, "omega_BT": 10.0},
    "theta": {"A_S": 3e-4, "A_T": 0.05, "M_S": 2.0, "M_T": 2.0, "omega_BS": 0.25, "omega_BT": 10.0},
    "psi": {"A_S": 3e-4, "A_T": 0.05, "M_S": 2.0, "M_T": 2.0, "omega_BS": 0.8, "omega_BT": 10.0},
    "z": {"A_S": 3e-4, "A_T": 0.05, "M_S": 2.0, "M_T": 2.0, "omega_BS": 3.0, "omega_BT": 10.0},
}
TABLE_5_2_W2 = 1.0


@dataclass(frozen=True)
class GeneralisedPlant:
    """Generalised plant P (5.3): inputs [w; u], outputs [z; v], ``D22 = 0``.

    The first `n_loop` states are the plant's; the others (weights) are outside
    the feedback loop: u does not reach them directly and v does not see them,
    so the closed-loop eigenvalues are those of the plant/controller loop plus
    the (fixed, stable) weight poles. :meth:`loop` returns that loop.

    Attributes
    ----------
    a : numpy.ndarray, shape (n, n)
    b1, b2 : numpy.ndarray, shapes (n, n_w), (n, n_u)
    c1, c2 : numpy.ndarray, shapes (n_z, n), (n_v, n)
    d11, d12, d21 : numpy.ndarray, shapes (n_z, n_w), (n_z, n_u), (n_v, n_w)
    n_loop : int
        Number of leading states inside the feedback loop.
    """

    a: np.ndarray
    b1: np.ndarray
    b2: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    d11: np.ndarray
    d12: np.ndarray
    d21: np.ndarray
    n_loop: int

    def __post_init__(self) -> None:
        mats = {k: np.array(getattr(self, k), dtype=float, ndmin=2) for k in ("a", "b1", "b2", "c1", "c2", "d11", "d12", "d21")}
        n = mats["a"].shape[0]
        n_w, n_u = mats["b1"].shape[1], mats["b2"].shape[1]
        n_z, n_v = mats["c1"].shape[0], mats["c2"].shape[0]
        expected = {"a": (n, n), "b1": (n, n_w), "b2": (n, n_u), "c1": (n_z, n), "c2": (n_v, n), "d11": (n_z, n_w), "d12": (n_z, n_u), "d21": (n_v, n_w)}
        for key, mat in mats.items():
            if mat.shape != expected[key]:
                raise ValueError(f"GeneralisedPlant.{key}: expected shape {expected[key]}, got {mat.shape}")
            if not np.all(np.isfinite(mat)):
                raise ValueError(f"GeneralisedPlant.{key} has non-finite entries")
            mat.setflags(write=False)
            object.__setattr__(self, key, mat)
        k = self.n_loop
        if not 0 < k <= n:
            raise ValueError(f"GeneralisedPlant.n_loop = {k}: expected 1..{n}")
        if np.any(mats["a"][:k, k:]) or np.any(mats["b2"][k:]) or np.any(mats["c2"][:, k:]):
            raise ValueError("GeneralisedPlant: the weight states (after n_loop) must lie outside the loop (A[:k, k:], B2[k:], C2[:, k:] zero)")

    @property
    def order(self) -> int:
        """Number of states n."""
        return self.a.shape[0]

    @property
    def dims(self) -> tuple[int, int, int, int]:
        """(n_w, n_u, n_z, n_v)."""
        return self.b1.shape[1], self.b2.shape[1], self.c1.shape[0], self.c2.shape[0]

    def loop(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, B2, C2) of the loop states only: the plant as the controller sees it (u -> v)."""
        k = self.n_loop
        return self.a[:k, :k], self.b2[:k], self.c2[:, :k]

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of P as one system: inputs [w; u], outputs [z; v] (the form SLICOT and ``augw`` use)."""
        b = np.hstack([self.b1, self.b2])
        c = np.vstack([self.c1, self.c2])
        n_v, n_u = self.c2.shape[0], self.b2.shape[1]
        d = np.block([[self.d11, self.d12], [self.d21, np.zeros((n_v, n_u))]])
        return self.a, b, c, d

    def closed_loop(self, ak: np.ndarray, bk: np.ndarray, ck: np.ndarray, dk: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of F_l(P, K) (5.2) with ``u = K v``; states [plant/weights, controller]."""
        a = np.block([[self.a + self.b2 @ dk @ self.c2, self.b2 @ ck], [bk @ self.c2, ak]])
        b = np.vstack([self.b1 + self.b2 @ dk @ self.d21, bk @ self.d21])
        c = np.hstack([self.c1 + self.d12 @ dk @ self.c2, self.d12 @ ck])
        d = self.d11 + self.d12 @ dk @ self.d21
        return a, b, c, d


def mixed_sensitivity_plant(model: LinearModel, weights: MixedSensitivityWeights) -> GeneralisedPlant:
    """S/KS/T generalised plant of `model` (seed 5.6), states [plant, W1 per output, W3 per output].

    Parameters
    ----------
    model : LinearModel
        Strictly proper plant ``G = C (sI - A)^{-1} B`` (its D must be zero).
    weights : MixedSensitivityWeights
        One channel per model output, one W2 entry per model input.

    Returns
    -------
    GeneralisedPlant
        Inputs [w (n_y); u (n_u)], outputs [z1 = W1 e (n_y); z2 = W2 u (n_u); z3 = W3 y (n_y); v = e (n_y)]
        with e = w - y.
    """
    a_g, b_g, c_g = (np.asarray(m, dtype=float) for m in (model.a, model.b, model.c))
    n_g, n_u, n_y = a_g.shape[0], b_g.shape[1], c_g.shape[0]
    if np.any(model.d):
        raise ValueError("mixed_sensitivity_plant: the plant must be strictly proper (D = 0)")
    if len(weights.channels) != n_y or len(weights.w2) != n_u:
        raise ValueError(f"mixed_sensitivity_plant: weights for {len(weights.channels)} outputs / {len(weights.w2)} inputs, plant has {n_y} / {n_u}")
    w1 = np.array([c.w1() for c in weights.channels])  # rows (a, b, c, d)
    w3 = np.array([c.w3() for c in weights.channels])
    n = n_g + 2 * n_y
    g, s1, s3 = slice(0, n_g), slice(n_g, n_g + n_y), slice(n_g + n_y, n)
    a = np.zeros((n, n))
    a[g, g] = a_g
    a[s1, s1] = np.diag(w1[:, 0])
    a[s1, g] = -np.diag(w1[:, 1]) @ c_g  # W1 is driven by e = w - y
    a[s3, s3] = np.diag(w3[:, 0])
    a[s3, g] = np.diag(w3[:, 1]) @ c_g  # W3 is driven by y
    b1 = np.zeros((n, n_y))
    b1[s1] = np.diag(w1[:, 1])
    b2 = np.zeros((n, n_u))
    b2[g] = b_g
    n_z = 2 * n_y + n_u
    c1 = np.zeros((n_z, n))
    c1[:n_y, s1] = np.diag(w1[:, 2])
    c1[:n_y, g] = -np.diag(w1[:, 3]) @ c_g
    c1[n_y + n_u :, s3] = np.diag(w3[:, 2])
    c1[n_y + n_u :, g] = np.diag(w3[:, 3]) @ c_g
    d11 = np.zeros((n_z, n_y))
    d11[:n_y] = np.diag(w1[:, 3])
    d12 = np.zeros((n_z, n_u))
    d12[n_y : n_y + n_u] = np.diag(weights.w2)
    c2 = np.zeros((n_y, n))
    c2[:, g] = -c_g
    return GeneralisedPlant(a=a, b1=b1, b2=b2, c1=c1, c2=c2, d11=d11, d12=d12, d21=np.eye(n_y), n_loop=n_g)


def sensitivities(model: LinearModel, controller) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Realisations (A, B, C, D) of the output sensitivity S = (I + G K)^-1 and of T = I - S.

    The loop is ``u = K (r - y)`` (:func:`quad_control.gains.models.closed_loop_matrix`
    convention); S maps r to e = r - y and T maps r to y. States [plant, controller].
    """
    a = closed_loop_matrix(model, controller)
    b = np.vstack([model.b @ controller.d, controller.b])
    c = np.hstack([model.c, np.zeros((model.c.shape[0], controller.order))])
    n_y = model.c.shape[0]
    return (a, b, -c, np.eye(n_y)), (a, b, c, np.zeros((n_y, n_y)))


def loop_report(model: LinearModel, weights: MixedSensitivityWeights, controller) -> dict[str, float]:
    """Cross-checked numbers of one closed loop: J_inf (5.6), the S and T peaks, the loop decay.

    Returns
    -------
    dict
        ``order``, ``hinf_norm`` [-] and ``hinf_peak_frequency_rad_s``, ``s_peak_db``
        and ``s_peak_frequency_rad_s``, ``t_peak_db`` and ``t_peak_frequency_rad_s``,
        ``loop_spectral_abscissa`` [1/s].

    Raises
    ------
    ArithmeticError
        If the plant/controller loop is not internally stable.
    """
    alpha = spectral_abscissa(closed_loop_matrix(model, controller))
    if not alpha < 0.0:
        raise ArithmeticError(f"loop_report: closed loop unstable (spectral abscissa {alpha:.3g} 1/s)")
    plant = mixed_sensitivity_plant(model, weights)
    j = hinf_norm(plant.closed_loop(controller.a, controller.b, controller.c, controller.d))
    s_sys, t_sys = sensitivities(model, controller)
    s, t = hinf_norm(s_sys), hinf_norm(t_sys)
    return {
        "order": float(controller.order),
        "hinf_norm": j.value,
        "hinf_peak_frequency_rad_s": j.peak_frequency,
        "s_peak_db": s.value_db,
        "s_peak_frequency_rad_s": s.peak_frequency,
        "t_peak_db": t.value_db,
        "t_peak_frequency_rad_s": t.peak_frequency,
        "loop_spectral_abscissa": alpha,
    }
