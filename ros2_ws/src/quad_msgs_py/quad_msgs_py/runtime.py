"""Process entry point shared by every node: executor choice and the Jazzy shutdown pattern.

The executor is chosen by the ``QUADFT_EXECUTOR`` environment variable:
``events`` (default, ``rclpy.experimental.EventsExecutor``) or ``single``
(``SingleThreadedExecutor``). ``bench/bench_sim_node.py`` measures both; the
events executor is several times faster per message here.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

EXECUTOR_ENV = "QUADFT_EXECUTOR"
EXECUTORS = ("events", "single")


def make_executor(kind: str | None = None, context=None):
    """Create the executor named `kind` (default: ``$QUADFT_EXECUTOR`` or ``events``) on `context`."""
    kind = kind or os.environ.get(EXECUTOR_ENV, "events")
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    if kind == "single":
        from rclpy.executors import SingleThreadedExecutor

        return SingleThreadedExecutor(context=context)
    raise ValueError(f"{EXECUTOR_ENV}={kind!r}: expected one of {EXECUTORS}")


def run_node(factory: Callable[[], object], args: list[str] | None = None, executor_kind: str | None = None) -> int:
    """Init rclpy, build the node, spin until it finishes or a signal arrives, clean up.

    `factory` builds the node after ``rclpy.init``; a node may define
    ``finished`` (bool property) to stop spinning and ``exit_code`` (int).
    Configuration errors raised by the factory (``ValueError``) end the process
    with status 2 and the message on stderr. `executor_kind` overrides
    ``$QUADFT_EXECUTOR`` for this node.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=args)
    node = None
    executor = None
    try:
        try:
            node = factory()
        except ValueError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        executor = make_executor(executor_kind)
        executor.add_node(node)
        while rclpy.ok() and not getattr(node, "finished", False):
            try:
                executor.spin_once(timeout_sec=0.1)
            except Exception:
                if rclpy.ok():
                    raise
                return 0  # a signal shut the context down while a callback was publishing
        return int(getattr(node, "exit_code", 0))
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
