"""quad_control.fault_verdict: the unrecoverable verdicts of both schemes, without a plant, and their hooks in the controller.

Flown against the plant and the detector: ``quad_bringup/test/test_fault_matrix.py`` (every cell recovers or is declared).
"""

import numpy as np
import pytest

from quad_control.configuration import build_controller_pipeline, build_flight_controller, controller_config_from_parameters
from quad_control.fault_verdict import (
    MAX_FAULTY_TILT_DEG,
    OUTSIDE_FOR_S,
    SETTLE_S,
    Polytope,
    PolytopeJudge,
    tilt_beyond,
    trim_shortfall,
)
from quad_control.gains.catalogue import GAINS_DIR
from quad_control.gains.gainfile import load_gain_file
from quad_sim.errors import ParameterError
from quad_sim.params import VehicleParams

P = VehicleParams()
H = P.hover_force
DT = 0.004
POLYTOPE = Polytope("ch7_switched_hinf_min", 3, 0.5)
#: The first sample at which a fault outside the polytope, shown from the decision on, is declared (0-based).
FIRST = round(SETTLE_S / DT) + round(OUTSIDE_FOR_S / DT) - 1


# --- chapter 6 -----------------------------------------------------------------------------------


@pytest.mark.parametrize("stuck", [0.0, 0.3 * H, H, 1.5 * H])
def test_a_trim_with_the_carrying_pair_inside_the_rotor_limits_holds(stuck):
    assert trim_shortfall({3: stuck}, 3, P) is None


def test_a_motor_stuck_at_1_8_hover_forces_leaves_the_carrying_pair_too_little_and_is_declared():
    reason = trim_shortfall({2: 1.8 * H}, 2, P)
    assert reason is not None and "M2 2.07 N" in reason and "0.23 N per rotor" in reason and "below the least 0.46 N" in reason


def test_a_stuck_pair_is_judged_with_both_forces_and_a_force_above_the_weight_names_it():
    assert "with the faulty pair" in trim_shortfall({1: 2.07, 3: 1.98}, 3, P)
    assert trim_shortfall({1: 0.0, 3: 0.0}, 1, P) is None  # two opposite motors lost: the other pair carries m g / 2 each
    assert "weight m g = 4.59 N" in trim_shortfall({3: 3.0}, 3, P)


def test_the_tilt_rule_counts_roll_or_pitch_from_its_limit():
    below, at = np.radians(MAX_FAULTY_TILT_DEG - 0.5), np.radians(MAX_FAULTY_TILT_DEG)
    assert tilt_beyond([below, -below] + [0.0] * 10) is None
    assert tilt_beyond([0.0, -at] + [0.0] * 10) == pytest.approx(MAX_FAULTY_TILT_DEG)
    assert tilt_beyond([np.radians(20.0), 0.0] + [0.0] * 10, limit_deg=10.0) == pytest.approx(20.0)


# --- chapter 7 -----------------------------------------------------------------------------------


def test_the_polytope_comes_from_the_gain_files_model():
    design = load_gain_file(GAINS_DIR / "ch7_switched_hinf_min_m2.yaml", P)
    assert Polytope.from_design(design) == Polytope("ch7_switched_hinf_min_m2", 2, 0.5)
    with pytest.raises(ValueError, match="no 'degraded_effectiveness'"):
        Polytope.from_design(load_gain_file(GAINS_DIR / "ch6_ilom_inner.yaml", P))
    with pytest.raises(ValueError, match="faulty_motor = 5"):
        Polytope("x", 5, 0.5)


def judge_flight(delivered, decisions=None, samples=200, seed=4, bang_bang=False):
    """Verdicts (sample index, motors, reason) of a PolytopeJudge fed `decisions` (default: motor 3 faulty throughout)
    and residuals of motor 3 delivering `delivered(command)` under a command that moves as the chapter-7 loop's does
    (uniform in [0.5, 4] N, or with `bang_bang` 0.2 or 4 N)."""
    judge = PolytopeJudge(POLYTOPE, DT)
    samples = samples if decisions is None else len(decisions)
    rng = np.random.default_rng(seed)
    commands = rng.choice([0.2, 4.0], size=(samples, 4)) if bang_bang else rng.uniform(0.5, 4.0, size=(samples, 4))
    out = []
    for k in range(samples):
        faulty = (3,) if decisions is None else decisions[k]
        residuals = [0.0, 0.0, delivered(commands[k, 2]) - commands[k, 2], 0.0]
        verdict = judge.update(faulty, residuals, commands[k])
        if verdict is not None:
            out.append((k, *verdict))
    return out


@pytest.mark.parametrize("k", [1.0, 0.7, 0.5])
def test_a_loss_of_effectiveness_inside_the_polytope_never_gives_a_verdict(k):
    assert judge_flight(lambda c: k * c) == []


def test_an_effectiveness_below_the_polytope_is_declared_after_the_settling_and_the_hold():
    verdicts = judge_flight(lambda c: 0.2 * c)
    assert verdicts[0][0] == FIRST and verdicts[0][1] == (3,)
    assert "delivers 0.20 of its command" in verdicts[0][2] and "lost or stuck low" in verdicts[0][2] and "[0.5, 1]" in verdicts[0][2]


def test_a_stuck_motor_under_a_moving_command_is_declared():
    (first, motors, reason), *_ = judge_flight(lambda c: H)  # least squares: k = F E[C] / E[C^2] ~ 0.4
    assert first == FIRST and motors == (3,) and "lost or stuck low" in reason
    # Stuck where the least-squares k is inside (~0.65), under a command swinging as the loop's does: the misfit shows it.
    (first, motors, reason), *_ = judge_flight(lambda c: 2.5, bang_bang=True)
    assert first == FIRST and "does not follow its command in proportion" in reason
    assert judge_flight(lambda c: 0.6 * c, bang_bang=True) == []


def test_a_force_with_no_command_is_stuck():
    judge = PolytopeJudge(POLYTOPE, DT)
    verdicts = [judge.update((3,), [0.0, 0.0, 2.0, 0.0], [1.0, 1.0, 0.0, 1.0]) for _ in range(FIRST + 1)]
    assert verdicts[:-1] == [None] * FIRST and "2.00 N with no command" in verdicts[-1][1]


def test_another_motor_or_two_motors_are_outside_a_one_motor_polytope():
    hold = round(OUTSIDE_FOR_S / DT)
    (k, motors, reason), *_ = judge_flight(lambda c: c, decisions=[(1,)] * 50)
    assert k == hold - 1 and motors == (1,) and "motor 1 faulty" in reason and "motor 3" in reason
    (k, motors, reason), *_ = judge_flight(lambda c: c, decisions=[(1, 3)] * 50)
    assert k == hold - 1 and motors == (1, 3) and reason.startswith("2 motors faulty")


def test_a_decision_shorter_than_the_hold_gives_no_verdict():
    hold = round(OUTSIDE_FOR_S / DT)
    flicker = ([(1,)] * (hold - 1) + [()]) * 10
    assert judge_flight(lambda c: c, decisions=flicker) == []


# --- the controller's hooks ----------------------------------------------------------------------


def ch7(**values):
    return controller_config_from_parameters({"inner_design": "ch7_switched_hinf_min", "mode_source": "healthy_only", **values})


def test_a_chapter_7_controller_reads_the_detector_only_with_monitor_detector_and_declares_from_it():
    assert not build_controller_pipeline(ch7()).reads_decisions
    pipeline = build_controller_pipeline(ch7(monitor_detector=True))
    core = pipeline.controller
    assert pipeline.reads_decisions and core.reads_fault_mode
    hover = np.zeros(12)
    outs = [core.step(k * DT, hover, (1,), (0.0,) * 4) for k in range(40)]
    declared = [(k, o.unrecoverable) for k, o in enumerate(outs) if o.unrecoverable]
    assert len(declared) == 1 and declared[0][1][0].motors == (1,) and "motor 1 faulty" in core.status()["unrecoverable"]
    # The detector gone: the loop flies on without it (a lockstep flight must not wait for it).
    assert core.fall_back(1.0, "gone") and not core.reads_fault_mode and core.fallback_at is None


def test_monitor_detector_is_for_chapter_7_designs():
    with pytest.raises(ParameterError, match="'monitor_detector' = true: for chapter-7 designs"):
        build_flight_controller(controller_config_from_parameters({"inner_design": "ch6_ilom_inner", "monitor_detector": True}))
