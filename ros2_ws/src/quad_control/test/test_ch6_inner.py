"""Chapter 6 inner-loop controller pairs (ILOC, ILOM): stability, S peaks, cross closed loops (6.24)."""

import copy

import numpy as np
import pytest

from quad_control.gains.design import DesignKind
from quad_control.gains.models import closed_loop_matrix, iloc_rotational, ilom_rotational
from quad_control.synthesis.ch6_inner import DEFAULT_SPECS, MODES, SEED_REFERENCE, cross_closed_loops, design_ch6_iloc_inner, design_ch6_ilom_inner
from quad_control.synthesis.hinf_norm import sweep_peak
from quad_control.synthesis.weights import sensitivities
from quad_sim import VehicleParams

PARAMS = VehicleParams()
# Pinned short runs (from the reduced Glover-Doyle start only); the full runs are the design functions' defaults.
SHORT = {"random_starts": 0, "bfgs_iterations": 40, "polish_iterations": 60, "sampling_iterations": 0}
CASES = {"iloc": (design_ch6_iloc_inner, iloc_rotational, "ch6_iloc_inner"), "ilom": (design_ch6_ilom_inner, ilom_rotational, "ch6_ilom_inner")}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    build, models, name = CASES[request.param]
    return build(PARAMS, SHORT), models(PARAMS, 3), name


def test_pair_has_one_order_and_stabilises_its_own_plants(case):
    design, plants, name = case
    assert design.kind is DesignKind.SWITCHED_OUTPUT_FEEDBACK and design.modes == MODES
    assert design.model_args == {"faulty_motor": 3}
    orders = {design.controllers[m].order for m in MODES}
    assert orders == {DEFAULT_SPECS[name]["order"]} and design.achieved["order"] == orders.pop()
    for mode in MODES:
        alpha = np.linalg.eigvals(closed_loop_matrix(plants[mode], design.controllers[mode])).real.max()
        assert alpha <= -DEFAULT_SPECS[name]["min_decay"] * (1 - 1e-4)
        assert design.achieved[f"{mode}/loop_spectral_abscissa"] == pytest.approx(alpha)
        assert np.isfinite(design.achieved[f"{mode}/hinf_norm"])


def test_faulty_controller_leaves_the_lost_motor_alone(case):
    design, _, _ = case
    k = design.controllers["faulty"]
    assert not np.any(k.c[2]) and not np.any(k.d[2])  # motor 3 = output index 2
    assert np.any(design.controllers["healthy"].d[2])


def test_sensitivity_peaks_are_reported_and_match_a_sweep(case):
    design, plants, _ = case
    for mode in MODES:
        s_sys, _ = sensitivities(plants[mode], design.controllers[mode])
        peak, omega = sweep_peak(*s_sys)
        assert design.achieved[f"{mode}/s_peak_db"] == pytest.approx(20 * np.log10(peak), abs=1e-3)
        assert design.achieved[f"{mode}/s_peak_frequency_rad_s"] == pytest.approx(omega, rel=1e-2)
        assert 0.5 < design.achieved[f"{mode}/s_peak_db"] < 6.0 and 2.0 < omega < 60.0  # a modest peak above the bandwidth, as Fig. 6.5/6.7


def test_cross_closed_loops_cover_every_plant_controller_pair(case):
    design, plants, _ = case
    loops = cross_closed_loops(plants, design.controllers)
    assert sorted(loops) == sorted((i, j) for i in MODES for j in MODES)
    n = plants["healthy"].a.shape[0] + design.controllers["healthy"].order
    for (i, j), a_bar in loops.items():
        assert a_bar.shape == (n, n)
        np.testing.assert_array_equal(a_bar, closed_loop_matrix(plants[i], design.controllers[j]))
        assert design.achieved[f"cross/{i}_plant/{j}_controller/spectral_abscissa"] == pytest.approx(np.linalg.eigvals(a_bar).real.max())


def test_seed_reference_and_settings_are_recorded(case):
    design, _, name = case
    assert design.seed_reference == SEED_REFERENCE[name]
    assert design.settings["random_starts"] == 0 and design.settings["modes"] == DEFAULT_SPECS[name]["modes"]
    for mode in MODES:
        assert design.solver[mode]["starts"][0]["origin"] == "initial"


def test_iloc_seed_values():
    assert SEED_REFERENCE["ch6_iloc_inner"]["healthy/s_peak_db"] == 2.96 and SEED_REFERENCE["ch6_iloc_inner"]["faulty/s_peak_frequency_rad_s"] == 6.7
    assert SEED_REFERENCE["ch6_ilom_inner"]["order"] == 8


def test_robust_faulty_controller_also_stabilises_the_healthy_plant():
    """Multi-model option: the ILOM faulty controller designed on both plants keeps the recovery cross loop stable."""
    spec = copy.deepcopy(SHORT | {"modes": DEFAULT_SPECS["ch6_ilom_inner"]["modes"]})
    spec["modes"]["faulty"]["robust_to"] = ["healthy"]
    design = design_ch6_ilom_inner(PARAMS, spec)
    assert design.achieved["cross/healthy_plant/faulty_controller/spectral_abscissa"] < 0.0
    assert design.achieved["cross/faulty_plant/faulty_controller/spectral_abscissa"] < 0.0


def test_specs_are_validated():
    with pytest.raises(ValueError, match="unknown keys"):
        design_ch6_iloc_inner(PARAMS, {"orders": 2})
    with pytest.raises(ValueError, match="initial"):
        design_ch6_iloc_inner(PARAMS, {"initial": "lqr"})
    bad = copy.deepcopy(DEFAULT_SPECS["ch6_iloc_inner"]["modes"])
    bad["faulty"]["robust_to"] = ["faulty"]
    with pytest.raises(ValueError, match="robust_to"):
        design_ch6_iloc_inner(PARAMS, {"modes": bad})
    del bad["faulty"]
    with pytest.raises(ValueError, match="'modes'"):
        design_ch6_iloc_inner(PARAMS, {"modes": bad})
