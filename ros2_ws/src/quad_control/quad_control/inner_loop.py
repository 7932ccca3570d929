"""Chapter-6 inner loop: attitude errors -> switched controller -> four rotor forces (seed 6.3.1, Figs. 6.4/6.6).

One :class:`InnerLoop` runs either problem of seed 6.2, chosen by the gain file it
is built from:

- **ILOC** (``ch6_iloc_inner``, Fig. 6.4/6.6(a)): error ``[phi_d - phi, theta_d - theta,
  psi_d - psi]``; ``psi_d`` is the heading reference in healthy mode and switches to
  the *measured* yaw in faulty mode (yaw is given up while one motor is stuck).
- **ILOM** (``ch6_ilom_inner``, Fig. 6.6(b)): error ``[phi_d - phi, theta_d - theta,
  r_ref - r]``; ``r_ref`` = 0 in healthy mode and ``-(m g + u_z) d / k_r`` (the spin
  that makes the remaining pair lift ``m g + u_z``) in faulty mode.

The controller output is a rotor-force deviation ``delta_f`` (4) added to a trim
(:meth:`InnerLoop.trim`): ``u_f / 4`` per rotor in healthy mode and under ILOC, and
``u_f / 2`` on the two rotors that carry the vehicle with a lost motor (its
opposite is off: the pair lost/opposite then exerts no pitch torque, seed 6.2.2).
Commands are clipped to the rotor limits [0, 5] N.

Two runtime compensations are added to the seed's scheme; both were measured
necessary for ILOM (``test/test_flight_ch6.py`` re-checks each claim):

1. :class:`RotorLagCompensator`. Every design model (6.5)-(6.11) omits the rotor
   lag ``tau = 0.2 s`` of the plant. With it, the ILOM faulty loop (spinning plant,
   faulty controller) has a pole pair at -0.13 +/- 5.8j (damping 0.02), and closing
   the outer velocity loop around it (linearised in the yaw-rotating frame, where the
   spinning loop is time-invariant) gives +0.21 +/- 5.8j: the vehicle diverges.
   Inverting the lag down to ``tau_c = 0.05 s`` brings the inner loop back near its
   design (least damping 0.27, design 0.50) and the outer+inner loop to -0.28 +/- 2.7j,
   as damped as the outer PI on an ideal inner loop (-0.29 +/- 0.30j; a world-fixed
   mode shows at +/-|r| in the rotating frame). ``tau_c = 0.1 s`` leaves damping 0.14.
2. A first-order filter on ILOM's ``r_ref``. At every switch the seed's reference
   steps by |r_eq| = 3 rad/s; the yaw torque and the lift share f2 + f4, so the step
   drives both lifting rotors to 5 N for ~0.35 s: +3 m/s heave and 37 deg of tilt at
   each fault onset. Without compensation 1 as well the vehicle is lost ~10 s after
   the onset; with the filter alone it keeps a 10-17 deg wobble. The filter
   time constant 0.15 s is the best of a sweep over the seed's ILOM flight with the
   seed's rotor-speed lag (RMS heave error 0.147, 0.136, 0.136, 0.182, 0.261, 0.353,
   0.748 m/s for 0.1, 0.12, 0.15, 0.2, 0.25, 0.3, 0.5 s): slower filters hold back the
   natural spin-up, which costs lift, and more so now that the lifting rotors speed up
   along f = s^2 while the one turned off loses its force as e^(-2t/tau). (With a
   first-order force lag the best had been 0.25 s: 0.20, 0.14, 0.20, 0.57 m/s for
   0.15, 0.25, 0.3, 0.5 s.)

What is *not* compensated, and why: the faulty ILOM controller uses f1 both ways
about its trim of 0 N; the clipped negative half makes its f1 output settle near
-4 N, so the loop runs on f2 and f4 alone (roll torque turns into pitch as the body
spins). Linearised with f1 removed, the loop stays as damped (-0.29 slowest) apart
from that unreachable f1 direction, and it stays bounded in flight. A yaw-ahead
correction of (6.21)-(6.22) for the inner loop's lag at |r| (0.94 at -22 deg) moves
the slowest pole by less than 0.02 1/s: not needed.

Plain Python floats are used where it is hot (mixing, clipping, compensators); the
switched controller is :class:`quad_control.switched_controller.SwitchedController`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

from quad_control.outer_loop import AttitudeSetpoint, lost_motor_yaw_rate_reference
from quad_control.switched_controller import SwitchedController
from quad_control.synthesis.design import Design
from quad_sim.dynamics import forces_from_speeds, speeds_from_forces
from quad_sim.kinematics import clip
from quad_sim.params import VehicleParams

HEALTHY = "healthy"
FAULTY = "faulty"
MODES = (HEALTHY, FAULTY)
#: Chapter 7 (:mod:`quad_control.min_switching`): the degraded LOE vertex, and the one gain of a constant design.
DEGRADED = "degraded"
COMMON = "common"
#: Controller index per mode, as plotted by the seed (Figs. 6.13, 6.22: 1 fault-free, 2 faulty;
#: chapter 7: 1 healthy vertex or the constant gain, 2 degraded vertex).
CONTROLLER_INDEX = {HEALTHY: 1, FAULTY: 2, DEGRADED: 2, COMMON: 1}


class Problem(Enum):
    """Which chapter-6 problem an inner loop solves (seed 6.2)."""

    ILOC = "iloc"  # intermittent loss of control: one motor stuck
    ILOM = "ilom"  # intermittent loss of motor: one motor off

    @classmethod
    def of_design(cls, design: Design) -> Problem:
        """The problem a gain file's design was made for, from its model name."""
        by_model = {"iloc_rotational": cls.ILOC, "ilom_rotational": cls.ILOM}
        if design.model not in by_model:
            raise ValueError(f"design {design.name}: model {design.model!r} is not a chapter-6 inner-loop model; expected one of {sorted(by_model)}")
        return by_model[design.model]


@dataclass(frozen=True)
class InnerLoopOptions:
    """Settings of :class:`InnerLoop` beyond the gain file.

    Attributes
    ----------
    reinitialise : bool
        Re-initialise the incoming controller's state by (6.61) at each switch
        (True), or let both controllers share one state (the assumption of the
        dwell-time theorems, Remark 4).
    rotor_lag_compensation_s : float or None
        Target rotor time constant ``tau_c`` [s] of :class:`RotorLagCompensator`,
        in ``(0, tau]``; None sends the controller's forces to the rotors as they are.
    yaw_rate_reference_time_constant_s : float or None
        Time constant [s] of the first-order filter on ILOM's ``r_ref``; None
        switches ``r_ref`` as a step (the seed's scheme). Unused under ILOC.
    heading : float
        Healthy-mode heading reference ``psi_d`` under ILOC [rad].
    """

    reinitialise: bool = True
    rotor_lag_compensation_s: float | None = 0.05
    yaw_rate_reference_time_constant_s: float | None = 0.15
    heading: float = 0.0

    def __post_init__(self) -> None:
        for name in ("rotor_lag_compensation_s", "yaw_rate_reference_time_constant_s"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"InnerLoopOptions.{name} = {value!r}: expected a time constant > 0 s or None")
        if not math.isfinite(self.heading):
            raise ValueError(f"InnerLoopOptions.heading = {self.heading!r}: expected a finite angle [rad]")


class InnerCommand(NamedTuple):
    """One sample of the inner loop (a named tuple: built every sample, it costs half a frozen dataclass).

    Attributes
    ----------
    forces : tuple of 4 float
        Rotor force demands f1..f4 sent to the plant [N], within the rotor limits.
    reference : tuple of 3 float
        ``(phi_d, theta_d, psi_d)`` [rad] under ILOC, ``(phi_d, theta_d, r_ref)``
        [rad, rad, rad/s] under ILOM.
    error : tuple of 3 float
        Controller input e = reference - measured output (ILOC yaw error wrapped to [-pi, pi]).
    deviation : tuple of 4 float
        Controller output delta_f [N] (before trim, compensation and clipping).
    mode : str
        Active controller's mode, ``"healthy"`` or ``"faulty"``.
    saturated : int
        How many of the 4 demands were clipped at a rotor force limit.
    """

    forces: tuple[float, float, float, float]
    reference: tuple[float, float, float]
    error: tuple[float, float, float]
    deviation: tuple[float, float, float, float]
    mode: str
    saturated: int = 0


def clip_to_limits(wanted: Sequence[float], low: float, high: float) -> tuple[list[float], int]:
    """Rotor demands `wanted` [N] clipped to ``[low, high]``, and how many were clipped."""
    out = [clip(w, low, high) for w in map(float, wanted)]
    return out, sum(map(operator.ne, wanted, out))


class RotorLagCompensator:
    """Model-based inversion of the plant's rotor lag, with the rotor limits.

    The inner-loop controllers were designed for rotors that deliver the demanded
    force at once; the plant's rotors lag by ``tau`` (0.2 s, Table 4.1) in speed:
    ``s' = (sqrt(u) - s) / tau``, ``f = s^2`` (:mod:`quad_sim.dynamics`). This keeps
    an estimate ``s_hat`` of the rotor speeds — the exact zero-order-hold response
    of the lag to what was really sent (after clipping) — and sends::

        u = s_u^2,  s_u = s_hat + g (sqrt(f_want) - s_hat),  g = (1 - exp(-dt / tau_c)) / (1 - exp(-dt / tau))

    so that, off the limits, the rotor speed follows ``sqrt(f_want)`` with time
    constant ``tau_c`` instead of ``tau``, and the delivered force, linearised about
    any operating point, follows ``f_want`` with ``tau_c``. On the limits ``s_hat``
    still tracks the clipped command, so nothing winds up. ``tau_c = tau`` is the
    identity. A lost or stuck motor's estimate is wrong, but its command has no
    effect either.

    Parameters
    ----------
    params : VehicleParams
        Rotor time constant and limits.
    target_time_constant : float
        ``tau_c`` [s], ``0 < tau_c <= tau``.
    dt : float
        Control period [s].
    initial_forces : sequence of 4 float
        Delivered forces at the start [N], >= 0.
    """

    def __init__(self, params: VehicleParams, target_time_constant: float, dt: float, initial_forces: Sequence[float]) -> None:
        tau = params.rotor_time_constant
        if not (0.0 < target_time_constant <= tau):
            raise ValueError(f"RotorLagCompensator: target time constant {target_time_constant!r} s must be in (0, tau = {tau:g} s]")
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"RotorLagCompensator: dt = {dt!r} s must be > 0")
        self._decay = math.exp(-dt / tau)
        self._gain = (1.0 - math.exp(-dt / target_time_constant)) / (1.0 - self._decay)
        self._low, self._high = params.min_rotor_force, params.max_rotor_force
        forces = [float(f) for f in initial_forces]
        if len(forces) != 4 or not min(forces) >= 0.0:
            raise ValueError(f"RotorLagCompensator: expected 4 initial forces >= 0 N, got {forces}")
        self._speeds = speeds_from_forces(forces)

    @property
    def estimate(self) -> list[float]:
        """Estimated delivered forces f1..f4 [N]."""
        return forces_from_speeds(self._speeds)

    def command(self, wanted: Sequence[float]) -> tuple[list[float], int]:
        """Rotor demands [N] (clipped) for the wanted delivered forces, and how many were clipped; advances the estimate."""
        gain, decay = self._gain, self._decay
        targets = speeds_from_forces([float(w) for w in wanted])
        out, clipped = clip_to_limits(forces_from_speeds([s + gain * (w - s) for s, w in zip(self._speeds, targets)]), self._low, self._high)
        sent = speeds_from_forces(out)
        self._speeds = [u + (s - u) * decay for s, u in zip(self._speeds, sent)]
        return out, clipped


def rotor_demands(compensator: RotorLagCompensator | None, wanted: Sequence[float], params: VehicleParams) -> tuple[list[float], int]:
    """Rotor demands [N] for wanted delivered forces, through `compensator` if any, and how many were clipped."""
    if compensator is not None:
        return compensator.command(wanted)
    return clip_to_limits(wanted, params.min_rotor_force, params.max_rotor_force)


class InnerLoop:
    """Inner switched attitude loop of one chapter-6 problem (seed Figs. 6.4, 6.6).

    Parameters
    ----------
    design : Design
        ``ch6_iloc_inner`` or ``ch6_ilom_inner`` gain file contents with discrete
        controllers for ``"healthy"`` and ``"faulty"`` (error (3) -> delta_f (4) [N]).
    params : VehicleParams
        Vehicle (m g, d, k_r, rotor lag and limits).
    options : InnerLoopOptions
        Re-initialisation and compensation settings.
    initial_forces : sequence of 4 float, optional
        Delivered rotor forces at the start [N]; hover m g / 4 by default.

    Attributes
    ----------
    problem : Problem
    faulty_motor : int
        The motor (1..4) the faulty-mode controller assumes stuck or lost.
    controller : SwitchedController
        The two discrete controllers and their (re-initialised) state.
    dt : float
        Control period [s] (the controllers' sample time).
    """

    #: The chapter-6 loop follows the fault mode it is given each sample (see :func:`quad_control.flight.fly`).
    reads_fault_mode = True

    def __init__(
        self,
        design: Design,
        params: VehicleParams,
        options: InnerLoopOptions = InnerLoopOptions(),
        initial_forces: Sequence[float] | None = None,
    ) -> None:
        self.problem = Problem.of_design(design)
        if set(design.discrete_controllers) != set(MODES):
            raise ValueError(f"design {design.name}: expected discrete controllers for {list(MODES)}, got {list(design.discrete_controllers)}")
        self.faulty_motor = int(design.model_args.get("faulty_motor", 3))
        if self.faulty_motor not in (1, 2, 3, 4):
            raise ValueError(f"design {design.name}: faulty_motor = {self.faulty_motor!r}, expected 1..4")
        self.params = params
        self.options = options
        self.controller = SwitchedController(dict(design.discrete_controllers), HEALTHY, reinitialise=options.reinitialise)
        if self.controller.controllers[HEALTHY].shape != (4, 3):
            raise ValueError(f"design {design.name}: expected controllers with 3 inputs and 4 outputs, got shape {self.controller.controllers[HEALTHY].shape}")
        self.dt = float(self.controller.dt)
        forces = [params.hover_force] * 4 if initial_forces is None else [float(f) for f in initial_forces]
        lag = options.rotor_lag_compensation_s
        self._compensator = None if lag is None else RotorLagCompensator(params, lag, self.dt, forces)
        tc = options.yaw_rate_reference_time_constant_s
        self._r_ref_gain = 1.0 if tc is None else 1.0 - math.exp(-self.dt / tc)
        self._r_ref = 0.0
        lost = self.faulty_motor - 1
        self._off = (lost, (lost + 2) % 4)  # a lost motor and its opposite (ILOM faulty trim)

    @property
    def mode(self) -> str:
        """Mode of the active controller."""
        return self.controller.mode

    @property
    def delivered_estimate(self) -> list[float] | None:
        """The compensator's estimate of the delivered rotor forces [N] (None without compensation)."""
        return None if self._compensator is None else list(self._compensator.estimate)

    def trim(self, mode: str, thrust: float) -> tuple[float, float, float, float]:
        """Rotor forces [N] about which mode `mode` adds delta_f, for total thrust `thrust` = u_f [N].

        ``u_f / 4`` each, except ILOM's faulty mode: ``u_f / 2`` on the two rotors
        that carry the vehicle, 0 on the lost motor and its opposite (the spinning
        trim the faulty controller was designed about, seed 6.2.2).
        """
        if mode == FAULTY and self.problem is Problem.ILOM:
            half = 0.5 * thrust
            return tuple(0.0 if i in self._off else half for i in range(4))
        quarter = 0.25 * thrust
        return (quarter, quarter, quarter, quarter)

    def step(self, setpoint: AttitudeSetpoint, measured: Sequence[float], mode: str) -> InnerCommand:
        """One control period.

        Parameters
        ----------
        setpoint : AttitudeSetpoint
            The outer loop's latest ``phi_d``, ``theta_d``, ``u_f`` and virtual input.
        measured : sequence of 12 float
            Measured state, DESIGN.md order (phi, theta, psi [rad]; r [rad/s] at index 5).
        mode : str
            Mode the fault detection reports for this sample, ``"healthy"`` or ``"faulty"``.

        Returns
        -------
        InnerCommand
        """
        if mode not in MODES:
            raise ValueError(f"InnerLoop.step: mode {mode!r}, expected one of {list(MODES)}")
        phi, theta, psi, r = float(measured[0]), float(measured[1]), float(measured[2]), float(measured[5])
        if self.problem is Problem.ILOC:
            third_ref = self.options.heading if mode == HEALTHY else psi
            third_err = math.remainder(third_ref - psi, 2.0 * math.pi)
        else:
            raw = 0.0 if mode == HEALTHY else lost_motor_yaw_rate_reference(setpoint.virtual_input[2], self.params, self.faulty_motor)
            self._r_ref += self._r_ref_gain * (raw - self._r_ref)
            third_ref = self._r_ref
            third_err = third_ref - r
        error = (setpoint.roll - phi, setpoint.pitch - theta, third_err)
        if mode != self.controller.mode:
            self.controller.switch(mode, error)
        deviation = self.controller.step(error).tolist()
        wanted = [b + d for b, d in zip(self.trim(mode, setpoint.thrust), deviation)]
        forces, clipped = rotor_demands(self._compensator, wanted, self.params)
        return InnerCommand(tuple(forces), (setpoint.roll, setpoint.pitch, third_ref), error, tuple(deviation), mode, clipped)
