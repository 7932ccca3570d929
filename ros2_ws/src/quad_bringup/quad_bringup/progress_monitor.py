"""``quad run``'s progress bar: simulated time, real-time factor and ETA, with faults and switches as they happen.

A small ROS node in the ``quad run`` process, on the launch's own (isolated, loopback-only)
domain, in a thread of its own. It reads what the graph publishes anyway, and publishes
nothing on the flight's topics (no lockstep node waits for it, so it cannot change what a
flight computes):

- ``/quad/recorder/progress``: the stamp of the last sensor sample in the bag, the bar's
  position (tqdm: its rate is the real-time factor, simulated s per wall s, and its ETA is
  the bag's);
- ``/quad/ground_truth/faults``: a line per motor whose condition changes (the simulator's
  fault injection);
- ``/rosout``: the controller's "switched to ..." lines and every warning or error a node
  logs.

The bar follows the bag, so it needs the recorder (every ``quad run`` records).
"""

from __future__ import annotations

import os
import threading
from typing import TextIO

from quad_msgs_py import topics
from quad_msgs_py.conversions import MessageError, diagnostics_to_motor_conditions

_NS_PER_S = 1_000_000_000
_SPIN_S = 0.1  # wall time between looks at the stop request and the launch's domain
_WARN = 30  # rcl_interfaces/Log level WARN and above are shown


class FlightProgress:
    """The progress bar of one launch; :meth:`start` before ``launch.run()``, :meth:`stop` after.

    Parameters
    ----------
    launch : quad_bringup.launcher.Launch
        The launch to follow; its ``domain_id`` is read once it has started.
    duration_s : float
        Simulated duration of the flight [s] (the bar's total).
    stream : text stream
        Where the bar and the event lines go (the terminal's stderr).
    """

    def __init__(self, launch, duration_s: float, stream: TextIO) -> None:
        self._launch = launch
        self._duration_s = float(duration_s)
        self._stream = stream
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="quad-run-progress", daemon=True)
        self._bar = None
        self._kinds: dict[int, str] = {}

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        """End the bar (at the bag's last position) and the node."""
        self._stop.set()
        self._thread.join(timeout=10.0)  # the spin loop looks at the request every _SPIN_S

    def _run(self) -> None:
        while self._launch.domain_id is None:
            if self._stop.wait(_SPIN_S):
                return
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from tqdm import tqdm

        from quad_bringup.recorder import ROSOUT
        from quad_msgs_py.isolation import isolate

        isolate(os.environ)  # the loopback-only profile, as the nodes have it
        context = Context()
        rclpy.init(args=[], context=context, domain_id=self._launch.domain_id)
        self._bar = tqdm(
            total=self._duration_s,
            unit="sim s",
            file=self._stream,
            dynamic_ncols=True,
            leave=True,
            bar_format="{l_bar}{bar}| {n:.2f}/{total:g} s simulated [{elapsed}<{remaining}, {rate_noinv_fmt} = real-time factor]",
        )
        try:
            node = rclpy.create_node("quad_run_progress", context=context)
            for topic, callback in ((topics.RECORDER_PROGRESS, self._on_progress), (topics.FAULT_STATE, self._on_faults), (ROSOUT, self._on_log)):
                node.create_subscription(topics.message_class(topic.type_name), topic.name, callback, topics.rclpy_qos(topic))
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            while not self._stop.is_set() and context.ok():
                executor.spin_once(timeout_sec=_SPIN_S)
            executor.shutdown()
            node.destroy_node()
        finally:
            self._bar.close()
            rclpy.try_shutdown(context=context)

    def _on_progress(self, msg) -> None:
        t = min(self._duration_s, msg.clock.sec + msg.clock.nanosec / _NS_PER_S)
        if t > self._bar.n:
            self._bar.update(t - self._bar.n)

    def _on_faults(self, msg) -> None:
        try:
            kinds = [kind for kind, _, _ in diagnostics_to_motor_conditions(msg)]
        except (MessageError, ValueError):
            return
        t = msg.header.stamp.sec + msg.header.stamp.nanosec / _NS_PER_S
        for motor, kind in enumerate(kinds, start=1):
            before = self._kinds.get(motor, "healthy")
            if kind != before:
                self._bar.write(f"t = {t:.3f} s: motor {motor} {before} -> {kind}", file=self._stream)
            self._kinds[motor] = kind

    def _on_log(self, msg) -> None:
        if msg.level >= _WARN or (msg.name == "quad_control" and "switched to" in msg.msg):
            self._bar.write(f"[{msg.name}] {msg.msg}", file=self._stream)
