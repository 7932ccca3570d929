"""The detector's per-sample loop without ROS: pair inputs by stamp, correct, decide, predict.

:class:`quad_fdd.node.FddNode` converts messages and hands them to a
:class:`DetectorPipeline`; ``quad replay --through fdd`` feeds the same class
with the recorded inputs, so a re-run on a bag follows exactly the node's logic.

The sample stamped t_k is processed once both its sensor reading and the rotor
command that answers it (stamped t_k too) are in: correct the observer with the
reading, decide, then predict with the command. Samples are processed oldest
first; a sensor reading older than a processed sample is dropped (its command
never came). Inputs are therefore paired by stamp, never by arrival order.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import Any, NamedTuple

from quad_fdd.detector import Decision, DetectorConfig, FaultDetector, Recovery
from quad_fdd.observer import ActuatorObserver, ObserverEstimate, ObserverTuning
from quad_sim.errors import ParameterError
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec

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


def parameter_defaults() -> dict[str, Any]:
    """Every detector-node parameter with its default, by its ROS name.

    Returns
    -------
    dict of str to object
        ``control_rate_hz`` [Hz] and the ``vehicle.*``, ``noise.*``,
        ``observer.*`` and ``detector.*`` fields of
        :class:`~quad_sim.params.VehicleParams`, :class:`~quad_sim.sensors.NoiseSpec`,
        :class:`~quad_fdd.observer.ObserverTuning` and
        :class:`~quad_fdd.detector.DetectorConfig`, as a ROS parameter holds them:
        ``detector.recovery`` as its string value, ``detector.recovery_delay_s``
        as :data:`SAME_AS_DECISION_DELAY` for None (a ROS parameter has a type).
    """
    defaults: dict[str, Any] = {"control_rate_hz": 250}
    for prefix, cls in (("vehicle", VehicleParams), ("noise", NoiseSpec), ("observer", ObserverTuning), ("detector", DetectorConfig)):
        for field in fields(cls):
            default = field.default.value if isinstance(field.default, Recovery) else field.default
            defaults[f"{prefix}.{field.name}"] = SAME_AS_DECISION_DELAY if default is None else default
    return defaults


def _group(params: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    return {name.split(".", 1)[1]: value for name, value in params.items() if name.startswith(prefix + ".")}


def cores_from_parameters(params: Mapping[str, Any], where: str) -> tuple[ActuatorObserver, FaultDetector]:
    """Build the observer and the detector from the node's parameters.

    Parameters
    ----------
    params : mapping of str to object
        Parameter values by ROS name (see :func:`parameter_defaults`); missing
        names keep their defaults.
    where : str
        Where the values come from, for error messages.

    Raises
    ------
    quad_sim.errors.ParameterError
        A value is of the wrong type or out of range; the message names `where`.
    """
    values = {**parameter_defaults(), **params}
    vehicle = VehicleParams.from_mapping(_group(values, "vehicle"), source=f"{where} vehicle.*")
    noise = NoiseSpec.from_mapping(_group(values, "noise"), source=f"{where} noise.*")
    try:
        tuning = ObserverTuning(**_group(values, "observer"))
        detector = _group(values, "detector")
        detector["recovery"] = Recovery(detector["recovery"])
        if detector["recovery_delay_s"] == SAME_AS_DECISION_DELAY:
            detector["recovery_delay_s"] = None
        config = DetectorConfig(**detector)
        observer = ActuatorObserver(vehicle, noise, 1.0 / values["control_rate_hz"], tuning)
    except (TypeError, ValueError, ZeroDivisionError) as exc:
        raise ParameterError(f"{where}: {exc}") from None
    return observer, FaultDetector(config)


class DetectorPipeline:
    """Pairs sensor readings and rotor commands by stamp and runs observer + detector on each pair.

    Parameters
    ----------
    observer : ActuatorObserver
    detector : FaultDetector
    """

    def __init__(self, observer: ActuatorObserver, detector: FaultDetector) -> None:
        self.observer = observer
        self.detector = detector
        self._applied: tuple[float, ...] | None = None  # the command the observer last predicted with
        # Inputs waiting for their partner, by stamp. No stamp is in both (a pair is
        # processed as soon as it is complete), so each input completes at most its own sample.
        self._sensors: dict[int, Sequence[float]] = {}
        self._commands: dict[int, tuple[float, ...]] = {}
        self.last_ns = -1
        self.processed = 0

    def add_sensor(self, stamp_ns: int, state: Sequence[float]) -> list[ProcessedSample]:
        """Take the sensor reading (12-state) stamped `stamp_ns` [ns]; return the samples it completes.

        Raises
        ------
        RejectedInput
            The stamp is not newer than the last processed sample.
        """
        if stamp_ns <= self.last_ns:
            raise RejectedInput(f"sensor sample at {stamp_ns} ns is not newer than the last processed {self.last_ns} ns")
        command = self._commands.pop(stamp_ns, None)
        if command is None:
            _put(self._sensors, stamp_ns, state)
            return []
        return [self._process(stamp_ns, state, command)]

    def add_command(self, stamp_ns: int, forces: Sequence[float]) -> list[ProcessedSample]:
        """Take the rotor command f1..f4 [N] answering the sample `stamp_ns` [ns]; return the samples it completes.

        Raises
        ------
        RejectedInput
            The stamp is not newer than the last processed sample, or a force is not finite.
        """
        # A finite sum means finite forces; only a sum that overflowed needs each one checked.
        if stamp_ns <= self.last_ns or not (math.isfinite(sum(forces)) or all(map(math.isfinite, forces))):
            raise RejectedInput(f"rotor command at {stamp_ns} ns is stale or not finite")
        command = tuple(forces)
        state = self._sensors.pop(stamp_ns, None)
        if state is None:
            _put(self._commands, stamp_ns, command)
            return []
        return [self._process(stamp_ns, state, command)]

    def _process(self, stamp: int, state: Sequence[float], command: tuple[float, ...]) -> ProcessedSample:
        """Correct, decide and predict for the complete sample `stamp`; readings older than it are dropped."""
        if self._sensors:
            for older in [s for s in self._sensors if s < stamp]:
                del self._sensors[older]  # superseded: its command never came
        estimate = self.observer.correct(state)
        decision = self.detector.update(stamp, estimate.residuals, float(state[5]), self._applied)
        self.observer.predict(command)
        self._applied = command
        self.last_ns = stamp
        self.processed += 1
        return ProcessedSample(stamp, estimate, decision)


def _put(pending: dict[int, Any], stamp_ns: int, value: Any) -> None:
    """Buffer an input until its partner comes, keeping the newest :data:`MAX_PENDING`."""
    pending[stamp_ns] = value
    if len(pending) > MAX_PENDING:
        del pending[min(pending)]
