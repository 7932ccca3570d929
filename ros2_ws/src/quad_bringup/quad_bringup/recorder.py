"""The recorder node: every contract topic to a rosbag2 bag, stamped with simulated time.

:class:`RecorderNode` subscribes to every topic of
:data:`quad_msgs_py.topics.ALL_TOPICS` (and any ``extra_topics``) with
``raw=True`` and hands the CDR bytes unchanged to the ROS-free
:class:`~quad_bringup.recording.BagRecorder` (MCAP by default, sqlite3 on
request; chunks compressed with ``compression``, zstd by default): no
deserialisation on the hot path. It takes the messages itself, every 20 ms of
wall time, all that its readers hold (:func:`quad_msgs_py.intra_process.take_all`),
instead of having the executor dispatch each one: a turn of rclpy's wait-set
executor per message cost more than the write, and on two cores the recorder's CPU
is taken from the lockstep loop (``bench/README.md``). The readers keep up to
10000 messages per topic, and the simulator never runs more than
``max_recorder_lag_s`` ahead of the bag, so nothing is lost between two takes.

Each contract message is written at its own
stamp (``header.stamp``, or the clock value for ``/clock``): every contract
message begins with one, so the bag's time axis is simulated time and two runs
of one scenario give the same flight streams.

With each ground-truth and controller-state message it writes that message's views
(:data:`quad_msgs_py.topics.VIEW_TOPICS`: ``/tf``, the world velocity, the Euler
angles, the references and the controller index under their own names, computed by
:func:`quad_msgs_py.views.views_of` at the source's stamp): nothing in the graph
publishes them, so every bag has them at no cost to the lockstep loop.

It also records ``/rosout`` (``rcl_interfaces/msg/Log``, every node's log,
subscribed transient-local as rcl offers it, so lines logged before the
recorder matched are kept too). A log's own stamp is the logging node's wall
clock, so it is written at the newest simulated stamp the recorder has written
when the line arrives (0 before the first): the bag's time axis stays simulated
time, and each line sits where the bag was when it came, at or a little before
the flight time it was logged at (the bag follows the simulator by up to its
``max_recorder_lag_s``, 2 simulated s; quadft's nodes name the simulated time in
their lines). The message itself keeps its wall-clock stamp.

Run alone, ``python -m quad_bringup.recorder --ros-args -p output:=BAG``
records until SIGINT or SIGTERM, then closes the bag properly. Under the
launcher it also ends by itself once it has seen the simulator's final status
and the streams have gone quiet. The bag is committed every ``flush_period_s``
wall seconds, so a hard kill loses at most the messages of the last period
(see :mod:`quad_bringup.recording`; :func:`~quad_bringup.recording.recover_bag`
makes a killed MCAP bag readable).

Signals: SIGINT and SIGTERM both ask it to stop (neither raises
KeyboardInterrupt in it: rclpy's handler shuts the context down and the spin
ends), and while it closes the bag both are held until the bag is complete. A
``closing_file`` exists while the bag is being closed, so that a launcher can
wait for the close instead of signalling (or killing) a recorder in the middle
of it.

Every 20 ms of wall time it publishes how far the bag has got
(:data:`quad_msgs_py.topics.RECORDER_PROGRESS`: the stamp of the last sensor
sample written), so that a lockstep simulator with ``max_recorder_lag_s`` set
never runs further ahead of the bag than that: without it, a flight several
times faster than real time overflowed the readers' queues of a recorder in
another process and the bag lost its tail.
"""

from __future__ import annotations

import signal
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMessage

from quad_bringup.recording import COMPRESSIONS, DEFAULT_COMPRESSION, DEFAULT_MAX_FILE_BYTES, STORAGES, BagRecorder, RecorderError, recover_bag, stamp_ns_of
from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import encode_clock
from quad_msgs_py.conversions import MessageError
from quad_msgs_py.runtime import run_node
from quad_msgs_py.views import SOURCES as VIEW_SOURCES
from quad_msgs_py.views import views_of

__all__ = ["BagRecorder", "RecorderError", "RecorderNode", "extra_topic", "recover_bag", "stamp_ns_of"]

NODE_NAME = "recorder"
_QUIET_S = 0.5  # wall time without a message after the simulator's end before closing
_GIVE_UP_S = 5.0  # ... and the longest it waits for a stream to reach the last sample
_PROGRESS_PERIOD_S = 0.02  # wall time between takes and progress messages: a simulator held by max_recorder_lag_s waits at most this long past the catch-up
# Messages taken per topic and turn at most, so that the timers (commits, the end) get their turns
# under any backlog; a reader queues 10000 (the contract's depth), a turn at 50x real time brings ~250.
_TAKE_LIMIT = 2000
_EXTRA_QOS = topics.QosSpec(topics.Reliability.RELIABLE, topics.Durability.VOLATILE, 1000)

#: Every node's log (rcl publishes it: reliable, transient local, keep last 1000, lifespan 10 s; the
#: bag's offered QoS is this profile's, which has no lifespan).
ROSOUT = topics.Topic(
    "/rosout",
    "rcl_interfaces/msg/Log",
    topics.QosSpec(topics.Reliability.RELIABLE, topics.Durability.TRANSIENT_LOCAL, 1000),
    "every node (rcl)",
    "on each log line",
    "-",
    "stamp = the logging node's wall clock; written at the newest simulated stamp in the bag when it arrives",
)


def extra_topic(spec: str) -> topics.Topic:
    """A non-contract topic to record from ``"NAME:TYPE"``, e.g. ``"/tf:tf2_msgs/msg/TFMessage"``.

    It is subscribed reliable, volatile, keep-last 1000 (so it matches reliable
    publishers only) and its messages are written at their arrival time on the
    node's clock (simulated time under ``use_sim_time``), since an arbitrary
    message need not begin with a stamp.
    """
    name, sep, type_name = spec.partition(":")
    if not sep or not name.startswith("/") or type_name.count("/") != 2:
        raise RecorderError(f"{NODE_NAME}: extra topic {spec!r}: expected '/name:package/msg/Type'")
    return topics.Topic(name, type_name, _EXTRA_QOS, "-", "-", "-", "recorded by request")


class RecorderNode(Node):
    """Records every contract topic until shut down (SIGINT/SIGTERM close the bag cleanly)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        fixed = {"read_only": True}
        self.declare_parameter("output", "", ParameterDescriptor(description="bag directory to create", **fixed))
        self.declare_parameter("storage", "mcap", ParameterDescriptor(description=" | ".join(STORAGES), **fixed))
        self.declare_parameter(
            "compression",
            "",
            ParameterDescriptor(
                description=f"MCAP chunk compression, {' | '.join(COMPRESSIONS)} (empty: {DEFAULT_COMPRESSION['mcap']} for mcap; "
                "sqlite3 bags are stored uncompressed)",
                **fixed,
            ),
        )
        self.declare_parameter(
            "closing_file",
            "",
            ParameterDescriptor(description="file that exists while the bag is being closed (for a launcher: do not signal the recorder then)", **fixed),
        )
        self.declare_parameter("overwrite", False, ParameterDescriptor(description="replace an existing bag", **fixed))
        self.declare_parameter(
            "expected_topics", [""], ParameterDescriptor(description="topics whose publishers must be matched before ready_file is written", **fixed)
        )
        self.declare_parameter(
            "ready_file", "", ParameterDescriptor(description="file created once every expected topic has a matched publisher (for a launcher)", **fixed)
        )
        self.declare_parameter(
            "flush_period_s",
            0.5,
            ParameterDescriptor(
                description="wall seconds between commits of the bag: what a hard kill can lose at most",
                floating_point_range=[FloatingPointRange(from_value=0.01, to_value=60.0)],
                **fixed,
            ),
        )
        self.declare_parameter(
            "extra_topics",
            [""],
            ParameterDescriptor(description="non-contract topics to record too, '/name:package/msg/Type' each, stamped on arrival", **fixed),
        )
        self.declare_parameter(
            "max_file_bytes",
            DEFAULT_MAX_FILE_BYTES,
            ParameterDescriptor(
                description="split the bag into data files of about this size [bytes] (0: one file): the recorder's memory "
                "then stays bounded however long the flight (an MCAP file's index grows with its chunks)",
                integer_range=[IntegerRange(from_value=0, to_value=2**62, step=1)],
                **fixed,
            ),
        )
        output = self.get_parameter("output").value
        if not output:
            raise RecorderError(f"{NODE_NAME}: parameter 'output' (bag directory) is required")
        extras = [extra_topic(s) for s in self.get_parameter("extra_topics").value if s]
        recorded = [*topics.ALL_TOPICS, ROSOUT, *extras]
        names = [t.name for t in (*recorded, *topics.VIEW_TOPICS)]
        doubled = sorted({n for n in names if names.count(n) > 1})
        if doubled:
            raise RecorderError(f"{NODE_NAME}: extra_topics {doubled} are recorded already")
        expected = [t for t in self.get_parameter("expected_topics").value if t]
        unknown = sorted(set(expected) - set(names))
        if unknown:
            raise RecorderError(f"{NODE_NAME}: expected_topics {unknown} are not recorded topics")
        classes = {t.name: _message_class(t.type_name) for t in recorded}
        self.bag = BagRecorder(
            output,
            self.get_parameter("storage").value,
            self.get_parameter("overwrite").value,
            topics=[*recorded, *topics.VIEW_TOPICS],
            compression=self.get_parameter("compression").value or None,
            max_file_bytes=self.get_parameter("max_file_bytes").value,
        )
        self._closing_file = self.get_parameter("closing_file").value
        self._newest_ns = 0  # the newest simulated stamp written: where /rosout lines go
        contract = {t.name for t in topics.ALL_TOPICS}
        self._recorded = {}
        # The recorder takes its messages itself, every _PROGRESS_PERIOD_S, all that are queued
        # (_take_and_report): a wait-set executor's turn per message cost several times the write.
        taken_here = intra_process.taken_by_the_node()
        for topic in recorded:
            write = self._write if topic.name in contract else self._write_log if topic is ROSOUT else self._write_on_arrival
            self._recorded[topic.name] = intra_process.create_subscription(
                self, classes[topic.name], topic, lambda raw, name=topic.name, w=write: w(name, raw), raw=True, callback_group=taken_here
            )
        # The sensors last: the progress it publishes then covers what was taken with them.
        self._taken = sorted(self._recorded.values(), key=lambda sub: sub.topic_name == topics.SENSORS.name)
        self._expected = expected
        steady = Clock(clock_type=ClockType.STEADY_TIME)  # the node may run on sim time, which stands still until the simulator starts
        self.create_timer(self.get_parameter("flush_period_s").value, self.bag.flush, clock=steady)
        # End of run: the simulator's final /diagnostics status. The bag is closed only
        # after the streams have gone quiet too (other topics may still be in flight),
        # so a launcher can let the recorder finish by itself instead of cutting it off.
        # Without that status (recording alone) it runs until it is signalled.
        self.finished = False
        self._end_ns: int | None = None
        self._last_stamp: dict[str, int | None] = {t.name: None for t in topics.SAMPLE_STREAMS}
        self._last_write = time.monotonic()
        intra_process.create_subscription(self, DiagnosticArray, topics.DIAGNOSTICS, self._on_status)
        self.create_timer(0.05, self._check_end, clock=steady)
        # Flow control: how far the bag has got, for a simulator that must not run away from it.
        self._pub_progress = intra_process.create_publisher(self, ClockMessage, topics.RECORDER_PROGRESS)
        self._progress_sent: int | None = None
        self.create_timer(_PROGRESS_PERIOD_S, self._take_and_report, clock=steady)
        self._ready_file = self.get_parameter("ready_file").value
        if self._ready_file:
            self._ready_timer = self.create_timer(0.02, self._check_ready, clock=steady)
        self.get_logger().info(f"recording {len(recorded)} topics to {output} ({self.bag.storage}, compression {self.bag.compression})")

    def _write(self, topic: str, raw: bytes) -> None:
        try:
            stamp = self.bag.write(topic, raw)
            if topic in self._last_stamp:
                self._last_stamp[topic] = stamp
            if stamp > self._newest_ns:
                self._newest_ns = stamp
            if topic in VIEW_SOURCES:
                self._write_views(topic, raw)
        except RecorderError as exc:  # not from a contract publisher: keep it, at its arrival time
            self.get_logger().warning(f"{topic}: {exc}; written at its arrival time", throttle_duration_sec=5.0)
            self.bag.write(topic, raw, self.get_clock().now().nanoseconds)
        self._last_write = time.monotonic()

    def _write_views(self, topic: str, raw: bytes) -> None:
        try:
            views = views_of(topic, raw)
        except MessageError as exc:  # not the contract's message (foreign or broken): it has no views
            self.get_logger().warning(f"{topic}: no views of a message that is not the contract's: {exc}", throttle_duration_sec=5.0)
            return
        for name, stamp, view in views:
            self.bag.write(name, view, stamp)

    def _write_log(self, topic: str, raw: bytes) -> None:
        # Not counted as stream activity (_last_write): a node logging on after the flight
        # must not keep the recorder from closing.
        self.bag.write(topic, raw, self._newest_ns)

    def _take_and_report(self) -> None:
        """Write every message queued on the recorded topics (up to _TAKE_LIMIT each), then say how far the bag has got."""
        for subscription in self._taken:
            intra_process.take_all(subscription, _TAKE_LIMIT)
        self._publish_progress()

    def _publish_progress(self) -> None:
        # The sensor stream stands for all: each take empties the other readers before
        # the sensors' (_take_and_report), so the streams drain together; and it is the one
        # stream every flight has to the end (a detector may go silent mid-flight, and a
        # minimum over its streams would then hold the simulator for good).
        written = self._last_stamp[topics.SENSORS.name]
        if written is not None and written != self._progress_sent:
            self._pub_progress.publish(encode_clock(written))
            self._progress_sent = written

    def _write_on_arrival(self, topic: str, raw: bytes) -> None:
        self.bag.write(topic, raw, self.get_clock().now().nanoseconds)
        self._last_write = time.monotonic()

    def _on_status(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name == "quad_sim" and values.get("outcome", "running") != "running":
                self._end_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec  # the last sample's stamp

    def _incomplete(self) -> list[str]:
        """Per-sample streams that have messages but not yet the last sample's."""
        return [t for t, stamp in self._last_stamp.items() if stamp is not None and stamp < self._end_ns]

    def _check_end(self) -> None:
        # Close once the simulator has ended and the streams are quiet, and every
        # per-sample stream has reached the last sample (a reader may still be
        # draining its queue); give up on that after _GIVE_UP_S of quiet, saying which.
        if self._end_ns is None or self.finished:
            return
        quiet = time.monotonic() - self._last_write
        incomplete = self._incomplete()
        if quiet > _QUIET_S and not incomplete:
            self.get_logger().info("simulation ended and every stream has its last sample; closing the bag")
            self.finished = True
        elif quiet > _GIVE_UP_S:
            self.get_logger().warning(f"simulation ended but {incomplete} stop before its last sample; closing the bag")
            self.finished = True

    def _check_ready(self) -> None:
        # A matched publisher means nothing it publishes from now on is missed.
        if all(self._recorded[t].get_publisher_count() for t in self._expected):
            self._ready_timer.cancel()
            Path(self._ready_file).touch()
            self.get_logger().info(f"all {len(self._expected)} expected topics matched; ready")

    def destroy_node(self) -> None:
        try:
            with _existing(self._closing_file):
                self.bag.close()
            held = self.bag.held_signals
            names = ", ".join(f"{signal.Signals(s).name} x{held.count(s)}" for s in dict.fromkeys(held))
            self.get_logger().info(f"closed {self.bag.path}: {sum(self.bag.counts.values())} messages" + (f" (held during the close: {names})" if held else ""))
        finally:
            super().destroy_node()


@contextmanager
def _existing(path: str):
    """The file `path` (if any) exists for the duration of the block."""
    if not path:
        yield
        return
    marker = Path(path)
    marker.touch()
    try:
        yield
    finally:
        marker.unlink(missing_ok=True)


def _message_class(type_name: str):
    try:
        return topics.message_class(type_name)
    except LookupError as exc:
        raise RecorderError(f"{NODE_NAME}: {exc}") from None


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = RecorderNode


def _stop_requested(_signum, _frame) -> None:
    """SIGINT / SIGTERM in the recorder process: nothing to do here, and no KeyboardInterrupt.

    rclpy's own handler, which calls this one, shuts the context down, which ends
    the spin; then the bag is closed. A KeyboardInterrupt instead would surface
    wherever the main thread is, possibly between the end of the spin and the close
    (the bag is then never closed) or inside it.
    """


def main(args: list[str] | None = None) -> int:
    """Console entry point (``python -m quad_bringup.recorder``)."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, _stop_requested)  # before rclpy.init, which chains its handlers to these
    # The wait-set executor, not the events executor: under load the events executor
    # was seen to leave samples in a reader's cache undispatched (a bag of a 1 s
    # flight stopped at 0.4 s while the writer had every sample acknowledged). The
    # recorder is outside the lockstep loop: its per-message cost slows a flight only
    # through the simulator's max_recorder_lag_s, when the bag falls that far behind.
    return run_node(RecorderNode, args, executor_kind="single")


if __name__ == "__main__":
    sys.exit(main())
