"""Chapter-6 recovery flown on the nonlinear plant (seed 6.6): ILOC and ILOM, switched vs not, (6.61) vs shared state.

Every flight goes through :func:`quad_bringup.harness.fly` (the graph's cores in one
loop) on an inline scenario, with the seed's ideal FDD (``ideal_detector_delay_s``: the
true faulty motors T_D late) instead of the residual detector, so that the controllers
alone are compared. Every threshold is checked against numbers computed from the
flight's :class:`~quad_bringup.flight_log.FlightLog`; the measured values are in the
comments. The ILOM runs are the seed's full schedule (motor 3 off 20-39, 45-60, 75-85,
92-104, 107-110, 114-120 s, T_D = 0.1 s) with the seed's sensor noise, so the
t = 110 s switch the seed quotes is flown too. Why ILOM needs the rotor-lag
compensation, linearised, is quad_control/test/test_ch6_inner_loop.py.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from quad_bringup.harness import fly
from quad_bringup.scenario import scenario_from_mapping
from quad_sim.faults import FaultKind
from quad_sim.params import VehicleParams

P = VehicleParams()
DT = 0.004
ILOM_DURATION = 125.0
ILOC_DURATION = 40.0
#: Seed 6.6.2: motor 3 is off over these intervals [s].
ILOM_FAULT_INTERVALS = ((20.0, 39.0), (45.0, 60.0), (75.0, 85.0), (92.0, 104.0), (107.0, 110.0), (114.0, 120.0))
#: Seed 6.4.2 detection delays T_D [s].
ILOC_DELAY_S, ILOM_DELAY_S = 0.5, 0.1
#: Seed Fig. 6.14 (ILOC, 0-40 s), approximated: climb at 0.5 m/s over 5-15 s (the text has f2, f4 above hover
#: "between t = 5 s and t = 16 s to achieve the vertical velocity demand"), hover, and land at -0.5 m/s from
#: 30 s ("f2 and f4 are decreased ... between t = 30 s").
FIG_6_14_HEAVE = [[0, 0, 0, 0], [5, 0, 0, 0.5], [15, 0, 0, 0], [30, 0, 0, -0.5]]
#: Seed Fig. 6.19 (ILOM, 0-120 s), approximated: the text gives no levels or breakpoints, so climb / hover /
#: descend at 0, +/-0.5 m/s with every level spanning fault switches (climb over the onset at 20 s and over
#: 92-104 s, hover over 39/45 s, 75/85 s and 107/110/114 s, descend over the recovery at 60 s).
FIG_6_19_HEAVE = [[0, 0, 0, 0], [10, 0, 0, 0.5], [30, 0, 0, 0], [50, 0, 0, -0.5], [70, 0, 0, 0], [90, 0, 0, 0.5], [105, 0, 0, 0]]


def flight(name, *, controller="switched", **keys):
    """Fly the inline scenario `keys` through the harness; the log's columns by name."""
    scenario = scenario_from_mapping({"name": name, "controller": controller, "seed": 0, **keys}, "inline")
    log = fly(scenario).log
    assert len(log.control_t) == len(log.t) and np.array_equal(log.control_t, log.t)  # one answer per sample
    motor3 = scenario.sim.faults
    return SimpleNamespace(
        time=log.t,
        state=log.truth,
        velocity_reference=log.control[:, 0:3],
        thrust=log.control[:, 6],
        controller=log.control[:, 7].astype(int),
        commands=log.commands,
        forces=log.rotor_forces,
        mode=np.array([1 if motor3.motor_state(3, t).kind is FaultKind.HEALTHY else 2 for t in log.t]),
        lost=log.sim_status["outcome"] == "vehicle_lost",
        switch_indices=np.flatnonzero(np.diff(log.control[:, 7]) != 0) + 1,
    )


def tilt_deg(record):
    return np.degrees(np.hypot(record.state[:, 0], record.state[:, 1]))


def heave_error(record):
    return record.state[:, 11] - record.velocity_reference[:, 2]


def window(record, start, length):
    return (record.time >= start) & (record.time < start + length)


# --- ILOC: motor 3 stuck at the hover force from 5 s, T_D = 0.5 s (seed 6.6.1) ------------


#: ILOC flies the controller's default lost-motor probe (0.3 N): the stuck motor's command is held that far from its
#: delivered-force estimate, whose update thresholds are half that margin (quad_control.flight_controller); with 0 N
#: the end of the climb is 0.25 m/s off instead of 0.01 m/s.
ILOC = {
    "inner_design": "ch6_iloc_inner",
    "duration_s": ILOC_DURATION,
    "reference": FIG_6_14_HEAVE,
    "faults": [{"type": "loss_of_control", "motor": 3, "force": P.hover_force, "intervals": [[5.0, 1.0e9]]}],
}


@pytest.fixture(scope="module")
def iloc():
    return {
        "switched": flight("iloc_switched", **ILOC, ideal_detector_delay_s=ILOC_DELAY_S),
        "healthy_only": flight("iloc_healthy_only", controller="healthy_only", **ILOC),
    }


def test_iloc_switched_scheme_tracks_heave_and_the_healthy_controller_alone_does_not(iloc):
    switched, alone = iloc["switched"], iloc["healthy_only"]
    assert not switched.lost and len(switched.time) == round(ILOC_DURATION / DT) + 1  # samples at 0, DT, ..., 40 s
    assert np.array_equal(alone.controller, np.ones_like(alone.controller))
    # End of the climb (5-15 s) and of the descent (30-40 s): the seed's switched scheme tracks ...
    ends = [(14.0, 0.5), (39.0, -0.5)]
    for t, level in ends:
        assert switched.velocity_reference[window(switched, t, 1.0), 2] == pytest.approx(level)
        assert abs(heave_error(switched)[window(switched, t, 1.0)].mean()) < 0.1  # -0.012 (14 s), -0.036 m/s (39 s)
    # ... and the healthy controller alone cannot (holding psi with a stuck M3 pins f2 + f4 to f1 + f3).
    if not alone.lost:
        for t, _level in ends:
            tracked = abs(heave_error(switched)[window(switched, t, 1.0)].mean())
            assert abs(heave_error(alone)[window(alone, t, 1.0)].mean()) > max(0.25, 3.0 * tracked)  # 0.39, 0.39 m/s
    horizontal = {k: np.abs(r.state[:, 9:11]).max() for k, r in iloc.items()}
    assert horizontal["switched"] < 1.0  # 0.57 m/s
    # The switch 0.5 s after the onset tips the vehicle once (9.9 deg at 6.0 s); then it stays level (1.3 deg after 8 s).
    assert tilt_deg(switched).max() < 12.0 and tilt_deg(switched)[switched.time >= 8.0].max() < 2.0
    assert alone.lost or horizontal["healthy_only"] > 2.0 * horizontal["switched"]  # 1.96 vs 0.57 m/s (seed: x' to -11 m/s)


# --- ILOM: the seed's full schedule, T_D = 0.1 s (seed 6.6.2) -------------------------------


#: ILOM flights without the lost-motor probe (quad_control.flight_controller): it makes a lost motor's return visible
#: to the residual detector, which the ideal FDD does not need, and the seed's scheme has none. With the default 0.3 N
#: probe the recoveries tilt more (the (6.61) tilt ratio below is 0.51 instead of 0.17) and the heave error at the end of
#: the 70-90 s level is 0.29 m/s instead of 0.09 m/s.
NO_PROBE = {"lost_motor_probe_n": 0.0}
ILOM = {
    "inner_design": "ch6_ilom_inner",
    "controller_options": NO_PROBE,
    "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [list(i) for i in ILOM_FAULT_INTERVALS]}],
}


@pytest.fixture(scope="module")
def ilom():
    return {
        ri: flight("ilom", **ILOM, duration_s=ILOM_DURATION, reference=FIG_6_19_HEAVE, ideal_detector_delay_s=ILOM_DELAY_S, reinitialise=ri)
        for ri in (True, False)
    }


def test_ilom_controller_follows_the_fault_after_the_detection_delay(ilom):
    record = ilom[True]
    edges = sorted({t for interval in ILOM_FAULT_INTERVALS for t in interval})
    # The controller flies the decision on the previous sample (quad_control.pipeline), T_D after each change: one period later.
    assert record.time[record.switch_indices] == pytest.approx([t + ILOM_DELAY_S + DT for t in edges], abs=1e-9)
    assert np.all(record.mode[window(record, 25.0, 10.0)] == 2) and np.all(record.mode[window(record, 0.0, 20.0)] == 1)
    assert record.state.shape == (len(record.time), 12)
    assert record.commands.min() >= P.min_rotor_force and record.commands.max() <= P.max_rotor_force


@pytest.mark.parametrize("reinitialise", [True, False])
def test_ilom_switched_scheme_keeps_roll_pitch_bounded_and_tracks_heave(ilom, reinitialise):
    record = ilom[reinitialise]
    assert not record.lost and record.time[-1] == pytest.approx(ILOM_DURATION)
    tilt, error = tilt_deg(record), heave_error(record)
    # Each onset tips the vehicle (M1 can only fall at the rotor's pace while M3 is already gone) ...
    assert np.degrees(np.abs(record.state[:, :2])).max() < 30.0  # 26.5 deg (26.6 without (6.61))
    # ... and within 5 s of it the spinning vehicle is level again, for the rest of the interval.
    for start, end in ILOM_FAULT_INTERVALS:
        if end - start > 5.0:
            assert tilt[(record.time >= start + 5.0) & (record.time < end)].max() < 3.0  # worst 1.14 deg (1.20)
    assert np.sqrt(np.mean(error**2)) < 0.2  # 0.154 m/s (0.143 without (6.61))
    switches = record.time[record.switch_indices]
    for t_end in (30.0, 50.0, 70.0, 90.0, 125.0):  # ends of the heave levels at least 3 s after a switch
        assert np.all((t_end - switches > 3.0) | (switches > t_end))
        # <= 0.09 m/s (0.061, 0.058, 0.041, 0.086), except 0.134 (0.119) at 125 s: the recovery at 120.1 s opens a
        # 0.4 m/s heave dip (see test_reinitialisation_...), which the outer loop's slowest mode (-0.29 1/s) has
        # brought down to ~0.13 m/s by then.
        assert abs(error[window(record, t_end - 1.0, 1.0)].mean()) < (0.15 if t_end == 125.0 else 0.1)


def recovery_transients(record):
    """Per faulty->healthy switch: peak tilt [deg] and peak heave-error change [m/s] over the next 0.8 s."""
    tilt, error = tilt_deg(record), heave_error(record)
    out = {}
    for i in record.switch_indices:
        if record.controller[i] == 1:
            w = window(record, record.time[i], 0.8)  # short of the next heave step (105 s, 0.9 s after a switch)
            out[round(float(record.time[i]), 1)] = (tilt[w].max(), np.abs(error[w] - error[i]).max())
    return out


def test_reinitialisation_makes_recovery_tilt_transients_clearly_smaller(ilom):
    with_61, shared = recovery_transients(ilom[True]), recovery_transients(ilom[False])
    assert sorted(with_61) == sorted(shared) and len(with_61) == 6
    tilt_ratio = np.mean([with_61[t][0] for t in with_61]) / np.mean([shared[t][0] for t in shared])
    heave_ratio = np.mean([with_61[t][1] for t in with_61]) / np.mean([shared[t][1] for t in shared])
    assert tilt_ratio < 0.5  # measured 0.17 (83 % better)
    at_110 = with_61[110.1], shared[110.1]
    assert at_110[0][0] < at_110[1][0]  # 4.7 vs 5.8 deg
    # The heave dip is not smaller with (6.61) (the seed quotes 70 % better at t = 110 s; on a
    # first-order force lag it was 38 % better): at every recovery the yaw loop de-spins with
    # M1/M3 at 5 N and M2/M4 at 0 N, and with the seed's rotor-speed lag M2/M4 lose their force
    # as e^(-2t/tau) while M1/M3 restart from rest as (1 - e^(-t/tau))^2: ~1.4 N of lift is
    # missing for ~0.15 s whatever the controller state ((6.61) starts the healthy controller
    # from the faulty one's output, M1/M3 ~0 N, a little later): 0.40-0.43 m/s with (6.61), 0.31-0.36 without.
    dips = np.array([[with_61[t][1], shared[t][1]] for t in with_61])
    assert np.all((dips > 0.25) & (dips < 0.5)) and heave_ratio < 1.4  # measured 1.20


# --- each ILOM compensation is needed (short: M3 off from 2 s, hover) ------------------------


@pytest.fixture(scope="module")
def ilom_variants():
    short = {
        **ILOM,
        "duration_s": 20.0,
        "reference": [[0, 0, 0, 0]],
        "ideal_detector_delay_s": ILOM_DELAY_S,
        "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[2.0, 1.0e9]]}],
    }
    variants = {  # 0 turns either compensation off (quad_control.configuration.CONTROLLER_PARAMETERS)
        "seed": {"rotor_lag_compensation_s": 0.0, "yaw_rate_reference_time_constant_s": 0.0},
        "filter_only": {"rotor_lag_compensation_s": 0.0},
        "lag_only": {"yaw_rate_reference_time_constant_s": 0.0},
        "both": {},
    }
    return {k: flight(f"ilom_{k}", **{**short, "controller_options": {**NO_PROBE, **o}}) for k, o in variants.items()}


def test_each_ilom_compensation_is_needed(ilom_variants):
    seed = ilom_variants["seed"]
    # The seed's scheme on 0.2 s rotors: lost at 10.2 s, beyond the flight envelope's tilt (76.6 deg, quad_sim.envelope).
    assert seed.lost and 2.0 < seed.time[-1] < 20.0
    assert len(seed.time) == round(seed.time[-1] / DT) + 1 and tilt_deg(seed)[-1] > 60.0
    late = {k: tilt_deg(r)[window(r, 15.0, 5.0)].max() for k, r in ilom_variants.items() if not r.lost}
    assert late["filter_only"] > 8.0 and late["both"] < 1.0  # without the lag compensation it keeps wobbling: 45.6 vs 0.27 deg
    onset = {k: (tilt_deg(r)[window(r, 2.0, 3.0)].max(), r.state[window(r, 2.0, 3.0), 11].max()) for k, r in ilom_variants.items()}
    # The unfiltered r_ref step kicks the heave (+1.45 m/s vs -0.002 m/s filtered). The onset tilt is the same with
    # and without the filter on these flights (28.7 vs 29.1 deg; the removed loop quad_control.flight, which flew
    # the true fault mode on the same sample, measured 37 vs 24 deg): no tilt claim.
    assert onset["lag_only"][1] > 1.0 and onset["both"][1] < 0.1
    assert onset["seed"][0] > 50.0 and onset["lag_only"][0] < 35.0  # both compensations off: 60.2 deg before it is lost
