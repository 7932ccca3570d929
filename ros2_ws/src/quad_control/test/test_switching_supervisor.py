"""Switching supervisor and the per-sample flight controller core (no ROS)."""

import itertools
import math

import numpy as np
import pytest

from quad_control.flight_controller import FlightController
from quad_control.gains.catalogue import GAINS_DIR
from quad_control.gains.gainfile import load_gain_file
from quad_control.inner_loop import InnerLoop, InnerLoopOptions
from quad_control.min_switching import MinSwitchingInnerLoop
from quad_control.outer_loop import VelocityLoop
from quad_control.switching_supervisor import (
    SwitchingCertificate,
    SwitchingSupervisor,
    ViolationKind,
    audit_switching,
    mode_mismatches,
)
from quad_sim.params import VehicleParams

P = VehicleParams()


@pytest.fixture(scope="module")
def designs():
    return {name: load_gain_file(GAINS_DIR / f"{name}.yaml", P) for name in ("ch6_ilom_inner", "ch6_iloc_inner", "ch6_outer_pi", "ch7_switched_hinf_relaxed")}


def kinds(violations):
    return [v.kind for v in violations]


def test_dwell_time_violation_names_the_gap():
    sup = SwitchingSupervisor(SwitchingCertificate("d", dwell_time_s=0.5))
    assert sup.switch(1.0) == ()
    (v,) = sup.switch(1.2)
    assert v.kind is ViolationKind.DWELL_TIME and v.observed == pytest.approx(0.2) and v.required == 0.5
    assert sup.switch(1.8) == ()  # 0.6 s after the previous switch


def test_average_dwell_time_is_checked_on_every_interval():
    cert = SwitchingCertificate("a", average_dwell_time_s=1.0, chatter_bound=1.0)
    ok = SwitchingSupervisor(cert)
    for t in (0.0, 1.0, 2.0, 3.0):  # N(t0, t) = 1 + span / T_a exactly: allowed
        assert ok.switch(t) == ()
    bad = SwitchingSupervisor(cert)
    bad.switch(0.0)
    (v,) = bad.switch(0.5)
    assert v.kind is ViolationKind.AVERAGE_DWELL_TIME and v.observed == 2 and v.required == pytest.approx(1.5)


def brute_force_adt_ok(times, t_a, n0):
    """(6.64) on a fine grid of intervals [tau, t] (closed, so every switch inside counts)."""
    grid = np.linspace(min(times) - 0.01, max(times) + 0.01, 400)
    grid = np.union1d(grid, times)
    for tau, t in itertools.combinations(grid, 2):
        n = sum(tau <= s <= t for s in times)
        if n > n0 + (t - tau) / t_a + 1e-9:
            return False
    return True


@pytest.mark.parametrize("seed", range(6))
def test_pairwise_check_is_exact(seed):
    rng = np.random.default_rng(seed)
    times = np.sort(rng.uniform(0.0, 5.0, size=6))
    cert = SwitchingCertificate("x", average_dwell_time_s=0.8, chatter_bound=2.0)
    sup = SwitchingSupervisor(cert)
    for t in times:
        sup.switch(float(t))
    assert (not sup.violations) == brute_force_adt_ok(list(times), 0.8, 2.0)


def test_certificates_come_from_the_gain_files(designs):
    ilom = SwitchingCertificate.from_design(designs["ch6_ilom_inner"])
    assert ilom.dwell_time_s == designs["ch6_ilom_inner"].certificates["dwell_time_s"]
    assert ilom.average_dwell_time_s == pytest.approx(0.7357623963028973)
    assert ilom.detection_delay_s == pytest.approx(0.1)
    assert SwitchingCertificate.from_design(designs["ch6_iloc_inner"]).detection_delay_s == pytest.approx(0.5)
    ch7 = FlightController.certificate_of(designs["ch7_switched_hinf_relaxed"])
    assert ch7.state_dependent
    sup = SwitchingSupervisor(ch7)
    assert all(sup.switch(0.001 * k) == () for k in range(50))  # any switching the rule produces is certified
    with pytest.raises(ValueError, match="chatter_bound"):
        SwitchingCertificate("x", chatter_bound=0.5)


def test_audit_finds_a_mismatch_longer_than_the_detection_delay():
    t = np.arange(0, 4.0, 0.01)
    plant = np.where((t >= 1.0) & (t < 3.0), 2, 1)
    late = np.where((t >= 1.3) & (t < 3.05), 2, 1)  # 0.3 s late on the onset, 0.05 s on the recovery
    assert [(round(a, 2), round(b, 2)) for a, b in mode_mismatches(t, plant, late)] == [(1.0, 1.3), (3.0, 3.05)]
    cert = SwitchingCertificate("x", dwell_time_s=0.5, average_dwell_time_s=0.6, detection_delay_s=0.1)
    found = audit_switching(t, late, cert, plant_mode=plant)
    assert kinds(found) == [ViolationKind.DETECTION_DELAY]
    assert found[0].observed == pytest.approx(0.3)
    assert audit_switching(t, late, SwitchingCertificate("y", detection_delay_s=0.4), plant_mode=plant) == ()


def make_controller(designs, name, fallback=True, probe=0.3, reference=lambda t: (0.0, 0.0, 0.0)):
    inner = InnerLoop(designs[name], P, InnerLoopOptions())
    outer = VelocityLoop(designs["ch6_outer_pi"].discrete_controllers["healthy"], P)
    fb = designs["ch7_switched_hinf_relaxed"] if fallback else None
    return FlightController(outer, inner, reference, P, FlightController.certificate_of(designs[name]), fb, lost_motor_probe_n=probe)


def test_flight_controller_state_switches_and_probe(designs):
    ctl = make_controller(designs, "ch6_ilom_inner", reference=lambda t: (0.1, -0.2, 0.3))
    hover = np.zeros(12)
    out = ctl.step(0.0, hover, ())
    assert out.state[:3] == (0.1, -0.2, 0.3) and out.state[7] == 1.0 and out.state[8] == 0.0 and not out.switched
    assert out.state[6] == pytest.approx(ctl._setpoint.thrust)
    faulty = ctl.step(0.004, hover, (3,))
    assert faulty.switched and faulty.mode == "faulty" and faulty.state[7] == 2.0
    assert faulty.forces[2] == pytest.approx(0.3)  # the lost motor is still probed
    assert faulty.state[5] == pytest.approx(0.0, abs=0.1)  # r_ref filtered from 0 towards -(m g + u_z) d / k_r
    assert ctl.step(0.008, hover, (1,)).mode == "healthy"  # another motor's fault is not this design's
    with pytest.raises(ValueError, match="needs the detector's decision"):
        ctl.step(0.012, hover, None)


def test_fallback_hands_over_to_chapter_7_for_good(designs):
    ctl = make_controller(designs, "ch6_iloc_inner")
    hover = np.zeros(12)
    for k in range(5):
        ctl.step(0.004 * k, hover, ())
    assert ctl.fall_back(0.02, "detector silent")
    assert isinstance(ctl.inner, MinSwitchingInnerLoop) and not ctl.reads_fault_mode
    out = ctl.step(0.024, hover, None)
    assert out.state[8] == 1.0 and out.state[7] in (1.0, 2.0)
    assert all(math.isfinite(f) for f in out.forces)
    assert not ctl.fall_back(0.03, "again")  # latched
    assert not make_controller(designs, "ch6_iloc_inner", fallback=False).fall_back(0.0, "none configured")
