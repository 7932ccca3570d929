"""Structured / fixed-order H-infinity synthesis (quad_control.synthesis.structured_hinf)."""

import math

import numpy as np
import pytest

from quad_control.gains.design import StateSpace
from quad_control.gains.models import closed_loop_matrix, iloc_rotational
from quad_control.synthesis.hinf_norm import frequency_response, hinf_norm, sweep_peak
from quad_control.synthesis.structured_hinf import (
    Objective,
    Parametrisation,
    StabilisationFailed,
    StructuredOptions,
    min_norm_element,
    synthesise,
)
from quad_control.synthesis.weights import GeneralisedPlant, mixed_sensitivity_plant, weights_from_spec
from quad_sim import VehicleParams

PLANTS = iloc_rotational(VehicleParams())
CHANNEL = {"A_S": 1e-3, "A_T": 0.05, "M_S": 2.0, "M_T": 2.0, "omega_BS": 5.0, "omega_BT": 50.0}
WEIGHTS = weights_from_spec([CHANNEL] * 3, 0.1, 4)
HEALTHY = mixed_sensitivity_plant(PLANTS["healthy"], WEIGHTS)
FAULTY = mixed_sensitivity_plant(PLANTS["faulty"], WEIGHTS)
SHORT = StructuredOptions(seed=3, random_starts=2, bfgs_iterations=25, polish_iterations=25, sampling_iterations=1, sampling_points=8, min_decay=0.1)
# Errors -> forces commanding angular accelerations 20 e: a stabilising static start.
K_START = StateSpace.gain(np.linalg.pinv(PLANTS["healthy"].b[3:6]) @ (20.0 * np.eye(3)))


def scalar_tradeoff_plant() -> GeneralisedPlant:
    """x' = -x + w + u, z = [x; u], v = -x: with u = k v the norm is sqrt(1 + k^2) / (1 + k), least (1/sqrt 2) at k = 1."""
    return GeneralisedPlant(a=[[-1.0]], b1=[[1.0]], b2=[[1.0]], c1=[[1.0], [0.0]], c2=[[-1.0]], d11=[[0.0], [0.0]], d12=[[0.0], [1.0]], d21=[[0.0]], n_loop=1)


def test_parametrisation_masks():
    full = Parametrisation(3, n_in=2, n_out=4)
    assert full.n_params == (4 + 3) * (2 + 3)
    tri = Parametrisation(3, n_in=2, n_out=4, structure="tridiag")
    assert tri.n_params == full.n_params - 2  # the (1,3) and (3,1) entries of A_K
    lost = Parametrisation(3, n_in=2, n_out=4, zero_outputs=(2,), strictly_proper=True)
    assert lost.n_params == full.n_params - (2 + 3) - (4 - 1) * 2  # row 2 of [D C], then the other rows of D
    k = lost.controller(np.arange(1.0, lost.n_params + 1))
    assert not np.any(k.c[2]) and not np.any(k.d)
    with pytest.raises(ValueError, match="structure"):
        Parametrisation(1, 1, 1, structure="companion")
    with pytest.raises(ValueError, match="zero_outputs"):
        Parametrisation(1, 1, 2, zero_outputs=(2,))


def test_parameters_round_trip_and_modal_form_keeps_the_transfer_function():
    rng = np.random.default_rng(7)
    full = Parametrisation(4, n_in=3, n_out=2)
    x = rng.standard_normal(full.n_params)
    k = full.controller(x)
    np.testing.assert_array_equal(full.parameters(k), x)
    tri = Parametrisation(4, n_in=3, n_out=2, structure="tridiag")
    k_tri = tri.controller(tri.parameters(k))
    for omega in (0.0, 0.7, 30.0):
        np.testing.assert_allclose(
            frequency_response(k_tri.a, k_tri.b, k_tri.c, k_tri.d, [omega]), frequency_response(k.a, k.b, k.c, k.d, [omega]), rtol=1e-9, atol=1e-9
        )
    lost = Parametrisation(4, n_in=3, n_out=2, zero_outputs=(0,))
    with pytest.raises(ValueError, match="outside"):
        lost.parameters(k)
    assert not np.any(lost.controller(lost.parameters(k, project=True)).c[0])


def test_min_norm_element_of_convex_hulls():
    np.testing.assert_allclose(min_norm_element(np.array([[1.0, 1.0], [1.0, -1.0]])), [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(min_norm_element(np.array([[2.0, 0.0], [-1.0, 0.0], [0.0, 5.0]])), [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(min_norm_element(np.array([[3.0, 4.0]])), [3.0, 4.0])


@pytest.mark.parametrize("order", [0, 2])
def test_gradients_match_finite_differences(order):
    rng = np.random.default_rng(11)
    param = Parametrisation(order, n_in=3, n_out=4)
    objective = Objective([HEALTHY], param, StructuredOptions(min_decay=1e-3, norm_rtol=1e-12))
    x = param.parameters(
        StateSpace(-np.eye(order) * 2.0, 0.1 * rng.standard_normal((order, 3)), 0.1 * rng.standard_normal((4, order)), K_START.d), project=True
    )
    x = x + 0.01 * rng.standard_normal(x.size)
    for fun in (objective.hinf, objective.abscissa):
        value, grad = fun(x)
        assert np.isfinite(value)
        direction = rng.standard_normal(x.size)
        h = 1e-6
        slope = (fun(x + h * direction)[0] - fun(x - h * direction)[0]) / (2 * h)
        assert grad @ direction == pytest.approx(slope, rel=2e-4, abs=1e-7)


def test_static_tradeoff_reaches_the_analytic_optimum():
    result = synthesise([scalar_tradeoff_plant()], Parametrisation(0, 1, 1), StructuredOptions(seed=0, random_starts=3, min_decay=0.1, sampling_iterations=2))
    assert result.norm == pytest.approx(1.0 / math.sqrt(2.0), rel=1e-6)
    assert result.controller.d[0, 0] == pytest.approx(1.0, abs=2e-3)


def test_optimiser_improves_on_its_start_stabilises_and_is_checked_by_sweep():
    start = hinf_norm(HEALTHY.closed_loop(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((4, 0)), K_START.d)).value
    result = synthesise([HEALTHY], Parametrisation(0, 3, 4), SHORT, initial=[K_START])
    assert result.starts[0].origin == "initial" and result.starts[0].stabilised
    assert result.norm < 0.8 * start
    k = result.controller
    assert np.linalg.eigvals(closed_loop_matrix(PLANTS["healthy"], k)).real.max() <= -SHORT.min_decay * (1 - 1e-6)
    swept, _ = sweep_peak(*HEALTHY.closed_loop(k.a, k.b, k.c, k.d))
    assert swept == pytest.approx(result.norm, rel=1e-4)


def test_optimiser_is_deterministic_per_seed():
    param = Parametrisation(1, 3, 4)
    first = synthesise([HEALTHY], param, SHORT)
    again = synthesise([HEALTHY], param, SHORT)
    np.testing.assert_array_equal(first.parameters, again.parameters)
    assert first.starts == again.starts
    other = synthesise([HEALTHY], param, StructuredOptions(**(SHORT.as_dict() | {"seed": 4})))
    assert not np.array_equal(first.parameters, other.parameters)


def test_multi_model_controller_is_judged_on_its_worst_plant():
    param = Parametrisation(0, 3, 4, zero_outputs=(2,))
    result = synthesise([FAULTY, HEALTHY], param, SHORT, initial=[StateSpace.gain(K_START.d * (np.arange(4) != 2)[:, None])])
    assert not np.any(result.controller.d[2]) and not np.any(result.controller.c[2])
    assert result.norm == max(h.value for h in result.norms)
    assert len(result.loop_abscissa) == 2 and max(result.loop_abscissa) <= -SHORT.min_decay * (1 - 1e-6)
    for mode, norm in zip(("faulty", "healthy"), result.norms):
        k = result.controller
        assert np.linalg.eigvals(closed_loop_matrix(PLANTS[mode], k)).real.max() < 0
        assert norm.value == pytest.approx(sweep_peak(*mixed_sensitivity_plant(PLANTS[mode], WEIGHTS).closed_loop(k.a, k.b, k.c, k.d))[0], rel=1e-4)


def test_unstabilisable_plant_raises():
    plant = GeneralisedPlant(a=[[1.0]], b1=[[1.0]], b2=[[0.0]], c1=[[1.0]], c2=[[1.0]], d11=[[0.0]], d12=[[1.0]], d21=[[1.0]], n_loop=1)
    with pytest.raises(StabilisationFailed, match="none of 2 starts"):
        synthesise([plant], Parametrisation(1, 1, 1), StructuredOptions(random_starts=2, stabilisation_iterations=20))


def test_options_and_dimensions_are_validated():
    with pytest.raises(ValueError, match="min_decay"):
        StructuredOptions(min_decay=0.0)
    with pytest.raises(ValueError, match="counts"):
        StructuredOptions(random_starts=-1)
    with pytest.raises(ValueError, match="measurements"):
        synthesise([HEALTHY], Parametrisation(0, 2, 4), SHORT)
    assert StructuredOptions.from_spec({"seed": 5, "weights": "ignored", "bfgs_iterations": 7.0}).bfgs_iterations == 7
