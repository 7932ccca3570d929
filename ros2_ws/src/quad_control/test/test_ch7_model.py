"""Chapter-7 plant data: LOE polytope, integral augmentation (7.83), seed weights (7.87)-(7.93), solver scaling, line search."""

import importlib
import math

import numpy as np
import pytest

from quad_control.gains.models import MODELS, build_model, ch7_augmented_rotational, ch7_rotational, vertex_effectiveness
from quad_control.synthesis import ch7, lmi
from quad_control.synthesis.augmented_model import (
    COUPLING_BLOCK,
    input_weight,
    merge_spec,
    seed_h2_weights,
    seed_hinf_weights,
    seed_output_feedback_weights,
    weighted_polytope,
)
from quad_control.synthesis.certificates_ch7 import Preconditioner, candidate_scalings, solve_preconditioned
from quad_control.synthesis.line_search import line_search
from quad_sim import VehicleParams
from quad_sim.linearisation import rotational_model

P = VehicleParams()


@pytest.fixture(scope="module")
def augmented():
    return ch7_augmented_rotational(P)


def test_models_are_registered_and_built_from_the_plant_code():
    assert MODELS["ch7_augmented_rotational"] is ch7_augmented_rotational
    assert MODELS["ch7_rotational"] is ch7_rotational
    model = build_model("ch7_augmented_rotational", P, faulty_motor=2, degraded_effectiveness=0.3)
    assert model.modes == ("healthy", "degraded")
    healthy = rotational_model(P)
    np.testing.assert_array_equal(model["healthy"].a[:6, :6], healthy.a)
    np.testing.assert_allclose(model["degraded"].b[:6], healthy.b @ np.diag([1.0, 0.3, 1.0, 1.0]), rtol=1e-8, atol=1e-12)  # Jacobian ~1e-10


def test_augmented_model_has_the_structure_of_7_83(augmented):
    base = rotational_model(P)
    for j, k in enumerate(((1.0, 1.0, 1.0, 1.0), (1.0, 1.0, 0.5, 1.0))):  # Omega_1, Omega_2 of 7.2 (k_3 = 1, 0.5)
        model = augmented.models[j]
        assert model.states == ("phi", "theta", "psi", "p", "q", "r", "int_e_phi", "int_e_theta", "int_e_psi")
        np.testing.assert_array_equal(model.a[:6, :6], base.a)
        np.testing.assert_array_equal(model.a[:6, 6:], np.zeros((6, 3)))
        np.testing.assert_array_equal(model.a[6:], np.hstack([-np.eye(3), np.zeros((3, 6))]))  # d/dt int_e = -angles
        np.testing.assert_allclose(model.b[:6], base.b @ np.diag(k), rtol=1e-8)
        np.testing.assert_array_equal(model.b[6:], np.zeros((3, 4)))
        np.testing.assert_array_equal(model.c, np.eye(9))
    # only the faulty motor's column differs between the vertices, by the factor 0.5
    diff = augmented["degraded"].b - augmented["healthy"].b
    np.testing.assert_allclose(diff[:, 2], -0.5 * augmented["healthy"].b[:, 2], rtol=1e-8)
    np.testing.assert_array_equal(diff[:, [0, 1, 3]], np.zeros((9, 3)))
    # the integrators make the open loop singular; A is common to the vertices (7.84)
    np.testing.assert_array_equal(augmented["healthy"].a, augmented["degraded"].a)


def test_output_feedback_model_measures_the_angles():
    model = ch7_rotational(P, faulty_motor=1)
    np.testing.assert_array_equal(model["healthy"].c, np.hstack([np.eye(3), np.zeros((3, 3))]))  # (7.92), 6 columns
    np.testing.assert_allclose(model["degraded"].b[:, 0], 0.5 * model["healthy"].b[:, 0], rtol=1e-8)


@pytest.mark.parametrize("motor, k", [(0, 0.5), (5, 0.5), (3, 1.0), (3, -0.1)])
def test_bad_vertex_is_refused(motor, k):
    with pytest.raises(ValueError, match="faulty_motor|degraded_effectiveness"):
        vertex_effectiveness(motor, k)


def test_hinf_weights_read_as_nine_rows(augmented):
    w = seed_hinf_weights(augmented["healthy"].b, faulty_motor=3)
    f1, f2 = w["f"]
    assert f1.shape == f2.shape == (9, 4)  # (7.87) prints 12 and 6 rows; E~ (7.88) is 9x9
    np.testing.assert_array_equal(f1, 2.0 * np.vstack([COUPLING_BLOCK] * 3))
    np.testing.assert_array_equal(f2[:, [0, 1, 3]], f1[:, [0, 1, 3]])
    np.testing.assert_allclose(f2[:, 2], 0.1 * f1[:, 2])  # faulty motor penalised 10x less
    np.testing.assert_allclose(w["g"][0], 0.05 * f1)
    np.testing.assert_allclose(w["g"][1], 0.05 * f1)  # "0.0.5 F~_1" read as 0.05
    np.testing.assert_array_equal(np.diag(w["e"][1]), [1, 1, 1, 0.01, 0.01, 0.01, 5, 5, 5])
    # the yaw-force combination is not penalised: why the seed's infimum needs unbounded gains
    np.testing.assert_allclose(f1 @ np.array([1.0, -1.0, 1.0, -1.0]), np.zeros(9), atol=1e-15)
    assert not input_weight(3, reading="pad")[6:].any()


def test_h2_and_output_feedback_weights():
    h2 = seed_h2_weights(3)
    assert h2["h"].shape == (9, 1) and h2["f"][0].shape == (9, 4)
    assert seed_h2_weights(3, disturbance="diagonal")["h"].shape == (9, 9)
    of = seed_output_feedback_weights(np.ones((6, 4)), 3)
    assert of["f"][0].shape == (6, 4) and of["e"][0].shape == (6, 6) and of["d"].shape == (3, 4)
    np.testing.assert_allclose(of["g"][1], 0.65 * of["f"][0])  # (7.93) as printed: G_2 = 0.65 F_1
    with pytest.raises(ValueError, match="h2_disturbance"):
        seed_h2_weights(3, disturbance="row")


def test_weighted_polytope_rejects_inconsistent_data(augmented):
    w = seed_hinf_weights(augmented["healthy"].b, 3)
    poly = weighted_polytope(augmented.models, augmented.modes, w)
    assert (poly.n, poly.m, poly.q, poly.p) == (9, 4, 4, 9)
    with pytest.raises(ValueError, match="e\\[0\\]"):
        weighted_polytope(augmented.models, augmented.modes, {**w, "e": [np.eye(8), np.eye(8)]})
    other = ch7_augmented_rotational(VehicleParams(inertia_xx=6e-3))
    with pytest.raises(ValueError, match="different A"):
        weighted_polytope((augmented.models[0], other.models[1]), augmented.modes, w)


def test_solver_scaling_is_a_change_of_coordinates(augmented):
    poly = weighted_polytope(augmented.models, augmented.modes, seed_hinf_weights(augmented["healthy"].b, 3))
    pre = Preconditioner.for_model(augmented["healthy"], bandwidth=10.0)
    assert pre.state_scale == (1, 1, 1, 10, 10, 10, 0.1, 0.1, 0.1)
    ps = pre.polytope(poly)
    rng = np.random.default_rng(0)
    k = rng.normal(size=(4, 9))
    np.testing.assert_allclose(pre.gain_to_physical(pre.gain_to_solver(k)), k)
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(ps.a + ps.b[1] @ pre.gain_to_solver(k))), np.sort_complex(np.linalg.eigvals(poly.a + poly.b[1] @ k))
    )
    p = np.eye(9) + 0.1 * np.ones((9, 9))
    x = rng.normal(size=9)
    x_s = x / np.array(pre.state_scale)
    assert x @ p @ x == pytest.approx(x_s @ pre.lyapunov_to_solver(p) @ x_s)
    assert abs(ps.b[0]).max() == pytest.approx(0.1)  # U = 1 / max|B|, then rates in units of 10 rad/s
    assert Preconditioner.from_settings(pre.to_settings()) == pre


def test_solve_preconditioned_tries_the_scalings_in_order(augmented):
    tried = []

    def solve(pre):
        tried.append(pre.state_scale[3])
        if len(tried) < 3:
            raise lmi.LmiInfeasible("almost solved")
        return "solution"

    assert solve_preconditioned(solve, candidate_scalings(augmented["healthy"])) == "solution"
    assert tried == [10.0, 14.0, 7.0]
    with pytest.raises(lmi.LmiInfeasible, match="every one of the 2"):
        solve_preconditioned(lambda pre: (_ for _ in ()).throw(lmi.LmiInfeasible("no")), candidate_scalings(augmented["healthy"], (1.0, 2.0)))


def test_line_search_refines_and_records_infeasible_points():
    def evaluate(x):
        if x > 500:
            raise lmi.LmiInfeasible("infeasible")
        return (math.log(x) - math.log(60.0)) ** 2, f"at {x:g}"

    result = line_search(evaluate, [1.0, 10.0, 100.0, 1000.0], refine_steps=12)
    assert result.argument == pytest.approx(60.0, rel=0.05)
    assert result.solution == f"at {result.argument:g}"
    assert (1000.0, None) in result.trace and len(result.trace) == 4 + 12
    assert not result.at_boundary
    assert line_search(evaluate, [1.0, 10.0]).at_boundary  # the optimum may lie beyond the grid
    with pytest.raises(lmi.LmiInfeasible, match="no feasible point"):
        line_search(evaluate, [600.0, 700.0])
    with pytest.raises(ValueError, match="increasing"):
        line_search(evaluate, [10.0, 1.0])
    with pytest.raises(ValueError, match="refine_steps"):
        line_search(evaluate, [1.0, 10.0], refine_steps=1)


def test_index_references_resolve_and_the_report_runs(capsys):
    for name, build, verify in ch7.ENTRIES:
        for ref in (build, verify):
            module, _, attr = ref.partition(":")
            assert callable(getattr(importlib.import_module(module), attr)), ref
        assert name in ch7.DESIGNS and name in ch7.DEFAULT_SPECS and name in ch7.SEED_PROBLEMS
    assert ch7.main(["--quick", "ch7_robust_h2_constant"]) == 0
    out = capsys.readouterr().out
    assert "ch7_robust_h2_constant" in out and "2.82" in out and "+1.7%" in out
    with pytest.raises(SystemExit):
        ch7.main(["ch7_nonexistent"])


def test_unknown_setting_is_named():
    with pytest.raises(ValueError, match="unknown setting.*'gama'"):
        merge_spec({"gamma_grid": [1.0]}, {"gama": 3}, "ch7_x")
