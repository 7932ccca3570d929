"""Switched H2 state feedback (Theorems 7.4.2 / 7.4.3, seed 7.5.2) and the constant robust H2 baseline (7.5.3).

J is the guaranteed *squared* H2 cost of (7.72)-(7.73), minimised over the
initial mode i; the constant design reports the H2 norm sqrt(J), as msfsyn's
h2opt does. The seed's own problems are matched to 1 % (solver tolerance; the
infimum is attained here); the constant baseline to 2 %: its weights are not
printed and 2.867 is the closest of the seed's weight sets (see below).
"""

import dataclasses

import numpy as np
import pytest

from quad_control.gains import gainfile, registry
from quad_control.gains.design import DesignKind
from quad_control.gains.models import ch7_augmented_rotational
from quad_control.synthesis.certificates_ch7 import CertificateError
from quad_control.synthesis.switched_h2 import (
    design_ch7_robust_h2_constant,
    design_ch7_switched_h2_min,
    design_ch7_switched_h2_relaxed,
    verify_robust_h2_constant,
    verify_switched_h2,
)
from quad_sim import VehicleParams

P = VehicleParams()
SEED_MIN = {"gamma_grid": [200.0], "refine_steps": 0, "pole_radius": None}
SEED_RELAXED = {"gamma_grid": [20.0], "refine_steps": 0, "pole_radius": None}


@pytest.fixture(scope="module")
def modeset():
    return ch7_augmented_rotational(P)


@pytest.fixture(scope="module")
def seed_min():
    return design_ch7_switched_h2_min(P, SEED_MIN)


@pytest.fixture(scope="module")
def constant():
    return design_ch7_robust_h2_constant(P)


def test_seed_problems_reproduce_the_seed(seed_min):
    assert seed_min.achieved["J"] == pytest.approx(3.05, rel=0.01)  # 3.0566
    assert seed_min.settings["initial_mode"] == "degraded"  # the outer min of (7.73)
    relaxed = design_ch7_switched_h2_relaxed(P, SEED_RELAXED)
    assert relaxed.achieved["J"] == pytest.approx(10.8578, rel=0.01)  # 10.845


def test_disturbance_reading_is_one_column():
    # H~ printed as a row: one disturbance (9x1) gives 3.06; nine (diag) would give 4.63
    diagonal = design_ch7_switched_h2_min(P, {**SEED_MIN, "h2_disturbance": "diagonal"})
    assert diagonal.achieved["J"] == pytest.approx(4.634, rel=0.005)


def test_input_weight_reading_repeats_the_block():
    pad = design_ch7_switched_h2_min(P, {**SEED_MIN, "f_reading": "pad"})
    assert pad.achieved["J"] == pytest.approx(5.853, rel=0.005)  # far from 3.05: F~ is the block three times


def test_relaxed_reading_mu_on_every_pair():
    exact = design_ch7_switched_h2_relaxed(P, {**SEED_RELAXED, "mu_on_diagonal": False})
    assert exact.achieved["J"] == pytest.approx(7.012, rel=0.005)  # the seed's 10.86 needs mu on i = j too


def test_seed_gamma_is_not_the_line_search_minimiser():
    # J(gamma) grows with gamma here: small gamma decouples the P_i (robust per-mode design)
    design = design_ch7_switched_h2_min(P, {"gamma_grid": [1.0, 200.0], "refine_steps": 0, "pole_radius": None})
    trace = dict(design.settings["line_search_trace"])
    assert trace[1.0] == pytest.approx(2.205, rel=0.005) and trace[200.0] > trace[1.0]
    assert design.achieved["gamma"] == 1.0 and design.settings["line_search_at_boundary"]


def test_default_design_and_its_certificate(modeset):
    design = design_ch7_switched_h2_min(P, {"gamma_grid": [200.0], "refine_steps": 0})
    assert design.kind is DesignKind.SWITCHED_STATE_FEEDBACK
    assert design.achieved["J"] == pytest.approx(3.0643, rel=0.005)  # pinned: pole radius 200 costs +0.3 %
    verify_switched_h2(design, modeset)
    for mode in design.modes:
        for plant in modeset.models:
            poles = np.linalg.eigvals(plant.a + plant.b @ design.controllers[mode].d)
            assert poles.real.max() < 0 and np.abs(poles).max() < 200.0
    initial = design.settings["initial_mode"]
    h = np.asarray(design.settings["weights"]["h"])
    bound = float(np.trace(h.T @ design.certificates[f"lyapunov/{initial}"] @ h))
    assert bound < design.achieved["J"] < bound * 1.001  # (7.72): J is the bound min_i Tr(H' P_i H)
    cheat = dataclasses.replace(design, achieved={**design.achieved, "J": 0.9 * bound}, certificates={**design.certificates, "J": 0.9 * bound})
    with pytest.raises(CertificateError, match=r"not below the stored J"):
        verify_switched_h2(cheat, modeset)
    gains = {m: dataclasses.replace(c, d=1.5 * c.d) for m, c in design.controllers.items()}
    with pytest.raises(CertificateError):
        verify_switched_h2(dataclasses.replace(design, controllers=gains), modeset)


def test_constant_baseline_reproduces_2_82(constant, modeset):
    assert constant.kind is DesignKind.STATE_FEEDBACK
    assert constant.achieved["h2_norm"] == pytest.approx(2.82, rel=0.02)  # 2.867 (+1.7 %)
    assert constant.achieved["J"] == pytest.approx(constant.achieved["h2_norm"] ** 2)
    k = constant.controllers["healthy"].d
    np.testing.assert_array_equal(constant.controllers["degraded"].d, k)
    for plant in modeset.models:  # the pole region of 7.5.3 (Re < -4) on every vertex
        poles = np.linalg.eigvals(plant.a + plant.b @ k)
        assert poles.real.max() < -4.0 and np.abs(poles).max() < 200.0
    verify_robust_h2_constant(constant, modeset)
    slow = dataclasses.replace(constant, settings={**constant.settings, "decay_rate": 10.0})
    with pytest.raises(CertificateError, match="LMI|region"):
        verify_robust_h2_constant(slow, modeset)


def test_constant_baseline_weight_reading():
    healthy = design_ch7_robust_h2_constant(P, {"weights_mode": "healthy"})
    assert healthy.achieved["h2_norm"] == pytest.approx(6.579, rel=0.005)  # the healthy weights are not the seed's


def test_gain_file_round_trip(constant, seed_min, tmp_path, monkeypatch):
    module = "quad_control.synthesis.switched_h2"
    for design, build, verify in (
        (constant, "design_ch7_robust_h2_constant", "verify_robust_h2_constant"),
        (seed_min, "design_ch7_switched_h2_min", "verify_switched_h2"),
    ):
        monkeypatch.setitem(registry.DESIGNS, design.name, registry.DesignEntry(design.name, f"{module}:{build}", f"{module}:{verify}"))
        path = tmp_path / f"{design.name}.yaml"
        gainfile.write_gain_file(design, P, path, today="2017-01-01")
        loaded = gainfile.load_gain_file(path, P)
        np.testing.assert_array_equal(loaded.controllers["degraded"].d, design.controllers["degraded"].d)
