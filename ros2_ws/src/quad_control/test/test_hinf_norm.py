"""Cross-checked H-infinity norms against closed-form cases (quad_control.synthesis.hinf_norm)."""

import math

import numpy as np
import pytest
import scipy.linalg

from quad_control.gains.design import StateSpace
from quad_control.synthesis.hinf_norm import HinfNormMismatch, hinf_norm, max_singular_value, peak_gain, sweep_peak

OMEGA, ZETA, GAIN = 3.0, 0.1, 2.0
PEAK = GAIN / (2.0 * ZETA * math.sqrt(1.0 - ZETA**2))  # resonance of k w^2 / (s^2 + 2 zeta w s + w^2)
PEAK_FREQUENCY = OMEGA * math.sqrt(1.0 - 2.0 * ZETA**2)


def second_order():
    a = np.array([[0.0, 1.0], [-(OMEGA**2), -2.0 * ZETA * OMEGA]])
    return a, np.array([[0.0], [GAIN * OMEGA**2]]), np.array([[1.0, 0.0]]), np.zeros((1, 1))


def random_stable(rng, n, p, m):
    """A stable random system with well-separated, mildly damped poles (seeded, no global RNG)."""
    poles = -rng.uniform(0.05, 2.0, n) + 0j
    k = n // 2
    poles[:k] = -rng.uniform(0.05, 0.5, k) + 1j * rng.uniform(0.5, 20.0, k)
    blocks = [np.array([[z.real, z.imag], [-z.imag, z.real]]) for z in poles[:k]] + [np.array([[z.real]]) for z in poles[2 * k :]]
    a = scipy.linalg.block_diag(*blocks)[:n, :n] if blocks else np.zeros((0, 0))
    t = rng.standard_normal((a.shape[0], a.shape[0]))
    a = t @ a @ np.linalg.inv(t)
    return a, rng.standard_normal((a.shape[0], m)), rng.standard_normal((p, a.shape[0])), rng.standard_normal((p, m)) * rng.integers(0, 2)


def test_resonance_matches_closed_form():
    result = hinf_norm(second_order())
    assert result.value == pytest.approx(PEAK, rel=1e-7)
    assert result.peak_frequency == pytest.approx(PEAK_FREQUENCY, rel=1e-5)
    assert result.library_value == pytest.approx(result.sweep_value, rel=1e-7)
    assert result.stable and result.order == result.minimal_order == 2
    assert result.value_db == pytest.approx(20 * math.log10(PEAK))


def test_first_order_peak_at_dc_and_feedthrough_peak_at_infinity():
    low = hinf_norm((np.array([[-4.0]]), np.array([[1.0]]), np.array([[2.0]]), np.zeros((1, 1))))  # 2 / (s + 4)
    assert low.value == pytest.approx(0.5, rel=1e-9) and low.peak_frequency == pytest.approx(0.0, abs=1e-6)
    high = hinf_norm((np.array([[-10.0]]), np.array([[1.0]]), np.array([[-9.0]]), np.ones((1, 1))))  # (s + 1) / (s + 10)
    assert high.value == pytest.approx(1.0, rel=1e-9) and high.peak_frequency == math.inf


def test_static_gain_is_its_largest_singular_value():
    d = np.array([[3.0, 0.0], [4.0, 0.0]])
    assert hinf_norm(StateSpace.gain(d)).value == pytest.approx(5.0)


def test_mimo_block_diagonal_takes_the_worst_channel():
    a2, b2, c2, d2 = second_order()
    a = scipy.linalg.block_diag(np.array([[-4.0]]), a2)
    b = scipy.linalg.block_diag(np.array([[1.0]]), b2)
    c = scipy.linalg.block_diag(np.array([[2.0]]), c2)
    assert hinf_norm((a, b, c, np.zeros((2, 2)))).value == pytest.approx(PEAK, rel=1e-7)


def test_non_minimal_realisation_gives_the_minimal_systems_norm():
    """Uncontrollable, unobservable and nearly cancelled stable states change nothing."""
    a2, b2, c2, d2 = second_order()
    a = scipy.linalg.block_diag(a2, [[-0.5]], [[-7.0]], [[-2.0]])
    a[2, 0] = 1.0  # state 2 is driven (by the input and the plant) but reaches no output
    b = np.vstack([b2, [[1.0]], [[0.0]], [[1e-9]]])
    c = np.hstack([c2, [[0.0, 3.0, 1e-9]]])  # state 3 is unreachable, state 4 nearly cancelled
    result = hinf_norm((a, b, c, d2))
    assert result.value == pytest.approx(PEAK, rel=1e-6)
    assert result.order == 5 and result.minimal_order < 5


def test_hidden_unstable_mode_makes_the_norm_infinite():
    """The transfer function is stable, the realisation is not: internal stability fails."""
    a2, b2, c2, d2 = second_order()
    a = scipy.linalg.block_diag(a2, [[0.3]])
    result = hinf_norm((a, np.vstack([b2, [[0.0]]]), np.hstack([c2, [[0.0]]]), d2))
    assert result.value == math.inf and not result.stable
    assert result.spectral_abscissa == pytest.approx(0.3)


def test_marginal_pole_counts_as_unstable():
    assert hinf_norm((np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)))).value == math.inf


def test_disagreement_between_library_and_sweep_raises(monkeypatch):
    import control

    real = control.linfnorm
    monkeypatch.setattr(control, "linfnorm", lambda sys, tol=1e-10: (1.5 * real(sys, tol)[0], real(sys, tol)[1]))
    with pytest.raises(HinfNormMismatch, match="relative gap"):
        hinf_norm(second_order())


def test_level_set_peak_matches_closed_form_whatever_the_hint():
    a, b, c, d = second_order()
    for hint in ((), (PEAK_FREQUENCY,), (0.1,), (50.0, 0.01)):
        peak = peak_gain(a, b, c, d, rtol=1e-9, hint=hint)
        assert peak.value == pytest.approx(PEAK, rel=1e-8)
        assert peak.frequency == pytest.approx(PEAK_FREQUENCY, rel=1e-3)
        assert any(abs(f / PEAK_FREQUENCY - 1.0) < 0.06 for f in peak.local_maxima)


def test_level_set_and_sweep_agree_on_random_systems():
    rng = np.random.default_rng(20240611)
    for _ in range(12):
        n, p, m = int(rng.integers(1, 12)), int(rng.integers(1, 4)), int(rng.integers(1, 4))
        a, b, c, d = random_stable(rng, n, p, m)
        exact = peak_gain(a, b, c, d, rtol=1e-10).value
        swept, omega = sweep_peak(a, b, c, d)
        assert swept <= exact * (1.0 + 1e-9)
        assert swept == pytest.approx(exact, rel=1e-4)
        at = max_singular_value(a, b, c, d, [omega])[0] if np.isfinite(omega) else np.linalg.norm(d, 2)
        assert at == pytest.approx(swept, rel=1e-12)


def test_rejects_discrete_time_and_non_finite_input():
    with pytest.raises(ValueError, match="continuous"):
        hinf_norm(StateSpace(np.array([[0.5]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), dt=0.1))
    with pytest.raises(ValueError, match="non-finite"):
        hinf_norm((np.array([[np.nan]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1))))
