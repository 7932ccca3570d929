"""ControllerPipeline: stamp pairing, the previous sample's decision, detector loss in samples (never in seconds)."""

import numpy as np
import pytest

from quad_control.configuration import (
    CONTROLLER_PARAMETERS,
    build_controller_pipeline,
    build_flight_controller,
    controller_config_from_parameters,
)
from quad_control.pipeline import ControllerPipeline
from quad_msgs_py.parameters import defaults
from quad_sim.errors import ParameterError

PERIOD = 4_000_000
HOVER = np.zeros(12)


def pipeline(**values) -> ControllerPipeline:
    return build_controller_pipeline(controller_config_from_parameters({"inner_design": "ch6_ilom_inner", **values}))


def stamps(answers):
    return [a.stamp_ns for a in answers]


def test_lockstep_waits_for_the_previous_samples_decision_whatever_the_arrival_order():
    p = pipeline()
    assert stamps(p.add_sensor(0, HOVER)) == [0]  # the first sample has no decision before it
    assert p.add_sensor(PERIOD, HOVER) == [] and p.awaited_decision_ns == 0
    assert stamps(p.add_decision(0, ())) == [PERIOD]
    # The decision on t1 arriving before the reading of t2 answers t2 at once.
    assert p.add_decision(PERIOD, (3,)) == []
    (answer,) = p.add_sensor(2 * PERIOD, HOVER)
    assert answer.output.mode == "faulty" and answer.fallback == ""


def test_lockstep_never_falls_back_by_itself_however_long_it_waits():
    p = pipeline()
    p.add_sensor(0, HOVER)
    for _ in range(1000):  # a slow detector: nothing but more attempts, no time, no count decides
        assert p.add_sensor(PERIOD, HOVER) == []
    assert p.controller.fallback_at is None


def test_a_detector_gone_from_the_graph_hands_the_waiting_sample_to_the_fallback():
    p = pipeline()
    p.add_sensor(0, HOVER)
    assert p.add_sensor(PERIOD, HOVER) == []
    (answer,) = p.detector_gone("its publisher left the graph")
    assert answer.stamp_ns == PERIOD and answer.fallback == "its publisher left the graph"
    assert p.controller.fallback_at == pytest.approx(PERIOD / 1e9) and not p.reads_decisions
    assert stamps(p.add_sensor(2 * PERIOD, HOVER)) == [2 * PERIOD]  # from now on no decision is awaited
    assert p.add_decision(PERIOD, (3,)) == []  # a late decision changes nothing


def test_without_a_fallback_a_lockstep_flight_keeps_waiting_for_its_detector():
    p = pipeline(fallback_design="")
    p.add_sensor(0, HOVER)
    p.add_sensor(PERIOD, HOVER)
    assert p.detector_gone("gone") == [] and p.awaited_decision_ns == 0


def test_realtime_never_waits_holds_the_mode_in_force_and_falls_back_after_n_samples_in_a_row():
    p = pipeline(timing="realtime", detector_timeout_samples=5)
    assert stamps(p.add_sensor(0, HOVER)) == [0]
    p.add_decision(0, (3,))
    (answer,) = p.add_sensor(PERIOD, HOVER)
    assert answer.output.mode == "faulty"
    modes = []
    for k in range(2, 8):  # no decision any more: the mode in force (faulty) until the fifth sample in a row
        (answer,) = p.add_sensor(k * PERIOD, HOVER)
        modes.append((answer.output.mode, answer.fallback))
    assert modes[:4] == [("faulty", "")] * 4
    assert modes[4][1] == "no detector decision for 5 samples in a row"
    assert p.controller.fallback_at == pytest.approx(6 * PERIOD / 1e9)


def test_realtime_counts_only_samples_in_a_row_without_their_decision():
    p = pipeline(timing="realtime", detector_timeout_samples=3)
    p.add_sensor(0, HOVER)
    for k in range(1, 20):
        if k % 2:  # every other decision arrives in time
            p.add_decision((k - 1) * PERIOD, ())
        p.add_sensor(k * PERIOD, HOVER)
    assert p.controller.fallback_at is None


def test_a_chapter_7_pipeline_reads_no_decision():
    p = pipeline(inner_design="ch7_switched_hinf_min", mode_source="healthy_only")
    assert not p.reads_decisions
    assert stamps(p.add_sensor(0, HOVER) + p.add_sensor(PERIOD, HOVER)) == [0, PERIOD]


@pytest.mark.parametrize(
    "values, match",
    [
        ({"inner_design": "../elsewhere/ch6_ilom_inner"}, r"parameter 'inner_design' = '../elsewhere/ch6_ilom_inner': expected a gain-file name"),
        ({"inner_design": "ch9_magic"}, r"parameter 'inner_design' = 'ch9_magic': no gain file"),
        ({"fallback_design": "ch6_iloc_inner"}, r"'fallback_design' = 'ch6_iloc_inner': the fallback must be a chapter-7 design"),
        ({"timing": "warp"}, r"parameter 'timing' = 'warp': expected one of \['lockstep', 'realtime'\]"),
        ({"mode_source": "oracle"}, r"parameter 'mode_source' = 'oracle': expected one of \['fdd', 'healthy_only'\]"),
        ({"reference": "[[0, 0, 0, .nan]]"}, r"parameter 'reference': row 0 = \[0, 0, 0, nan\]"),
        ({"reference": "[[2, 0, 0, 0], [1, 0, 0, 0]]"}, r"step times \[2.0, 1.0\] \[s\]: expected >= 0 and strictly increasing"),
        ({"control_rate_hz": 500}, r"parameter 'control_rate_hz' = 500: the inner design ch6_ilom_inner is discretised for 250 Hz"),
        ({"lost_motor_probe_n": 5.0}, r"parameter 'lost_motor_probe_n' = 5.0: expected a number in \[0, 2\]"),
        ({"detector_timeout_samples": 0}, r"parameter 'detector_timeout_samples' = 0: expected an integer in \[1, 100000\]"),
        ({"vehicle.mass": 0.0}, r"parameter 'vehicle.mass' = 0.0: expected a number in"),
        ({"inner_designs": "x"}, r"unknown parameter\(s\) \['inner_designs'\]"),
    ],
)
def test_the_factory_refuses_what_the_node_would_refuse_in_one_line(values, match):
    with pytest.raises(ParameterError, match=match) as info:
        build_flight_controller(controller_config_from_parameters(values, "quad_control parameters"))
    assert "\n" not in str(info.value) and str(info.value).startswith("quad_control parameters")


def test_every_controller_parameter_has_a_description_and_a_default_the_table_accepts():
    for name, spec in CONTROLLER_PARAMETERS.items():
        assert spec.description and spec.check(spec.default, "defaults") == spec.default, name
    build_flight_controller(controller_config_from_parameters(defaults(CONTROLLER_PARAMETERS)))
