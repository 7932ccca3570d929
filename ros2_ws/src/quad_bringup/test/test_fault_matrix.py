"""Issue 13's fault-space matrix and model-mismatch flights, through the campaign's own flight tasks.

Every cell of ``campaigns/fault_matrix.yaml`` (motor 1-4 x {ILOM on the thesis schedule,
intermittent LOC stuck at 0.3 / 1.0 / 1.8 m g/4, LOE 30 / 50 / 80 %, two opposite motors
lost} x {chapter-6 switched, chapter-7 min-switching}) is flown with the harness (the
graph's cores in one loop: ``test_harness.py``) and judged by
:func:`quad_bringup.fault_matrix.judge`: recovered, declared unrecoverable by the
controller, or neither. The rule of the issue is that every cell recovers or is declared;
the cells that do neither today are listed here with the criteria they fail, measured,
so any change of any cell, better or worse, fails the test and updates this list. Lockstep
flights are deterministic: one seed.

Two classes, so ``--dist loadscope`` gives each its own worker: ~26 s of CPU each (64 matrix flights,
16 mismatch flights of 44.5 s): 25 s of wall time on a quiet 2-core machine, 2-2.5 min at a load average of 14.
"""

import copy

import pytest

from quad_bringup.fault_matrix import (
    BEGIN,
    CRITERIA,
    END,
    README,
    cells,
    committed_table,
    fly_matrix,
    fly_scenario,
    judge,
    label_of,
    table,
    verdict_times,
    with_table,
)
from quad_sim.params import VehicleParams

#: The timeout only bounds a hang: lockstep flights compute the same whatever the wall time, and at a load average
#: of 14 on 2 cores the matrix's fixture alone took 116 s, near the suite's 120 s default.
pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]

FAULTS = ("ilom", "loc_0.3", "loc_1.0", "loc_1.8", "loe_30", "loe_50", "loe_80", "two_opposite")
MOTORS = (1, 2, 3, 4)


def every(fault, scheme, failed, motors=MOTORS):
    return {(fault, m, scheme): failed for m in motors}


#: Cells recovered by the issue's rule (measured).
RECOVERED = {
    ("ilom", 1, "ch6"),
    *every("loe_30", "ch6", None, (1, 2, 4)),
    *every("loe_30", "ch7", None),
    *every("loe_50", "ch7", None),  # the polytope's vertex: no verdict (its effectiveness read as 0.6-0.8)
    ("loe_50", 1, "ch6"),
    ("loe_50", 2, "ch6"),
    ("loe_80", 2, "ch6"),
    ("loe_80", 3, "ch6"),
}
#: Cells the controller declares unrecoverable before the vehicle is lost, with a fragment of the reason it gives
#: (quad_control.fault_verdict; the lead times are in the README's table).
DECLARED = {
    # ch6, stuck at 0.3 and 1.8 m g/4: the healthy controller alone for the T_D = 0.5 s before the switch tilts the vehicle
    # past 50 deg; declared at the switch (t = 4.55 s), 1.4 s before motor 2's loss at 5.9 / 6.0 s, 10.5 s before the others'
    # at 15 s (stuck at 1.8: also the trim, 0.5 s later, the carrying pair at ~0.2 N per rotor). Stuck at 0.3 on motors
    # 1, 3, 4 the vehicle is not lost (peak 50-67 deg, not back in the band).
    **every("loc_0.3", "ch6", "tilted", (1, 2, 3, 4)),
    **every("loc_1.8", "ch6", "tilted", (1, 2, 3, 4)),
    # ch7 (its design: a loss of effectiveness of 0.5-1 of its own motor) with the detector beside it: a lost motor, a stuck
    # one, an 80 % loss and two opposite lost motors are outside; declared 0.13-0.14 s (ILOM), 0.16-0.17 s (stuck at 0.3),
    # 0.22-0.26 s (LOE 80 %), 0.24-0.27 s (stuck at 1.8) and 0.56-1.5 s (the others) before the loss.
    **every("ilom", "ch7", "does not follow its command"),
    **every("loc_0.3", "ch7", "does not follow its command"),
    ("loc_1.0", 1, "ch7"): "stuck high",
    ("loc_1.0", 2, "ch7"): "lost or stuck low",
    ("loc_1.0", 3, "ch7"): "does not follow its command",
    ("loc_1.0", 4, "ch7"): "stuck high",
    **every("loc_1.8", "ch7", "with no command (stuck)"),
    **every("loe_80", "ch7", "lost or stuck low"),
    **every("two_opposite", "ch7", "faulty: the chapter-7 design certifies a loss of effectiveness of motor"),
}
#: Cells neither recovered nor declared, with the criteria they fail (fault_matrix.CRITERIA), as measured.
#: "lost" without a verdict is a vehicle lost in silence: none is.
KNOWN_UNRECOVERED = {
    # ch6, ILOM on the thesis schedule: peak 14-15 deg, back in 0.1 m/s ~12.3 s after the loss at 20 s, but
    # after the return at 39 s motors 2-4 are not back in the band within the 5.5 s left before 44.5 s.
    **every("ilom", "ch6", ("tracking",), (2, 3, 4)),
    # ch6, stuck at the hover force: its residual stays ~0 (stuck where the hover command is), so the detector
    # never declares it and the healthy controller flies it (peak 2-6 deg); the audit counts the undeclared
    # faulty periods as detection-delay violations (5 s, 4 s); the later changes not re-settled in 4 s.
    **every("loc_1.0", "ch6", ("certificate", "tracking")),
    # ch6, LOE: peak 5-8 deg, tracked; one onset or return declared 0.108-0.112 s after it (T_D = 0.1 s), or
    # not back in the band within the 6-10 s window.
    ("loe_30", 3, "ch6"): ("certificate",),
    ("loe_50", 3, "ch6"): ("tracking",),
    ("loe_50", 4, "ch6"): ("tracking",),
    ("loe_80", 1, "ch6"): ("certificate",),
    ("loe_80", 4, "ch6"): ("certificate", "tracking"),
    # ch6, two opposite motors lost together (peak 5-9 deg): the returns declared 0.12 and 0.31 s after them
    # (detection-delay and average-dwell-time violations); pair 2-4 not back in the band in 6 s.
    ("two_opposite", 1, "ch6"): ("certificate",),
    ("two_opposite", 3, "ch6"): ("certificate",),
    ("two_opposite", 2, "ch6"): ("certificate", "tracking"),
    ("two_opposite", 4, "ch6"): ("certificate", "tracking"),
}


def expected(cell):
    if cell in RECOVERED:
        return "recovered", ()
    if cell in DECLARED:
        return "declared", None
    return "unrecovered", KNOWN_UNRECOVERED[cell]


def test_the_expected_sets_cover_the_matrix_once():
    listed = [*KNOWN_UNRECOVERED, *RECOVERED, *DECLARED]
    assert len(listed) == len(set(listed)) == len(FAULTS) * len(MOTORS) * 2
    assert {c[0] for c in listed} == set(FAULTS)
    assert all(set(f) <= set(CRITERIA) and f for f in KNOWN_UNRECOVERED.values())


@pytest.fixture(scope="module")
def matrix():
    return fly_matrix()


# --- the judge and the spec, without flying -------------------------------------------------------------------


def record(**changes):
    """A flown record that recovered (the fields judge reads), with `changes`."""
    base = {
        "status": "flown",
        "outcome": "completed",
        "lost_at_s": None,
        "lost_reason": "",
        "unrecoverable": "",
        "max_abs_roll_rad": 0.1,
        "max_abs_pitch_rad": 0.2,
        "violations": 0,
        "recovery_max_s": 2.0,
        "events": [{"motor": 3, "event": "onset", "t_s": 4.0, "recovery": "recovered"}],
    }
    return {**base, **changes}


def test_the_judge_applies_the_issues_rule():
    assert judge(record()).kind == "recovered"
    assert judge(record(max_abs_pitch_rad=0.53)).failed == ("attitude",)  # 30.4 deg
    assert judge(record(violations=1)).failed == ("certificate",)
    assert judge(record(events=[{"motor": 3, "event": "onset", "t_s": 4.0, "recovery": "not_recovered"}])).failed == ("tracking",)
    lost = record(
        outcome="vehicle_lost",
        lost_at_s=5.3,
        lost_reason="t = 5.3 s: speed 10.02 m/s beyond the envelope",
        events=[{"motor": 3, "event": "onset", "t_s": 4.0, "recovery": "lost"}],
    )
    assert judge(lost).silent_loss and judge(lost).failed == ("lost",) and "lost at 5.3 s (speed)" in judge(lost).detail
    declared = judge({**lost, "unrecoverable": "t = 4.100 s: motors 2, 3: two adjacent motors faulty; t = 5.000 s: motor 1: x"})
    assert declared.kind == "declared" and not declared.silent_loss and "two adjacent" in declared.detail
    assert "(+1 more); lost at 5.30 s, 1.20 s after it" in declared.detail and verdict_times(lost["lost_reason"]) == [5.3]
    late = judge({**lost, "unrecoverable": "t = 5.400 s: motor 3: stuck"})  # after the loss: silent all the same
    assert late.silent_loss and "declared only after the loss" in late.detail
    with pytest.raises(ValueError, match="not flown: refused"):
        judge({"status": "refused", "message": "no gains"})


def test_the_spec_expands_to_the_issues_matrix():
    planned = {label_of(f): f.scenario for f in cells()}
    assert sorted(planned) == sorted((f, m, s) for f in FAULTS for m in MOTORS for s in ("ch6", "ch7"))
    for m, opposite in ((1, 3), (2, 4), (3, 1), (4, 2)):  # the typed template gives the opposite motor as an int
        assert [f["motor"] for f in planned[("two_opposite", m, "ch6")]["faults"]] == [m, opposite]
    assert planned[("loc_1.8", 2, "ch6")]["faults"][0]["force"] == pytest.approx(1.8 * VehicleParams().hover_force, abs=1e-6)
    ch7 = planned[("ilom", 4, "ch7")]
    assert ch7["inner_design"] == "ch7_switched_hinf_min_m4" and ch7["controller_options"]["monitor_detector"] is True and ch7["detector"] == {}
    assert planned[("loc_0.3", 1, "ch7")]["controller_options"] == {"monitor_detector": True}  # the family's null, then the scheme's key


def test_a_chapter_7_cell_flies_a_detector_beside_its_loop_and_the_switched_cell_none_of_that():
    from quad_bringup.scenario import scenario_from_mapping

    planned = {label_of(f): f.scenario for f in cells()}
    ch7 = scenario_from_mapping(dict(planned[("loe_30", 1, "ch7")]), "ch7 cell")
    assert ch7.reads_detector and ch7.node_parameters(False)["quad_control"]["ros__parameters"]["monitor_detector"] is True
    alone = scenario_from_mapping({**planned[("loe_30", 1, "ch7")], "controller_options": None, "detector": None}, "ch7 alone")
    assert not alone.reads_detector and "quad_fdd" not in alone.node_parameters(False)


def test_a_typed_template_refuses_what_it_cannot_convert(tmp_path):
    from quad_bringup.campaign.spec import CampaignError, expand, spec_from_mapping

    def spec(template):
        axes = [{"name": "motor", "points": [{"label": 1, "set": {"seed": template}, "vars": {"n": "x1"}}]}]
        return spec_from_mapping({"name": "t", "base": "default", "axes": axes}, "t.yaml", tmp_path)

    assert expand(spec({"template": "{motor}", "as": "int"}))[0].scenario["seed"] == 1
    with pytest.raises(CampaignError, match=r"template '\{motor\[n\]\}' gives 'x1': not an int"):
        expand(spec({"template": "{motor[n]}", "as": "int"}))
    with pytest.raises(CampaignError, match="as 'list': expected one of"):
        expand(spec({"template": "{motor}", "as": "list"}))


def test_the_table_goes_between_the_markers_only():
    text = f"head\n{BEGIN}\nold\n{END}\ntail\n"
    assert with_table(text, "| new |\n") == f"head\n{BEGIN}\n\n| new |\n\n{END}\ntail\n"
    with pytest.raises(ValueError, match="markers"):
        with_table("no markers", "| new |\n")


class TestMatrix:
    @pytest.fixture
    def records(self, matrix):
        return matrix

    def test_every_cell_is_flown(self, records):
        assert sorted(records) == sorted((f, m, s) for f in FAULTS for m in MOTORS for s in ("ch6", "ch7"))
        refused = {c: r.get("message") or r.get("error") for c, r in records.items() if r["status"] != "flown"}
        assert not refused

    def test_each_cell_recovers_is_declared_or_is_a_known_unrecovered_one(self, records):
        measured = {c: (v.kind, v.failed if v.kind == "unrecovered" else ()) for c, v in ((c, judge(r)) for c, r in records.items())}
        wanted = {c: (k, f if k == "unrecovered" else ()) for c, (k, f) in ((c, expected(c)) for c in records)}
        changed = {c: (wanted[c], measured[c]) for c in records if measured[c] != wanted[c]}
        assert not changed, "cells whose verdict changed (expected, measured): " + "; ".join(f"{c}: {w} -> {m}" for c, (w, m) in sorted(changed.items()))

    def test_vehicles_lost_in_silence_are_exactly_the_listed_ones(self, records):
        silent = {c for c, r in records.items() if judge(r).silent_loss}
        assert silent == {c for c, f in KNOWN_UNRECOVERED.items() if "lost" in f}
        # Every one of them is a loss the controller did not declare: a verdict would make it "declared".
        assert all(not records[c]["unrecoverable"] and records[c]["outcome"] == "vehicle_lost" for c in silent)

    def test_declared_cells_name_their_reason_before_the_vehicle_is_lost(self, records):
        for cell, fragment in DECLARED.items():
            assert fragment in records[cell]["unrecoverable"], (cell, records[cell]["unrecoverable"])
        leads = {c: records[c]["lost_at_s"] - verdict_times(records[c]["unrecoverable"])[0] for c in DECLARED if records[c]["outcome"] != "completed"}
        assert len(leads) == 29 and min(leads.values()) > 0.1, leads  # 0.13 s the least (ch7, ILOM)

    def test_no_verdict_where_a_scheme_recovers(self, records):
        assert {c: records[c]["unrecoverable"] for c in RECOVERED} == dict.fromkeys(RECOVERED, "")

    def test_the_committed_readme_table_is_current(self, records):
        assert committed_table() == table(records), f"regenerate it: python -m quad_bringup.fault_matrix --write ({README})"


# --- model mismatch: the simulated vehicle differs, the controller keeps its design model --------------------

V = VehicleParams()
MISMATCH = {
    "mass+20%": {"mass": 1.2 * V.mass},
    "mass-20%": {"mass": 0.8 * V.mass},
    "inertia+20%": {f"inertia_{a}": 1.2 * getattr(V, f"inertia_{a}") for a in ("xx", "yy", "zz")},
    "inertia-20%": {f"inertia_{a}": 0.8 * getattr(V, f"inertia_{a}") for a in ("xx", "yy", "zz")},
}


def mismatch_scenario(vehicle, motor):
    """The matrix's ch6 ILOM cell (the default scenario's faults, to 44.5 s) on `motor`, with the simulated `vehicle`."""
    (flight,) = [f for f in cells() if label_of(f) == ("ilom", motor, "ch6")]
    return {**copy.deepcopy(dict(flight.scenario)), "vehicle": vehicle}


#: Mismatch flights neither recovered nor declared (as KNOWN_UNRECOVERED), measured. None is declared.
MISMATCH_UNRECOVERED = {
    # +20 % mass: peak 28-29 deg; the return at 39 s declared 0.25 s after it (T_D = 0.1 s).
    **{("mass+20%", m): ("certificate",) for m in MOTORS},
    # -20 % mass: false alarms from 0.59 s in healthy flight (the detector's model is 20 % heavier: switches and
    # average-dwell-time / detection-delay violations); lost (tilt) at 20.6 s, 0.6 s after the loss, in silence: the
    # detector never declares that loss, so the controller flies healthy and has no decision to judge;
    # motor 4 survives at 44 deg.
    **{("mass-20%", m): ("lost", "attitude", "certificate") for m in (1, 2, 3)},
    ("mass-20%", 4): ("attitude", "certificate", "tracking"),
    # +/-20 % inertia: peak 15-16 deg, the loss recovered in ~12.3 s; some returns not back in the band within
    # 5.5 s, or declared 0.31 s after (average-dwell-time and detection-delay violations).
    ("inertia+20%", 2): ("certificate", "tracking"),
    ("inertia+20%", 3): ("tracking",),
    ("inertia+20%", 4): ("certificate",),
    ("inertia-20%", 2): ("tracking",),
    ("inertia-20%", 4): ("tracking",),
}


@pytest.fixture(scope="module")
def mismatch():
    return {(name, m): fly_scenario(mismatch_scenario(vehicle, m), f"mismatch {name} motor {m}") for name, vehicle in MISMATCH.items() for m in MOTORS}


class TestMismatch:
    @pytest.fixture
    def records(self, mismatch):
        return mismatch

    def test_every_mismatch_flight_flies(self, records):
        assert {c: r["status"] for c, r in records.items()} == dict.fromkeys(records, "flown")

    def test_ilom_on_every_motor_with_mass_and_inertia_off_by_20_percent(self, records):
        # The issue asks for all 16 recovered; today 3 are (inertia+20 % motor 1, inertia-20 % motors 1 and 3):
        # every other one is listed with what it fails, so any change fails this test.
        measured = {c: judge(r) for c, r in records.items()}
        assert not [c for c, v in measured.items() if v.kind == "declared"]
        unrecovered = {c: v.failed for c, v in measured.items() if v.kind != "recovered"}
        assert unrecovered == MISMATCH_UNRECOVERED, {
            c: (MISMATCH_UNRECOVERED.get(c), measured[c].detail) for c in records if unrecovered.get(c) != MISMATCH_UNRECOVERED.get(c)
        }
        silent = {c for c, v in measured.items() if v.silent_loss}
        assert silent == {("mass-20%", m) for m in (1, 2, 3)}
