"""Outer translational-velocity PI loop (seed 6.3.3): bandwidth separation, S peak, gains."""

import math

import control as ct
import numpy as np
import pytest

from quad_control.gains.design import DesignKind
from quad_control.gains.models import closed_loop_matrix, translational
from quad_control.synthesis import outer_pi
from quad_sim.params import VehicleParams

PARAMS = VehicleParams()


def closed_loop_response(design, w):
    """T(jw) and S(jw) of axis x from the state-space closed loop (6.24)-(6.25), independent of the design's formulas."""
    plant = translational(PARAMS).models[0]
    k = design.controllers["healthy"]
    a_cl = closed_loop_matrix(plant, k)
    b_r = np.vstack([plant.b @ k.d, k.b])
    c_y = np.hstack([plant.c, np.zeros((3, k.order))])
    t = np.array([(c_y @ np.linalg.solve(1j * x * np.eye(a_cl.shape[0]) - a_cl, b_r))[0, 0] for x in np.atleast_1d(w)])
    return t, 1.0 - t


@pytest.fixture(scope="module")
def design():
    return outer_pi.design_outer_pi(PARAMS)


def test_default_design_is_a_pi_on_the_translational_model(design):
    assert design.kind is DesignKind.PI and design.model == "translational" and design.modes == ("healthy",)
    k = design.controllers["healthy"]
    assert k.order == 3 and k.shape == (3, 3) and k.dt is None
    np.testing.assert_array_equal(k.a, np.zeros((3, 3)))
    np.testing.assert_allclose(k.c, design.achieved["ki"] * np.eye(3))
    np.testing.assert_allclose(k.d, design.achieved["kp"] * np.eye(3))
    assert design.achieved["kp"] > 0 and design.achieved["ki"] > 0


def test_axis_model_comes_from_the_plant_parameters():
    a, b = outer_pi.axis_coefficients(PARAMS)
    assert a == pytest.approx(PARAMS.translational_drag / PARAMS.mass, rel=1e-6)
    assert b == pytest.approx(1 / PARAMS.mass, rel=1e-6)


def test_outer_bandwidth_is_the_inner_one_over_the_separation_ratio(design):
    spec = outer_pi.DEFAULT_SPECS["ch6_outer_pi"]
    bw = design.achieved["bandwidth_rad_s"]
    assert bw == pytest.approx(spec["inner_bandwidth_rad_s"] / spec["separation_ratio"], rel=1e-9)
    assert spec["inner_bandwidth_rad_s"] / bw >= spec["separation_ratio"] * (1 - 1e-9)
    assert design.achieved["separation_ratio"] == pytest.approx(spec["separation_ratio"], rel=1e-9)
    t, _ = closed_loop_response(design, [bw, 0.5 * bw, 2 * bw])
    assert abs(t[0]) == pytest.approx(1 / math.sqrt(2), rel=1e-9)  # -3 dB exactly at the reported bandwidth
    assert abs(t[1]) > 1 / math.sqrt(2) > abs(t[2])


def test_bandwidth_agrees_with_python_control(design):
    a, b = outer_pi.axis_coefficients(PARAMS)
    loop = ct.tf([design.achieved["kp"] * b, design.achieved["ki"] * b], [1.0, a, 0.0])
    assert float(ct.bandwidth(ct.feedback(loop, 1))) == pytest.approx(design.achieved["bandwidth_rad_s"], rel=1e-2)


def test_sensitivity_peak_and_bandwidth_are_those_of_the_closed_loop(design):
    w = np.geomspace(1e-3, 1e3, 20001)
    _, s = closed_loop_response(design, w)
    mag_db = 20 * np.log10(np.abs(s))
    assert design.achieved["sensitivity_peak_db"] == pytest.approx(mag_db.max(), abs=1e-6)
    assert design.achieved["sensitivity_peak_rad_s"] == pytest.approx(w[np.argmax(mag_db)], rel=1e-3)
    assert 0 < design.achieved["sensitivity_peak_db"] < 1.0  # mild: below 1 dB
    _, s_b = closed_loop_response(design, design.achieved["sensitivity_bandwidth_rad_s"])
    assert abs(s_b[0]) == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    assert mag_db[0] < -60  # integral action: no steady-state velocity error


def test_closed_loop_poles_are_the_placed_ones(design):
    wn, zeta = design.achieved["natural_frequency_rad_s"], outer_pi.DEFAULT_SPECS["ch6_outer_pi"]["damping"]
    poles = np.linalg.eigvals(closed_loop_matrix(translational(PARAMS).models[0], design.controllers["healthy"]))
    expected = np.roots([1.0, 2 * zeta * wn, wn * wn])
    for p in expected:
        assert np.sum(np.abs(poles - p) < 1e-6) == 3  # one pair per axis


def test_separation_ratio_is_a_setting():
    d = outer_pi.design_outer_pi(PARAMS, {"inner_bandwidth_rad_s": 5.0, "separation_ratio": 10.0, "damping": 0.6})
    assert d.achieved["bandwidth_rad_s"] == pytest.approx(0.5, rel=1e-9)
    assert d.settings["separation_ratio"] == 10.0 and d.settings["inner_bandwidth_rad_s"] == 5.0


@pytest.mark.parametrize(
    "spec, error, match",
    [
        ({"inner_bandwidth_rad_s": 3.5, "separation_ratio": 1.0, "damping": 0.7}, ValueError, "separation_ratio > 1"),
        ({"inner_bandwidth_rad_s": -1.0, "separation_ratio": 5.0, "damping": 0.7}, ValueError, "inner_bandwidth_rad_s > 0"),
        ({"inner_bandwidth_rad_s": 3.5, "separation_ratio": 5.0, "damping": 0.8}, ValueError, "damping"),
        ({"inner_bandwidth_rad_s": 3.5, "separation_ratio": 5.0}, KeyError, "damping"),
        ({"inner_bandwidth_rad_s": 0.01, "separation_ratio": 5.0, "damping": 0.7}, ValueError, "positive K_p"),
    ],
)
def test_bad_specs_are_refused(spec, error, match):
    with pytest.raises(error, match=match):
        outer_pi.design_outer_pi(PARAMS, spec)
