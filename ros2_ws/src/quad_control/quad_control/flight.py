"""ROS-free closed-loop flight: plant + sensors + outer velocity loop + switched inner loop (seed 6.6, 7.6).

:func:`fly` runs the loop of seed Fig. 6.1 in one process at the inner-loop rate,
the outer loop every ``outer.pi.dt / inner.dt`` periods, and returns a
:class:`FlightRecord` of plain arrays for tests, plots and batch evaluation.
:func:`chapter6_flight` builds the whole loop from the committed gain files for
the seed's two scenarios (6.6.1 ILOC, 6.6.2 ILOM).

The fault mode reaches the inner loop through a *mode signal*, a callable
``(t, measured) -> "healthy" | "faulty"``: :class:`DelayedFaultMode` is the seed's
assumption (an FDD that reports the true fault after ``T_D``), :func:`always_healthy`
flies the healthy-mode controller alone, and a detector can be plugged in.

Reference profiles: the seed prints its heave-velocity demands only as plots
(Figs. 6.14, 6.19). :data:`FIG_6_14_HEAVE` and :data:`FIG_6_19_HEAVE` approximate
them by piecewise-constant levels of 0 and +/-0.5 m/s (the magnitude the text
gives, 6.6.1); see their docstrings for the breakpoints and why.

Chapter 7 (:func:`chapter7_flight`): the inner loop is a
:class:`~quad_control.min_switching.MinSwitchingInnerLoop`, which picks its gain from
the measured state and reads no fault mode (``mode_signal=None``); the scenario is
the time-varying loss of effectiveness of motor 3 of seed Fig. 7.10
(:data:`FIG_7_10_EFFECTIVENESS`) under the heave demand of Fig. 7.11(a)
(:data:`FIG_7_11_HEAVE`), both approximated from the text of 7.6.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quad_control.flight_controller import FlightController, Reference
from quad_control.inner_loop import FAULTY, HEALTHY, MODES, InnerLoop, InnerLoopOptions, Problem
from quad_control.min_switching import MinSwitchingInnerLoop, MinSwitchingOptions
from quad_control.outer_loop import VelocityLoop
from quad_control.switching_supervisor import SwitchingCertificate
from quad_control.synthesis.cli import GAINS_DIR
from quad_control.synthesis.gainfile import load_gain_file
from quad_sim.dynamics import Plant
from quad_sim.errors import SingularAttitudeError
from quad_sim.faults import FaultKind, FaultSchedule
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec, SensorModel

#: Committed gain files of this package.

ModeSignal = Callable[[float, np.ndarray], str]

#: Seed 6.6.2: motor 3 is off over these intervals [s].
ILOM_FAULT_INTERVALS = ((20.0, 39.0), (45.0, 60.0), (75.0, 85.0), (92.0, 104.0), (107.0, 110.0), (114.0, 120.0))
#: Seed 6.6.1: motor 3 stuck from t = 5 s (the seed's random LOC profile, Fig. 6.13, is not printed; held here).
ILOC_FAULT_INTERVALS = ((5.0, math.inf),)
#: Seed 6.4.2 detection delays T_D [s].
DETECTION_DELAY_S = {Problem.ILOC: 0.5, Problem.ILOM: 0.1}


@dataclass(frozen=True)
class HeaveProfile:
    """Piecewise-constant world velocity reference: zero horizontally, a heave level per segment.

    Attributes
    ----------
    times : tuple of float
        Increasing instants [s] at which the level changes.
    levels : tuple of float
        Heave velocity demands [m/s]; ``levels[0]`` before ``times[0]``,
        ``levels[i]`` from ``times[i - 1]`` on (``len(times) + 1`` values).
    """

    times: tuple[float, ...]
    levels: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.levels) != len(self.times) + 1:
            raise ValueError(f"HeaveProfile: {len(self.times)} change times need {len(self.times) + 1} levels, got {len(self.levels)}")
        if any(b <= a for a, b in zip(self.times, self.times[1:])) or not all(math.isfinite(v) for v in self.times + self.levels):
            raise ValueError(f"HeaveProfile: times {self.times} must be finite and increasing, levels finite")

    def __call__(self, t: float) -> tuple[float, float, float]:
        """Velocity reference ``(vx, vy, vz)`` [m/s] at time `t` [s]."""
        i = 0
        while i < len(self.times) and t >= self.times[i]:
            i += 1
        return (0.0, 0.0, self.levels[i])


#: Seed Fig. 6.14 (ILOC, 0-40 s), approximated: climb at 0.5 m/s over 5-15 s (the text has
#: f2, f4 above hover "between t = 5 s and t = 16 s to achieve the vertical velocity
#: demand"), hover, and land at -0.5 m/s from 30 s ("f2 and f4 are decreased ... between t = 30 s").
FIG_6_14_HEAVE = HeaveProfile((5.0, 15.0, 30.0), (0.0, 0.5, 0.0, -0.5))
#: Seed Fig. 6.19 (ILOM, 0-120 s), approximated: the text gives no levels or breakpoints, so
#: climb / hover / descend at 0, +/-0.5 m/s with every level spanning fault switches (climb
#: over the onset at 20 s and over 92-104 s, hover over 39/45 s, 75/85 s and 107/110/114 s,
#: descend over the recovery at 60 s).
FIG_6_19_HEAVE = HeaveProfile((10.0, 30.0, 50.0, 70.0, 90.0, 105.0), (0.0, 0.5, 0.0, -0.5, 0.0, 0.5, 0.0))

#: Seed Fig. 7.10, approximated: effectiveness k = 1 - LOE of motor 3 as ``(t [s], k)`` knots
#: (piecewise linear, a repeated time is a step). The figure is not printed; 7.6 names its
#: levels and times only: "LOE = 0.4" at t = 10 s, "a small fault, e.g. LOE = 0.1 at t = 32 s",
#: "LOE = 0.5" at t = 40 s. Read as steps, with a return to fault-free at 25 s in between
#: (the text calls the 0.1 at 32 s a new small fault, not a partial recovery; 25 s is our
#: choice), and the 0.5 (the polytope's degraded vertex) held to the end.
FIG_7_10_EFFECTIVENESS = ((0.0, 1.0), (10.0, 1.0), (10.0, 0.6), (25.0, 0.6), (25.0, 1.0), (32.0, 1.0), (32.0, 0.9), (40.0, 0.9), (40.0, 0.5))
#: Seed Fig. 7.11(a), approximated: the heave demand is not printed either; levels of 0 and
#: +/-0.5 m/s as in chapter 6, each fault change inside a level (onset at 10 s in a climb,
#: recovery at 25 s in a descent, 32 s in a hover, 40 s in a climb). Horizontal demands are 0 (7.6).
FIG_7_11_HEAVE = HeaveProfile((5.0, 15.0, 20.0, 28.0, 36.0, 44.0), (0.0, 0.5, 0.0, -0.5, 0.0, 0.5, 0.0))
#: Length of the seed's chapter-7 flights [s] (its last quoted event is at t = 44 s).
CH7_DURATION_S = 50.0


@dataclass(frozen=True)
class DelayedFaultMode:
    """Mode signal of an ideal detector: the true state of one motor, ``delay_s`` late.

    Attributes
    ----------
    faults : FaultSchedule
        The plant's true faults.
    motor : int
        Motor (1..4) watched.
    delay_s : float
        Detection delay T_D [s] (both onset and recovery), >= 0.
    """

    faults: FaultSchedule
    motor: int
    delay_s: float

    def __post_init__(self) -> None:
        if self.motor not in (1, 2, 3, 4):
            raise ValueError(f"DelayedFaultMode: motor = {self.motor!r}, expected 1..4")
        if not (math.isfinite(self.delay_s) and self.delay_s >= 0.0):
            raise ValueError(f"DelayedFaultMode: delay_s = {self.delay_s!r}, expected a delay >= 0 s")

    def __call__(self, t: float, measured: np.ndarray) -> str:
        """Mode at time `t` [s]; `measured` is unused."""
        return HEALTHY if self.faults.motor_state(self.motor, t - self.delay_s).kind is FaultKind.HEALTHY else FAULTY


def always_healthy(t: float, measured: np.ndarray) -> str:
    """Mode signal that never reports a fault: the healthy-mode controller flies alone."""
    return HEALTHY


@dataclass(frozen=True)
class FlightRecord:
    """One flight, sampled at the start of each control period (N samples).

    Attributes
    ----------
    time : numpy.ndarray, shape (N,)
        [s].
    state : numpy.ndarray, shape (N, 12)
        True state, the state order of quad_msgs_py/README.md, Conventions.
    measured : numpy.ndarray, shape (N, 12)
        What the controllers saw.
    velocity_reference : numpy.ndarray, shape (N, 3)
        World velocity demand [m/s].
    attitude_reference : numpy.ndarray, shape (N, 3)
        Inner-loop reference ``(phi_d, theta_d, psi_d)`` (ILOC) or ``(phi_d, theta_d, r_ref)`` (ILOM).
    thrust : numpy.ndarray, shape (N,)
        Outer loop's total thrust u_f [N].
    commands : numpy.ndarray, shape (N, 4)
        Rotor force demands sent [N].
    forces : numpy.ndarray, shape (N, 4)
        Rotor forces delivered [N].
    mode : numpy.ndarray of int, shape (N,)
        True operating mode of the watched motor: 1 fault-free, 2 faulty (seed Fig. 6.22).
    controller : numpy.ndarray of int, shape (N,)
        Active controller (the mode the inner loop used): 1 healthy (chapter 7: the healthy
        vertex or the constant gain), 2 faulty (chapter 7: the degraded vertex).
    lost_at : float or None
        Time [s] the vehicle was lost (the record stops there), None if it flew the whole duration.
    """

    time: np.ndarray
    state: np.ndarray
    measured: np.ndarray
    velocity_reference: np.ndarray
    attitude_reference: np.ndarray
    thrust: np.ndarray
    commands: np.ndarray
    forces: np.ndarray
    mode: np.ndarray
    controller: np.ndarray
    lost_at: float | None

    def switch_indices(self) -> np.ndarray:
        """Sample indices at which the active controller changed, shape (k,)."""
        return np.flatnonzero(np.diff(self.controller) != 0) + 1


def fly(
    plant: Plant,
    sensors: SensorModel,
    outer: VelocityLoop,
    inner: InnerLoop | MinSwitchingInnerLoop,
    reference: Reference,
    duration: float,
    mode_signal: ModeSignal | None,
) -> FlightRecord:
    """Fly the closed loop for `duration` [s] from the plant's current state.

    Parameters
    ----------
    plant : Plant
        The nonlinear plant (its fault schedule is the truth).
    sensors : SensorModel
        Measurement noise (and delay).
    outer : VelocityLoop
        Outer PI velocity loop; its sample time must be a whole number of inner periods.
    inner : InnerLoop or MinSwitchingInnerLoop
        Inner loop; its sample time is the control period.
    reference : callable
        ``t -> (vx, vy, vz)`` world velocity demand [m/s].
    duration : float
        Flight time [s], > 0.
    mode_signal : callable or None
        ``(t, measured) -> "healthy" | "faulty"``, e.g. :class:`DelayedFaultMode`, for an
        inner loop that reads the fault mode (``inner.reads_fault_mode``); None for one
        that does not (chapter 7).

    Returns
    -------
    FlightRecord
        Up to the end, or up to the sample before the vehicle was lost.
    """
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"fly: duration = {duration!r} s, expected > 0")
    if inner.reads_fault_mode != (mode_signal is not None):
        need = "needs a mode_signal" if inner.reads_fault_mode else "reads no fault mode: pass mode_signal=None"
        raise ValueError(f"fly: the inner loop {type(inner).__name__} {need}")
    # The node's per-sample core, without supervision or probe force (certificates are the tests' business here).
    try:
        control = FlightController(outer, inner, reference, plant.params, SwitchingCertificate(type(inner).__name__))
    except ValueError as exc:
        raise ValueError(f"fly: {exc}") from None
    dt = inner.dt
    n = int(round(duration / dt))
    t0 = plant.time
    motor = inner.faulty_motor
    time = t0 + dt * np.arange(n)
    state, measured = np.empty((n, 12)), np.empty((n, 12))
    v_ref, att_ref, thrust = np.empty((n, 3)), np.empty((n, 3)), np.empty(n)
    commands, forces = np.empty((n, 4)), np.empty((n, 4))
    mode, controller = np.empty(n, dtype=int), np.empty(n, dtype=int)
    x = plant.state
    lost_at = None
    for k in range(n):
        t = float(time[k])
        plant.time = t  # integer ticks re-anchor the plant clock: fault onsets land on exact sub-steps
        y = sensors.measure(x)
        out = control.step(t, y, None if mode_signal is None else _faulty_motors(mode_signal(t, y), motor))
        state[k], measured[k] = x, y
        v_ref[k], att_ref[k], thrust[k], controller[k] = out.state[0:3], out.state[3:6], out.state[6], out.state[7]
        commands[k] = out.forces
        forces[k] = plant.rotor_forces
        mode[k] = 1 if plant.faults.motor_state(motor, t).kind is FaultKind.HEALTHY else 2
        try:
            x = plant.step(out.forces, dt)
        except SingularAttitudeError:
            lost_at, n = t + dt, k + 1
            break
    arrays = {"time": time, "state": state, "measured": measured, "velocity_reference": v_ref, "attitude_reference": att_ref,
              "thrust": thrust, "commands": commands, "forces": forces, "mode": mode, "controller": controller}
    for name, array in arrays.items():
        arrays[name] = array[:n]
        arrays[name].setflags(write=False)
    return FlightRecord(**arrays, lost_at=lost_at)


def _faulty_motors(active: str, motor: int) -> tuple[int, ...]:
    """The detector decision a mode signal's ``"healthy"`` / ``"faulty"`` stands for (the inner loop's motor)."""
    if active not in MODES:
        raise ValueError(f"fly: mode signal gave {active!r}, expected one of {list(MODES)}")
    return (motor,) if active == FAULTY else ()


def fault_schedule(problem: Problem | str, intervals: Sequence[Sequence[float]] | None = None, motor: int = 3, params: VehicleParams | None = None) -> FaultSchedule:
    """The seed's fault of each problem on `motor` over `intervals` [s].

    ILOC: the motor is stuck at the hover force m g / 4 (its input cannot be
    manipulated, 6.2.1); ILOM: the motor is off (6.2.2). Default intervals
    :data:`ILOC_FAULT_INTERVALS` / :data:`ILOM_FAULT_INTERVALS`.
    """
    problem = Problem(problem)
    params = params or VehicleParams()
    if problem is Problem.ILOC:
        spans = ILOC_FAULT_INTERVALS if intervals is None else intervals
        entry = {"type": "loss_of_control", "motor": motor, "force": params.hover_force}
    else:
        spans = ILOM_FAULT_INTERVALS if intervals is None else intervals
        entry = {"type": "loss_of_motor", "motor": motor}
    return FaultSchedule.from_config([{**entry, "intervals": [list(s) for s in spans]}])


def chapter6_flight(
    problem: Problem | str,
    duration: float,
    *,
    faults: FaultSchedule | None = None,
    reference: Reference | None = None,
    mode_signal: ModeSignal | None = None,
    options: InnerLoopOptions = InnerLoopOptions(),
    detection_delay_s: float | None = None,
    noise: NoiseSpec = NoiseSpec(),
    seed: int = 0,
    params: VehicleParams | None = None,
    gains_dir: Path = GAINS_DIR,
) -> FlightRecord:
    """Fly a seed 6.6 scenario from hover at the origin with the committed gain files.

    Parameters
    ----------
    problem : Problem or str
        ``"iloc"`` (``ch6_iloc_inner``) or ``"ilom"`` (``ch6_ilom_inner``); the outer loop is ``ch6_outer_pi``.
    duration : float
        Flight time [s].
    faults : FaultSchedule, optional
        Default :func:`fault_schedule` of the problem (full seed schedule, motor 3).
    reference : callable, optional
        ``t -> (vx, vy, vz)`` [m/s]; default :data:`FIG_6_14_HEAVE` (ILOC) or :data:`FIG_6_19_HEAVE` (ILOM).
    mode_signal : callable, optional
        Default :class:`DelayedFaultMode` on the gain file's faulty motor with ``detection_delay_s``.
    options : InnerLoopOptions
        Re-initialisation and compensations.
    detection_delay_s : float, optional
        T_D [s]; default the seed's 0.5 (ILOC) or 0.1 (ILOM).
    noise : NoiseSpec
        Sensor noise variances; the seed's by default.
    seed : int
        Seed of the sensor noise.
    params : VehicleParams, optional
        Vehicle; Table 4.1 by default (the gain files are re-checked against it).
    gains_dir : Path
        Where the gain files are.

    Returns
    -------
    FlightRecord
    """
    problem = Problem(problem)
    params = params or VehicleParams()
    design = load_gain_file(Path(gains_dir) / f"ch6_{problem.value}_inner.yaml", params)
    outer_design = load_gain_file(Path(gains_dir) / "ch6_outer_pi.yaml", params)
    inner = InnerLoop(design, params, options)
    faults = fault_schedule(problem, motor=inner.faulty_motor, params=params) if faults is None else faults
    if reference is None:
        reference = FIG_6_14_HEAVE if problem is Problem.ILOC else FIG_6_19_HEAVE
    if mode_signal is None:
        delay = DETECTION_DELAY_S[problem] if detection_delay_s is None else detection_delay_s
        mode_signal = DelayedFaultMode(faults, inner.faulty_motor, delay)
    outer = VelocityLoop(outer_design.discrete_controllers["healthy"], params)
    plant = Plant(params, faults)
    sensors = SensorModel(noise, np.random.default_rng(seed))
    return fly(plant, sensors, outer, inner, reference, duration, mode_signal)


def loss_of_effectiveness_schedule(points: Sequence[Sequence[float]] = FIG_7_10_EFFECTIVENESS, motor: int = 3) -> FaultSchedule:
    """Time-varying loss of effectiveness of `motor`: ``(t [s], k)`` knots, default :data:`FIG_7_10_EFFECTIVENESS`."""
    return FaultSchedule.from_config([{"type": "loss_of_effectiveness", "motor": motor, "profile": {"points": [list(p) for p in points]}}])


def chapter7_flight(
    design: str,
    duration: float = CH7_DURATION_S,
    *,
    faults: FaultSchedule | None = None,
    reference: Reference | None = None,
    options: MinSwitchingOptions = MinSwitchingOptions(),
    noise: NoiseSpec = NoiseSpec(),
    seed: int = 0,
    params: VehicleParams | None = None,
    gains_dir: Path = GAINS_DIR,
) -> FlightRecord:
    """Fly the seed 7.6 scenario from hover at the origin with a chapter-7 state-feedback gain file; no fault detector.

    Parameters
    ----------
    design : str
        Gain file stem: ``ch7_switched_hinf_min``, ``ch7_switched_hinf_relaxed``,
        ``ch7_switched_h2_min``, ``ch7_switched_h2_relaxed`` or ``ch7_robust_h2_constant``;
        the outer loop is ``ch6_outer_pi``.
    duration : float
        Flight time [s].
    faults : FaultSchedule, optional
        Default :func:`loss_of_effectiveness_schedule` (Fig. 7.10 on the design's faulty motor).
    reference : callable, optional
        ``t -> (vx, vy, vz)`` [m/s]; default :data:`FIG_7_11_HEAVE`.
    options : MinSwitchingOptions
        Switching rule (default the design's own), rotor-lag compensation, heading.
    noise : NoiseSpec
        Sensor noise variances; the seed's by default.
    seed : int
        Seed of the sensor noise.
    params : VehicleParams, optional
        Vehicle; Table 4.1 by default (the gain files are re-checked against it).
    gains_dir : Path
        Where the gain files are.

    Returns
    -------
    FlightRecord
        ``controller`` is the gain the state-dependent rule picked (1 healthy vertex or constant, 2 degraded).
    """
    params = params or VehicleParams()
    inner_design = load_gain_file(Path(gains_dir) / f"{design}.yaml", params)
    outer_design = load_gain_file(Path(gains_dir) / "ch6_outer_pi.yaml", params)
    inner = MinSwitchingInnerLoop(inner_design, params, options)
    faults = loss_of_effectiveness_schedule(motor=inner.faulty_motor) if faults is None else faults
    outer = VelocityLoop(outer_design.discrete_controllers["healthy"], params)
    plant = Plant(params, faults)
    sensors = SensorModel(noise, np.random.default_rng(seed))
    return fly(plant, sensors, outer, inner, FIG_7_11_HEAVE if reference is None else reference, duration, None)
