"""Process entry point shared by every node: executor choice, the Jazzy shutdown pattern, evaluation streams.

The executor is chosen by the ``QUADFT_EXECUTOR`` environment variable:
``events`` (default, ``rclpy.experimental.EventsExecutor``) or ``single``
(``SingleThreadedExecutor``). ``bench/bench_sim_node.py`` measures both; the
events executor is several times faster per message here.
"""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from quad_msgs_py.parameters import ParameterSpec, check_parameters
from quad_msgs_py.throttled import Throttled

if TYPE_CHECKING:
    from rclpy.context import Context
    from rclpy.executors import Executor
    from rclpy.node import Node

EXECUTOR_ENV = "QUADFT_EXECUTOR"
EXECUTORS = ("events", "single")
#: Set to a directory: each node process run by :func:`run_node` profiles its spin with cProfile
#: and writes ``<dir>/<node name>.prof`` at its end (benchmarks, ``bench/bench_graph.py --profile``).
PROFILE_ENV = "QUADFT_PROFILE_DIR"
#: Set to a directory: each node process run by :func:`run_node` writes ``<dir>/<node name>.json``,
#: its CPU time and context switches over the spin (``getrusage``, every thread), without a profiler's cost.
RUSAGE_ENV = "QUADFT_RUSAGE_DIR"


class Matched(Protocol):
    """What :class:`EvaluationStream` and :class:`StartGate` ask of a publisher (an rclpy one, or the bus's)."""

    def get_subscription_count(self) -> int: ...


def make_executor(kind: str | None = None, context: Context | None = None) -> Executor:
    """Create the executor named `kind` (default: ``$QUADFT_EXECUTOR`` or ``events``) on `context`."""
    kind = kind or os.environ.get(EXECUTOR_ENV, "events")
    if kind == "events":
        from rclpy.experimental.events_executor import EventsExecutor

        return EventsExecutor(context=context)
    if kind == "single":
        from rclpy.executors import SingleThreadedExecutor

        return SingleThreadedExecutor(context=context)
    raise ValueError(f"{EXECUTOR_ENV}={kind!r}: expected one of {EXECUTORS}")


def declare_parameters(node: Node, table: Mapping[str, ParameterSpec], *, ignore: tuple[str, ...] = ("use_sim_time",)) -> dict[str, Any]:
    """Declare every parameter of `table` on `node` (descriptor with description, range, read-only) and return the checked values.

    rclpy enforces the ranges of scalar numbers itself (an override out of range raises
    its ``InvalidParameterValueException``, which :func:`run_node` reports in one line);
    :func:`quad_msgs_py.parameters.check_parameters` checks the rest (array elements, types).
    """
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    for spec in table.values():
        low = -sys.float_info.max if spec.low is None else spec.low
        high = sys.float_info.max if spec.high is None else spec.high
        ranges: dict[str, list[FloatingPointRange] | list[IntegerRange]] = {}
        if spec.kind is float and (spec.low is not None or spec.high is not None):
            ranges["floating_point_range"] = [FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
        elif spec.kind is int and (spec.low is not None or spec.high is not None):
            ranges["integer_range"] = [IntegerRange(from_value=int(max(low, -(2**63))), to_value=int(min(high, 2**63 - 1)), step=1)]
        default = list(spec.default) if isinstance(spec.default, tuple) else spec.default
        node.declare_parameter(spec.name, default, ParameterDescriptor(description=spec.description, read_only=spec.read_only, **ranges))
    values: dict[str, Any] = {}
    for name, spec in table.items():
        value = node.get_parameter(name).value
        values[name] = list(value) if spec.kind is tuple else value
    return check_parameters(table, values, f"{node.get_name()} parameters", ignore=ignore)


def run_node(factory: Callable[[], Node], args: list[str] | None = None, executor_kind: str | None = None) -> int:
    """Init rclpy, build the node, spin until it finishes or a signal arrives, clean up.

    `factory` builds the node after ``rclpy.init``; a node may define
    ``finished`` (bool property) to stop spinning and ``exit_code`` (int).
    Configuration errors (a ``ValueError`` from the factory, rclpy's parameter
    exceptions, malformed ``--ros-args``) end the process with status 2 and one
    line on stderr. `executor_kind` overrides ``$QUADFT_EXECUTOR`` for this node.
    """
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.executors import ExternalShutdownException
    from rclpy.utilities import try_shutdown

    try:
        rclpy.init(args=args)
    except RuntimeError as exc:  # rclpy's RCLError family: malformed --ros-args, unreadable params file
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    node = None
    executor = None
    try:
        try:
            node = factory()
        except (ValueError, ParameterException) as exc:
            print(f"error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
            return 2
        executor = make_executor(executor_kind)
        executor.add_node(node)
        spin = functools.partial(_spin, node, executor)
        profile_dir, rusage_dir = os.environ.get(PROFILE_ENV), os.environ.get(RUSAGE_ENV)
        if rusage_dir:
            return _measured(spin, Path(rusage_dir) / f"{node.get_name()}.json")
        if profile_dir:
            return _profiled(spin, Path(profile_dir) / f"{node.get_name()}.prof")
        return spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        try_shutdown()


def _spin(node: Node, executor: Executor) -> int:
    """Spin `node` until it finishes or the context is shut down; its exit code."""
    from rclpy.task import Future
    from rclpy.utilities import ok

    # Spin in the executor's own loop (cheaper per message than spin_once), looking up every
    # 0.1 s, on a fresh never-done future each time: rclpy 7.1.6's SingleThreadedExecutor adds a
    # done-callback to the future on every turn, so one future for the whole run grew by
    # ~140 B per message taken (the recorder: +61 MiB per 100 simulated s).
    while ok() and not getattr(node, "finished", False):
        try:
            executor.spin_until_future_complete(Future(), timeout_sec=0.1)
        except Exception:
            if ok():
                raise
            return 0  # a signal shut the context down while a callback was publishing
    return int(getattr(node, "exit_code", 0))


def _measured(spin: Callable[[], int], out: Path) -> int:
    """Run `spin` and write the process's CPU time [s] and context switches over it to `out` (JSON)."""
    import json
    import resource
    import time

    before, t0, main0 = resource.getrusage(resource.RUSAGE_SELF), time.monotonic(), time.thread_time()
    try:
        return spin()
    finally:
        after = resource.getrusage(resource.RUSAGE_SELF)
        usage = {
            "wall_s": time.monotonic() - t0,
            "main_thread_s": time.thread_time() - main0,  # the executor's thread: callbacks and dispatch; the rest is DDS's threads
            "user_s": after.ru_utime - before.ru_utime,
            "system_s": after.ru_stime - before.ru_stime,
            "voluntary_switches": after.ru_nvcsw - before.ru_nvcsw,
            "involuntary_switches": after.ru_nivcsw - before.ru_nivcsw,
        }
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(usage))


def _profiled(spin: Callable[[], int], out: Path) -> int:
    """Run `spin` under cProfile and write its statistics to `out` (also when the spin raises)."""
    import cProfile

    profiler = cProfile.Profile()
    try:
        return profiler.runcall(spin)
    finally:
        out.parent.mkdir(parents=True, exist_ok=True)
        profiler.dump_stats(out)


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

    def __init__(self, publisher: Matched, always: bool, period_s: float = 0.05) -> None:
        self._always = always
        self._subscribed = Throttled(lambda: publisher.get_subscription_count() > 0, period_s)

    def wanted(self) -> bool:
        """True when this sample's message should be sent."""
        return self._always or self._subscribed.check()


class StartGate:
    """Holds a node's first outputs until every reader they must reach is matched.

    Matching is asynchronous and happens on both sides: a subscription may already
    see a publisher whose writer has not yet matched the reader, and a reliable
    message published then is never delivered to it. So a node checks its own
    *publishers*' matched subscription counts before its first message on each: once
    every one has at least its required count the gate stays open. Only *when* the
    first message goes out depends on this, never *what* it holds.

    Parameters
    ----------
    requirements : sequence of (publisher, int)
        Each publisher (anything with ``get_subscription_count()``) and how many
        subscriptions it must have matched.
    """

    def __init__(self, requirements: Iterable[tuple[Matched, int]]) -> None:
        self._requirements = [(p, n) for p, n in requirements if n > 0]
        self._open = not self._requirements

    def is_open(self) -> bool:
        """True once every publisher has had its subscriptions matched (then for good)."""
        if not self._open:
            self._open = all(p.get_subscription_count() >= n for p, n in self._requirements)
        return self._open
