"""Chapter-7 inner loop: state-dependent (relaxed) min-switching state feedback that reads no fault mode.

Seed 7.5, Figs. 7.1/7.6: the outer velocity loop's ``phi_d``, ``theta_d`` (and a
fixed heading ``psi_d``) are tracked by a state feedback on the augmented state
of (7.83)::

    x~ = [phi - phi_d, theta - theta_d, psi - psi_d, p, q, r, z_phi, z_theta, z_psi]
    z' = [phi_d, theta_d, psi_d] - [phi, theta, psi]          (integrals of e_eta, 7.82)
    u  = trim + K_sigma x~                                      (seed: u = +K x~, no minus sign)

with the gain of the vertex sigma picked by the rule of the design, on the
*measured* augmented state at every control period, with no fault detector:

- ``"min"``: sigma = argmin_i x~' P_i x~ (7.12 / 7.69);
- ``"relaxed"``: keep the active i while x~' P_i x~ <= mu min_j x~' P_j x~, else the
  argmin (7.28 / 7.75), with the design's mu;
- ``"constant"``: the one gain of ``ch7_robust_h2_constant`` (7.5.3), never switches.

Hysteresis (``MinSwitchingOptions.hysteresis`` = mu_h). On the measured state the plain
rule chatters: near the origin the values x~' P_i x~ are close and the sensor noise flips
the argmin (~90 switches/s fault-free for the min H-inf design). With a band mu_h > 1 the
active i is kept while ``x~' P_i x~ <= mu_h min_j x~' P_j x~`` -- the form of (7.28),
on any design. It is certified, and refused otherwise, when the design is loaded
(:func:`quad_control.gains.switching_certificates.verify_hysteresis_band`): a switch then
lowers ``V = x~' P_sigma x~`` by mu_h at least, and if on every vertex of the LOE polytope
each active ``V_i`` decays on its band (S-procedure, the stability part of (7.29)/(7.77)
at mu_h), V decays along every trajectory and every LOE history: the loop stays globally
exponentially stable (continuous-time, without the rotor lag, as every chapter-7
certificate). A band up to the design's own (1 for min, its mu for relaxed) needs no new
certificate. A wider band is certified for stability (a decay rate), not for the design's
rho / J bound, which its LMIs prove for its own band only. With the committed min designs
every P_i already certifies its own gain on the whole polytope (multiplier 0), so every band
is certified; the check still runs on whatever the gain files hold. Measured (seed 1, the
thesis scenarios): fault-free 90.6 -> 0 switches/s (H-inf, mu_h = 1.1) and 16.0 -> 0
(H2, mu_h = 1.5); the loop then keeps the degraded vertex's gain through the flight (for
the H-inf design no band above max eig(P_healthy^-1 P_degraded) = 1.104 ever leaves it), with
heave losses at the fault steps within a point of the plain rule's (the plain rule flies
that gain 92-100 % of the faulty time anyway; quad_bringup/test/test_flight_ch7.py).

``P_i`` are the gain file's ``lyapunov/<mode>`` certificates and ``K_i`` its
``controllers[mode].d`` (shape (4, 9), N per state unit). The signs agree with
:func:`quad_control.gains.models.integral_augmented`: its A~ has
``z' = -angles`` (r_ref = 0), which is the derivative of the integral of the error
``reference - angle``; the design's loop is ``x~' = (A~ + B~_j K_i) x~``.

Reference entry. (7.83) keeps the raw angles in x~ and lets r_ref enter the
integrators only. Here the angle entries are the *errors* ``angle - reference``:
the rotational model's A has no angle columns (phi' = p, ... at hover), so for a
constant reference the shifted state obeys exactly the design model, and the
reference also acts through the angle gains, not only through the integrators
(the outer loop, designed for an inner bandwidth of 3.5 rad/s, needs that).
``MinSwitchingOptions(error_coordinates=False)`` flies the literal (7.83) form.

Discretisation (explicit, at the control period ``MinSwitchingOptions.dt``, default
0.004 s = 250 Hz, the inner rate of chapter 6; the chapter-7 gain files carry no
discretisation): the gains are static, so they are used as designed; the integrators are
forward Euler, ``z[k+1] = z[k] + dt e[k]`` with ``u[k]`` using ``z[k]`` -- the exact
zero-order-hold discretisation of ``z' = e`` for the held sample e[k]. The yaw error
is wrapped to [-pi, pi]. The integrators are not frozen at the rotor limits (the
design has no saturation; in the 7.6 flights the switched designs send 93-100 % of
their rotor commands inside the limits).

Trim and rotors. ``trim = u_f / 4`` per rotor (u_f from the outer loop); the design
inputs are rotor-force deviations. The plant's 0.2 s rotor lag is in no chapter-7
design model. :func:`frozen_loop_radius` closes each gain around each vertex *with*
the lag at the control rate (zero-order hold, the forward-Euler integrators, the
compensator if any). By default (``rotor_lag_compensation_s="auto"``) the loop uses
the chapter-6 :class:`~quad_control.inner_loop.RotorLagCompensator` (target 0.05 s)
when it lowers the worst frozen-loop radius (the slowest mode then decays faster).
Measured on the committed files (``test/test_ch7_inner_loop.py``): the switched H-inf
gains tolerate the 0.2 s lag (worst radius 0.9991) but decay faster compensated
(0.9904); the switched H2 gains need it (1.0042 without); the constant robust H2
gain is unstable on both vertices without it (1.0068) and stable at 0.05 s (0.9906).
So every committed design is compensated (a controller parameter,
``ch7_rotor_lag_compensation`` = auto | off | fixed, :mod:`quad_control.configuration`,
chooses otherwise). The flights agree (quad_bringup/test/test_flight_ch7.py): uncompensated, the
barely damped H-inf loops keep the rotors dithering, and a rotor whose speed lags (f
= s^2, seed 4.2) delivers the square of its mean speed, less than its mean demand:
~0.15-0.2 N of lift lost and 0.47 m/s of heave error at the end of a level, against
0.16 m/s compensated. (On a first-order force lag the compensator's gain of ~3.9 had
instead amplified the seed's sensor noise into the rotor limits until the relaxed
H-inf loop was lost.)
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg

from quad_control import kernels
from quad_control.gains.design import Design, DesignKind
from quad_control.gains.models import build_model
from quad_control.gains.switching_certificates import HysteresisCertificate, verify_hysteresis_band
from quad_control.inner_loop import COMMON, RotorLagCompensator, rotor_demands
from quad_control.outer_loop import AttitudeSetpoint
from quad_control.switching_rules import lyapunov_values
from quad_sim.linearisation import LinearModel
from quad_sim.params import VehicleParams

#: Model every chapter-7 state-feedback gain file must be designed for.
AUGMENTED_MODEL = "ch7_augmented_rotational"
STATE_SIZE = 9
#: Inner-loop period [s] (a few hundred Hz: the chapter-6 gain files' 250 Hz).
DEFAULT_DT_S = 0.004
#: ``rotor_lag_compensation_s`` value that compensates a design when that lowers its worst frozen-loop radius.
AUTO = "auto"
#: Target rotor time constant [s] used by :data:`AUTO` (the chapter-6 choice, :class:`~quad_control.inner_loop.InnerLoopOptions`).
AUTO_COMPENSATION_S = 0.05


class SwitchingRule(Enum):
    """How the gain is chosen each period."""

    MIN = "min"  # seed (7.12) / (7.69)
    RELAXED = "relaxed"  # seed (7.28) / (7.75)
    CONSTANT = "constant"  # one common gain (seed 7.5.3)


@dataclass(frozen=True)
class MinSwitchingOptions:
    """Settings of :class:`MinSwitchingInnerLoop` beyond the gain file.

    Attributes
    ----------
    rule : str or None
        ``"min"``, ``"relaxed"`` or ``"constant"``; None takes the design's own:
        ``"constant"`` for a ``state_feedback`` file, ``"relaxed"`` for a switched file
        solved with mu > 1, ``"min"`` otherwise. ``"min"`` is also allowed on a relaxed
        design (the relaxed inequalities (7.74)/(7.27) imply the min-switching ones,
        since mu P_j >= P_j), which compares the two rules on the same gains.
    rotor_lag_compensation_s : float, None or "auto"
        Target rotor time constant ``tau_c`` [s] of the
        :class:`~quad_control.inner_loop.RotorLagCompensator`, in ``(0, tau]``; None
        sends the demands as they are; ``"auto"`` uses :data:`AUTO_COMPENSATION_S` if that
        lowers the largest radius of the frozen loops (:func:`frozen_loop_radius`).
    heading : float
        Yaw reference ``psi_d`` [rad].
    error_coordinates : bool
        True: angle entries of x~ are ``angle - reference`` (see the module notes);
        False: the raw angles of (7.83), the reference entering through the integrators only.
    dt : float
        Control period [s], > 0.
    hysteresis : float or None
        Band mu_h >= 1 of the switching rule: the active i is kept while
        ``x~' P_i x~ <= mu_h min_j x~' P_j x~`` (see the module notes); None: the rule's own
        (1 for ``"min"``, the design's mu for ``"relaxed"``), the plain rule. A band beyond
        the rule's own must be certified for the design's P_i, K_i on its polytope, else the
        loop refuses it. Not for the constant gain.
    """

    rule: str | None = None
    rotor_lag_compensation_s: float | str | None = AUTO
    heading: float = 0.0
    error_coordinates: bool = True
    dt: float = DEFAULT_DT_S
    hysteresis: float | None = None

    def __post_init__(self) -> None:
        if self.rule is not None and self.rule not in {r.value for r in SwitchingRule}:
            raise ValueError(f"MinSwitchingOptions.rule = {self.rule!r}: expected None or one of {[r.value for r in SwitchingRule]}")
        lag = self.rotor_lag_compensation_s
        if lag is not None and lag != AUTO and not (isinstance(lag, (int, float)) and math.isfinite(lag) and lag > 0.0):
            raise ValueError(f"MinSwitchingOptions.rotor_lag_compensation_s = {lag!r}: expected a time constant > 0 s, None or {AUTO!r}")
        if not math.isfinite(self.heading):
            raise ValueError(f"MinSwitchingOptions.heading = {self.heading!r}: expected a finite angle [rad]")
        if not (isinstance(self.dt, (int, float)) and math.isfinite(self.dt) and self.dt > 0.0):
            raise ValueError(f"MinSwitchingOptions.dt = {self.dt!r}: expected a control period > 0 s")
        band = self.hysteresis
        if band is not None and not (isinstance(band, (int, float)) and not isinstance(band, bool) and math.isfinite(band) and band >= 1.0):
            raise ValueError(f"MinSwitchingOptions.hysteresis = {band!r}: expected None or a band mu_h >= 1")
        if band is not None and self.rule == SwitchingRule.CONSTANT.value:
            raise ValueError(f"MinSwitchingOptions.hysteresis = {band!r}: the constant rule does not switch (hysteresis needs 'min' or 'relaxed')")


class MinSwitchingCommand(NamedTuple):
    """One sample of the chapter-7 inner loop (a named tuple, like :class:`~quad_control.inner_loop.InnerCommand`).

    Attributes
    ----------
    forces : tuple of 4 float
        Rotor force demands f1..f4 sent to the plant [N], within the rotor limits.
    reference : tuple of 3 float
        ``(phi_d, theta_d, psi_d)`` [rad].
    error : tuple of 3 float
        ``reference - measured angles`` [rad] (yaw wrapped to [-pi, pi]).
    deviation : tuple of 4 float
        ``K_sigma x~`` [N] (before trim, compensation and clipping).
    mode : str
        Mode of the gain used this sample (a vertex name, or ``"common"`` for the constant gain).
    state : tuple of 9 float
        The augmented state x~ the gain and the rule saw (integrals before this sample's update).
    lyapunov : tuple of float
        ``x~' P_i x~`` per vertex, in the design's mode order (empty for the constant gain).
    saturated : int
        How many of the 4 demands were clipped at a rotor force limit.
    """

    forces: tuple[float, float, float, float]
    reference: tuple[float, float, float]
    error: tuple[float, float, float]
    deviation: tuple[float, float, float, float]
    mode: str
    state: tuple[float, ...]
    lyapunov: tuple[float, ...]
    saturated: int = 0


def frozen_loop_radius(gain: np.ndarray, vertex: LinearModel, params: VehicleParams, dt: float, compensation_s: float | None = None) -> float:
    """Spectral radius of one frozen gain on one vertex at the control rate, with the plant's rotor lag (stable iff < 1).

    The loop of :class:`MinSwitchingInnerLoop` linearised at hover with a constant
    reference (error coordinates) and no rotor limits: the rotational plant and the
    rotor lag ``f' = (u - f) / tau`` under a zero-order hold over `dt`, the integrators
    ``z[k+1] = z[k] - dt angles[k]``, ``w = K x~`` and, with compensation,
    ``u = f + g (w - f)`` (the :class:`~quad_control.inner_loop.RotorLagCompensator`
    with an exact estimate).

    Parameters
    ----------
    gain : numpy.ndarray, shape (4, 9)
        K_i [N per state unit].
    vertex : LinearModel
        A vertex of ``ch7_augmented_rotational`` (its first 6 states are the rotational plant).
    params : VehicleParams
        Rotor time constant tau [s].
    dt : float
        Control period [s].
    compensation_s : float or None
        Target time constant ``tau_c`` [s] of the compensator, None for none.

    Returns
    -------
    float
    """
    gain = np.asarray(gain, dtype=float)
    if gain.shape != (4, STATE_SIZE) or vertex.a.shape != (STATE_SIZE, STATE_SIZE):
        raise ValueError(f"frozen_loop_radius: expected a (4, 9) gain and a 9-state vertex, got {gain.shape} and {vertex.a.shape}")
    tau = params.rotor_time_constant
    a6, b6 = np.asarray(vertex.a, dtype=float)[:6, :6], np.asarray(vertex.b, dtype=float)[:6]
    # [x (6), f (4)] driven by the held command u (4): one matrix exponential gives the ZOH pair.
    cont = np.zeros((14, 14))
    cont[:6, :6], cont[:6, 6:10] = a6, b6
    cont[6:10, 6:10], cont[6:10, 10:] = -np.eye(4) / tau, np.eye(4) / tau
    zoh = scipy.linalg.expm(cont * dt)
    phi, gamma = zoh[:10, :10], zoh[:10, 10:]
    g = 1.0 if compensation_s is None else (1.0 - math.exp(-dt / compensation_s)) / (1.0 - math.exp(-dt / tau))
    # u = g K [x; z] + (1 - g) f over the loop state X = [x (6), f (4), z (3)]
    u_of = np.zeros((4, 13))
    u_of[:, :6], u_of[:, 10:], u_of[:, 6:10] = g * gain[:, :6], g * gain[:, 6:], (1.0 - g) * np.eye(4)
    loop = np.zeros((13, 13))
    loop[:10, :10] = phi
    loop[:10] += gamma @ u_of
    loop[10:, 10:] = np.eye(3)
    loop[10:, :3] = -dt * np.eye(3)
    return float(np.abs(np.linalg.eigvals(loop)).max())


@functools.lru_cache(maxsize=256)
def _auto_compensation(gains: tuple[bytes, ...], model: str, model_args: tuple[tuple[str, Any], ...], params: VehicleParams, dt: float) -> float | None:
    """:data:`AUTO`: :data:`AUTO_COMPENSATION_S` if it lowers the worst frozen-loop radius of these gains on the model's vertices, else None.

    Keyed on the gains' bytes (each (4, 9) float64), the model, its arguments and the period:
    the eigenvalue problems are solved once per process for each design flown.
    """
    vertices = build_model(model, params, **dict(model_args)).models
    ks = [np.frombuffer(k, dtype=float).reshape(4, STATE_SIZE) for k in gains]

    def worst(compensation: float | None) -> float:
        return max(frozen_loop_radius(k, v, params, dt, compensation) for k in ks for v in vertices)

    return AUTO_COMPENSATION_S if worst(AUTO_COMPENSATION_S) < worst(None) else None


@functools.lru_cache(maxsize=64)
def _band_certificate(
    gains: tuple[bytes, ...],
    lyapunov: tuple[bytes, ...],
    modes: tuple[str, ...],
    model: str,
    model_args: tuple[tuple[str, Any], ...],
    params: VehicleParams,
    band: float,
    name: str,
) -> HysteresisCertificate:
    """:func:`~quad_control.gains.switching_certificates.verify_hysteresis_band` on the model's vertices, once per process.

    Keyed like :func:`_auto_compensation`: the gains' and P_i's bytes ((4, 9) and (9, 9) float64) and the band.
    """
    vertices = [(v.a, v.b) for v in build_model(model, params, **dict(model_args)).models]
    ks = [np.frombuffer(k, dtype=float).reshape(4, STATE_SIZE) for k in gains]
    ps = [np.frombuffer(p, dtype=float).reshape(STATE_SIZE, STATE_SIZE) for p in lyapunov]
    return verify_hysteresis_band(ks, ps, vertices, band, modes, f"design {name}")


def design_rule(design: Design) -> SwitchingRule:
    """The switching rule a chapter-7 state-feedback design was solved for (see :class:`MinSwitchingOptions`)."""
    if design.kind is DesignKind.STATE_FEEDBACK:
        return SwitchingRule.CONSTANT
    if design.kind is DesignKind.SWITCHED_STATE_FEEDBACK:
        return SwitchingRule.RELAXED if float(design.achieved.get("mu", 1.0)) > 1.0 else SwitchingRule.MIN
    raise ValueError(
        f"design {design.name}: kind {design.kind.value!r} is not a chapter-7 state feedback (expected 'switched_state_feedback' or 'state_feedback')"
    )


class MinSwitchingInnerLoop:
    """The chapter-7 inner attitude loop at the control rate (seed Figs. 7.1, 7.6); reads no fault mode.

    Parameters
    ----------
    design : Design
        A chapter-7 state-feedback gain file on ``ch7_augmented_rotational``:
        ``ch7_switched_{hinf,h2}_{min,relaxed}`` or ``ch7_robust_h2_constant``.
    params : VehicleParams
        Vehicle (rotor lag and limits).
    options : MinSwitchingOptions
        Rule, compensation, heading, coordinates, period.
    initial_forces : sequence of 4 float, optional
        Delivered rotor forces at the start [N]; hover m g / 4 by default.

    Attributes
    ----------
    rule : SwitchingRule
    modes : tuple of str
        Vertex names, in the order of the gains and Lyapunov matrices.
    gains : tuple of numpy.ndarray
        K_i, shape (4, 9) each [N per rad, N per rad/s, N per rad s].
    lyapunov : tuple of numpy.ndarray
        P_i, shape (9, 9) each (empty for the constant gain).
    mu : float
        Relaxation factor of the relaxed rule (1 otherwise): the band the design was solved for.
    band : float
        Hysteresis band mu_h in use (``options.hysteresis``, else `mu`; 1 for the constant gain).
    band_certificate : HysteresisCertificate or None
        The certificate of a band beyond `mu` (None when none was needed).
    faulty_motor : int
        Motor (1..4) whose loss of effectiveness the polytope models (for the flight record only).
    dt : float
        Control period [s].
    integrals : numpy.ndarray, shape (3,)
        z = integrals of ``reference - angles`` [rad s].
    active : int or None
        Index of the gain in use (None before the first sample).
    switches : int
        Number of changes of the active gain so far.
    """

    #: The chapter-7 loop picks its gain from the state; a fault mode is never read (see :class:`~quad_control.flight_controller.FlightController`).
    reads_fault_mode = False

    def __init__(
        self,
        design: Design,
        params: VehicleParams,
        options: MinSwitchingOptions = MinSwitchingOptions(),
        initial_forces: Sequence[float] | None = None,
    ) -> None:
        if design.model != AUGMENTED_MODEL:
            raise ValueError(f"design {design.name}: model {design.model!r} is not the chapter-7 augmented model {AUGMENTED_MODEL!r}")
        own = design_rule(design)
        rule = own if options.rule is None else SwitchingRule(options.rule)
        if (own is SwitchingRule.CONSTANT) != (rule is SwitchingRule.CONSTANT):
            raise ValueError(f"design {design.name} is a {own.value!r} design; it cannot run the {rule.value!r} rule")
        self.mu = float(design.achieved.get("mu", 1.0)) if rule is SwitchingRule.RELAXED else 1.0
        if rule is SwitchingRule.RELAXED and not self.mu > 1.0:
            raise ValueError(f"design {design.name} was solved for min-switching (mu = {self.mu:g}); the relaxed rule needs a design solved with mu > 1")
        modes = tuple(design.modes)
        gains = []
        for mode in modes:
            k = design.controllers[mode]
            if k.order != 0 or k.shape != (4, STATE_SIZE):
                raise ValueError(f"design {design.name}: controllers.{mode} must be a static 4x{STATE_SIZE} gain, got order {k.order}, shape {k.shape}")
            gains.append(np.array(k.d, dtype=float))
        if rule is SwitchingRule.CONSTANT:
            if any(not np.array_equal(k, gains[0]) for k in gains):
                raise ValueError(f"design {design.name}: a constant design must store the same gain in every mode")
            modes, gains, lyapunov = (COMMON,), [gains[0]], []
        else:
            lyapunov = []
            for mode in modes:
                key = f"lyapunov/{mode}"
                p = design.certificates.get(key)
                p = None if p is None else np.asarray(p, dtype=float)
                if p is None or p.shape != (STATE_SIZE, STATE_SIZE):
                    raise ValueError(f"design {design.name}: certificates.{key} must be a {STATE_SIZE}x{STATE_SIZE} matrix for the switching rule")
                lyapunov.append(p)
        if rule is SwitchingRule.CONSTANT and options.hysteresis is not None:
            raise ValueError(f"design {design.name} is a constant gain: MinSwitchingOptions.hysteresis = {options.hysteresis!r} has nothing to switch")
        self.band = self.mu if options.hysteresis is None else float(options.hysteresis)
        self.band_certificate: HysteresisCertificate | None = None
        if self.band > self.mu:
            key = (
                tuple(k.tobytes() for k in gains),
                tuple(np.ascontiguousarray(p).tobytes() for p in lyapunov),
                modes,
                design.model,
                tuple(sorted(design.model_args.items())),
                params,
                self.band,
                design.name,
            )
            try:
                self.band_certificate = _band_certificate(*key)
            except TypeError:  # an unhashable model argument: certify without the cache
                self.band_certificate = _band_certificate.__wrapped__(*key)
        self.design_name = design.name
        self.rule = rule
        self.modes = modes
        self.gains = tuple(gains)
        self.lyapunov = tuple(lyapunov)
        self.faulty_motor = int(design.model_args.get("faulty_motor", 3))
        self.params = params
        self.options = options
        self.dt = float(options.dt)
        # The band test runs for the relaxed rule, and for min with a band > 1 (plain min stays the argmin, ties included).
        self._banded = rule is SwitchingRule.RELAXED or self.band > 1.0
        self.integrals = np.zeros(3)
        self.active: int | None = 0 if rule is SwitchingRule.CONSTANT else None
        self.switches = 0
        lag = options.rotor_lag_compensation_s
        if lag == AUTO:
            key = (tuple(k.tobytes() for k in self.gains), design.model, tuple(sorted(design.model_args.items())), params, self.dt)
            try:
                lag = _auto_compensation(*key)
            except TypeError:  # an unhashable model argument: decide without the cache
                lag = _auto_compensation.__wrapped__(*key)
        #: Target rotor time constant [s] in use (None: uncompensated).
        self.rotor_lag_compensation_s = lag
        forces = [params.hover_force] * 4 if initial_forces is None else [float(f) for f in initial_forces]
        self._compensator = None if lag is None else RotorLagCompensator(params, lag, self.dt, forces)
        self._compiled = self._kernel_arguments() if kernels.ENABLED else None

    def _kernel_arguments(self) -> tuple | None:
        """Gains, Lyapunov matrices and their dgemv arguments for :func:`quad_control.kernels.min_switching_step`; None: numpy form."""
        gains = np.array(self.gains, dtype=float)
        lyapunov = np.array(self.lyapunov, dtype=float).reshape(-1, STATE_SIZE, STATE_SIZE)
        gain_calls = kernels.calls_for(*self.gains)
        lyapunov_calls = kernels.calls_for(*self.lyapunov, transposed=True) if self.lyapunov else np.zeros((0, 4), dtype=np.int64)
        if gain_calls is None or lyapunov_calls is None:  # the stacked copies are C-ordered, as calls_for requires
            return None
        return gains, gain_calls, lyapunov, lyapunov_calls

    @property
    def mode(self) -> str | None:
        """Mode name of the gain in use (None before the first sample)."""
        return None if self.active is None else self.modes[self.active]

    def augmented_state(self, setpoint: AttitudeSetpoint, measured: Sequence[float]) -> tuple[np.ndarray, tuple[float, float, float]]:
        """x~ (9,) for this sample from the measurement, and the error ``reference - angles`` (3) [rad]."""
        phi, theta, psi = float(measured[0]), float(measured[1]), float(measured[2])
        heading = self.options.heading
        error = (setpoint.roll - phi, setpoint.pitch - theta, math.remainder(heading - psi, 2.0 * math.pi))
        angles = (-error[0], -error[1], -error[2]) if self.options.error_coordinates else (phi, theta, psi)
        x = np.array([*angles, float(measured[3]), float(measured[4]), float(measured[5]), *self.integrals.tolist()])
        return x, error

    def select(self, x: np.ndarray) -> tuple[int, tuple[float, ...]]:
        """Index of the gain the rule picks for state `x` (9,), and the Lyapunov values; updates nothing."""
        if self.rule is SwitchingRule.CONSTANT:
            return 0, ()
        values = lyapunov_values(x, self.lyapunov)
        best = int(values.argmin())  # ties to the lowest index, as quad_control.switching_rules
        values = values.tolist()
        if self._banded and self.active is not None and values[self.active] <= self.band * values[best]:
            best = self.active
        return best, tuple(values)

    def step(self, setpoint: AttitudeSetpoint, measured: Sequence[float], mode: str | None = None) -> MinSwitchingCommand:
        """One control period.

        Parameters
        ----------
        setpoint : AttitudeSetpoint
            The outer loop's latest ``phi_d``, ``theta_d`` and ``u_f``.
        measured : sequence of 12 float
            Measured state, the state order of quad_msgs_py/README.md, Conventions (angles [rad] 0-2, body rates [rad/s] 3-5).
        mode : None
            Must be None: this loop reads no fault decision (the argument exists so
            :class:`~quad_control.flight_controller.FlightController` can drive either inner loop).

        Returns
        -------
        MinSwitchingCommand
        """
        if mode is not None:
            raise ValueError(f"MinSwitchingInnerLoop.step: got fault mode {mode!r}; the chapter-7 loop reads no fault decision (pass None)")
        if len(measured) != 12:
            raise ValueError(f"MinSwitchingInnerLoop.step: expected a 12-entry measured state, got {len(measured)}")
        x, error = self.augmented_state(setpoint, measured)
        if self._compiled is None:
            index, values = self.select(x)
            deviation = (self.gains[index] @ x).tolist()
            self.integrals = self.integrals + self.dt * np.array(error)  # forward Euler = ZOH of z' = e
        else:
            lyapunov, index, deviation, self.integrals = kernels.min_switching_step(
                *self._compiled,
                self.integrals,
                x,
                error,
                self.dt,
                -1 if self.active is None else self.active,
                self._banded,
                self.band,
            )
            values, deviation = tuple(lyapunov.tolist()), deviation.tolist()
        if self.active is not None and index != self.active:
            self.switches += 1
        self.active = index
        quarter = 0.25 * setpoint.thrust
        wanted = [quarter + d for d in deviation]
        forces, clipped = rotor_demands(self._compensator, wanted, self.params)
        return MinSwitchingCommand(
            forces=tuple(forces),
            reference=(setpoint.roll, setpoint.pitch, self.options.heading),
            error=error,
            deviation=tuple(deviation),
            mode=self.modes[index],
            state=tuple(x.tolist()),
            lyapunov=values,
            saturated=clipped,
        )
