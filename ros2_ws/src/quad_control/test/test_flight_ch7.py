"""Chapter-7 inner loop flown on the nonlinear plant (seed 7.6): min vs relaxed switching, no detector, constant baseline.

The scenario is :func:`quad_control.flight.chapter7_flight`: the time-varying loss
of effectiveness of motor 3 of seed Fig. 7.10 (k = 1, 0.6 from 10 s, 1 from 25 s,
0.9 from 32 s, 0.5 from 40 s; :data:`~quad_control.flight.FIG_7_10_EFFECTIVENESS`)
under the heave demand of Fig. 7.11(a) (levels 0, +/-0.5 m/s,
:data:`~quad_control.flight.FIG_7_11_HEAVE`), 50 s, the seed's sensor noise,
outer loop ``ch6_outer_pi``. No flight has a fault detector (``mode_signal=None``).
Every threshold is checked against numbers computed from the recorded arrays; the
measured values are in the comments. Linear tests first show what the 0.2 s rotor
lag (in no chapter-7 design model) does to each design.
"""

import math

import numpy as np
import pytest
import scipy.linalg

from quad_control.flight import (
    CH7_DURATION_S,
    FIG_7_10_EFFECTIVENESS,
    FIG_7_11_HEAVE,
    GAINS_DIR,
    DelayedFaultMode,
    chapter7_flight,
    fly,
    loss_of_effectiveness_schedule,
)
from quad_control.inner_loop import COMMON, InnerLoop
from quad_control.min_switching import (
    AUTO_COMPENSATION_S,
    MinSwitchingInnerLoop,
    MinSwitchingOptions,
    SwitchingRule,
    frozen_loop_radius,
)
from quad_control.outer_loop import AttitudeSetpoint, VelocityLoop
from quad_control.synthesis.discretisation import discretise
from quad_control.synthesis.gainfile import load_gain_file
from quad_control.synthesis.models import build_model
from quad_control.synthesis.switching_rules import min_switching, relaxed_min_switching
from quad_sim.dynamics import Plant
from quad_sim.sensors import NoiseSpec, SensorModel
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
    for k in range(400):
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
    outer = VelocityLoop(load_gain_file(GAINS_DIR / "ch6_outer_pi.yaml", P).discrete_controllers["healthy"], P)
    sensors = SensorModel(NoiseSpec.noiseless(), np.random.default_rng(0))
    faults = loss_of_effectiveness_schedule()
    with pytest.raises(ValueError, match="reads no fault mode: pass mode_signal=None"):
        fly(Plant(P, faults), sensors, outer, loop, FIG_7_11_HEAVE, 1.0, DelayedFaultMode(faults, 3, 0.1))
    chapter6 = InnerLoop(load_gain_file(GAINS_DIR / "ch6_ilom_inner.yaml", P), P)
    with pytest.raises(ValueError, match="needs a mode_signal"):
        fly(Plant(P, faults), sensors, outer, chapter6, FIG_7_11_HEAVE, 1.0, None)


# --- seed 7.6 flights ---------------------------------------------------------------------------


FLIGHTS = {
    "hinf_min": ("ch7_switched_hinf_min", {}, True),
    "hinf_relaxed": ("ch7_switched_hinf_relaxed", {}, True),
    "hinf_relaxed_gains_min_rule": ("ch7_switched_hinf_relaxed", {"rule": "min"}, True),
    "hinf_min_uncompensated": ("ch7_switched_hinf_min", {"rotor_lag_compensation_s": None}, True),
    "h2_min": ("ch7_switched_h2_min", {}, True),
    "h2_relaxed": ("ch7_switched_h2_relaxed", {}, True),
    "constant": (CONSTANT, {}, True),
    "constant_noise_free": (CONSTANT, {}, False),
    "constant_noise_free_tau_c_0.02": (CONSTANT, {"rotor_lag_compensation_s": 0.02}, False),
}


@pytest.fixture(scope="module")
def flights():
    return {
        key: chapter7_flight(name, options=MinSwitchingOptions(**kw), noise=NoiseSpec() if noisy else NoiseSpec.noiseless())
        for key, (name, kw, noisy) in FLIGHTS.items()
    }


def window(record, start, end):
    return (record.time >= start) & (record.time < end)


def attitude_error_deg(record):
    error = record.state[:, :3] - record.attitude_reference
    error[:, 2] = np.remainder(error[:, 2] + math.pi, 2.0 * math.pi) - math.pi
    return np.degrees(error)


def rms(a, axis=0):
    return np.sqrt(np.mean(np.square(a), axis=axis))


def tilt_deg(record):
    return np.degrees(np.hypot(record.state[:, 0], record.state[:, 1]))


def heave_error(record):
    return record.state[:, 11] - record.velocity_reference[:, 2]


def test_scenario_is_the_fig_7_10_profile(flights):
    record = flights["hinf_min"]
    assert len(record.time) == round(CH7_DURATION_S / DT) and record.time[0] == 0.0
    faults = loss_of_effectiveness_schedule()
    k = np.array([faults.motor_state(3, t).effectiveness for t in record.time])
    for (t0, k0), (t1, k1) in zip(FIG_7_10_EFFECTIVENESS, FIG_7_10_EFFECTIVENESS[1:]):
        if t1 > t0:  # the approximation is steps: every segment of positive length is flat
            assert k0 == k1 and np.all(k[window(record, t0, t1)] == k0)
    assert np.all(k[record.time >= 40.0] == 0.5) and sorted(set(k)) == [0.5, 0.6, 0.9, 1.0]
    assert np.array_equal(record.mode == 2, k < 1.0)  # the true mode is recorded; no controller reads it


@pytest.mark.parametrize("key", ["hinf_min", "h2_min", "hinf_relaxed", "h2_relaxed"])
def test_state_dependent_switching_tracks_without_a_detector(flights, key):
    record = flights[key]
    assert record.lost_at is None and len(record.time) == round(CH7_DURATION_S / DT)
    error = attitude_error_deg(record)
    assert np.all(rms(error) < 0.5)  # whole flight, per axis: hinf_min 0.12/0.15/0.10 deg, h2_min 0.07/0.38/0.33
    for start, end in ((10.0, 25.0), (32.0, 40.0), (40.0, 50.0)):  # every LOE level, LOE 0.5 at the end included
        assert np.all(rms(error[window(record, start, end)]) < 1.0)  # worst: h2_min pitch 0.57 deg over 40-50 s
    assert tilt_deg(record).max() < 5.0  # hinf_min 0.9, h2_min 3.4 deg
    assert np.abs(record.state[:, 9:11]).max() < 0.3  # horizontal demand 0: hinf 0.04, h2 0.16 m/s
    assert rms(heave_error(record)) < 0.2  # 0.15-0.17 m/s
    for t_end in (15.0, 20.0, 28.0, 36.0, 44.0, 50.0):  # last second of each heave level, faults changing inside
        assert abs(heave_error(record)[window(record, t_end - 1.0, t_end)].mean()) < 0.2  # worst hinf_min 0.16 m/s at 44 s
    # The rule, fed the measured state only, runs the degraded vertex's gain through the LOE ...
    for start, end in ((10.0, 25.0), (40.0, 50.0)):
        assert np.mean(record.controller[window(record, start, end)] == 2) > 0.8  # 0.92-1.0
    # ... and the rotors stay within their limits as sent.
    assert record.commands.min() >= P.min_rotor_force and record.commands.max() <= P.max_rotor_force


def test_uncompensated_hinf_loses_lift_to_the_rotor_speed_lag(flights):
    """Why "auto" compensates the H-inf designs too, although their loops tolerate the 0.2 s lag.

    Uncompensated, the barely damped loop (worst radius 0.9991) keeps the rotors dithering,
    and a rotor whose speed lags (f = s^2) delivers the square of its mean speed, less than
    its mean demand: lift is lost and the heave levels end far off.
    """
    bare, compensated = flights["hinf_min_uncompensated"], flights["hinf_min"]
    assert bare.lost_at is None and MinSwitchingInnerLoop(load_gain_file(GAINS_DIR / "ch7_switched_hinf_min.yaml", P), P).rotor_lag_compensation_s == AUTO_COMPENSATION_S
    deficit = {k: np.mean(r.thrust - r.forces.sum(axis=1)) for k, r in (("bare", bare), ("compensated", compensated))}
    assert deficit["bare"] > deficit["compensated"] + 0.04  # lift demanded but not delivered: 0.133 vs 0.076 N
    ends = {k: max(abs(heave_error(r)[window(r, t - 1.0, t)].mean()) for t in (15.0, 20.0, 28.0, 36.0, 44.0, 50.0)) for k, r in (("bare", bare), ("compensated", compensated))}
    assert ends["bare"] > 0.3 and ends["compensated"] < 0.2  # 0.47 vs 0.16 m/s
    assert rms(heave_error(bare)) > 1.3 * rms(heave_error(compensated))  # 0.240 vs 0.152 m/s
    assert tilt_deg(bare).max() > 2.0 * tilt_deg(compensated).max()  # 3.0 vs 0.9 deg
    # The compensator's gain (~3.9) puts more of the commands on the rotor limits (6 % vs 0.4 %), at no cost here.
    saturated = {k: ((r.commands <= P.min_rotor_force) | (r.commands >= P.max_rotor_force)).mean() for k, r in (("bare", bare), ("compensated", compensated))}
    assert saturated["bare"] < 0.02 and saturated["compensated"] < 0.1


def test_relaxed_rule_switches_far_less(flights):
    switches = {key: len(flights[key].switch_indices()) for key in FLIGHTS if flights[key].lost_at is None}
    # Same gains and Lyapunov matrices (the relaxed H-inf file), only the rule differs: 3127 vs 151.
    assert switches["hinf_relaxed"] < 0.1 * switches["hinf_relaxed_gains_min_rule"]
    # The seed's comparison, min-switching design vs relaxed design: H-inf 2999 vs 151, H2 302 vs 129.
    assert switches["hinf_relaxed"] < 0.1 * switches["hinf_min"]
    assert switches["h2_relaxed"] < 0.7 * switches["h2_min"]
    # Min-switching chatters under the seed's noise: mean time between H-inf switches ~17 ms (4 periods).
    assert CH7_DURATION_S / switches["hinf_min"] < 0.05
    assert switches["hinf_relaxed"] > 0 and switches["h2_relaxed"] > 0  # the relaxed rule does switch


def test_constant_robust_h2_baseline_holds_attitude_but_loses_lift(flights):
    """The seed's conservative baseline (7.6): one robust H2 gain for the whole LOE polytope.

    The committed gain file uses the healthy-mode H2 weights with poles inside |s| < 60 rad/s,
    not the weights that reproduce the seed's H2 norm 2.82 (gains/REPORT.md, designs.yaml
    say why: that gain, up to 1085 N per rad s on motor 3, turned the seed's sensor noise into
    bang-bang on M3 and lost the vehicle 2.1 s into the flight). This one flies the whole of
    Fig. 7.10 and holds the attitude, but under each loss of effectiveness the rotors do not
    deliver the thrust the outer loop asks for, and heave tracking is far worse than any
    switched design's: more degraded than the seed's "about 4 %".
    """
    noisy, quiet, harder = flights["constant"], flights["constant_noise_free"], flights["constant_noise_free_tau_c_0.02"]
    assert np.all(noisy.controller == 1) and len(noisy.switch_indices()) == 0
    assert noisy.lost_at is None and len(noisy.time) == round(CH7_DURATION_S / DT)
    assert tilt_deg(noisy).max() < 3.0 and np.all(rms(attitude_error_deg(noisy)) < 0.5)  # 2.2 deg; 0.14/0.32/0.18 deg
    saturated = (noisy.commands[:, 2] <= P.min_rotor_force) | (noisy.commands[:, 2] >= P.max_rotor_force)
    assert saturated.mean() < 0.05 and np.abs(noisy.state[:, 5]).max() < 0.5  # M3 on its limits 0.7 % of the time; |r| <= 0.19 rad/s

    def deficit(record, start, end):  # thrust demanded but not delivered [N]
        span = window(record, start, end)
        return np.mean(record.thrust[span] - record.forces[span].sum(axis=1))

    for start, end in ((10.0, 25.0), (40.0, 50.0)):  # LOE 0.4 and 0.5: 0.74 and 1.09 N; the switched designs <= 0.14 N
        assert deficit(noisy, start, end) > 0.5 > 0.2 > max(deficit(flights[k], start, end) for k in ("hinf_min", "h2_min", "hinf_relaxed", "h2_relaxed"))
    assert deficit(noisy, 0.0, 10.0) < 0.1  # fault-free, it delivers (0.03 N)
    switched = max(rms(heave_error(flights[k])) for k in ("hinf_min", "h2_min", "hinf_relaxed", "h2_relaxed"))
    assert rms(heave_error(noisy)) > 4.0 * switched  # 0.875 vs at most 0.165 m/s
    assert max(abs(heave_error(noisy)[window(noisy, t - 1.0, t)].mean()) for t in (15.0, 44.0)) > 1.0  # 1.43, 2.10 m/s at the ends of the faulty climbs
    # Neither the noise nor the rotor-lag compensation causes it: noise-free, and with a harder lag
    # inversion (tau_c = 0.02 s), the heave error is the same (0.879, 0.875 m/s).
    for record in (quiet, harder):
        assert record.lost_at is None and rms(heave_error(record)) == pytest.approx(rms(heave_error(noisy)), rel=0.05)
