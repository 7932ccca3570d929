"""Mixed-sensitivity weights (5.9)-(5.11), Table 5.2 and the S/KS/T generalised plant."""

import numpy as np
import pytest

from quad_control.gains.design import StateSpace
from quad_control.gains.models import attitude_altitude, closed_loop_matrix
from quad_control.synthesis.hinf_norm import frequency_response
from quad_control.synthesis.weights import (
    TABLE_5_2,
    TABLE_5_2_W2,
    ChannelWeights,
    GeneralisedPlant,
    loop_report,
    mixed_sensitivity_plant,
    sensitivities,
    weights_from_spec,
)
from quad_sim import VehicleParams

MODEL = attitude_altitude(VehicleParams()).models[0]
WEIGHTS = weights_from_spec([TABLE_5_2[o] for o in MODEL.outputs], TABLE_5_2_W2, 4)
OMEGAS = np.array([0.0, 1e-3, 0.3, 2.0, 40.0])
# A stabilising static gain: errors -> rotor forces commanding angular / vertical accelerations diag(20, 20, 5, 2) e.
K_STATIC = StateSpace.gain(np.linalg.pinv(MODEL.b[4:8]) @ np.diag([20.0, 20.0, 5.0, 2.0]))


def realisation_response(abcd, omega):
    a, b, c, d = (np.array([[v]]) for v in abcd)
    return frequency_response(a, b, c, d, omega)[:, 0, 0]


def test_table_5_2_is_the_seeds():
    assert [TABLE_5_2[o]["omega_BS"] for o in ("phi", "theta", "psi", "z")] == [1.0, 0.25, 0.8, 3.0]
    assert all(TABLE_5_2[o] | {"omega_BS": 0} == {"A_S": 3e-4, "A_T": 0.05, "M_S": 2.0, "M_T": 2.0, "omega_BS": 0, "omega_BT": 10.0} for o in TABLE_5_2)
    assert TABLE_5_2_W2 == 1.0


@pytest.mark.parametrize("channel", [TABLE_5_2["phi"], TABLE_5_2["z"]])
def test_weight_asymptotes_and_realisations(channel):
    w = ChannelWeights.from_dict(channel)
    assert abs(w.w1_response(0.0)) == pytest.approx(1.0 / w.a_s)  # |S(0)| <= A_S
    assert abs(w.w1_response(1e9)) == pytest.approx(1.0 / w.m_s, rel=1e-6)  # peak |S| <= M_S
    assert abs(w.w3_response(0.0)) == pytest.approx(1.0 / w.m_t)
    assert abs(w.w3_response(1e9)) == pytest.approx(1.0 / w.a_t, rel=1e-6)
    assert abs(w.w1_response(w.omega_bs)) == pytest.approx(1.0, rel=0.3)  # |W1| crosses 1 near omega_BS
    np.testing.assert_allclose(realisation_response(w.w1(), OMEGAS), w.w1_response(OMEGAS), rtol=1e-12)
    np.testing.assert_allclose(realisation_response(w.w3(), OMEGAS), w.w3_response(OMEGAS), rtol=1e-12)
    assert ChannelWeights.from_dict(w.as_dict()) == w


@pytest.mark.parametrize(
    "change, message",
    [({"A_S": 0.0}, "A_S|a_s"), ({"A_S": 0.6}, "A_S M_S"), ({"A_T": 0.6}, "A_T M_T"), ({"M_S": float("nan")}, "m_s")],
)
def test_bad_weights_are_rejected(change, message):
    with pytest.raises(ValueError, match=message):
        ChannelWeights.from_dict(TABLE_5_2["phi"] | change)


def test_weights_spec_errors_name_the_problem():
    with pytest.raises(ValueError, match="missing keys"):
        ChannelWeights.from_dict({"A_S": 1e-3})
    with pytest.raises(ValueError, match="4 values"):
        weights_from_spec([TABLE_5_2["phi"]] * 4, [1.0, 1.0], 4)
    with pytest.raises(ValueError, match="outputs"):
        mixed_sensitivity_plant(MODEL, weights_from_spec([TABLE_5_2["phi"]] * 3, 1.0, 4))


@pytest.mark.filterwarnings(r"ignore:connect\(\) is deprecated:FutureWarning")
def test_generalised_plant_matches_python_control_augw():
    import control

    g = control.ss(MODEL.a, MODEL.b, MODEL.c, MODEL.d)
    w1 = control.append(*[control.tf([1 / c.m_s, c.omega_bs], [1, c.omega_bs * c.a_s]) for c in WEIGHTS.channels])
    w3 = control.append(*[control.tf([1 / c.omega_bt, 1 / c.m_t], [c.a_t / c.omega_bt, 1]) for c in WEIGHTS.channels])
    reference = control.augw(g, w1, control.ss([], [], [], np.eye(4)), w3)
    ours = mixed_sensitivity_plant(MODEL, WEIGHTS).matrices()
    for omega in OMEGAS[1:]:
        np.testing.assert_allclose(frequency_response(*ours, [omega])[0], reference(1j * omega), rtol=1e-9, atol=1e-9)


def test_closed_loop_is_w1s_w2ks_w3t():
    plant = mixed_sensitivity_plant(MODEL, WEIGHTS)
    k = K_STATIC
    cl = plant.closed_loop(k.a, k.b, k.c, k.d)
    for omega in OMEGAS[2:]:
        g = frequency_response(MODEL.a, MODEL.b, MODEL.c, MODEL.d, [omega])[0]
        s = np.linalg.inv(np.eye(4) + g @ k.d)
        w1 = np.diag([c.w1_response(omega) for c in WEIGHTS.channels])
        w3 = np.diag([c.w3_response(omega) for c in WEIGHTS.channels])
        expected = np.vstack([w1 @ s, np.diag(WEIGHTS.w2) @ k.d @ s, w3 @ (np.eye(4) - s)])
        np.testing.assert_allclose(frequency_response(*cl, [omega])[0], expected, rtol=1e-8, atol=1e-10)


def test_sensitivities_add_to_identity_and_report_is_consistent():
    s_sys, t_sys = sensitivities(MODEL, K_STATIC)
    for omega in OMEGAS[2:]:
        np.testing.assert_allclose(frequency_response(*s_sys, [omega])[0] + frequency_response(*t_sys, [omega])[0], np.eye(4), atol=1e-10)
    np.testing.assert_array_equal(s_sys[0], closed_loop_matrix(MODEL, K_STATIC))
    report = loop_report(MODEL, WEIGHTS, K_STATIC)
    assert report["order"] == 0.0 and report["loop_spectral_abscissa"] < 0
    assert report["s_peak_db"] > 0.0 and report["hinf_norm"] >= 10 ** (report["s_peak_db"] / 20) / WEIGHTS.channels[0].m_s - 1e-9


def test_loop_report_refuses_an_unstable_loop():
    with pytest.raises(ArithmeticError, match="unstable"):
        loop_report(MODEL, WEIGHTS, StateSpace.gain(-K_STATIC.d))


def test_generalised_plant_keeps_weights_outside_the_loop():
    plant = mixed_sensitivity_plant(MODEL, WEIGHTS)
    assert plant.n_loop == 8 and plant.order == 16 and plant.dims == (4, 4, 12, 4)
    a, b2, c2 = plant.loop()
    np.testing.assert_array_equal(a, MODEL.a)
    np.testing.assert_array_equal(c2, -MODEL.c)
    bad = dict(a=plant.a.copy(), b1=plant.b1, b2=plant.b2, c1=plant.c1, c2=plant.c2, d11=plant.d11, d12=plant.d12, d21=plant.d21, n_loop=8)
    bad["a"][0, 10] = 1.0
    with pytest.raises(ValueError, match="outside the loop"):
        GeneralisedPlant(**bad)
