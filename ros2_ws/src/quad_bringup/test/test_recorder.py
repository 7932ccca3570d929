"""The recorder: bags read back message for message (rosbags and the mcap packages), rosbag2 Jazzy metadata,
CRCs, survival of a hard kill, signals during the close, a launcher that waits for the close."""

import dataclasses
import io
import os
import shutil
import signal
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
import yaml
import zstandard
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader

from quad_bringup import recording
from quad_bringup.recording import STATE_KEY, BagRecorder, RecorderError, recover_bag
from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore
from quad_msgs_py.sample_messages import flight_sequence, sample_message, serialized

STORE = jazzy_typestore()
ROSOUT = "/rosout"
STORAGES = ("mcap", "sqlite3")
NS = 1_000_000_000


def read_back(bag: Path) -> list[tuple[str, int, bytes]]:
    with AnyReader([bag], default_typestore=STORE) as reader:
        return [(c.topic, stamp, bytes(raw)) for c, stamp, raw in reader.messages()]


def metadata(bag: Path) -> dict:
    return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def record(path: Path, storage: str, periods: int) -> tuple[BagRecorder, list[tuple[str, int, bytes]]]:
    """A closed bag of `periods` control periods of every contract topic; the recorder and what it was sent."""
    sent = flight_sequence(periods)
    bag = BagRecorder(path, storage)
    for topic, _, raw in sent:
        bag.write(topic, raw)
    bag.close()
    return bag, sent


def snapshot(bag: Path, dst: Path) -> Path:
    """What a hard kill would leave now: the bag's files as the kernel has them."""
    shutil.copytree(bag, dst)
    return dst


# -- the core -------------------------------------------------------------------------


@pytest.mark.parametrize("storage", STORAGES)
def test_every_contract_topic_reads_back_message_for_message(tmp_path, storage):
    bag, sent = record(tmp_path / "bag", storage, 25)
    bag.close()  # idempotent
    assert read_back(tmp_path / "bag") == sent
    with AnyReader([tmp_path / "bag"], default_typestore=STORE) as reader:
        assert {c.topic: (c.msgtype, c.msgcount) for c in reader.connections} == {t.name: (t.type_name, 25) for t in topics.ALL_TOPICS}
        for connection, stamp, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            first = msg.clock if connection.topic == topics.CLOCK.name else msg.header.stamp
            assert first.sec * NS + first.nanosec == stamp  # written at its own (simulated) stamp


@pytest.mark.parametrize("storage", STORAGES)
def test_metadata_is_what_ros2_bag_info_reads(tmp_path, storage):
    # rosbag2 Jazzy (metadata version 9, rosbag2_storage/yaml.hpp) reads these keys with
    # yaml-cpp `as<>`: a missing one fails `ros2 bag info`; offered_qos_profiles is a YAML
    # list of profiles with enum names (v8 and earlier: one YAML string with numbers).
    _, sent = record(tmp_path / "bag", storage, 10)
    info = metadata(tmp_path / "bag")
    data_file = f"bag{'.mcap' if storage == 'mcap' else '.db3'}"
    assert info["version"] == 9 and info["storage_identifier"] == storage and info["ros_distro"] == "jazzy"
    assert info["relative_file_paths"] == [data_file] and (tmp_path / "bag" / data_file).is_file()
    assert info["message_count"] == len(sent)
    assert info["starting_time"] == {"nanoseconds_since_epoch": sent[0][1]}
    assert info["duration"] == {"nanoseconds": sent[-1][1] - sent[0][1]}
    assert info["files"] == [{"path": data_file, "starting_time": info["starting_time"], "duration": info["duration"], "message_count": len(sent)}]
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["custom_data"] == {STATE_KEY: "complete"}
    by_name = {t.name: t for t in topics.ALL_TOPICS}
    assert [t["topic_metadata"]["name"] for t in info["topics_with_message_count"]] == list(by_name)
    for entry in info["topics_with_message_count"]:
        meta, topic = entry["topic_metadata"], by_name[entry["topic_metadata"]["name"]]
        assert entry["message_count"] == 10
        assert meta["type"] == topic.type_name and meta["serialization_format"] == "cdr"
        assert meta["type_description_hash"] == STORE.hash_rihs01(topic.type_name)
        (qos,) = meta["offered_qos_profiles"]
        assert qos["history"] == "keep_last" and qos["depth"] == topic.qos.depth
        assert qos["reliability"] == topic.qos.reliability.value and qos["durability"] == topic.qos.durability.value
        assert set(qos) == {
            "history",
            "depth",
            "reliability",
            "durability",
            "deadline",
            "lifespan",
            "liveliness",
            "liveliness_lease_duration",
            "avoid_ros_namespace_conventions",
        }
    # The storage file alone, as Foxglove / PlotJuggler open it (MCAP: ros2 profile, ros2msg
    # schemas, cdr channels with their QoS; sqlite3: rosbag2 schema 4 with message definitions).
    with Reader(tmp_path / "bag" / data_file) as reader:
        assert reader.message_count == len(sent)
        for c in reader.connections:
            assert c.msgdef.data and c.ext.serialization_format == "cdr"
            assert c.ext.offered_qos_profiles[0].depth == by_name[c.topic].qos.depth


def _same(decoded, reference) -> bool:
    """A message decoded by mcap-ros2-support equals rosbags' deserialisation of it, field by field."""
    if dataclasses.is_dataclass(reference):
        _, fields = STORE.fielddefs[reference.__msgtype__]
        return all(_same(getattr(decoded, name), getattr(reference, name)) for name, _ in fields)
    if isinstance(reference, np.ndarray):
        return np.array_equal(np.asarray(list(decoded)), reference)
    if isinstance(reference, list):
        return len(decoded) == len(reference) and all(_same(a, b) for a, b in zip(decoded, reference))
    return decoded == reference


@pytest.mark.parametrize("compression", recording.COMPRESSIONS)
def test_mcap_bags_decode_with_the_mcap_packages_and_every_crc_holds(tmp_path, compression):
    from mcap.reader import make_reader
    from mcap.records import Chunk, DataEnd, Footer
    from mcap.stream_reader import CRCValidationError, StreamReader
    from mcap_ros2.decoder import DecoderFactory

    sent = flight_sequence(40)
    bag = BagRecorder(tmp_path / "bag", compression=compression, flush_bytes=20_000)
    for topic, _, raw in sent:
        bag.write(topic, raw)
    bag.close()
    mcap = tmp_path / "bag" / "bag.mcap"
    data = mcap.read_bytes()
    # Every CRC is set and holds: each chunk's, the data section's, the summary's.
    with mcap.open("rb") as f:
        records = list(StreamReader(f, emit_chunks=True).records)
    chunks = [r for r in records if isinstance(r, Chunk)]
    assert len(chunks) > 3 and {c.compression for c in chunks} == {"" if compression == "none" else compression}
    assert all(c.uncompressed_crc for c in chunks)
    (data_end,) = [r for r in records if isinstance(r, DataEnd)]
    (footer,) = [r for r in records if isinstance(r, Footer)]
    assert data_end.data_section_crc and footer.summary_crc
    with mcap.open("rb") as f:
        assert sum(1 for _ in StreamReader(f, validate_crcs=True).records) > len(sent)  # chunk and data section CRCs checked
    footer_fields = len(data) - 8 - 29 + 1 + 8 + 8 + 8  # magic 8, footer record 29: the summary CRC covers up to its own field
    assert zlib.crc32(data[footer.summary_start : footer_fields]) == footer.summary_crc
    middle = chunks[len(chunks) // 2]
    garbled = bytearray(data)  # a flipped bit in a chunk's data is caught by its CRC (uncompressed) or its decoder
    garbled[data.index(middle.data) + len(middle.data) // 2] ^= 0x01
    with pytest.raises((CRCValidationError, zstandard.ZstdError, RuntimeError)):
        list(StreamReader(io.BytesIO(bytes(garbled)), validate_crcs=True).records)
    # The independent readers: mcap + mcap-ros2-support decode every message as rosbags does.
    with mcap.open("rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        channels = reader.get_summary().channels.values()
        decoded = [(c.topic, m.log_time, m.data, msg) for _, c, m, msg in reader.iter_decoded_messages(log_time_order=False)]
    by_name = {t.name: t for t in topics.ALL_TOPICS}
    for c in channels:
        assert c.message_encoding == "cdr" and c.metadata["topic_type_hash"] == STORE.hash_rihs01(by_name[c.topic].type_name)
        (qos,) = yaml.safe_load(c.metadata["offered_qos_profiles"])
        assert qos["depth"] == by_name[c.topic].qos.depth and qos["reliability"] == by_name[c.topic].qos.reliability.value
    assert [m[:3] for m in decoded] == sent
    for topic, _, raw, msg in decoded:
        assert _same(msg, STORE.deserialize_cdr(raw, by_name[topic].type_name)), topic
    assert read_back(tmp_path / "bag") == sent  # and rosbags reads it too


def test_compression_is_for_mcap_chunks(tmp_path):
    with pytest.raises(RecorderError, match="compression 'zstd': sqlite3 bags are stored uncompressed"):
        BagRecorder(tmp_path / "a", "sqlite3", compression="zstd")
    with pytest.raises(RecorderError, match=r"compression 'brotli': expected one of \['zstd', 'lz4', 'none'\]"):
        BagRecorder(tmp_path / "b", compression="brotli")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
    assert BagRecorder(tmp_path / "c", "sqlite3").compression == "none" and BagRecorder(tmp_path / "d").compression == "zstd"


@pytest.mark.parametrize("storage", STORAGES)
def test_signals_during_the_close_wait_for_the_bag_to_be_complete(tmp_path, monkeypatch, storage):
    # SIGTERM and SIGINT reach this process in the middle of the close, before the data file
    # has its summary; they are delivered, once each and in order, when the bag is complete.
    sent = flight_sequence(10)
    bag = BagRecorder(tmp_path / "bag", storage)
    for topic, _, raw in sent:
        bag.write(topic, raw)
    info = recording._BagWriter.info

    def info_then_signals(self, state):
        if state == "complete":
            os.kill(os.getpid(), signal.SIGTERM)
            os.kill(os.getpid(), signal.SIGINT)
        return info(self, state)

    monkeypatch.setattr(recording._BagWriter, "info", info_then_signals)
    delivered = []
    note = lambda signum, _frame: delivered.append((signum, metadata(tmp_path / "bag")["custom_data"][STATE_KEY]))  # noqa: E731
    previous = {s: signal.signal(s, note) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        bag.close()
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    assert delivered == [(signal.SIGTERM, "complete"), (signal.SIGINT, "complete")]
    assert bag.held_signals == (signal.SIGTERM, signal.SIGINT)
    assert read_back(tmp_path / "bag") == sent
    assert signal.getsignal(signal.SIGINT) is previous[signal.SIGINT]  # the handlers are back


def test_refuses_to_overwrite_unless_told(tmp_path):
    first = flight_sequence(1)
    bag = BagRecorder(tmp_path / "bag")
    bag.write(*first[0][::2])
    bag.close()
    with pytest.raises(RecorderError, match=f"{tmp_path / 'bag'}: a bag already exists"):
        BagRecorder(tmp_path / "bag")
    assert len(read_back(tmp_path / "bag")) == 1  # untouched
    BagRecorder(tmp_path / "bag", "sqlite3", overwrite=True).close()
    assert metadata(tmp_path / "bag")["storage_identifier"] == "sqlite3" and read_back(tmp_path / "bag") == []
    # overwrite never deletes a directory that is not a bag
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / "thesis.tex").write_text("x")
    with pytest.raises(RecorderError, match="not a bag directory.*thesis.tex"):
        BagRecorder(tmp_path / "home", overwrite=True)
    assert (tmp_path / "home" / "thesis.tex").exists()
    with pytest.raises(RecorderError, match="storage 'rosbag1'"):
        BagRecorder(tmp_path / "other", "rosbag1")
    assert not (tmp_path / "other").exists()


@pytest.mark.parametrize("storage", STORAGES)
def test_a_hard_kill_keeps_everything_up_to_the_last_flush(tmp_path, storage):
    sent = flight_sequence(30)
    bag = BagRecorder(tmp_path / "bag", storage)
    early = snapshot(tmp_path / "bag", tmp_path / "killed_at_open")
    for topic, _, raw in sent[:200]:
        bag.write(topic, raw)
    bag.flush()
    for topic, _, raw in sent[200:]:
        bag.write(topic, raw)
    assert bag.pending == len(sent) - 200  # under flush_bytes: nothing committed since the flush
    killed = snapshot(tmp_path / "bag", tmp_path / "killed")
    bag.close()
    assert metadata(killed)["custom_data"] == {STATE_KEY: "in_progress"}
    assert metadata(killed)["message_count"] == 200
    if storage == "sqlite3":  # committed transactions are the bag: readable in place
        assert read_back(killed) == sent[:200]
        assert read_back(early) == []
    recovered = recover_bag(killed)
    assert recovered == tmp_path / "killed_recovered"
    assert read_back(recovered) == sent[:200]
    assert metadata(recovered)["custom_data"] == {STATE_KEY: "recovered"}
    assert metadata(recovered)["message_count"] == 200 and metadata(recovered)["storage_identifier"] == storage
    assert read_back(recover_bag(early)) == []
    assert read_back(recover_bag(tmp_path / "bag", tmp_path / "copy")) == sent  # a complete bag copies whole
    with pytest.raises(RecorderError, match="exists"):
        recover_bag(killed)


def test_commits_by_size_between_flushes(tmp_path):
    sent = flight_sequence(40)
    bag = BagRecorder(tmp_path / "bag", flush_bytes=20_000)
    for topic, _, raw in sent:
        bag.write(topic, raw)
    killed = snapshot(tmp_path / "bag", tmp_path / "killed")
    kept = read_back(recover_bag(killed))
    assert kept == sent[: len(kept)]
    assert len(kept) == len(sent) - bag.pending > 0  # committed without any flush() call
    assert sum(len(raw) for _, _, raw in sent[len(kept) :]) < 20_000  # lost: less than flush_bytes
    bag.close()


@pytest.mark.parametrize("compression", recording.COMPRESSIONS)
def test_recovery_of_an_mcap_cut_anywhere_is_a_prefix_of_whole_chunks(tmp_path, compression):
    sent = flight_sequence(40)
    bag = BagRecorder(tmp_path / "bag", flush_bytes=8_000, compression=compression)
    for topic, _, raw in sent:
        bag.write(topic, raw)
    bag.close()
    whole = (tmp_path / "bag" / "bag.mcap").read_bytes()
    counts = []
    for n, cut in enumerate(np.linspace(len(whole) * 0.02, len(whole) - 1, 15).astype(int)):
        cut_bag = snapshot(tmp_path / "bag", tmp_path / f"cut{n}")
        (cut_bag / "bag.mcap").write_bytes(whole[:cut])
        kept = read_back(recover_bag(cut_bag))
        assert kept == sent[: len(kept)]
        counts.append(len(kept))
    assert counts == sorted(counts) and counts[0] < counts[-1] == len(sent)  # the last cuts fall in the summary
    assert read_back(recover_bag(tmp_path / "bag")) == sent


def test_recover_from_the_command_line(tmp_path, capsys):
    from quad_bringup.recording import main

    sent = flight_sequence(3)
    bag = BagRecorder(tmp_path / "bag")
    for topic, _, raw in sent:
        bag.write(topic, raw)
    bag.flush()
    killed = snapshot(tmp_path / "bag", tmp_path / "killed")
    bag.close()
    assert main([str(killed), "--output", str(tmp_path / "fixed")]) == 0
    assert capsys.readouterr().out.strip() == f"{tmp_path / 'fixed'}: {len(sent)} messages on {len(topics.ALL_TOPICS)} topics"
    assert main([str(killed), "--output", str(tmp_path / "fixed")]) == 2
    assert "a bag already exists" in capsys.readouterr().err


def test_recover_rejects_what_is_not_a_bag(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(RecorderError, match="no MCAP or sqlite3 bag"):
        recover_bag(tmp_path / "empty")
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk.mcap").write_bytes(b"not an mcap file")
    with pytest.raises(RecorderError, match="junk.mcap: not an MCAP file"):
        recover_bag(tmp_path / "junk")
    assert not (tmp_path / "junk_recovered").exists()  # nothing half-made left behind


# -- the node -------------------------------------------------------------------------


def _end_status(stamp_ns: int) -> bytes:
    """The simulator's final /diagnostics message (status quad_sim, outcome completed)."""
    store_types = STORE.types
    key_value = store_types["diagnostic_msgs/msg/KeyValue"]
    status = store_types["diagnostic_msgs/msg/DiagnosticStatus"](
        level=0, name="quad_sim", message="", hardware_id="", values=[key_value(key="outcome", value="completed")]
    )
    header = sample_message("std_msgs/msg/Header", 0, stamp_ns)
    msg = store_types["diagnostic_msgs/msg/DiagnosticArray"](header=header, status=[status])
    return bytes(STORE.serialize_cdr(msg, "diagnostic_msgs/msg/DiagnosticArray"))


def _publishers(node, names):
    from quad_bringup.recorder import _message_class

    by_name = {t.name: t for t in topics.ALL_TOPICS}
    return {n: node.create_publisher(_message_class(by_name[n].type_name), n, topics.rclpy_qos(by_name[n])) for n in names}


@pytest.mark.ros
@pytest.mark.timeout(60)
def test_node_records_every_topic_it_receives_and_finishes_after_the_simulators_end(tmp_path):
    import rclpy
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from quad_bringup.recorder import RecorderNode, _message_class
    from quad_msgs_py.testing import isolated_graph

    sent = flight_sequence(20)
    with isolated_graph("single") as graph:
        recorder = RecorderNode(
            context=graph.context,
            parameter_overrides=[
                Parameter("output", value=str(tmp_path / "bag")),
                Parameter("extra_topics", value=["/test/chatter:std_msgs/msg/String"]),
            ],
        )
        probe = rclpy.create_node("probe", context=graph.context)
        graph.add(recorder, probe)
        pubs = _publishers(probe, [t.name for t in topics.ALL_TOPICS])
        chatter = probe.create_publisher(String, "/test/chatter", 10)
        progress: list[int] = []  # the recorder's flow-control topic: where the bag is
        probe.create_subscription(
            _message_class(topics.RECORDER_PROGRESS.type_name),
            topics.RECORDER_PROGRESS.name,
            lambda m: progress.append(m.clock.sec * NS + m.clock.nanosec),
            topics.rclpy_qos(topics.RECORDER_PROGRESS),
        )
        graph.spin_until(lambda: all(p.get_subscription_count() for p in [*pubs.values(), chatter]), timeout_s=20)
        for topic, _, raw in sent:
            pubs[topic].publish(raw)  # the exact bytes, published as they are
        for k in range(3):
            chatter.publish(String(data=f"hello {k}"))
        odd = b"\x00\x00\x00\x00" + bytes(8)  # big-endian CDR: no stamp the recorder can read
        pubs[topics.CLOCK.name].publish(odd)
        t_odd = time.time_ns()
        graph.spin_until(lambda: sum(n for t, n in recorder.bag.counts.items() if t != ROSOUT) == len(sent) + 4, timeout_s=20)
        last_sensor = max(stamp for topic, stamp, _ in sent if topic == topics.SENSORS.name)
        graph.spin_until(lambda: progress and progress[-1] == last_sensor, timeout_s=10)
        assert progress == sorted(set(progress))  # sent only when the bag has moved on, never backwards
        t_log = time.time_ns()
        probe.get_logger().info("a line logged at the end of the flight")  # to /rosout, at the wall clock
        deadline = time.monotonic() + 1.0  # recording alone, it does not end by itself
        graph.spin_until(lambda: time.monotonic() > deadline, timeout_s=5)
        assert not recorder.finished
        end = _end_status(sent[-1][1] + 1)
        pubs[topics.DIAGNOSTICS.name].publish(end)
        graph.spin_until(lambda: recorder.finished, timeout_s=10)
    with AnyReader([tmp_path / "bag"], default_typestore=STORE) as reader:
        got = [(c.topic, stamp, bytes(raw)) for c, stamp, raw in reader.messages()]
        types = {c.topic: c.msgtype for c in reader.connections}
    contract = [m for m in got if m[0] not in ("/test/chatter", ROSOUT)]
    assert contract[:-1] == [*sent, (topics.DIAGNOSTICS.name, sent[-1][1] + 1, end)]
    # /rosout: every line at a simulated time the bag has (the newest stamp written when it came),
    # not at its own stamp, the logging node's wall clock.
    logs = {STORE.deserialize_cdr(raw, "rcl_interfaces/msg/Log").msg: (stamp, raw) for topic, stamp, raw in got if topic == ROSOUT}
    assert types[ROSOUT] == "rcl_interfaces/msg/Log" and any(line.startswith("recording 12 topics") for line in logs)
    assert {stamp for stamp, _ in logs.values()} <= {0, *(stamp for _, stamp, _ in sent), sent[-1][1] + 1}
    stamp, raw = logs["a line logged at the end of the flight"]
    line = STORE.deserialize_cdr(raw, "rcl_interfaces/msg/Log")
    assert stamp in (sent[-1][1], sent[-1][1] + 1)  # before or after the end status, as delivery goes
    assert 0 <= line.stamp.sec * NS + line.stamp.nanosec - t_log < 10 * NS and line.name == "probe"
    assert contract[-1][::2] == (topics.CLOCK.name, odd) and 0 < contract[-1][1] - t_odd < 10 * NS  # kept, at arrival
    chat = [STORE.deserialize_cdr(raw, "std_msgs/msg/String").data for topic, _, raw in got if topic == "/test/chatter"]
    assert chat == ["hello 0", "hello 1", "hello 2"] and types["/test/chatter"] == "std_msgs/msg/String"
    assert metadata(tmp_path / "bag")["custom_data"] == {STATE_KEY: "complete"}


# -- the node as its own process --------------------------------------------------------


def _start_recorder(tmp_path, domain_id, *params):
    from quad_msgs_py.isolation import isolated_environment

    cmd = [sys.executable, "-m", "quad_bringup.recorder", "--ros-args", "-p", "use_sim_time:=false"]
    for p in params:
        cmd += ["-p", p]
    log = open(tmp_path / "recorder.log", "wb")
    proc = subprocess.Popen(cmd, env=isolated_environment(domain_id), stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
    log.close()
    return proc


class Streamer:
    """Publishes numbered sensor and clock messages at a steady rate, remembering every one sent."""

    TOPICS = (topics.SENSORS, topics.CLOCK)

    def __init__(self, graph, rate_hz: float) -> None:
        import rclpy

        self.node = rclpy.create_node("streamer", context=graph.context)
        graph.add(self.node)
        self.pubs = _publishers(self.node, [t.name for t in self.TOPICS])
        self.sent = {t.name: [] for t in self.TOPICS}
        self.count = 0
        self.node.create_timer(1.0 / rate_hz, self._tick)
        self.running = False

    def connected(self) -> bool:
        return all(p.get_subscription_count() for p in self.pubs.values())

    def _tick(self) -> None:
        if not self.running:
            return
        stamp = self.count * 4_000_000
        for t in self.TOPICS:
            raw = serialized(t, self.count, stamp)
            self.pubs[t.name].publish(raw)
            self.sent[t.name].append(raw)
        self.count += 1


def _by_topic(messages):
    out = {}
    for topic, _, raw in messages:
        out.setdefault(topic, []).append(raw)
    return out


@pytest.mark.ros
@pytest.mark.multiprocess
@pytest.mark.timeout(60)
@pytest.mark.parametrize("storage", STORAGES)
def test_kill_9_mid_flight_leaves_the_messages_up_to_the_last_flush(tmp_path, storage):
    from quad_msgs_py.testing import isolated_graph

    rate_hz, flush_s = 100.0, 0.2
    bag = tmp_path / "bag"
    with isolated_graph("single") as graph:
        proc = _start_recorder(tmp_path, graph.domain_id, f"output:={bag}", f"storage:={storage}", f"flush_period_s:={flush_s}")
        try:
            streamer = Streamer(graph, rate_hz)
            graph.spin_until(lambda: streamer.connected() or proc.poll() is not None, timeout_s=30)
            assert proc.poll() is None, (tmp_path / "recorder.log").read_text()
            streamer.running = True
            t0 = time.monotonic()
            graph.spin_until(lambda: time.monotonic() - t0 > 3.0, timeout_s=10)
            os.kill(proc.pid, signal.SIGKILL)  # mid-stream: the streamer is still publishing
            published = streamer.count
            assert proc.wait(timeout=10) == -signal.SIGKILL
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert metadata(bag)["custom_data"] == {STATE_KEY: "in_progress"}  # it never closed
    if storage == "sqlite3":
        in_place = _by_topic(read_back(bag))  # committed transactions: readable as they are
    got = _by_topic(read_back(recover_bag(bag)))
    if storage == "sqlite3":
        assert in_place == got
    # Lost: what arrived after the last commit (one flush period) plus what was in flight
    # (published, not yet written: delivery and executor latency, <= 0.3 s allowed here).
    allowed = rate_hz * (flush_s + 0.3)
    for name, sent in streamer.sent.items():
        kept = got.get(name, [])
        assert kept == sent[: len(kept)], f"{name}: not a byte-identical prefix of what was published"
        assert len(kept) >= published - allowed, f"{name}: {len(kept)} of {published} kept, at most {allowed:.0f} may be lost"


@pytest.mark.ros
@pytest.mark.multiprocess
@pytest.mark.timeout(60)
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_closes_the_bag_properly(tmp_path, signum):
    from rclpy.duration import Duration

    from quad_msgs_py.testing import isolated_graph

    bag = tmp_path / "bag"
    with isolated_graph("single") as graph:
        proc = _start_recorder(tmp_path, graph.domain_id, f"output:={bag}", "flush_period_s:=5.0")
        try:
            streamer = Streamer(graph, 200.0)
            graph.spin_until(lambda: streamer.connected() or proc.poll() is not None, timeout_s=30)
            assert proc.poll() is None, (tmp_path / "recorder.log").read_text()
            streamer.running = True
            graph.spin_until(lambda: streamer.count >= 200, timeout_s=20)
            streamer.running = False
            for pub in streamer.pubs.values():
                assert pub.wait_for_all_acked(Duration(seconds=10))  # in the recorder's reader cache
            t0 = time.monotonic()
            graph.spin_until(lambda: time.monotonic() - t0 > 0.5, timeout_s=5)  # and taken from it
            os.kill(proc.pid, signum)
            assert proc.wait(timeout=15) == 0, (tmp_path / "recorder.log").read_text()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert metadata(bag)["custom_data"] == {STATE_KEY: "complete"}
    got = _by_topic(read_back(bag))
    assert {t: got.get(t) for t in streamer.sent} == streamer.sent  # in place, every message


@pytest.mark.ros
@pytest.mark.multiprocess
@pytest.mark.timeout(60)
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_flood_of_signals_through_the_close_still_gives_a_complete_bag(tmp_path, signum):
    # The launcher's stop, then the same signal again every ~0.2 ms until the recorder has
    # exited: signals land in every phase of its shutdown, the close included.
    from rclpy.duration import Duration

    from quad_msgs_py.testing import isolated_graph

    bag, closing = tmp_path / "bag", tmp_path / "recorder.closing"
    with isolated_graph("single") as graph:
        proc = _start_recorder(tmp_path, graph.domain_id, f"output:={bag}", "flush_period_s:=60.0", f"closing_file:={closing}")
        try:
            streamer = Streamer(graph, 500.0)
            graph.spin_until(lambda: streamer.connected() or proc.poll() is not None, timeout_s=30)
            assert proc.poll() is None, (tmp_path / "recorder.log").read_text()
            streamer.running = True
            graph.spin_until(lambda: streamer.count >= 400, timeout_s=20)  # the last chunk: everything, never committed
            streamer.running = False
            for pub in streamer.pubs.values():
                assert pub.wait_for_all_acked(Duration(seconds=10))
            t0 = time.monotonic()
            graph.spin_until(lambda: time.monotonic() - t0 > 0.5, timeout_s=5)  # taken from the reader cache
            sent, seen_closing = 0, False
            while proc.poll() is None and sent < 200_000:
                seen_closing = seen_closing or closing.exists()
                try:
                    os.kill(proc.pid, signum)
                except ProcessLookupError:
                    break
                sent += 1
                time.sleep(0.0002)
            # Past the close, Python's own finalisation puts the default handlers back: one of
            # the flood may then end the process, once the bag is complete.
            assert proc.wait(timeout=15) in (0, -signum), (tmp_path / "recorder.log").read_text()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    log = (tmp_path / "recorder.log").read_text()
    closed = [line for line in log.splitlines() if "closed" in line]
    print(f"{sent} signals sent; closing file seen: {seen_closing}; {closed}")
    assert len(closed) == 1 and "Traceback" not in log
    assert not closing.exists()  # gone once the bag is complete
    assert metadata(bag)["custom_data"] == {STATE_KEY: "complete"}
    got = _by_topic(read_back(bag))
    assert {t: got.get(t) for t in streamer.sent} == streamer.sent


_CLOSING_NODE = """
import signal, sys, time
from pathlib import Path

import yaml

params = next(iter(yaml.safe_load(open(sys.argv[sys.argv.index("--params-file") + 1])).values()))["ros__parameters"]
closing, log = Path(params["closing_file"]), Path(params["signal_log"])


def note(signum, _frame):
    busy = closing.exists()
    with log.open("a") as f:
        f.write(f"{signal.Signals(signum).name} {'closing' if busy else 'closed'}\\n")
    if not busy:
        sys.exit(0)


signal.signal(signal.SIGINT, note)
signal.signal(signal.SIGTERM, note)
closing.touch()  # a recorder closing its bag for close_s
time.sleep(params["close_s"])
closing.unlink()
while True:
    time.sleep(0.05)
"""


@pytest.mark.multiprocess
@pytest.mark.timeout(60)
def test_the_launcher_waits_for_a_closing_recorder(tmp_path, monkeypatch):
    from quad_bringup.launcher import Launch, NodeSpec

    (tmp_path / "standins").mkdir()
    (tmp_path / "standins" / "quadft_standin_closing.py").write_text(_CLOSING_NODE)
    (tmp_path / "standins" / "quadft_standin_primary.py").write_text("import time\ntime.sleep(0.3)\n")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(tmp_path / "standins"), os.environ.get("PYTHONPATH", "")]))
    close_s = 2.0
    params = {"closing_file": str(tmp_path / "recorder.closing"), "signal_log": str(tmp_path / "signals.txt"), "close_s": close_s}
    nodes = [NodeSpec("recorder", "quadft_standin_closing", params), NodeSpec("sim", "quadft_standin_primary")]
    t0 = time.monotonic()
    result = Launch(nodes, primary="sim", run_dir=tmp_path / "run", timeout_s=30).run()
    assert (tmp_path / "signals.txt").read_text().splitlines() == ["SIGINT closed"]  # never signalled while closing
    assert result.exit_codes == {"recorder": 0, "sim": 0} and time.monotonic() - t0 >= close_s


@pytest.mark.multiprocess
@pytest.mark.timeout(60)
def test_recorder_alone_names_what_is_wrong(tmp_path):
    from quad_msgs_py.isolation import isolated_environment, lease_domain_id

    (tmp_path / "bag").mkdir()
    (tmp_path / "bag" / "metadata.yaml").write_text("x")
    with lease_domain_id() as lease:
        env = isolated_environment(lease.domain_id)
        for params, message in (
            ([], "parameter 'output' (bag directory) is required"),
            ([f"output:={tmp_path / 'bag'}"], "a bag already exists there (set overwrite to replace it)"),
            ([f"output:={tmp_path / 'new'}", "extra_topics:=['/quad/sensors/odom:nav_msgs/msg/Odometry']"], "recorded already"),
            ([f"output:={tmp_path / 'new'}", "storage:=sqlite3", "compression:=lz4"], "sqlite3 bags are stored uncompressed"),
            ([f"output:={tmp_path / 'new'}", "compression:=gzip"], "compression 'gzip': expected one of"),
        ):
            cmd = [sys.executable, "-m", "quad_bringup.recorder", "--ros-args"] + [a for p in params for a in ("-p", p)]
            done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=30)
            assert done.returncode == 2 and message in done.stderr, done.stderr
    assert not (tmp_path / "new").exists()


# -- quad run ----------------------------------------------------------------------------


def test_graph_gives_the_recorder_its_storage_compression_and_closing_file(tmp_path):
    from quad_bringup.run import graph, resolve_scenario
    from quad_bringup.scenario import load_scenario

    scenario = load_scenario(resolve_scenario(None))

    def recorder(**options):
        (node,) = [n for n in graph(scenario, tmp_path / "bag", **options) if n.name == "recorder"]
        return {k: node.parameters[k] for k in ("storage", "compression", "closing_file")}

    closing = str(tmp_path / "recorder.closing")
    assert recorder() == {"storage": "mcap", "compression": "zstd", "closing_file": closing}  # graph(scenario, bag) as before
    assert recorder(storage="sqlite3") == {"storage": "sqlite3", "compression": "none", "closing_file": closing}
    assert recorder(compression="lz4")["compression"] == "lz4"


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_quad_run_records_with_the_storage_and_compression_asked_for(tmp_path):
    from quad_bringup.run import main as quad_run

    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(yaml.safe_dump({"name": "short", "controller": "switched", "duration_s": 1.0, "seed": 2}))
    out = tmp_path / "run"
    assert quad_run([str(scenario), "--out", str(out), "--in-process", "--storage", "sqlite3", "--compression", "none"]) == 0
    assert metadata(out / "bag")["storage_identifier"] == "sqlite3" and (out / "bag" / "bag.db3").is_file()
    params = yaml.safe_load((out / "params" / "recorder.yaml").read_text())["recorder"]["ros__parameters"]
    assert (params["storage"], params["compression"]) == ("sqlite3", "none")
    assert (out / "report.md").is_file() and not (out / "recorder.closing").exists()
    assert len([m for m in read_back(out / "bag") if m[0] == topics.SENSORS.name]) == 251


def test_a_bag_split_into_files_reads_whole_recovers_whole_and_bounds_the_writers_index(tmp_path):
    from rosbags.rosbag2 import Reader as BagReader

    from quad_msgs_py.sample_messages import flight_sequence

    messages = flight_sequence(1000)  # every contract topic for 4 simulated seconds, distinct stamps
    recorder = BagRecorder(tmp_path / "bag", flush_bytes=32 * 1024, max_file_bytes=64 * 1024)
    for topic, stamp, raw in messages:
        recorder.write(topic, raw, stamp)
    recorder.close()
    info = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    files = info["relative_file_paths"]
    assert len(files) >= 3 and files[:2] == ["bag.mcap", "bag_1.mcap"]
    assert sum(f["message_count"] for f in info["files"]) == info["message_count"] == len(messages)
    with BagReader(tmp_path / "bag") as reader:  # rosbags reads the files as one bag
        assert [(t, raw) for _, t, raw in reader.messages()] == [(stamp, raw) for _, stamp, raw in messages]
    # Only the current file is open (its index in memory); the finished files' writers are gone.
    assert recorder._bag.file.path.name == files[-1]
    recovered = recover_bag(tmp_path / "bag", tmp_path / "again")
    with BagReader(recovered) as reader:
        assert [(t, bytes(raw)) for _, t, raw in reader.messages()] == [(stamp, raw) for _, stamp, raw in messages]
