"""Conversions between the contract's messages and numpy / plain values.

State vectors use the order of this package's README (Conventions) ``[phi theta psi p q r x y z vx vy vz]``
(rad, rad/s body FLU, m and m/s world). On the wire an ``Odometry`` carries the
orientation as a quaternion and, per REP-105, the twist in the child (body)
frame; :func:`odometry_to_state` rotates the linear velocity back to the world
frame with the message's own orientation, so a state survives the round trip to
rounding error (~1e-16) whatever noise it carries.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from quad_msgs_py.topics import BODY_FRAME, CONTROL_STATE_FIELDS, ROTOR_NAMES, WORLD_FRAME
from quad_msgs_py.vectors import FloatVector

_NS = 1_000_000_000


class MessageError(ValueError):
    """A received message does not follow the contract (names the field and the value)."""


def stamp_from_ns(ns: int) -> Time:
    """``builtin_interfaces/Time`` from integer nanoseconds (>= 0)."""
    sec, nanosec = divmod(int(ns), _NS)
    return Time(sec=sec, nanosec=nanosec)


def ns_from_stamp(stamp: Time) -> int:
    """Integer nanoseconds of a ``builtin_interfaces/Time``."""
    return int(stamp.sec * _NS + stamp.nanosec)  # int(): the message's fields are untyped


def clock_message(ns: int) -> Clock:
    """``rosgraph_msgs/Clock`` at `ns` nanoseconds."""
    return Clock(clock=stamp_from_ns(ns))


def euler_to_quaternion(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of R = Rz(psi) Ry(theta) Rx(phi) [rad]."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
        cf * ct * cp + sf * st * sp,
    )


def quaternion_to_euler(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """ZYX Euler angles (phi, theta, psi) [rad] of a unit quaternion; psi in [-pi, pi]."""
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


def _rotation(phi: float, theta: float, psi: float) -> tuple[tuple[float, float, float], ...]:
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return (
        (ct * cp, cp * st * sf - cf * sp, cf * cp * st + sf * sp),
        (ct * sp, st * sf * sp + cf * cp, cf * st * sp - cp * sf),
        (-st, ct * sf, ct * cf),
    )


def odometry_covariances(variances: FloatVector) -> tuple[np.ndarray, np.ndarray]:
    """Pose and twist covariance arrays (36 each, row-major 6x6) from 12 state variances.

    Velocity variance must be isotropic for the body-frame twist covariance to equal
    the world-frame one; :class:`quad_sim.sensors.NoiseSpec` guarantees it.
    """
    v = np.asarray(variances, dtype=float)
    if v.shape != (12,):
        raise ValueError(f"odometry_covariances: expected 12 variances, got shape {v.shape}")
    pose = np.diag(np.r_[v[6:9], v[0:3]]).ravel()
    twist = np.diag(np.r_[v[9:12], v[3:6]]).ravel()
    return pose, twist


def odometry_fields(state: FloatVector) -> tuple[tuple[float, ...], ...]:
    """``(position, orientation, linear, angular)`` of an ``Odometry`` for a 12-state.

    position (x, y, z) [m] world; orientation quaternion (x, y, z, w); linear the
    velocity in the body frame (R^T v_world) [m/s]; angular (p, q, r) [rad/s].
    """
    phi, theta, psi, p, q, r, x, y, z, vx, vy, vz = np.asarray(state, dtype=float).tolist()
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = _rotation(phi, theta, psi)
    linear = (r00 * vx + r10 * vy + r20 * vz, r01 * vx + r11 * vy + r21 * vz, r02 * vx + r12 * vy + r22 * vz)  # R^T v
    return (x, y, z), euler_to_quaternion(phi, theta, psi), linear, (p, q, r)


def state_from_odometry_fields(
    frames: tuple[str, str],
    position: Sequence[float],
    orientation: Sequence[float],
    linear: Sequence[float],
    angular: Sequence[float],
) -> np.ndarray:
    """12-state (README state order) from an ``Odometry``'s frames and fields (see :func:`odometry_fields`).

    Raises
    ------
    MessageError
        Wrong frames, non-unit or non-finite quaternion, non-finite values.
    """
    if frames != (WORLD_FRAME, BODY_FRAME):
        raise MessageError(f"Odometry frames '{frames[0]}' -> '{frames[1]}': expected '{WORLD_FRAME}' -> '{BODY_FRAME}'")
    ox, oy, oz, ow = orientation
    norm = math.sqrt(ox * ox + oy * oy + oz * oz + ow * ow)
    if not (abs(norm - 1.0) < 1e-6):
        raise MessageError(f"Odometry pose.orientation has norm {norm!r}, expected a unit quaternion")
    phi, theta, psi = quaternion_to_euler(ox, oy, oz, ow)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = _rotation(phi, theta, psi)
    bx, by, bz = linear
    values = [
        phi,
        theta,
        psi,
        *angular,
        *position,
        r00 * bx + r01 * by + r02 * bz,
        r10 * bx + r11 * by + r12 * bz,
        r20 * bx + r21 * by + r22 * bz,  # R v_body
    ]
    # A finite sum means finite values; only a sum that overflowed needs each one checked.
    if not (math.isfinite(sum(values)) or all(map(math.isfinite, values))):
        raise MessageError(f"Odometry carries non-finite values: {values}")
    return np.array(values)


def state_to_odometry(
    state: Sequence[float],
    ns: int,
    covariances: tuple[np.ndarray, np.ndarray] | None = None,
) -> Odometry:
    """``nav_msgs/Odometry`` of a 12-state, stamped `ns` nanoseconds.

    Parameters
    ----------
    state : sequence of 12 float
        README state order.
    ns : int
        Stamp [ns] (simulated time).
    covariances : (pose, twist), optional
        From :func:`odometry_covariances`; zeros when omitted.
    """
    position, orientation, linear, angular = odometry_fields(state)
    msg = Odometry()
    msg.header.stamp = stamp_from_ns(ns)
    msg.header.frame_id = WORLD_FRAME
    msg.child_frame_id = BODY_FRAME
    pose, twist = msg.pose, msg.twist
    pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = position
    o = pose.pose.orientation
    o.x, o.y, o.z, o.w = orientation
    lin, ang = twist.twist.linear, twist.twist.angular
    lin.x, lin.y, lin.z = linear
    ang.x, ang.y, ang.z = angular
    if covariances is not None:
        pose.covariance, twist.covariance = covariances
    return msg


def odometry_to_state(msg: Odometry) -> np.ndarray:
    """12-state (README state order) from an ``Odometry``; see the module note on frames.

    Raises
    ------
    MessageError
        Wrong frames, non-unit or non-finite quaternion.
    """
    o, pos = msg.pose.pose.orientation, msg.pose.pose.position
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return state_from_odometry_fields(
        (msg.header.frame_id, msg.child_frame_id),
        (pos.x, pos.y, pos.z),
        (o.x, o.y, o.z, o.w),
        (lin.x, lin.y, lin.z),
        (ang.x, ang.y, ang.z),
    )


def _joint_state(ns: int, frame: str, names: Sequence[str], position: Sequence[float] = (), effort: Sequence[float] = ()) -> JointState:
    msg = JointState()
    msg.header.stamp = stamp_from_ns(ns)
    msg.header.frame_id = frame
    msg.name = list(names)
    msg.position = [float(v) for v in position]
    msg.effort = [float(v) for v in effort]
    return msg


def forces_to_joint_state(forces: Sequence[float], ns: int) -> JointState:
    """``sensor_msgs/JointState`` with effort = rotor forces f1..f4 [N], stamped `ns`."""
    return _joint_state(ns, BODY_FRAME, ROTOR_NAMES, effort=forces)


def joint_state_to_forces(msg: JointState) -> tuple[float, ...]:
    """Rotor forces f1..f4 [N] from a ``JointState``, ordered by rotor name.

    Names may come in any order (JointState allows it) but must be exactly
    rotor1..rotor4; values are not range-checked here (see
    :func:`quad_sim.validate_rotor_command`).

    Raises
    ------
    MessageError
        Missing, duplicated or unknown names, or effort of the wrong length.
    """
    return forces_by_rotor(list(msg.name), list(msg.effort))


def forces_by_rotor(names: Sequence[str], effort: Sequence[float]) -> tuple[float, ...]:
    """Forces f1..f4 [N] ordered by rotor name from a JointState's ``name`` and ``effort``.

    Raises
    ------
    MessageError
        Missing, duplicated or unknown names, or effort of the wrong length.
    """
    names, effort = list(names), list(effort)
    if len(effort) != len(ROTOR_NAMES):
        raise MessageError(f"JointState.effort has {len(effort)} entries, expected {len(ROTOR_NAMES)} (f1..f4 in N)")
    if names == list(ROTOR_NAMES):
        return tuple(effort)
    if sorted(names) != sorted(ROTOR_NAMES):
        raise MessageError(f"JointState.name = {names}: expected each of {list(ROTOR_NAMES)} once")
    by_name = dict(zip(names, effort))
    return tuple(by_name[n] for n in ROTOR_NAMES)


def control_state_to_joint_state(values: Sequence[float], ns: int) -> JointState:
    """``/quad/control/state`` message: position = `values` in :data:`~quad_msgs_py.topics.CONTROL_STATE_FIELDS` order."""
    if len(values) != len(CONTROL_STATE_FIELDS):
        raise MessageError(f"control state has {len(values)} values, expected {len(CONTROL_STATE_FIELDS)} ({', '.join(CONTROL_STATE_FIELDS)})")
    return _joint_state(ns, WORLD_FRAME, CONTROL_STATE_FIELDS, position=values)


def joint_state_to_control_state(msg: JointState) -> tuple[float, ...]:
    """Values of a ``/quad/control/state`` message in :data:`~quad_msgs_py.topics.CONTROL_STATE_FIELDS` order.

    Raises
    ------
    MessageError
        Names other than the contract's, or a position of the wrong length.
    """
    names, position = list(msg.name), list(msg.position)
    if names != list(CONTROL_STATE_FIELDS) or len(position) != len(names):
        raise MessageError(f"control state JointState.name = {names} with {len(position)} positions: expected {list(CONTROL_STATE_FIELDS)}")
    return tuple(position)


_LEVEL_BY_KIND = {
    "healthy": DiagnosticStatus.OK,
    "loss_of_effectiveness": DiagnosticStatus.WARN,
    "loss_of_control": DiagnosticStatus.ERROR,
    "loss_of_motor": DiagnosticStatus.ERROR,
}


def motor_conditions_to_diagnostics(conditions: Sequence[tuple[str, float, float]], ns: int) -> DiagnosticArray:
    """Per-motor fault condition as a ``DiagnosticArray``.

    Parameters
    ----------
    conditions : sequence of (kind, effectiveness, stuck_force)
        For motors 1..4; kind is a ``quad_sim.FaultKind`` value string.
    ns : int
        Stamp [ns].
    """
    msg = DiagnosticArray()
    msg.header.stamp = stamp_from_ns(ns)
    for index, (kind, effectiveness, stuck_force) in enumerate(conditions, start=1):
        msg.status.append(
            DiagnosticStatus(
                level=_LEVEL_BY_KIND[kind],
                name=f"quad_sim/motor{index}",
                hardware_id=f"M{index}",
                message=kind,
                values=[
                    KeyValue(key="kind", value=kind),
                    KeyValue(key="effectiveness", value=repr(float(effectiveness))),
                    KeyValue(key="stuck_force", value=repr(float(stuck_force))),
                ],
            )
        )
    return msg


def diagnostics_to_motor_conditions(msg: DiagnosticArray) -> tuple[tuple[str, float, float], ...]:
    """Inverse of :func:`motor_conditions_to_diagnostics`, motors 1..4."""
    by_name = {s.name: {kv.key: kv.value for kv in s.values} for s in msg.status}
    try:
        return tuple(
            (v["kind"], float(v["effectiveness"]), float(v["stuck_force"])) for v in (by_name[f"quad_sim/motor{i}"] for i in range(1, len(ROTOR_NAMES) + 1))
        )
    except (KeyError, ValueError) as exc:
        raise MessageError(f"fault-state DiagnosticArray is malformed: {exc!r}") from None


def status_message(node_name: str, level: int, message: str, values: Mapping[str, object], ns: int) -> DiagnosticArray:
    """A one-status ``DiagnosticArray`` describing a node's health."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp_from_ns(ns)
    msg.status.append(
        DiagnosticStatus(
            level=level,
            name=node_name,
            message=message,
            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()],
        )
    )
    return msg


#: One ``DiagnosticStatus`` as plain values: (level 0 OK .. 3 STALE, name, message, hardware_id, ((key, value), ...)).
Status = tuple[int, str, str, str, tuple[tuple[str, str], ...]]
_OK, _ERROR = 0, 2


def residual_text(residual: float) -> str:
    """A residual [N] as the decision's ``residual_n`` value carries it (``repr``: it reads back exactly)."""
    return repr(float(residual))


def decision_statuses(faulty_motors: Sequence[int], residuals: Sequence[float]) -> tuple[Status, ...]:
    """The detector's verdict as status values (layout in the topic table)."""
    faulty = ",".join(map(str, faulty_motors))
    head = (_ERROR if faulty_motors else _OK, "quad_fdd", f"faulty motor(s) {faulty}" if faulty_motors else "healthy", "", (("faulty_motors", faulty),))
    motors = [
        (_ERROR if index in faulty_motors else _OK, f"quad_fdd/motor{index}", "", f"M{index}", (("residual_n", residual_text(residual)),))
        for index, residual in enumerate(residuals, start=1)
    ]
    return (head, *motors)


def decision_from_statuses(statuses: Sequence[Status]) -> tuple[tuple[int, ...], tuple[float, ...]]:
    """(faulty motors, residuals [N]) from the statuses of a decision.

    Raises
    ------
    MessageError
        Missing the ``quad_fdd`` status or a motor's residual.
    """
    by_name = {name: dict(values) for _, name, _, _, values in statuses}
    try:
        text = by_name["quad_fdd"]["faulty_motors"]
        faulty = tuple(int(m) for m in text.split(",")) if text else ()
        residuals = tuple(float(by_name[f"quad_fdd/motor{i}"]["residual_n"]) for i in range(1, len(ROTOR_NAMES) + 1))
    except (KeyError, ValueError) as exc:
        raise MessageError(f"fault-decision DiagnosticArray is malformed: {exc!r}") from None
    return faulty, residuals


def decision_to_diagnostics(faulty_motors: Sequence[int], residuals: Sequence[float], ns: int) -> DiagnosticArray:
    """The detector's verdict as a ``DiagnosticArray`` (layout in the topic table)."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp_from_ns(ns)
    for level, name, message, hardware_id, values in decision_statuses(faulty_motors, residuals):
        msg.status.append(
            DiagnosticStatus(
                level=bytes([level]),
                name=name,
                message=message,
                hardware_id=hardware_id,
                values=[KeyValue(key=k, value=v) for k, v in values],
            )
        )
    return msg


def diagnostics_to_decision(msg: Any) -> tuple[tuple[int, ...], tuple[float, ...]]:
    """(faulty motors, residuals [N]) from a decision ``DiagnosticArray`` (rclpy or rosbags message).

    Raises
    ------
    MessageError
        Missing the ``quad_fdd`` status or a motor's residual.
    """
    return decision_from_statuses([(0, s.name, s.message, s.hardware_id, tuple((kv.key, kv.value) for kv in s.values)) for s in msg.status])
