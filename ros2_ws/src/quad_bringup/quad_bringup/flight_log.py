"""Read a recorded flight back from its bag into numpy arrays."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from quad_msgs_py import topics
from quad_msgs_py.bag import BAG_READ_ERRORS, jazzy_typestore
from quad_msgs_py.conversions import MessageError, diagnostics_to_decision, joint_state_to_control_state, quaternion_to_euler
from quad_sim.kinematics import rotation_body_to_world


class FlightLogError(ValueError):
    """The bag is missing, corrupt or lacks the contract's topics."""


@dataclass(frozen=True)
class FlightLog:
    """A flight as arrays (simulated time, DESIGN.md state order).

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


def _state(msg) -> list[float]:
    o, pos = msg.pose.pose.orientation, msg.pose.pose.position
    euler = quaternion_to_euler(o.x, o.y, o.z, o.w)
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    v_world = rotation_body_to_world(*euler) @ np.array([lin.x, lin.y, lin.z])
    return [*euler, ang.x, ang.y, ang.z, pos.x, pos.y, pos.z, *v_world]


def read_flight(bag: str | Path) -> FlightLog:
    """Load a quadft bag.

    Raises
    ------
    FlightLogError
        Not a bag, unreadable, or without the simulator's topics.
    """
    bag = Path(bag)
    series: dict[str, list] = {t.name: [] for t in topics.ALL_TOPICS}
    try:
        with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
            wanted = [c for c in reader.connections if c.topic in series]
            for connection, stamp, raw in reader.messages(connections=wanted):
                series[connection.topic].append((stamp, reader.deserialize(raw, connection.msgtype)))
    except BAG_READ_ERRORS as exc:
        hint = f" (if its recorder was killed, `quad recover {bag}` rebuilds it)" if (bag / "metadata.yaml").exists() else ""
        raise FlightLogError(f"{bag}: cannot read as a rosbag2 bag: {exc}{hint}") from None
    if not series[topics.GROUND_TRUTH.name]:
        raise FlightLogError(f"{bag}: no messages on {topics.GROUND_TRUTH.name}; not a quadft flight")
    truth = series[topics.GROUND_TRUTH.name]
    sensors = dict(series[topics.SENSORS.name])
    forces = dict(series[topics.ROTOR_FORCES.name])
    stamps = [s for s, _ in truth if s in sensors and s in forces]
    truth_by = dict(truth)
    node_status: dict[str, dict] = {}
    for _, m in series[topics.DIAGNOSTICS.name]:
        for st in m.status:
            node_status[st.name] = {kv.key: kv.value for kv in st.values}
    try:
        control = [(s, joint_state_to_control_state(m)) for s, m in series[topics.CONTROL_STATE.name]]
        decisions = [(s, diagnostics_to_decision(m)[0]) for s, m in series[topics.FDD_DECISION.name]]
    except MessageError as exc:
        raise FlightLogError(f"{bag}: {exc}") from None
    width = len(topics.CONTROL_STATE_FIELDS)
    return FlightLog(
        t=np.array(stamps) / 1e9,
        truth=np.array([_state(truth_by[s]) for s in stamps]),
        measured=np.array([_state(sensors[s]) for s in stamps]),
        rotor_forces=np.array([list(forces[s].effort) for s in stamps]),
        command_t=np.array([s for s, _ in series[topics.ROTOR_COMMANDS.name]]) / 1e9,
        commands=np.array([list(m.effort) for _, m in series[topics.ROTOR_COMMANDS.name]]).reshape(-1, 4),
        fault_events=tuple(
            (s / 1e9, tuple(st.message for st in m.status)) for s, m in series[topics.FAULT_STATE.name]
        ),
        sim_status=node_status.get("quad_sim", {}),
        counts={k: len(v) for k, v in series.items()},
        control_t=np.array([s for s, _ in control]) / 1e9,
        control=np.array([v for _, v in control], dtype=float).reshape(-1, width),
        decision_t=np.array([s for s, _ in decisions]) / 1e9,
        decisions=np.array([[m in faulty for m in (1, 2, 3, 4)] for _, faulty in decisions], dtype=bool).reshape(-1, 4),
        residual_t=np.array([s for s, _ in series[topics.FDD_RESIDUALS.name]]) / 1e9,
        residuals=np.array([list(m.effort) for _, m in series[topics.FDD_RESIDUALS.name]]).reshape(-1, 4),
        node_status=node_status,
        source=str(bag),
    )
