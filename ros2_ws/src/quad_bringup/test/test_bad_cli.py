"""Bad command lines and bad bags: every ``quad`` command ends with status 2 and one line naming the file
(and the key or option) — argparse's usage errors with the usage, then that line — and never a traceback.

The bags are made here with ``rosbags`` (a short quadft flight of every contract topic, then copies
damaged in each way a bag gets damaged), so no ROS graph is flown; every command runs in this process
through :func:`quad_bringup.cli.main`.
"""

from __future__ import annotations

import random
import shutil
from pathlib import Path

import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer

from quad_bringup import cli
from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore, offered_qos
from quad_msgs_py.cdr import encode_clock, encode_decision, encode_joint_state, encode_odometry, encode_rotor_forces
from quad_msgs_py.conversions import motor_conditions_to_diagnostics

SAMPLES = 50
PERIOD_NS = 4_000_000
HOVER_N = 1.15
STRING = "std_msgs/msg/String"


def write_flight_bag(
    path: Path, *, samples: int = SAMPLES, foreign: tuple[str, ...] = (), also_foreign: tuple[str, ...] = (), storage: StoragePlugin = StoragePlugin.MCAP
) -> Path:
    """A short hover flight on every contract topic, motor 3 lost half way; `foreign` topics carry
    ``std_msgs/String`` instead of their contract type, `also_foreign` ones carry both."""
    store = jazzy_typestore()
    foreign_raw = bytes(store.serialize_cdr(store.types[STRING](data="not a quadft message"), STRING))
    with Writer(path, version=9, storage_plugin=storage) as writer:
        contract = {
            t.name: writer.add_connection(t.name, t.type_name, typestore=store, offered_qos_profiles=[offered_qos(t)])
            for t in topics.ALL_TOPICS
            if t.name not in foreign
        }
        strings = {name: writer.add_connection(name, STRING, typestore=store) for name in (*foreign, *also_foreign)}

        def put(topic: str, ns: int, raw: bytes) -> None:
            if topic in contract:
                writer.write(contract[topic], ns, raw)
            if topic in strings:
                writer.write(strings[topic], ns, foreign_raw)

        for k in range(samples):
            ns = (k + 1) * PERIOD_NS
            put(topics.CLOCK.name, ns, encode_clock(ns))
            put(topics.SENSORS.name, ns, encode_odometry([0.0] * 12, ns))
            put(topics.GROUND_TRUTH.name, ns, encode_odometry([0.0] * 12, ns))
            put(topics.ROTOR_FORCES.name, ns, encode_rotor_forces([HOVER_N] * 4, ns))
            put(topics.ROTOR_COMMANDS.name, ns, encode_rotor_forces([HOVER_N] * 4, ns))
            put(topics.CONTROL_STATE.name, ns, encode_joint_state(ns, topics.CONTROL_STATE_FIELDS, [0.0] * len(topics.CONTROL_STATE_FIELDS)))
            put(topics.FDD_DECISION.name, ns, encode_decision(ns, (3,) if k >= samples // 2 else (), [0.0] * 4))
            put(topics.FDD_RESIDUALS.name, ns, encode_joint_state(ns, ("rotor1", "rotor2", "rotor3", "rotor4"), effort=[0.0] * 4))
            if k in (0, samples // 2):
                conditions = [("healthy", 1.0, 0.0)] * 4
                if k:
                    conditions[2] = ("loss_of_effectiveness", 0.5, 0.0)
                put(topics.FAULT_STATE.name, ns, bytes(serialize_message(motor_conditions_to_diagnostics(conditions, ns))))
    return path


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> dict[str, Path]:
    """The bags every case starts from."""
    root = tmp_path_factory.mktemp("bags")
    contract = tuple(t.name for t in topics.ALL_TOPICS if t.name != topics.CLOCK.name)
    return {
        "good": write_flight_bag(root / "good"),
        "sqlite3": write_flight_bag(root / "sqlite3", storage=StoragePlugin.SQLITE3),
        "other_types": write_flight_bag(root / "other_types", foreign=contract),
        "fault_state_also_other_type": write_flight_bag(root / "fault_state_also_other_type", also_foreign=(topics.FAULT_STATE.name,)),
        "empty": write_flight_bag(root / "empty", samples=0),
    }


def test_the_bags_the_cases_start_from_are_usable(quad, bags, tmp_path):
    """The damage, not the bag, is what the cases below refuse."""
    for name in ("good", "sqlite3", "fault_state_also_other_type"):
        assert quad("report", bags[name], "--out", tmp_path / name).status == 0, name
    outcome = quad("plot", bags["fault_state_also_other_type"], "--out", tmp_path / "plots", "--figures", "fault")
    assert outcome.status == 0 and "Traceback" not in outcome.err, outcome.err  # the effectiveness panel reads the contract's messages only
    assert quad("replay", "--through", "fdd", bags["good"]).status in (0, 1)  # decisions compared (the made-up ones differ)


# --- damaged bags -------------------------------------------------------------------------------------


def _storage(bag: Path) -> Path:
    return next(bag.glob("*.mcap"), None) or next(bag.glob("*.db3"))


def _rewrite(bag: Path, change) -> None:
    path = _storage(bag)
    path.write_bytes(bytes(change(bytearray(path.read_bytes()))))


def _overwrite(data: bytearray, at: int, new: bytes) -> bytearray:
    data[at : at + len(new)] = new
    return data


def _sprinkle(data: bytearray) -> bytearray:
    for i in range(64, len(data), 997):
        data[i] = 0xFF
    return data


def _metadata(bag: Path, text: str | bytes) -> None:
    (bag / "metadata.yaml").write_bytes(text if isinstance(text, bytes) else text.encode())


def _swap_for_directory(path: Path) -> None:
    path.unlink()
    path.mkdir()


#: (id, damage done to a copy of the good bag, what every command's line says besides the bag).
DAMAGES = [
    ("truncated_half", lambda b: _rewrite(b, lambda d: d[: len(d) // 2]), "magic is invalid"),
    ("truncated_tail", lambda b: _rewrite(b, lambda d: d[:-100]), "magic is invalid"),
    ("truncated_to_the_header", lambda b: _rewrite(b, lambda d: d[:20]), "Truncated record"),
    ("zero_bytes", lambda b: _rewrite(b, lambda d: b""), "seems to be empty"),
    ("garbled_chunk", lambda b: _rewrite(b, lambda d: _overwrite(d, len(d) // 2, b"\xff" * 5000)), ""),
    ("garbled_magic", lambda b: _rewrite(b, lambda d: _overwrite(d, 0, b"NOTMCAP!")), "magic is invalid"),
    ("garbled_every_kilobyte", lambda b: _rewrite(b, _sprinkle), ""),
    ("random_bytes", lambda b: _rewrite(b, lambda d: random.Random(1).randbytes(len(d))), "magic is invalid"),
    ("metadata_not_yaml", lambda b: _metadata(b, "rosbag2_bagfile_information: [\n"), "metadata.yaml"),
    ("metadata_not_utf8", lambda b: _metadata(b, b"\xff\xfe\x00garbage\x80"), ""),
    ("metadata_empty", lambda b: _metadata(b, ""), "metadata"),
    ("metadata_a_list", lambda b: _metadata(b, "- 1\n- 2\n"), "metadata"),
    ("metadata_version_999", lambda b: _metadata(b, (b / "metadata.yaml").read_text().replace("version: 9", "version: 999")), "999"),
    (
        "metadata_storage_unknown",
        lambda b: _metadata(b, (b / "metadata.yaml").read_text().replace("storage_identifier: mcap", "storage_identifier: floppy")),
        "floppy",
    ),
    ("storage_file_missing", lambda b: _storage(b).unlink(), "missing"),
    ("metadata_missing", lambda b: (b / "metadata.yaml").unlink(), "metadata"),
    ("metadata_a_directory", lambda b: _swap_for_directory(b / "metadata.yaml"), "metadata.yaml"),
    ("storage_file_a_directory", lambda b: _swap_for_directory(_storage(b)), "Is a directory"),
]

#: The commands every bad bag is given to (the bag comes last).
BAG_COMMANDS = {
    "plot": ["plot", "--out", "{tmp}/plots"],
    "report": ["report", "--out", "{tmp}/report"],
    "replay_fdd": ["replay", "--through", "fdd"],
    "replay": ["replay", "--fast", "--isolated"],
}


def _command(name: str, tmp_path: Path) -> list[str]:
    return [a.format(tmp=tmp_path) for a in BAG_COMMANDS[name]]


# A plain replay publishes a garbled bag as far as it reads (the damage is found while publishing,
# after the first messages went out); the replay_fdd case reads the same bag through first.
DAMAGE_CASES = [(c, *rest) for c in BAG_COMMANDS for rest in DAMAGES if not (c == "replay" and rest[0].startswith("garbled"))]


@pytest.mark.parametrize("command, case, damage, says", DAMAGE_CASES, ids=[f"{c[1]}-{c[0]}" for c in DAMAGE_CASES])
def test_a_damaged_bag_is_refused_in_one_line_naming_it(refused, bags, tmp_path, command, case, damage, says):
    bag = tmp_path / "bag"
    shutil.copytree(bags["good"], bag)
    damage(bag)
    refused([*_command(command, tmp_path), bag], f"{bag}", says)
    assert not (tmp_path / "plots").exists() and not (tmp_path / "report").exists()


#: (id, which bag or path, {command: what its line says}); a command not listed accepts it (any ROS 2 bag replays).
BAD_BAGS = [
    (
        "contract_topics_of_other_types",
        "other_types",
        {
            "plot": "not a quadft flight",
            "report": "not a quadft flight",
            "replay_fdd": "holds std_msgs/msg/String, the contract says",
            "replay": "holds std_msgs/msg/String, the contract says",
        },
    ),
    (
        "no_messages",
        "empty",
        {"plot": "no messages on /quad/ground_truth/odom", "report": "no messages on", "replay_fdd": "holds no messages", "replay": "holds no messages"},
    ),
    ("another_systems_bag", "foreign_only", {"plot": "not a quadft flight", "report": "not a quadft flight", "replay_fdd": "no /quad/sensors/odom"}),
    ("missing_path", "missing", {"plot": "", "report": "", "replay_fdd": "no such bag", "replay": "no such bag"}),
    (
        "a_regular_file",
        "file",
        {
            "plot": "cannot read as a rosbag2 bag",
            "report": "cannot read as a rosbag2 bag",
            "replay_fdd": "cannot read as a rosbag2 bag",
            "replay": "cannot read as a rosbag2 bag",
        },
    ),
    ("an_empty_directory", "empty_dir", {"plot": "", "report": "", "replay_fdd": "not a rosbag2 bag", "replay": "not a rosbag2 bag"}),
    ("the_metadata_file_itself", "metadata_file", {"plot": "", "report": "", "replay_fdd": "", "replay": ""}),
]


def _bad_bag(kind: str, bags: dict[str, Path], tmp_path: Path) -> Path:
    if kind == "foreign_only":
        return _foreign_only(tmp_path)
    if kind == "missing":
        return tmp_path / "no_such_bag"
    if kind == "file":
        (tmp_path / "notes.txt").write_text("not a bag\n")
        return tmp_path / "notes.txt"
    if kind == "empty_dir":
        (tmp_path / "empty_dir").mkdir()
        return tmp_path / "empty_dir"
    if kind == "metadata_file":
        return bags["good"] / "metadata.yaml"
    return bags[kind]


def _foreign_only(tmp_path: Path) -> Path:
    """A bag of another system: one /chatter String topic."""
    store = jazzy_typestore()
    path = tmp_path / "chatter"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection("/chatter", STRING, typestore=store)
        for stamp in (1_000_000_000, 2_000_000_000):
            writer.write(connection, stamp, bytes(store.serialize_cdr(store.types[STRING](data="hello"), STRING)))
    return path


BAD_BAG_CASES = [(command, case, kind, says[command]) for case, kind, says in BAD_BAGS for command in BAG_COMMANDS if command in says]


@pytest.mark.parametrize("command, case, kind, says", BAD_BAG_CASES, ids=[f"{c[1]}-{c[0]}" for c in BAD_BAG_CASES])
def test_a_bag_that_is_no_quadft_flight_is_refused_in_one_line_naming_it(refused, bags, tmp_path, command, case, kind, says):
    bag = _bad_bag(kind, bags, tmp_path)
    refused([*_command(command, tmp_path), bag], f"{bag}", says)


# --- quad recover --------------------------------------------------------------------------------------


def _garbled_qos(bag: Path) -> None:
    """A NUL inside a channel's recorded QoS profile: the MCAP still opens, the recovered metadata cannot."""
    _rewrite(bag, lambda d: _overwrite(d, d.index(b"reliability"), b"\x00"))


RECOVER = [
    ("missing_path", lambda tmp: tmp / "no_such_bag", "no MCAP or sqlite3 bag found"),
    ("a_regular_file", lambda tmp: (tmp / "f.txt").write_text("x") and tmp / "f.txt", "no MCAP or sqlite3 bag found"),
    ("an_empty_directory", lambda tmp: (tmp / "d").mkdir() or tmp / "d", "no MCAP or sqlite3 bag found"),
]
RECOVER_DAMAGES = [
    ("metadata_not_utf8", lambda b: _metadata(b, b"\xff\xfe\x00garbage\x80"), "metadata.yaml"),
    ("storage_file_a_directory", lambda b: _swap_for_directory(_storage(b)), "Is a directory"),
    ("garbled_qos_profile", _garbled_qos, "cannot recover: unacceptable character"),
]


@pytest.mark.parametrize("case, make, says", RECOVER, ids=[r[0] for r in RECOVER])
def test_recover_refuses_what_is_no_bag_in_one_line(refused, tmp_path, case, make, says):
    path = make(tmp_path)
    refused(["recover", path], f"{path}", says)


@pytest.mark.parametrize("case, damage, says", RECOVER_DAMAGES, ids=[r[0] for r in RECOVER_DAMAGES])
def test_recover_refuses_a_damaged_bag_in_one_line(refused, bags, tmp_path, case, damage, says):
    bag = tmp_path / "bag"
    shutil.copytree(bags["good"], bag)
    damage(bag)
    refused(["recover", bag], f"{bag}", says)


# --- bad command lines ----------------------------------------------------------------------------------


@pytest.fixture
def places(bags, tmp_path) -> dict[str, Path]:
    """Paths the command lines below name: a plain file, a non-empty directory, a good bag, a scenario."""
    (tmp_path / "file.txt").write_text("x\n")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "something").write_text("x\n")
    (tmp_path / "s.yaml").write_text("name: x\n")
    (tmp_path / "latin1.yaml").write_bytes("quad_fdd: {ros__parameters: {detector.threshold_n: 0.5}} # caf\u00e9\n".encode("latin-1"))
    (tmp_path / "params_list.yaml").write_text("- 1\n")
    (tmp_path / "params_unknown.yaml").write_text("quad_fdd: {ros__parameters: {detector.sensitivity: 3}}\n")
    (tmp_path / "params_type.yaml").write_text("quad_fdd: {ros__parameters: {detector.threshold_n: high}}\n")
    (tmp_path / "params_bad_yaml.yaml").write_text("quad_fdd: [\n")
    return {
        "file": tmp_path / "file.txt",
        "full": tmp_path / "full",
        "bag": bags["good"],
        "scenario": tmp_path / "s.yaml",
        "tmp": tmp_path,
        "latin1": tmp_path / "latin1.yaml",
        "params_list": tmp_path / "params_list.yaml",
        "params_unknown": tmp_path / "params_unknown.yaml",
        "params_type": tmp_path / "params_type.yaml",
        "params_bad_yaml": tmp_path / "params_bad_yaml.yaml",
    }


#: (id, argv with {place} fields, what the line names, usage block first).
COMMAND_LINES = [
    ("quad_no_command", [], ["the following arguments are required: COMMAND"], True),
    ("quad_unknown_command", ["fly"], ["invalid choice: 'fly'"], True),
    ("run_timeout_text", ["run", "--check", "{scenario}", "--timeout", "soon"], ["--timeout", "'soon'"], True),
    ("run_timeout_negative", ["run", "--check", "{scenario}", "--timeout", "-1"], ["--timeout"], True),
    ("run_timeout_nan", ["run", "--check", "{scenario}", "--timeout", "nan"], ["--timeout"], True),
    (
        "run_sqlite3_compressed",
        ["run", "--check", "{scenario}", "--storage", "sqlite3", "--compression", "zstd"],
        ["--compression", "sqlite3 bags are not compressed"],
        True,
    ),
    ("run_unknown_option", ["run", "--fast", "{scenario}"], ["unrecognized arguments: --fast"], True),
    ("run_two_scenarios", ["run", "{scenario}", "{scenario}"], ["unrecognized arguments"], True),
    ("run_in_process_and_pin", ["run", "--in-process", "--pin", "{scenario}"], ["--pin", "--in-process"], True),
    ("run_unknown_storage", ["run", "--storage", "floppy", "{scenario}"], ["--storage", "'floppy'"], True),
    ("run_unknown_executor", ["run", "--executor", "fast", "{scenario}"], ["--executor"], True),
    ("run_out_is_a_file", ["run", "{scenario}", "--out", "{file}"], ["--out {file}: exists and is not a directory"], False),
    ("run_out_under_a_file", ["run", "{scenario}", "--out", "{file}/run"], ["--out {file}/run: cannot be created: {file} is not a directory"], False),
    ("run_out_not_empty", ["run", "{scenario}", "--out", "{full}"], ["--out {full}: exists and is not empty"], False),
    ("run_check_out_is_a_file", ["run", "--check", "{scenario}", "--out", "{file}"], ["--out {file}"], False),
    ("run_scenario_is_a_directory", ["run", "--check", "{full}"], ["{full}: cannot read scenario: not a regular file (a directory)"], False),
    ("replay_no_bag", ["replay"], ["the following arguments are required: bag"], True),
    ("replay_rate_text", ["replay", "--rate", "fast", "{bag}"], ["--rate", "'fast'"], True),
    ("replay_rate_negative", ["replay", "--rate", "-1", "{bag}"], ["--rate -1"], True),
    ("replay_rate_inf", ["replay", "--rate", "inf", "{bag}"], ["--rate inf"], True),
    ("replay_wait_timeout_nan", ["replay", "--wait-timeout", "nan", "{bag}"], ["--wait-timeout"], True),
    ("replay_wait_subscribers_negative", ["replay", "--wait-subscribers", "-1", "{bag}"], ["--wait-subscribers"], True),
    ("replay_rate_and_fast", ["replay", "--rate", "2", "--fast", "{bag}"], ["--fast", "--rate"], True),
    ("replay_through_unknown", ["replay", "--through", "fdd-nodes", "{bag}"], ["--through", "'fdd-nodes'"], True),
    ("replay_through_with_topics", ["replay", "{bag}", "--through", "fdd", "--topics", "/clock"], ["--topics and --remap do not apply"], True),
    ("replay_params_without_through", ["replay", "--params", "{file}", "{bag}"], ["--params and --set configure the detector"], True),
    ("replay_fdd_isolated", ["replay", "--through", "fdd", "--isolated", "{bag}"], ["--isolated and --wait-subscribers do not apply"], True),
    ("replay_remap_malformed", ["replay", "--fast", "--remap", "/a=/b", "{bag}"], ["remap '/a=/b': expected FROM:=TO"], False),
    ("replay_remap_unknown_topic", ["replay", "--fast", "--remap", "/nope:=/x", "{bag}"], ["{bag}: topic(s) ['/nope'] are not in the bag"], False),
    (
        "replay_remap_to_an_invalid_name",
        ["replay", "--fast", "--isolated", "--remap", "/quad/sensors/odom:=bad name", "{bag}"],
        ["{bag}: cannot publish topic /quad/sensors/odom as 'bad name'"],
        False,
    ),
    ("replay_remap_onto_another_type", ["replay", "--fast", "--remap", "/quad/sensors/odom:=/clock", "{bag}"], ["{bag}: remapping publishes"], False),
    ("replay_unknown_topic", ["replay", "{bag}", "--fast", "--topics", "/nope"], ["{bag}: topic(s) ['/nope']"], False),
    ("fdd_params_missing", ["replay", "--through", "fdd", "--params", "{tmp}/nope.yaml", "{bag}"], ["{tmp}/nope.yaml: cannot read the parameter file"], False),
    ("fdd_params_directory", ["replay", "--through", "fdd", "--params", "{full}", "{bag}"], ["{full}: cannot read the parameter file"], False),
    ("fdd_params_not_utf8", ["replay", "--through", "fdd", "--params", "{latin1}", "{bag}"], ["{latin1}: not a YAML parameter file"], False),
    ("fdd_params_bad_yaml", ["replay", "--through", "fdd", "--params", "{params_bad_yaml}", "{bag}"], ["{params_bad_yaml}: not a YAML parameter file"], False),
    ("fdd_params_a_list", ["replay", "--through", "fdd", "--params", "{params_list}", "{bag}"], ["{params_list}: expected 'quad_fdd: ros__parameters"], False),
    ("fdd_params_unknown_name", ["replay", "--through", "fdd", "--params", "{params_unknown}", "{bag}"], ["{params_unknown}", "'detector.sensitivity'"], False),
    ("fdd_params_wrong_type", ["replay", "--through", "fdd", "--params", "{params_type}", "{bag}"], ["{params_type}", "detector.threshold_n = 'high'"], False),
    ("fdd_set_malformed", ["replay", "--through", "fdd", "--set", "threshold", "{bag}"], ["--set 'threshold': expected NAME=VALUE"], False),
    ("fdd_set_unknown", ["replay", "--through", "fdd", "--set", "detector.nope=1", "{bag}"], ["--set detector.nope=1", "'detector.nope'"], False),
    ("fdd_set_wrong_type", ["replay", "--through", "fdd", "--set", "detector.threshold_n=abc", "{bag}"], ["detector.threshold_n = 'abc'"], False),
    (
        "fdd_set_refused_by_the_detector",
        ["replay", "--through", "fdd", "--set", "detector.decision_delay_s=-1", "{bag}"],
        ["'detector.decision_delay_s' = -1.0: expected a number in [0, 10]"],
        False,
    ),
    ("fdd_set_not_finite", ["replay", "--through", "fdd", "--set", "detector.threshold_n=.inf", "{bag}"], ["'detector.threshold_n' = inf"], False),
    ("plot_no_bag", ["plot"], ["the following arguments are required: BAG"], True),
    ("plot_label_count", ["plot", "{bag}", "--labels", "a", "b"], ["--labels: 2 names for 1 bags"], True),
    ("plot_unknown_figure", ["plot", "{bag}", "--figures", "speed"], ["--figures", "unknown figure(s) ['speed']"], True),
    ("plot_motor_7", ["plot", "{bag}", "--motor", "7"], ["--motor"], True),
    ("plot_yaw_reference_unknown", ["plot", "{bag}", "--yaw-reference", "heading"], ["--yaw-reference"], True),
    ("plot_out_is_a_file", ["plot", "{bag}", "--out", "{file}"], ["--out {file}: exists and is not a directory"], False),
    ("plot_out_under_a_file", ["plot", "{bag}", "--out", "{file}/plots"], ["--out {file}/plots: cannot be created"], False),
    ("report_no_bag", ["report"], ["the following arguments are required: BAG"], True),
    ("report_label_count", ["report", "{bag}", "--labels", "a", "b"], ["2 labels for 1 bags"], False),
    ("report_band_negative", ["report", "{bag}", "--band", "-1"], ["--band -1"], False),
    ("report_band_nan", ["report", "{bag}", "--band", "nan"], ["--band nan"], False),
    ("report_hold_text", ["report", "{bag}", "--hold", "long"], ["--hold", "'long'"], True),
    ("report_out_is_a_file", ["report", "{bag}", "--out", "{file}"], ["--out {file}: exists and is not a directory"], False),
    ("report_out_under_a_file", ["report", "{bag}", "--out", "{file}/r"], ["--out {file}/r: cannot be created"], False),
    ("recover_no_bag", ["recover"], ["the following arguments are required: bag"], True),
    ("recover_unknown_option", ["recover", "--fast", "{bag}"], ["unrecognized arguments: --fast"], True),
    ("synth_unknown_option", ["synth", "--fast"], ["unrecognized arguments: --fast"], True),
    ("synth_unknown_design", ["synth", "--only", "ch9_magic"], ["unknown design(s) ['ch9_magic']"], False),
]


@pytest.mark.parametrize("case, argv, names, usage", COMMAND_LINES, ids=[c[0] for c in COMMAND_LINES])
def test_a_bad_command_line_is_refused_in_one_line(refused, places, case, argv, names, usage):
    argv = [a.format(**places) for a in argv]
    refused(argv, *[n.format(**places) for n in names], usage=usage)
    assert not (places["tmp"] / "plots").exists()


def test_help_is_no_error(quad):
    for command in ("run", "replay", "plot", "report", "recover"):
        outcome = quad(command, "--help")
        assert outcome.status == 0 and outcome.out.startswith("usage: ") and outcome.err == "", command


def test_an_unexpected_exception_is_one_line_with_its_own_status(quad, monkeypatch):
    """A bug (not bad input) ends a command with EXIT_INTERNAL and one line; QUADFT_TRACEBACK=1 shows the traceback."""
    from quad_bringup import plot

    def broken(argv):
        raise KeyError("a bug")

    monkeypatch.setattr(plot, "main", broken)
    outcome = quad("plot", "x")
    assert outcome.status == cli.EXIT_INTERNAL and "Traceback" not in outcome.err
    assert outcome.err.strip() == f"quad plot: internal error: KeyError: 'a bug' (a bug, please report it; {cli.TRACEBACK_ENV}=1 shows the traceback)"
    monkeypatch.setenv(cli.TRACEBACK_ENV, "1")
    with pytest.raises(KeyError):
        cli.main(["plot", "x"])


#: Bad input ``quad synth`` (quad_control.synthesis.cli) lets escape as an internal error; see the bad-input report.
SYNTH_ESCAPES = [
    ("synth_out_is_a_file", ["synth", "--out", "{file}", "--only", "ch6_outer_pi"], ["{file}"]),
    ("synth_vehicle_not_utf8", ["synth", "--vehicle", "{latin1}", "--out", "{tmp}/gains", "--only", "ch6_outer_pi"], ["{latin1}"]),
]


@pytest.mark.parametrize("case, argv, names", SYNTH_ESCAPES, ids=[c[0] for c in SYNTH_ESCAPES])
def test_synth_refuses_an_unusable_path_in_one_line(refused, places, case, argv, names):
    refused([a.format(**places) for a in argv], *[n.format(**places) for n in names])


#: A run directory's ``params/quad_control.yaml`` that ``quad report`` cannot use to audit the switching:
#: (id, file content, what the line names besides the bag). A design is a name, never a path, here too.
RUN_PARAMETERS = [
    ("design_path", "quad_control: {ros__parameters: {inner_design: ../../../../etc/ch6_ilom_inner}}\n", "'inner_design' = '../../../../etc/ch6_ilom_inner'"),
    ("design_missing", "quad_control: {ros__parameters: {inner_design: ch9_magic}}\n", "'inner_design' = 'ch9_magic': no gain file"),
    ("design_number", "quad_control: {ros__parameters: {inner_design: 5}}\n", "inner_design = 5"),
    ("gains_dir_number", "quad_control: {ros__parameters: {inner_design: ch6_ilom_inner, gains_dir: 5}}\n", "gains_dir = 5"),
    (
        "gains_dir_elsewhere",
        "quad_control: {ros__parameters: {inner_design: ch6_ilom_inner, gains_dir: /nonexistent}}\n",
        "no gain file /nonexistent/ch6_ilom_inner.yaml",
    ),
    ("not_a_parameter_file", "- 1\n", "params/quad_control.yaml: not a quad_control parameter file"),
    ("not_utf8", b"quad_control: \xff\n", "params/quad_control.yaml: not a quad_control parameter file"),
]


@pytest.mark.parametrize("case, content, says", RUN_PARAMETERS, ids=[c[0] for c in RUN_PARAMETERS])
def test_report_refuses_a_run_whose_controller_parameters_it_cannot_use(refused, bags, tmp_path, case, content, says):
    run = tmp_path / "run"
    shutil.copytree(bags["good"], run / "bag")
    (run / "params").mkdir()
    (run / "params" / "quad_control.yaml").write_bytes(content if isinstance(content, bytes) else content.encode())
    refused(["report", run, "--out", tmp_path / "report"], run / "bag", says)
    assert not (tmp_path / "report").exists()
