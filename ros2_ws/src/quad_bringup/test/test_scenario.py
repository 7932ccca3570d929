"""Scenario files: shipped ones load; bad ones fail naming the file and the key."""

import pytest
import yaml

from quad_bringup.run import resolve_scenario, scenarios_dir
from quad_bringup.scenario import ScenarioError, load_scenario


def test_shipped_scenarios_load_and_map_to_node_parameters():
    files = sorted(scenarios_dir().glob("*.yaml"))
    assert files, "no shipped scenarios"
    for path in files:
        scenario = load_scenario(path)
        params = scenario.node_parameters(recording=True)["quad_sim"]["ros__parameters"]
        assert params["duration_s"] == scenario.sim.duration_s
        readers = {"switched": 2, "healthy_only": 1, "min_switching": 1, "feedforward": 1}[scenario.controller]
        assert params["wait_for_sensor_subscribers"] == readers + 1 and params["wait_for_all_topics"] is True
        # The fault text handed to the node parses back to the same schedule.
        from quad_sim.faults import FaultSchedule

        assert FaultSchedule.from_config(yaml.safe_load(params["faults"])) == scenario.sim.faults
    assert resolve_scenario(None) == scenarios_dir() / "default.yaml"


@pytest.mark.parametrize(
    "text, match",
    [
        ("name: x\nspeed: 3\n", r"unknown key\(s\) \['speed'\]"),
        ("name: Bad Name\n", "key 'name'"),
        ("name: x\nduration_s: -1\n", "key 'duration_s' = -1.0"),
        ("name: x\nseed: 1.5\n", "key 'seed' = 1.5: expected an integer in \\[0, 2147483647\\]"),
        ("name: x\ncontroller: pid\n", "key 'controller' = 'pid'"),
        ("name: x\ninner_design: ch9_magic\n", "key 'inner_design' = 'ch9_magic': no gain file"),
        ("name: x\nreference: [[0, 1]]\n", "key 'reference'"),
        ("name: x\ncontroller: min_switching\ninner_design: ch6_iloc_inner\n", "controller 'min_switching' needs a chapter-7 design"),
        ("name: x\ninner_design: ch7_switched_h2_min\n", "controller 'switched' needs a chapter-6 design"),
        ("name: x\nfallback_design: ch6_iloc_inner\n", "key 'fallback_design' = 'ch6_iloc_inner': the fallback must be a chapter-7"),
        ("name: x\nswitching_rule: fastest\n", "key 'switching_rule' = 'fastest'"),
        ("name: x\nvehicle: {mass: 0}\n", r"key 'vehicle.mass' = 0"),
        ("name: x\nnoise: {yaw: -1}\n", r"key 'noise.yaw' = -1"),
        ("name: x\nfaults: [{type: loss_of_motor, motor: 9, intervals: [[1, 2]]}]\n", r"key 'faults'\[0\]: LossOfMotor: motor 9"),
        ("name: x\ncontrol_rate_hz: 300\n", "whole number of nanoseconds"),
        ("name: x\ninitial_state: [0, 0]\n", "key 'initial_state' = \\[0.0, 0.0\\]: expected 12 numbers"),
        ("name: x\nmode: warp\n", "key 'mode' = 'warp'"),
        ("[1, 2]\n", "expected a mapping at the top level"),
        ("name: [\n", "not valid YAML"),
    ],
)
def test_bad_scenarios_name_file_and_key(tmp_path, text, match):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=match) as info:
        load_scenario(path)
    assert str(path) in str(info.value)


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read scenario"):
        load_scenario(tmp_path / "nope.yaml")
