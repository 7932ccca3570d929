"""Chapter-6 recovery flown on the nonlinear plant (seed 6.6): ILOC and ILOM, switched vs not, (6.61) vs shared state.

Every threshold is checked against numbers computed from the recorded arrays of
:func:`quad_control.flight.chapter6_flight`; the ILOM runs are the seed's full
schedule (motor 3 off 20-39, 45-60, 75-85, 92-104, 107-110, 114-120 s, T_D = 0.1 s)
with the seed's sensor noise, so the t = 110 s switch the seed quotes is flown too.
A linear test first shows *why* ILOM needs the rotor-lag compensation.
"""

import math

import numpy as np
import pytest

from quad_control.flight import (
    DETECTION_DELAY_S,
    FIG_6_14_HEAVE,
    GAINS_DIR,
    ILOM_FAULT_INTERVALS,
    DelayedFaultMode,
    HeaveProfile,
    always_healthy,
    chapter6_flight,
    fault_schedule,
)
from quad_control.inner_loop import InnerLoop, InnerLoopOptions, Problem, RotorLagCompensator
from quad_control.outer_loop import AttitudeSetpoint
from quad_control.synthesis.gainfile import load_gain_file
from quad_control.synthesis.models import ilom_rotational
from quad_sim.faults import FaultSchedule
from quad_sim.params import VehicleParams

P = VehicleParams()
DT = 0.004
ILOM_DURATION = 125.0
ILOC_DURATION = 40.0


def tilt_deg(record):
    return np.degrees(np.hypot(record.state[:, 0], record.state[:, 1]))


def heave_error(record):
    return record.state[:, 11] - record.velocity_reference[:, 2]


def window(record, start, length):
    return (record.time >= start) & (record.time < start + length)


# --- why: the spinning loop, linearised in the yaw-rotating frame --------------------------


def outer_pi():
    pi = load_gain_file(GAINS_DIR / "ch6_outer_pi.yaml", P).controllers["healthy"]
    # x' = e, u = ki x + kp e on each axis alike (isotropic in x, y: the loop can be rotated)
    assert np.allclose(pi.a, 0.0) and np.allclose(pi.b, np.eye(3))
    assert np.allclose(pi.c, pi.c[0, 0] * np.eye(3)) and np.allclose(pi.d, pi.d[0, 0] * np.eye(3))
    return pi


def spinning_loop_matrix(rotor_time_constant):
    """Outer PI + ILOM faulty inner loop + rotor lag about the spinning trim (r = r_eq), continuous time.

    In a frame turning with psi the loop is time-invariant: world velocities and the
    outer integrators are rotated by -psi (which adds -r J to their dynamics), and the
    (6.21)-(6.22) inverse becomes phi_d = -u_y / (m g), theta_d = u_x / (m g); r_ref
    moves by -u_z d / k_r. State: [v (3), PI (3), plant (5), delivered forces (4), controller].
    """
    plant = ilom_rotational(P, 3)["faulty"]
    k = load_gain_file(GAINS_DIR / "ch6_ilom_inner.yaml", P).controllers["faulty"]
    pi = outer_pi()
    r = plant.a[0, 1]  # phi' = p + r theta at the trim: r = r_eq
    spin = r * np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    m, g, tau = P.mass, P.gravity, rotor_time_constant
    n = 15 + k.order
    v, xi, x, f, xk = slice(0, 3), slice(3, 6), slice(6, 11), slice(11, 15), slice(15, n)
    reference_of_u = np.array([[0.0, -1.0 / (m * g), 0.0], [1.0 / (m * g), 0.0, 0.0], [0.0, 0.0, -P.yaw_moment_coefficient / P.rotational_drag]])
    a = np.zeros((n, n))
    # error of the inner loop e = M (C_pi xi - D_pi v) - C x, as a row block over the whole state
    e = np.zeros((3, n))
    e[:, xi], e[:, v], e[:, x] = reference_of_u @ pi.c, -reference_of_u @ pi.d, -plant.c
    a[v, v] = -spin - P.translational_drag / m * np.eye(3)
    a[0, x], a[1, x], a[2, f] = g * plant.c[1], -g * plant.c[0], 1.0 / m  # g theta, -g phi, sum f / m
    a[xi, xi], a[xi, v] = -spin, -np.eye(3)
    a[x, x], a[x, f] = plant.a, plant.b
    a[f] = k.d @ e / tau
    a[f, f] -= np.eye(4) / tau
    a[f, xk] += k.c / tau
    a[xk] = k.b @ e
    a[xk, xk] += k.a
    return a


def test_rotor_lag_destabilises_the_spinning_loop_and_its_compensation_restores_it():
    pi = outer_pi()
    nominal = np.roots([P.mass, P.translational_drag + pi.d[0, 0], pi.c[0, 0]]).real.max()  # ideal inner loop
    uncompensated = np.linalg.eigvals(spinning_loop_matrix(P.rotor_time_constant)).real.max()
    compensated = np.linalg.eigvals(spinning_loop_matrix(InnerLoopOptions().rotor_lag_compensation_s)).real.max()
    assert uncompensated > 0.1  # +0.21: the seed's scheme on the plant's 0.2 s rotors diverges
    assert compensated < 0.9 * nominal  # -0.28 vs the outer PI's -0.29 on an ideal inner loop
    assert nominal == pytest.approx(-0.29, abs=0.01)


# --- the inner loop's parts ----------------------------------------------------------------


@pytest.fixture(scope="module")
def designs():
    return {p: load_gain_file(GAINS_DIR / f"ch6_{p}_inner.yaml", P) for p in ("iloc", "ilom")}


def hover_setpoint(u_z=0.0):
    return AttitudeSetpoint(0.0, 0.0, P.weight + u_z, (0.0, 0.0, u_z), False)


def test_lag_compensator_makes_the_rotor_follow_the_target_time_constant():
    tau_c = 0.05
    comp = RotorLagCompensator(P, tau_c, DT, [P.hover_force] * 4)
    decay = math.exp(-DT / P.rotor_time_constant)
    speed = math.sqrt(P.hover_force)
    for k in range(1, 101):
        u = comp.command([1.6] * 4)[0][0]  # (towards 2 N the first demand, (s + g (sqrt(2) - s))^2 = 5.8 N, would be clipped)
        speed = math.sqrt(u) + (speed - math.sqrt(u)) * decay  # the plant's rotor speed, exactly, under zero-order hold
        target = math.sqrt(1.6) - (math.sqrt(1.6) - math.sqrt(P.hover_force)) * math.exp(-k * DT / tau_c)
        assert speed == pytest.approx(target, abs=1e-12)  # the speed lags with tau_c instead of tau ...
        assert comp.estimate[0] == pytest.approx(speed**2, abs=1e-12)  # ... and the estimate is the delivered force s^2
    identity = RotorLagCompensator(P, P.rotor_time_constant, DT, [1.0] * 4)
    assert identity.command([1.5, 0.2, 7.0, -1.0]) == (pytest.approx([1.5, 0.2, 5.0, 0.0]), 2)  # two demands clipped


def test_lag_compensator_stays_in_the_rotor_limits_without_winding_up():
    comp = RotorLagCompensator(P, 0.05, DT, [P.hover_force] * 4)
    for _ in range(500):
        assert comp.command([10.0, 10.0, -3.0, P.hover_force])[0] == pytest.approx([5.0, 5.0, 0.0, P.hover_force])
    assert comp.estimate[:3] == pytest.approx([5.0, 5.0, 0.0], abs=1e-3)  # tracks what was really sent
    assert comp.command([P.hover_force] * 4)[0][0] == 0.0  # comes straight back down: nothing wound up
    with pytest.raises(ValueError, match="target time constant"):
        RotorLagCompensator(P, 0.5, DT, [0.0] * 4)


def test_ilom_trim_and_yaw_rate_reference(designs):
    tc = 0.25
    inner = InnerLoop(designs["ilom"], P, InnerLoopOptions(yaw_rate_reference_time_constant_s=tc))
    assert inner.problem is Problem.ILOM and inner.faulty_motor == 3
    assert inner.trim("faulty", 4.0) == (0.0, 2.0, 0.0, 2.0)  # the spinning trim: M1 opposite the lost M3 off
    assert inner.trim("healthy", 4.0) == (1.0, 1.0, 1.0, 1.0)
    r_eq = P.lost_motor_yaw_rate
    command = inner.step(hover_setpoint(), np.zeros(12), "faulty")
    assert command.reference[2] == pytest.approx(r_eq * (1.0 - math.exp(-DT / tc)))
    for _ in range(1000):
        command = inner.step(hover_setpoint(-0.5), np.zeros(12), "faulty")
    assert command.reference[2] == pytest.approx(-(P.weight - 0.5) * P.yaw_moment_coefficient / P.rotational_drag)
    assert command.error[2] == command.reference[2]
    assert inner.controller.switches == 1 and command.mode == "faulty"
    assert all(P.min_rotor_force <= f <= P.max_rotor_force for f in command.forces)
    step = InnerLoop(designs["ilom"], P, InnerLoopOptions(yaw_rate_reference_time_constant_s=None))
    assert step.step(hover_setpoint(), np.zeros(12), "faulty").reference[2] == pytest.approx(r_eq)  # the seed's step


def test_iloc_yaw_reference_switches_to_the_measured_heading(designs):
    inner = InnerLoop(designs["iloc"], P, InnerLoopOptions(heading=-3.0))
    assert inner.problem is Problem.ILOC and inner.trim("faulty", 4.0) == (1.0, 1.0, 1.0, 1.0)
    y = np.zeros(12)
    y[2] = 3.0
    healthy = inner.step(hover_setpoint(), y, "healthy")
    assert healthy.reference[2] == -3.0 and healthy.error[2] == pytest.approx(2.0 * math.pi - 6.0)  # wrapped
    faulty = inner.step(hover_setpoint(), y, "faulty")
    assert faulty.reference[2] == 3.0 and faulty.error[2] == 0.0


def test_inner_loop_refuses_bad_input(designs):
    inner = InnerLoop(designs["ilom"], P)
    with pytest.raises(ValueError, match="mode 'broken'"):
        inner.step(hover_setpoint(), np.zeros(12), "broken")
    with pytest.raises(ValueError, match="not a chapter-6 inner-loop model"):
        InnerLoop(load_gain_file(GAINS_DIR / "ch6_outer_pi.yaml", P), P)
    with pytest.raises(ValueError, match="rotor_lag_compensation_s"):
        InnerLoopOptions(rotor_lag_compensation_s=-0.1)
    with pytest.raises(ValueError, match="levels"):
        HeaveProfile((1.0,), (0.0,))
    with pytest.raises(ValueError, match="delay_s"):
        DelayedFaultMode(FaultSchedule(), 3, -0.1)


# --- ILOC: motor 3 stuck at the hover force from 5 s, T_D = 0.5 s (seed 6.6.1) ------------


@pytest.fixture(scope="module")
def iloc():
    return {
        "switched": chapter6_flight("iloc", ILOC_DURATION),
        "healthy_only": chapter6_flight("iloc", ILOC_DURATION, mode_signal=always_healthy),
    }


def test_iloc_switched_scheme_tracks_heave_and_the_healthy_controller_alone_does_not(iloc):
    switched, alone = iloc["switched"], iloc["healthy_only"]
    assert switched.lost_at is None and len(switched.time) == round(ILOC_DURATION / DT)
    assert np.array_equal(alone.controller, np.ones_like(alone.controller))
    # End of the climb (5-15 s) and of the descent (30-40 s): the seed's switched scheme tracks ...
    ends = [(14.0, 0.5), (39.0, -0.5)]
    for t, level in ends:
        assert FIG_6_14_HEAVE(t + 0.5)[2] == level
        assert abs(heave_error(switched)[window(switched, t, 1.0)].mean()) < 0.1
    # ... and the healthy controller alone cannot (holding psi with a stuck M3 pins f2 + f4 to f1 + f3).
    if alone.lost_at is None:
        for t, level in ends:
            tracked = abs(heave_error(switched)[window(switched, t, 1.0)].mean())
            assert abs(heave_error(alone)[window(alone, t, 1.0)].mean()) > max(0.25, 3.0 * tracked)
    horizontal = {k: np.abs(r.state[:, 9:11]).max() for k, r in iloc.items()}
    assert horizontal["switched"] < 1.0 and tilt_deg(switched).max() < 5.0
    assert alone.lost_at is not None or horizontal["healthy_only"] > 2.0 * horizontal["switched"]  # seed: x' to -11 m/s


# --- ILOM: the seed's full schedule, T_D = 0.1 s (seed 6.6.2) -------------------------------


@pytest.fixture(scope="module")
def ilom():
    return {ri: chapter6_flight("ilom", ILOM_DURATION, options=InnerLoopOptions(reinitialise=ri)) for ri in (True, False)}


def test_ilom_controller_follows_the_fault_after_the_detection_delay(ilom):
    record = ilom[True]
    delay = DETECTION_DELAY_S[Problem.ILOM]
    edges = sorted({t for interval in ILOM_FAULT_INTERVALS for t in interval})
    assert record.time[record.switch_indices()] == pytest.approx([t + delay for t in edges], abs=DT)
    assert np.all(record.mode[window(record, 25.0, 10.0)] == 2) and np.all(record.mode[window(record, 0.0, 20.0)] == 1)
    assert record.state.shape == record.measured.shape == (len(record.time), 12)
    assert record.commands.min() >= P.min_rotor_force and record.commands.max() <= P.max_rotor_force


@pytest.mark.parametrize("reinitialise", [True, False])
def test_ilom_switched_scheme_keeps_roll_pitch_bounded_and_tracks_heave(ilom, reinitialise):
    record = ilom[reinitialise]
    assert record.lost_at is None and record.time[-1] == pytest.approx(ILOM_DURATION - DT)
    tilt, error = tilt_deg(record), heave_error(record)
    # Each onset tips the vehicle (M1 can only fall at the rotor's pace while M3 is already gone) ...
    assert np.degrees(np.abs(record.state[:, :2])).max() < 30.0
    # ... and within 5 s of it the spinning vehicle is level again, for the rest of the interval.
    for start, end in ILOM_FAULT_INTERVALS:
        if end - start > 5.0:
            assert tilt[(record.time >= start + 5.0) & (record.time < end)].max() < 3.0
    assert np.sqrt(np.mean(error**2)) < 0.2  # 0.136 (0.128 without (6.61))
    switches = record.time[record.switch_indices()]
    for t_end in (30.0, 50.0, 70.0, 90.0, 125.0):  # ends of the heave levels at least 3 s after a switch
        assert np.all((t_end - switches > 3.0) | (switches > t_end))
        # <= 0.09 m/s, except 0.12 (0.105) at 125 s: the recovery at 120.1 s opens a 0.4 m/s heave
        # dip (see test_reinitialisation_...), which the outer loop's slowest mode (-0.29 1/s) has
        # brought down to ~0.1 m/s by then.
        assert abs(error[window(record, t_end - 1.0, 1.0)].mean()) < (0.15 if t_end == 125.0 else 0.1)


def recovery_transients(record):
    """Per faulty->healthy switch: peak tilt [deg] and peak heave-error change [m/s] over the next 0.8 s."""
    tilt, error = tilt_deg(record), heave_error(record)
    out = {}
    for i in record.switch_indices():
        if record.controller[i] == 1:
            w = window(record, record.time[i], 0.8)  # short of the next heave step (105 s, 0.9 s after a switch)
            out[round(float(record.time[i]), 1)] = (tilt[w].max(), np.abs(error[w] - error[i]).max())
    return out


def test_reinitialisation_makes_recovery_tilt_transients_clearly_smaller(ilom):
    with_61, shared = recovery_transients(ilom[True]), recovery_transients(ilom[False])
    assert sorted(with_61) == sorted(shared) and len(with_61) == 6
    tilt_ratio = np.mean([with_61[t][0] for t in with_61]) / np.mean([shared[t][0] for t in shared])
    heave_ratio = np.mean([with_61[t][1] for t in with_61]) / np.mean([shared[t][1] for t in shared])
    assert tilt_ratio < 0.5  # measured 0.18 (82 % better)
    at_110 = with_61[110.1], shared[110.1]
    assert at_110[0][0] < at_110[1][0]
    # The heave dip is not smaller with (6.61) (the seed quotes 70 % better at t = 110 s; on a
    # first-order force lag it was 38 % better): at every recovery the yaw loop de-spins with
    # M1/M3 at 5 N and M2/M4 at 0 N, and with the seed's rotor-speed lag M2/M4 lose their force
    # as e^(-2t/tau) while M1/M3 restart from rest as (1 - e^(-t/tau))^2: ~1.4 N of lift is
    # missing for ~0.15 s whatever the controller state (0.41 m/s with (6.61), 0.35 m/s without;
    # (6.61) starts the healthy controller from the faulty one's output, M1/M3 ~0 N, a little later).
    dips = np.array([[with_61[t][1], shared[t][1]] for t in with_61])
    assert np.all((dips > 0.25) & (dips < 0.5)) and heave_ratio < 1.4  # measured 1.20


# --- each ILOM compensation is needed (short: M3 off from 2 s, hover) ------------------------


@pytest.fixture(scope="module")
def ilom_variants():
    faults, hover = fault_schedule("ilom", [[2.0, math.inf]]), HeaveProfile((), (0.0,))
    variants = {
        "seed": InnerLoopOptions(rotor_lag_compensation_s=None, yaw_rate_reference_time_constant_s=None),
        "filter_only": InnerLoopOptions(rotor_lag_compensation_s=None),
        "lag_only": InnerLoopOptions(yaw_rate_reference_time_constant_s=None),
        "both": InnerLoopOptions(),
    }
    return {k: chapter6_flight("ilom", 20.0, faults=faults, reference=hover, options=o) for k, o in variants.items()}


def test_each_ilom_compensation_is_needed(ilom_variants):
    seed = ilom_variants["seed"]
    assert seed.lost_at is not None and 2.0 < seed.lost_at < 20.0  # the seed's scheme on 0.2 s rotors
    assert len(seed.time) == round((seed.lost_at - seed.time[0]) / DT) and tilt_deg(seed)[-1] > 60.0
    late = {k: tilt_deg(r)[window(r, 15.0, 5.0)].max() for k, r in ilom_variants.items() if r.lost_at is None}
    assert late["filter_only"] > 8.0 and late["both"] < 1.0  # without the lag compensation it keeps wobbling
    onset = {k: (tilt_deg(r)[window(r, 2.0, 3.0)].max(), r.state[window(r, 2.0, 3.0), 11].max()) for k, r in ilom_variants.items()}
    assert onset["lag_only"][0] > 1.3 * onset["both"][0]  # the unfiltered r_ref step: 37 vs 24 deg ...
    assert onset["lag_only"][1] > 2.0 and onset["both"][1] < 1.0  # ... and a +3 m/s heave kick
