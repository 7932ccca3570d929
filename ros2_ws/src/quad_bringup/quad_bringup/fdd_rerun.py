"""``quad replay --through fdd``, ROS-free: re-run the detector on a bag and compare with its decisions.

The recorded ``/quad/sensors/odom`` and ``/quad/rotor_commands`` bytes are fed,
in bag order, to a :class:`quad_fdd.pipeline.DetectorPipeline`: the very code the
``quad_fdd`` node runs per message (its CDR decoders, stamp pairing, observer
correction, decision, prediction, and the same rejections).
Its decision at every sample is compared with the one recorded on
``/quad/fdd/decision``.

Parameters default to the recorded run's: ``params/quad_fdd.yaml`` of the run
directory (``quad run`` writes it next to ``bag/``), else the node's defaults;
``NAME=VALUE`` overrides go on top.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from quad_bringup.bag_replay import NS_PER_S, ReplayBag
from quad_bringup.flight_log import BAD_MESSAGE_ERRORS
from quad_fdd.pipeline import NODE_SETTINGS, DetectorPipeline, ProcessedSample, RejectedInput, cores_from_parameters, parameter_defaults
from quad_msgs_py import topics
from quad_msgs_py.bag import jazzy_typestore
from quad_msgs_py.cdr import decode_odometry, decode_rotor_forces
from quad_msgs_py.conversions import MessageError, diagnostics_to_decision
from quad_sim.faults import MOTOR_COUNT

NODE_NAME = "quad_fdd"  # the detector node's name: the key of its parameter file (quad_fdd.node imports rclpy)
#: Recorded topics a re-run needs.
REQUIRED_TOPICS = (topics.SENSORS.name, topics.ROTOR_COMMANDS.name, topics.FDD_DECISION.name)
#: Parameters of a node's file that do not configure the detector (clock source, publishing of the evaluation stream).
# The node's own settings (publishing, start-up), not the detector's: a re-run has no graph.
_IGNORED_PARAMETERS = frozenset({"use_sim_time", *NODE_SETTINGS})
_NODE_KEYS = (NODE_NAME, f"/{NODE_NAME}", "/**")

#: (faulty motors, residuals d_1..d_4 [N]) by sample stamp [ns].
DecisionSeries = Mapping[int, tuple[tuple[int, ...], tuple[float, ...]]]


class FddRerunError(ValueError):
    """The bag has no detector run to compare with, or a parameter file or override is invalid."""


@dataclass(frozen=True)
class FddParameters:
    """Detector-node parameters for a re-run.

    Attributes
    ----------
    values : mapping of str to object
        Every parameter by ROS name (see :func:`quad_fdd.pipeline.parameter_defaults`).
    source : str
        Where they came from, for the report.
    """

    values: Mapping[str, Any]
    source: str


def parameter_file_of(bag: str | Path) -> Path | None:
    """``params/quad_fdd.yaml`` of the run directory holding `bag`, if it exists."""
    bag = Path(bag)
    bag_dir = bag if bag.is_dir() else bag.parent
    candidate = bag_dir.parent / "params" / f"{NODE_NAME}.yaml"
    return candidate if candidate.is_file() else None


def _flatten(mapping: Mapping, prefix: str = "") -> dict[str, Any]:
    flat = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        flat.update(_flatten(value, name + ".") if isinstance(value, Mapping) else {name: value})
    return flat


def _coerce(name: str, value: Any, where: str) -> Any:
    """`value` as the type of parameter `name`'s default (an int is accepted for a float)."""
    defaults = parameter_defaults()
    if name not in defaults:
        raise FddRerunError(f"{where}: unknown detector parameter {name!r}; expected one of {sorted(defaults)}")
    kind = type(defaults[name])
    if kind is float and type(value) is int:
        return float(value)
    if type(value) is not kind:
        raise FddRerunError(f"{where}: parameter {name} = {value!r} is a {type(value).__name__}, expected a {kind.__name__}")
    return value


def load_parameter_file(path: str | Path) -> dict[str, Any]:
    """The ``quad_fdd`` parameters of a ROS 2 parameter file (``quad_fdd: ros__parameters: ...``).

    Nested mappings are flattened to dotted names; ``use_sim_time`` and ``always_publish_evaluation`` are ignored.

    Raises
    ------
    FddRerunError
        Unreadable file, no ``quad_fdd`` (or ``/**``) entry, unknown name or wrong type.
    """
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise FddRerunError(f"{path}: cannot read the parameter file: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise FddRerunError(f"{path}: not a YAML parameter file: {' '.join(str(exc).split())}") from None
    node = next((document[k] for k in _NODE_KEYS if isinstance(document, Mapping) and k in document), None)
    if not isinstance(node, Mapping) or not isinstance(node.get("ros__parameters"), Mapping):
        raise FddRerunError(f"{path}: expected '{NODE_NAME}: ros__parameters: {{...}}' (ROS 2 parameter file form)")
    flat = _flatten(node["ros__parameters"])
    return {name: _coerce(name, value, str(path)) for name, value in flat.items() if name not in _IGNORED_PARAMETERS}


def parse_override(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` (VALUE read as YAML: ``0.5``, ``3``, ``yaw_rate``) as a typed ``(name, value)``.

    Raises
    ------
    FddRerunError
        Not of that form, unknown name or a value of the wrong type.
    """
    name, sep, raw = text.partition("=")
    if not sep or not name:
        raise FddRerunError(f"--set {text!r}: expected NAME=VALUE, e.g. detector.threshold_n=0.5")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        value = raw
    return name, _coerce(name, value, f"--set {text}")


def resolve_parameters(bag: str | Path, params_file: str | Path | None = None, overrides: Sequence[str] = ()) -> FddParameters:
    """The parameters of a re-run: the node's defaults, then the run's (or the given) file, then `overrides`.

    Raises
    ------
    FddRerunError
        A bad file or override, or a combination the detector refuses.
    """
    path = Path(params_file) if params_file is not None else parameter_file_of(bag)
    values = {**parameter_defaults(), **(load_parameter_file(path) if path is not None else {})}
    changed = dict(parse_override(o) for o in overrides)
    values.update(changed)
    source = str(path) if path is not None else f"{NODE_NAME} defaults (no params/{NODE_NAME}.yaml next to the bag)"
    if changed:
        source += "; overrides " + ", ".join(f"{k}={v!r}" for k, v in changed.items())
    try:
        cores_from_parameters(values, source)
    except ValueError as exc:
        raise FddRerunError(str(exc)) from None
    return FddParameters(MappingProxyType(values), source)


@dataclass(frozen=True)
class RecordedRun:
    """What a bag holds for a re-run.

    Attributes
    ----------
    bag : str
        The bag.
    inputs : tuple of (str, bytes)
        (topic, serialized message) of every sensor reading and rotor command,
        in bag order.
    decisions : mapping
        Recorded decisions, see :data:`DecisionSeries`.
    """

    bag: str
    inputs: tuple
    decisions: DecisionSeries


def read_recorded_run(bag: str | Path) -> RecordedRun:
    """Read the detector's inputs and decisions from a quadft bag.

    Raises
    ------
    quad_bringup.bag_replay.BagReplayError
        Not a readable bag.
    FddRerunError
        The bag lacks a required topic (a foreign bag, or a run without the
        detector), or a recorded decision is malformed.
    """
    missing = [t for t in REQUIRED_TOPICS if t not in ReplayBag(bag).bag_topics]
    if missing:
        raise FddRerunError(f"{bag}: no {', '.join(missing)} in the bag; re-running the detector needs a quadft flight flown with it (controller: switched)")
    store = jazzy_typestore()
    inputs, decisions = [], {}
    for m in ReplayBag(bag, select=REQUIRED_TOPICS).messages():
        if m.topic == topics.FDD_DECISION.name:
            try:
                decisions[m.stamp_ns] = diagnostics_to_decision(store.deserialize_cdr(m.raw, m.msgtype))
            except BAD_MESSAGE_ERRORS as exc:
                raise FddRerunError(
                    f"{bag}: decision at {m.stamp_ns} ns is not a detector decision: {' '.join(str(exc).split()) or type(exc).__name__}"
                ) from None
        elif m.topic != topics.CLOCK.name:
            inputs.append((m.topic, bytes(m.raw)))
    return RecordedRun(str(bag), tuple(inputs), MappingProxyType(decisions))


@dataclass(frozen=True)
class Rerun:
    """The detector's decisions on recorded inputs.

    Attributes
    ----------
    decisions : mapping
        See :data:`DecisionSeries`.
    rejected : int
        Inputs refused (as the node would: malformed, stale, not finite).
    """

    decisions: DecisionSeries
    rejected: int


def rerun_detector(inputs: Iterable[tuple[str, bytes]], parameters: FddParameters) -> Rerun:
    """Feed (topic, serialized message) inputs to a fresh pipeline, as the node's callbacks do."""
    pipeline = DetectorPipeline(*cores_from_parameters(parameters.values, parameters.source))
    decisions: dict = {}
    rejected = 0

    def keep(samples: list[ProcessedSample]) -> None:
        for s in samples:
            decisions[s.stamp_ns] = (s.decision.faulty_motors, tuple(float(v) for v in s.estimate.residuals))

    for topic, raw in inputs:
        try:
            if topic == topics.SENSORS.name:
                keep(pipeline.add_sensor(*decode_odometry(raw)))
            else:
                keep(pipeline.add_command(*decode_rotor_forces(raw)))
        except (MessageError, RejectedInput):
            rejected += 1
    return Rerun(MappingProxyType(decisions), rejected)


#: Per motor: ((onset [s], clear [s] or None while still faulty), ...).
Episodes = tuple[tuple[tuple[float, float | None], ...], ...]


def episodes(decisions: DecisionSeries) -> Episodes:
    """Fault episodes of each motor 1..4 in a decision series."""
    out: list[list[list]] = [[] for _ in range(MOTOR_COUNT)]
    for stamp in sorted(decisions):
        faulty = decisions[stamp][0]
        for motor, motor_episodes in enumerate(out, start=1):
            open_episode = bool(motor_episodes) and motor_episodes[-1][1] is None
            if (motor in faulty) != open_episode:
                if open_episode:
                    motor_episodes[-1][1] = stamp / NS_PER_S
                else:
                    motor_episodes.append([stamp / NS_PER_S, None])
    return tuple(tuple((onset, clear) for onset, clear in m) for m in out)


@dataclass(frozen=True)
class FddComparison:
    """Re-run against recorded decisions.

    Attributes
    ----------
    bag, parameters : str
        The bag and where the parameters came from.
    recorded, rerun : int
        Samples with a decision in the bag and in the re-run.
    compared : int
        Samples present in both.
    identical : int
        Of those, samples with the same faulty motors.
    first_difference_ns : int or None
        First stamp [ns] whose decision differs or that only one side has.
    max_residual_difference_n : float
        Largest |re-run - recorded| residual over the compared samples [N].
    rejected : int
        Inputs the re-run refused.
    recorded_episodes, rerun_episodes : Episodes
        Fault onset and clear times per motor [s].
    """

    bag: str
    parameters: str
    recorded: int
    rerun: int
    compared: int
    identical: int
    first_difference_ns: int | None
    max_residual_difference_n: float
    rejected: int
    recorded_episodes: Episodes
    rerun_episodes: Episodes

    @property
    def same(self) -> bool:
        """True when both sides decided the same at every sample."""
        return self.first_difference_ns is None

    def report(self) -> str:
        """The comparison as text (several lines)."""
        lines = [
            f"detector re-run on {self.bag}",
            f"  parameters: {self.parameters}",
            f"  samples: {self.recorded} recorded, {self.rerun} re-run, {self.compared} compared; {self.rejected} inputs rejected",
            f"  decisions: {self.identical} identical, {self.compared - self.identical} different, "
            f"{self.recorded + self.rerun - 2 * self.compared} on one side only",
            f"  residuals: max |re-run - recorded| = {self.max_residual_difference_n:.3g} N",
        ]
        if self.first_difference_ns is not None:
            lines.append(f"  first difference at t = {self.first_difference_ns / NS_PER_S:.3f} s")
        for motor in range(MOTOR_COUNT):
            recorded, rerun = self.recorded_episodes[motor], self.rerun_episodes[motor]
            if recorded or rerun:
                lines.append(f"  motor {motor + 1}: recorded {_describe(recorded)}; re-run {_describe(rerun)}")
        lines.append("  result: IDENTICAL" if self.same else "  result: DIFFERENT")
        return "\n".join(lines)


def _describe(motor_episodes: tuple) -> str:
    if not motor_episodes:
        return "never faulty"
    clear = lambda t: "still faulty at the end" if t is None else f"clear {t:.3f} s"  # noqa: E731
    return ", ".join(f"onset {onset:.3f} s, {clear(end)}" for onset, end in motor_episodes)


def compare(recorded: DecisionSeries, rerun: Rerun, bag: str, parameters: str) -> FddComparison:
    """Compare two decision series sample by sample."""
    common = sorted(set(recorded) & set(rerun.decisions))
    differing = [s for s in common if recorded[s][0] != rerun.decisions[s][0]]
    one_sided = set(recorded) ^ set(rerun.decisions)
    residual_gaps = [abs(a - b) for s in common for a, b in zip(recorded[s][1], rerun.decisions[s][1])]
    return FddComparison(
        bag=bag,
        parameters=parameters,
        recorded=len(recorded),
        rerun=len(rerun.decisions),
        compared=len(common),
        identical=len(common) - len(differing),
        first_difference_ns=min(differing + sorted(one_sided), default=None),
        max_residual_difference_n=max(residual_gaps, default=0.0),
        rejected=rerun.rejected,
        recorded_episodes=episodes(recorded),
        rerun_episodes=episodes(rerun.decisions),
    )


def rerun_fdd(bag: str | Path, parameters: FddParameters) -> FddComparison:
    """Re-run the detector on `bag` with `parameters` and compare with the recorded decisions.

    Raises
    ------
    quad_bringup.bag_replay.BagReplayError, FddRerunError
        See :func:`read_recorded_run`.
    """
    run = read_recorded_run(bag)
    return compare(run.decisions, rerun_detector(run.inputs, parameters), run.bag, parameters.source)
