"""The whole flight controller of one vehicle, per sensor sample: outer loop, inner loop, fault handling, fallback, supervisor.

ROS-free core of the ``quad_control`` node (seed Fig. 6.1 / 7.1)::

    v_ref(t) --> VelocityLoop (every outer period) --> (phi_d, theta_d, u_f)
             --> inner loop (every sample) --> f1..f4

The inner loop is either the chapter-6 :class:`~quad_control.inner_loop.InnerLoop`,
which follows the fault mode given each sample (from the detector), or the
chapter-7 :class:`~quad_control.min_switching.MinSwitchingInnerLoop`, which picks its
gain from the state and reads no fault mode.

Fault handling (chapter 6). The detector's decision names the faulty motors; with it
come its residuals d_i [N], the input each motor delivers minus what it was commanded
(:mod:`quad_fdd.observer`). The controller flies:

- no faulty motor: the healthy controller;
- one faulty motor m (or m and its opposite, the pair the seed's conclusion (6.7) says
  the schemes also cover): the faulty controller of *m's* gain set (every motor has one,
  :func:`~quad_control.gains.catalogue.designs_by_motor`), about the trim
  :meth:`~quad_control.inner_loop.InnerLoop.trim` built from the force m delivers,
  estimated as F_m = (m's command) + d_m: 0 for a lost motor, the stuck force for a
  motor that lost control, k times its command for a loss of effectiveness k. A faulty
  motor's command is *held* at ``F_m +/- lost_motor_probe_n`` (:meth:`FlightController._plan`;
  above what it delivers when its residual was negative at the decision, below when
  positive): the motor does not follow it, and the probe margin makes the detector's
  residual -/+``lost_motor_probe_n`` while it is faulty and 0 once it works again, so
  its return shows whatever the fault was; the estimate stops moving once the residual
  is within half the probe (the motor follows its command again), so the held command
  never climbs after a recovering motor. A weakened motor (effectiveness k) held so
  settles where it delivers ``k P / (1 - k)``, P the probe: it flies as a stuck motor;
- a set no scheme flies (two adjacent motors, three or more, a motor with no gains, a
  stuck force no trim balances within the rotor limits, a vehicle tilted beyond the faulty
  designs' linearisation; :mod:`quad_control.fault_verdict`): an *unrecoverable*
  verdict naming the motors and why (:attr:`FlightController.verdicts`, once per cause),
  and, best effort, the faulty controller of the motor it was flying.

Chapter 7 beside a detector (``polytope`` given): the loop flies as it would without one,
and each decision is judged against what its design certifies (a loss of effectiveness of
one motor in [k_min, 1], :class:`~quad_control.fault_verdict.PolytopeJudge`); a fault
outside it is declared unrecoverable as above.

Fallback. A chapter-6 loop depends on the detector; when the detector goes silent,
:meth:`FlightController.fall_back` hands the vehicle to a chapter-7 loop (designed for
the loss of effectiveness of the motor last flown faulty, else of the inner design's
motor), started from the rotor forces the chapter-6 loop believes are delivered. It is
latched for the rest of the flight: going back would be a switch that no certificate covers.

Supervision. Each switch of the chapter-6 loop goes through a
:class:`~quad_control.switching_supervisor.MotorPairSupervisor` built from the gain
files' certificates (each motor's pair its own); the violations come back with the command.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple

from quad_control.fault_verdict import Polytope, PolytopeJudge, Verdict, tilt_beyond, trim_shortfall
from quad_control.gains.design import Design
from quad_control.inner_loop import CONTROLLER_INDEX, FAULTY, HEALTHY, InnerLoop, Problem, opposite
from quad_control.min_switching import AUGMENTED_MODEL, MinSwitchingInnerLoop, MinSwitchingOptions
from quad_control.outer_loop import AttitudeSetpoint, VelocityLoop
from quad_control.switching_supervisor import MotorPairSupervisor, SwitchingCertificate, SwitchingSupervisor, SwitchingViolation
from quad_sim.kinematics import clip
from quad_sim.params import VehicleParams

#: ``t [s] -> (vx, vy, vz)`` world velocity reference [m/s].
Reference = Callable[[float], Sequence[float]]
#: Time constant [s] of the low-pass on a faulty motor's delivered-force estimate (the residual's noise is ~0.03 N rms at
#: the seed's sensor noise; 50 ms keeps the trim within a few mN of it and follows a lost rotor's 0.1 s force decay).
ESTIMATE_TIME_CONSTANT_S = 0.05
#: For this long [s] after a motor is declared faulty its estimate follows the residual either way (it is still
#: converging); afterwards only as the fault grows worse (as the detector's, quad_fdd.detector). A lost rotor's force
#: decays as e^(-2 t / tau) (tau = 0.2 s, the speed lag): ~0.1 N is left after 0.3 s, which, kept as the trim, took
#: 0.45 m/s of heave on motor 4's ILOM flight; after 0.6 s it is < 0.01 N and motors 1-4 fly alike (test_fault_space.py).
SETTLE_S = 0.6
#: How long [s] a stuck force must exceed what its pair can balance before the flight is declared unrecoverable
#: (a stuck motor's estimate settles within ~0.2 s of the decision; a verdict is never given on a transient).
INFEASIBLE_FOR_S = 0.5


class ControlOutput(NamedTuple):
    """The answer to one sensor sample (a named tuple: built every sample, it costs half a frozen dataclass).

    Attributes
    ----------
    forces : tuple of 4 float
        Rotor demands f1..f4 to send [N].
    state : tuple of float
        The sample's controller state, :data:`quad_msgs_py.topics.CONTROL_STATE_FIELDS` order.
    mode : str
        Mode of the inner-loop gain or controller in use.
    switched : bool
        The active controller changed at this sample.
    violations : tuple of SwitchingViolation
        Certificate breaches this sample's switch created.
    unrecoverable : tuple of Verdict
        Unrecoverable verdicts first declared at this sample.
    motor : int
        The motor whose faulty controller flew (0 healthy, or a chapter-7 loop).
    """

    forces: tuple[float, float, float, float]
    state: tuple[float, ...]
    mode: str
    switched: bool
    violations: tuple[SwitchingViolation, ...]
    unrecoverable: tuple[Verdict, ...] = ()
    motor: int = 0


class _Plan(NamedTuple):
    """What the inner loop flies this sample."""

    mode: str
    motor: int | None
    delivered: Mapping[int, float] | None
    held: Mapping[int, float] | None


class FlightController:
    """Outer velocity loop + inner loop + fault handling + optional detector-free fallback + switching supervisor.

    Parameters
    ----------
    outer : VelocityLoop
        Its period must be a whole number of inner periods.
    inner : InnerLoop or MinSwitchingInnerLoop
    reference : callable
        ``t [s] -> (vx, vy, vz)`` [m/s].
    params : VehicleParams
        The design model.
    certificate : SwitchingCertificate or mapping of int to SwitchingCertificate
        What the inner design certifies (see :meth:`certificate_of`); by faulty motor for a
        chapter-6 loop with several motors' gains (one certificate applies to all).
    fallback : Design or mapping of int to Design, optional
        Chapter-7 gain file(s) flown by :meth:`fall_back` (chapter-6 inner loops only), by motor.
    fallback_options : MinSwitchingOptions
    lost_motor_probe_n : float
        Faulty mode: margin [N] by which a faulty motor is commanded above what it is
        estimated to deliver (see the module docstring); 0 = none.
    polytope : Polytope, optional
        Chapter-7 loops only: what the design certifies. Given, the controller reads the
        detector's decisions (:attr:`reads_fault_mode`) for the unrecoverable verdict alone
        (:class:`~quad_control.fault_verdict.PolytopeJudge`); the loop still reads none.
    """

    def __init__(
        self,
        outer: VelocityLoop,
        inner: InnerLoop | MinSwitchingInnerLoop,
        reference: Reference,
        params: VehicleParams,
        certificate: SwitchingCertificate | Mapping[int, SwitchingCertificate],
        fallback: Design | Mapping[int, Design] | None = None,
        fallback_options: MinSwitchingOptions = MinSwitchingOptions(),
        lost_motor_probe_n: float = 0.0,
        polytope: Polytope | None = None,
    ) -> None:
        ratio = outer.pi.dt / inner.dt
        if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(f"FlightController: outer period {outer.pi.dt} s is not a whole number of inner periods {inner.dt} s")
        if fallback is not None and not inner.reads_fault_mode:
            raise ValueError("FlightController: a fallback is for inner loops that read the detector; the chapter-7 loop reads none")
        if polytope is not None and inner.reads_fault_mode:
            raise ValueError("FlightController: a polytope judge is for chapter-7 loops; a chapter-6 loop reads the detector itself")
        if not (math.isfinite(lost_motor_probe_n) and lost_motor_probe_n >= 0.0):
            raise ValueError(f"FlightController: lost_motor_probe_n = {lost_motor_probe_n!r} N, expected >= 0")
        self.outer, self.inner, self.reference, self.params = outer, inner, reference, params
        self.dt = inner.dt
        if inner.reads_fault_mode:
            certificates = certificate if isinstance(certificate, Mapping) else {m: certificate for m in inner.motors}
            missing = sorted(set(inner.motors) - set(certificates))
            if missing:
                raise ValueError(f"FlightController: no switching certificate for motor(s) {missing}")
            self.supervisor: MotorPairSupervisor | SwitchingSupervisor = MotorPairSupervisor(certificates, inner.faulty_motor)
        else:
            if isinstance(certificate, Mapping):
                raise ValueError("FlightController: a chapter-7 loop has one certificate, not one per motor")
            self.supervisor = SwitchingSupervisor(certificate)
        if fallback is None or isinstance(fallback, Mapping):
            self._fallbacks: Mapping[int, Design] = dict(fallback or {})
        else:
            self._fallbacks = {int(fallback.model_args.get("faulty_motor", 3)): fallback}
        self._fallback_options = fallback_options
        self._fallback_name = ""
        self.switches = 0
        self.fallback_at: float | None = None
        self.fallback_reason = ""
        #: Every unrecoverable verdict declared so far, in time order.
        self.verdicts: list[Verdict] = []
        self._outer_every = round(ratio)
        self._probe = float(lost_motor_probe_n)
        self._estimate_gain = 1.0 - math.exp(-self.dt / ESTIMATE_TIME_CONSTANT_S)
        self._count = 0
        self._setpoint: AttitudeSetpoint | None = None
        self._index: int | None = None
        self._flown_motor = 0  # the motor whose faulty controller flew last sample (0: healthy)
        self._sent: list[tuple[float, ...] | None] = [None, None]  # the commands of the last two samples, oldest first
        self._estimates: dict[int, float] = {}  # faulty motor -> delivered force estimate [N]
        self._sides: dict[int, float] = {}  # faulty motor -> +1 probed above what it delivers, -1 below
        self._ages: dict[int, int] = {}  # faulty motor -> samples since its estimate began
        self._infeasible_since: float | None = None
        self._declared: list[Verdict] = []  # verdicts of the sample being answered
        self._causes: set[tuple[tuple[int, ...], str]] = set()  # (motors, cause) of the verdicts declared
        self._judge = None if polytope is None else PolytopeJudge(polytope, inner.dt)  # chapter 7 beside a detector

    @staticmethod
    def certificate_of(design: Design) -> SwitchingCertificate:
        """The switching certificate of an inner-loop design (chapter-7 rules are state-dependent)."""
        return SwitchingCertificate.from_design(design, state_dependent=design.model == AUGMENTED_MODEL)

    @property
    def steps(self) -> int:
        """Samples answered so far."""
        return self._count

    @property
    def reads_fault_mode(self) -> bool:
        """True while the flying inner loop, or the chapter-7 verdict, wants the detector's decision each sample."""
        return self.inner.reads_fault_mode or self._judge is not None

    @property
    def yaw_reference(self) -> str:
        """``"rate"`` when the third inner reference is r_ref [rad/s] (ILOM), else ``"angle"`` [rad]."""
        return "rate" if getattr(self.inner, "problem", None) is Problem.ILOM else "angle"

    @property
    def design_name(self) -> str:
        """Gain file of the flying inner loop (chapter 6: the motor whose faulty controller flew last)."""
        if self.fallback_at is not None:
            return self._fallback_name
        if isinstance(self.inner, InnerLoop):
            return self.inner.designs[self.inner.faulty_motor].name
        return self.supervisor.certificate.design

    @property
    def estimates(self) -> Mapping[int, float]:
        """Delivered-force estimates [N] of the motors declared faulty, by motor."""
        return dict(self._estimates)

    def status(self) -> dict[str, str]:
        """The controller's status values (``/diagnostics`` and the harness's flight log alike)."""
        return {
            "mode": self.inner.mode or "",
            "inner_design": self.design_name,
            "yaw_reference": self.yaw_reference,
            "switches": str(self.switches),
            "violations": str(len(self.supervisor.violations)),
            "samples": str(self.steps),
            "fallback": "" if self.fallback_at is None else f"t = {self.fallback_at:.3f} s: {self.fallback_reason}",
            "unrecoverable": "; ".join(v.describe() for v in self.verdicts),
        }

    def fall_back(self, t_s: float, reason: str) -> bool:
        """Hand the vehicle to the chapter-7 fallback from now on; False if there is none or it already flies."""
        if self._judge is not None:  # chapter 7: only the verdict read the detector; the loop flies on without it
            self._judge = None
            return True
        if not self._fallbacks or self.fallback_at is not None:
            return False
        motor = getattr(self.inner, "faulty_motor", 3)
        design = self._fallbacks.get(motor) or self._fallbacks[min(self._fallbacks)]
        initial = getattr(self.inner, "delivered_estimate", None)
        self.inner = MinSwitchingInnerLoop(design, self.params, self._fallback_options, initial_forces=initial)
        self._fallback_name = design.name
        self.fallback_at, self.fallback_reason = float(t_s), reason
        return True

    def step(
        self, t_s: float, measured: Sequence[float], faulty_motors: Sequence[int] | None = None, residuals: Sequence[float] | None = None
    ) -> ControlOutput:
        """Answer the sensor sample of time `t_s` [s].

        Parameters
        ----------
        t_s : float
            Sample time [s].
        measured : sequence of 12 float
            Measured 12-state in the order of :mod:`quad_sim.dynamics` (world velocity at indices 9-11 [m/s]).
        faulty_motors : sequence of int, optional
            Motors (1..4) the detector declares faulty, for a loop that reads the
            fault mode (:attr:`reads_fault_mode`); ignored otherwise.
        residuals : sequence of 4 float, optional
            The detector's residuals d_1..d_4 [N] of the same decision (relative to the
            command of the sample before it); without them a faulty motor is assumed to
            deliver what the design assumes (:meth:`~quad_control.inner_loop.InnerLoop.assumed_delivery`).
        """
        v_ref = self.reference(t_s)
        if self._count % self._outer_every == 0 or self._setpoint is None:
            self._setpoint = self.outer.step(v_ref, measured[9:12], float(measured[2]))
        self._count += 1
        self._declared = []
        motor = 0
        if self.inner.reads_fault_mode:
            if faulty_motors is None:
                raise ValueError(f"FlightController.step: t = {t_s} s: the {type(self.inner).__name__} needs the detector's decision")
            plan = self._plan(t_s, faulty_motors, residuals)
            if plan.mode == FAULTY and (tilt := tilt_beyond(measured)) is not None:
                self._declare(t_s, faulty_motors, f"tilted {tilt:.0f} deg in faulty mode: outside the faulty designs' linearisation about hover", cause="tilt")
            command = self.inner.step(self._setpoint, measured, plan.mode, plan.motor, plan.delivered, plan.held)
            motor = command.motor
        else:
            command = self.inner.step(self._setpoint, measured, None)
            if self._judge is not None and faulty_motors:
                outside = self._judge.update(faulty_motors, residuals, self._sent[0])
                if outside is not None:
                    self._declare(t_s, *outside, cause="polytope")
            elif self._judge is not None:
                self._judge.update((), None, None)
        index = CONTROLLER_INDEX[command.mode]
        switched = self._index is not None and (index != self._index or motor != self._flown_motor)
        previous_motor, self._flown_motor, self._index = self._flown_motor, motor, index
        violations: tuple[SwitchingViolation, ...] = ()
        if switched:
            self.switches += 1
            if self.fallback_at is None and isinstance(self.supervisor, MotorPairSupervisor):
                crossing = previous_motor if (previous_motor and motor and previous_motor != motor) else None
                violations = self.supervisor.switch(t_s, motor or previous_motor, from_motor=crossing)
            elif self.fallback_at is None:
                violations = self.supervisor.switch(t_s)
        self._sent = [self._sent[1], command.forces]
        state = (
            *map(float, v_ref),
            *command.reference,
            self._setpoint.thrust,  # CONTROL_STATE_FIELDS order
            float(index),
            float(self.fallback_at is not None),
            float(command.saturated),
        )
        return ControlOutput(command.forces, state, command.mode, switched, violations, tuple(self._declared), motor)

    # --- fault handling (chapter 6) ------------------------------------------------------------

    def _declare(self, t_s: float, motors: Sequence[int], reason: str, cause: str = "") -> None:
        """Record an unrecoverable verdict, once per (motors, `cause`), or per (motors, reason) without a cause."""
        motors = tuple(sorted(set(motors)))
        if (motors, cause or reason) in self._causes:
            return
        self._causes.add((motors, cause or reason))
        verdict = Verdict(float(t_s), motors, reason)
        self.verdicts.append(verdict)
        self._declared.append(verdict)

    def _plan(self, t_s: float, faulty_motors: Sequence[int], residuals: Sequence[float] | None) -> _Plan:
        """Choose the mode, the motor whose faulty controller flies, the trim's delivered forces and the held commands."""
        faulty = tuple(sorted(set(map(int, faulty_motors)))) if faulty_motors else ()
        self._update_estimates(faulty, residuals)
        if not faulty:
            self._infeasible_since = None
            return _Plan(HEALTHY, None, None, None)
        inner: InnerLoop = self.inner
        current = inner.faulty_motor if inner.mode == FAULTY else None
        if len(faulty) == 1:
            motor = faulty[0]
        else:
            motor = current if current in faulty else faulty[0]
            if not (len(faulty) == 2 and faulty[1] == opposite(faulty[0])):
                adjacent = len(faulty) == 2
                self._declare(
                    t_s,
                    faulty,
                    (
                        "two adjacent motors faulty: no remaining pair of opposite rotors can hold roll and pitch (the chapter-6 schemes fly "
                        "one motor, or two opposite ones)"
                        if adjacent
                        else f"{len(faulty)} motors faulty: fewer than two opposite rotors remain"
                    ),
                )
        if motor not in inner.motors:
            self._declare(t_s, (motor,), f"no gains for a fault of motor {motor} (gain sets for motors {', '.join(map(str, inner.motors))})")
            return _Plan(HEALTHY, None, None, None)
        pair = faulty if len(faulty) == 1 else tuple(m for m in faulty if m in (motor, opposite(motor)))
        if residuals is None:  # the design's assumption; the seed's ILOM probe on a lost motor
            lost = inner.problem is Problem.ILOM and self._probe > 0.0
            return _Plan(FAULTY, motor, None, {m: self._probe for m in pair} if lost else None)
        delivered = {m: self._estimates[m] for m in pair if m in self._estimates}
        if len(delivered) != len(pair):  # no command history yet (a fault at the first samples)
            return _Plan(FAULTY, motor, None, None)
        held = {m: f + self._sides[m] * self._probe for m, f in delivered.items()}
        self._check_feasible(t_s, pair, delivered)
        return _Plan(FAULTY, motor, delivered, held)

    def _update_estimates(self, faulty: tuple[int, ...], residuals: Sequence[float] | None) -> None:
        """Follow each faulty motor's delivered force: command two samples back (the one the residual is relative to) + residual, low-passed.

        A new estimate starts at its first raw value. For :data:`SETTLE_S` it follows either
        way, but holds still while the residual is within half the probe margin (the motor
        then follows its command: following it would raise the held command after a
        recovering motor); afterwards it follows only as the fault grows worse by more than
        half the probe (less delivered by a motor probed above, more by one probed below):
        following the residual's noise one way would ratchet it.
        """
        for m in [m for m in self._estimates if m not in faulty]:
            del self._estimates[m], self._sides[m], self._ages[m]
        sent = self._sent[0]
        if residuals is None or sent is None:
            return
        high = self.params.max_rotor_force
        for m in faulty:
            d = float(residuals[m - 1])
            raw = clip(sent[m - 1] + d, 0.0, high)
            if m not in self._estimates:
                self._estimates[m] = raw
                # Probe on the side the command already is: a motor delivering less than its command (lost,
                # weakened, stuck low) is held above what it delivers, one stuck high below, so the held
                # command never crosses the delivered force while the estimate settles.
                self._sides[m] = 1.0 if d <= 0.0 else -1.0
                self._ages[m] = 0
                continue
            self._ages[m] += 1
            settled = self._ages[m] * self.dt >= SETTLE_S
            if (raw - self._estimates[m]) * self._sides[m] < -0.5 * self._probe if settled else abs(d) >= 0.5 * self._probe:
                self._estimates[m] += self._estimate_gain * (raw - self._estimates[m])

    def _check_feasible(self, t_s: float, pair: tuple[int, ...], delivered: Mapping[int, float]) -> None:
        """Declare the flight unrecoverable once no faulty-mode trim has held for :data:`INFEASIBLE_FOR_S`.

        A stuck motor's opposite must deliver as much to balance its torque about the other arm;
        the carrying pair must then trim within the rotor limits with a margin
        (:func:`~quad_control.fault_verdict.trim_shortfall`).
        """
        shortfall = trim_shortfall(delivered, pair[0], self.params)
        if shortfall is None:
            self._infeasible_since = None
            return
        if self._infeasible_since is None:
            self._infeasible_since = t_s
        if t_s - self._infeasible_since >= INFEASIBLE_FOR_S:
            self._declare(t_s, pair, shortfall, cause="trim")
