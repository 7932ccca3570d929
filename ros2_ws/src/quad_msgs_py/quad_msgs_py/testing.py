"""A graph with every node spun in one process: for tests, and under the in-process launch.

Usage::

    with isolated_graph() as graph:
        sim = SimNode(context=graph.context, parameter_overrides=[...])
        graph.add(sim, probe)
        graph.spin_until(lambda: sim.finished, timeout_s=30)

Each graph gets its own rclpy context on a leased ROS domain id, its DDS
transport bound to loopback (:mod:`quad_msgs_py.isolation`), so tests running in
parallel never see each other. Fast DDS reads its profile once per process, with the
first participant (first node); a participant created earlier in the process without
the isolation settings would leave every later one on the default transport, so the
first :meth:`InProcessGraph.add` checks this process's UDP sockets and raises
:class:`NotIsolatedError` if any is bound beyond loopback.
``isolated_graph(intra_process=True)`` installs an intra-process bus
(:mod:`quad_msgs_py.intra_process`) on the context; create the nodes after entering
the context. :class:`quad_bringup.in_process.InProcessLaunch` runs its graphs on it.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from quad_msgs_py.intra_process import install_bus, spin_once, uninstall_bus
from quad_msgs_py.isolation import PROFILE_FILE, isolate, lease_domain_id, loopback_violations
from quad_msgs_py.runtime import make_executor

if TYPE_CHECKING:
    from rclpy.context import Context
    from rclpy.node import Node


class GraphTimeout(TimeoutError):
    """A graph did not reach the awaited condition in time."""


class NotIsolatedError(RuntimeError):
    """This process holds UDP sockets bound beyond loopback: its DDS transport is not the isolation profile."""


class InProcessGraph:
    """Nodes sharing one context and one executor."""

    def __init__(self, context: Context, domain_id: int, executor_kind: str | None, intra_process: bool = False) -> None:
        self.context = context
        self.domain_id = domain_id
        self.executor = make_executor(executor_kind, context=context)
        self.bus = install_bus(context) if intra_process else None
        self._nodes: list[Node] = []
        self._checked = False

    def add(self, *nodes: Node) -> None:
        """Spin `nodes` with the graph; the first call checks the process's sockets (see the module doc)."""
        for node in nodes:
            self.executor.add_node(node)
            self._nodes.append(node)
        if nodes and not self._checked:  # the participant exists once a node does
            self._checked = True
            violations = [s for s in loopback_violations(os.getpid()) if s.protocol.startswith("udp")]  # DDS's
            if violations:
                raise NotIsolatedError(
                    f"graph on domain {self.domain_id}: this process has UDP sockets bound beyond loopback "
                    f"{[f'{s.protocol} {s.address}:{s.port}' for s in violations]}; a DDS participant was created "
                    f"before the isolation settings (profile {PROFILE_FILE}) were in the environment"
                )

    def spin_until(self, predicate: Callable[[], bool], timeout_s: float) -> None:
        """Spin until `predicate()` holds; raise :class:`GraphTimeout` after `timeout_s` wall seconds."""
        deadline = time.monotonic() + timeout_s
        while not predicate():
            if time.monotonic() > deadline:
                raise GraphTimeout(f"graph on domain {self.domain_id}: condition not met within {timeout_s} s")
            spin_once(self.executor, self.bus, 0.05)

    def close(self) -> None:
        self.executor.shutdown()
        uninstall_bus(self.context)
        for node in self._nodes:
            node.destroy_node()


@contextmanager
def isolated_graph(executor_kind: str | None = None, intra_process: bool = False) -> Iterator[InProcessGraph]:
    """An :class:`InProcessGraph` on its own context and domain; everything torn down on exit."""
    import rclpy
    from rclpy.context import Context
    from rclpy.utilities import try_shutdown

    isolate(os.environ)  # read by rcl and Fast DDS when the context's first node creates the participant
    with lease_domain_id() as lease:
        context = Context()
        rclpy.init(context=context, domain_id=lease.domain_id)
        graph = InProcessGraph(context, lease.domain_id, executor_kind, intra_process)
        try:
            yield graph
        finally:
            graph.close()
            try_shutdown(context=context)
