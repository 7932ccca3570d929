"""Bag recording with rosbags: every contract topic, stamped with simulated time.

:class:`BagRecorder` is the ROS-free core (rosbags ``Writer``; MCAP by default,
sqlite3 on request). :class:`RecorderNode` subscribes to every topic of
:data:`quad_msgs_py.topics.ALL_TOPICS` with ``raw=True`` and hands the CDR bytes
over unchanged: no deserialisation on the hot path. Each message is written at
its own stamp (``header.stamp``, or the clock value for ``/clock``): every
contract message begins with one, so the bag's time axis is simulated time and
two runs of one scenario give identical bags.
"""

from __future__ import annotations

import struct
import sys
import time
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosbags.rosbag2 import StoragePlugin, Writer

from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore, offered_qos
from quad_msgs_py.runtime import run_node

NODE_NAME = "recorder"
_QUIET_S = 0.5  # wall time without a message after the simulator's end before closing
_STAMP = struct.Struct("<iI")  # builtin_interfaces/Time right after the 4-byte CDR_LE encapsulation header


class RecorderError(ValueError):
    """The bag cannot be written (exists, bad storage, unwritable path)."""


def stamp_ns_of(raw: bytes) -> int:
    """Simulated time [ns] of a serialized contract message (its leading Time)."""
    if len(raw) < 12 or raw[1] != 1:  # byte 1: 0x01 = CDR little-endian
        raise RecorderError(f"message of {len(raw)} bytes is not little-endian CDR with a leading stamp")
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    return sec * 1_000_000_000 + nanosec


class BagRecorder:
    """Writes raw CDR messages of the contract topics to a rosbag2 bag.

    Parameters
    ----------
    path : path-like
        Bag directory to create.
    storage : str
        ``"mcap"`` (default) or ``"sqlite3"``.
    overwrite : bool
        Replace an existing bag instead of refusing.
    """

    def __init__(self, path: str | Path, storage: str = "mcap", overwrite: bool = False) -> None:
        self.path = Path(path)
        plugins = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
        if storage not in plugins:
            raise RecorderError(f"recorder storage {storage!r}: expected one of {sorted(plugins)}")
        if self.path.exists():
            if not overwrite:
                raise RecorderError(f"{self.path}: a bag already exists there (set overwrite to replace it)")
            import shutil

            shutil.rmtree(self.path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = Writer(self.path, version=9, storage_plugin=plugins[storage])
        self._writer.open()
        store = jazzy_typestore()
        self._connections = {
            t.name: self._writer.add_connection(t.name, t.type_name, typestore=store, offered_qos_profiles=[offered_qos(t)])
            for t in topics.ALL_TOPICS
        }
        self.counts = {t.name: 0 for t in topics.ALL_TOPICS}
        self._open = True

    def write(self, topic: str, raw: bytes) -> None:
        """Append one serialized message of `topic` at its own stamp."""
        self._writer.write(self._connections[topic], stamp_ns_of(raw), raw)
        self.counts[topic] += 1

    def close(self) -> None:
        """Finish the bag (metadata.yaml, index); idempotent."""
        if self._open:
            self._open = False
            self._writer.close()


class RecorderNode(Node):
    """Records every contract topic until shut down (SIGINT/SIGTERM close the bag cleanly)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.declare_parameter("output", "", ParameterDescriptor(description="bag directory to create", read_only=True))
        self.declare_parameter("storage", "mcap", ParameterDescriptor(description="mcap | sqlite3", read_only=True))
        self.declare_parameter("overwrite", False, ParameterDescriptor(description="replace an existing bag", read_only=True))
        self.declare_parameter("expected_topics", [""], ParameterDescriptor(description="topics whose publishers must be matched before ready_file is written", read_only=True))
        self.declare_parameter("ready_file", "", ParameterDescriptor(description="file created once every expected topic has a matched publisher (for a launcher)", read_only=True))
        output = self.get_parameter("output").value
        if not output:
            raise RecorderError(f"{NODE_NAME}: parameter 'output' (bag directory) is required")
        self.bag = BagRecorder(output, self.get_parameter("storage").value, self.get_parameter("overwrite").value)
        self._recorded = {}
        for topic in topics.ALL_TOPICS:
            msg_type = _message_class(topic.type_name)
            self._recorded[topic.name] = self.create_subscription(msg_type, topic.name, lambda raw, name=topic.name: self._write(name, raw), topics.rclpy_qos(topic), raw=True)
        expected = [t for t in self.get_parameter("expected_topics").value if t]
        unknown = sorted(set(expected) - set(self._recorded))
        if unknown:
            raise RecorderError(f"{NODE_NAME}: expected_topics {unknown} are not contract topics")
        self._expected = expected
        # End of run: the simulator's final /diagnostics status. The bag is closed only
        # after the streams have gone quiet too (other topics may still be in flight),
        # so a launcher can let the recorder finish by itself instead of cutting it off.
        self.finished = False
        self._end_seen = False
        self._last_write = time.monotonic()
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS.name, self._on_status, topics.rclpy_qos(topics.DIAGNOSTICS))
        self._drain_timer = self.create_timer(0.05, self._check_end, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._ready_file = self.get_parameter("ready_file").value
        if self._ready_file:
            # A steady clock: the node runs on sim time, which stands still until the simulator starts.
            self._ready_timer = self.create_timer(0.02, self._check_ready, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"recording {len(topics.ALL_TOPICS)} topics to {output}")

    def _write(self, topic: str, raw: bytes) -> None:
        self.bag.write(topic, raw)
        self._last_write = time.monotonic()

    def _on_status(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name == "quad_sim" and values.get("outcome", "running") != "running":
                self._end_seen = True

    def _check_end(self) -> None:
        if self._end_seen and time.monotonic() - self._last_write > _QUIET_S:
            self.get_logger().info("simulation ended and the streams are quiet; closing the bag")
            self.finished = True

    def _check_ready(self) -> None:
        # A matched publisher means nothing it publishes from now on is missed.
        if all(self._recorded[t].get_publisher_count() for t in self._expected):
            self._ready_timer.cancel()
            Path(self._ready_file).touch()
            self.get_logger().info(f"all {len(self._expected)} expected topics matched; ready")

    def destroy_node(self) -> None:
        self.bag.close()
        super().destroy_node()


def _message_class(type_name: str):
    package, _, name = type_name.split("/")
    module = __import__(f"{package}.msg", fromlist=[name])
    return getattr(module, name)


def main(args: list[str] | None = None) -> int:
    """Console entry point (``recorder_node``)."""
    # The wait-set executor, not the events executor: under load the events executor
    # was seen to leave samples in a reader's cache undispatched (a bag of a 1 s
    # flight stopped at 0.4 s while the writer had every sample acknowledged). The
    # recorder is outside the lockstep loop, so its per-message cost slows nothing.
    return run_node(RecorderNode, args, executor_kind="single")


if __name__ == "__main__":
    sys.exit(main())
