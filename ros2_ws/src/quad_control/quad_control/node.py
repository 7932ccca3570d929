"""ROS 2 node ``quad_control``: outer velocity loop + switched inner loop (chapter 6 or 7).

Thin edge over :class:`quad_control.flight_controller.FlightController`, with gains
from the committed gain files (refused unless they re-certify for the configured
vehicle). Every sensor sample is answered by one rotor command and one
``/quad/control/state`` message, both carrying the sample's stamp.

Inner loop: a chapter-6 gain file (``ch6_*_inner``) gives the detector-driven
switched H-inf loop; a chapter-7 one (``ch7_*``) the min-switching loop that reads
no decision.

Mode source (chapter 6): with ``mode_source: fdd`` the controller at sample t_k uses
the detector's decision for t_{k-1} -- the newest one that can exist, since the
detector decides on a sample only once its command is out -- and waits for it, so
the flight does not depend on message arrival order. ``healthy_only`` never switches
(the seed's comparison controller).

Fallback: if a sample has waited ``decision_timeout_s`` of *wall* time for its
decision (simulated time stands still in lockstep while the controller waits), the
detector is taken as silent and the chapter-7 ``fallback_design`` flies from then on;
the node says so in its log and on ``/diagnostics`` (level WARN).

Supervision: each switch is checked against the inner design's dwell-time / ADT
certificates; a violation is logged and reported on ``/diagnostics`` (WARN).
"""

from __future__ import annotations

import sys
import time
from dataclasses import fields
from pathlib import Path

import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from quad_control.flight_controller import FlightController
from quad_control.inner_loop import InnerLoop, InnerLoopOptions
from quad_control.min_switching import AUGMENTED_MODEL, MinSwitchingInnerLoop, MinSwitchingOptions, SwitchingRule
from quad_control.outer_loop import VelocityLoop
from quad_control.synthesis.cli import GAINS_DIR
from quad_control.synthesis.gainfile import load_gain_file
from quad_msgs_py import intra_process, topics
from quad_msgs_py.cdr import decode_decision, decode_odometry, encode_joint_state, encode_rotor_forces
from quad_msgs_py.topics import CONTROL_STATE_FIELDS, WORLD_FRAME
from quad_msgs_py.conversions import (
    MessageError, status_message,
)
from quad_msgs_py.runtime import EvaluationStream, run_node
from quad_sim.errors import ParameterError
from quad_sim.params import VEHICLE_PARAM_RANGES, VehicleParams

NODE_NAME = "quad_control"
NS_PER_S = 1_000_000_000
MODE_SOURCES = ("fdd", "healthy_only")
RULES = ("",) + tuple(r.value for r in SwitchingRule)
DEFAULT_FALLBACK = "ch7_switched_hinf_relaxed"


def velocity_reference(steps: list, source: str):
    """Piecewise-constant world velocity reference from ``[[t, vx, vy, vz], ...]`` [s, m/s]."""
    steps = steps or [[0, 0, 0, 0]]
    if not isinstance(steps, list) or any(not isinstance(r, list) or len(r) != 4 for r in steps):
        raise ParameterError(f"{source}: expected a list of rows [t, vx, vy, vz], got {steps!r}")
    rows = sorted((float(r[0]), (float(r[1]), float(r[2]), float(r[3]))) for r in steps)

    def at(t: float) -> tuple[float, float, float]:
        value = (0.0, 0.0, 0.0)
        for start, v in rows:
            if t >= start:
                value = v
        return value

    return at


class ControllerNode(Node):
    """The flight controller node; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._declare_parameters()
        value = lambda name: self.get_parameter(name).value  # noqa: E731
        params = VehicleParams.from_mapping({f.name: value(f"vehicle.{f.name}") for f in fields(VehicleParams)}, source=f"{NODE_NAME} parameters vehicle.*")
        self.mode_source = value("mode_source")
        if self.mode_source not in MODE_SOURCES:
            raise ParameterError(f"{NODE_NAME} parameter 'mode_source' = {self.mode_source!r}: expected one of {list(MODE_SOURCES)}")
        rule = value("switching_rule")
        if rule not in RULES:
            raise ParameterError(f"{NODE_NAME} parameter 'switching_rule' = {rule!r}: expected one of {list(RULES)}")
        gains = Path(value("gains_dir"))
        inner_design = load_gain_file(gains / f"{value('inner_design')}.yaml", params)
        outer = load_gain_file(gains / f"{value('outer_design')}.yaml", params)
        ch7 = MinSwitchingOptions(rule=rule or None)
        if inner_design.model == AUGMENTED_MODEL:
            inner = MinSwitchingInnerLoop(inner_design, params, ch7)
        else:
            lag, tc = value("rotor_lag_compensation_s"), value("yaw_rate_reference_time_constant_s")
            inner = InnerLoop(inner_design, params, InnerLoopOptions(reinitialise=value("reinitialise"), rotor_lag_compensation_s=lag or None, yaw_rate_reference_time_constant_s=tc or None))
        fallback_name = value("fallback_design") if inner.reads_fault_mode and self.mode_source == "fdd" else ""
        fallback = load_gain_file(gains / f"{fallback_name}.yaml", params) if fallback_name else None
        if fallback is not None and fallback.model != AUGMENTED_MODEL:
            raise ParameterError(f"{NODE_NAME} parameter 'fallback_design' = {fallback_name!r}: not a chapter-7 design (model {fallback.model!r})")
        try:
            reference = velocity_reference(yaml.safe_load(value("reference")), f"{NODE_NAME} parameter 'reference'")
        except (yaml.YAMLError, TypeError, ValueError) as exc:
            raise ParameterError(f"{NODE_NAME} parameter 'reference': {exc}") from None
        try:
            self.core = FlightController(
                VelocityLoop(outer.discrete_controllers["healthy"], params), inner, reference, params,
                FlightController.certificate_of(inner_design), fallback, ch7, value("lost_motor_probe_n"),
            )
        except ValueError as exc:
            raise ParameterError(f"{NODE_NAME}: {exc}") from None
        self._timeout_s = value("decision_timeout_s")
        self._period_ns = round(self.core.dt * NS_PER_S)
        self._samples: dict[int, object] = {}
        self._waiting_since: float | None = None
        self._decisions: dict[int, tuple[int, ...]] = {}
        self.switch_log: list[tuple[int, str]] = []
        self._pub = intra_process.create_publisher(self, JointState, topics.ROTOR_COMMANDS)
        self._pub_state = intra_process.create_publisher(self, JointState, topics.CONTROL_STATE)
        self._state_stream = EvaluationStream(self._pub_state, value("always_publish_evaluation"))
        self._pub_diag = intra_process.create_publisher(self, DiagnosticArray, topics.DIAGNOSTICS)
        # Serialized bytes on the hot path (quad_msgs_py.cdr): rclpy's message objects cost more than the controller.
        intra_process.create_subscription(self, Odometry, topics.SENSORS, self._on_sensors, raw=True)
        if self._uses_decisions:
            intra_process.create_subscription(self, DiagnosticArray, topics.FDD_DECISION, self._on_decision, raw=True)
            # Steady clock: in lockstep, simulated time stands still while we wait.
            self.create_timer(0.1, self._check_detector, clock=Clock(clock_type=ClockType.STEADY_TIME))
        source = self.mode_source if inner.reads_fault_mode else "state-dependent rule (no detector)"
        self.get_logger().info(
            f"{inner_design.name} + {outer.name}, mode source {source}, fallback {fallback_name or 'none'}; "
            f"certificate {self.core.supervisor.certificate.describe()}"
        )

    def _declare_parameters(self) -> None:
        fixed = dict(read_only=True)
        declare = self.declare_parameter

        def number(name: str, default: float, low: float, high: float, text: str) -> None:
            declare(name, default, ParameterDescriptor(description=text, floating_point_range=[FloatingPointRange(from_value=low, to_value=high, step=0.0)], **fixed))

        declare("inner_design", "ch6_ilom_inner", ParameterDescriptor(description="inner-loop gain file (stem) in gains_dir: ch6_* (detector-driven) or ch7_* (min-switching)", **fixed))
        declare("outer_design", "ch6_outer_pi", ParameterDescriptor(description="outer-loop gain file (stem) in gains_dir", **fixed))
        declare("gains_dir", str(GAINS_DIR), ParameterDescriptor(description="directory of the gain files", **fixed))
        declare("mode_source", "fdd", ParameterDescriptor(description="chapter 6: fdd | healthy_only", **fixed))
        declare("switching_rule", "", ParameterDescriptor(description="chapter 7 (and the fallback): '' = the design's own, min, relaxed or constant", **fixed))
        declare("fallback_design", DEFAULT_FALLBACK, ParameterDescriptor(description="chapter-7 gain file flown if the detector goes silent; '' = wait for it", **fixed))
        number("decision_timeout_s", 2.0, 0.05, 600.0, "wall seconds a sample may wait for its decision before the fallback flies")
        declare("reinitialise", True, ParameterDescriptor(description="bumpless re-initialisation (6.61) at each switch", **fixed))
        number("rotor_lag_compensation_s", 0.05, 0.0, 1.0, "chapter 6: target rotor time constant [s]; 0 = off (chapter 7 decides itself)")
        number("yaw_rate_reference_time_constant_s", 0.25, 0.0, 10.0, "ILOM r_ref filter [s]; 0 = step")
        number("lost_motor_probe_n", 0.3, 0.0, 2.0, "ILOM faulty mode: force [N] still commanded to the lost motor so the detector sees it return; 0 = off")
        declare("always_publish_evaluation", False, ParameterDescriptor(description="publish the evaluation-only stream every sample even with no subscriber yet (set when recording)", **fixed))
        declare("reference", "[[0, 0, 0, 0]]", ParameterDescriptor(description="velocity reference [[t, vx, vy, vz], ...] (YAML)", **fixed))
        for field in fields(VehicleParams):
            low, high = VEHICLE_PARAM_RANGES[field.name]
            number(f"vehicle.{field.name}", field.default, low, high, "the gain files must be designed for these")

    @property
    def _uses_decisions(self) -> bool:
        return self.mode_source == "fdd" and self.core.reads_fault_mode

    def _on_sensors(self, raw: bytes) -> None:
        try:
            stamp, state = decode_odometry(raw)
            self._samples[stamp] = state
        except MessageError as exc:
            self.get_logger().warn(f"ignored sensor sample: {exc}", throttle_duration_sec=1.0)
            return
        self._drain()

    def _on_decision(self, raw: bytes) -> None:
        try:
            stamp, faulty = decode_decision(raw)
        except MessageError as exc:
            self.get_logger().warn(f"ignored decision: {exc}", throttle_duration_sec=1.0)
            return
        self._decisions[stamp] = faulty
        self._drain()

    def _decision_for(self, stamp: int) -> tuple[int, ...] | None:
        """Faulty motors for sample `stamp`: the decision on the previous sample; None while awaited."""
        if self.mode_source == "healthy_only" or self.core.steps == 0:
            return ()  # no decision can exist before the first sample is answered
        previous = stamp - self._period_ns
        if previous not in self._decisions:
            return None
        faulty = self._decisions.pop(previous)
        for old in [s for s in self._decisions if s < previous]:
            del self._decisions[old]
        return faulty

    def _drain(self) -> None:
        while self._samples:
            stamp = min(self._samples)
            faulty = self._decision_for(stamp) if self.core.reads_fault_mode else ()
            if faulty is None:
                if self._waiting_since is None:
                    self._waiting_since = time.monotonic()
                return
            self._waiting_since = None
            self._control(stamp, self._samples.pop(stamp), faulty)

    def _check_detector(self) -> None:
        """Fall back to the chapter-7 loop once a sample has waited too long for its decision."""
        waited = 0.0 if self._waiting_since is None else time.monotonic() - self._waiting_since
        if waited < self._timeout_s or not self.core.reads_fault_mode:
            return
        stamp = min(self._samples)
        reason = f"no detector decision for t = {(stamp - self._period_ns) / NS_PER_S:.3f} s after {waited:.1f} s wall"
        if self.core.fall_back(stamp / NS_PER_S, reason):
            text = f"{reason}: the detector is silent; falling back to {self.core.design_name} (chapter 7, no detector) for the rest of the flight"
            self.get_logger().warn(text)
            self._publish_status(stamp, DiagnosticStatus.WARN, text)
            self._waiting_since = None
            self._drain()

    def _control(self, stamp: int, measured, faulty: tuple[int, ...]) -> None:
        out = self.core.step(stamp / NS_PER_S, measured, faulty)
        self._pub.publish(encode_rotor_forces(out.forces, stamp))
        if self._state_stream.wanted():
            self._pub_state.publish(encode_joint_state(stamp, CONTROL_STATE_FIELDS, position=out.state, frame=WORLD_FRAME))
        if out.switched:
            self.switch_log.append((stamp, out.mode))
            self.get_logger().info(f"t = {stamp / NS_PER_S:.3f} s: switched to the {out.mode} controller")
        for violation in out.violations:
            self.get_logger().warn(f"switching certificate violated: {violation.message}")
            self._publish_status(stamp, DiagnosticStatus.WARN, violation.message)
        if stamp % NS_PER_S == 0:
            self._publish_status(stamp, DiagnosticStatus.WARN if self.core.supervisor.violations or self.core.fallback_at is not None else DiagnosticStatus.OK, "running")

    def _publish_status(self, stamp: int, level, message: str) -> None:
        core = self.core
        values = {
            "mode": core.inner.mode or "", "inner_design": core.design_name, "yaw_reference": core.yaw_reference,
            "switches": core.switches, "violations": len(core.supervisor.violations), "samples": core.steps,
            "fallback": "" if core.fallback_at is None else f"t = {core.fallback_at:.3f} s: {core.fallback_reason}",
        }
        self._pub_diag.publish(status_message(NODE_NAME, level, message, values, stamp))


#: The node class, for :mod:`quad_bringup.in_process`.
NODE_CLASS = ControllerNode


def main(args: list[str] | None = None) -> int:
    """Console entry point (``controller_node``)."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
