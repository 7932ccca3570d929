"""Read a recorded flight back from its bag into numpy arrays."""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from quad_msgs_py import topics
from quad_msgs_py.bag import BAG_READ_ERRORS, jazzy_typestore
from quad_msgs_py.cdr import decode_decision, decode_joint_state, decode_odometry, decode_rotor_forces
from quad_msgs_py.conversions import MessageError, diagnostics_to_motor_conditions, forces_by_rotor
from quad_msgs_py.topics import CONTROL_STATE_FIELDS


class FlightLogError(ValueError):
    """The bag is missing, corrupt or lacks the contract's topics."""


@dataclass(frozen=True)
class FlightLog:
    """A flight as arrays (simulated time, the state order of quad_msgs_py/README.md, Conventions).

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times [s].
    truth, measured : numpy.ndarray, shape (n, 12)
        True and measured states.
    rotor_forces : numpy.ndarray, shape (n, 4)
        Delivered forces [N].
    command_t : numpy.ndarray, shape (m,)
    commands : numpy.ndarray, shape (m, 4)
        Rotor demands [N] by the stamp of the sample they answer.
    fault_events : tuple of (float, tuple of str)
        (time [s], fault kind of motors 1..4) at each change.
    sim_status : dict of str to str
        Values of the simulator's last diagnostics status (outcome, counters).
    counts : dict of str to int
        Messages per topic.
    control_t : numpy.ndarray, shape (k,)
    control : numpy.ndarray, shape (k, 10)
        Controller state per answered sample, columns
        :data:`quad_msgs_py.topics.CONTROL_STATE_FIELDS` (empty without a controller).
    decision_t : numpy.ndarray, shape (j,)
    decisions : numpy.ndarray of bool, shape (j, 4)
        Detector decision per sample: True where motor 1..4 is declared faulty (empty without a detector).
    residuals : numpy.ndarray, shape (j', 4)
        Detector's estimated input fault d_i per rotor [N], at ``residual_t`` (j',).
    residual_t : numpy.ndarray, shape (j',)
    node_status : dict of str to dict
        Last diagnostics values of every node, by status name.
    source : str
        The bag it was read from.
    rejected : dict of str to int
        Messages left out per topic: not the contract's message (a foreign or broken
        publisher), a second message for one stamp, or a connection of another type.
    """

    t: np.ndarray
    truth: np.ndarray
    measured: np.ndarray
    rotor_forces: np.ndarray
    command_t: np.ndarray
    commands: np.ndarray
    fault_events: tuple
    sim_status: dict
    counts: dict
    control_t: np.ndarray
    control: np.ndarray
    decision_t: np.ndarray
    decisions: np.ndarray
    residual_t: np.ndarray
    residuals: np.ndarray
    node_status: dict
    source: str
    rejected: dict = field(default_factory=dict)


def _rows(items: list, width: int) -> np.ndarray:
    return np.array(items, dtype=float).reshape(-1, width)


#: Per-sample topics read with the nodes' own decoders: topic -> (decoder, what it keeps).
_DECODERS = {
    topics.SENSORS.name: decode_odometry,
    topics.GROUND_TRUTH.name: decode_odometry,
    topics.ROTOR_FORCES.name: decode_rotor_forces,
    topics.ROTOR_COMMANDS.name: decode_rotor_forces,
    topics.FDD_DECISION.name: decode_decision,
}


def _decode_residuals(raw: bytes) -> tuple[int, tuple[float, ...]]:
    ns, names, _position, _velocity, effort = decode_joint_state(raw)
    return ns, forces_by_rotor(names, effort)


def _decode_control_state(raw: bytes) -> tuple[int, tuple[float, ...]]:
    ns, names, position, _velocity, _effort = decode_joint_state(raw)
    if tuple(names) != CONTROL_STATE_FIELDS or len(position) != len(names):
        raise MessageError(f"control state names {names} with {len(position)} positions: expected {list(CONTROL_STATE_FIELDS)}")
    return ns, position


_DECODERS[topics.FDD_RESIDUALS.name] = _decode_residuals
_DECODERS[topics.CONTROL_STATE.name] = _decode_control_state
#: Exceptions a foreign or malformed message raises in a decoder (it is then counted, not read).
BAD_MESSAGE_ERRORS = (MessageError, ValueError, TypeError, KeyError, AttributeError, IndexError, struct.error)


def read_flight(bag: str | Path) -> FlightLog:
    """Load a quadft bag.

    Every contract topic is read with the decoders the nodes use. A message that
    does not decode as its topic's contract message (a foreign or broken publisher),
    a second message for a stamp already read, and every message of a connection
    whose type is not the contract's are left out and counted in
    :attr:`FlightLog.rejected`: they never stop the reading.

    Raises
    ------
    FlightLogError
        Not a bag, unreadable, or without the simulator's topics.
    """
    bag = Path(bag)
    contract = {t.name: t.type_name for t in topics.ALL_TOPICS}
    raw: dict[str, list[tuple[int, bytes]]] = {name: [] for name in contract}
    rejected: dict[str, int] = {}
    try:
        with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
            wanted = []
            for c in reader.connections:
                if c.topic not in contract:
                    continue
                if c.msgtype != contract[c.topic]:
                    rejected[c.topic] = rejected.get(c.topic, 0) + c.msgcount
                else:
                    wanted.append(c)
            for connection, stamp, data in reader.messages(connections=wanted) if wanted else ():  # rosbags reads every connection for []
                raw[connection.topic].append((stamp, bytes(data)))
    except BAG_READ_ERRORS as exc:
        hint = f" (if its recorder was killed, `quad recover {bag}` rebuilds it)" if (bag / "metadata.yaml").exists() else ""
        raise FlightLogError(f"{bag}: cannot read as a rosbag2 bag: {exc}{hint}") from None
    store = jazzy_typestore()

    def decoded(topic: str, decode) -> dict[int, object]:
        """Values by stamp, the first message of each stamp kept."""
        values: dict[int, object] = {}
        for _, data in raw[topic]:
            try:
                stamp, value = decode(data)
            except BAD_MESSAGE_ERRORS:
                rejected[topic] = rejected.get(topic, 0) + 1
                continue
            if stamp in values:
                rejected[topic] = rejected.get(topic, 0) + 1
                continue
            values[stamp] = value
        return values

    streams = {topic: decoded(topic, decode) for topic, decode in _DECODERS.items()}
    truth = streams[topics.GROUND_TRUTH.name]
    if not truth:
        raise FlightLogError(f"{bag}: no messages on {topics.GROUND_TRUTH.name}; not a quadft flight")
    sensors, forces = streams[topics.SENSORS.name], streams[topics.ROTOR_FORCES.name]
    stamps = sorted(s for s in truth if s in sensors and s in forces)
    node_status = _node_status(raw[topics.DIAGNOSTICS.name], store, rejected)
    commands = sorted(streams[topics.ROTOR_COMMANDS.name].items())
    control = sorted(streams[topics.CONTROL_STATE.name].items())
    decisions = sorted(streams[topics.FDD_DECISION.name].items())
    residuals = sorted(streams[topics.FDD_RESIDUALS.name].items())
    width = len(topics.CONTROL_STATE_FIELDS)
    return FlightLog(
        t=np.array(stamps, dtype=float) / 1e9,
        truth=_rows([truth[s] for s in stamps], 12),
        measured=_rows([sensors[s] for s in stamps], 12),
        rotor_forces=_rows([forces[s] for s in stamps], 4),
        command_t=np.array([s for s, _ in commands], dtype=float) / 1e9,
        commands=_rows([v for _, v in commands], 4),
        fault_events=_fault_events(raw[topics.FAULT_STATE.name], store, rejected),
        sim_status=node_status.get("quad_sim", {}),
        counts={topic: len(items) for topic, items in raw.items()},
        control_t=np.array([s for s, _ in control], dtype=float) / 1e9,
        control=_rows([v for _, v in control], width),
        decision_t=np.array([s for s, _ in decisions], dtype=float) / 1e9,
        decisions=np.array([[m in faulty for m in (1, 2, 3, 4)] for _, faulty in decisions], dtype=bool).reshape(-1, 4),
        residual_t=np.array([s for s, _ in residuals], dtype=float) / 1e9,
        residuals=_rows([v for _, v in residuals], 4),
        node_status=node_status,
        source=str(bag),
        rejected=rejected,
    )


def read_statuses(bag: str | Path) -> dict[str, dict[str, str]]:
    """The last ``/diagnostics`` values of every node in `bag`, even one with no flight in it ({} if unreadable)."""
    messages: list[tuple[int, bytes]] = []
    try:
        with AnyReader([Path(bag)], default_typestore=jazzy_typestore()) as reader:
            wanted = [c for c in reader.connections if c.topic == topics.DIAGNOSTICS.name and c.msgtype == topics.DIAGNOSTICS.type_name]
            messages = [(stamp, bytes(data)) for _, stamp, data in reader.messages(connections=wanted)]
    except BAG_READ_ERRORS:
        return {}
    return _node_status(messages, jazzy_typestore(), {})


def _node_status(messages: list[tuple[int, bytes]], store, rejected: dict[str, int]) -> dict[str, dict[str, str]]:
    """The last ``/diagnostics`` values of every node, by status name."""
    topic = topics.DIAGNOSTICS.name
    status: dict[str, dict[str, str]] = {}
    for _, data in messages:
        try:
            msg = store.deserialize_cdr(data, topics.DIAGNOSTICS.type_name)
            for st in msg.status:
                status[str(st.name)] = {str(kv.key): str(kv.value) for kv in st.values}
        except BAD_MESSAGE_ERRORS:
            rejected[topic] = rejected.get(topic, 0) + 1
    return status


def _fault_events(messages: list[tuple[int, bytes]], store, rejected: dict[str, int]) -> tuple[tuple[float, tuple[str, ...]], ...]:
    """(time [s], fault kind of motors 1..4) of each ``/quad/ground_truth/faults`` message."""
    topic = topics.FAULT_STATE.name
    events = []
    for stamp, data in messages:
        try:
            msg = store.deserialize_cdr(data, topics.FAULT_STATE.type_name)
            kinds = tuple(kind for kind, _, _ in diagnostics_to_motor_conditions(msg))
        except BAD_MESSAGE_ERRORS:
            rejected[topic] = rejected.get(topic, 0) + 1
            continue
        events.append((stamp / 1e9, kinds))
    return tuple(events)
