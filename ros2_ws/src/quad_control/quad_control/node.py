"""ROS 2 node ``quad_control``: outer velocity loop + chapter-6 switched inner loop.

Thin edge over :class:`quad_control.outer_loop.VelocityLoop` and
:class:`quad_control.inner_loop.InnerLoop`, with gains from the committed gain
files (refused unless they re-certify for the configured vehicle). Every sensor
sample is answered by one rotor command carrying the sample's stamp.

Mode source: with ``mode_source: fdd`` the controller at sample t_k uses the
detector's decision for t_{k-1} -- the newest one that can exist, since the
detector decides on a sample only once its command is out -- and waits for it,
so the flight does not depend on message arrival order. ``healthy_only`` never
switches (the seed's comparison controller).
"""

from __future__ import annotations

import sys
from dataclasses import fields
from pathlib import Path

import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from quad_control.inner_loop import InnerLoop, InnerLoopOptions
from quad_control.outer_loop import VelocityLoop
from quad_control.synthesis.cli import GAINS_DIR
from quad_control.synthesis.gainfile import load_gain_file
from quad_msgs_py import topics
from quad_msgs_py.conversions import MessageError, diagnostics_to_decision, forces_to_joint_state, ns_from_stamp, odometry_to_state, status_message
from quad_msgs_py.runtime import run_node
from quad_sim.errors import ParameterError
from quad_sim.params import VEHICLE_PARAM_RANGES, VehicleParams

NODE_NAME = "quad_control"
NS_PER_S = 1_000_000_000
MODE_SOURCES = ("fdd", "healthy_only")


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
        fixed = dict(read_only=True)
        declare = self.declare_parameter
        declare("inner_design", "ch6_ilom_inner", ParameterDescriptor(description="inner-loop gain file (stem) in gains_dir", **fixed))
        declare("outer_design", "ch6_outer_pi", ParameterDescriptor(description="outer-loop gain file (stem) in gains_dir", **fixed))
        declare("gains_dir", str(GAINS_DIR), ParameterDescriptor(description="directory of the gain files", **fixed))
        declare("mode_source", "fdd", ParameterDescriptor(description="fdd | healthy_only", **fixed))
        declare("reinitialise", True, ParameterDescriptor(description="bumpless re-initialisation (6.61) at each switch", **fixed))
        declare("rotor_lag_compensation_s", 0.05, ParameterDescriptor(description="target rotor time constant [s]; 0 = off", floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0, step=0.0)], **fixed))
        declare("yaw_rate_reference_time_constant_s", 0.25, ParameterDescriptor(description="ILOM r_ref filter [s]; 0 = step", floating_point_range=[FloatingPointRange(from_value=0.0, to_value=10.0, step=0.0)], **fixed))
        declare("lost_motor_probe_n", 0.3, ParameterDescriptor(description="ILOM faulty mode: force [N] still commanded to the lost motor so the detector sees it return; 0 = off", floating_point_range=[FloatingPointRange(from_value=0.0, to_value=2.0, step=0.0)], **fixed))
        declare("reference", "[[0, 0, 0, 0]]", ParameterDescriptor(description="velocity reference [[t, vx, vy, vz], ...] (YAML)", **fixed))
        for field in fields(VehicleParams):
            low, high = VEHICLE_PARAM_RANGES[field.name]
            declare(f"vehicle.{field.name}", field.default, ParameterDescriptor(description="the gain files must be designed for these", floating_point_range=[FloatingPointRange(from_value=low, to_value=high, step=0.0)], **fixed))
        value = lambda name: self.get_parameter(name).value  # noqa: E731
        params = VehicleParams.from_mapping({f.name: value(f"vehicle.{f.name}") for f in fields(VehicleParams)}, source=f"{NODE_NAME} parameters vehicle.*")
        self.mode_source = value("mode_source")
        if self.mode_source not in MODE_SOURCES:
            raise ParameterError(f"{NODE_NAME} parameter 'mode_source' = {self.mode_source!r}: expected one of {list(MODE_SOURCES)}")
        gains = Path(value("gains_dir"))
        inner = load_gain_file(gains / f"{value('inner_design')}.yaml", params)
        outer = load_gain_file(gains / f"{value('outer_design')}.yaml", params)
        lag, tc = value("rotor_lag_compensation_s"), value("yaw_rate_reference_time_constant_s")
        options = InnerLoopOptions(reinitialise=value("reinitialise"), rotor_lag_compensation_s=lag or None, yaw_rate_reference_time_constant_s=tc or None)
        self.inner = InnerLoop(inner, params, options)
        self.outer = VelocityLoop(outer.discrete_controllers["healthy"], params)
        ratio = outer.discrete_controllers["healthy"].dt / self.inner.dt
        if abs(ratio - round(ratio)) > 1e-9:
            raise ParameterError(f"{NODE_NAME}: outer period {outer.discrete_controllers['healthy'].dt} s is not a multiple of the inner {self.inner.dt} s")
        self._outer_every = round(ratio)
        try:
            self.reference = velocity_reference(yaml.safe_load(value("reference")), f"{NODE_NAME} parameter 'reference'")
        except (yaml.YAMLError, TypeError, ValueError) as exc:
            raise ParameterError(f"{NODE_NAME} parameter 'reference': {exc}") from None
        self._probe = value("lost_motor_probe_n")
        self._period_ns = round(self.inner.dt * NS_PER_S)
        self._samples: dict[int, object] = {}
        self._decisions: dict[int, tuple[int, ...]] = {}
        self._setpoint = None
        self._count = 0
        self.switch_log: list[tuple[int, str]] = []
        qos = topics.rclpy_qos
        self._pub = self.create_publisher(JointState, topics.ROTOR_COMMANDS.name, qos(topics.ROTOR_COMMANDS))
        self._pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS.name, qos(topics.DIAGNOSTICS))
        self.create_subscription(Odometry, topics.SENSORS.name, self._on_sensors, qos(topics.SENSORS))
        if self.mode_source == "fdd":
            self.create_subscription(DiagnosticArray, topics.FDD_DECISION.name, self._on_decision, qos(topics.FDD_DECISION))
        self.get_logger().info(f"{inner.name} ({self.inner.problem.value}) + {outer.name}, mode source {self.mode_source}, re-initialisation {options.reinitialise}")

    def _on_sensors(self, msg: Odometry) -> None:
        try:
            self._samples[ns_from_stamp(msg.header.stamp)] = odometry_to_state(msg)
        except MessageError as exc:
            self.get_logger().warn(f"ignored sensor sample: {exc}", throttle_duration_sec=1.0)
            return
        self._drain()

    def _on_decision(self, msg: DiagnosticArray) -> None:
        try:
            faulty, _ = diagnostics_to_decision(msg)
        except MessageError as exc:
            self.get_logger().warn(f"ignored decision: {exc}", throttle_duration_sec=1.0)
            return
        self._decisions[ns_from_stamp(msg.header.stamp)] = faulty
        self._drain()

    def _mode_for(self, stamp: int) -> str | None:
        """The mode for sample `stamp`, or None while its decision (of the previous sample) is awaited."""
        if self.mode_source == "healthy_only" or self._count == 0:
            return "healthy"  # no decision can exist before the first sample is answered
        previous = stamp - self._period_ns
        if previous not in self._decisions:
            return None
        faulty = self._decisions.pop(previous)
        for old in [s for s in self._decisions if s < previous]:
            del self._decisions[old]
        return "faulty" if self.inner.faulty_motor in faulty else "healthy"

    def _drain(self) -> None:
        while self._samples:
            stamp = min(self._samples)
            mode = self._mode_for(stamp)
            if mode is None:
                return
            self._control(stamp, self._samples.pop(stamp), mode)

    def _probed(self, command) -> tuple[float, ...]:
        """Keep commanding the lost motor a little in ILOM's faulty mode.

        The faulty controller has no use for the lost motor and drives it to 0 N;
        a motor commanded 0 N looks the same to the detector whether it works or
        not (residual = delivered - commanded = 0), so its return would never be
        seen and the vehicle would keep spinning on two rotors. A small probe force
        makes the residual -probe while the motor is lost and 0 once it is back.
        """
        forces = list(command.forces)
        if self._probe and command.mode == "faulty" and self.inner.problem.value == "ilom":
            lost = self.inner.faulty_motor - 1
            forces[lost] = max(forces[lost], self._probe)
        return tuple(forces)

    def _control(self, stamp: int, measured, mode: str) -> None:
        if self._count % self._outer_every == 0 or self._setpoint is None:
            self._setpoint = self.outer.step(self.reference(stamp / NS_PER_S), measured[9:12], float(measured[2]))
        before = self.inner.mode
        command = self.inner.step(self._setpoint, measured, mode)
        if command.mode != before:
            self.switch_log.append((stamp, command.mode))
            self.get_logger().info(f"t = {stamp / NS_PER_S:.3f} s: switched to the {command.mode} controller")
        self._count += 1
        self._pub.publish(forces_to_joint_state(self._probed(command), stamp))
        if stamp % NS_PER_S == 0:
            values = {"mode": command.mode, "switches": len(self.switch_log), "samples": self._count}
            self._pub_diag.publish(status_message(NODE_NAME, DiagnosticStatus.OK, "running", values, stamp))


def main(args: list[str] | None = None) -> int:
    """Console entry point (``controller_node``)."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
