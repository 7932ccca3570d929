"""The whole flight controller of one vehicle, per sensor sample: outer loop, inner loop, fallback, supervisor.

ROS-free core of the ``quad_control`` node (seed Fig. 6.1 / 7.1)::

    v_ref(t) --> VelocityLoop (every outer period) --> (phi_d, theta_d, u_f)
             --> inner loop (every sample) --> f1..f4

The inner loop is either the chapter-6 :class:`~quad_control.inner_loop.InnerLoop`,
which follows the fault mode given each sample (from the detector), or the
chapter-7 :class:`~quad_control.min_switching.MinSwitchingInnerLoop`, which picks its
gain from the state and reads no fault mode.

Fallback. A chapter-6 loop depends on the detector; when the detector goes silent,
:meth:`FlightController.fall_back` hands the vehicle to a chapter-7 loop (designed for
the loss of effectiveness of the same motor), started from the rotor forces the
chapter-6 loop believes are delivered. It is latched for the rest of the flight: going
back would be a switch that no certificate covers.

Supervision. Each switch of the chapter-6 loop goes through a
:class:`~quad_control.switching_supervisor.SwitchingSupervisor` built from the gain
file's certificates; the violations come back with the command.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

from quad_control.inner_loop import CONTROLLER_INDEX, FAULTY, HEALTHY, InnerLoop, Problem
from quad_control.min_switching import AUGMENTED_MODEL, MinSwitchingInnerLoop, MinSwitchingOptions
from quad_control.outer_loop import AttitudeSetpoint, VelocityLoop
from quad_control.switching_supervisor import SwitchingCertificate, SwitchingSupervisor, SwitchingViolation
from quad_control.synthesis.design import Design
from quad_sim.params import VehicleParams

#: ``t [s] -> (vx, vy, vz)`` world velocity reference [m/s].
Reference = Callable[[float], Sequence[float]]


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
    """

    forces: tuple[float, float, float, float]
    state: tuple[float, ...]
    mode: str
    switched: bool
    violations: tuple[SwitchingViolation, ...]


class FlightController:
    """Outer velocity loop + inner loop + optional detector-free fallback + switching supervisor.

    Parameters
    ----------
    outer : VelocityLoop
        Its period must be a whole number of inner periods.
    inner : InnerLoop or MinSwitchingInnerLoop
    reference : callable
        ``t [s] -> (vx, vy, vz)`` [m/s].
    params : VehicleParams
    certificate : SwitchingCertificate
        What the inner design certifies (see :meth:`certificate_of`).
    fallback : Design, optional
        Chapter-7 gain file flown by :meth:`fall_back` (chapter-6 inner loops only).
    fallback_options : MinSwitchingOptions
    lost_motor_probe_n : float
        ILOM faulty mode: force [N] still demanded of the lost motor (see :meth:`_probed`); 0 = off.
    """

    def __init__(
        self,
        outer: VelocityLoop,
        inner: InnerLoop | MinSwitchingInnerLoop,
        reference: Reference,
        params: VehicleParams,
        certificate: SwitchingCertificate,
        fallback: Design | None = None,
        fallback_options: MinSwitchingOptions = MinSwitchingOptions(),
        lost_motor_probe_n: float = 0.0,
    ) -> None:
        ratio = outer.pi.dt / inner.dt
        if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(f"FlightController: outer period {outer.pi.dt} s is not a whole number of inner periods {inner.dt} s")
        if fallback is not None and not inner.reads_fault_mode:
            raise ValueError("FlightController: a fallback is for inner loops that read the detector; the chapter-7 loop reads none")
        if lost_motor_probe_n < 0.0:
            raise ValueError(f"FlightController: lost_motor_probe_n = {lost_motor_probe_n!r} N, expected >= 0")
        self.outer, self.inner, self.reference, self.params = outer, inner, reference, params
        self.dt = inner.dt
        self.supervisor = SwitchingSupervisor(certificate)
        self.switches = 0
        self.fallback_at: float | None = None
        self.fallback_reason = ""
        self._fallback = (fallback, fallback_options)
        self._outer_every = round(ratio)
        self._probe = lost_motor_probe_n
        self._count = 0
        self._setpoint: AttitudeSetpoint | None = None
        self._index: int | None = None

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
        """True while the flying inner loop wants the detector's decision each sample."""
        return self.inner.reads_fault_mode

    @property
    def yaw_reference(self) -> str:
        """``"rate"`` when the third inner reference is r_ref [rad/s] (ILOM), else ``"angle"`` [rad]."""
        return "rate" if getattr(self.inner, "problem", None) is Problem.ILOM else "angle"

    @property
    def design_name(self) -> str:
        """Gain file of the flying inner loop."""
        return self.supervisor.certificate.design if self.fallback_at is None else self._fallback[0].name

    def fall_back(self, t_s: float, reason: str) -> bool:
        """Hand the vehicle to the chapter-7 fallback from now on; False if there is none or it already flies."""
        design, options = self._fallback
        if design is None or self.fallback_at is not None:
            return False
        initial = getattr(self.inner, "delivered_estimate", None)
        self.inner = MinSwitchingInnerLoop(design, self.params, options, initial_forces=initial)
        self.fallback_at, self.fallback_reason = float(t_s), reason
        return True

    def step(self, t_s: float, measured: Sequence[float], faulty_motors: Sequence[int] | None = None) -> ControlOutput:
        """Answer the sensor sample of time `t_s` [s].

        Parameters
        ----------
        t_s : float
            Sample time [s].
        measured : sequence of 12 float
            Measured state, DESIGN.md order.
        faulty_motors : sequence of int, optional
            Motors (1..4) the detector declares faulty, for a loop that reads the
            fault mode (:attr:`reads_fault_mode`); ignored otherwise.
        """
        v_ref = self.reference(t_s)
        if self._count % self._outer_every == 0 or self._setpoint is None:
            self._setpoint = self.outer.step(v_ref, measured[9:12], float(measured[2]))
        self._count += 1
        if self.inner.reads_fault_mode:
            if faulty_motors is None:
                raise ValueError(f"FlightController.step: t = {t_s} s: the {type(self.inner).__name__} needs the detector's decision")
            command = self.inner.step(self._setpoint, measured, FAULTY if self.inner.faulty_motor in faulty_motors else HEALTHY)
        else:
            command = self.inner.step(self._setpoint, measured, None)
        index = CONTROLLER_INDEX[command.mode]
        switched = self._index is not None and index != self._index
        self._index = index
        violations: tuple[SwitchingViolation, ...] = ()
        if switched:
            self.switches += 1
            if self.fallback_at is None:
                violations = self.supervisor.switch(t_s)
        state = (
            *map(float, v_ref), *command.reference, self._setpoint.thrust,  # CONTROL_STATE_FIELDS order
            float(index), float(self.fallback_at is not None), float(command.saturated),
        )
        return ControlOutput(self._probed(command), state, command.mode, switched, violations)

    def _probed(self, command) -> tuple[float, float, float, float]:
        """Keep demanding a little of the lost motor in ILOM's faulty mode.

        The faulty controller has no use for the lost motor and drives it to 0 N;
        a motor commanded 0 N looks the same to the detector whether it works or
        not (residual = delivered - commanded = 0), so its return would never be
        seen and the vehicle would keep spinning on two rotors. A small probe force
        makes the residual -probe while the motor is lost and 0 once it is back.
        """
        if not (self._probe and command.mode == FAULTY and getattr(self.inner, "problem", None) is Problem.ILOM):
            return command.forces
        forces = list(command.forces)
        lost = self.inner.faulty_motor - 1
        forces[lost] = max(forces[lost], self._probe)
        return tuple(forces)
