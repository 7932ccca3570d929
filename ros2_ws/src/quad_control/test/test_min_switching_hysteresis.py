"""The hysteresis band on the chapter-7 min-switching rule: the rule, its certificate, and its refusals.

``MinSwitchingOptions.hysteresis = mu_h`` keeps the active gain i while
``x' P_i x <= mu_h min_j x' P_j x`` (the form of the relaxed rule (7.28), on any design).
It is flown only if :func:`~quad_control.gains.switching_certificates.verify_hysteresis_band`
certifies it for the design's P_i, K_i on the LOE polytope (each active V_i decays on its band:
the stability part of (7.29)/(7.77) at mu_h, S-procedure). The flights (fault-free switch rate,
heave loss) are quad_bringup/test/test_flight_ch7.py.
"""

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from quad_control import kernels
from quad_control.gains.catalogue import GAINS_DIR
from quad_control.gains.gainfile import load_gain_file
from quad_control.gains.models import build_model
from quad_control.gains.switching_certificates import (
    CertificateError,
    band_decay_rate,
    verify_hysteresis_band,
)
from quad_control.min_switching import MinSwitchingInnerLoop, MinSwitchingOptions
from quad_control.outer_loop import AttitudeSetpoint
from quad_control.switching_rules import lyapunov_values, min_switching, relaxed_min_switching
from quad_sim.params import VehicleParams

P = VehicleParams()
MIN_DESIGNS = ("ch7_switched_hinf_min", "ch7_switched_h2_min")
#: Bands the shipped thesis scenarios fly (scenarios/thesis/loe_{hinf,h2}_min.yaml), and a wide one.
BANDS = (1.1, 1.5, 10.0)


@pytest.fixture(scope="module")
def designs():
    return {name: load_gain_file(GAINS_DIR / f"{name}.yaml", P) for name in MIN_DESIGNS + ("ch7_switched_hinf_relaxed", "ch7_robust_h2_constant")}


def matrices(design):
    gains = [np.asarray(design.controllers[m].d) for m in design.modes]
    lyapunov = [np.asarray(design.certificates[f"lyapunov/{m}"]) for m in design.modes]
    vertices = [(v.a, v.b) for v in build_model(design.model, P, **dict(design.model_args)).models]
    return gains, lyapunov, vertices


def doctored(design, mode, p):
    """`design` with the Lyapunov matrix of `mode` replaced by `p` (nothing else re-checked)."""
    return dataclasses.replace(design, certificates={**design.certificates, f"lyapunov/{mode}": p})


# --- the certificate ------------------------------------------------------------------------


def test_band_decay_rate_is_the_exact_worst_rate_on_the_band():
    """Two modes: by the S-lemma the multiplier search finds the worst decay rate of V_i over its band itself.

    A toy (n = 2) whose V_1 = |x|^2 grows along x_2 and decays along x_1: it is certified on a
    band that excludes the growing direction and refused once the band reaches it; a brute-force
    scan of the band's directions gives the same rate.
    """
    a = np.array([[-1.0, 0.0], [0.0, 0.5]])  # V_1 = |x|^2: V_1' = -2 x1^2 + x2^2
    p1, p2 = np.eye(2), np.diag([1.0, 0.125])  # V_1 / V_2 = 1 along x1, 8 along x2: V_1's band reaches x2 at mu_h = 8

    def scanned(band):
        angles = np.linspace(0.0, np.pi, 200001)
        xs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        inside = np.einsum("ki,ij,kj->k", xs, p1, xs) <= band * np.einsum("ki,ij,kj->k", xs, p2, xs)
        rate = -np.einsum("ki,ij,kj->k", xs, a.T @ p1 + p1 @ a, xs) / np.einsum("ki,ij,kj->k", xs, p1, xs)
        return rate[inside].min()

    for band in (1.05, 1.5, 2.0, 4.0, 20.0):
        rate, tau = band_decay_rate(a, p1, [p2], band)
        assert rate == pytest.approx(scanned(band), abs=1e-4)
        # Worst rate (2 - s) / (1 + s) at the band's edge s = (x2 / x1)^2 = (mu_h - 1) / (1 - mu_h / 8); all directions from 8 on.
        edge = (band - 1.0) / (1.0 - band / 8.0) if band < 8.0 else np.inf
        assert rate == pytest.approx((2.0 - edge) / (1.0 + edge) if band < 8.0 else -1.0, abs=1e-6)
        assert (tau > 0.0) == (band < 8.0)  # V_1 alone (tau = 0) is no certificate: it grows along x2
    assert band_decay_rate(a, p1, [p2], 2.0)[0] > 0.0 > band_decay_rate(a, p1, [p2], 4.0)[0]  # certified up to mu_h = 2.4
    with pytest.raises(CertificateError, match="mu_h = 4 not certified: on vertex 0 gain 1"):
        verify_hysteresis_band([np.zeros((1, 2))] * 2, [p1, p2], [(a, np.zeros((2, 1)))], 4.0, ("1", "2"), "toy")


@pytest.mark.parametrize("name", MIN_DESIGNS)
def test_the_committed_min_designs_certify_the_shipped_bands(designs, name):
    """Whatever P_i the gain files hold: the bands flown must be certified (else the loader refuses them, below)."""
    gains, lyapunov, vertices = matrices(designs[name])
    rates = []
    for band in BANDS:
        certificate = verify_hysteresis_band(gains, lyapunov, vertices, band, designs[name].modes, name)
        assert certificate.band == band and certificate.decay_rate > 0.0
        assert set(certificate.rates) == {f"{m}@{j}" for m in designs[name].modes for j in range(len(vertices))}
        rates.append(certificate.decay_rate)
    assert all(wide <= narrow * (1.0 + 1e-9) for narrow, wide in zip(rates, rates[1:]))  # a wider band certifies less decay (or as much, to round-off)


@pytest.mark.parametrize("name", MIN_DESIGNS)
def test_a_doctored_lyapunov_matrix_is_refused(designs, name):
    design = designs[name]
    gains, lyapunov, vertices = matrices(design)
    bad = np.eye(9)  # positive definite, but not a Lyapunov function of these loops
    with pytest.raises(CertificateError, match=r"hysteresis band mu_h = 1.5 not certified: on vertex \d gain healthy"):
        verify_hysteresis_band(gains, [bad, lyapunov[1]], vertices, 1.5, design.modes, name)
    with pytest.raises(CertificateError, match="smallest eigenvalue"):
        verify_hysteresis_band(gains, [lyapunov[0], -lyapunov[1]], vertices, 1.5, design.modes, name)
    # The loop refuses the band on the doctored file, and flies the plain rule (the thesis's theorem, no new certificate) ...
    with pytest.raises(CertificateError, match=f"design {name}: hysteresis band"):
        MinSwitchingInnerLoop(doctored(design, "healthy", bad), P, MinSwitchingOptions(hysteresis=1.5))
    assert MinSwitchingInnerLoop(doctored(design, "healthy", bad), P).band_certificate is None
    # ... and flies the band on the committed one, with its certificate.
    loop = MinSwitchingInnerLoop(design, P, MinSwitchingOptions(hysteresis=1.5))
    assert loop.band == 1.5 and loop.band_certificate is not None and loop.band_certificate.decay_rate > 0.0


def test_bad_bands_are_refused(designs):
    gains, lyapunov, vertices = matrices(designs["ch7_switched_hinf_min"])
    for bad in (0.99, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="expected a finite value >= 1"):
            verify_hysteresis_band(gains, lyapunov, vertices, bad)
        with pytest.raises(ValueError, match="MinSwitchingOptions.hysteresis"):
            MinSwitchingOptions(hysteresis=bad)
    with pytest.raises(ValueError, match="MinSwitchingOptions.hysteresis"):
        MinSwitchingOptions(hysteresis=True)
    with pytest.raises(ValueError, match="constant rule does not switch"):
        MinSwitchingOptions(rule="constant", hysteresis=1.5)
    with pytest.raises(ValueError, match="constant gain"):
        MinSwitchingInnerLoop(designs["ch7_robust_h2_constant"], P, MinSwitchingOptions(hysteresis=1.5))


# --- the rule ----------------------------------------------------------------------------------


def setpoint():
    return AttitudeSetpoint(0.0, 0.0, P.mass * P.gravity, (0.0, 0.0, 0.0), False)


@pytest.mark.parametrize("band", [1.1, 1.5])
def test_the_band_keeps_the_active_gain_inside_it_and_switches_outside(designs, band):
    loop = MinSwitchingInnerLoop(designs["ch7_switched_h2_min"], P, MinSwitchingOptions(hysteresis=band))
    rng = np.random.default_rng(3)
    scale = np.array([0.05, 0.05, 0.05, 0.3, 0.3, 0.3, 0.02, 0.02, 0.02])
    kept = switched = 0
    for _ in range(3000):
        x = rng.normal(size=9) * scale
        active = int(rng.integers(2))
        loop.active = active
        values = lyapunov_values(x, loop.lyapunov)
        chosen = loop.select(x)[0]
        assert chosen == relaxed_min_switching(x, loop.lyapunov, active, band)
        if values[active] <= band * values.min():
            assert chosen == active
            kept += chosen != min_switching(x, loop.lyapunov)
        else:  # a switch lowers V by the factor mu_h at least
            assert chosen == min_switching(x, loop.lyapunov) != active and values[chosen] * band < values[active]
            switched += 1
    assert kept > 30 and switched > 100  # 66 and 1400 kept-against-min and switches at 1.1


def test_no_band_is_the_plain_rule(designs):
    plain, unit = (MinSwitchingInnerLoop(designs["ch7_switched_hinf_min"], P, MinSwitchingOptions(hysteresis=h)) for h in (None, 1.0))
    assert plain.band == unit.band == 1.0 and plain.band_certificate is None
    relaxed = MinSwitchingInnerLoop(designs["ch7_switched_hinf_relaxed"], P)
    assert relaxed.band == relaxed.mu == 1.09 and relaxed.band_certificate is None  # the design's own theorem
    rng = np.random.default_rng(5)
    for _ in range(500):
        x = rng.normal(size=9) * 0.05
        plain.active = unit.active = int(rng.integers(2))
        assert plain.select(x)[0] == unit.select(x)[0] == min_switching(x, plain.lyapunov)


@pytest.mark.skipif(not kernels.ENABLED, reason="numpy's BLAS not bound: no compiled kernel to compare")
def test_compiled_and_readable_band_agree_and_switch_less(designs):
    """The kernel runs the band like the readable select(); on noise at the origin the band stops the chattering."""
    options = MinSwitchingOptions(hysteresis=1.5)
    compiled, readable = (MinSwitchingInnerLoop(designs["ch7_switched_h2_min"], P, options) for _ in range(2))
    readable._compiled = None
    plain = MinSwitchingInnerLoop(designs["ch7_switched_h2_min"], P)
    rng = np.random.default_rng(11)
    for k in range(3000):
        y = np.zeros(12)
        y[:6] = rng.normal(size=6) * np.array([0.005, 0.005, 0.005, 0.02, 0.02, 0.02])  # sensor-noise-sized, at hover
        assert compiled.step(setpoint(), y) == readable.step(setpoint(), y), k
        plain.step(setpoint(), y)
    assert compiled.switches == readable.switches < 0.1 * plain.switches and plain.switches > 50


@pytest.mark.parametrize("name", MIN_DESIGNS)
@pytest.mark.parametrize("band", [1.0, 1.1, 1.5])
def test_the_certified_decay_holds_along_the_banded_loop_for_a_varying_loss(designs, name, band):
    """The theorem, flown on its own model: x' = (A + B_lambda(t) K_sigma) x with the runtime rule picking sigma.

    The loss of effectiveness lambda(t) jumps every 50 ms between random points of the polytope
    (no noise, no rotor lag: the certificate's setting); each run starts on the gain of the larger V.
    V = x' P_sigma x never rises -- not at a switch (the rule lowers it by mu_h) and not between --
    and stays under exp(-alpha t) V(0). mu_h = 1 is the plain rule (7.12).
    """
    design = designs[name]
    loop = MinSwitchingInnerLoop(design, P, MinSwitchingOptions(hysteresis=band))
    gains, lyapunov, vertices = matrices(design)
    alpha = verify_hysteresis_band(gains, lyapunov, vertices, band).decay_rate
    step, hold = 1e-3, 50
    rng = np.random.default_rng(21)
    weights = np.linspace(0.0, 1.0, 5)  # lambda of the degraded vertex
    flows = {
        (i, k): scipy.linalg.expm(step * (vertices[0][0] + ((1.0 - w) * vertices[0][1] + w * vertices[1][1]) @ gains[i]))
        for i in range(2)
        for k, w in enumerate(weights)
    }
    switches = 0
    for trial in range(6):
        x = rng.normal(size=9) * np.array([0.1, 0.1, 0.1, 0.5, 0.5, 0.5, 0.05, 0.05, 0.05])
        loop.active = 1 - min_switching(x, lyapunov)
        v0 = previous = float(x @ lyapunov[loop.active] @ x)
        for n in range(2000):
            if n % hold == 0:
                k = int(rng.integers(len(weights)))
            index, values = loop.select(x)
            switches += index != loop.active
            loop.active = index
            v = values[index]
            assert v <= previous * (1.0 + 1e-9), (trial, n)  # never rises
            assert v <= v0 * np.exp(-alpha * n * step) * (1.0 + 1e-6), (trial, n)  # the certified rate
            previous = v
            x = flows[(index, k)] @ x
    # Switches happened, so the jumps were checked: plain, every run leaves its start (H-inf then slides on the
    # switching surface even without noise, 140 switches; H2 6); with a band only the starts outside it (H-inf 4 and 1, H2 6).
    assert switches >= (6 if band == 1.0 else 1)
