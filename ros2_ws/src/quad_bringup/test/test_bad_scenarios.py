"""Bad scenarios and tampered gain files: ``quad run --check`` refuses each with status 2 and one line
naming the file and the key, before anything starts; a valid scenario prints its resolved configuration.

Every case goes through :func:`quad_bringup.cli.main` in this process (``quad run --check FILE --out DIR``)
and also checks that the run directory was not created: nothing started.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest
import yaml

from quad_bringup.run import graph, scenarios_dir
from quad_bringup.scenario import MAX_SCENARIO_BYTES, load_scenario
from quad_control.gains import gainfile
from quad_control.gains.catalogue import GAINS_DIR
from quad_sim.errors import ParameterError
from quad_sim.faults import FaultSchedule

BIG = "1" + "0" * 400  # an integer no parameter can hold
ZEROS = "0, 0, 0, 0, 0, 0, 0, 0, 0, 0"  # the last ten of a 12-state

LOM3 = "{type: loss_of_motor, motor: 3, intervals: [[1, 3]]}"

#: (id, scenario text after "name: x", the key the error line must name). Grouped as the schema is.
SCENARIOS = [
    # top level and YAML
    ("unknown_key", "speed: 3", "'speed'"),
    ("bad_name", None, "key 'name'"),
    ("no_name", None, "key 'name'"),
    ("name_too_long", None, "key 'name'"),
    ("description_list", "description: [1]", "key 'description'"),
    ("duplicate_key", "seed: 1\nseed: 2", "key 'seed' given twice"),
    ("tab_indent", "\tseed: 1", "not valid YAML at line 2"),
    ("unclosed_flow", "faults: [", "not valid YAML at line"),
    ("nested_duplicate", "vehicle: {mass: 0.5, mass: 0.4}", "key 'mass' given twice"),
    # simulator
    ("duration_negative", "duration_s: -1", "key 'duration_s'"),
    ("duration_inf", "duration_s: .inf", "key 'duration_s'"),
    ("duration_text", "duration_s: ten", "key 'duration_s'"),
    ("duration_beyond_range", "duration_s: 2e6", "key 'duration_s' = 2000000.0: expected a number in [0, 1e+06]"),
    ("seed_fraction", "seed: 1.5", "key 'seed'"),
    ("seed_negative", "seed: -5", "key 'seed' = -5: expected an integer in [0, 2147483647]"),
    ("seed_1e14", "seed: 1e14", "key 'seed' = 100000000000000.0: expected an integer"),
    ("seed_int_1e14", "seed: 100000000000000", "key 'seed' = 100000000000000"),
    ("seed_bool", "seed: true", "key 'seed'"),
    ("mode_unknown", "mode: warp", "key 'mode' = 'warp'"),
    ("control_rate_not_ns", "control_rate_hz: 300", "key 'control_rate_hz' = 300"),
    ("control_rate_zero", "control_rate_hz: 0", "key 'control_rate_hz'"),
    ("physics_not_multiple", "physics_rate_hz: 1100", "key 'physics_rate_hz' = 1100"),
    ("physics_too_slow", "physics_rate_hz: 500", "key 'physics_rate_hz'"),
    ("sensor_delay_100", "sensor_delay_s: 100", "key 'sensor_delay_s' = 100.0: expected a number in [0, 10]"),
    ("sensor_delay_part_period", "sensor_delay_s: 0.001", "key 'sensor_delay_s' = 0.001"),
    ("sensor_delay_negative", "sensor_delay_s: -0.004", "key 'sensor_delay_s'"),
    ("sensor_delay_nan", "sensor_delay_s: .nan", "key 'sensor_delay_s' = nan: expected a finite number"),
    ("initial_state_short", "initial_state: [0, 0]", "key 'initial_state'"),
    ("initial_state_pitch_past_89_deg", f"initial_state: [0, 1.56, {ZEROS}]", "key 'initial_state': roll 0.0 rad, pitch 1.56 rad"),
    ("initial_state_inverted", f"initial_state: [3.2, 0, {ZEROS}]", "key 'initial_state'"),
    ("initial_state_text", f"initial_state: [a, 0, {ZEROS}]", "key 'initial_state'"),
    ("initial_state_nan", f"initial_state: [.nan, 0, {ZEROS}]", "key 'initial_state'"),
    ("initial_state_scalar", "initial_state: zeros", "key 'initial_state'"),
    # vehicle, noise, model
    ("vehicle_mass_zero", "vehicle: {mass: 0}", "key 'vehicle.mass' = 0"),
    ("vehicle_mass_text", "vehicle: {mass: x}", "key 'vehicle.mass'"),
    ("vehicle_unknown_field", "vehicle: {colour: red}", "key 'vehicle'"),
    ("vehicle_list", "vehicle: [1]", "key 'vehicle'"),
    ("vehicle_force_limit_negative", "vehicle: {max_rotor_force: -1}", "key 'vehicle.max_rotor_force'"),
    ("noise_roll_5", "noise: {roll: 5}", "key 'noise.roll' = 5.0: expected a number in [0, 1]"),
    ("envelope_unknown_key", "envelope: {max_altitude_m: 100}", "key 'envelope': unknown key(s) ['max_altitude_m']"),
    ("envelope_tilt_90", "envelope: {max_tilt_deg: 90}", "key 'envelope.max_tilt_deg' = 90.0: expected a number in [0, 89]"),
    ("envelope_speed_zero", "envelope: {max_speed_m_s: 0}", "key 'envelope.max_speed_m_s' = 0.0"),
    ("envelope_not_a_mapping", "envelope: 10", "key 'envelope' = 10: expected a mapping"),
    ("noise_negative", "noise: {yaw: -1}", "key 'noise.yaw' = -1"),
    ("noise_unknown_channel", "noise: {gps: 1}", "key 'noise'"),
    ("model_unknown_key", "model: {controller: x}", "key 'model'"),
    ("model_vehicle_mass", "model: {vehicle: {mass: -1}}", "key 'model.vehicle.mass' = -1"),
    ("model_noise_nan", "model: {noise: {roll: .nan}}", "key 'model.noise.roll'"),
    ("model_vehicle_the_gains_are_not_for", "model: {vehicle: {mass: 0.5}}", "key 'inner_design' = 'ch6_ilom_inner'"),
    # faults
    ("faults_text", "faults: text", "key 'faults'"),
    ("faults_mapping", "faults: {type: loss_of_motor}", "key 'faults'"),
    ("fault_unknown_type", "faults: [{type: loss_of_thrust, motor: 1}]", "key 'faults'[0]: unknown fault type"),
    ("fault_motor_9", "faults: [{type: loss_of_motor, motor: 9, intervals: [[1, 2]]}]", "key 'faults'[0]: LossOfMotor: motor 9"),
    ("fault_motor_float", "faults: [{type: loss_of_motor, motor: 3.0, intervals: [[1, 2]]}]", "key 'faults'[0]"),
    ("fault_no_schedule", "faults: [{type: loss_of_motor, motor: 3}]", "key 'faults'[0]: expected exactly one of 'intervals' or 'random'"),
    ("fault_two_schedules", "faults: [{type: loss_of_motor, motor: 3, intervals: [[1, 2]], random: {}}]", "key 'faults'[0]"),
    ("fault_end_before_start", "faults: [{type: loss_of_motor, motor: 3, intervals: [[2, 1]]}]", "key 'faults'[0]"),
    ("fault_interval_text", "faults: [{type: loss_of_motor, motor: 3, intervals: [[1, a]]}]", "key 'faults'[0].intervals[0][1] = 'a'"),
    ("fault_interval_triple", "faults: [{type: loss_of_motor, motor: 3, intervals: [[1, 2, 3]]}]", "key 'faults'[0].intervals[0]"),
    ("fault_intervals_overlap", "faults: [{type: loss_of_motor, motor: 3, intervals: [[1, 3], [2, 4]]}]", "key 'faults'[0]"),
    ("fault_negative_start", "faults: [{type: loss_of_motor, motor: 3, intervals: [[-1, 2]]}]", "key 'faults'[0]"),
    ("fault_unknown_entry_key", "faults: [{type: loss_of_motor, motor: 3, intervals: [[1, 2]], colour: red}]", "key 'faults'[0]: unknown key(s) ['colour']"),
    ("loc_without_force", "faults: [{type: loss_of_control, motor: 3, intervals: [[1, 2]]}]", "key 'faults'[0]: missing key 'force'"),
    ("loc_force_negative", "faults: [{type: loss_of_control, motor: 3, force: -1, intervals: [[1, 2]]}]", "key 'faults'[0]"),
    ("loc_force_bool", "faults: [{type: loss_of_control, motor: 3, force: true, intervals: [[1, 2]]}]", "key 'faults'[0].force = True"),
    ("loe_constant_above_1", "faults: [{type: loss_of_effectiveness, motor: 3, profile: {constant: 1.5}}]", "key 'faults'[0]"),
    ("loe_unknown_form", "faults: [{type: loss_of_effectiveness, motor: 3, profile: {cubic: 1}}]", "key 'faults'[0].profile: unknown form 'cubic'"),
    ("loe_points_unsorted", "faults: [{type: loss_of_effectiveness, motor: 3, profile: {points: [[5, 1], [1, 0.5]]}}]", "key 'faults'[0]"),
    (
        "loe_ramp_missing_key",
        "faults: [{type: loss_of_effectiveness, motor: 3, profile: {ramp: {t_start: 1, t_end: 2}}}]",
        "key 'faults'[0].profile.ramp: missing key 'k_start'",
    ),
    ("loe_steps_not_mapping", "faults: [{type: loss_of_effectiveness, motor: 3, profile: {steps: [1, 2]}}]", "key 'faults'[0].profile.steps"),
    (
        "loe_two_profiles_one_motor",
        "faults: [{type: loss_of_effectiveness, motor: 3, profile: {constant: 0.5}}, {type: loss_of_effectiveness, motor: 3, profile: {constant: 0.6}}]",
        "key 'faults': FaultSchedule: motor(s) [3]",
    ),
    (
        "overlap_lom_loc",
        f"faults: [{LOM3}, {{type: loss_of_control, motor: 3, force: 1, intervals: [[2, 4]]}}]",
        "key 'faults'[1]: loss_of_control of motor 3 overlaps entry [0] (loss_of_motor) on [2, 3) s",
    ),
    (
        "overlap_lom_lom",
        f"faults: [{LOM3}, {{type: loss_of_motor, motor: 3, intervals: [[0, 1.5]]}}]",
        "key 'faults'[1]: loss_of_motor of motor 3 overlaps entry [0]",
    ),
    (
        "overlap_loc_loc",
        "faults: [{type: loss_of_control, motor: 2, force: 1, intervals: [[5, .inf]]}, {type: loss_of_control, motor: 2, force: 2, intervals: [[9, 10]]}]",
        "key 'faults'[1]: loss_of_control of motor 2 overlaps entry [0]",
    ),
    (
        "overlap_random_and_intervals",
        "faults: [{type: loss_of_motor, motor: 3, random: {seed: 1, start: 0, end: 10, mean_on: 2, mean_off: 2, min_dwell: 1}}, "
        "{type: loss_of_control, motor: 3, force: 1, intervals: [[0, 10]]}]",
        "overlaps entry [0]",
    ),
    (
        "random_too_many_periods",
        "faults: [{type: loss_of_motor, motor: 3, random: {seed: 1, start: 0, end: 100000, mean_on: 0.001, mean_off: 0.001, min_dwell: 0.001}}]",
        "key 'faults'[0].random",
    ),
    (
        "random_seed_negative",
        "faults: [{type: loss_of_motor, motor: 3, random: {seed: -1, start: 0, end: 10, mean_on: 2, mean_off: 2, min_dwell: 1}}]",
        "key 'faults'[0].random.seed = -1",
    ),
    ("random_missing_key", "faults: [{type: loss_of_motor, motor: 3, random: {seed: 1, start: 0, end: 10}}]", "key 'faults'[0].random: missing key(s)"),
    # controller and gain designs
    ("controller_unknown", "controller: pid", "key 'controller' = 'pid'"),
    ("inner_design_relative_path", "inner_design: ../../../../../elsewhere/ch6_ilom_inner", "key 'inner_design' = '../../../../../elsewhere/ch6_ilom_inner'"),
    ("inner_design_absolute_path", "inner_design: /etc/passwd", "key 'inner_design' = '/etc/passwd': expected a gain-file name"),
    ("inner_design_missing", "inner_design: ch9_magic", "key 'inner_design' = 'ch9_magic': no gain file"),
    ("inner_design_number", "inner_design: 5", "key 'inner_design' = 5"),
    ("inner_design_chapter_6_for_min_switching", "controller: min_switching\ninner_design: ch6_iloc_inner", "key 'inner_design' = 'ch6_iloc_inner'"),
    ("inner_design_chapter_7_for_switched", "inner_design: ch7_switched_h2_min", "key 'inner_design' = 'ch7_switched_h2_min'"),
    ("fallback_chapter_6", "fallback_design: ch6_iloc_inner", "key 'fallback_design' = 'ch6_iloc_inner'"),
    ("fallback_path", "fallback_design: ../gains/ch7_switched_hinf_relaxed", "key 'fallback_design'"),
    ("switching_rule_unknown", "switching_rule: fastest", "key 'switching_rule' = 'fastest'"),
    ("reinitialise_text", "reinitialise: 'yes'", "key 'reinitialise'"),
    ("gains_dir_missing", "gains_dir: no_such_directory", "key 'gains_dir' = 'no_such_directory'"),
    ("gains_dir_number", "gains_dir: 5", "key 'gains_dir' = 5"),
    ("controller_options_unknown", "controller_options: {kp: 1}", "key 'controller_options': unknown option(s) ['kp']"),
    ("controller_options_list", "controller_options: [1]", "key 'controller_options'"),
    ("outer_design_path", "controller_options: {outer_design: ../ch6_outer_pi}", "key 'controller_options.outer_design' = '../ch6_outer_pi'"),
    ("outer_design_missing", "controller_options: {outer_design: ch6_outer_pd}", "key 'controller_options.outer_design' = 'ch6_outer_pd': no gain file"),
    ("probe_force_out_of_range", "controller_options: {lost_motor_probe_n: 5}", "key 'controller_options.lost_motor_probe_n' = 5: expected a number in [0, 2]"),
    ("rotor_lag_negative", "controller_options: {rotor_lag_compensation_s: -1}", "key 'controller_options.rotor_lag_compensation_s'"),
    ("detector_timeout_zero", "controller_options: {detector_timeout_samples: 0}", "key 'controller_options.detector_timeout_samples'"),
    ("yaw_filter_text", "controller_options: {yaw_rate_reference_time_constant_s: slow}", "key 'controller_options.yaw_rate_reference_time_constant_s'"),
    ("feedforward_with_inner_design", "controller: feedforward\ninner_design: ch6_ilom_inner", "the open-loop 'feedforward' controller takes none"),
    ("feedforward_with_detector", "controller: feedforward\ndetector: {threshold_n: 0.5}", "key 'detector'"),
    # reference
    ("reference_short_row", "reference: [[0, 1]]", "key 'reference'"),
    ("reference_nan", "reference: [[0, 0, 0, .nan]]", "key 'reference': row 0"),
    ("reference_unsorted", "reference: [[1, 0, 0, 0], [0, 0, 0, 1]]", "key 'reference': step times [1.0, 0.0] [s]: expected >= 0 and strictly increasing"),
    ("reference_repeated_time", "reference: [[0, 0, 0, 0], [0, 0, 0, 1]]", "key 'reference': step times"),
    ("reference_negative_time", "reference: [[-1, 0, 0, 0]]", "key 'reference'"),
    ("reference_empty", "reference: []", "key 'reference'"),
    ("reference_text", "reference: fast", "key 'reference'"),
    ("reference_bool", "reference: [[0, true, 0, 0]]", "key 'reference': row 0"),
    # detector
    # The detector's parameter table carries DetectorConfig's ranges: refused by the range check, which echoes the YAML value.
    ("detector_delay_negative", "detector: {decision_delay_s: -1}", "key 'detector.decision_delay_s' = -1: expected a number in [0, 10]"),
    ("detector_delay_text", "detector: {decision_delay_s: x}", "key 'detector.decision_delay_s' = 'x'"),
    ("detector_unknown_key", "detector: {sensitivity: 3}", "unknown key(s) ['detector.sensitivity']"),
    ("detector_threshold_zero", "detector: {threshold_n: 0}", "key 'detector.threshold_n'"),
    ("detector_threshold_inf", "detector: {threshold_n: .inf}", "key 'detector.threshold_n' = inf: expected a finite number"),
    # Inside clear_threshold_n's range (9.0 is now refused by the range), above the default threshold_n = 0.2.
    ("detector_hysteresis_inverted", "detector: {clear_threshold_n: 0.3}", "key 'detector.clear_threshold_n' = 0.3 must not exceed threshold_n"),
    ("detector_recovery_unknown", "detector: {recovery: guess}", "key 'detector.recovery' = 'guess'"),
    ("detector_max_faulty_5", "detector: {max_faulty_motors: 5}", "key 'detector.max_faulty_motors'"),
    ("detector_list", "detector: [1]", "key 'detector'"),
    ("detector_without_detector", "controller: healthy_only\ndetector: {threshold_n: 0.5}", "key 'detector': the 'healthy_only' controller reads no detector"),
    # other nodes
    ("node_modules_simulator", "node_modules: {quad_sim: my_sim}", "key 'node_modules': unknown node(s) ['quad_sim']"),
    ("node_modules_not_a_module_name", "node_modules: {quad_fdd: 'os; rm -rf'}", "key 'node_modules.quad_fdd'"),
    ("node_modules_missing_module", "node_modules: {quad_fdd: no_such_module_here}", "key 'node_modules.quad_fdd' = 'no_such_module_here'"),
    # numbers beyond what any parameter holds
    ("huge_integer_delay", f"sensor_delay_s: {BIG}", "key 'sensor_delay_s' = 100000...(401 digits)"),
    ("huge_integer_mass", f"vehicle: {{mass: {BIG}}}", "key 'vehicle.mass'"),
    ("huge_integer_reference", f"reference: [[0, {BIG}, 0, 0]]", "key 'reference[0][1]'"),
    ("huge_integer_motor", f"faults: [{{type: loss_of_motor, motor: {BIG}, intervals: [[1, 2]]}}]", "key 'faults[0].motor'"),
]

#: Scenario texts for the cases whose `name` itself is wrong.
_NAMES = {"bad_name": "name: Bad Name\n", "no_name": "seed: 1\n", "name_too_long": "name: " + "x" * 65 + "\n"}


def scenario_text(case: str, body: str | None) -> str:
    return _NAMES[case] if case in _NAMES else f"name: x\n{body}\n"


@pytest.mark.parametrize("case, body, key", SCENARIOS, ids=[c[0] for c in SCENARIOS])
def test_a_bad_scenario_is_refused_at_load_naming_the_file_and_the_key(refused, tmp_path, case, body, key):
    path = tmp_path / "scenario.yaml"
    path.write_text(scenario_text(case, body), encoding="utf-8")
    refused(["run", "--check", path, "--out", tmp_path / "run"], path, key)
    assert not (tmp_path / "run").exists()


def test_the_corpus_holds_the_issues_cases():
    """The cases users reported: each is a case above (so each is refused, see the test above)."""
    bodies = {body for _, body, _ in SCENARIOS}
    reported = [
        "noise: {roll: 5}",
        "sensor_delay_s: 100",
        "seed: 1e14",
        "detector: {decision_delay_s: -1}",
        "detector: {decision_delay_s: x}",
        "reference: [[0, 0, 0, .nan]]",
        f"initial_state: [0, 1.56, {ZEROS}]",
        "detector: {sensitivity: 3}",
        f"faults: [{LOM3}, {{type: loss_of_control, motor: 3, force: 1, intervals: [[2, 4]]}}]",
        "reference: [[1, 0, 0, 0], [0, 0, 0, 1]]",
        "inner_design: ../../../../../elsewhere/ch6_ilom_inner",
    ]
    assert not [r for r in reported if r not in bodies]
    assert len(SCENARIOS) >= 70


#: Files that are no scenario text: (id, how to make it at `path`, what the line says).
def _latin1(path):
    path.write_bytes("name: x\ndescription: caf\u00e9\n".encode("latin-1"))


def _utf16(path):
    path.write_bytes("name: x\n".encode("utf-16"))


def _binary(path):
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)))


def _huge(path):
    path.write_text("name: x\ndescription: '" + "x" * MAX_SCENARIO_BYTES + "'\n")


def _directory(path):
    path.mkdir()


def _fifo(path):
    os.mkfifo(path)  # reading it would block until a writer comes: it must be refused unread


def _empty(path):
    path.write_text("")


def _link_to_directory(path):
    path.symlink_to(path.parent)


FILES = [
    ("not_utf8", _latin1, "not a UTF-8 text file"),
    ("utf16", _utf16, "not a UTF-8 text file"),
    ("binary", _binary, "not a UTF-8 text file"),
    ("larger_than_1_MiB", _huge, f"larger than {MAX_SCENARIO_BYTES} bytes"),
    ("a_directory", _directory, "not a regular file (a directory)"),
    ("a_fifo", _fifo, "not a regular file (a device, pipe or socket)"),
    ("empty", _empty, "expected a mapping at the top level, got NoneType"),
    ("link_to_a_directory", _link_to_directory, "not a regular file (a directory)"),
    ("missing", lambda path: None, "cannot read scenario: No such file or directory"),
]


@pytest.mark.parametrize("case, make, says", FILES, ids=[c[0] for c in FILES])
def test_a_file_that_is_no_scenario_text_is_refused_in_one_line(refused, tmp_path, case, make, says):
    path = tmp_path / "scenario.yaml"
    make(path)
    refused(["run", "--check", path, "--out", tmp_path / "run"], path, says)
    assert not (tmp_path / "run").exists()


def test_a_shipped_name_that_does_not_exist_names_the_file_looked_for(refused):
    refused(["run", "--check", "no_such_scenario"], scenarios_dir() / "no_such_scenario.yaml", "cannot read scenario")


@pytest.mark.parametrize("path", sorted(scenarios_dir().glob("*.yaml")), ids=lambda p: p.stem)
def test_check_prints_the_resolved_configuration_of_a_valid_scenario_and_starts_nothing(quad, tmp_path, path):
    out = tmp_path / "run"
    outcome = quad("run", "--check", path, "--out", out)
    assert outcome.status == 0 and outcome.err == "", outcome.err
    assert not out.exists()
    first, _, text = outcome.out.partition("\n")
    assert first == f"# quad run --check: {path} is valid; nothing was started"
    resolved = yaml.safe_load(text)
    scenario = load_scenario(path)
    # Every node's parameters as the run writes them (params/<node>.yaml: the launched graph's), the recorder's included,
    # and among them every value the scenario gives its nodes.
    launched = {n.name: {"module": n.module, "ros__parameters": n.parameters} for n in graph(scenario, out / "bag", out)}
    assert resolved["nodes"] == yaml.safe_load(yaml.safe_dump(launched))
    for name, params in scenario.node_parameters(recording=True).items():
        given = resolved["nodes"][name]["ros__parameters"]
        assert {k: given[k] for k in params["ros__parameters"]} == params["ros__parameters"], name
    assert resolved["nodes"]["recorder"]["ros__parameters"]["output"] == str(out / "bag")
    # The gain files with their paths, the vehicles, the faults as they will act.
    assert {k: Path(v["path"]) for k, v in resolved["gain_files"].items()} == dict(scenario.gain_files)
    assert all(Path(v["path"]).is_file() and Path(v["path"]).stem == v["design"] for v in resolved["gain_files"].values())
    if scenario.controller != "feedforward":
        assert resolved["gain_files"]["inner_design"]["design"] == scenario.inner_design
    assert resolved["vehicle"]["simulated"] == scenario.sim.params.to_mapping()
    assert resolved["vehicle"]["design"] == scenario.model_vehicle.to_mapping()
    assert len(resolved["faults"]) == len(scenario.sim.faults.faults)
    assert resolved["scenario"]["controller"] == scenario.controller


def test_check_shows_where_simulated_and_design_vehicle_differ_and_the_drawn_fault_schedule(quad, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "name": "heavier",
                "controller": "min_switching",
                "inner_design": "ch7_switched_hinf_min",
                "vehicle": {"mass": 0.5},
                "faults": [
                    {"type": "loss_of_effectiveness", "motor": 3, "profile": {"constant": 0.8}},
                    # An on/off fault on top of a motor's effectiveness profile is no overlap (FaultSchedule.from_config).
                    {"type": "loss_of_motor", "motor": 3, "random": {"seed": 2, "start": 0, "end": 8, "mean_on": 1, "mean_off": 2, "min_dwell": 0.5}},
                    {"type": "loss_of_control", "motor": 1, "force": 1.0, "intervals": [[2, 3], [3, 4]]},  # touching, not overlapping
                ],
            }
        )
    )
    outcome = quad("run", "--check", path, "--out", tmp_path / "run")
    assert outcome.status == 0, outcome.err
    resolved = yaml.safe_load(outcome.out)
    assert resolved["vehicle"]["differs"] == ["mass"] and resolved["vehicle"]["simulated"]["mass"] == 0.5
    assert resolved["vehicle"]["design"]["mass"] == pytest.approx(0.468)
    drawn = FaultSchedule.from_config(yaml.safe_load(path.read_text())["faults"]).faults[1].schedule.intervals
    assert resolved["faults"][1]["intervals"] == [[iv.start, iv.end] for iv in drawn] and len(drawn) >= 2
    assert resolved["faults"][0] == {"motor": 3, "type": "loss_of_effectiveness", "effectiveness": [[0.0, 0.8]]}
    assert "fallback_design" not in resolved["gain_files"]


def test_overlap_is_refused_by_the_fault_parser_the_node_uses_too():
    lom = {"type": "loss_of_motor", "motor": 3, "intervals": [[1.0, 3.0]]}
    with pytest.raises(ParameterError, match=r"faults\[1\]: loss_of_motor of motor 3 overlaps entry \[0\]"):
        FaultSchedule.from_config([lom, {**lom, "intervals": [[2.5, 2.6]]}])
    FaultSchedule.from_config([lom, {**lom, "intervals": [[3.0, 4.0]]}, {**lom, "motor": 2}])  # touching, or another motor


# --- gain files: names resolved in gains_dir, tampered files refused naming the file and the key ---

ROLES = {"inner_design": "ch6_ilom_inner", "outer_design": "ch6_outer_pi", "fallback_design": "ch7_switched_hinf_relaxed"}


def _edit_number(path):
    text = path.read_text()
    at = re.compile(r"[0-9]\.[0-9]").search(text, text.index("discrete_controllers:")).start()  # a digit of the first gain
    path.write_text(text[:at] + ("1" if text[at] != "1" else "2") + text[at + 1 :])


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _drop_digest(path):
    path.write_text("".join(line for line in path.read_text().splitlines(keepends=True) if not line.startswith("digest:")))


def _not_utf8(path):
    path.write_bytes(b"\xff\xfe" + path.read_bytes())


def _replace_by_directory(path):
    path.unlink()
    path.mkdir()


def _link_outside(path):
    outside = path.parent.parent / "outside.yaml"
    outside.write_text("just: text\n")
    path.unlink()
    path.symlink_to(outside)


def _resealed(change):
    def tamper(path):
        document = gainfile.parse_yaml(path.read_text())
        change(document)
        path.write_text(gainfile.dump(gainfile.sealed(document)))

    return tamper


def _rename(document):
    document["name"] = "someone_else"


def _other_vehicle(document):
    document["model"]["vehicle"]["mass"] = 0.5


TAMPERINGS = [
    ("edited_number", _edit_number, "does not match the content"),
    ("truncated", _truncate, ""),
    ("digest_removed", _drop_digest, "missing key 'digest'"),
    ("not_utf8", _not_utf8, ""),
    ("empty", lambda path: path.write_text(""), ""),
    ("yaml_list", lambda path: path.write_text("- 1\n- 2\n"), "key 'format'"),
    ("binary", lambda path: path.write_bytes(bytes(range(256)) * 4), ""),
    ("a_directory", _replace_by_directory, "no gain file"),
    ("link_outside", _link_outside, "key 'format'"),
    ("resealed_other_name", _resealed(_rename), "differs from the file name"),
    ("resealed_other_vehicle", _resealed(_other_vehicle), "designed for other parameters"),
]


@pytest.fixture
def gains(tmp_path):
    """A gains directory beside a scenario, holding copies of the default flight's three designs."""
    directory = tmp_path / "gains"
    directory.mkdir()
    for name in ROLES.values():
        shutil.copyfile(GAINS_DIR / f"{name}.yaml", directory / f"{name}.yaml")
    return directory


@pytest.mark.parametrize("role", list(ROLES))
@pytest.mark.parametrize("case, tamper, says", TAMPERINGS, ids=[t[0] for t in TAMPERINGS])
def test_a_tampered_gain_file_is_refused_naming_the_scenario_the_key_and_the_gain_file(refused, gains, role, case, tamper, says):
    scenario = gains.parent / "scenario.yaml"
    scenario.write_text("name: x\ngains_dir: gains\n")  # relative to the scenario file
    assert load_scenario(scenario).gain_files[role] == (gains / f"{ROLES[role]}.yaml").resolve()  # the untouched copies fly
    gain_file = gains / f"{ROLES[role]}.yaml"
    tamper(gain_file)
    key = f"controller_options.{role}" if role == "outer_design" else role  # the scenario key that names the design
    refused(["run", "--check", scenario, "--out", gains.parent / "run"], scenario, f"key '{key}' = '{ROLES[role]}'", gain_file, says)


def test_a_swapped_pair_of_discrete_controllers_resealed_is_refused_by_the_semantic_check(refused, gains):
    def swap(document):
        discrete = document["discrete_controllers"]
        discrete["healthy"], discrete["faulty"] = discrete["faulty"], discrete["healthy"]

    _resealed(swap)(gains / "ch6_ilom_inner.yaml")
    scenario = gains.parent / "scenario.yaml"
    scenario.write_text("name: x\ngains_dir: gains\n")
    refused(["run", "--check", scenario], scenario, "key 'inner_design' = 'ch6_ilom_inner'", gains / "ch6_ilom_inner.yaml")


def test_a_fault_on_a_motor_without_gains_is_refused_in_one_line(refused, gains):
    # The gains directory holds the motor-3 files only (the fixture): a fault on motor 1 has no gain set to fly.
    scenario = gains.parent / "scenario.yaml"
    scenario.write_text("name: x\ngains_dir: gains\nfaults: [{type: loss_of_motor, motor: 1, intervals: [[1, 2]]}]\n")
    refused(
        ["run", "--check", scenario], scenario, "key 'faults': a fault on motor(s) [1], but inner design 'ch6_ilom_inner' has gain files for motor(s) [3] only"
    )
    scenario.write_text("name: x\ngains_dir: gains\nfaults: [{type: loss_of_motor, motor: 3, intervals: [[1, 2]]}]\n")
    assert load_scenario(scenario).gain_files["inner_design"] == (gains / "ch6_ilom_inner.yaml").resolve()
