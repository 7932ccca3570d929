"""Views of the flight: named, plot-addressable standard messages computed from contract messages.

The graph's streams are laid out for the nodes: the controller state is a
``JointState`` whose entries only an index can address in Foxglove's message paths,
the odometry's twist is in ``base_link`` while the references are world velocities,
and the attitude is a quaternion. :func:`views_of` turns one serialized contract
message into the view messages of :data:`quad_msgs_py.topics.VIEW_TOPICS` computed
from it, each at the source's stamp and serialized (CDR, :mod:`quad_msgs_py.cdr`):

- ``/quad/ground_truth/odom`` -> ``/tf`` (``world -> base_link``, the true pose as the
  odometry carries it), ``/quad/ground_truth/velocity`` (world velocity [m/s], the
  odometry's twist rotated back exactly as every node reads it) and
  ``/quad/ground_truth/euler`` (ZYX Euler angles [rad]);
- ``/quad/control/state`` -> the references (velocity, attitude, thrust) and the
  controller index, fallback flag and saturation count, each under its own name.

Pure functions of the bytes: a bag's views are the same for every run of one
scenario, and nothing in the lockstep loop computes them (the recorder and the live
view do, see :mod:`quad_bringup.recorder` and :mod:`quad_bringup.foxglove_bridge`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from quad_msgs_py import cdr, topics
from quad_msgs_py.conversions import MessageError

#: One view message: (topic name, stamp [ns], serialized bytes).
ViewMessage = tuple[str, int, bytes]

_FIELD = {name: i for i, name in enumerate(topics.CONTROL_STATE_FIELDS)}


def _ground_truth_views(raw: bytes) -> tuple[ViewMessage, ...]:
    stamp, position, orientation = cdr.odometry_pose(raw)
    _, state = cdr.decode_odometry(raw)  # the 12-state [phi theta psi p q r x y z vx vy vz], velocity in world
    euler, velocity = state[0:3].tolist(), state[9:12].tolist()
    return (
        (topics.TF.name, stamp, cdr.encode_tf(stamp, position, orientation)),
        (topics.TRUE_VELOCITY.name, stamp, cdr.encode_vector3_stamped(stamp, velocity, topics.WORLD_FRAME)),
        (topics.TRUE_EULER.name, stamp, cdr.encode_vector3_stamped(stamp, euler, topics.WORLD_FRAME)),
    )


def _count(value: float, what: str) -> int:
    """A controller-state entry that is a small count or index (0..255), as an int."""
    if not (0.0 <= value <= 255.0) or value != int(value):
        raise MessageError(f"control state {what} = {value!r}: expected an integer in [0, 255]")
    return int(value)


def _control_state_views(raw: bytes) -> tuple[ViewMessage, ...]:
    stamp, names, position, _, _ = cdr.decode_joint_state(raw)
    if tuple(names) != topics.CONTROL_STATE_FIELDS or len(position) != len(names):
        raise MessageError(f"control state names {names} with {len(position)} positions: expected {list(topics.CONTROL_STATE_FIELDS)}")
    v = dict(zip(names, position))
    world = topics.WORLD_FRAME
    return (
        (topics.VELOCITY_REFERENCE.name, stamp, cdr.encode_vector3_stamped(stamp, (v["vx_ref"], v["vy_ref"], v["vz_ref"]), world)),
        (topics.ATTITUDE_REFERENCE.name, stamp, cdr.encode_vector3_stamped(stamp, (v["roll_ref"], v["pitch_ref"], v["yaw_ref"]), world)),
        (topics.THRUST_REFERENCE.name, stamp, cdr.encode_float64(v["thrust_ref"])),
        (topics.CONTROLLER_INDEX.name, stamp, cdr.encode_uint8(_count(v["controller"], "controller"))),
        (topics.FALLBACK.name, stamp, cdr.encode_bool(v["fallback"] != 0.0)),
        (topics.SATURATED.name, stamp, cdr.encode_uint8(_count(v["saturated"], "saturated"))),
    )


_DERIVE: Mapping[str, Callable[[bytes], tuple[ViewMessage, ...]]] = {
    topics.GROUND_TRUTH.name: _ground_truth_views,
    topics.CONTROL_STATE.name: _control_state_views,
}

#: Contract topics that have views.
SOURCES: frozenset[str] = frozenset(_DERIVE)


def views_of(topic: str, raw: bytes) -> tuple[ViewMessage, ...]:
    """The view messages computed from one serialized message of `topic` (none for a topic without views).

    Raises
    ------
    MessageError
        The message is not its topic's contract message (then it has no views).
    """
    derive = _DERIVE.get(topic)
    return derive(raw) if derive is not None else ()
