"""Nonlinear quadcopter plant: eqs. (4.36)-(4.44) with the seed's motor model, thrust limits and faults.

State order::

    x = [phi, theta, psi, p, q, r, x, y, z, vx, vy, vz]      (12, true state)
    s = [s1, s2, s3, s4]                                    (4, scaled rotor speeds, sqrt(N))

Angles in rad, rates in rad/s (body FLU), position in m and velocity in m/s
(world, z up). Seed typos fixed here: R33 = cos(theta) cos(phi) in the heave
equation (4.44, not 4.35) and (I_yy - I_xx) in the yaw equation (4.41, not 4.26).

**Motor model** (seed 4.2, "motor dynamics ... (tau s + 1)^-1", and the line under
eq. 4.44): rotor i delivers f_i = k w_i^2, its speed lagging the desired one,
w_i = w_d / (tau s + 1). The seed never gives k: its controllers command forces
(input vector 6.3), so k cancels between the demand and the thrust. We integrate
the scaled speed s_i = sqrt(k) w_i [sqrt(N)], for which::

    s_i' = (s_d,i - s_i) / tau,    s_d,i = sqrt(u_i),    f_i = s_i |s_i|

where u_i [N] is the force demand clipped to [f_min, f_max] and then acted on by
any fault (:func:`effective_inputs`, :mod:`quad_sim.faults`), i.e. the desired
speed is w_d = sqrt(u_i / k). So a rotor whose demand drops to zero spins down as
s0 e^(-t/tau), its force as f0 e^(-2 t / tau); started from rest towards u it
rises as u (1 - e^(-t/tau))^2; and about any operating point with f > 0 the lag
linearises to the first-order force lag f' = (u - f) / tau of the seed's linear
models with actuator dynamics (:func:`quad_sim.linearisation.full_jacobians`).
The model is written odd in force, s_d = sign(u) sqrt(|u|) and f = s |s|: in
the plant that is s_d = sqrt(u), f = s^2, since its demands are clipped to
[0, f_max] and its speeds therefore never go negative. An estimator is not so
confined: the detector's observer adds a linear input-fault estimate to the
demand and corrects the force estimates linearly, so either may cross zero.
The odd extension (a rotor turned backwards pushes down) keeps the force
monotone in the speed and the speed in the demand, so there is one speed per
force (:func:`speeds_from_forces` inverts :func:`forces_from_speeds`) and no
dead zone below 0 N in which a fault estimate would drift unseen.

The derivatives are written in plain Python floats (on 16-element states several
times faster than numpy, whose array creation dominates); the integration the
plant runs on every physics step is the same arithmetic compiled
(:mod:`quad_sim.rk4_kernel`), and so is the rest of a :meth:`Plant.step` (thrust clip,
fault inputs, yaw wrap, loss check, delivered forces: :mod:`quad_sim.plant_kernel`, one
call per span of unchanged motor conditions); see ``bench/bench_plant.py``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence

import numpy as np

from quad_msgs_py.vectors import FloatVector
from quad_sim import plant_kernel
from quad_sim.errors import CommandError, SingularAttitudeError
from quad_sim.faults import MOTOR_COUNT, FaultSchedule, MotorFaultState
from quad_sim.kinematics import clip, wrap_angle
from quad_sim.params import VehicleParams
from quad_sim.rk4_kernel import make_rk4_integrator, model_constants

STATE_SIZE = 12
ROTOR_COUNT = MOTOR_COUNT
FULL_STATE_SIZE = STATE_SIZE + ROTOR_COUNT
DEFAULT_MAX_STEP = 1e-3  # s; the plant integrates at >= 1 kHz
# The vehicle is lost when it leaves the seed's flight envelope (4.2: |phi|, |theta| < 90 deg,
# no reverse flight) or nears the ZYX singularity, where 1/cos(theta) in (4.36)/(4.38)
# makes the Euler rates meaningless (at 89 deg it is already 57).
_THETA_LIMIT = math.radians(89.0)

Derivative = Callable[[FloatVector, FloatVector], list[float]]
_Span = tuple[float, float, tuple[MotorFaultState, ...], tuple[float, ...], tuple[float, ...]]


def make_rigid_body_derivative(params: VehicleParams) -> Derivative:
    """Return ``f(x, forces) -> x_dot`` for the 12-state rigid body, eqs. (4.36)-(4.44).

    `forces` are the four delivered rotor forces [N]; the returned list has 12 entries.
    """
    ixx, iyy, izz = params.inertia_xx, params.inertia_yy, params.inertia_zz
    arm, d, kr, kt = params.arm_length, params.yaw_moment_coefficient, params.rotational_drag, params.translational_drag
    inv_m, g = 1.0 / params.mass, params.gravity
    c_p, c_q, c_r = (izz - iyy) / ixx, (ixx - izz) / iyy, (iyy - ixx) / izz

    def rigid_body_derivative(x: FloatVector, forces: FloatVector) -> list[float]:
        phi, theta, psi, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
        f1, f2, f3, f4 = forces[0], forces[1], forces[2], forces[3]
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(psi), math.cos(psi)
        turn = q * sf + r * cf
        thrust = (f1 + f2 + f3 + f4) * inv_m
        return [
            p + turn * st / ct,  # (4.36)
            q * cf - r * sf,  # (4.37)
            turn / ct,  # (4.38)
            (arm * (f4 - f2) - kr * p) / ixx - c_p * q * r,  # (4.39)
            (arm * (f3 - f1) - kr * q) / iyy - c_q * p * r,  # (4.40)
            (d * (f1 - f2 + f3 - f4) - kr * r) / izz - c_r * p * q,  # (4.41)
            x[9],
            x[10],
            x[11],
            thrust * (cf * cp * st + sf * sp) - kt * inv_m * x[9],  # (4.42)
            thrust * (cf * st * sp - cp * sf) - kt * inv_m * x[10],  # (4.43)
            thrust * ct * cf - kt * inv_m * x[11] - g,  # (4.44)
        ]

    return rigid_body_derivative


def forces_from_speeds(speeds: FloatVector) -> list[float]:
    """Delivered forces f_i = s_i |s_i| [N] of scaled rotor speeds s_i [sqrt(N)] (f = k w^2, module docstring)."""
    return [s * abs(s) for s in speeds]


def speeds_from_forces(forces: FloatVector) -> list[float]:
    """Scaled rotor speeds s_i = sign(f_i) sqrt(|f_i|) [sqrt(N)] delivering forces `forces` [N]; inverts :func:`forces_from_speeds`."""
    return [math.copysign(math.sqrt(abs(f)), f) for f in forces]


def make_full_derivative(params: VehicleParams) -> Derivative:
    """Return ``f(x16, u_eff) -> x16_dot``: rigid body plus the rotor-speed lag (module docstring).

    `x16` is the 12-state followed by the four scaled rotor speeds s_i [sqrt(N)]
    (delivered force f_i = s_i |s_i|); `u_eff` are the four effective force demands
    [N] after the clip and the faults (>= 0 in the plant). Returns 16 rates: eqs.
    (4.36)-(4.44), then s_i' = (sign(u_i) sqrt(|u_i|) - s_i) / tau [sqrt(N)/s].
    """
    rigid_body = make_rigid_body_derivative(params)
    inv_tau = 1.0 / params.rotor_time_constant

    def full_derivative(x: FloatVector, u_eff: FloatVector) -> list[float]:
        speeds = x[12:16]
        dx = rigid_body(x, forces_from_speeds(speeds))
        dx += [(w - s) * inv_tau for w, s in zip(speeds_from_forces(u_eff), speeds)]  # w: the desired speeds
        return dx

    return full_derivative


def effective_inputs(commands: FloatVector, fault_states: Sequence[MotorFaultState], params: VehicleParams) -> list[float]:
    """Force demands after the thrust-limit clip and the faults, four values in [0, f_max] [N].

    ``k_i clip(u_i) + F_stuck,i`` (:class:`~quad_sim.faults.MotorFaultState`): what sets
    each rotor's desired speed, s_d = sqrt(u_eff), w_d = sqrt(u_eff / k) (module docstring).
    """
    low, high = params.min_rotor_force, params.max_rotor_force
    return [state.effectiveness * clip(u, low, high) + state.stuck_force for u, state in zip(commands, fault_states)]


def validate_rotor_command(commands: Sequence[float]) -> tuple[float, ...]:
    """Check a rotor force demand: four finite values >= 0 [N].

    Raises
    ------
    CommandError
        Wrong length, non-numeric, non-finite or negative entries.
    """
    try:
        values = tuple(map(float, commands))
    except (TypeError, ValueError) as exc:
        raise CommandError(f"rotor command {commands!r}: expected {ROTOR_COUNT} numbers ({exc})", "malformed") from None
    if len(values) != ROTOR_COUNT:
        raise CommandError(f"rotor command has {len(values)} entries, expected {ROTOR_COUNT} (f1..f4 in N)", "malformed")
    # One test per sample on the hot path: a finite sum and a minimum >= 0 pass every good
    # command (a NaN or an infinity makes the sum non-finite); only a failure (or a sum that
    # overflows) looks at each entry, to name it.
    if math.isfinite(sum(values)) and min(values) >= 0.0:
        return values
    for i, v in enumerate(values):
        if not math.isfinite(v):
            raise CommandError(f"rotor command f{i + 1} = {v!r} is not finite", "not_finite")
        if v < 0.0:
            raise CommandError(f"rotor command f{i + 1} = {v!r} N is negative; rotors only push", "negative")
    return values


def _conditions(states: tuple[MotorFaultState, ...]) -> tuple[tuple[MotorFaultState, ...], tuple[float, ...], tuple[float, ...]]:
    """`states`, their effectiveness and their stuck forces [N], as :func:`plant_kernel.advance` takes them."""
    return states, tuple(float(s.effectiveness) for s in states), tuple(float(s.stuck_force) for s in states)


def rk4_step(f: Derivative, x: FloatVector, u: FloatVector, h: float) -> list[float]:
    """One classical Runge-Kutta step of size `h` [s] with input `u` held constant.

    The generic form, for any derivative; the plant and the observer use
    :func:`quad_sim.rk4_kernel.make_rk4_integrator`, the same arithmetic
    specialised to the 16-state model and compiled. The input is held over the
    step: a rotor's desired speed is constant within each physics step.
    """
    hh = 0.5 * h
    k1 = f(x, u)
    k2 = f([a + hh * b for a, b in zip(x, k1)], u)
    k3 = f([a + hh * b for a, b in zip(x, k2)], u)
    k4 = f([a + h * b for a, b in zip(x, k3)], u)
    h6 = h / 6.0
    return [a + h6 * (b + 2.0 * (c + d) + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4)]


class Plant:
    """The true quadcopter: fixed-step RK4 integration of the nonlinear model.

    Noise-free; sensor noise lives in :class:`quad_sim.sensors.SensorModel`.

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle parameters; Table 4.1 by default.
    faults : FaultSchedule, optional
        Actuator faults; none by default.
    max_step : float
        Largest RK4 step [s] (default 1e-3, i.e. >= 1 kHz); ``step(commands, dt)``
        subdivides `dt` into equal sub-steps no longer than this.
    """

    def __init__(
        self,
        params: VehicleParams | None = None,
        faults: FaultSchedule | None = None,
        max_step: float = DEFAULT_MAX_STEP,
    ) -> None:
        self.params = params if params is not None else VehicleParams()
        self.faults = faults if faults is not None else FaultSchedule()
        if not isinstance(self.params, VehicleParams):
            raise TypeError(f"params must be VehicleParams, got {type(self.params).__name__}")
        if not isinstance(self.faults, FaultSchedule):
            raise TypeError(f"faults must be FaultSchedule, got {type(self.faults).__name__}")
        if not (math.isfinite(max_step) and 0.0 < max_step <= 0.01):
            raise ValueError(f"max_step = {max_step!r} s: expected 0 < max_step <= 0.01")
        self.max_step = float(max_step)
        self._integrate = make_rk4_integrator(self.params)
        self._constants = model_constants(self.params)
        self._compiled = plant_kernel.ENABLED
        self._healthy = tuple(self.faults.states(math.inf)) if self.faults.is_empty else None
        # (from, until, states, effectiveness, stuck forces): the motor conditions of the span last evaluated
        self._steady: _Span = (math.inf, math.inf, (), (), ())
        if self._healthy is not None:
            self._steady = (-math.inf, math.inf, *_conditions(self._healthy))
        self._substeps = (math.nan, 1, 0.0)  # (dt, n, h) of the last step: the simulator steps one period long
        # The state lives in a buffer of plant_kernel.BUFFER_SIZE: the 16-state, then the delivered forces;
        # a step writes the spare one and swaps them once the new state is known good.
        self._buffer = np.zeros(plant_kernel.BUFFER_SIZE)
        self._spare = np.zeros(plant_kernel.BUFFER_SIZE)
        self.reset()

    def reset(
        self,
        state: Sequence[float] | None = None,
        rotor_forces: Sequence[float] | None = None,
        time: float = 0.0,
    ) -> np.ndarray:
        """Set the state; by default hover at the origin with rotors at m g / 4.

        Parameters
        ----------
        state : sequence of 12 float, optional
            True state in the order of the module docstring.
        rotor_forces : sequence of 4 float, optional
            Delivered rotor forces [N], >= 0 (each rotor spinning at the speed that
            delivers it, s = sqrt(f)); hover force by default.
        time : float
            Simulated time [s] (fault schedules are evaluated against it).

        Returns
        -------
        numpy.ndarray, shape (12,)
            The state.
        """
        x = [0.0] * STATE_SIZE if state is None else [float(v) for v in state]
        f = [self.params.hover_force] * ROTOR_COUNT if rotor_forces is None else [float(v) for v in rotor_forces]
        if len(x) != STATE_SIZE or len(f) != ROTOR_COUNT:
            raise ValueError(f"reset: expected {STATE_SIZE} states and {ROTOR_COUNT} rotor forces, got {len(x)} and {len(f)}")
        if not all(math.isfinite(v) for v in x + f):
            raise ValueError("reset: state and rotor forces must be finite")
        if min(f) < 0.0:
            raise ValueError(f"reset: rotor forces {f} N must be >= 0 (rotors only push)")
        speeds = speeds_from_forces(f)
        self._buffer[:] = x + speeds + forces_from_speeds(speeds)
        self._time = float(time)
        return self.state

    @property
    def state(self) -> np.ndarray:
        """True 12-state, shape (12,), in the order of the module docstring (a copy)."""
        return self._buffer[:STATE_SIZE].copy()

    @property
    def full_state(self) -> tuple[float, ...]:
        """The integrated 16-state: the 12-state, then the scaled rotor speeds [sqrt(N)]."""
        return tuple(self._buffer[:FULL_STATE_SIZE].tolist())

    @property
    def rotor_forces(self) -> np.ndarray:
        """Delivered rotor forces f1..f4 [N], shape (4,): f_i = s_i^2 (module docstring; a copy)."""
        return self._buffer[FULL_STATE_SIZE:].copy()

    @property
    def rotor_speeds(self) -> np.ndarray:
        """Scaled rotor speeds s_i = sqrt(k) w_i [sqrt(N)], shape (4,), >= 0 (module docstring; a copy)."""
        return self._buffer[STATE_SIZE:FULL_STATE_SIZE].copy()

    @property
    def time(self) -> float:
        """Simulated time [s] (fault schedules are evaluated against it)."""
        return self._time

    @time.setter
    def time(self, value: float) -> None:
        # A caller counting time in integer ticks re-anchors the float clock here,
        # so fault onsets are hit on the exact physics sub-step however long the run.
        if not math.isfinite(value):
            raise ValueError(f"Plant.time = {value!r}: expected a finite time [s]")
        self._time = float(value)

    def fault_states(self, t: float | None = None) -> tuple[MotorFaultState, ...]:
        """Motor conditions at time `t` [s] (default: now)."""
        if self._healthy is not None:
            return self._healthy
        return self._states_at(self._time if t is None else t)

    def _states_at(self, t: float) -> tuple[MotorFaultState, ...]:
        """``faults.states(t)``, reused while `t` stays in the span the last evaluation holds for."""
        steady = self._steady
        if not steady[0] <= t < steady[1]:
            steady = self._steady = (t, self.faults.steady_until(t), *_conditions(self.faults.states(t)))
        return steady[2]

    def step(self, commands: Sequence[float], dt: float) -> np.ndarray:
        """Advance by `dt` [s] with the rotor force demands held constant.

        Parameters
        ----------
        commands : sequence of 4 float
            Demanded forces f1..f4 [N], finite and >= 0; clipped to the thrust limits.
        dt : float
            Time to advance [s], > 0; integrated in ceil(dt / max_step) RK4 sub-steps,
            faults evaluated at the start of each sub-step.

        Returns
        -------
        numpy.ndarray, shape (12,)
            The new true state.

        Raises
        ------
        CommandError
            Malformed command (it never reaches the integrator).
        SingularAttitudeError
            The vehicle reached |theta| = 90 deg or a non-finite state (lost).
        """
        return self.step_validated(validate_rotor_command(commands), dt)

    def step_validated(self, u: tuple[float, ...], dt: float) -> np.ndarray:
        """:meth:`step` for a command `u` [N] that :func:`validate_rotor_command` returned (the simulator's held command)."""
        if dt != self._substeps[0]:
            if not (math.isfinite(dt) and dt > 0.0):
                raise ValueError(f"step: dt = {dt!r} s must be finite and > 0")
            n = max(1, math.ceil(dt / self.max_step - 1e-9))
            self._substeps = (dt, n, dt / n)
        _, n, h = self._substeps
        t0 = self._time
        state = self._advance_compiled(u, t0, n, h) if self._compiled else self._advance_readable(u, t0, n, h)
        if state is None:
            raise SingularAttitudeError(
                f"vehicle lost at t = {t0 + dt:.6f} s: state {np.round(self._spare[:STATE_SIZE], 4).tolist()} (inverted, |theta| >= 89 deg, or diverged)"
            )
        self._time = t0 + dt
        return state

    def _spans(self, t0: float, n: int, h: float) -> Iterator[tuple[int, _Span, bool]]:
        """(sub-steps, conditions, last) of each span of the `n` sub-steps of size `h` from `t0` with one set of motor conditions.

        Faults are evaluated at the start of each sub-step; the sub-steps that start before
        the next change of any fault make one span (always one without faults: their span is endless).
        """
        k = 0
        while k < n:
            self._states_at(t0 + k * h)
            span = self._steady
            j = k + 1
            while j < n and t0 + j * h < span[1]:
                j += 1
            yield j - k, span, j == n
            k = j

    def _advance_compiled(self, u: tuple[float, ...], t0: float, n: int, h: float) -> np.ndarray | None:
        """The new 12-state (the buffers swapped), or None with the lost state in the spare buffer."""
        c, low, high, spare = self._constants, self.params.min_rotor_force, self.params.max_rotor_force, self._spare
        span = self._steady
        if span[0] <= t0 and t0 + (n - 1) * h < span[1]:  # the conditions last evaluated hold over the step: one span, as _spans finds
            verdict = plant_kernel.advance(c, self._buffer, u, span[3], span[4], low, high, h, n, True, spare)
        else:
            x = self._buffer
            for steps, span, last in self._spans(t0, n, h):
                verdict = plant_kernel.advance(c, x, u, span[3], span[4], low, high, h, steps, last, spare)
                x = spare
        if verdict != plant_kernel.OK:
            return None
        self._buffer, self._spare = spare, self._buffer
        return spare[:STATE_SIZE].copy()

    def _advance_readable(self, u: tuple[float, ...], t0: float, n: int, h: float) -> np.ndarray | None:
        """:meth:`_advance_compiled` in Python (:data:`quad_sim.plant_kernel.ENABLED` off): the kernel's reference."""
        x: Sequence[float] = tuple(self._buffer[:FULL_STATE_SIZE].tolist())
        for steps, span, _ in self._spans(t0, n, h):
            x = self._integrate(x, effective_inputs(u, span[2], self.params), h, steps)
        state = list(x)
        state[2] = wrap_angle(state[2])
        if not math.isfinite(sum(state)) or abs(state[1]) >= _THETA_LIMIT or math.cos(state[0]) * math.cos(state[1]) <= 0.0:
            self._spare[:FULL_STATE_SIZE] = state
            return None
        self._buffer[:] = state + forces_from_speeds(state[STATE_SIZE:])
        return np.array(state[:STATE_SIZE])
