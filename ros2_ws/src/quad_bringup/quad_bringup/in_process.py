"""Run a launch graph in this process: every node on one executor, same parameters, same results.

:class:`InProcessLaunch` takes the :class:`~quad_bringup.launcher.NodeSpec` list the
multi-process :class:`~quad_bringup.launcher.Launch` takes and keeps its contract:
a leased ``ROS_DOMAIN_ID`` with localhost-only discovery (its own rclpy context, so
tests and batch runs in parallel never meet), the nodes with a ``ready_file`` created
and connected before the primary, the primary (the simulator) spun to its end,
nodes that finish by themselves (the recorder) given a grace time, then everything
destroyed. In lockstep the flight is the same sample for sample: each sample is
answered by the same computations whatever carries the messages.

Messages between the nodes go through an intra-process bus
(:mod:`quad_msgs_py.intra_process`, rclpy's missing counterpart of rclcpp's
intra-process communication) unless ``intra_process=False``; every endpoint still
exists in DDS, and messages reach subscribers in other processes over DDS.

Each node module names its class as ``NODE_CLASS``; the class takes
``context=`` and ``parameter_overrides=`` like any rclpy node.
"""

from __future__ import annotations

import importlib
import signal
import time
from pathlib import Path

from quad_bringup.launcher import CONNECT_TIMEOUT_S, LaunchError, LaunchResult, NodeExit, NodeSpec, write_node_params
from quad_msgs_py.testing import GraphTimeout, InProcessGraph, isolated_graph

_GRACE_S = 5.0  # how long nodes that finish by themselves get after the primary


def parameter_overrides(parameters: dict) -> list:
    """rclpy ``Parameter`` objects for a ``ros__parameters`` mapping."""
    from rclpy.parameter import Parameter

    return [Parameter(name, value=value) for name, value in parameters.items()]


class InProcessLaunch:
    """A launch graph spun in this process; :meth:`run` mirrors :meth:`quad_bringup.launcher.Launch.run`.

    Parameters
    ----------
    nodes : list of NodeSpec
    primary : str
        The node whose end ends the run.
    run_dir : Path
        Where the multi-process launch would write ``params/`` and ``logs/`` (the parameters are written too).
    timeout_s : float
        Wall-clock limit [s].
    executor_kind : str, optional
        ``events`` or ``single`` (default ``$QUADFT_EXECUTOR`` or ``events``).
    intra_process : bool, optional
        Carry messages between the nodes on an intra-process bus (default) or over DDS only.
    """

    def __init__(
        self, nodes: list[NodeSpec], primary: str, run_dir: Path, timeout_s: float, executor_kind: str | None = None, intra_process: bool = True
    ) -> None:
        if primary not in {n.name for n in nodes}:
            raise ValueError(f"primary node {primary!r} is not among {[n.name for n in nodes]}")
        self.nodes, self.primary, self.run_dir = nodes, primary, Path(run_dir)
        self.timeout_s, self.executor_kind, self.intra_process = timeout_s, executor_kind, intra_process
        self.instances: dict[str, object] = {}
        self._stop_signal: int | None = None
        self._t0 = time.monotonic()
        self.aborted: NodeExit | None = None
        self.timed_out = False

    def run(self) -> LaunchResult:
        """Create, spin and destroy the graph; SIGINT/SIGTERM stop it cleanly."""
        self._t0 = t0 = time.monotonic()
        previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
        for s in previous:
            signal.signal(s, self._on_signal)
        try:
            # The test graphs' own setup and teardown: leased domain, own context, bus.
            with isolated_graph(self.executor_kind, self.intra_process) as graph:
                self._spin(graph)
                domain_id = graph.domain_id
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
        codes = {name: int(getattr(node, "exit_code", 0)) for name, node in self.instances.items()}
        exits = () if self.aborted is None else (self.aborted,)
        return LaunchResult(
            codes,
            time.monotonic() - t0,
            domain_id,
            interrupted=self._stop_signal is not None,
            exits=exits,
            aborted=self.aborted,
            timed_out=self.timed_out,
        )

    def _on_signal(self, signum, _frame) -> None:
        self._stop_signal = signum

    def _spin(self, graph: InProcessGraph) -> None:
        for spec in sorted(self.nodes, key=lambda n: n.name == self.primary):  # the primary last
            if spec.name == self.primary:
                connected = lambda: all(Path(n.ready_file).exists() for n in self.nodes if n.ready_file)  # noqa: E731
                self._spin_until(graph, connected, time.monotonic() + CONNECT_TIMEOUT_S, "connected")
                if spec.start_file:  # created here with the rest of the graph connected: it may start at once
                    Path(spec.start_file).touch()
            self.instances[spec.name] = self._create(spec, graph.context)
            graph.add(self.instances[spec.name])
        deadline = time.monotonic() + self.timeout_s  # --timeout bounds the flight, not the start-up
        primary = self.instances[self.primary]
        if not self._spin_until(graph, lambda: getattr(primary, "finished", False), deadline, "finished", fail=False):
            self.timed_out = True
            return
        if self._stop_signal is None and int(getattr(primary, "exit_code", 0)) != 0:
            self.aborted = NodeExit(self.primary, int(primary.exit_code), time.monotonic() - self._t0)
            return
        finishing = [self.instances[n.name] for n in self.nodes if n.finishes_itself]
        if self._stop_signal is None and finishing:
            grace = min(deadline, time.monotonic() + _GRACE_S)
            self._spin_until(graph, lambda: all(getattr(n, "finished", False) for n in finishing), grace, "drained", fail=False)

    def _create(self, spec: NodeSpec, context):
        module = importlib.import_module(spec.module)
        factory = getattr(module, "NODE_CLASS", None)
        if factory is None:
            raise LaunchError(f"node '{spec.name}': module {spec.module} defines no NODE_CLASS to run in-process")
        write_node_params(self.run_dir, spec)
        try:
            return factory(context=context, parameter_overrides=parameter_overrides(spec.parameters))
        except ValueError as exc:
            raise LaunchError(f"node '{spec.name}' refused its parameters: {exc}") from None

    def _spin_until(self, graph: InProcessGraph, predicate, deadline: float, what: str, fail: bool = True) -> bool:
        """Spin until `predicate` (or a signal); False when the deadline passed first (a LaunchError if `fail`)."""
        try:
            graph.spin_until(lambda: predicate() or self._stop_signal is not None, max(0.0, deadline - time.monotonic()))
        except GraphTimeout:
            if fail:
                raise LaunchError(f"in-process graph not {what} within the time limit ({self.timeout_s:.0f} s wall)") from None
            return False
        return True
