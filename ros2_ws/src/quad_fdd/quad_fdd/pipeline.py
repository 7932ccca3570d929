"""The detector's per-sample loop without ROS: correct and decide on each reading, predict on each command.

:class:`quad_fdd.node.FddNode` converts messages and hands them to a
:class:`DetectorPipeline`; ``quad replay --through fdd`` feeds the same class
with the recorded inputs, so a re-run on a bag follows exactly the node's logic.

The decision on the sample stamped t_k needs its sensor reading and the commands
before it, not the command that answers it: the observer is corrected with the
reading and the detector decides as soon as the reading is in (and the previous
sample has been predicted), and the command stamped t_k, when it comes, predicts
the observer to t_{k+1}. So the decision on t_k is out while the controller is
still computing its answer to t_k: in a lockstep graph the detector is off the
critical path (the controller waits for the decision on the previous sample).

Inputs are paired by stamp, never by arrival order: a reading waits while an
earlier sample awaits its command, a command waits for its reading. A command
newer than the sample awaiting one means that sample's command was lost: it is
predicted with the command in force (the last one applied, as a real motor
holds it), and the readings in between are processed in turn.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import Field, fields
from typing import Any, NamedTuple

import yaml

from quad_fdd.detector import CONFIG_RANGES, Decision, DetectorConfig, FaultDetector, Recovery
from quad_fdd.observer import ActuatorObserver, ObserverEstimate, ObserverTuning
from quad_msgs_py.parameters import ParameterSpec, field_default, parameter_table
from quad_sim.errors import ParameterError
from quad_sim.faults import FaultKind, FaultSchedule
from quad_sim.sim_parameters import checked_parameters, group, noise_parameters, vehicle_parameters

MAX_PENDING = 1000  # samples buffered while waiting for their partner message
SAME_AS_DECISION_DELAY = -1.0  # ROS value of detector.recovery_delay_s = None


class RejectedInput(ValueError):
    """An input the pipeline refuses (stale stamp, non-finite command); the message says which."""


class ProcessedSample(NamedTuple):
    """One processed sample (a named tuple, like its parts).

    Attributes
    ----------
    stamp_ns : int
        Stamp of the sample [ns].
    estimate : ObserverEstimate
        Observer output after the correction with the sample's reading.
    decision : Decision
        Decision published at `stamp_ns` (after the decision delay line).
    """

    stamp_ns: int
    estimate: ObserverEstimate
    decision: Decision


def _detector_default(field: Field[Any]) -> Any:
    """A DetectorConfig field's default as a ROS parameter holds it (a parameter has one type: no None, no Enum)."""
    default = field_default(field)
    if isinstance(default, Recovery):
        return default.value
    return SAME_AS_DECISION_DELAY if default is None else default


def _detector_range(name: str) -> tuple[float | None, float | None]:
    """The ROS parameter range of a DetectorConfig field: :data:`quad_fdd.detector.CONFIG_RANGES` (the None sentinel of
    ``recovery_delay_s`` included), 1..4 motors; none for the recovery rule's name."""
    if name == "max_faulty_motors":
        return 1, 4
    if name not in CONFIG_RANGES:
        return None, None
    low, high = CONFIG_RANGES[name]
    return (SAME_AS_DECISION_DELAY if name == "recovery_delay_s" else low), high


#: The detector node's ROS parameters (node-only ones included), declared by :class:`quad_fdd.node.FddNode`
#: and checked by the scenario loader: ``control_rate_hz`` [Hz] and the ``vehicle.*``, ``noise.*``,
#: ``observer.*`` and ``detector.*`` fields of :class:`~quad_sim.params.VehicleParams`,
#: :class:`~quad_sim.sensors.NoiseSpec`, :class:`~quad_fdd.observer.ObserverTuning` and
#: :class:`~quad_fdd.detector.DetectorConfig` (``detector.recovery`` as its string value,
#: ``detector.recovery_delay_s`` as :data:`SAME_AS_DECISION_DELAY` for None).
FDD_PARAMETERS = parameter_table(
    [
        ParameterSpec("control_rate_hz", 250, "sample rate of sensors and commands [Hz]", 1, 10000),
        ParameterSpec("always_publish_evaluation", False, "publish the evaluation-only stream every sample even with no subscriber yet (set when recording)"),
        ParameterSpec(
            "wait_for_decision_subscribers", 1, "hold the first decision until this many subscriptions match the decision topic (controller, recorder)", 0, 100
        ),
        ParameterSpec("ready_file", "", "file created once the decision publisher has its subscriptions (for a launcher: start the simulator after it)"),
        ParameterSpec(
            "ideal_decision_delay_s",
            -1.0,
            "ideal detector (the seed's assumption, 6.4.2): decide the true faulty motors this late [s]; -1 = the residual detector",
            -1.0,
            10.0,
        ),
        ParameterSpec("true_faults", "[]", "ideal detector only: the simulator's fault list as YAML text (quad_sim.faults.FaultSchedule.from_config)"),
        *vehicle_parameters("observer model, see quad_sim.VehicleParams"),
        *noise_parameters("sensor variance the gain is designed for, see quad_sim.sensors.NoiseSpec"),
        *(ParameterSpec(f"observer.{f.name}", field_default(f), "see quad_fdd.observer.ObserverTuning", 1e-9, 1e6) for f in fields(ObserverTuning)),
        *(
            ParameterSpec(
                f"detector.{f.name}",
                _detector_default(f),
                "see quad_fdd.detector.DetectorConfig" + (f"; {SAME_AS_DECISION_DELAY} = as detector.decision_delay_s" if f.name == "recovery_delay_s" else ""),
                *_detector_range(f.name),
            )
            for f in fields(DetectorConfig)
        ),
    ]
)


#: Parameters of the node itself (publishing and start-up), not of the detector it runs.
NODE_SETTINGS = ("always_publish_evaluation", "wait_for_decision_subscribers", "ready_file")


def parameter_defaults() -> dict[str, Any]:
    """The model, noise, observer and detector parameters of :data:`FDD_PARAMETERS` at their defaults, by ROS name."""
    return {name: spec.default for name, spec in FDD_PARAMETERS.items() if name not in NODE_SETTINGS}


def cores_from_parameters(params: Mapping[str, Any], where: str, *, noun: str = "parameter") -> tuple[ActuatorObserver, FaultDetector | IdealDetector]:
    """Build the observer and the detector from the node's parameters.

    Parameters
    ----------
    params : mapping of str to object
        Parameter values by ROS name (see :data:`FDD_PARAMETERS`); missing
        names keep their defaults.
    where : str
        Where the values come from, for error messages.
    noun : str
        What errors call a name ("parameter"; a scenario file says "key").

    Raises
    ------
    quad_sim.errors.ParameterError
        An unknown name, a value of the wrong type or out of range; the message names `where`.
    """
    values, vehicle, noise = checked_parameters(FDD_PARAMETERS, params, where, noun)
    try:
        tuning = ObserverTuning(**group(values, "observer"))
        detector = group(values, "detector")
        detector["recovery"] = Recovery(detector["recovery"])
        if detector["recovery_delay_s"] == SAME_AS_DECISION_DELAY:
            detector["recovery_delay_s"] = None
        config = DetectorConfig(**detector)
        observer = ActuatorObserver(vehicle, noise, 1.0 / values["control_rate_hz"], tuning)
    except (TypeError, ValueError, ZeroDivisionError) as exc:
        raise ParameterError(f"{where}: {exc}") from None
    delay = values["ideal_decision_delay_s"]
    if delay < 0.0:
        return observer, FaultDetector(config)
    try:
        faults = FaultSchedule.from_config(yaml.safe_load(values["true_faults"]), source=f"{where}: {noun} 'true_faults'")
    except yaml.YAMLError as exc:
        raise ParameterError(f"{where}: {noun} 'true_faults': not valid YAML: {exc}") from None
    return observer, IdealDetector(faults, delay)


class IdealDetector:
    """The seed's fault detector assumption (6.4.2): the true faulty motors, ``delay_s`` late.

    A drop-in for :class:`~quad_fdd.detector.FaultDetector` in :class:`DetectorPipeline`
    (the observer still runs, so the residual stream stays the observer's): the decision
    on the sample at t declares faulty every motor whose condition at ``t - delay_s``
    is not healthy (loss of effectiveness, loss of control or loss of motor). For studies
    of the controllers alone; a flight with it depends on no residual threshold.

    Parameters
    ----------
    faults : FaultSchedule
        The simulator's true faults.
    delay_s : float
        T_D [s], >= 0.
    """

    def __init__(self, faults: FaultSchedule, delay_s: float) -> None:
        if not (math.isfinite(delay_s) and delay_s >= 0.0):
            raise ValueError(f"IdealDetector: delay_s = {delay_s!r}: expected a delay >= 0 s")
        self.faults, self.delay_s = faults, delay_s
        self._delay_ns = round(delay_s * 1e9)

    def update(self, stamp_ns: int, residuals: Sequence[float], yaw_rate: float, commands: Sequence[float] | None = None) -> Decision:
        """The decision on the sample stamped `stamp_ns` [ns]; the other inputs are not read."""
        t = (stamp_ns - self._delay_ns) / 1e9
        states = self.faults.states(t) if t >= 0.0 else ()
        return Decision(stamp_ns, tuple(m for m, state in enumerate(states, start=1) if state.kind is not FaultKind.HEALTHY))


class DetectorPipeline:
    """Runs observer + detector on sensor readings and rotor commands paired by stamp (see the module docstring).

    Parameters
    ----------
    observer : ActuatorObserver
    detector : FaultDetector or IdealDetector
    """

    def __init__(self, observer: ActuatorObserver, detector: FaultDetector | IdealDetector) -> None:
        self.observer = observer
        self.detector = detector
        self._applied: tuple[float, ...] | None = None  # the command the observer last predicted with
        self._open: int | None = None  # the sample corrected and decided, awaiting its command
        # Inputs waiting, by stamp: readings behind the open sample, commands ahead of their reading.
        self._sensors: dict[int, Sequence[float]] = {}
        self._commands: dict[int, tuple[float, ...]] = {}
        self.last_ns = -1  # the last sample decided
        self._predicted_ns = -1  # the last sample predicted
        self.processed = 0

    def add_sensor(self, stamp_ns: int, state: Sequence[float]) -> list[ProcessedSample]:
        """Take the sensor reading (12-state) stamped `stamp_ns` [ns]; return the samples it lets be decided.

        Raises
        ------
        RejectedInput
            The stamp is not newer than the last decided sample.
        """
        if stamp_ns <= self.last_ns:
            raise RejectedInput(f"sensor sample at {stamp_ns} ns is not newer than the last processed {self.last_ns} ns")
        if self._open is None and not self._sensors and not self._commands:
            return [self._decide(stamp_ns, state)]  # nothing waits (the lockstep order): what _advance would do
        _put(self._sensors, stamp_ns, state)
        return self._advance()

    def add_command(self, stamp_ns: int, forces: Sequence[float]) -> list[ProcessedSample]:
        """Take the rotor command f1..f4 [N] answering the sample `stamp_ns` [ns]; return the samples it lets be decided.

        Raises
        ------
        RejectedInput
            The stamp is not newer than the last predicted sample, or a force is not finite.
        """
        # A finite sum means finite forces; only a sum that overflowed needs each one checked.
        if stamp_ns <= self._predicted_ns or not (math.isfinite(sum(forces)) or all(map(math.isfinite, forces))):
            raise RejectedInput(f"rotor command at {stamp_ns} ns is stale or not finite")
        if stamp_ns == self._open and not self._sensors and not self._commands:
            self._predict(stamp_ns, tuple(forces))  # the open sample's command, nothing else waits: what _advance would do
            return []
        _put(self._commands, stamp_ns, tuple(forces))
        return self._advance()

    def _advance(self) -> list[ProcessedSample]:
        """Decide and predict as far as the waiting inputs allow; the samples decided, oldest first."""
        done: list[ProcessedSample] = []
        sensors, commands = self._sensors, self._commands
        while True:
            opened = self._open
            if opened is None:
                if not sensors:
                    return done
                stamp = min(sensors)
                done.append(self._decide(stamp, sensors.pop(stamp)))
            elif opened in commands:
                self._predict(opened, commands.pop(opened))
            elif commands and max(commands) > opened:
                self._predict(opened, self._applied)  # a newer command came: the open sample's was lost
            else:
                return done

    def _decide(self, stamp: int, state: Sequence[float]) -> ProcessedSample:
        """Correct with the reading of sample `stamp` and decide; the sample stays open until its command."""
        estimate = self.observer.correct(state)
        decision = self.detector.update(stamp, estimate.residuals, float(state[5]), self._applied)
        self._open = self.last_ns = stamp
        self.processed += 1
        if self._commands:
            for older in [c for c in self._commands if c < stamp]:
                del self._commands[older]  # its reading never came
        return ProcessedSample(stamp, estimate, decision)

    def _predict(self, opened: int, command: tuple[float, ...] | None) -> None:
        """Predict the open sample (stamp `opened` [ns]) to the next with `command`.

        None (a lost first command, nothing in force yet) leaves the estimate where it is.
        """
        if command is not None:
            self.observer.predict(command)
            self._applied = command
        self._predicted_ns, self._open = opened, None


def _put(pending: dict[int, Any], stamp_ns: int, value: Any) -> None:
    """Buffer an input until its partner comes, keeping the newest :data:`MAX_PENDING`."""
    pending[stamp_ns] = value
    if len(pending) > MAX_PENDING:
        del pending[min(pending)]
