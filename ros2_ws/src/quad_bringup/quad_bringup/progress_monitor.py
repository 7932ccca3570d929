"""``quad run``'s progress bar: simulated time, real-time factor and ETA, with faults and switches as they happen.

:class:`ProgressNode` is a small ROS node on the flight's (isolated, loopback-only) domain. It
reads what the graph publishes anyway, and publishes nothing on the flight's topics (no
lockstep node waits for it, so it cannot change what a flight computes):

- ``/quad/recorder/progress``: the stamp of the last sensor sample in the bag, the bar's
  position (tqdm: its rate is the real-time factor, simulated s per wall s, and its ETA is
  the bag's);
- ``/quad/ground_truth/faults``: a line per motor whose condition changes (the simulator's
  fault injection);
- ``/rosout``: the controller's "switched to ..." lines and every warning or error a node
  logs.

Where it runs: beside a graph of node processes, :class:`FlightProgress` spins it in a thread
of the ``quad run`` process on a context of its own; with ``--in-process`` it is one more node
of the in-process graph (:func:`progress_node`, spun by the flight's executor, its inputs on
the intra-process bus). The bar follows the bag, so it needs the recorder (every ``quad run``
records).
"""

from __future__ import annotations

import os
import sys
import threading
from typing import TextIO

from rclpy.node import Node

from quad_bringup.launcher import NodeSpec
from quad_msgs_py import intra_process, topics
from quad_msgs_py.conversions import MessageError, diagnostics_to_motor_conditions
from quad_msgs_py.parameters import ParameterSpec, parameter_table
from quad_msgs_py.runtime import declare_parameters

NODE_NAME = "quad_run_progress"
_NS_PER_S = 1_000_000_000
_SPIN_S = 0.1  # wall time between looks at the stop request and the launch's domain
_WARN = 30  # rcl_interfaces/Log level WARN and above are shown
_BAR_FORMAT = "{l_bar}{bar}| {n:.2f}/{total:g} s simulated [{elapsed}<{remaining}, {rate_noinv_fmt} = real-time factor]"

#: Parameters of :class:`ProgressNode`.
PROGRESS_PARAMETERS = parameter_table([ParameterSpec("duration_s", 1.0, "simulated duration of the flight [s]: the bar's total", 0.0, 1e6)])


class ProgressNode(Node):
    """The bar and its event lines on `stream` (default: ``sys.stderr`` when the node is made); see the module docstring.

    Parameters
    ----------
    stream : text stream, optional
        Where the bar and the event lines go (the terminal's stderr).
    **kwargs
        rclpy ``Node`` options (``context=``, ``parameter_overrides=``: ``duration_s`` [s], the bar's total).
    """

    def __init__(self, *, stream: TextIO | None = None, **kwargs) -> None:
        from tqdm import tqdm  # lazy: only a shown bar needs it

        from quad_bringup.recorder import ROSOUT

        super().__init__(NODE_NAME, **kwargs)
        self._duration_s = float(declare_parameters(self, PROGRESS_PARAMETERS)["duration_s"])
        self._stream = sys.stderr if stream is None else stream
        self._kinds: dict[int, str] = {}
        self._bar = tqdm(total=self._duration_s, unit="sim s", file=self._stream, dynamic_ncols=True, leave=True, bar_format=_BAR_FORMAT)
        for topic, callback in ((topics.RECORDER_PROGRESS, self._on_progress), (topics.FAULT_STATE, self._on_faults), (ROSOUT, self._on_log)):
            intra_process.create_subscription(self, topics.message_class(topic.type_name), topic, callback)

    def destroy_node(self) -> None:
        """End the bar (at the bag's last position), then the node."""
        self._bar.close()
        super().destroy_node()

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


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = ProgressNode


def progress_node(duration_s: float) -> NodeSpec:
    """The bar as a node of an in-process graph (:class:`quad_bringup.in_process.InProcessLaunch`), `duration_s` [s] simulated."""
    return NodeSpec(NODE_NAME, __name__, {"duration_s": float(duration_s)})


class FlightProgress:
    """The bar beside a graph of node processes; :meth:`start` before ``launch.run()``, :meth:`stop` after.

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

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        """End the bar and the node."""
        self._stop.set()
        self._thread.join(timeout=10.0)  # the spin loop looks at the request every _SPIN_S

    def _run(self) -> None:
        while self._launch.domain_id is None:
            if self._stop.wait(_SPIN_S):
                return
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter

        from quad_msgs_py.isolation import isolate

        isolate(os.environ)  # the loopback-only profile, as the nodes have it
        context = Context()
        rclpy.init(args=[], context=context, domain_id=self._launch.domain_id)
        try:
            node = ProgressNode(context=context, parameter_overrides=[Parameter("duration_s", value=self._duration_s)], stream=self._stream)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            try:
                while not self._stop.is_set() and context.ok():
                    executor.spin_once(timeout_sec=_SPIN_S)
            finally:
                executor.shutdown()
                node.destroy_node()
        finally:
            rclpy.try_shutdown(context=context)
