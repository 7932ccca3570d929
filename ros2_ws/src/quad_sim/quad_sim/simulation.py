"""Simulation loop without ROS: the plant, the sensors, the clock and the command protocol.

The simulator owns time. Time advances in control periods of ``period_ns``
integer nanoseconds (so stamps never drift); within a period the plant
integrates at the physics rate with the period's rotor command held.

Command protocol (the node maps messages onto it):

- **lockstep**: the sample stamped t_k waits for a command stamped exactly t_k;
  only then does the plant advance to t_{k+1}. The result depends on nothing
  but the configuration and the commands' values: same seed, same samples.
- **real time**: the plant advances on a wall timer with the newest accepted
  command held, as real ESCs do; a command older than the last accepted one,
  or stamped in the future, is rejected.

A rejected command is counted by reason and never reaches the plant.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import NamedTuple

import numpy as np

from quad_sim.dynamics import STATE_SIZE, Plant, validate_rotor_command
from quad_sim.envelope import FlightEnvelope
from quad_sim.errors import CommandError, ParameterError, SingularAttitudeError
from quad_sim.faults import FaultSchedule, MotorFaultState
from quad_sim.kinematics import attitude_in_envelope
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec, SensorModel

NS_PER_S = 1_000_000_000


class SimMode(Enum):
    """How simulated time advances."""

    LOCKSTEP = "lockstep"
    REALTIME = "realtime"


class Outcome(Enum):
    """Where a simulation stands."""

    RUNNING = "running"
    COMPLETED = "completed"
    VEHICLE_LOST = "vehicle_lost"
    ABORTED = "aborted"  # stopped on purpose before its end (e.g. unknown input in lockstep)


class RejectReason(Enum):
    """Why a rotor command was refused."""

    MALFORMED = "malformed"
    NOT_FINITE = "not_finite"
    NEGATIVE = "negative"
    STALE = "stale"
    FUTURE = "future"
    FINISHED = "finished"


@dataclass(frozen=True)
class SimConfig:
    """Everything a simulation run depends on.

    Parameters
    ----------
    params : VehicleParams
        Vehicle (Table 4.1 by default).
    faults : FaultSchedule
        Actuator faults.
    noise : NoiseSpec
        Sensor noise variances.
    seed : int
        Seed of the sensor-noise generator (>= 0).
    mode : SimMode
        Lockstep (default) or real time.
    control_rate_hz : int
        Sensor/command rate [Hz]; 1e9 / rate must be a whole number of ns.
    physics_rate_hz : int
        RK4 rate [Hz], an integer multiple of the control rate, >= 1000.
    sensor_delay_s : float
        Measurement delay [s], a whole number of control periods.
    duration_s : float
        Run length [s]; ``inf`` runs until stopped.
    initial_state : tuple of 12 float
        Initial true state (hover at the origin by default).
    initial_command : tuple of 4 float or None
        Command held before the first one arrives (real-time mode); hover if None.
    envelope : FlightEnvelope
        Where the vehicle is lost (:mod:`quad_sim.envelope`).
    """

    params: VehicleParams = field(default_factory=VehicleParams)
    faults: FaultSchedule = field(default_factory=FaultSchedule)
    noise: NoiseSpec = field(default_factory=NoiseSpec)
    seed: int = 0
    mode: SimMode = SimMode.LOCKSTEP
    control_rate_hz: int = 250
    physics_rate_hz: int = 1000
    sensor_delay_s: float = 0.0
    duration_s: float = math.inf
    initial_state: tuple[float, ...] = (0.0,) * STATE_SIZE
    initial_command: tuple[float, ...] | None = None
    envelope: FlightEnvelope = field(default_factory=FlightEnvelope)

    def __post_init__(self) -> None:
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError(f"SimConfig.seed = {self.seed!r}: expected an integer >= 0")
        for name in ("control_rate_hz", "physics_rate_hz"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
                raise ParameterError(f"SimConfig.{name} = {value!r}: expected a positive integer [Hz]")
        if NS_PER_S % self.control_rate_hz:
            raise ParameterError(
                f"SimConfig.control_rate_hz = {self.control_rate_hz}: the period must be a whole number of nanoseconds (e.g. 100, 200, 250, 400, 500, 1000 Hz)"
            )
        if self.physics_rate_hz < 1000 or self.physics_rate_hz % self.control_rate_hz:
            raise ParameterError(
                f"SimConfig.physics_rate_hz = {self.physics_rate_hz}: expected >= 1000 Hz and an integer multiple of control_rate_hz = {self.control_rate_hz}"
            )
        delay = self.sensor_delay_s * self.control_rate_hz
        if not (math.isfinite(delay) and delay >= 0 and abs(delay - round(delay)) < 1e-9):
            raise ParameterError(
                f"SimConfig.sensor_delay_s = {self.sensor_delay_s!r}: expected >= 0 and a whole number of control periods ({1.0 / self.control_rate_hz:g} s)"
            )
        if not (self.duration_s > 0):
            raise ParameterError(f"SimConfig.duration_s = {self.duration_s!r}: expected > 0 s (inf for unlimited)")
        if len(self.initial_state) != STATE_SIZE or not all(math.isfinite(v) for v in self.initial_state):
            raise ParameterError(f"SimConfig.initial_state: expected {STATE_SIZE} finite values, got {self.initial_state!r}")
        if not attitude_in_envelope(self.initial_state[0], self.initial_state[1]):
            raise ParameterError(
                f"SimConfig.initial_state: roll {self.initial_state[0]!r} rad, pitch {self.initial_state[1]!r} rad is outside the "
                "flight envelope (|pitch| < 89 deg, not inverted): the vehicle would be lost at once"
            )
        if self.initial_command is not None:
            try:
                validate_rotor_command(self.initial_command)
            except CommandError as exc:
                raise ParameterError(f"SimConfig.initial_command: {exc}") from None

    @property
    def period_ns(self) -> int:
        """Control period [ns]."""
        return NS_PER_S // self.control_rate_hz


class Sample(NamedTuple):
    """What the simulator publishes for one instant (a NamedTuple: one is built per period, ~5x faster than a frozen dataclass).

    Attributes
    ----------
    stamp_ns : int
        Simulated time [ns].
    measured : numpy.ndarray, shape (12,)
        Sensor reading (noisy, delayed).
    true_state : numpy.ndarray, shape (12,)
        Ground truth.
    rotor_forces : numpy.ndarray, shape (4,)
        Delivered rotor forces [N].
    fault_states : tuple of MotorFaultState
        Motors 1..4 at this instant.
    """

    stamp_ns: int
    measured: np.ndarray
    true_state: np.ndarray
    rotor_forces: np.ndarray
    fault_states: tuple[MotorFaultState, ...]


class Simulation:
    """A run of the plant under the command protocol of :class:`SimMode`."""

    def __init__(self, config: SimConfig) -> None:
        self.config = config
        self.plant = Plant(config.params, config.faults, max_step=1.0 / config.physics_rate_hz)
        self.plant.reset(state=config.initial_state)
        self._state = self.plant.state  # the true state at stamp_ns (one copy per period: the envelope and the sample share it)
        self.sensors = SensorModel(
            config.noise,
            np.random.default_rng(config.seed),
            delay_samples=round(config.sensor_delay_s * config.control_rate_hz),
        )
        self.period_ns = config.period_ns
        self._period_s = self.period_ns / NS_PER_S
        self._end_ns = math.inf if math.isinf(config.duration_s) else round(config.duration_s * NS_PER_S)
        self.stamp_ns = 0
        self.outcome = Outcome.RUNNING
        self.lost_reason = ""
        self.abort_reason = ""
        self._tilt_limit_rad = config.envelope.tilt_limit_rad(config.params)
        self._envelope = config.envelope
        self._lockstep = config.mode is SimMode.LOCKSTEP
        # validated once here and in submit: the plant steps with it as it is (Plant.step_validated)
        self._command = validate_rotor_command(config.initial_command or (config.params.hover_force,) * 4)
        self._last_accepted_ns = -1
        self.accepted = 0
        self.rejected: Counter[RejectReason] = Counter()

    @property
    def finished(self) -> bool:
        """True once the run completed or the vehicle was lost."""
        return self.outcome is not Outcome.RUNNING

    @property
    def command(self) -> tuple[float, ...]:
        """The rotor command currently held [N]."""
        return self._command

    def sample(self) -> Sample:
        """Sensor reading and ground truth at the current time; call once per period."""
        true_state = self._state
        return Sample(
            stamp_ns=self.stamp_ns,
            measured=self.sensors.measure(true_state),
            true_state=true_state,
            rotor_forces=self.plant.rotor_forces,
            fault_states=self.plant.fault_states(),
        )

    def submit(self, stamp_ns: int, forces: Sequence[float]) -> RejectReason | None:
        """Offer a rotor command stamped `stamp_ns`; returns why it was refused, or None.

        In lockstep the command must answer the current sample (stamp equal to
        the current time); in real time it must be newer than the last accepted
        one and not from the future. An accepted command is held until replaced.
        After the end every command is refused with ``FINISHED``, uncounted.
        """
        if self.finished:
            return RejectReason.FINISHED  # answers to the final sample are expected; not counted
        reason: RejectReason | None
        try:
            command = validate_rotor_command(forces)
        except CommandError as exc:
            reason = RejectReason(exc.reason)
        else:
            reason = self._check_stamp(stamp_ns)
        if reason is not None:
            self.rejected[reason] += 1
            return reason
        self._command = command
        self._last_accepted_ns = stamp_ns
        self.accepted += 1
        return None

    def _check_stamp(self, stamp_ns: int) -> RejectReason | None:
        if stamp_ns > self.stamp_ns:
            return RejectReason.FUTURE
        if self._lockstep:
            return None if stamp_ns == self.stamp_ns and stamp_ns != self._last_accepted_ns else RejectReason.STALE
        return None if stamp_ns > self._last_accepted_ns else RejectReason.STALE

    @property
    def waiting_for_command(self) -> bool:
        """Lockstep: the current sample has not been answered yet."""
        return not self.finished and self._last_accepted_ns != self.stamp_ns

    def abort(self, reason: str) -> None:
        """End a running simulation at the current sample as :attr:`Outcome.ABORTED`, saying why."""
        if not self.finished:
            self.outcome = Outcome.ABORTED
            self.abort_reason = reason

    def advance(self) -> Outcome:
        """Integrate one control period with the held command.

        Returns the outcome afterwards; a lost vehicle (Euler singularity, or a
        state outside the flight envelope, :mod:`quad_sim.envelope`) ends the run
        with :attr:`Outcome.VEHICLE_LOST` at the sample reached.
        """
        if self.finished:
            raise RuntimeError(f"Simulation.advance: the run has ended ({self.outcome.value})")
        self.plant.time = self.stamp_ns / NS_PER_S
        try:
            state = self.plant.step_validated(self._command, self._period_s)
        except SingularAttitudeError as exc:
            self.outcome = Outcome.VEHICLE_LOST
            self.lost_reason = str(exc)
            return self.outcome
        outside = self._envelope.violation(state, self._tilt_limit_rad)
        if outside:  # as for the singularity, the last sample is the last one inside
            self.outcome = Outcome.VEHICLE_LOST
            self.lost_reason = f"t = {(self.stamp_ns + self.period_ns) / NS_PER_S:.3f} s: {outside}"
            return self.outcome
        self.stamp_ns += self.period_ns
        self._state = state
        if self.stamp_ns >= self._end_ns:
            self.outcome = Outcome.COMPLETED
        return self.outcome
