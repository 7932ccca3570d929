"""Explicit discretisation of controllers (Tustin with prewarp, ZOH) and the discrete closed-loop check."""

import math

import control as ct
import numpy as np
import pytest

from quad_control.gains import discretisation as disc
from quad_control.gains import models, registry
from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.synthesis import outer_pi
from quad_sim.params import VehicleParams

PARAMS = VehicleParams()
DT = 0.004


def response(sys: StateSpace, x: complex) -> np.ndarray:
    """C (x I - A)^-1 B + D at x (s for continuous, z for discrete)."""
    return sys.c @ np.linalg.solve(x * np.eye(sys.order) - sys.a, sys.b) + sys.d


def test_tustin_of_an_integrator_is_the_trapezoidal_rule():
    d = disc.discretise(StateSpace([[0.0]], [[1.0]], [[1.0]], [[0.0]]), DT)
    assert d.controller.dt == DT and d.record() == {"method": "tustin", "dt_s": DT, "prewarp_rad_s": None}
    for z in (1.5, 0.3 + 0.8j, -0.7 + 0.1j):
        assert response(d.controller, z)[0, 0] == pytest.approx(DT / 2 * (z + 1) / (z - 1), rel=1e-12)


def test_zoh_of_a_first_order_lag_is_exact():
    a = 20.0
    d = disc.discretise(StateSpace([[-a]], [[a]], [[1.0]], [[0.0]]), DT, method="zoh")
    pole = math.exp(-a * DT)
    assert d.controller.a[0, 0] == pytest.approx(pole, rel=1e-12)
    for z in (1.0, 0.2 + 0.5j):
        assert response(d.controller, z)[0, 0] == pytest.approx((1 - pole) / (z - pole), rel=1e-12)


def test_prewarped_tustin_matches_the_continuous_response_at_the_prewarp_frequency():
    wn, zeta, wp = 300.0, 0.3, 300.0
    g = StateSpace([[0.0, 1.0], [-wn * wn, -2 * zeta * wn]], [[0.0], [wn * wn]], [[1.0, 0.0]], [[0.0]])
    exact = response(g, 1j * wp)[0, 0]
    warped = disc.discretise(g, DT, prewarp_rad_s=wp)
    plain = disc.discretise(g, DT)
    z = np.exp(1j * wp * DT)
    assert response(warped.controller, z)[0, 0] == pytest.approx(exact, rel=1e-10)
    assert abs(response(plain.controller, z)[0, 0] - exact) > 1e-2 * abs(exact)  # plain Tustin warps 300 rad/s
    assert warped.record()["prewarp_rad_s"] == wp


def test_tustin_agrees_with_python_control_and_keeps_dc_gain():
    g = StateSpace([[-1.0, 2.0], [0.0, -30.0]], [[0.0], [1.0]], [[1.0, 1.0]], [[0.5]])
    d = disc.discretise(g, DT)
    ref = ct.c2d(ct.ss(g.a, g.b, g.c, g.d), DT, method="tustin")
    for z in (0.9 + 0.3j, -0.2j):
        assert response(d.controller, z)[0, 0] == pytest.approx(complex(ref(z)), rel=1e-10)
    assert response(d.controller, 1.0)[0, 0] == pytest.approx(response(g, 0.0)[0, 0], rel=1e-12)


def test_static_gain_is_unchanged():
    d = disc.discretise(StateSpace.gain(np.array([[2.0, -1.0]])), DT, method="zoh")
    assert d.controller.order == 0 and d.controller.dt == DT
    np.testing.assert_array_equal(d.controller.d, [[2.0, -1.0]])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"method": "euler"}, "method"),
        ({"method": "zoh", "prewarp_rad_s": 10.0}, "only meaningful for 'tustin'"),
        ({"prewarp_rad_s": math.pi / DT}, "Nyquist"),
        ({"dt_s": 0.0}, "dt_s"),
    ],
)
def test_bad_discretisation_requests_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        disc.discretise(StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), **{"dt_s": DT, **kwargs})


def test_an_already_discrete_controller_is_refused():
    with pytest.raises(ValueError, match="already discrete"):
        disc.discretise(StateSpace([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=DT))


def test_discrete_closed_loop_radius_of_an_integrator_with_gain_k():
    # Plant 1/s with ZOH, static controller k: x+ = (1 - k dt) x.
    plant = StateSpace([[0.0]], [[1.0]], [[1.0]], [[0.0]])
    for k in (100.0, 600.0):
        radius = disc.discrete_closed_loop_radius(plant, StateSpace.gain([[k]], dt=DT))
        assert radius == pytest.approx(abs(1 - k * DT), rel=1e-12)
    with pytest.raises(ValueError, match="continuous"):
        disc.discrete_closed_loop_radius(plant, StateSpace.gain([[1.0]]))


def test_lqg_inner_loop_stays_stable_at_250_hz():
    plant = models.iloc_rotational(PARAMS, 3)["healthy"]
    k, _, _ = ct.lqr(plant.a, plant.b, 10 * np.eye(6), np.eye(4))
    gain, _, _ = ct.lqe(plant.a, np.eye(6), plant.c, np.eye(6), 1e-2 * np.eye(3))
    controller = StateSpace(plant.a - plant.b @ k - gain @ plant.c, -gain, -k, np.zeros((4, 3)))
    continuous = np.linalg.eigvals(models.closed_loop_matrix(plant, controller))
    for method in disc.METHODS:
        radius = disc.discrete_closed_loop_radius(plant, disc.discretise(controller, DT, method=method).controller)
        assert radius < 1.0
        assert radius == pytest.approx(np.exp(continuous.real.max() * DT), abs=5e-3)  # slow poles barely move


def test_discretise_design_records_the_method_and_checks_every_mode():
    pi = outer_pi.design_outer_pi(PARAMS)
    spec = disc.DEFAULT_SPECS["outer"]
    d = disc.discretise_design(pi, PARAMS, spec)
    assert d.settings["discretisation"] == {"method": "tustin", "dt_s": spec["dt_s"], "prewarp_rad_s": None}
    assert d.discrete_controllers["healthy"].dt == spec["dt_s"] and d.controllers["healthy"].dt is None
    poles = np.linalg.eigvals(models.closed_loop_matrix(models.translational(PARAMS).models[0], pi.controllers["healthy"]))
    assert d.achieved["discrete_spectral_radius/healthy"] == pytest.approx(np.abs(np.exp(poles * spec["dt_s"])).max(), abs=1e-4)
    assert d.achieved["kp"] == pi.achieved["kp"]
    registry.verify_modes_stable(d, models.translational(PARAMS))  # what the gain-file loader runs


def test_discretise_design_refuses_a_loop_the_sample_rate_destabilises():
    # u = 100 v_err on dv/dt = -a v + b u: continuous pole -214 1/s, but b k dt = 4.3 > 2 at 50 Hz.
    fast = Design(
        name="test_fast_gain",
        kind=DesignKind.OUTPUT_FEEDBACK,
        description="too fast for 50 Hz",
        model="translational",
        model_args={},
        modes=("healthy",),
        controllers={"healthy": StateSpace.gain(100.0 * np.eye(3))},
    )
    with pytest.raises(disc.DiscretisationError, match=r"mode 'healthy' is unstable after tustin discretisation at dt = 0.02 s"):
        disc.discretise_design(fast, PARAMS, disc.DEFAULT_SPECS["outer"])
