"""The live view: a Foxglove WebSocket client connects to ``quad run --foxglove`` and receives the flight.

A minimal client of Foxglove's WebSocket protocol (``foxglove.sdk.v1``: JSON ``serverInfo`` and
``advertise`` text frames, a ``subscribe`` request, binary MessageData frames: opcode 1,
subscription id, log time [ns], the message's CDR bytes), on the standard library, so the test
reads exactly what the Foxglove app reads. The flight waits for the client (``--foxglove-wait``);
every message the client gets must be in the recorded bag, byte for byte, at its stamp.
"""

from __future__ import annotations

import base64
import json
import os
import socket
import struct
import subprocess
import sys
import time
from collections import defaultdict

import pytest
from rosbags.highlevel import AnyReader

from quad_bringup.launcher import die_with_parent
from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

SCENARIO = """\
name: live_view
duration_s: 1.0
seed: 1
controller: switched
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[0.4, 1.0]]
"""
WATCHED = (topics.TF.name, topics.CONTROLLER_INDEX.name, topics.GROUND_TRUTH.name)
# Bounds for a loaded 2-core machine (the flight takes ~15 s idle): they only keep a broken
# server or flight from hanging the test; what the client receives does not depend on them.
CONNECT_TIMEOUT_S = 120.0
FLIGHT_TIMEOUT_S = 300.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Client:
    """A Foxglove WebSocket client: the upgrade handshake, masked text frames out, frames in."""

    def __init__(self, port: int) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=30.0)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(1)
            assert chunk, f"the server closed during the handshake: {head!r}"
            head += chunk
        assert head.startswith(b"HTTP/1.1 101"), head

    def _exact(self, n: int) -> bytes:
        data = b""
        while len(data) < n:
            chunk = self.sock.recv(n - len(data))
            if not chunk:
                raise EOFError("the server closed the connection")
            data += chunk
        return data

    def frame(self) -> tuple[int, bytes]:
        """(opcode, payload) of the next frame from the server (unmasked, unfragmented)."""
        b0, b1 = self._exact(2)
        n = b1 & 0x7F
        if n == 126:
            (n,) = struct.unpack(">H", self._exact(2))
        elif n == 127:
            (n,) = struct.unpack(">Q", self._exact(8))
        return b0 & 0x0F, self._exact(n)

    def send_json(self, value) -> None:
        data, mask = json.dumps(value).encode(), os.urandom(4)
        n = len(data)
        length = bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + struct.pack(">H", n) if n < 65536 else bytes([0x80 | 127]) + struct.pack(">Q", n)
        self.sock.sendall(bytes([0x81]) + length + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))


def connect(port: int, proc) -> Client:
    deadline = time.monotonic() + CONNECT_TIMEOUT_S
    while True:
        try:
            return Client(port)
        except (ConnectionRefusedError, AssertionError, OSError):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, f"nothing listens on {port} after {CONNECT_TIMEOUT_S} s"
            time.sleep(0.2)


def test_a_foxglove_client_receives_the_live_flight_as_the_bag_records_it(tmp_path):
    (tmp_path / "live.yaml").write_text(SCENARIO)
    port = free_port()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "quad_bringup.cli",
            "run",
            str(tmp_path / "live.yaml"),
            "--out",
            str(tmp_path / "run"),
            "--foxglove",
            str(port),
            "--foxglove-wait",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=die_with_parent,
    )
    received = defaultdict(list)
    try:
        client = connect(port, proc)
        channels: dict[str, dict] = {}
        served = {t.name for t in (*topics.ALL_TOPICS, *topics.VIEW_TOPICS)} | {"/rosout"}
        while not served <= set(channels):  # advertised in one message or several
            opcode, payload = client.frame()
            if opcode == 1 and json.loads(payload).get("op") == "advertise":
                channels.update({c["topic"]: c for c in json.loads(payload)["channels"]})
        for name in WATCHED:
            channel = channels[name]
            assert (channel["encoding"], channel["schemaEncoding"]) == ("cdr", "ros2msg") and channel["schema"]
        by_subscription = dict(enumerate(WATCHED, start=1))
        client.send_json({"op": "subscribe", "subscriptions": [{"id": i, "channelId": channels[n]["id"]} for i, n in by_subscription.items()]})
        # The flight starts once we have subscribed (--foxglove-wait); read until the server goes.
        client.sock.settimeout(FLIGHT_TIMEOUT_S)
        while True:
            try:
                opcode, payload = client.frame()
            except (EOFError, ConnectionError):
                break
            if opcode == 8:  # close
                break
            if opcode == 2 and payload[0] == 1:  # binary MessageData
                subscription, log_time = struct.unpack_from("<IQ", payload, 1)
                received[by_subscription[subscription]].append((log_time, payload[13:]))
        out, _ = proc.communicate(timeout=FLIGHT_TIMEOUT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, out

    recorded = defaultdict(set)
    with AnyReader([tmp_path / "run" / "bag"], default_typestore=jazzy_typestore()) as reader:
        for connection, stamp, raw in reader.messages():
            if connection.topic in WATCHED:
                recorded[connection.topic].add((stamp, bytes(raw)))
    for name in WATCHED:
        assert received[name], f"no {name} message reached the client"
        assert set(received[name]) <= recorded[name], name  # byte for byte, at the bag's stamp
    assert {raw[4] for _, raw in received[topics.CONTROLLER_INDEX.name]} == {1, 2}  # the switch was seen live
