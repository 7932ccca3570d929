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
necessary for ILOM (``test/test_ch6_inner_loop.py`` linearised, and the flights of
quad_bringup/test/test_flight_ch6.py, re-check each claim):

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

The switched controller is :class:`quad_control.switched_controller.SwitchedController`.
:meth:`InnerLoop.step` is written readably (:meth:`~InnerLoop._step_readable`, plain
Python floats for the mixing, clipping and compensation) and runs compiled
(:func:`quad_control.kernels.inner_step`, the same numbers bit for bit: the whole sample
in one call) whenever the kernels are on and every mode's controller has one order.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from quad_control import kernels
from quad_control.gains.design import Design
from quad_control.outer_loop import AttitudeSetpoint
from quad_control.switched_controller import SwitchedController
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
_MOTORS = frozenset((1, 2, 3, 4))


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
    motor : int
        The motor (1..4) whose faulty controller flew; 0 in healthy mode.
    """

    forces: tuple[float, float, float, float]
    reference: tuple[float, float, float]
    error: tuple[float, float, float]
    deviation: tuple[float, float, float, float]
    mode: str
    saturated: int = 0
    motor: int = 0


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
        #: Estimated rotor speeds s_hat [sqrt(N)], shape (4,) (an array: :func:`quad_control.kernels.inner_step` advances it in place).
        self.speeds = np.array(speeds_from_forces(forces))

    @property
    def estimate(self) -> list[float]:
        """Estimated delivered forces f1..f4 [N]."""
        return forces_from_speeds(self.speeds.tolist())

    @property
    def constants(self) -> tuple[float, float, float, float]:
        """``(g, exp(-dt / tau), low, high)``: the speed gain, the lag's decay per sample and the rotor limits [N]."""
        return self._gain, self._decay, self._low, self._high

    def command(self, wanted: Sequence[float], fixed: Mapping[int, float] | None = None) -> tuple[list[float], int]:
        """Rotor demands [N] (clipped) for the wanted delivered forces, and how many were clipped; advances the estimate.

        `fixed` maps rotor indices (0..3) to demands [N] sent as they are (clipped, not
        compensated): a faulty motor's held command; the estimate follows what was sent.
        """
        gain, decay, speeds = self._gain, self._decay, self.speeds.tolist()
        targets = speeds_from_forces([float(w) for w in wanted])
        out, clipped = clip_to_limits(forces_from_speeds([s + gain * (w - s) for s, w in zip(speeds, targets)]), self._low, self._high)
        if fixed:
            for i, force in fixed.items():
                out[i] = clip(float(force), self._low, self._high)
        sent = speeds_from_forces(out)
        self.speeds[:] = [u + (s - u) * decay for s, u in zip(speeds, sent)]
        return out, clipped


def rotor_demands(
    compensator: RotorLagCompensator | None, wanted: Sequence[float], params: VehicleParams, fixed: Mapping[int, float] | None = None
) -> tuple[list[float], int]:
    """Rotor demands [N] for wanted delivered forces, through `compensator` if any, and how many were clipped.

    `fixed` (rotor index 0..3 -> demand [N]) overrides the demands of those rotors (see :meth:`RotorLagCompensator.command`).
    """
    if compensator is not None:
        return compensator.command(wanted, fixed)
    out, clipped = clip_to_limits(wanted, params.min_rotor_force, params.max_rotor_force)
    if fixed:
        for i, force in fixed.items():
            out[i] = clip(float(force), params.min_rotor_force, params.max_rotor_force)
    return out, clipped


def opposite(motor: int) -> int:
    """The motor (1..4) on the same arm axis as `motor` (M1-M3, M2-M4)."""
    return (motor + 1) % 4 + 1


def spin_rate_reference(u_z: float, params: VehicleParams, motor: int, pair_force: float = 0.0) -> float:
    """r_ref [rad/s]: the steady spin at which the two carrying rotors lift ``m g + u_z - pair_force`` (seed 6.3.1, Case B).

    `motor` (1..4) is the faulty motor; `pair_force` [N] is what it and its opposite
    deliver together (0 with a lost motor: the seed's ``-(m g + u_z) d / k_r``). The yaw
    torque ``d (f1 - f2 + f3 - f4)`` of the trim :meth:`InnerLoop.trim` is balanced by the
    rotational drag ``k_r r``: r = -(m g + u_z - 2 pair_force) d / k_r with M1 or M3
    faulty, the opposite sign with M2 or M4.
    """
    if motor not in (1, 2, 3, 4):
        raise ValueError(f"motor = {motor!r}: expected 1..4")
    sign = -1.0 if motor in (1, 3) else 1.0
    return sign * (params.weight + u_z - 2.0 * pair_force) * params.yaw_moment_coefficient / params.rotational_drag


def _faulty_key(motor: int) -> str:
    """The switched controller's mode name of the faulty controller for `motor`."""
    return f"{FAULTY}_m{motor}"


class InnerLoop:
    """Inner switched attitude loop of one chapter-6 problem (seed Figs. 6.4, 6.6), for a fault of any motor it has gains for.

    The healthy controller is shared by every motor's design (the catalogue's per-motor
    chapter-6 files keep it, :mod:`quad_control.gains.catalogue`); the faulty mode
    flies the faulty controller of the motor the detector isolates, about the trim of
    :meth:`trim` built from the force that motor is estimated to deliver.

    Parameters
    ----------
    design : Design or mapping of int to Design
        ``ch6_iloc_inner`` or ``ch6_ilom_inner`` gain file contents with discrete
        controllers for ``"healthy"`` and ``"faulty"`` (error (3) -> delta_f (4) [N]);
        or such designs by faulty motor (1..4), e.g.
        :func:`~quad_control.gains.catalogue.designs_by_motor`.
    params : VehicleParams
        Vehicle (m g, d, k_r, rotor lag and limits).
    options : InnerLoopOptions
        Re-initialisation and compensation settings.
    initial_forces : sequence of 4 float, optional
        Delivered rotor forces at the start [N]; hover m g / 4 by default.
    motor : int, optional
        The motor the faulty mode assumes until told otherwise (default: the single
        design's, or motor 3 if given, else the lowest one given).

    Attributes
    ----------
    problem : Problem
    motors : tuple of int
        Motors with a faulty controller, ascending.
    faulty_motor : int
        The motor (1..4) the faulty-mode controller assumes stuck or lost (the last one flown).
    controller : SwitchedController
        The controllers and their (re-initialised) state; modes ``healthy`` and ``faulty_m<k>``.
    dt : float
        Control period [s] (the controllers' sample time).
    """

    #: The chapter-6 loop follows the fault mode it is given each sample (see :class:`~quad_control.flight_controller.FlightController`).
    reads_fault_mode = True

    def __init__(
        self,
        design: Design | Mapping[int, Design],
        params: VehicleParams,
        options: InnerLoopOptions = InnerLoopOptions(),
        initial_forces: Sequence[float] | None = None,
        motor: int | None = None,
    ) -> None:
        designs = _by_motor(design)
        problems = {Problem.of_design(d) for d in designs.values()}
        if len(problems) != 1:
            raise ValueError(f"InnerLoop: designs {[d.name for d in designs.values()]} solve different problems {sorted(p.value for p in problems)}")
        self.problem = problems.pop()
        self.motors = tuple(sorted(designs))
        self.designs = MappingProxyType(designs)
        self.faulty_motor = motor if motor is not None else (3 if 3 in designs else self.motors[0])
        if self.faulty_motor not in designs:
            raise ValueError(f"InnerLoop: motor = {motor!r}: no design for it among motors {list(self.motors)}")
        healthy = designs[self.faulty_motor].discrete_controllers[HEALTHY]
        controllers = {HEALTHY: healthy}
        for m, d in designs.items():
            other = d.discrete_controllers[HEALTHY]
            if not all(np.array_equal(getattr(other, x), getattr(healthy, x)) for x in ("a", "b", "c", "d")) or other.dt != healthy.dt:
                raise ValueError(
                    f"design {d.name}: its healthy controller differs from {designs[self.faulty_motor].name}'s; the per-motor designs must "
                    "share one healthy controller"
                )
            controllers[_faulty_key(m)] = d.discrete_controllers[FAULTY]
        self.params = params
        self.options = options
        self.controller = SwitchedController(controllers, HEALTHY, reinitialise=options.reinitialise)
        if healthy.shape != (4, 3):
            raise ValueError(f"design {designs[self.faulty_motor].name}: expected controllers with 3 inputs and 4 outputs, got shape {healthy.shape}")
        self.dt = float(self.controller.dt)
        forces = [params.hover_force] * 4 if initial_forces is None else [float(f) for f in initial_forces]
        lag = options.rotor_lag_compensation_s
        self._compensator = None if lag is None else RotorLagCompensator(params, lag, self.dt, forces)
        tc = options.yaw_rate_reference_time_constant_s
        self._r_ref_gain = 1.0 if tc is None else 1.0 - math.exp(-self.dt / tc)
        self._r_ref = 0.0
        self._keys = {m: _faulty_key(m) for m in self.motors}
        self._kernel = self._kernel_arguments() if self.controller.kernel_pack is not None else None

    @property
    def mode(self) -> str:
        """Mode of the active controller, ``"healthy"`` or ``"faulty"``."""
        return HEALTHY if self.controller.mode == HEALTHY else FAULTY

    @property
    def delivered_estimate(self) -> list[float] | None:
        """The compensator's estimate of the delivered rotor forces [N] (None without compensation)."""
        return None if self._compensator is None else list(self._compensator.estimate)

    def assumed_delivery(self, thrust: float) -> float:
        """What the design assumes a faulty motor delivers [N] when no estimate is given: 0 (ILOM, lost) or ``u_f / 4`` (ILOC, stuck at its trim)."""
        return 0.0 if self.problem is Problem.ILOM else 0.25 * thrust

    def trim(self, mode: str, thrust: float, motor: int | None = None, delivered: Mapping[int, float] | None = None) -> tuple[float, float, float, float]:
        """Rotor forces [N] about which mode `mode` adds delta_f, for total thrust `thrust` = u_f [N].

        ``u_f / 4`` each in healthy mode. In faulty mode, with `motor` (default
        :attr:`faulty_motor`) delivering F [N] (`delivered`, else :meth:`assumed_delivery`):
        F on it and on its opposite (whose pitch or roll torque balances it; the opposite's own
        estimate if it is faulty too) and the rest shared by the other pair, which carries the
        vehicle. F = 0 is the seed's ILOM spinning trim (6.2.2: the lost motor and its opposite
        off, ``u_f / 2`` each on the pair); F = ``u_f / 4`` its ILOC trim (6.2.1, every rotor at
        ``u_f / 4``). The two forces are clipped so that the pair never goes negative.
        """
        if mode == HEALTHY:
            quarter = 0.25 * thrust
            return (quarter, quarter, quarter, quarter)
        m = self.faulty_motor if motor is None else motor
        o = opposite(m)
        given = delivered or {}
        f_m = max(0.0, float(given.get(m, self.assumed_delivery(thrust))))
        f_o = max(0.0, float(given.get(o, f_m)))
        if f_m + f_o > thrust:
            scale = max(thrust, 0.0) / (f_m + f_o)
            f_m, f_o = f_m * scale, f_o * scale
        pair = 0.5 * (thrust - f_m - f_o)
        return tuple(f_m if i == m - 1 else f_o if i == o - 1 else pair for i in range(4))

    def step(
        self,
        setpoint: AttitudeSetpoint,
        measured: Sequence[float],
        mode: str,
        motor: int | None = None,
        delivered: Mapping[int, float] | None = None,
        held: Mapping[int, float] | None = None,
    ) -> InnerCommand:
        """One control period.

        Parameters
        ----------
        setpoint : AttitudeSetpoint
            The outer loop's latest ``phi_d``, ``theta_d``, ``u_f`` and virtual input.
        measured : sequence of 12 float
            Measured 12-state in the order of :mod:`quad_sim.dynamics` (phi, theta, psi [rad]; r [rad/s] at index 5).
        mode : str
            Mode the fault detection reports for this sample, ``"healthy"`` or ``"faulty"``.
        motor : int, optional
            Faulty mode: the motor (1..4) to fly the faulty controller of (default :attr:`faulty_motor`).
        delivered : mapping of int to float, optional
            Faulty mode: estimated force [N] each faulty motor delivers (see :meth:`trim`).
        held : mapping of int to float, optional
            Faulty mode: demand [N] sent to each faulty motor as it is (it does not follow its
            command; what it is sent is for the detector to see its return).

        Returns
        -------
        InnerCommand
        """
        if mode not in MODES:
            raise ValueError(f"InnerLoop.step: mode {mode!r}, expected one of {list(MODES)}")
        if mode == FAULTY:
            motor = self.faulty_motor if motor is None else motor
            if motor not in self.designs:
                raise ValueError(f"InnerLoop.step: no faulty controller for motor {motor!r}; motors {list(self.motors)}")
            self.faulty_motor = motor
            if held and not held.keys() <= _MOTORS:
                raise ValueError(f"InnerLoop.step: held commands for motors {sorted(held)}; expected motors 1..4")
        if self._kernel is not None:
            return self._step_compiled(setpoint, measured, mode, motor, delivered, held)
        return self._step_readable(setpoint, measured, mode, motor, delivered, held)

    def _step_readable(
        self,
        setpoint: AttitudeSetpoint,
        measured: Sequence[float],
        mode: str,
        motor: int | None,
        delivered: Mapping[int, float] | None,
        held: Mapping[int, float] | None,
    ) -> InnerCommand:
        """:meth:`step` readably, once `mode` and `motor` are checked."""
        phi, theta, psi, r = float(measured[0]), float(measured[1]), float(measured[2]), float(measured[5])
        trim = self.trim(mode, setpoint.thrust, motor, delivered)
        if self.problem is Problem.ILOC:
            third_ref = self.options.heading if mode == HEALTHY else psi
            third_err = math.remainder(third_ref - psi, 2.0 * math.pi)
        else:
            raw = 0.0
            if mode == FAULTY:
                raw = spin_rate_reference(setpoint.virtual_input[2], self.params, motor, trim[motor - 1] + trim[opposite(motor) - 1])
            self._r_ref += self._r_ref_gain * (raw - self._r_ref)
            third_ref = self._r_ref
            third_err = third_ref - r
        error = (setpoint.roll - phi, setpoint.pitch - theta, third_err)
        key = HEALTHY if mode == HEALTHY else _faulty_key(motor)
        if key != self.controller.mode:
            self.controller.switch(key, error)
        deviation = self.controller.step(error).tolist()
        wanted = [b + d for b, d in zip(trim, deviation)]
        fixed = {m - 1: f for m, f in held.items()} if (held and mode == FAULTY) else None
        forces, clipped = rotor_demands(self._compensator, wanted, self.params, fixed)
        return InnerCommand(tuple(forces), (setpoint.roll, setpoint.pitch, third_ref), error, tuple(deviation), mode, clipped, motor if mode == FAULTY else 0)

    def _kernel_arguments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool, bool]:
        """What every sample of :func:`quad_control.kernels.inner_step` shares (see :meth:`_step_compiled`)."""
        p, compensator = self.params, self._compensator
        lag = compensator.constants if compensator is not None else (0.0, 0.0, p.min_rotor_force, p.max_rotor_force)
        constants = np.array([p.weight, p.yaw_moment_coefficient, p.rotational_drag, float(self.options.heading), self._r_ref_gain, *lag])
        constants.setflags(write=False)
        speeds = compensator.speeds if compensator is not None else np.zeros(4)
        return constants, speeds, np.zeros(22), self.problem is Problem.ILOM, compensator is not None

    def _step_compiled(
        self,
        setpoint: AttitudeSetpoint,
        measured: Sequence[float],
        mode: str,
        motor: int | None,
        delivered: Mapping[int, float] | None,
        held: Mapping[int, float] | None,
    ) -> InnerCommand:
        """:meth:`step` through :func:`quad_control.kernels.inner_step`: the same numbers as :meth:`_step_readable`, bit for bit.

        The kernel reads the controllers packed by the :class:`SwitchedController` (``kernel_pack``), the
        active mode's index and this sample's, and re-initialises when they differ; it advances the
        controller state and the compensator's speeds (its `speeds`, unused without one) in place.
        `constants`: ``(m g, d, k_r, psi_d, r_ref filter gain, compensator gain, decay, low, high)``.
        `io` (22): the held demands of rotors 1..4 and whether each has one (the kernel clears it), in;
        the demands, the error, delta_f, the third reference, the count clipped and the filtered r_ref, out.
        """
        constants, speeds, io, ilom, compensated = self._kernel
        controller = self.controller
        pack, calls, index = controller.kernel_pack
        faulty = mode == FAULTY
        key = self._keys[motor] if faulty else HEALTHY
        given_m = given_o = 0.0
        has_o = False
        if faulty:
            given = delivered or {}
            given_m = float(given[motor]) if motor in given else self.assumed_delivery(setpoint.thrust)
            other = given.get(opposite(motor))
            has_o = other is not None
            if has_o:
                given_o = float(other)
            if held:
                for m, force in held.items():
                    io[m - 1], io[m + 3] = force, 1.0
        switching = key != controller.mode
        roll, pitch, thrust, virtual_input, _ = setpoint
        phi, theta, psi, r = float(measured[0]), float(measured[1]), float(measured[2]), float(measured[5])
        kernels.inner_step(
            pack, calls, index[controller.mode], index[key], switching and controller.reinitialise, controller.state, speeds, io, constants,
            roll, pitch, thrust, virtual_input[2], phi, theta, psi, r, self._r_ref, faulty, motor if faulty else 0, given_m, has_o, given_o, ilom, compensated,
        )  # fmt: skip
        if switching:
            controller.switched_by_kernel(key)
        values = io.tolist()
        self._r_ref = values[21]
        return InnerCommand(
            tuple(values[8:12]), (roll, pitch, values[19]), tuple(values[12:15]), tuple(values[15:19]), mode, int(values[20]), motor if faulty else 0
        )


def _by_motor(design: Design | Mapping[int, Design]) -> dict[int, Design]:
    """Designs by the motor (1..4) their faulty mode is for; one design is keyed by its own ``faulty_motor``."""
    designs = {int(design.model_args.get("faulty_motor", 3)): design} if isinstance(design, Design) else dict(design)
    if not designs:
        raise ValueError("InnerLoop: no design")
    for m, d in designs.items():
        if m not in (1, 2, 3, 4):
            raise ValueError(f"design {d.name}: faulty_motor = {m!r}, expected 1..4")
        Problem.of_design(d)  # refuses a design that is no chapter-6 inner loop, before its controllers are looked at
        own = int(d.model_args.get("faulty_motor", 3))
        if own != m:
            raise ValueError(f"design {d.name} is for a fault of motor {own}, given as the design for motor {m}")
        if set(d.discrete_controllers) != set(MODES):
            raise ValueError(f"design {d.name}: expected discrete controllers for {list(MODES)}, got {list(d.discrete_controllers)}")
    return designs
