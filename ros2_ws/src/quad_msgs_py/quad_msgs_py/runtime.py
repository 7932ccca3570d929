"""Process entry point shared by every node: executor choice, the Jazzy shutdown pattern, evaluation streams.

The executor is chosen by the ``QUADFT_EXECUTOR`` environment variable:
``events`` (default, ``rclpy.experimental.EventsExecutor``) or ``single``
(``SingleThreadedExecutor``). ``bench/bench_sim_node.py`` measures both; the
events executor is several times faster per message here.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

from quad_msgs_py.throttled import Throttled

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
    from rclpy.task import Future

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
        never = Future()  # spin in the executor's own loop (cheaper per message than spin_once), looking up every 0.1 s
        while rclpy.ok() and not getattr(node, "finished", False):
            try:
                executor.spin_until_future_complete(never, timeout_sec=0.1)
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


class EvaluationStream:
    """Whether to send an evaluation-only per-sample stream (ground truth, residuals, control state).

    Sent every sample when `always` (a recorded run: the bag must be complete),
    otherwise only while a subscription is matched, looked up at most every
    `period_s` of wall time: a lookup costs a few µs, the streams are asked every
    control period, and a new subscriber is served within `period_s` of matching.

    Parameters
    ----------
    publisher : rclpy publisher
        Anything with ``get_subscription_count()``.
    always : bool
        Send regardless of subscribers.
    period_s : float
        Wall time [s] between lookups.
    """

    def __init__(self, publisher, always: bool, period_s: float = 0.05) -> None:
        self._always = always
        self._subscribed = Throttled(lambda: publisher.get_subscription_count() > 0, period_s)

    def wanted(self) -> bool:
        """True when this sample's message should be sent."""
        return self._always or self._subscribed.check()
