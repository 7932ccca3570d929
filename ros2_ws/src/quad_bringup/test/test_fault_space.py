"""Recovery beyond the thesis's motor 3: the chapter-6 scheme on the detector's decisions, flown by the harness
(the graph's cores in one loop, byte-identical to a multi-process flight: ``test_harness.py``).

Each flight is short (a fault at 4 s on a heave step, ~1-2 s of wall time). Sample-level checks of the same
behaviours: ``quad_control/test/test_fault_handling.py``.
"""

import shutil

import numpy as np
import pytest

from quad_bringup.harness import fly
from quad_bringup.scenario import ScenarioError, scenario_from_mapping
from quad_control.gains.catalogue import GAINS_DIR
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec

H = VehicleParams().hover_force
#: The detector as the thesis's ILOM scenario tunes it (T_D = 0.1 s; quad_bringup/scenarios/default.yaml).
ILOM_DETECTOR = {"decision_delay_s": 0.04, "recovery_delay_s": 0.0, "clear_persistence_s": 0.004}
#: ... and its ILOC one (T_D = 0.5 s; scenarios/iloc_switched.yaml).
ILOC_DETECTOR = {"decision_delay_s": 0.5}


def flight(design, faults, detector, duration_s=14.0, **extra):
    scenario = {
        "name": "fault_space",
        "duration_s": duration_s,
        "seed": 1,
        "controller": "switched",
        "inner_design": design,
        "reference": [[0, 0, 0, 0], [2, 0, 0, 0.3], [8, 0, 0, 0]],
        "detector": detector,
        "faults": faults,
        **extra,
    }
    return fly(scenario_from_mapping(scenario, "inline")).log


def peak_attitude_deg(log):
    return float(np.degrees(np.abs(log.truth[:, :2])).max())


def late_heave_error(log, after_s):
    return float(np.abs(log.truth[log.t > after_s, 11]).mean())  # the reference is 0 m/s from 8 s


@pytest.mark.parametrize("motor", [1, 2, 4])
def test_a_lost_motor_other_than_3_is_recovered_with_its_own_gains(motor):
    log = flight("ch6_ilom_inner", [{"type": "loss_of_motor", "motor": motor, "intervals": [[4, 10]]}], ILOM_DETECTOR)
    status = log.node_status["quad_control"]
    assert log.sim_status["outcome"] == "completed" and status["unrecoverable"] == ""
    assert status["inner_design"] == f"ch6_ilom_inner_m{motor}" and status["switches"] == "2" and status["violations"] == "0"
    assert peak_attitude_deg(log) < 30.0  # measured 19.7, 20.5, 21.3 deg
    assert late_heave_error(log, 12.0) < 0.1


def test_without_a_motors_gains_the_flight_is_refused_before_it_starts_not_lost_in_silence(tmp_path):
    # The scenario check refuses a fault on a motor without gains; a motor the detector isolates in flight
    # without gains (a wrong isolation) is the controller's unrecoverable verdict (test_fault_handling.py).
    for name in ("ch6_ilom_inner", "ch6_outer_pi"):  # motor 3's gains only
        shutil.copy(GAINS_DIR / f"{name}.yaml", tmp_path)
    with pytest.raises(
        ScenarioError, match=r"key 'faults': a fault on motor\(s\) \[1\], but inner design 'ch6_ilom_inner' has gain files for motor\(s\) \[3\] only"
    ):
        flight("ch6_ilom_inner", [{"type": "loss_of_motor", "motor": 1, "intervals": [[4, 10]]}], ILOM_DETECTOR, gains_dir=str(tmp_path), fallback_design="")


@pytest.mark.parametrize("fraction", [0.5, 1.5])
def test_a_motor_stuck_away_from_hover_is_trimmed_at_its_estimated_force(fraction):
    # Before the trim came from the estimated stuck force (u_f / 4 assumed), 0.5 m g / 4 lost the vehicle at
    # 9.3 s and 1.5 m g / 4 climbed away at 15 m/s. The peak attitude is reached before the switch, in the
    # thesis's T_D = 0.5 s of the healthy controller alone (measured 40.7 and 35.6 deg).
    log = flight("ch6_iloc_inner", [{"type": "loss_of_control", "motor": 3, "force": fraction * H, "intervals": [[4, 1e9]]}], ILOC_DETECTOR, duration_s=20.0)
    assert log.sim_status["outcome"] == "completed" and log.node_status["quad_control"]["unrecoverable"] == ""
    assert late_heave_error(log, 17.0) < 0.15  # measured 0.108, 0.033 m/s
    assert np.abs(log.truth[:, 9:12]).max() < 4.0  # measured 3.0, 2.7 m/s
    assert peak_attitude_deg(log) < 45.0


@pytest.mark.parametrize("motor", [2, 3])
def test_a_loss_of_effectiveness_is_flown_as_a_stuck_motor_without_chattering(motor):
    # Half its effectiveness from 4 s. Held a probe margin P above what it delivers, a motor of effectiveness k
    # settles where it delivers k P / (1 - k) and is flown as stuck there (flight_controller's module docstring).
    # Before, with only lost/healthy decisions: 79 switches in 20 s and no recovery (motor 3, chapter-6 ILOC).
    loe = {"type": "loss_of_effectiveness", "motor": motor, "profile": {"steps": {"initial": 1, "steps": [[4, 0.5]]}}}
    log = flight("ch6_ilom_inner", [loe], ILOM_DETECTOR, duration_s=20.0)
    status = log.node_status["quad_control"]
    assert log.sim_status["outcome"] == "completed" and status["unrecoverable"] == ""
    assert status["switches"] == "1" and status["violations"] == "0"
    assert peak_attitude_deg(log) < 30.0  # measured 7.9 deg on motor 3
    assert late_heave_error(log, 17.0) < 0.1


def test_two_opposite_lost_motors_are_recovered():
    both = [{"type": "loss_of_motor", "motor": m, "intervals": [[4, 10]]} for m in (1, 3)]
    log = flight("ch6_ilom_inner", both, ILOM_DETECTOR)
    isolated = {tuple(int(m) + 1 for m in np.flatnonzero(row)) for row in log.decisions}
    assert (1, 3) in isolated and log.node_status["quad_control"]["unrecoverable"] == ""
    assert log.sim_status["outcome"] == "completed" and peak_attitude_deg(log) < 30.0  # measured 4.7 deg
    assert late_heave_error(log, 12.0) < 0.1


def test_two_adjacent_lost_motors_are_declared_unrecoverable_naming_them():
    both = [{"type": "loss_of_motor", "motor": m, "intervals": [[4, 10]]} for m in (2, 3)]
    log = flight("ch6_ilom_inner", both, ILOM_DETECTOR)
    assert "motors 2, 3: two adjacent motors faulty" in log.node_status["quad_control"]["unrecoverable"]


# --- the detector in the loop: every decision now changes which motor's controller flies ---------------------

#: The thesis's intermittent loss of motor 3 (quad_bringup/scenarios/default.yaml), its first two faults.
THESIS_ILOM = [{"type": "loss_of_motor", "motor": 3, "intervals": [[20, 39], [45, 60]]}]


def decision_runs(log, motor=3):
    """(flags on the other motors [samples], spurious recoveries inside a fault past its onset [samples])."""
    t, decided = log.decision_t, log.decisions
    other = int(decided[:, [m - 1 for m in (1, 2, 3, 4) if m != motor]].any(axis=1).sum())
    inside = np.zeros(len(t), bool)
    for start, end in THESIS_ILOM[0]["intervals"]:
        inside |= (t >= start + 0.15) & (t < end)
    return other, int((inside & ~decided[:, motor - 1]).sum())


@pytest.mark.parametrize(
    "sim",
    [
        pytest.param({"sensor_delay_s": 0.02}, id="20ms_measurement_delay"),
        pytest.param({"noise": {k: 9.0 * v for k, v in vars(NoiseSpec()).items()}}, id="3x_noise_std"),
    ],
)
def test_no_false_alarm_nor_spurious_recovery_with_a_delayed_or_noisier_sensor(sim):
    # The observer keeps the seed's noise model and no delay. With a 20 ms delay the de-spin after a recovery
    # gave residuals past twice the threshold on every motor: a false alarm flew another motor's faulty
    # controller, whose transient gave the next one (35 switches from 39 s, vehicle lost at 45.6 s, with
    # guard_factor = 2). Thresholds 4x for guard_s after a recovery: none.
    log = flight(
        "ch6_ilom_inner", THESIS_ILOM, ILOM_DETECTOR, duration_s=62.0, reference=[[0, 0, 0, 0], [10, 0, 0, 0.5], [30, 0, 0, 0], [50, 0, 0, -0.5]], **sim
    )
    assert decision_runs(log) == (0, 0)
    assert log.sim_status["outcome"] == "completed" and log.node_status["quad_control"]["switches"] == "4"


def test_healthy_windows_of_0_3_s_are_seen():
    gaps = [[5.0 + 2.3 * k, 7.0 + 2.3 * k] for k in range(5)]  # motor 3 lost 2 s, back 0.3 s, five times
    log = flight("ch6_ilom_inner", [{"type": "loss_of_motor", "motor": 3, "intervals": gaps}], ILOM_DETECTOR, duration_s=19.0)
    m3 = log.decisions[:, 2]
    for (_, end), (start, _) in zip(gaps, gaps[1:]):
        window = (log.decision_t >= end) & (log.decision_t < start + 0.1)  # + the re-detection's latency
        assert not m3[window].all()  # the recovery was published inside the window
    assert log.sim_status["outcome"] == "completed"
    assert not log.decisions[:, [0, 1, 3]].any()
