"""Chapter-7 inner loop (seed 7.6) without flying it: what the rotor lag does to each design, and the runtime.

Linear tests first show what the 0.2 s rotor lag (in no chapter-7 design model) does
to each design, and which ones the ``"auto"`` rotor-lag compensation compensates; the
rest checks the runtime (sign conventions, integrators, rules, refusals). The seed's
flights (min vs relaxed switching, no detector, the constant baseline) fly through the
graph's cores in quad_bringup/test/test_flight_ch7.py.
"""

import math

import numpy as np
import pytest
import scipy.linalg

from quad_control.configuration import build_flight_controller, controller_config_from_parameters
from quad_control.gains.catalogue import GAINS_DIR
from quad_control.gains.discretisation import discretise
from quad_control.gains.gainfile import load_gain_file
from quad_control.gains.models import build_model
from quad_control.inner_loop import COMMON
from quad_control.min_switching import (
    AUTO_COMPENSATION_S,
    MinSwitchingInnerLoop,
    MinSwitchingOptions,
    SwitchingRule,
    frozen_loop_radius,
)
from quad_control.outer_loop import AttitudeSetpoint
from quad_control.switching_rules import min_switching, relaxed_min_switching
from quad_sim.errors import ParameterError
from quad_sim.params import VehicleParams

P = VehicleParams()
DT = 0.004
HINF = ("ch7_switched_hinf_min", "ch7_switched_hinf_relaxed")
H2 = ("ch7_switched_h2_min", "ch7_switched_h2_relaxed")
CONSTANT = "ch7_robust_h2_constant"
SWITCHED = HINF + H2


@pytest.fixture(scope="module")
def designs():
    return {name: load_gain_file(GAINS_DIR / f"{name}.yaml", P) for name in SWITCHED + (CONSTANT, "ch7_switched_hinf_output_feedback")}


@pytest.fixture(scope="module")
def vertices():
    return build_model("ch7_augmented_rotational", P, faulty_motor=3, degraded_effectiveness=0.5).models


def radii(design, vertices, compensation):
    return [frozen_loop_radius(design.controllers[m].d, v, P, DT, compensation) for m in design.modes for v in vertices]


# --- why: the rotor lag, at the control rate ---------------------------------------------


def continuous_loop_max_real(gain, vertex, lag):
    """Max real part of the continuous loop [x (6), f (4), z (3)] with rotor lag `lag` [s], built independently."""
    a = np.zeros((13, 13))
    a[:6, :6], a[:6, 6:10] = vertex.a[:6, :6], vertex.b[:6]
    a[6:10, :6], a[6:10, 10:] = gain[:, :6] / lag, gain[:, 6:] / lag
    a[6:10, 6:10] -= np.eye(4) / lag
    a[10:, :3] = -np.eye(3)
    return np.linalg.eigvals(a).real.max()


def test_frozen_loop_radius_is_the_sampled_continuous_loop(designs, vertices):
    k = designs["ch7_switched_h2_min"].controllers["healthy"].d
    for compensation, lag in ((None, P.rotor_time_constant), (0.05, 0.05)):
        for v in vertices:
            fine = 1e-4  # radius ~ exp(dt max Re s) as dt -> 0; the compensator turns tau into tau_c
            assert math.log(frozen_loop_radius(k, v, P, fine, compensation)) / fine == pytest.approx(continuous_loop_max_real(k, v, lag), abs=0.02)


def test_rotor_lag_decides_which_designs_need_compensation(designs, vertices):
    tau_c = AUTO_COMPENSATION_S
    for name in HINF:  # tolerate the plant's 0.2 s rotors as they are (worst 0.9991), decay faster compensated (0.9904)
        assert max(radii(designs[name], vertices, None)) < 1.0
        assert max(radii(designs[name], vertices, tau_c)) < max(radii(designs[name], vertices, None)) - 0.005
    for name in H2:  # unstable on the 0.2 s rotors (1.0042), stable once compensated to 0.05 s (0.9968)
        assert max(radii(designs[name], vertices, None)) > 1.003 and max(radii(designs[name], vertices, tau_c)) < 0.998
    healthy, degraded = radii(designs[CONSTANT], vertices, None)[:2]
    assert healthy > 1.005 and degraded > 1.005  # constant robust H2 (healthy-mode weights): 1.0061, 1.0068
    assert max(radii(designs[CONSTANT], vertices, tau_c)) < 0.995  # stable on both vertices once compensated (0.9906)
    assert max(radii(designs[CONSTANT], vertices, 0.02)) < max(radii(designs[CONSTANT], vertices, tau_c)) - 0.005  # 0.979
    chosen = {name: MinSwitchingInnerLoop(designs[name], P).rotor_lag_compensation_s for name in SWITCHED + (CONSTANT,)}
    assert chosen == {n: tau_c for n in SWITCHED + (CONSTANT,)}  # "auto": compensation lowers every worst radius


def test_output_feedback_design_is_not_flown_at_250_hz(designs):
    """Its fast controller pole is far beyond Nyquist, and its loop with the rotor lag is unstable."""
    design = designs["ch7_switched_hinf_output_feedback"]
    nyquist = math.pi / DT  # 785 rad/s
    plant6 = build_model("ch7_rotational", P, faulty_motor=3, degraded_effectiveness=0.5).models
    for mode in design.modes:
        k = design.controllers[mode]
        assert np.abs(np.linalg.eigvals(k.a)).max() > 4.0 * nyquist  # -22136 (healthy), -3606 (degraded) rad/s
        kd = discretise(k, DT, "zoh").controller
        for v in plant6:
            for lag in (None, P.rotor_time_constant, AUTO_COMPENSATION_S):  # 0.05 s: the compensated rotor, approximately
                n = 6 if lag is None else 10
                a = np.zeros((n, n))
                a[:6, :6] = v.a
                if lag is None:
                    b = v.b
                else:
                    a[:6, 6:], a[6:, 6:] = v.b, -np.eye(4) / lag
                    b = np.vstack([np.zeros((6, 4)), np.eye(4) / lag])
                zoh = scipy.linalg.expm(np.block([[a, b], [np.zeros((4, n + 4))]]) * DT)
                ad, bd, c = zoh[:n, :n], zoh[:n, n:], np.hstack([v.c, np.zeros((3, n - 6))])
                # e = -y (r = 0, seed 6.24 convention), u = C_k x_k + D_k e
                loop = np.block([[ad - bd @ kd.d @ c, bd @ kd.c], [-kd.b @ c, kd.a]])
                radius = np.abs(np.linalg.eigvals(loop)).max()
                assert (radius < 0.99) if lag is None else (radius > 1.001)  # 0.982 ideal rotors; 1.0014-1.005 with the lag


# --- the runtime ----------------------------------------------------------------------------


def setpoint(roll=0.0, pitch=0.0):
    return AttitudeSetpoint(roll, pitch, P.weight, (0.0, 0.0, 0.0), False)


def test_sign_conventions_restore_every_axis(designs, vertices):
    """u = +K x~ with x~ = [angle - reference, rates, integral of (reference - angle)]: every axis is restored."""
    for name in SWITCHED:
        design = designs[name]
        for mode in design.modes:
            k = design.controllers[mode].d
            for v in vertices:
                for axis in range(3):  # angle feedback decelerates its own axis, the integral pushes back
                    assert v.b[3 + axis] @ k[:, axis] < 0.0 < v.b[3 + axis] @ k[:, 6 + axis]
    loop = MinSwitchingInnerLoop(designs["ch7_switched_hinf_min"], P, MinSwitchingOptions(rotor_lag_compensation_s=None))
    command = loop.step(setpoint(roll=0.01, pitch=-0.02), np.zeros(12))
    assert command.state[:3] == pytest.approx((-0.01, 0.02, 0.0)) and command.error == pytest.approx((0.01, -0.02, 0.0))
    accel = vertices[0].b @ np.array(command.deviation)
    assert accel[3] > 0.0 and accel[4] < 0.0  # towards phi_d > 0 and theta_d < 0
    assert sum(command.forces) == pytest.approx(P.weight + sum(command.deviation))  # trim u_f / 4 each, off the limits


def test_integrators_are_forward_euler_and_wrap_yaw(designs):
    loop = MinSwitchingInnerLoop(designs["ch7_switched_h2_min"], P, MinSwitchingOptions(heading=3.0))
    y = np.zeros(12)
    y[2] = -3.0  # heading error 6 rad wraps to 6 - 2 pi
    for k in range(10):
        command = loop.step(setpoint(roll=0.01), y)
        assert command.state[6:] == pytest.approx(k * DT * np.array([0.01, 0.0, 6.0 - 2.0 * math.pi]))  # before this sample's update
    assert loop.integrals == pytest.approx(10 * DT * np.array([0.01, 0.0, 6.0 - 2.0 * math.pi]))
    literal = MinSwitchingInnerLoop(designs["ch7_switched_h2_min"], P, MinSwitchingOptions(error_coordinates=False))
    assert literal.step(setpoint(roll=0.01), y).state[:3] == pytest.approx((0.0, 0.0, -3.0))  # (7.83): raw angles


def test_rules_agree_with_the_reference_functions_and_count_switches(designs):
    rng = np.random.default_rng(7)
    scale = np.array([0.05, 0.05, 0.05, 0.3, 0.3, 0.3, 0.02, 0.02, 0.02])
    for name, rule in (("ch7_switched_hinf_min", "min"), ("ch7_switched_hinf_relaxed", "relaxed"), ("ch7_switched_hinf_relaxed", "min")):
        loop = MinSwitchingInnerLoop(designs[name], P, MinSwitchingOptions(rule=rule))
        assert loop.rule is SwitchingRule(rule) and loop.mu == (1.09 if rule == "relaxed" else 1.0)
        kept = 0
        for _ in range(2000):
            x = rng.normal(size=9) * scale
            active = int(rng.integers(2))
            loop.active = active
            expected = relaxed_min_switching(x, loop.lyapunov, active, loop.mu) if rule == "relaxed" else min_switching(x, loop.lyapunov)
            assert loop.select(x)[0] == expected
            kept += expected == active != min_switching(x, loop.lyapunov)
        assert (kept > 50) == (rule == "relaxed")  # the relaxed rule holds on to the active gain where min would switch
    loop = MinSwitchingInnerLoop(designs["ch7_switched_hinf_min"], P)
    modes = []
    for _ in range(400):
        y = np.zeros(12)
        y[3:6] = rng.normal(size=3) * 0.05
        modes.append(loop.step(setpoint(), y).mode)
    assert loop.switches == sum(a != b for a, b in zip(modes, modes[1:])) > 0 and loop.mode == modes[-1]
    constant = MinSwitchingInnerLoop(designs[CONSTANT], P)
    assert constant.step(setpoint(), np.ones(12) * 0.01).mode == COMMON and constant.switches == 0


def test_bad_input_is_refused(designs):
    loop = MinSwitchingInnerLoop(designs["ch7_switched_hinf_min"], P)
    with pytest.raises(ValueError, match="reads no fault decision"):
        loop.step(setpoint(), np.zeros(12), "healthy")
    with pytest.raises(ValueError, match="12-entry"):
        loop.step(setpoint(), np.zeros(9))
    with pytest.raises(ValueError, match="relaxed rule needs a design solved with mu > 1"):
        MinSwitchingInnerLoop(designs["ch7_switched_hinf_min"], P, MinSwitchingOptions(rule="relaxed"))
    with pytest.raises(ValueError, match="cannot run the 'constant' rule"):
        MinSwitchingInnerLoop(designs["ch7_switched_h2_min"], P, MinSwitchingOptions(rule="constant"))
    with pytest.raises(ValueError, match="cannot run the 'min' rule"):
        MinSwitchingInnerLoop(designs[CONSTANT], P, MinSwitchingOptions(rule="min"))
    with pytest.raises(ValueError, match="not the chapter-7 augmented model"):
        MinSwitchingInnerLoop(designs["ch7_switched_hinf_output_feedback"], P)
    for bad in ({"rule": "fastest"}, {"rotor_lag_compensation_s": -0.1}, {"rotor_lag_compensation_s": "sometimes"}, {"dt": 0.0}, {"heading": math.nan}):
        with pytest.raises(ValueError, match=f"MinSwitchingOptions.{next(iter(bad))}"):
            MinSwitchingOptions(**bad)


def test_the_controller_parameters_choose_the_chapter_7_rotor_lag_compensation():
    """``ch7_rotor_lag_compensation``: auto (default, the design decides), off, or fixed to ``rotor_lag_compensation_s``."""

    def compensation(**values):
        controller = build_flight_controller(controller_config_from_parameters({"inner_design": "ch7_switched_h2_min", **values}))
        return controller.inner.rotor_lag_compensation_s

    assert compensation() == AUTO_COMPENSATION_S  # "auto" compensates every committed design
    assert compensation(ch7_rotor_lag_compensation="off") is None
    assert compensation(ch7_rotor_lag_compensation="fixed", rotor_lag_compensation_s=0.02) == 0.02
    assert compensation(rotor_lag_compensation_s=0.02) == AUTO_COMPENSATION_S  # chapter 6's value alone does not reach chapter 7
    with pytest.raises(ParameterError, match="'ch7_rotor_lag_compensation' = 'sometimes'"):
        compensation(ch7_rotor_lag_compensation="sometimes")
    with pytest.raises(ParameterError, match="fixed needs a time constant > 0 s"):
        compensation(ch7_rotor_lag_compensation="fixed", rotor_lag_compensation_s=0.0)
