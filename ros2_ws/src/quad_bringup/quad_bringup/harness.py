"""One flight without ROS: the graph's own cores, wired as the graph wires them, in one loop.

The ROS graph runs :class:`~quad_sim.simulation.Simulation` in ``quad_sim``,
:class:`~quad_fdd.pipeline.DetectorPipeline` in ``quad_fdd`` and
:class:`~quad_control.pipeline.ControllerPipeline` in ``quad_control``, each built
by its factory from the node's parameters. :func:`fly` builds the same three from
the same parameter values (:meth:`quad_bringup.scenario.Scenario.node_parameters`)
and hands each the inputs its node would receive, in an order the graph may take:

1. the simulator's sample t_k (its sensor reading and ground truth);
2. the detector corrects and decides on t_k (its command for t_{k-1} came last turn);
3. the controller answers t_k with the decision on t_{k-1} (given last turn);
4. the decision on t_k goes to the controller, the command of t_k to the detector
   and to the simulator, which integrates to t_{k+1}.

Every node pairs its inputs by stamp, so this order gives what any order gives: a
lockstep flight here is the recorded flight of the graph, sample for sample and
bit for bit (``test_harness.py`` compares every per-sample stream of a multi-process
flight's bag with this). Messages carry float64 numbers exactly, except the sensor
and ground-truth states, which cross the wire as position, quaternion and
body-frame velocity: :func:`wire_state` applies that round trip, as the nodes'
decoders see it (compiled, :mod:`quad_bringup.wire_kernel`, the same numbers).

The result is a :class:`~quad_bringup.flight_log.FlightLog`, the form ``quad report``
reads from a bag, so the KPIs of a harness flight are computed by the same code
(:func:`quad_bringup.kpi.flight_kpis`), plus the raw per-sample streams
(:class:`FlightStreams`) for comparisons with a bag.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from quad_bringup import wire_kernel
from quad_bringup.command_source import controller_pipeline
from quad_bringup.flight_log import FlightLog
from quad_bringup.scenario import Scenario
from quad_fdd.pipeline import DetectorPipeline, cores_from_parameters
from quad_msgs_py.conversions import odometry_fields, state_from_odometry_fields
from quad_msgs_py.topics import BODY_FRAME, CONTROL_STATE_FIELDS, WORLD_FRAME
from quad_sim.sim_parameters import sim_config_from_parameters
from quad_sim.simulation import NS_PER_S, Outcome, Simulation

_FRAMES = (WORLD_FRAME, BODY_FRAME)


def wire_state(state: Sequence[float]) -> np.ndarray:
    """A 12-state as a node decodes it from the ``Odometry`` the simulator encodes (see the module docstring)."""
    x = np.ascontiguousarray(state, dtype=float)
    out = np.empty(12)
    if x.shape == (12,) and wire_kernel.round_trip(x, out):
        return out
    return _wire_state_readable(state)


def _wire_state_readable(state: Sequence[float]) -> np.ndarray:
    """:func:`wire_state` with the nodes' own conversions (the definition; raises on a state they refuse)."""
    return state_from_odometry_fields(_FRAMES, *odometry_fields(state))


@dataclass(frozen=True)
class FlightStreams:
    """The per-sample streams of one flight, as their messages carry them (N samples).

    Attributes
    ----------
    stamps_ns : numpy.ndarray of int64, shape (N,)
        Sample stamps [ns] (``/clock`` and every per-sample topic).
    measured, truth : numpy.ndarray, shape (N, 12)
        Sensor reading and ground truth as the simulator encodes them (before :func:`wire_state`).
    rotor_forces : numpy.ndarray, shape (N, 4)
        Delivered forces [N].
    commands : numpy.ndarray, shape (N_c, 4)
        Rotor commands [N], stamped with `command_stamps_ns`.
    command_stamps_ns : numpy.ndarray of int64, shape (N_c,)
    control : numpy.ndarray, shape (N_c, 10)
        Controller state per answer (:data:`quad_msgs_py.topics.CONTROL_STATE_FIELDS`); (0, 10) open loop.
    decision_stamps_ns : numpy.ndarray of int64, shape (N_d,)
    faulty : tuple of tuple of int
        Motors declared faulty per decision.
    decision_residuals, estimated_forces : numpy.ndarray, shape (N_d, 4)
        The detector's residuals d_i [N] and estimated delivered forces [N] per decision.
    """

    stamps_ns: np.ndarray
    measured: np.ndarray
    truth: np.ndarray
    rotor_forces: np.ndarray
    command_stamps_ns: np.ndarray
    commands: np.ndarray
    control: np.ndarray
    decision_stamps_ns: np.ndarray
    faulty: tuple[tuple[int, ...], ...]
    decision_residuals: np.ndarray
    estimated_forces: np.ndarray

    def differing(self, other: FlightStreams) -> tuple[str, ...]:
        """The names of the streams that are not the same as `other`'s: arrays byte for byte (shape and dtype too), tuples by value."""

        def same(x: Any, y: Any) -> bool:
            if isinstance(x, np.ndarray):
                return isinstance(y, np.ndarray) and x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()
            return bool(x == y)

        return tuple(f.name for f in fields(self) if not same(getattr(self, f.name), getattr(other, f.name)))


@dataclass(frozen=True)
class HarnessFlight:
    """A flight flown by :func:`fly`.

    Attributes
    ----------
    log : FlightLog
        The flight as ``quad report`` would read it from its bag.
    streams : FlightStreams
        The raw per-sample streams.
    """

    log: FlightLog
    streams: FlightStreams


class _Tape:
    """Collects what the nodes would publish, sample by sample."""

    def __init__(self) -> None:
        self.stamps: list[int] = []
        self.measured: list[Sequence[float]] = []
        self.truth: list[Sequence[float]] = []
        self.forces: list[Sequence[float]] = []
        self.fault_events: list[tuple[float, tuple[str, ...]]] = []
        self._states: tuple | None = None  # the fault states last looked at (the plant keeps one tuple while they hold)
        self._conditions: tuple | None = None
        self.command_stamps: list[int] = []
        self.commands: list[Sequence[float]] = []
        self.control: list[Sequence[float]] = []
        self.decision_stamps: list[int] = []
        self.faulty: list[tuple[int, ...]] = []
        self.residuals: list[Sequence[float]] = []
        self.estimates: list[Sequence[float]] = []

    def sample(self, sample) -> None:
        self.stamps.append(sample.stamp_ns)
        self.measured.append(sample.measured)
        self.truth.append(sample.true_state)
        self.forces.append(sample.rotor_forces)
        states = sample.fault_states
        if states is self._states:
            return
        self._states = states
        conditions = tuple((s.kind.value, s.effectiveness, s.stuck_force) for s in states)
        if conditions != self._conditions:  # the simulator publishes the latched fault state on change
            self.fault_events.append((sample.stamp_ns / NS_PER_S, tuple(c[0] for c in conditions)))
            self._conditions = conditions

    def streams(self) -> FlightStreams:
        def rows(values: list, width: int) -> np.ndarray:
            return np.array(values, dtype=float).reshape(-1, width)

        return FlightStreams(
            stamps_ns=np.array(self.stamps, dtype=np.int64),
            measured=rows(self.measured, 12),
            truth=rows(self.truth, 12),
            rotor_forces=rows(self.forces, 4),
            command_stamps_ns=np.array(self.command_stamps, dtype=np.int64),
            commands=rows(self.commands, 4),
            control=rows(self.control, len(CONTROL_STATE_FIELDS)),
            decision_stamps_ns=np.array(self.decision_stamps, dtype=np.int64),
            faulty=tuple(self.faulty),
            decision_residuals=rows(self.residuals, 4),
            estimated_forces=rows(self.estimates, 4),
        )


def _parameters(scenario: Scenario) -> dict[str, Mapping[str, Any]]:
    return {name: p["ros__parameters"] for name, p in scenario.node_parameters(recording=False).items()}


def fly(scenario: Scenario) -> HarnessFlight:
    """Fly `scenario` in this process through the graph's cores (see the module docstring).

    Only lockstep scenarios: a real-time flight depends on the wall clock by definition.

    Raises
    ------
    ValueError
        A real-time scenario, or parameters a node would refuse.
    """
    if scenario.sim.mode.value != "lockstep":
        raise ValueError(f"{scenario.source}: the harness flies lockstep scenarios only (mode {scenario.sim.mode.value!r})")
    params = _parameters(scenario)
    sim = Simulation(sim_config_from_parameters(params["quad_sim"]))
    detector = DetectorPipeline(*cores_from_parameters(params["quad_fdd"], "quad_fdd parameters")) if "quad_fdd" in params else None
    controller = None
    if "quad_control" in params:
        controller = controller_pipeline(params["quad_control"])  # the thesis's, or the scenario's command_source
    hover = (float(params["feedforward"]["hover_force"]),) * 4 if "feedforward" in params else None
    tape = _Tape()
    while True:
        sample = sim.sample()
        stamp = sample.stamp_ns
        tape.sample(sample)
        measured = wire_state(sample.measured)
        processed = detector.add_sensor(stamp, measured) if detector is not None else ()
        if controller is not None:
            answers = controller.add_sensor(stamp, measured)
            for p in processed:
                answers += controller.add_decision(p.stamp_ns, p.decision.faulty_motors, p.estimate.residuals)
            forces = None
            for answer in answers:  # one per sample in lockstep
                tape.command_stamps.append(answer.stamp_ns)
                tape.commands.append(answer.output.forces)
                tape.control.append(answer.output.state)
                forces = answer.output.forces
            if forces is None:
                raise RuntimeError(f"harness: the controller did not answer the sample at {stamp} ns (pipeline waiting for {controller.awaited_decision_ns})")
        else:
            forces = hover
            tape.command_stamps.append(stamp)
            tape.commands.append(forces)
        for p in processed:
            tape.decision_stamps.append(p.stamp_ns)
            tape.faulty.append(p.decision.faulty_motors)
            tape.residuals.append(p.estimate.residuals)
            tape.estimates.append(p.estimate.rotor_forces)
        if detector is not None:
            detector.add_command(stamp, forces)
        if sim.finished:
            break
        sim.submit(stamp, forces)
        if sim.advance() is Outcome.VEHICLE_LOST:
            break
    streams = tape.streams()
    return HarnessFlight(_flight_log(scenario, sim, controller, detector, tape, streams), streams)


def _flight_log(scenario: Scenario, sim: Simulation, controller, detector, tape: _Tape, streams: FlightStreams) -> FlightLog:
    """The :class:`FlightLog` a bag of this flight would give (states through :func:`wire_state`)."""
    samples = len(tape.stamps)
    sim_status = {
        "mode": sim.config.mode.value,
        "outcome": sim.outcome.value,
        "sim_time_s": f"{sim.stamp_ns / NS_PER_S:.6f}",
        "samples": str(samples),
        "commands_accepted": str(sim.accepted),
        "commands_rejected": str(sum(sim.rejected.values())),
        "reason": sim.abort_reason or sim.lost_reason,
    }
    node_status: dict[str, dict[str, str]] = {"quad_sim": sim_status}
    if controller is not None:
        core = controller.controller
        node_status["quad_control"] = {k: v for k, v in core.status().items() if k != "mode"}
    if detector is not None:
        node_status["quad_fdd"] = {"samples_processed": str(detector.processed), "inputs_rejected": "0"}
    decisions = np.array([[m in faulty for m in (1, 2, 3, 4)] for faulty in streams.faulty], dtype=bool).reshape(-1, 4)
    return FlightLog(
        t=streams.stamps_ns / 1e9,
        truth=wire_kernel.wire_states(streams.truth, _wire_state_readable),
        measured=wire_kernel.wire_states(streams.measured, _wire_state_readable),
        rotor_forces=streams.rotor_forces,
        command_t=streams.command_stamps_ns / 1e9,
        commands=streams.commands,
        fault_events=tuple(tape.fault_events),
        sim_status=sim_status,
        counts={},
        control_t=streams.command_stamps_ns / 1e9 if controller is not None else np.zeros(0),
        control=streams.control,
        decision_t=streams.decision_stamps_ns / 1e9,
        decisions=decisions,
        residual_t=streams.decision_stamps_ns / 1e9,
        residuals=streams.decision_residuals,
        node_status=node_status,
        source=f"{scenario.source} (harness)",
    )
