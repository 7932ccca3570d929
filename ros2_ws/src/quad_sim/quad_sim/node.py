"""ROS 2 node ``quad_sim``: the plant simulator behind the topic contract.

Thin edge over :class:`quad_sim.simulation.Simulation`: declares and validates
parameters, converts messages, publishes ``/clock``, sensors, ground truth and
the true fault state, and feeds rotor commands to the core. Topic names, types
and QoS come from :mod:`quad_msgs_py.topics`.

Run it with ``ros2 run quad_sim sim_node --ros-args --params-file FILE`` (or the
``sim_node`` console script). The simulator owns time: it never uses sim time
itself and its timers run on the wall clock.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock as SteadyClock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import decode_rotor_forces, encode_clock, encode_odometry, encode_rotor_forces, peek_stamp_ns
from quad_msgs_py.conversions import (
    MessageError,
    motor_conditions_to_diagnostics,
    odometry_covariances,
    status_message,
)
from quad_msgs_py.graph_guard import ForeignPublisher, GraphGuard, trusted_publishers
from quad_msgs_py.graph_guard import publishers as graph_publishers
from quad_msgs_py.runtime import EvaluationStream, declare_parameters, run_node
from quad_msgs_py.vectors import FloatVector
from quad_sim.errors import ParameterError
from quad_sim.sim_parameters import NODE_NAME, SIM_PARAMETERS, sim_config_from_parameters
from quad_sim.simulation import NS_PER_S, Outcome, RejectReason, Sample, SimConfig, SimMode, Simulation

_START_POLL_S = 0.01  # wall-clock period of the "is the graph connected yet" check
_REJECTION_STATUS_PERIOD_S = 1.0  # at most one /diagnostics status per this wall time for rejected commands
_GUARD_PERIOD_S = 0.25  # steady time between full looks at the guarded topics' publishers


class SimNode(Node):
    """The simulator node; see the module docstring and the package README."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._declare_parameters()
        if self.get_parameter("use_sim_time").value:
            raise ParameterError(f"{NODE_NAME}: use_sim_time must be false: this node is the clock")
        self.sim = Simulation(self._config_from_parameters())
        self.finished = False
        self.exit_code = 0
        self._started = False
        self._last_faults: tuple[tuple[str, float, float], ...] | None = None
        # As tuples once: the encoder would convert the arrays on every sample.
        pose_covariance, twist_covariance = odometry_covariances(self.sim.config.noise.variances())
        self._covariances = (tuple(pose_covariance.tolist()), tuple(twist_covariance.tolist()))
        self._zero_covariances: tuple[FloatVector, FloatVector] | None = None  # ground truth: all-zero covariances
        self._stall_wall_ns = 0
        self._ended_wall: float | None = None
        self._last_rejection_status = -_REJECTION_STATUS_PERIOD_S
        # Started with the rest of the graph, to load while they do, but flying only once the launcher says they are connected.
        self._start_file = Path(self._values["start_file"]) if self._values["start_file"] else None
        self.samples_published = 0

        self._pub_clock = intra_process.create_publisher(self, Clock, topics.CLOCK)
        self._pub_sensors = intra_process.create_publisher(self, Odometry, topics.SENSORS)
        self._pub_truth = intra_process.create_publisher(self, Odometry, topics.GROUND_TRUTH)
        self._pub_forces = intra_process.create_publisher(self, JointState, topics.ROTOR_FORCES)
        self._pub_faults = intra_process.create_publisher(self, DiagnosticArray, topics.FAULT_STATE)
        self._pub_diag = intra_process.create_publisher(self, DiagnosticArray, topics.DIAGNOSTICS)
        # Hot-path messages travel as serialized bytes (quad_msgs_py.cdr): rclpy's message
        # objects cost more per period than the physics.
        self._sub_commands = intra_process.create_subscription(self, JointState, topics.ROTOR_COMMANDS, self._on_command, raw=True)
        # Backpressure from a recorder (max_recorder_lag_s): the bag's progress, and whether a sample waits for it.
        self._max_lag_ns: int = round(self.get_parameter("max_recorder_lag_s").value * NS_PER_S)
        self._recorded_ns = 0  # a bag with nothing in it yet counts as at t = 0
        self._held = False
        self._sub_progress = None
        if self._max_lag_ns:
            self._sub_progress = intra_process.create_subscription(self, Clock, topics.RECORDER_PROGRESS, self._on_recorder_progress, raw=True)
        # Only the graph's own nodes may publish on the topics the vehicle depends on (graph_guard).
        self._trusted = trusted_publishers(self._values["trusted_publishers"], f"{NODE_NAME} parameter 'trusted_publishers'")
        self._guard = GraphGuard(self, self._trusted) if self._trusted else None
        self._reported_foreign: set[tuple[str, str]] = set()
        if self._guard is not None:
            self.create_timer(_GUARD_PERIOD_S, self._watch_graph, clock=SteadyClock(clock_type=ClockType.STEADY_TIME))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        if self.sim.config.mode is SimMode.LOCKSTEP:
            self._timer = self.create_timer(_START_POLL_S, self._lockstep_tick)
        else:
            self._timer = self.create_timer(self._realtime_period(), self._realtime_tick)
        self.get_logger().info(
            f"{self.sim.config.mode.value} simulation, control {self.sim.config.control_rate_hz} Hz, "
            f"physics {self.sim.config.physics_rate_hz} Hz, seed {self.sim.config.seed}, "
            f"{len(self.sim.config.faults.faults)} fault(s); waiting for the graph"
        )

    # -- parameters -------------------------------------------------------------------

    def _declare_parameters(self) -> None:
        self._values = declare_parameters(self, SIM_PARAMETERS)

    def _config_from_parameters(self) -> SimConfig:
        return sim_config_from_parameters(self._values)

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        for param in params:
            if param.name == "use_sim_time" and param.value:
                return SetParametersResult(successful=False, reason="quad_sim is the clock; use_sim_time must stay false")
            if param.name == "realtime_factor" and not (isinstance(param.value, float) and param.value > 0):
                return SetParametersResult(successful=False, reason=f"realtime_factor = {param.value!r}: expected a float > 0")
        if any(p.name == "realtime_factor" for p in params) and self.sim.config.mode is SimMode.REALTIME:
            factor = next(p.value for p in params if p.name == "realtime_factor")
            self._timer.timer_period_ns = round(self.sim.period_ns / factor)
        return SetParametersResult(successful=True)

    def _realtime_period(self) -> float:
        factor: float = self.get_parameter("realtime_factor").value
        return self.sim.period_ns / NS_PER_S / factor

    # -- time stepping ----------------------------------------------------------------

    def _graph_ready(self) -> bool:
        # Matched endpoints, not merely discovered ones: a reliable message published
        # after this is delivered, so nobody misses the first sample.
        publishers = (self._pub_clock, self._pub_truth, self._pub_forces, self._pub_faults, self._pub_diag)
        return (
            self._pub_sensors.get_subscription_count() >= self.get_parameter("wait_for_sensor_subscribers").value
            and self._sub_commands.get_publisher_count() >= self.get_parameter("wait_for_command_publishers").value
            and (not self.get_parameter("wait_for_all_topics").value or all(p.get_subscription_count() for p in publishers))
            and (self._sub_progress is None or self._sub_progress.get_publisher_count() > 0)
            and (not self._start_file or self._start_file.exists())
            and self._trusted_in_graph()
        )

    def _trusted_in_graph(self) -> bool:
        """Every trusted publisher is in the graph (so the latch at the start knows them all)."""
        present = {(e.topic, e.node) for e in graph_publishers(self, [t.topic for t in self._trusted])}
        return all((t.topic, node) in present for t in self._trusted for node in t.nodes)

    def _start(self) -> None:
        self._started = True
        everything = bool(self.get_parameter("wait_for_all_topics").value)
        self._clock_stream, self._truth_stream, self._forces_stream = (
            EvaluationStream(p, everything) for p in (self._pub_clock, self._pub_truth, self._pub_forces)
        )
        self._stall_wall_ns = time.monotonic_ns()
        self._started_wall = time.monotonic()
        if self._guard is not None:
            if self._foreign(self._guard.latch()):
                return  # aborted before t = 0
        self.get_logger().info("graph connected; simulation started")
        self._publish_sample(self.sim.sample())

    def _lockstep_tick(self) -> None:
        if self.finished or self.sim.finished:
            return
        if not self._started:
            if self._graph_ready():
                self._start()
            return
        waited = (time.monotonic_ns() - self._stall_wall_ns) / NS_PER_S
        if waited > self.get_parameter("stall_warning_s").value:
            why = f"the bag is at t = {self._recorded_ns / NS_PER_S:.3f} s (max_recorder_lag_s)" if self._held else "no valid command"
            self.get_logger().warn(
                f"lockstep stalled: {why} for t = {self.sim.stamp_ns / NS_PER_S:.3f} s after {waited:.1f} s wall",
                throttle_duration_sec=5.0,
            )

    def _realtime_tick(self) -> None:
        if self.sim.finished:
            return
        if not self._started:
            if self._graph_ready():
                self._start()
            return
        self._advance()

    def _advance(self) -> None:
        if self.sim.finished:  # aborted meanwhile (a foreign publisher): nothing more is flown
            return
        outcome = self.sim.advance()
        if outcome is Outcome.VEHICLE_LOST:
            self.get_logger().error(self.sim.lost_reason)
            self._publish_status()
            self._finish()
            return
        self._publish_sample(self.sim.sample())
        if outcome is Outcome.COMPLETED:
            wall = self.flight_wall_s
            self.get_logger().info(
                f"simulation completed at t = {self.sim.stamp_ns / NS_PER_S:.3f} s in {wall:.2f} s wall ({self.sim.stamp_ns / NS_PER_S / wall:.2f}x real time)"
            )
            self._publish_status()
            self._finish()

    def _finish(self) -> None:
        # Reliable delivery needs the writer alive until the readers have acknowledged
        # everything (a slow recorder may still be catching up), so poll for the acks,
        # up to linger_s of wall time, before letting the process end. Polling rather
        # than blocking keeps the executor free to deliver to in-process subscribers.
        self._timer.cancel()
        self._ended_wall = time.monotonic()  # the flight's wall time excludes the linger below
        deadline = time.monotonic() + self.get_parameter("linger_s").value
        publishers = (self._pub_clock, self._pub_sensors, self._pub_truth, self._pub_forces, self._pub_faults, self._pub_diag)

        def check() -> None:
            pending = [p.topic_name for p in publishers if not p.wait_for_all_acked(Duration(nanoseconds=0))]
            if pending and time.monotonic() < deadline:
                return
            if pending and self.get_parameter("linger_s").value > 0:
                self.get_logger().warn(f"not every subscriber acknowledged the last messages on {pending} within linger_s")
            self.finished = True
            ack_timer.cancel()

        ack_timer = self.create_timer(_START_POLL_S, check)

    # -- messages ---------------------------------------------------------------------

    def _watch_graph(self) -> None:
        """Look for foreign publishers on every guarded topic (also while the flight waits for a command)."""
        if self._guard is not None and self._started and not self.sim.finished:
            self._foreign(self._guard.check())

    def _foreign(self, found: Sequence[ForeignPublisher]) -> bool:
        """Report publishers not yet reported; in lockstep, any foreign publisher aborts the flight. True once aborted."""
        if self.sim.finished:
            return self.sim.outcome is Outcome.ABORTED
        new = [f for f in found if (f.topic, f.gid) not in self._reported_foreign]
        for f in new:
            self._reported_foreign.add((f.topic, f.gid))
            self.get_logger().error(f"foreign publisher: {f.describe()}")
        if not found or self.sim.config.mode is not SimMode.LOCKSTEP:
            if new:
                self._publish_status()
            return False
        self.sim.abort("foreign publisher(s) on the vehicle's topics: " + "; ".join(f.describe() for f in found))
        self.get_logger().error(
            f"t = {self.sim.stamp_ns / NS_PER_S:.3f} s: {self.sim.abort_reason}; the flight is stopped (lockstep flies on known input only)"
        )
        self._publish_status()
        self._finish()
        return True

    def _on_command(self, raw: bytes) -> None:
        # The graph knows a writer before it is matched with our reader, so a poll before taking the
        # command sees its sender (a subscription's matched count can lag it: seen once in ~50 runs).
        if self._guard is not None and self._started and self._foreign(self._guard.poll()):
            return  # this command may be the foreign publisher's: never applied
        try:
            stamp, forces = decode_rotor_forces(raw)
        except MessageError as exc:
            self.sim.rejected[RejectReason.MALFORMED] += 1
            self._report_rejection(RejectReason.MALFORMED, peek_stamp_ns(raw) or 0, str(exc))
            return
        reason = self.sim.submit(stamp, forces)
        if reason is RejectReason.FINISHED:
            return
        if reason is not None:
            self._report_rejection(reason, stamp, f"forces {list(forces)}")
            return
        self._stall_wall_ns = time.monotonic_ns()
        if self.sim.config.mode is SimMode.LOCKSTEP:
            if self._bag_behind():
                self._held = True  # _on_recorder_progress advances once the bag has caught up
                return
            self._advance()

    def _bag_behind(self) -> bool:
        """The bag is more than max_recorder_lag_s behind the current sample (never, with the lag 0)."""
        return self._max_lag_ns > 0 and self.sim.stamp_ns - self._recorded_ns > self._max_lag_ns

    def _on_recorder_progress(self, raw: bytes) -> None:
        stamp = peek_stamp_ns(raw)
        if stamp is None:
            return
        self._recorded_ns = stamp
        if self._held and not self._bag_behind():
            self._held = False
            self._stall_wall_ns = time.monotonic_ns()
            self._advance()

    def _report_rejection(self, reason: RejectReason, stamp_ns: int, detail: str) -> None:
        self.get_logger().warn(
            f"rejected rotor command stamped {stamp_ns / NS_PER_S:.6f} s at t = {self.sim.stamp_ns / NS_PER_S:.6f} s ({reason.value}): {detail}",
            throttle_duration_sec=1.0,
        )
        # A hostile or broken publisher may send thousands per second: one status per
        # period carries the counters, and the recorder is not swamped.
        now = time.monotonic()
        if now - self._last_rejection_status >= _REJECTION_STATUS_PERIOD_S:
            self._last_rejection_status = now
            self._publish_status()

    def _publish_sample(self, sample: Sample) -> None:
        # Clock, ground truth and delivered forces are for evaluation and sim-time
        # followers only: building and publishing them costs about a quarter of a
        # period, so an unrecorded run sends them only while someone listens. A
        # recorded run (wait_for_all_topics) sends every one unconditionally: with the
        # per-sample check, a CI run under load once recorded /clock with two gaps of
        # 50-80 samples while every other stream was complete (cause not pinned down).
        ns = sample.stamp_ns
        self.samples_published += 1
        if self._clock_stream.wanted():
            self._pub_clock.publish(encode_clock(ns))
        self._pub_sensors.publish(encode_odometry(sample.measured, ns, self._covariances))
        if self._truth_stream.wanted():
            self._pub_truth.publish(encode_odometry(sample.true_state, ns, self._zero_covariances))
        if self._forces_stream.wanted():
            self._pub_forces.publish(encode_rotor_forces(sample.rotor_forces, ns))
        conditions = tuple((s.kind.value, s.effectiveness, s.stuck_force) for s in sample.fault_states)
        if conditions != self._last_faults:
            self._pub_faults.publish(motor_conditions_to_diagnostics(conditions, ns))
            self._last_faults = conditions
        if ns % NS_PER_S == 0:
            self._publish_status()

    @property
    def flight_wall_s(self) -> float:
        """Wall time [s] from the first sample to the last, or to now while flying (0 before the start)."""
        if not self._started:
            return 0.0
        return (self._ended_wall if self._ended_wall is not None else time.monotonic()) - self._started_wall

    def _publish_status(self) -> None:
        sim = self.sim
        rejected = sum(sim.rejected.values())
        foreign = self._guard.seen if self._guard is not None else ()
        if sim.outcome is Outcome.VEHICLE_LOST:
            level, text = DiagnosticStatus.ERROR, f"vehicle lost: {sim.lost_reason}"
        elif sim.outcome is Outcome.ABORTED:
            level, text = DiagnosticStatus.ERROR, f"aborted: {sim.abort_reason}"
        elif foreign:
            level, text = DiagnosticStatus.ERROR, f"{len(foreign)} foreign publisher(s) on the vehicle's topics"
        elif rejected:
            level, text = DiagnosticStatus.WARN, f"{rejected} rotor command(s) rejected"
        else:
            level, text = DiagnosticStatus.OK, sim.outcome.value
        values = {
            "mode": sim.config.mode.value,
            "outcome": sim.outcome.value,
            "sim_time_s": f"{sim.stamp_ns / NS_PER_S:.6f}",
            "samples": self.samples_published,
            "commands_accepted": sim.accepted,
            "commands_rejected": rejected,
            "wall_s": f"{self.flight_wall_s:.3f}",
            "reason": sim.abort_reason or sim.lost_reason,
            "foreign_publishers": "; ".join(f.describe() for f in foreign),
        }
        values.update({f"rejected_{r.value}": sim.rejected[r] for r in RejectReason})
        self._pub_diag.publish(status_message(NODE_NAME, level, text, values, sim.stamp_ns))


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = SimNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``sim_node``)."""
    return run_node(SimNode, args)


if __name__ == "__main__":
    sys.exit(main())
