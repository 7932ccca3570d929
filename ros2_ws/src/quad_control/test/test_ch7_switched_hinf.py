"""Switched H-inf state feedback, Theorems 7.3.2 / 7.3.3 (seed 7.5.1).

Each design here is solved at a single gamma (the seed's) to keep the file fast;
the full line search is the design functions' default and is exercised by
``python -m quad_control.synthesis.ch7``.

Tolerances: the seed's problems have an infimum that is approached only with
unbounded gains (the yaw-force combination is unpenalised and the disturbance
enters through B~_1); Clarabel stops within ~0.1 % of it, as SDPT3 did for the
seed, so its own numbers are matched to 1 %. Our default designs add the pole
radius of 200 rad/s, which can only raise rho: those values are pinned to 0.5 %.
"""

import dataclasses

import numpy as np
import pytest

from quad_control.gains import gainfile, registry
from quad_control.gains.design import DesignKind
from quad_control.gains.models import ch7_augmented_rotational, ch7_rotational
from quad_control.switching_rules import min_switching, relaxed_min_switching
from quad_control.synthesis.certificates_ch7 import CertificateError
from quad_control.synthesis.lmi import LmiInfeasible
from quad_control.synthesis.switched_hinf import (
    DEFAULT_SPECS,
    design_ch7_switched_hinf_min,
    design_ch7_switched_hinf_relaxed,
    verify_switched_hinf,
)
from quad_sim import VehicleParams

P = VehicleParams()
SEED_MIN = {"gamma_grid": [400.0], "refine_steps": 0, "pole_radius": None}
SEED_RELAXED = {"gamma_grid": [100.0], "refine_steps": 0, "pole_radius": None}


@pytest.fixture(scope="module")
def modeset():
    return ch7_augmented_rotational(P)


@pytest.fixture(scope="module")
def seed_min():
    return design_ch7_switched_hinf_min(P, SEED_MIN)


@pytest.fixture(scope="module")
def seed_relaxed():
    return design_ch7_switched_hinf_relaxed(P, SEED_RELAXED)


@pytest.fixture(scope="module")
def default_min():
    return design_ch7_switched_hinf_min(P, {"gamma_grid": [400.0], "refine_steps": 0})


def test_seed_problems_reproduce_the_seed(seed_min, seed_relaxed):
    assert seed_min.achieved["rho"] == pytest.approx(21.70, rel=0.01)  # 21.703
    assert seed_relaxed.achieved["rho"] == pytest.approx(23.0568, rel=0.01)  # 23.057
    assert seed_min.seed_reference == {"rho": 21.70, "gamma": 400.0}
    assert seed_relaxed.certificates["mu"] == 1.09


def test_seed_solution_needs_unimplementable_gains(seed_min, modeset):
    # why the defaults add a pole radius: the seed's optimum sits at poles ~1e4 rad/s
    fastest = max(np.abs(np.linalg.eigvals(plant.a + plant.b @ seed_min.controllers[m].d)).max() for m in seed_min.modes for plant in modeset.models)
    assert fastest > 2000.0


def test_default_design_keeps_poles_in_the_disk_at_a_small_cost(default_min, seed_min, modeset):
    rho = default_min.achieved["rho"]
    assert rho == pytest.approx(22.087, rel=0.005)  # pinned: +1.8 % over the seed's 21.70
    assert seed_min.achieved["rho"] < rho < 1.03 * 21.70
    for mode in default_min.modes:
        for plant in modeset.models:
            poles = np.linalg.eigvals(plant.a + plant.b @ default_min.controllers[mode].d)
            assert poles.real.max() < 0 and np.abs(poles).max() < 200.0


def test_relaxed_rule_reading_mu_on_every_pair():
    # (7.27) prints "i != j"; the seed's 23.0568 needs the mu-inequality on i = j too
    exact = design_ch7_switched_hinf_relaxed(P, {**SEED_RELAXED, "mu_on_diagonal": False})
    assert exact.achieved["rho"] == pytest.approx(21.85, rel=0.005)
    assert abs(exact.achieved["rho"] - 23.0568) / 23.0568 > 0.05


def test_g2_reading_0_05_not_0_005():
    other = design_ch7_switched_hinf_min(P, {**SEED_MIN, "g2_factor": 0.005})
    assert other.achieved["rho"] == pytest.approx(23.76, rel=0.005)  # 9.5 % off the seed's 21.70


def test_design_record(default_min):
    d = default_min
    assert d.kind is DesignKind.SWITCHED_STATE_FEEDBACK
    assert d.model == "ch7_augmented_rotational" and dict(d.model_args) == {"faulty_motor": 3, "degraded_effectiveness": 0.5}
    assert d.modes == ("healthy", "degraded")
    for mode in d.modes:
        assert d.controllers[mode].order == 0 and d.controllers[mode].d.shape == (4, 9)
        p = d.certificates[f"lyapunov/{mode}"]
        assert p.shape == (9, 9) and np.allclose(p, p.T) and np.linalg.eigvalsh(p).min() > 0
    assert d.certificates["rho"] == d.achieved["rho"] and d.certificates["gamma"] == 400.0
    assert d.solver["status"] == "optimal" and d.solver["solver"] == "clarabel"
    assert d.settings["pole_radius"] == 200.0 and d.settings["line_search_trace"] == [[400.0, d.achieved["rho"]]]
    assert set(DEFAULT_SPECS["ch7_switched_hinf_min"]) <= set(d.settings)


def test_certificate_tampering_is_caught(default_min, modeset):
    verify_switched_hinf(default_min, modeset)
    lower_rho = dataclasses.replace(default_min, certificates={**default_min.certificates, "rho": 0.9 * default_min.achieved["rho"]})
    with pytest.raises(CertificateError, match="achieved.rho"):
        verify_switched_hinf(lower_rho, modeset)
    lower_both = dataclasses.replace(lower_rho, achieved={**default_min.achieved, "rho": 0.9 * default_min.achieved["rho"]})
    with pytest.raises(CertificateError, match=r"\(7.25\)"):
        verify_switched_hinf(lower_both, modeset)
    gains = {m: dataclasses.replace(c, d=1.3 * c.d) for m, c in default_min.controllers.items()}
    with pytest.raises(CertificateError, match="largest eigenvalue|outside the disk"):
        verify_switched_hinf(dataclasses.replace(default_min, controllers=gains), modeset)
    swapped = {
        **default_min.certificates,
        "lyapunov/healthy": default_min.certificates["lyapunov/degraded"],
        "lyapunov/degraded": default_min.certificates["lyapunov/healthy"],
    }
    with pytest.raises(CertificateError):
        verify_switched_hinf(dataclasses.replace(default_min, certificates=swapped), modeset)
    with pytest.raises(CertificateError, match="designed for model"):
        verify_switched_hinf(default_min, ch7_rotational(P))


def _simulate(design, plant, x0, rule, duration=2.0, dt=1e-4):
    """Forward-Euler closed loop x' = (A + B K_sigma) x with the switching `rule`; Lyapunov values and switch count."""
    lyapunov = [design.certificates[f"lyapunov/{m}"] for m in design.modes]
    gains = [design.controllers[m].d for m in design.modes]
    x, active, values, switches = np.array(x0, float), 0, [], 0
    for _ in range(int(duration / dt)):
        new = rule(x, lyapunov, active)
        switches += new != active
        active = new
        values.append(x @ lyapunov[active] @ x)
        x = x + dt * (plant.a + plant.b @ gains[active]) @ x
    return np.array(values), switches


def test_min_switching_closed_loop_decreases_the_lyapunov_function(default_min, modeset):
    x0 = [0.2, -0.1, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    for plant in modeset.models:  # frozen on each vertex, without knowing which
        v, _ = _simulate(default_min, plant, x0, lambda x, ps, a: min_switching(x, ps))
        assert np.all(np.diff(v) <= 1e-12 * v[0])  # V = min_i x'P_i x is non-increasing
        assert v[-1] < 1e-3 * v[0]


def test_relaxed_closed_loop_decreases_through_the_switches(modeset):
    design = design_ch7_switched_hinf_relaxed(P, {"gamma_grid": [100.0], "refine_steps": 0})
    mu = design.certificates["mu"]
    x0 = [0.2, -0.1, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    for plant in modeset.models:
        v, _ = _simulate(design, plant, x0, lambda x, ps, a: relaxed_min_switching(x, ps, a, mu))
        assert np.all(np.diff(v) <= 1e-12 * v[0])  # V = x'P_sigma x, jumps down at the switches
        assert v[-1] < 1e-3 * v[0]


def test_gain_file_round_trip(default_min, tmp_path, monkeypatch):
    name = default_min.name
    module = "quad_control.synthesis.switched_hinf"
    monkeypatch.setitem(registry.DESIGNS, name, registry.DesignEntry(name, f"{module}:design_ch7_switched_hinf_min", f"{module}:verify_switched_hinf"))
    path = tmp_path / f"{name}.yaml"
    gainfile.write_gain_file(default_min, P, path, today="2017-01-01")
    loaded = gainfile.load_gain_file(path, P)  # re-runs verify_switched_hinf on the YAML (list) settings
    for mode in default_min.modes:
        np.testing.assert_array_equal(loaded.controllers[mode].d, default_min.controllers[mode].d)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="mu"):
        design_ch7_switched_hinf_relaxed(P, {**SEED_RELAXED, "mu": 0.9})
    with pytest.raises(ValueError, match="unknown setting"):
        design_ch7_switched_hinf_min(P, {"mu": 1.1})
    with pytest.raises(LmiInfeasible, match="no feasible point"):  # gamma (mu - 1) P_i on i = j needs poles beyond the disk
        design_ch7_switched_hinf_relaxed(P, {"gamma_grid": [1000.0], "refine_steps": 0, "mu": 100.0})
