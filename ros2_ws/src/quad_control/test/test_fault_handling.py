"""FlightController's fault handling, sample by sample (no plant): which motor's gains fly, the trim from the
delivered force the detector's residuals show, the held command, the unrecoverable verdicts, per-motor supervision.

Flown against the plant and the detector: ``quad_bringup/test/test_fault_space.py``.
"""

import shutil

import numpy as np
import pytest

from quad_control.configuration import build_flight_controller, controller_config_from_parameters
from quad_control.gains.catalogue import GAINS_DIR
from quad_control.inner_loop import FAULTY, HEALTHY, InnerLoop, opposite
from quad_control.switching_supervisor import ViolationKind
from quad_sim.params import VehicleParams

P = VehicleParams()
H = P.hover_force
HOVER = np.zeros(12)
PROBE = 0.3  # lost_motor_probe_n's default [N]


def controller(design="ch6_ilom_inner", **values):
    return build_flight_controller(controller_config_from_parameters({"inner_design": design, **values}))


def fly_decisions(core, decisions, delivered=None, t0=0.0):
    """Step `core` at hover through `decisions` (faulty motors per sample); the residuals are those of motors
    delivering `delivered` (motor -> force [N], the others their command), relative to the command two samples
    back, as the detector's are. Returns the outputs."""
    outputs, sent = [], []
    for k, faulty in enumerate(decisions):
        residuals = None
        if len(sent) >= 2:
            residuals = tuple((delivered or {}).get(m, sent[-2][m - 1]) - sent[-2][m - 1] for m in (1, 2, 3, 4))
        out = core.step(t0 + k * core.dt, HOVER, faulty, residuals)
        outputs.append(out)
        sent.append(out.forces)
    return outputs


def test_opposite_motors_are_the_arm_pairs():
    assert [opposite(m) for m in (1, 2, 3, 4)] == [3, 4, 1, 2]


def test_the_faulty_trim_is_built_from_the_delivered_force():
    inner = InnerLoop({m: d for m, d in controller().inner.designs.items()}, P)
    u = P.weight
    # ILOM's spinning trim (seed 6.2.2): the lost motor and its opposite off, the other pair carrying u_f.
    assert inner.trim(FAULTY, u, 3) == (0.0, u / 2, 0.0, u / 2)
    assert inner.trim(FAULTY, u, 2) == (u / 2, 0.0, u / 2, 0.0)
    # A motor stuck at F: F on it and its opposite, the rest on the other pair.
    f = 0.5 * H
    assert inner.trim(FAULTY, u, 1, {1: f}) == pytest.approx((f, (u - 2 * f) / 2, f, (u - 2 * f) / 2))
    # Two opposite faulty motors: each its own estimate.
    assert inner.trim(FAULTY, u, 4, {4: 0.2, 2: 0.6}) == pytest.approx(((u - 0.8) / 2, 0.6, (u - 0.8) / 2, 0.2))
    # Never a negative force on the carrying pair.
    assert min(inner.trim(FAULTY, u, 3, {3: 4.0})) >= 0.0
    assert inner.trim(HEALTHY, u) == (u / 4,) * 4


@pytest.mark.parametrize("motor", [1, 2, 4])
def test_the_isolated_motors_gain_set_flies(motor):
    core = controller()
    outs = fly_decisions(core, [()] * 3 + [(motor,)] * 10, {motor: 0.0})
    assert [o.mode for o in outs[2:4]] == [HEALTHY, FAULTY] and outs[3].switched
    assert all(o.motor == motor for o in outs[3:]) and core.inner.faulty_motor == motor
    assert core.design_name == f"ch6_ilom_inner_m{motor}" and core.supervisor.certificate.design == core.design_name
    # The switch was checked against that motor's own pair, and the controller flown is that design's faulty one.
    assert core.supervisor.pairs[motor].switch_times == [pytest.approx(3 * core.dt)]
    assert core.inner.controller.controllers[f"faulty_m{motor}"] is core.inner.designs[motor].discrete_controllers["faulty"]
    assert not core.verdicts


@pytest.mark.parametrize("stuck", [0.5 * H, 1.5 * H])
def test_a_stuck_motor_is_trimmed_and_held_at_its_estimated_force(stuck):
    core = controller("ch6_iloc_inner")
    outs = fly_decisions(core, [()] * 3 + [(3,)] * 100, {3: stuck})
    assert core.estimates == {3: pytest.approx(stuck, abs=1e-9)}
    # Held a probe margin off what it delivers, on the side its command was (above a motor stuck low, below one stuck high).
    side = 1.0 if stuck < H else -1.0
    assert outs[-1].forces[2] == pytest.approx(stuck + side * PROBE, abs=1e-9)
    assert not core.verdicts


def test_a_stuck_force_no_trim_can_balance_is_declared_unrecoverable_once_it_has_lasted():
    core = controller("ch6_iloc_inner")
    stuck = 3.0  # M1 must match it: 6 N on the M1-M3 pair, more than m g = 4.59 N
    outs = fly_decisions(core, [()] * 3 + [(3,)] * 200, {3: stuck})
    declared = [(k, o.unrecoverable) for k, o in enumerate(outs) if o.unrecoverable]
    assert len(declared) == 1
    k, (verdict,) = declared[0]
    assert verdict.motors == (3,) and "M3 3.00 N" in verdict.reason and "weight" in verdict.reason
    assert (k - 3) * core.dt >= 0.5  # not on a transient (INFEASIBLE_FOR_S)
    assert core.status()["unrecoverable"] == verdict.describe()


def test_two_adjacent_motors_are_declared_unrecoverable_naming_them():
    core = controller()
    outs = fly_decisions(core, [()] * 3 + [(2,)] * 5 + [(2, 3)] * 20, {2: 0.0, 3: 0.0})
    verdicts = [v for o in outs for v in o.unrecoverable]
    assert len(verdicts) == 1 and verdicts[0].motors == (2, 3) and "adjacent" in verdicts[0].reason
    assert "motors 2, 3: two adjacent motors faulty" in core.status()["unrecoverable"]
    assert outs[-1].motor == 2  # best effort: the motor it was flying


def test_three_faulty_motors_are_declared_unrecoverable():
    core = controller()
    outs = fly_decisions(core, [()] * 3 + [(1, 2, 3)] * 5)
    (verdict,) = core.verdicts
    assert verdict.motors == (1, 2, 3) and verdict.reason.startswith("3 motors faulty")
    assert outs[3].unrecoverable == (verdict,)


def test_two_opposite_motors_fly_one_faulty_controller_about_both_estimates():
    core = controller()
    outs = fly_decisions(core, [()] * 3 + [(1,)] * 5 + [(1, 3)] * 100, {1: 0.0, 3: 0.0})
    assert not core.verdicts and all(o.motor == 1 for o in outs[3:])
    assert core.estimates == {1: pytest.approx(0.0), 3: pytest.approx(0.0)}
    # Both held at the probe (what they deliver, 0 N, plus the margin): the detector sees either return.
    assert outs[-1].forces[0] == pytest.approx(PROBE) and outs[-1].forces[2] == pytest.approx(PROBE)
    # Motor 1 back, motor 3 still lost: straight from motor 1's faulty controller to motor 3's, which no
    # certificate covers; reported, not hidden.
    outs = fly_decisions(core, [(3,)] * 3, {3: 0.0}, t0=len(outs) * core.dt)
    assert outs[0].motor == 3 and outs[0].switched
    assert ViolationKind.UNCERTIFIED_TRANSITION in {v.kind for v in outs[0].violations}


def test_a_motor_without_gains_is_declared_unrecoverable(tmp_path):
    for name in ("ch6_ilom_inner", "ch6_outer_pi"):  # the motor-3 file only
        shutil.copy(GAINS_DIR / f"{name}.yaml", tmp_path)
    core = controller(gains_dir=str(tmp_path), fallback_design="")
    assert core.inner.motors == (3,)
    outs = fly_decisions(core, [()] * 3 + [(1,)] * 3)
    (verdict,) = core.verdicts
    assert verdict.motors == (1,) and "no gains for a fault of motor 1" in verdict.reason
    assert all(o.mode == HEALTHY for o in outs)
