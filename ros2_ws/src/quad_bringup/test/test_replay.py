"""quad replay: a recorded flight republished over ROS, and the detector re-run on it.

One short switched flight with a lost motor is flown once (multi-process, through
the launcher) and shared by every test of the module.
"""

import shutil
import time
from collections import defaultdict
from pathlib import Path

import pytest
import yaml
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Writer

from quad_bringup import replay
from quad_bringup.bag_replay import BagReplayError, ReplayBag, parse_remap, wall_offset_s
from quad_bringup.fdd_rerun import FddRerunError, load_parameter_file, rerun_fdd, resolve_parameters
from quad_bringup.recorder import BagRecorder
from quad_bringup.replay import Replayer, message_class, replay_through_fdd_node
from quad_bringup.run import main as quad_run
from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore
from quad_msgs_py.cdr import encode_clock
from quad_msgs_py.testing import isolated_graph
from quad_msgs_py.views import views_of

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

SCENARIO = {
    "name": "replay_fixture",
    "controller": "switched",
    "duration_s": 3.0,
    "seed": 4,
    "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[1.0, 2.0]]}],
    "detector": {"persistence_s": 0.03},  # not the default: a re-run must read the run's parameters
}
SAMPLES = 751  # 3 s at 250 Hz, both ends included


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A flown run directory (bag/, params/, ...)."""
    root = tmp_path_factory.mktemp("replay")
    scenario = root / "scenario.yaml"
    scenario.write_text(yaml.safe_dump(SCENARIO))
    assert quad_run([str(scenario), "--out", str(root / "run")]) == 0
    return root / "run"


@pytest.fixture(scope="module")
def bag(run_dir):
    return run_dir / "bag"


def bag_messages(path):
    """{topic: [(stamp, raw)]} read with a bare rosbags loop (the reference)."""
    out = defaultdict(list)
    with AnyReader([Path(path)], default_typestore=jazzy_typestore()) as reader:
        for connection, stamp, raw in reader.messages():
            out[connection.topic].append((stamp, bytes(raw)))
    return dict(out)


class RawCollector(Node):
    """Subscribes (raw) to every topic a replay publishes; optionally writes them to a bag."""

    def __init__(self, context, bag: ReplayBag, recorder=None):
        super().__init__("collector", context=context)
        self.received = defaultdict(list)
        self.count = 0
        self._recorder = recorder
        for t in bag.topics:
            self.create_subscription(
                message_class(t.row.type_name, bag), t.row.name, lambda raw, n=t.row.name: self._take(n, raw), topics.rclpy_qos(t.row), raw=True
            )

    def _take(self, topic, raw):
        self.received[topic].append(bytes(raw))
        self.count += 1
        if self._recorder is not None and topic in self._recorder.counts:  # the contract's topics (not /rosout)
            self._recorder.write(topic, raw)


def replay_into(bag: ReplayBag, rate=0.0, recorder=None, extra=None):
    """Replay `bag` into a RawCollector (and `extra(context)` nodes) on an isolated graph."""
    with isolated_graph() as graph:
        collector = RawCollector(graph.context, bag, recorder)
        others = extra(graph.context) if extra else []
        replayer = Replayer(bag, rate, context=graph.context)
        graph.add(collector, replayer.node, *others)
        replayer.wait_for_subscribers(graph.executor, 1, 30.0)
        result = replayer.run(graph.executor, throttle=lambda: replayer.sent.total() - collector.count < 500)
        graph.spin_until(lambda: collector.count == replayer.sent.total(), timeout_s=10)
        return collector, result, others


VIEWS = {t.name for t in topics.VIEW_TOPICS}


def without_views(messages):
    """A bag's {topic: [(stamp, raw)]} without the views (derived by the recorder, never replayed)."""
    return {t: m for t, m in messages.items() if t not in VIEWS}


def test_the_bag_holds_every_view_of_its_sources_and_a_replay_none(bag):
    # The recorder writes each source message's views at its stamp (quad_msgs_py.views); a
    # replay publishes the graph's streams only, from which a recorder derives them again.
    everything = bag_messages(bag)
    assert VIEWS <= set(everything)
    for view in topics.VIEW_TOPICS:
        expected = [
            (stamp, data) for source_stamp, raw in everything[view.derived_from] for name, stamp, data in views_of(view.derived_from, raw) if name == view.name
        ]
        assert everything[view.name] == expected and len(expected) == len(everything[view.derived_from]), view.name
    assert not VIEWS & {t.source for t in ReplayBag(bag).topics}
    with pytest.raises(BagReplayError, match=r"\['/tf'\] are views, not replayed: replay \['/quad/ground_truth/odom'\]"):
        ReplayBag(bag, [topics.TF.name])


def test_replay_core_yields_the_bag_in_bag_time_order_every_time(bag):
    reference = without_views(bag_messages(bag))
    replayed = ReplayBag(bag)
    first, second = list(replayed.messages()), list(replayed.messages())
    assert first == second
    stamps = [m.stamp_ns for m in first]
    assert stamps == sorted(stamps) and stamps[0] == replayed.start_ns == 0 and stamps[-1] == replayed.end_ns == 3_000_000_000
    by_topic = defaultdict(list)
    for m in first:
        by_topic[m.topic].append((m.stamp_ns, m.raw))
    assert dict(by_topic) == reference
    assert len(reference[topics.SENSORS.name]) == SAMPLES


def test_selection_and_remapping_keep_the_contract_qos_and_always_the_clock(bag):
    replayed = ReplayBag(bag, [topics.SENSORS.name, topics.FAULT_STATE.name], {topics.SENSORS.name: "/replay/odom"})
    rows = {t.source: t.row for t in replayed.topics}
    assert set(rows) == {topics.CLOCK.name, topics.SENSORS.name, topics.FAULT_STATE.name}
    assert rows[topics.SENSORS.name].name == "/replay/odom" and rows[topics.SENSORS.name].qos == topics.SENSORS.qos
    assert rows[topics.FAULT_STATE.name].qos == topics.FAULT_STATE.qos  # transient local, as the contract says
    assert {m.topic for m in replayed.messages()} == {topics.CLOCK.name, "/replay/odom", topics.FAULT_STATE.name}
    with pytest.raises(BagReplayError, match=r"\['/nope'\] are not in the bag"):
        ReplayBag(bag, ["/nope"])
    with pytest.raises(BagReplayError, match="two topic names"):
        parse_remap("/a:=")
    with pytest.raises(BagReplayError, match="on one topic /x"):
        ReplayBag(bag, remap={topics.SENSORS.name: "/x", topics.ROTOR_COMMANDS.name: "/x"})


def test_rate_factor_schedules_wall_time():
    assert wall_offset_s(3_000_000_000, 1_000_000_000, 1.0) == 2.0
    assert wall_offset_s(3_000_000_000, 1_000_000_000, 4.0) == 0.5
    assert wall_offset_s(3_000_000_000, 1_000_000_000, 0.0) == 0.0


def test_two_replays_record_the_same_bag_as_the_source(bag, tmp_path):
    # Determinism over ROS: each replay is re-recorded by the recorder core into a new
    # bag; per contract topic, both copies hold the source's messages, byte for byte, in order.
    everything = without_views(bag_messages(bag))
    reference = {t: m for t, m in everything.items() if t != "/rosout"}
    copies = []
    for name in ("first", "second"):
        recorder = BagRecorder(tmp_path / name)
        try:
            collector, result, _ = replay_into(ReplayBag(bag), recorder=recorder)
        finally:
            recorder.close()
        assert result.messages == sum(len(v) for v in everything.values())
        copies.append(bag_messages(tmp_path / name))
    assert copies[0] == copies[1] == reference


def test_paced_replay_drives_a_sim_time_subscriber(bag):
    def sim_time_node(context):
        return [Node("follower", context=context, parameter_overrides=[Parameter("use_sim_time", value=True)])]

    selected = ReplayBag(bag, [topics.SENSORS.name], {topics.SENSORS.name: "/replay/odom"})
    start = time.monotonic()
    collector, result, (follower,) = replay_into(selected, rate=10.0, extra=sim_time_node)
    assert time.monotonic() - start >= 0.3 - 0.01 and result.wall_s >= 0.3 - 0.01  # 3 s of bag at 10x
    # Paced, never faster than asked; a loaded machine may only make it slower (measured 7-10x
    # beside other test runs), and 1x pacing or no pacing at all would fail either bound.
    assert 2.0 < result.real_time_factor <= 10.0 * 1.05
    clock = [raw for _, raw in bag_messages(bag)[topics.CLOCK.name]]
    assert len(collector.received["/replay/odom"]) == SAMPLES and collector.received[topics.CLOCK.name] == clock
    assert follower.get_clock().now().nanoseconds == 3_000_000_000  # the last replayed /clock


def test_quad_replay_command_publishes_and_reports(bag, capfd):
    expected = SAMPLES + len(bag_messages(bag)[topics.CLOCK.name])
    assert replay.main([str(bag), "--isolated", "--fast", "--topics", topics.SENSORS.name]) == 0
    out = capfd.readouterr().out
    assert f"{expected} messages on 2 topics, 3.000 s of bag time, as fast as possible" in out
    assert f"published {expected} messages in" in out and "bag s per wall s" in out
    # Nobody listens: waiting for a subscriber fails the replay, naming the topics.
    assert replay.main([str(bag), "--isolated", "--wait-subscribers", "1", "--wait-timeout", "0.2"]) == 1
    assert "FAILED: fewer than 1 subscriber(s) on ['/clock', " in capfd.readouterr().err


def test_quad_replay_shows_a_bag_time_bar_on_request_only(bag, capfd):
    args = [str(bag), "--isolated", "--fast", "--topics", topics.SENSORS.name]
    assert replay.main([*args, "--progress"]) == 0
    err = capfd.readouterr().err
    assert "quad replay: 100%" in err and "3.00/3 bag s" in err, err  # tqdm's bar reached the bag's last stamp
    # Without --progress the bar is on only when stderr is a terminal (here a capture); --no-progress forces it off.
    for flags in ([], ["--no-progress"]):
        assert replay.main([*args, *flags]) == 0
        assert "bag s [" not in capfd.readouterr().err
    assert replay.main([str(bag), "--through", "fdd", "--progress"]) == 2  # the bar follows a plain replay only
    assert "--progress: the bar follows a plain replay" in capfd.readouterr().err


def test_sigterm_stops_a_replay_cleanly(bag):
    # rclpy installs no signal handler for a non-default context: without quad replay's
    # own, SIGTERM ended the process on the spot (status 143, nothing cleaned up).
    import signal
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "quad_bringup.cli", "replay", str(bag), "--rate", "0.05", "--isolated"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert "messages on" in proc.stdout.readline() + proc.stdout.readline()  # started publishing
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == replay.EXIT_INTERRUPTED and "interrupted" in err


def test_detector_rerun_reproduces_the_recorded_decisions(bag, run_dir, tmp_path):
    parameters = resolve_parameters(bag)
    assert parameters.source == str(run_dir / "params" / "quad_fdd.yaml")
    assert parameters.values["detector.persistence_s"] == 0.03
    comparison = rerun_fdd(bag, parameters)
    assert comparison.same and comparison.identical == comparison.compared == comparison.recorded == SAMPLES
    assert comparison.max_residual_difference_n == 0.0 and comparison.rejected == 0
    ((onset, clear),) = comparison.recorded_episodes[2]
    assert 1.0 < onset < 1.1 and 2.0 < clear < 2.5
    assert comparison.rerun_episodes == comparison.recorded_episodes
    assert comparison.recorded_episodes[0] == comparison.recorded_episodes[1] == comparison.recorded_episodes[3] == ()
    # The same bag without its run directory: the node's defaults, which the run did not use.
    alone = tmp_path / "bag"
    shutil.copytree(bag, alone)
    defaults = resolve_parameters(alone)
    assert defaults.source.startswith("quad_fdd defaults") and not rerun_fdd(alone, defaults).same


def test_a_parameter_change_shows_the_difference(bag, capfd):
    comparison = rerun_fdd(bag, resolve_parameters(bag, overrides=["detector.threshold_n=5"]))
    ((onset, _),) = comparison.recorded_episodes[2]
    assert not comparison.same and comparison.rerun_episodes[2] == ()
    assert comparison.first_difference_ns == round(onset * 1e9)
    assert comparison.identical < comparison.compared == SAMPLES
    assert replay.main([str(bag), "--through", "fdd", "--set", "detector.persistence_s=0.05"]) == 1
    out = capfd.readouterr().out
    assert "result: DIFFERENT" in out and "overrides detector.persistence_s=0.05" in out and "motor 3: recorded onset" in out
    assert replay.main([str(bag), "--through", "fdd"]) == 0
    assert "result: IDENTICAL" in capfd.readouterr().out


def test_a_real_detector_node_fed_by_the_replay_decides_the_same(bag):
    from quad_bringup.fdd_rerun import compare, read_recorded_run

    recorded = read_recorded_run(bag)
    with isolated_graph() as graph:
        same = replay_through_fdd_node(str(bag), resolve_parameters(bag), 0.0, graph.context)
        later = replay_through_fdd_node(str(bag), resolve_parameters(bag, overrides=["detector.persistence_s=0.05"]), 0.0, graph.context)
    assert compare(recorded.decisions, same, recorded.bag, "").same
    assert compare(recorded.decisions, same, recorded.bag, "").max_residual_difference_n == 0.0
    changed = compare(recorded.decisions, later, recorded.bag, "")
    assert not changed.same and changed.rerun_episodes[2][0][0] > changed.recorded_episodes[2][0][0]


def test_parameter_files_and_overrides_are_validated(bag, tmp_path):
    good = tmp_path / "fdd.yaml"
    good.write_text(yaml.safe_dump({"quad_fdd": {"ros__parameters": {"use_sim_time": True, "detector": {"threshold_n": 1}}}}))
    assert load_parameter_file(good) == {"detector.threshold_n": 1.0}  # nested form flattened, int taken as float
    assert resolve_parameters(bag, good).values["detector.threshold_n"] == 1.0
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"quad_fdd": {"ros__parameters": {"detector.treshold_n": 1.0}}}))
    with pytest.raises(FddRerunError, match=rf"{bad}: unknown detector parameter 'detector.treshold_n'"):
        load_parameter_file(bad)
    bad.write_text(yaml.safe_dump({"quad_sim": {"ros__parameters": {}}}))
    with pytest.raises(FddRerunError, match="ROS 2 parameter file form"):
        load_parameter_file(bad)
    with pytest.raises(FddRerunError, match="is a str, expected a float"):
        resolve_parameters(bag, overrides=["detector.threshold_n=high"])
    with pytest.raises(FddRerunError, match="hysteresis"):
        resolve_parameters(bag, overrides=["detector.threshold_n=0.05"])


def write_foreign_bag(path):
    """A ROS 2 bag of std_msgs/String on /chatter at 1 s and 2 s (no /clock, no quadft topic)."""
    store = jazzy_typestore()
    with Writer(path, version=9) as writer:
        connection = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        for stamp in (1_000_000_000, 2_000_000_000):
            msg = store.types["std_msgs/msg/String"](data=f"hello at {stamp}")
            writer.write(connection, stamp, bytes(store.serialize_cdr(msg, "std_msgs/msg/String")))


def test_a_foreign_bag_replays_with_a_synthesised_clock_but_has_no_detector_run(tmp_path, capfd):
    foreign = tmp_path / "foreign"
    write_foreign_bag(foreign)
    replayed = ReplayBag(foreign)
    clock = next(t for t in replayed.topics if t.source == topics.CLOCK.name)
    assert clock.synthesised and replayed.message_count == 2
    assert [(m.topic, m.stamp_ns) for m in replayed.messages()] == [
        (topics.CLOCK.name, 1_000_000_000),
        ("/chatter", 1_000_000_000),
        (topics.CLOCK.name, 2_000_000_000),
        ("/chatter", 2_000_000_000),
    ]
    assert next(replayed.messages()).raw == encode_clock(1_000_000_000)
    assert replay.main([str(foreign), "--through", "fdd"]) == 2
    err = capfd.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"quad replay: {foreign}: no /quad/sensors/odom, /quad/rotor_commands, /quad/fdd/decision")


@pytest.mark.parametrize("damage", ["missing", "empty_dir", "bad_yaml", "half_written", "garbled_chunk", "metadata_file"])
def test_an_unusable_bag_gives_one_clear_line_and_status_2(bag, tmp_path, capfd, damage):
    target = tmp_path / "bag"
    if damage != "missing":
        shutil.copytree(bag, target)
    mcap = target / "bag.mcap"
    if damage == "empty_dir":
        shutil.rmtree(target)
        target.mkdir()
    elif damage == "bad_yaml":
        (target / "metadata.yaml").write_text("rosbag2_bagfile_information: [\n")
    elif damage == "half_written":
        mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    elif damage == "garbled_chunk":
        # Inside the compressed payload of the middle chunk (the middle of the file may fall on
        # message-index records instead, which a reader with the summary never needs).
        from mcap.reader import make_reader

        with mcap.open("rb") as f:
            chunks = make_reader(f).get_summary().chunk_indexes
        chunk = chunks[len(chunks) // 2]
        middle = chunk.chunk_start_offset + chunk.chunk_length // 2
        data = bytearray(mcap.read_bytes())
        data[middle - 500 : middle + 500] = b"\xff" * 1000
        mcap.write_bytes(bytes(data))
    elif damage == "metadata_file":
        target = target / "metadata.yaml"
    expected = {
        "missing": "no such bag",
        "empty_dir": "not a rosbag2 bag",
        "bad_yaml": "cannot read as a rosbag2 bag",
        "half_written": "cannot read as a rosbag2 bag",
        "garbled_chunk": "damaged bag data",
        "metadata_file": "cannot read as a rosbag2 bag",
    }[damage]
    for args in ([str(target), "--through", "fdd"], [str(target), "--fast", "--isolated"]):
        assert replay.main(args) == 2
        err = capfd.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and err.startswith(f"quad replay: {target}: {expected}"), err
