"""``quad replay BAG``: republish a bag's topics with ``/clock``; ``--through fdd`` re-runs the detector.

Plain replay publishes the recorded CDR bytes unchanged (no deserialisation)
from one node ``quad_replay``, in bag-time order, paced by ``--rate`` (bag
seconds per wall second; ``--fast`` or ``--rate 0``: as fast as possible), with
``--topics`` selection and ``--remap FROM:=TO``. ``/clock`` is always
published (recorded, or synthesised for a bag without it; see
:mod:`quad_bringup.bag_replay`), so nodes with ``use_sim_time`` follow the bag.
Each topic keeps its contract QoS (:mod:`quad_msgs_py.topics`); a topic the
contract does not know gets the QoS the bag offers for it. Any ROS 2 bag whose
message types are installed can be replayed, not only quadft flights.

``--through fdd`` re-runs the detector without ROS on the recorded sensors and
rotor commands (:mod:`quad_bringup.fdd_rerun`) and prints how its decisions
compare with the recorded ones; ``--through fdd-node`` does the same through a
real :class:`quad_fdd.node.FddNode` in this process, fed by the replayed topics.
Parameters: the run's ``params/quad_fdd.yaml`` (or ``--params FILE``), then
``--set NAME=VALUE`` overrides.

A plain replay shows a progress bar on stderr (tqdm: bag seconds published, bag seconds
per wall second, ETA) when stderr is a terminal; ``--progress`` / ``--no-progress`` force
it on or off.

Exit status: 0 replayed / decisions identical, 1 decisions differ (like
``diff``) or the replay failed (no subscribers in time), 2 bad arguments or a
bag that cannot be used, 130 interrupted.

The graph runs on the environment's ``ROS_DOMAIN_ID`` like any ROS tool;
``--isolated`` leases a private domain with localhost-only discovery instead
(as ``quad run`` does). rclpy is imported inside the functions that need it:
the module itself stays importable without ROS.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from collections import Counter
from collections.abc import Callable
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass

from quad_bringup.bag_replay import BagReplayError, ReplayBag, parse_remap, wall_offset_s
from quad_bringup.fdd_rerun import FddParameters, FddRerunError, RecordedRun, Rerun, compare, read_recorded_run, rerun_fdd, resolve_parameters
from quad_msgs_py import topics

NODE_NAME = "quad_replay"
EXIT_DIFFERENT = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
_ACK_TIMEOUT_S = 5.0  # after the last message: wall time allowed for reliable readers to acknowledge
_SPIN_S = 0.05  # longest wait between two looks at the schedule [s]
_FAST_BATCH = 64  # in fast mode, messages between two turns of the executor (in-process subscribers)
_FDD_WINDOW = 200  # fdd-node: sensor samples in flight ahead of the detector's decisions
_QUIET_S = 0.3  # fdd-node: wall time without a new decision that ends the run [s]


class ReplayTimeout(TimeoutError):
    """Subscribers did not appear, or the detector did not answer, in time."""


@dataclass(frozen=True)
class ReplayResult:
    """How a replay went.

    Attributes
    ----------
    messages : int
        Messages published (synthesised ``/clock`` included).
    bag_s : float
        Bag time covered [s].
    wall_s : float
        Wall time from the start of the replay to the last publication [s].
    """

    messages: int
    bag_s: float
    wall_s: float

    @property
    def messages_per_s(self) -> float:
        """Publication rate [messages per wall second]."""
        return self.messages / self.wall_s if self.wall_s > 0 else float("inf")

    @property
    def real_time_factor(self) -> float:
        """Bag seconds replayed per wall second."""
        return self.bag_s / self.wall_s if self.wall_s > 0 else float("inf")


def message_class(type_name: str, bag: ReplayBag):
    """The Python class of ROS 2 interface `type_name` (``pkg/msg/Name``).

    Raises
    ------
    BagReplayError
        Its package is not installed in this environment.
    """
    try:
        return topics.message_class(type_name)
    except LookupError as exc:
        raise BagReplayError(f"{bag.path}: {exc} (cannot publish it)") from None


class Replayer:
    """The node ``quad_replay``: one publisher per replayed topic, raw bytes, paced by a rate factor.

    Parameters
    ----------
    bag : ReplayBag
        What to replay.
    rate : float
        Rate factor (bag seconds per wall second); 0 = as fast as possible.
    context : rclpy.context.Context, optional
        Context of the node (the default context when omitted).

    Raises
    ------
    ValueError
        A negative or non-finite rate.
    BagReplayError
        A message type of the bag is not installed.
    """

    def __init__(self, bag: ReplayBag, rate: float, context=None) -> None:
        from rclpy.exceptions import NameValidationException
        from rclpy.node import Node

        if not (math.isfinite(rate) and rate >= 0):
            raise ValueError(f"rate factor {rate!r}: expected a finite value >= 0 (0 = as fast as possible)")
        self.bag = bag
        self.rate = rate
        classes = {t.row.name: message_class(t.row.type_name, bag) for t in bag.topics}
        self.node = Node(NODE_NAME, context=context)
        self.publishers = {}
        for t in bag.topics:
            try:
                self.publishers[t.row.name] = self.node.create_publisher(classes[t.row.name], t.row.name, topics.rclpy_qos(t.row))
            except NameValidationException as exc:
                self.node.destroy_node()
                raise BagReplayError(f"{bag.path}: cannot publish topic {t.source} as {t.row.name!r}: {' '.join(str(exc).split())}") from None
        self.sent: Counter[str] = Counter()

    def wait_for_subscribers(self, executor, count: int, timeout_s: float) -> None:
        """Spin until every replayed topic has at least `count` matched subscriptions.

        Raises
        ------
        ReplayTimeout
            Not within `timeout_s` wall seconds; the message lists the topics short of readers.
        """
        deadline = time.monotonic() + timeout_s
        while short := sorted(n for n, p in self.publishers.items() if p.get_subscription_count() < count):
            if time.monotonic() > deadline:
                raise ReplayTimeout(f"fewer than {count} subscriber(s) on {short} after {timeout_s:g} s")
            executor.spin_once(timeout_sec=_SPIN_S)

    def run(self, executor, throttle: Callable[[], bool] | None = None, progress: Callable[[float], object] | None = None) -> ReplayResult:
        """Publish the whole bag on schedule, turning `executor` while waiting.

        Parameters
        ----------
        executor : rclpy executor
            Spun between publications (it may hold in-process subscribers).
        throttle : callable, optional
            Publication pauses (spinning) while it returns False, e.g. to keep an
            in-process consumer within its history depth.
        progress : callable, optional
            Called with the bag seconds published so far (since the bag's start) each time
            that advances, after the publication (a progress bar's position).
        """
        start = time.monotonic()
        shown_ns = self.bag.start_ns
        for count, msg in enumerate(self.bag.messages(), start=1):
            due = start + wall_offset_s(msg.stamp_ns, self.bag.start_ns, self.rate)
            while True:
                if throttle is not None and not throttle():
                    executor.spin_once(timeout_sec=_SPIN_S)  # returns as soon as a consumer callback ran
                elif (wait := due - time.monotonic()) > 0:
                    executor.spin_once(timeout_sec=min(wait, _SPIN_S))
                else:
                    break
            self.publishers[msg.topic].publish(msg.raw)
            self.sent[msg.topic] += 1
            if progress is not None and msg.stamp_ns > shown_ns:
                shown_ns = msg.stamp_ns
                progress((shown_ns - self.bag.start_ns) / 1e9)
            if self.rate == 0 and count % _FAST_BATCH == 0:
                executor.spin_once(timeout_sec=0.0)
        wall = time.monotonic() - start
        self._await_acknowledgements()
        return ReplayResult(self.sent.total(), self.bag.span_s, wall)

    def _await_acknowledgements(self) -> None:
        from rclpy.duration import Duration

        deadline = time.monotonic() + _ACK_TIMEOUT_S
        for publisher in self.publishers.values():
            publisher.wait_for_all_acked(Duration(seconds=max(deadline - time.monotonic(), 0.0)))

    def destroy(self) -> None:
        """Destroy the node and its publishers."""
        self.node.destroy_node()


def build_parser() -> argparse.ArgumentParser:
    """The ``quad replay`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="quad replay",
        description=__doc__.split("\n\n")[0].replace("``", ""),
        epilog="Exit status: 0 ok / identical decisions, 1 decisions differ or the replay failed, 2 bad arguments or bag, 130 interrupted.",
    )
    parser.add_argument("bag", help="bag directory (e.g. runs/<name>/bag) or its .mcap file")
    pace = parser.add_mutually_exclusive_group()
    pace.add_argument("--rate", type=float, default=1.0, metavar="FACTOR", help="bag seconds per wall second (default 1; 0 = as fast as possible)")
    pace.add_argument("--fast", action="store_true", help="as fast as possible (same as --rate 0)")
    parser.add_argument("--topics", nargs="+", default=[], metavar="T", help="replay only these topics (default: all; /clock is always replayed)")
    parser.add_argument("--remap", action="append", default=[], metavar="FROM:=TO", help="publish bag topic FROM as TO (repeatable)")
    parser.add_argument("--wait-subscribers", type=int, default=0, metavar="N", help="start once every replayed topic has N matched subscribers")
    parser.add_argument("--wait-timeout", type=float, default=30.0, metavar="S", help="how long to wait for them [s] (default 30)")
    parser.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="a progress bar of bag time (rate = bag s per wall s, ETA) on stderr; default: on when stderr is a terminal",
    )
    parser.add_argument("--isolated", action="store_true", help="run on a private ROS domain, localhost only (default: $ROS_DOMAIN_ID)")
    parser.add_argument(
        "--through",
        choices=("fdd", "fdd-node"),
        help="re-run the detector and compare its decisions with the recorded ones (fdd: ROS-free, exact and fast; fdd-node: a quad_fdd node fed over ROS)",
    )
    parser.add_argument("--params", metavar="FILE", help="detector parameter file (default: params/quad_fdd.yaml of the run, else the node's defaults)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        dest="overrides",
        help="override a detector parameter, e.g. detector.threshold_n=0.5 (repeatable)",
    )
    return parser


def _check_combinations(args: argparse.Namespace) -> str | None:
    """Why the options do not go together, or None."""
    if args.through and (args.topics or args.remap):
        return "--through replays the detector's own topics; --topics and --remap do not apply"
    if (args.params or args.overrides) and not args.through:
        return "--params and --set configure the detector: use them with --through"
    if args.through and args.progress:
        return "--progress: the bar follows a plain replay's bag time; not with --through"
    if args.through == "fdd" and (args.isolated or args.wait_subscribers):
        return "--through fdd runs without ROS; --isolated and --wait-subscribers do not apply"
    if args.wait_subscribers < 0 or not (math.isfinite(args.wait_timeout) and args.wait_timeout >= 0):
        return "--wait-subscribers must be >= 0 and --wait-timeout finite and >= 0"
    if not (math.isfinite(args.rate) and args.rate >= 0):
        return f"--rate {args.rate:g}: expected a finite factor >= 0 (0 = as fast as possible)"
    return None


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``quad replay``; returns the exit status (see the module docstring)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error already printed
        return int(exc.code or 0)
    problem = _check_combinations(args)
    if problem:
        parser.print_usage(sys.stderr)
        print(f"quad replay: {problem}", file=sys.stderr)
        return EXIT_USAGE
    rate = 0.0 if args.fast else args.rate
    try:
        if args.through:
            parameters = resolve_parameters(args.bag, args.params, args.overrides)
            if args.through == "fdd":
                return _report(rerun_fdd(args.bag, parameters))
            recorded = read_recorded_run(args.bag)
            return _with_ros(args.isolated, lambda context: _fdd_node(recorded, parameters, rate, context))
        bag = ReplayBag(args.bag, args.topics, dict(parse_remap(r) for r in args.remap))
        show = args.progress or (args.progress is None and sys.stderr.isatty())
        return _with_ros(args.isolated, lambda context: _replay(bag, rate, args.wait_subscribers, args.wait_timeout, context, show))
    except (BagReplayError, FddRerunError) as exc:
        print(f"quad replay: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ReplayTimeout as exc:
        print(f"quad replay: FAILED: {exc}", file=sys.stderr)
        return 1


def _interrupt(signum, _frame) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def _with_ros(isolated: bool, body: Callable[[object], int]) -> int:
    """Run `body(context)` on a fresh rclpy context (Jazzy shutdown pattern), isolated if asked."""
    import os

    import rclpy
    from rclpy.context import Context
    from rclpy.executors import ExternalShutdownException

    from quad_msgs_py.isolation import isolate, lease_domain_id

    with ExitStack() as stack:
        # rclpy installs no signal handlers for a context other than the default one, so
        # SIGTERM would end the process on the spot: make it stop the replay like Ctrl-C.
        previous = signal.signal(signal.SIGTERM, _interrupt)
        stack.callback(signal.signal, signal.SIGTERM, previous)
        domain = {}
        if isolated:
            isolate(os.environ)  # the loopback-only profile, read by rmw when the context's first node is created
            domain["domain_id"] = stack.enter_context(lease_domain_id()).domain_id
            print(f"quad replay: isolated on ROS_DOMAIN_ID={domain['domain_id']} (loopback only)")
        context = Context()
        rclpy.init(args=[], context=context, **domain)
        try:
            return body(context)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except Exception:
            if context.ok():
                raise
            # a signal shut the context down while a message was being published
        finally:
            rclpy.try_shutdown(context=context)
        print("quad replay: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _replay(bag: ReplayBag, rate: float, wait_subscribers: int, wait_timeout_s: float, context, show_progress: bool = False) -> int:
    from quad_msgs_py.runtime import make_executor

    replayer = Replayer(bag, rate, context=context)
    executor = make_executor(context=context)
    executor.add_node(replayer.node)
    try:
        pace = "as fast as possible" if rate == 0 else f"at {rate:g}x"
        print(f"quad replay: {bag.path}: {bag.message_count} messages on {len(bag.topics)} topics, {bag.span_s:.3f} s of bag time, {pace}")
        if wait_subscribers:
            replayer.wait_for_subscribers(executor, wait_subscribers, wait_timeout_s)
        with _bag_time_bar(bag.span_s, show_progress) as advance:
            result = replayer.run(executor, progress=advance)
        print(
            f"quad replay: published {result.messages} messages in {result.wall_s:.3f} s wall: "
            f"{result.messages_per_s:.0f} msg/s, {result.real_time_factor:.2f} bag s per wall s"
        )
        return 0
    finally:
        executor.shutdown()
        replayer.destroy()


@contextmanager
def _bag_time_bar(span_s: float, show: bool):
    """A tqdm bar of bag seconds on stderr; yields its ``progress(bag_s)`` callback, or None when not `show`."""
    if not show:
        yield None
        return
    from tqdm import tqdm  # lazy: only a terminal (or --progress) needs it

    bar = tqdm(
        total=round(span_s, 3),
        unit="bag s",
        desc="quad replay",
        file=sys.stderr,
        dynamic_ncols=True,
        leave=True,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:g} bag s [{elapsed}<{remaining}, {rate_noinv_fmt}]",
    )
    with bar:

        def advance(bag_s: float) -> None:
            bar.update(min(bag_s, bar.total) - bar.n)

        yield advance


def replay_through_fdd_node(bag_path: str, parameters: FddParameters, rate: float, context) -> Rerun:
    """Replay the detector's inputs into an in-process ``FddNode`` and collect its decisions.

    The node gets `parameters` and ``use_sim_time``; the replay is throttled so
    that no more than a window of samples runs ahead of its decisions (nothing
    is lost, whatever the rate).

    Raises
    ------
    ReplayTimeout
        The node did not connect, or stopped answering, in time.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.parameter import Parameter

    from quad_fdd.node import FddNode
    from quad_msgs_py.conversions import diagnostics_to_decision, ns_from_stamp
    from quad_msgs_py.runtime import make_executor

    bag = ReplayBag(bag_path, (topics.SENSORS.name, topics.ROTOR_COMMANDS.name))
    overrides = [Parameter(name, value=value) for name, value in parameters.values.items()]
    fdd = FddNode(context=context, parameter_overrides=[*overrides, Parameter("use_sim_time", value=True)])
    replayer = Replayer(bag, rate, context=context)
    decisions: dict = {}
    on_decision = lambda m: decisions.__setitem__(ns_from_stamp(m.header.stamp), diagnostics_to_decision(m))  # noqa: E731
    collector = replayer.node.create_subscription(DiagnosticArray, topics.FDD_DECISION.name, on_decision, topics.rclpy_qos(topics.FDD_DECISION))
    executor = make_executor(context=context)
    executor.add_node(fdd)
    executor.add_node(replayer.node)
    try:
        replayer.wait_for_subscribers(executor, 1, 30.0)
        deadline = time.monotonic() + 30.0
        while not collector.get_publisher_count():
            if time.monotonic() > deadline:
                raise ReplayTimeout(f"no publisher of {topics.FDD_DECISION.name} after 30 s")
            executor.spin_once(timeout_sec=_SPIN_S)
        replayer.run(executor, throttle=lambda: replayer.sent[topics.SENSORS.name] - len(decisions) < _FDD_WINDOW)
        _spin_until_quiet(executor, lambda: (len(decisions), fdd.processed), lambda: len(decisions) >= fdd.processed)
        return Rerun(dict(decisions), fdd.rejected)
    finally:
        executor.shutdown()
        fdd.destroy_node()
        replayer.destroy()


def _spin_until_quiet(executor, progress: Callable[[], object], caught_up: Callable[[], bool]) -> None:
    """Spin until `caught_up()` holds and `progress()` has not changed for a quiet period."""
    last, since = progress(), time.monotonic()
    deadline = since + 30.0
    while not (caught_up() and time.monotonic() - since > _QUIET_S):
        if time.monotonic() > deadline:
            raise ReplayTimeout("the detector did not answer every sample within 30 s")
        executor.spin_once(timeout_sec=_SPIN_S)
        if (now := progress()) != last:
            last, since = now, time.monotonic()


def _fdd_node(recorded: RecordedRun, parameters: FddParameters, rate: float, context) -> int:
    rerun = replay_through_fdd_node(recorded.bag, parameters, rate, context)
    return _report(compare(recorded.decisions, rerun, recorded.bag, parameters.source + " (through a quad_fdd node)"))


def _report(comparison) -> int:
    """Print a comparison; its exit status (0 identical, 1 different)."""
    print(comparison.report())
    return 0 if comparison.same else EXIT_DIFFERENT


if __name__ == "__main__":
    sys.exit(main())
