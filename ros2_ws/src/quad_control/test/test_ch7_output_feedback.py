"""Switched H-inf dynamic output feedback, Theorem 7.3.4 (seed 7.5.4).

The seed reports rho = 2 at gamma = 700, eps = 0.063. With G_1 = 0.85 F_1 of (7.93)
no controller can do better than sigma_max(G_1)^2 = 2.0808 (z contains G_1 w
directly), so 2 is below what (7.6) allows; the seed's printed (7.47) returns
exactly that floor, and its controller violates (7.18). The sufficient form
(Young's inequality kept exact by a Schur complement) gives rho = 21.07 at the
seed's gamma and eps, pinned here to 1 %.
"""

import dataclasses

import numpy as np
import pytest

from quad_control.gains import gainfile, registry
from quad_control.gains.design import DesignKind
from quad_control.gains.models import ch7_rotational, closed_loop_matrix
from quad_control.switching_rules import min_switching
from quad_control.synthesis.augmented_model import seed_output_feedback_weights, weighted_polytope
from quad_control.synthesis.certificates_ch7 import CertificateError, Preconditioner
from quad_control.synthesis.lmi import LmiInfeasible
from quad_control.synthesis.output_feedback_ch7 import (
    design_ch7_switched_hinf_output_feedback,
    exact_condition,
    reconstruct,
    solve_output_feedback,
    verify_switched_hinf_output_feedback,
)
from quad_sim import VehicleParams

P = VehicleParams()
SEED = {"gamma_grid": [700.0], "epsilon_grid": [0.063], "refine_steps": 0}


@pytest.fixture(scope="module")
def modeset():
    return ch7_rotational(P)


@pytest.fixture(scope="module")
def poly(modeset):
    return weighted_polytope(modeset.models, modeset.modes, seed_output_feedback_weights(modeset.models[0].b, 3), measured=True)


@pytest.fixture(scope="module")
def design():
    return design_ch7_switched_hinf_output_feedback(P, SEED)


def test_sufficient_form_at_the_seed_settings(design):
    assert design.kind is DesignKind.SWITCHED_OUTPUT_FEEDBACK
    assert design.achieved["rho"] == pytest.approx(21.07, rel=0.01)
    assert (design.achieved["gamma"], design.achieved["epsilon"]) == (700.0, 0.063)
    assert design.seed_reference["rho"] == 2.0


def test_the_seeds_rho_is_the_feedthrough_floor_of_the_printed_lmi(poly):
    floor = np.linalg.norm(poly.g[0], 2) ** 2  # G_1 = 0.85 F_1: ||z|| >= ||G_1 w|| at high frequency
    assert floor == pytest.approx(2.0808, rel=1e-4) and floor > 2.0
    printed = solve_output_feedback(poly, Preconditioner((1.0,) * 6, 1.0), 100.0, 0.063, young_bound="as_printed")
    assert printed.rho == pytest.approx(floor, rel=1e-3)  # the seed's "2" (-3.9 %)


def test_the_printed_lmi_is_not_sufficient():
    with pytest.raises(LmiInfeasible, match=r"not certified.*\(7.18\)"):
        design_ch7_switched_hinf_output_feedback(P, {**SEED, "gamma_grid": [100.0], "young_bound": "as_printed"})


def test_exact_condition_is_the_congruence_of_7_18(design, poly):
    pre = Preconditioner.from_settings(design.settings["preconditioner"])
    ps = pre.polytope(poly)
    v = {"Y": np.asarray(design.certificates["lmi/Y"])}
    for key in "XNLW":
        v[key] = tuple(np.asarray(design.certificates[f"lmi/{key}/{m}"]) for m in design.modes)
    v["Z"] = {(0, 1): design.certificates["lmi/Z/healthy/degraded"], (1, 0): design.certificates["lmi/Z/degraded/healthy"]}
    parts = reconstruct(ps, v)
    rho, gamma = design.certificates["rho"], design.certificates["gamma"]
    n = ps.n
    for i in range(2):
        a_k, b_k, c_k, p_i, _ = parts[i]
        gamma_s = np.block([[np.eye(n), v["X"][i]], [np.zeros((n, n)), np.eye(n) - v["Y"] @ v["X"][i]]])  # S~_i Gamma, V = I
        congruence = np.block([[gamma_s, np.zeros((2 * n, ps.q + ps.p))], [np.zeros((ps.q + ps.p, 2 * n)), np.eye(ps.q + ps.p)]])
        for j in range(2):
            a_cl = np.block([[ps.a, ps.b[j] @ c_k], [b_k @ ps.c, a_k]])  # (7.40)
            h_cl = np.vstack([ps.h, b_k @ ps.d])
            e_cl = np.hstack([ps.e[i], ps.f[i] @ c_k])
            m18 = np.block(
                [
                    [a_cl.T @ p_i + p_i @ a_cl + gamma * (parts[j][3] - p_i), p_i @ h_cl, e_cl.T],
                    [h_cl.T @ p_i, -rho * np.eye(ps.q), ps.g[i].T],
                    [e_cl, ps.g[i], -np.eye(ps.p)],
                ]
            )
            expected = congruence.T @ m18 @ congruence
            got = exact_condition(ps, i, j, v, rho, gamma)
            np.testing.assert_allclose(got, expected, atol=1e-7 * np.abs(expected).max())


def test_closed_loops_and_switching(design, modeset):
    verify_switched_hinf_output_feedback(design, modeset)
    for mode in design.modes:
        controller = design.controllers[mode]
        assert controller.order == 6 and controller.shape == (4, 3)
        for plant in modeset.models:
            assert np.linalg.eigvals(closed_loop_matrix(plant, controller)).real.max() < 0
        assert np.linalg.eigvalsh(design.certificates[f"switching/{mode}"]).min() > 0
        assert design.certificates[f"lyapunov/{mode}"].shape == (12, 12)
    switching = [design.certificates[f"switching/{m}"] for m in design.modes]
    assert min_switching(np.ones(6), switching) in (0, 1)


def test_tampering_is_caught(design, modeset):
    a = {m: dataclasses.replace(c, a=c.a * (1 + 1e-6)) for m, c in design.controllers.items()}
    with pytest.raises(CertificateError, match="reconstruction"):
        verify_switched_hinf_output_feedback(dataclasses.replace(design, controllers=a), modeset)
    rho = 0.9 * design.achieved["rho"]
    cheat = dataclasses.replace(design, achieved={**design.achieved, "rho": rho}, certificates={**design.certificates, "rho": rho})
    with pytest.raises(CertificateError, match=r"\(7.47\)"):
        verify_switched_hinf_output_feedback(cheat, modeset)
    printed = dataclasses.replace(design, settings={**design.settings, "young_bound": "printed"})
    with pytest.raises(CertificateError, match="young_bound"):
        verify_switched_hinf_output_feedback(printed, modeset)


def test_gain_file_round_trip(design, tmp_path, monkeypatch):
    module = "quad_control.synthesis.output_feedback_ch7"
    entry = registry.DesignEntry(design.name, f"{module}:design_ch7_switched_hinf_output_feedback", f"{module}:verify_switched_hinf_output_feedback")
    monkeypatch.setitem(registry.DESIGNS, design.name, entry)
    path = tmp_path / f"{design.name}.yaml"
    gainfile.write_gain_file(design, P, path, today="2017-01-01")
    loaded = gainfile.load_gain_file(path, P)
    np.testing.assert_array_equal(loaded.controllers["degraded"].a, design.controllers["degraded"].a)
