"""Chapter 5 designs (Table 5.3 analog): Glover-Doyle, LMI and structured controllers on the attitude+altitude model."""

import math

import numpy as np
import pytest

from quad_control.gains.design import DesignKind
from quad_control.gains.models import attitude_altitude, closed_loop_matrix
from quad_control.synthesis.ch5_designs import DEFAULT_SPECS, TABLE_5_3, design_ch5_glover_doyle, design_ch5_lmi_full_order, design_ch5_structured
from quad_control.synthesis.full_order import glover_doyle, reduced_glover_doyle, shifted_plant
from quad_control.synthesis.hinf_norm import sweep_peak
from quad_control.synthesis.weights import TABLE_5_2, mixed_sensitivity_plant, weights_from_spec
from quad_sim import VehicleParams

PARAMS = VehicleParams()
MODEL = attitude_altitude(PARAMS).models[0]
WEIGHTS = weights_from_spec([TABLE_5_2[o] for o in MODEL.outputs], 1.0, 4)
# A pinned short run of the structured design (the full one is the design function's default).
SHORT_STRUCTURED = {"order": 1, "random_starts": 1, "bfgs_iterations": 60, "polish_iterations": 60, "sampling_iterations": 0}


@pytest.fixture(scope="module")
def glover():
    return design_ch5_glover_doyle(PARAMS)


@pytest.fixture(scope="module")
def lmi_design():
    return design_ch5_lmi_full_order(PARAMS)


@pytest.fixture(scope="module")
def structured():
    return design_ch5_structured(PARAMS, SHORT_STRUCTURED)


def true_norm(design):
    k = design.controllers["healthy"]
    return sweep_peak(*mixed_sensitivity_plant(MODEL, WEIGHTS).closed_loop(k.a, k.b, k.c, k.d))[0]


@pytest.mark.parametrize("name", ["glover", "lmi_design", "structured"])
def test_every_design_stabilises_and_reports_its_swept_norm(name, request):
    design = request.getfixturevalue(name)
    k = design.controllers["healthy"]
    assert design.kind is DesignKind.OUTPUT_FEEDBACK and design.model == "attitude_altitude" and design.modes == ("healthy",)
    alpha = np.linalg.eigvals(closed_loop_matrix(MODEL, k)).real.max()
    assert alpha == pytest.approx(design.achieved["loop_spectral_abscissa"]) and alpha < -0.9 * design.settings["min_decay"]
    assert design.achieved["hinf_norm"] == pytest.approx(true_norm(design), rel=1e-4)
    assert design.achieved["order"] == k.order
    assert set(design.seed_reference) >= {"order", "hinf_norm", "computing_time_s"}


def test_full_order_designs_solve_the_same_problem(glover, lmi_design):
    """Riccati and LMI reach the same optimal level on the shifted plant; both controllers have the plant's order (16)."""
    assert glover.achieved["gamma_optimal_shifted"] == pytest.approx(lmi_design.achieved["gamma_optimal_shifted"], rel=2e-3)
    for design in (glover, lmi_design):
        assert design.controllers["healthy"].order == 16
        gamma_opt = design.achieved["gamma_optimal_shifted"]
        assert design.achieved["gamma_design_shifted"] == pytest.approx(1.01 * gamma_opt)
        assert gamma_opt <= design.achieved["hinf_norm"] < 1.05 * gamma_opt  # the true plant costs little more
        k = design.controllers["healthy"]
        on_design_plant = sweep_peak(*shifted_plant(MODEL, WEIGHTS, 0.01).closed_loop(k.a, k.b, k.c, k.d))[0]
        assert on_design_plant <= design.achieved["gamma_design_shifted"] * (1 + 1e-6)  # the level it was built for
    assert glover.seed_reference == TABLE_5_3["glover_doyle"] and lmi_design.seed_reference == TABLE_5_3["lmi"]
    assert lmi_design.solver["solver"] == "clarabel" and lmi_design.solver["status"] == "optimal"


def test_structured_low_order_is_close_to_full_order(glover, structured):
    """Even a pinned short run of order 1 lands within 2 % of the full-order optimum (and well below the full-order controllers)."""
    assert structured.controllers["healthy"].order == 1
    assert structured.achieved["hinf_norm"] < 1.02 * glover.achieved["gamma_optimal_shifted"]
    assert structured.achieved["hinf_norm"] < glover.achieved["hinf_norm"]
    assert structured.seed_reference["hinf_norm"] == TABLE_5_3["hinfstruct"]["hinf_norm"]
    assert structured.settings["parametrisation"]["n_params"] == (4 + 1) * (4 + 1)
    starts = structured.solver["starts"]
    assert len(starts) == 1 and starts[0]["origin"] == "random" and math.isfinite(starts[0]["norm"])


def test_designs_are_reproducible(glover, structured):
    again = design_ch5_glover_doyle(PARAMS)
    np.testing.assert_array_equal(again.controllers["healthy"].a, glover.controllers["healthy"].a)
    np.testing.assert_array_equal(design_ch5_structured(PARAMS, SHORT_STRUCTURED).controllers["healthy"].d, structured.controllers["healthy"].d)


def test_glover_doyle_gamma_matches_python_control_hinfsyn_on_a_small_problem():
    """Our SB10AD call with a tolerance against python-control's hinfsyn (gtol = 0), SISO roll channel."""
    import control

    from quad_sim.linearisation import rotational_model

    roll = rotational_model(PARAMS)
    siso = type(roll)(
        roll.a[np.ix_([0, 3], [0, 3])], roll.b[[0, 3]][:, [3]], roll.c[[0]][:, [0, 3]], np.zeros((1, 1)), ("phi", "p"), ("f4",), ("phi",), roll.trim
    )
    weights = weights_from_spec([TABLE_5_2["phi"]], 1.0, 1)
    plant = shifted_plant(siso, weights, 0.01)
    _, _, gamma, _ = control.hinfsyn(control.ss(*plant.matrices()), 1, 1)
    assert glover_doyle(siso, weights, 0.01).gamma_optimal == pytest.approx(gamma, rel=1e-5)


def test_reduced_glover_doyle_keeps_dc_gain():
    full = glover_doyle(MODEL, WEIGHTS, 0.01, gamma_tol=1e-3).controller
    reduced = reduced_glover_doyle(MODEL, WEIGHTS, 0.01, 8, gamma_tol=1e-3)
    dc = lambda k: k.d - k.c @ np.linalg.solve(k.a, k.b)  # noqa: E731
    assert reduced.order == 8
    np.testing.assert_allclose(dc(reduced), dc(full), rtol=1e-6, atol=1e-6 * np.abs(dc(full)).max())
    with pytest.raises(ValueError, match="not below"):
        reduced_glover_doyle(MODEL, WEIGHTS, 0.01, 16)


def test_specs_are_validated():
    with pytest.raises(ValueError, match="unknown keys"):
        design_ch5_glover_doyle(PARAMS, {"gama_tol": 1e-3})
    with pytest.raises(ValueError, match="one entry per output"):
        design_ch5_glover_doyle(PARAMS, {"weights": {"phi": TABLE_5_2["phi"]}})
    with pytest.raises(ValueError, match="shift"):
        design_ch5_glover_doyle(PARAMS, {"min_decay": 0.0})
    assert DEFAULT_SPECS["ch5_structured"]["order"] == TABLE_5_3["hinfstruct"]["order"]
