"""The topic contract: names, message types, QoS, frames and units of every topic.

This table is the single source of truth (its README mirrors it and a test keeps
the two equal). Nodes take topic names from here and nothing else hard-codes a
topic string. Only standard ``common_interfaces`` messages are used.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rclpy.qos import QoSProfile

WORLD_FRAME = "world"  # REP-103 ENU-like, z up, gravity along -z (the seed's inertial frame)
BODY_FRAME = "base_link"  # body FLU: x forward (M1), y left (M4), z up
ROTOR_NAMES = ("rotor1", "rotor2", "rotor3", "rotor4")  # M1 front, M2 right, M3 rear, M4 left


class Reliability(Enum):
    RELIABLE = "reliable"
    BEST_EFFORT = "best_effort"


class Durability(Enum):
    VOLATILE = "volatile"
    TRANSIENT_LOCAL = "transient_local"


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile (history KEEP_LAST with `depth`), independent of rclpy."""

    reliability: Reliability = Reliability.RELIABLE
    durability: Durability = Durability.VOLATILE
    depth: int = 10

    def describe(self) -> str:
        """Short text for the topic table."""
        return f"{self.reliability.value}, {self.durability.value}, keep_last {self.depth}"


@dataclass(frozen=True)
class Topic:
    """One row of the topic table.

    Attributes
    ----------
    name : str
        Absolute topic name.
    type_name : str
        ROS 2 interface name, e.g. ``nav_msgs/msg/Odometry``.
    qos : QosSpec
        Profile used by publishers and subscribers alike.
    publisher : str
        Node that publishes it.
    rate : str
        When it is published.
    frame : str
        ``header.frame_id`` (and child frame where relevant).
    content : str
        Fields used, with units.
    derived_from : str
        For a view (:data:`VIEW_TOPICS`): the contract topic it is computed from; "" for a topic of the graph.
    """

    name: str
    type_name: str
    qos: QosSpec
    publisher: str
    rate: str
    frame: str
    content: str
    derived_from: str = ""


# Deep histories: a reliable KEEP_LAST writer overwrites samples a slow reader has
# not acknowledged yet, and a reader that is not taking them drops the oldest. A
# lockstep flight runs several times faster than real time, so 10000 samples (40 s at
# 250 Hz) is ~13 s of wall time at 3x: enough for a recorder starved of CPU on a loaded
# machine, and for Fast DDS to repair a sample its transport dropped (the repair waits
# for the writer's next heartbeat, every 3 s by default). With 1000, CI runs under load
# lost samples both ways. Memory is taken only as a reader falls behind. The lockstep
# loop itself never has more than one sample in flight.
_STREAM = QosSpec(Reliability.RELIABLE, Durability.VOLATILE, 10000)
_LATCHED = QosSpec(Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, 100)

CLOCK = Topic(
    "/clock",
    "rosgraph_msgs/msg/Clock",
    _STREAM,
    "quad_sim",
    "every control period",
    "-",
    "simulated time; nodes that time anything by their clock follow it (use_sim_time: the feedforward pilot), "
    "the controller and the detector work on the stamps of the samples they answer",
)
SENSORS = Topic(
    "/quad/sensors/odom",
    "nav_msgs/msg/Odometry",
    _STREAM,
    "quad_sim",
    "every control period",
    f"{WORLD_FRAME} -> {BODY_FRAME}",
    "measured (noisy, delayed) state: pose.position [m] and pose.orientation (ZYX Euler as quaternion) in world; "
    "twist.linear [m/s] and twist.angular [rad/s] in base_link (REP-105); covariances = noise variances",
)
GROUND_TRUTH = Topic(
    "/quad/ground_truth/odom",
    "nav_msgs/msg/Odometry",
    _STREAM,
    "quad_sim",
    "every control period",
    f"{WORLD_FRAME} -> {BODY_FRAME}",
    "true state, same layout as the sensors; for evaluation only",
)
ROTOR_COMMANDS = Topic(
    "/quad/rotor_commands",
    "sensor_msgs/msg/JointState",
    _STREAM,
    "inner controller",
    "one per sensor sample",
    BODY_FRAME,
    "name = rotor1..rotor4, effort = demanded thrust f1..f4 [N] >= 0; header.stamp = stamp of the sensor sample it answers",
)
ROTOR_FORCES = Topic(
    "/quad/ground_truth/rotor_forces",
    "sensor_msgs/msg/JointState",
    _STREAM,
    "quad_sim",
    "every control period",
    BODY_FRAME,
    "effort = delivered thrust f1..f4 [N] (after limits, faults and rotor lag)",
)
FAULT_STATE = Topic(
    "/quad/ground_truth/faults",
    "diagnostic_msgs/msg/DiagnosticArray",
    _LATCHED,
    "quad_sim",
    "at start and whenever a motor's condition changes",
    "-",
    "one status per motor (name quad_sim/motorN, hardware_id MN): level OK healthy, WARN loss of effectiveness, "
    "ERROR loss of control or motor; values kind, effectiveness, stuck_force [N]; for evaluation only",
)
DIAGNOSTICS = Topic(
    "/diagnostics",
    "diagnostic_msgs/msg/DiagnosticArray",
    _STREAM,
    "every node",
    "every simulated second, on each rejected input and at the end",
    "-",
    "node health: status name = node name; values such as commands_accepted, commands_rejected, rejected_<reason>, outcome",
)

FDD_DECISION = Topic(
    "/quad/fdd/decision",
    "diagnostic_msgs/msg/DiagnosticArray",
    _STREAM,
    "quad_fdd",
    "one per sensor sample, once the rotor command of that sample is in",
    "-",
    "status 'quad_fdd' (level OK healthy, ERROR faulty; values faulty_motors = comma-separated motor numbers or empty) "
    "then one status per motor (quad_fdd/motorN, values residual_n [N]); header.stamp = the sample's stamp",
)
FDD_RESIDUALS = Topic(
    "/quad/fdd/residuals",
    "sensor_msgs/msg/JointState",
    _STREAM,
    "quad_fdd",
    "one per sensor sample",
    BODY_FRAME,
    "effort = estimated input fault d_i per rotor [N] (delivered minus commanded), position = estimated delivered force [N]",
)

#: Entries of :data:`CONTROL_STATE` (``name`` of the JointState, in this order).
CONTROL_STATE_FIELDS = (
    "vx_ref",
    "vy_ref",
    "vz_ref",
    "roll_ref",
    "pitch_ref",
    "yaw_ref",
    "thrust_ref",
    "controller",
    "fallback",
    "saturated",
)
CONTROL_STATE = Topic(
    "/quad/control/state",
    "sensor_msgs/msg/JointState",
    _STREAM,
    "quad_control",
    "one per sensor sample, with its rotor command",
    WORLD_FRAME,
    "name = " + ", ".join(CONTROL_STATE_FIELDS) + "; position = world velocity reference [m/s], inner-loop "
    "reference roll/pitch [rad] and yaw [rad] (ILOC, chapter 7) or yaw rate [rad/s] (ILOM), total thrust u_f [N], "
    "active controller index (1 healthy / healthy vertex / constant, 2 faulty / degraded vertex), "
    "1 if the detector-free fallback flies, number of rotor demands at a force limit; header.stamp = the sample's stamp",
)

ALL_TOPICS: tuple[Topic, ...] = (
    CLOCK,
    SENSORS,
    GROUND_TRUTH,
    ROTOR_COMMANDS,
    ROTOR_FORCES,
    FAULT_STATE,
    DIAGNOSTICS,
    FDD_DECISION,
    FDD_RESIDUALS,
    CONTROL_STATE,
)

RECORDER_PROGRESS = Topic(
    "/quad/recorder/progress",
    "rosgraph_msgs/msg/Clock",
    QosSpec(Reliability.RELIABLE, Durability.VOLATILE, 1),
    "recorder",
    "every 20 ms of wall time while the bag grows",
    "-",
    "clock = stamp of the last sensor sample written to the bag [ns]; flow control: a lockstep simulator with "
    "max_recorder_lag_s > 0 waits while the bag is further behind (not recorded)",
)

#: Flow control between nodes, not flight data: in the table, never recorded.
FLOW_CONTROL_TOPICS: tuple[Topic, ...] = (RECORDER_PROGRESS,)

#: Topics with one message per control period stamped with its sample, up to the last one.
SAMPLE_STREAMS: tuple[Topic, ...] = (CLOCK, SENSORS, GROUND_TRUTH, ROTOR_COMMANDS, ROTOR_FORCES, FDD_DECISION, FDD_RESIDUALS, CONTROL_STATE)


# -- views: the flight in named, plot-addressable standard messages ---------------------
#
# Computed from a contract message by quad_msgs_py.views, one view message per source
# message at the source's stamp, by whoever shows or stores the flight (the recorder
# writes them into every bag, the live view serves them) and never by the graph's nodes:
# no lockstep node spends a microsecond on them. /tf cannot be published on the graph at
# all here: no tf2_msgs type support comes with the ROS 2 wheels (see the README).

_VIEW = "recorder, live view (derived)"


def _view(name: str, type_name: str, source: Topic, frame: str, content: str) -> Topic:
    return Topic(name, type_name, _STREAM, _VIEW, f"one per {source.name} message, at its stamp", frame, content, source.name)


TF = _view(
    "/tf",
    "tf2_msgs/msg/TFMessage",
    GROUND_TRUTH,
    f"{WORLD_FRAME} -> {BODY_FRAME}",
    "one transform: translation = true position [m], rotation = true orientation (ZYX Euler as quaternion), "
    "header.stamp = the sample's stamp; for the 3D panels (Foxglove, RViz)",
)
TRUE_VELOCITY = _view(
    "/quad/ground_truth/velocity",
    "geometry_msgs/msg/Vector3Stamped",
    GROUND_TRUTH,
    WORLD_FRAME,
    "vector = true velocity (vx, vy, vz) in world [m/s]: what the velocity references track (the odometry's twist is in base_link)",
)
TRUE_EULER = _view(
    "/quad/ground_truth/euler",
    "geometry_msgs/msg/Vector3Stamped",
    GROUND_TRUTH,
    WORLD_FRAME,
    "vector.x roll phi, .y pitch theta, .z yaw psi [rad] (ZYX) of base_link in world",
)
VELOCITY_REFERENCE = _view(
    "/quad/control/velocity_reference",
    "geometry_msgs/msg/Vector3Stamped",
    CONTROL_STATE,
    WORLD_FRAME,
    "vector = velocity reference (vx_ref, vy_ref, vz_ref) in world [m/s]",
)
ATTITUDE_REFERENCE = _view(
    "/quad/control/attitude_reference",
    "geometry_msgs/msg/Vector3Stamped",
    CONTROL_STATE,
    WORLD_FRAME,
    "vector.x roll_ref, .y pitch_ref [rad], .z yaw_ref: yaw [rad] (ILOC, chapter 7) or yaw rate [rad/s] (ILOM)",
)
THRUST_REFERENCE = _view(
    "/quad/control/thrust_reference",
    "std_msgs/msg/Float64",
    CONTROL_STATE,
    "-",
    "data = total thrust reference u_f [N]",
)
CONTROLLER_INDEX = _view(
    "/quad/control/controller",
    "std_msgs/msg/UInt8",
    CONTROL_STATE,
    "-",
    "data = active controller index: 1 healthy / healthy vertex / constant, 2 faulty / degraded vertex",
)
FALLBACK = _view(
    "/quad/control/fallback",
    "std_msgs/msg/Bool",
    CONTROL_STATE,
    "-",
    "data = true while the detector-free fallback flies",
)
SATURATED = _view(
    "/quad/control/saturated",
    "std_msgs/msg/UInt8",
    CONTROL_STATE,
    "-",
    "data = number of rotor demands at a force limit (0..4)",
)

#: Views of the flight (``derived_from`` names each one's source): in every bag and in the live view, not on the graph.
VIEW_TOPICS: tuple[Topic, ...] = (
    TF,
    TRUE_VELOCITY,
    TRUE_EULER,
    VELOCITY_REFERENCE,
    ATTITUDE_REFERENCE,
    THRUST_REFERENCE,
    CONTROLLER_INDEX,
    FALLBACK,
    SATURATED,
)


def topic_table_markdown() -> str:
    """The topic table as Markdown (the README embeds exactly this)."""
    rows = ["| topic | type | publisher | rate | QoS | frame | content and units |", "|---|---|---|---|---|---|---|"]
    for t in (*ALL_TOPICS, *FLOW_CONTROL_TOPICS, *VIEW_TOPICS):
        rows.append(f"| `{t.name}` | `{t.type_name}` | {t.publisher} | {t.rate} | {t.qos.describe()} | {t.frame} | {t.content} |")
    return "\n".join(rows)


def message_class(type_name: str) -> type:
    """The Python class of ROS 2 interface `type_name` (``pkg/msg/Name``), imported on demand.

    Raises
    ------
    LookupError
        Its package is not installed in this environment.
    """
    package, _, name = type_name.rpartition("/")
    try:
        kind: type = getattr(importlib.import_module(package.replace("/", ".")), name)
        return kind
    except (ImportError, AttributeError, ValueError):
        raise LookupError(f"message type {type_name!r} is not installed here") from None


def rclpy_qos(topic: Topic) -> QoSProfile:
    """The rclpy ``QoSProfile`` of `topic` (imports rclpy lazily; the table itself does not)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=topic.qos.depth,
        reliability=ReliabilityPolicy.RELIABLE if topic.qos.reliability is Reliability.RELIABLE else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if topic.qos.durability is Durability.TRANSIENT_LOCAL else DurabilityPolicy.VOLATILE,
    )
