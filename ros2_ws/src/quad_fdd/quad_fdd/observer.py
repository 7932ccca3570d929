"""Actuator observer (seed Remark 2): estimates the force each rotor really delivers.

The seed's detector is a Luenberger observer on the linearised model with the
actuator dynamics included, so that the actuator outputs are states. We keep
that structure and make two choices a user of a real vehicle needs:

- **Nonlinear prediction.** The prediction step integrates the plant's own
  equations (:func:`quad_sim.dynamics.make_full_derivative`, RK4) rather than the
  hover linearisation, so the estimate stays right while the vehicle spins at
  r_eq ~ -3 rad/s after losing a motor, where the gyroscopic terms matter, and
  while a rotor spins down or up (the seed's rotor-speed lag, f = k w^2: a lost
  motor's force falls as e^(-2t/tau), twice as fast as a force lag). The
  estimate keeps the rotor *forces* as states (the correction is linear in
  them); the prediction integrates the speeds s = sign(f) sqrt(|f|) and maps back.
  The correction gain is constant (a Luenberger gain), designed on the
  linearisation, where the speed lag is the first-order force lag.
- **Input-fault states.** Each rotor's effective input is modelled as
  ``u_eff = u + d`` with d a random walk, so a lost, stuck or weakened motor
  shows as a non-zero d instead of biasing the force estimate. The residual of
  motor i is d_i [N]: what the motor is delivering minus what it was commanded
  (after the thrust clip). For a loss of effectiveness k it tends to (k - 1) u,
  for a lost motor to -u, for a stuck motor to F - u.

The gain is the steady-state Kalman gain of the discretised 20-state model
(12 rigid-body states, 4 rotor forces, 4 input faults) for the configured
noise: the measurement-noise variances are the sensors', and the random-walk
intensity of d sets how fast faults are tracked (the detector's bandwidth).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.linalg

from quad_fdd import observer_kernel
from quad_sim import blas_kernel, rk4_kernel
from quad_sim.dynamics import FULL_STATE_SIZE, ROTOR_COUNT, STATE_SIZE, forces_from_speeds, speeds_from_forces
from quad_sim.kinematics import clip, wrap_angle
from quad_sim.linearisation import full_jacobians, hover_trim
from quad_sim.params import VehicleParams
from quad_sim.rk4_kernel import make_rk4_integrator
from quad_sim.sensors import NoiseSpec

OBSERVER_STATES = STATE_SIZE + 2 * ROTOR_COUNT  # rigid body, rotor forces, input faults
_PSI = 2


@dataclass(frozen=True)
class ObserverTuning:
    """Design knobs of the observer gain.

    Parameters
    ----------
    fault_rate : float
        Random-walk intensity of each input fault d_i [N^2/s]: larger tracks faults
        faster and passes more noise.
    model_error : float
        Process-noise intensity on the rigid-body rates and velocities
        [(rad/s^2)^2 s, (m/s^2)^2 s], covering model error.
    force_error : float
        Process-noise intensity on the rotor-force states [N^2/s].
    """

    fault_rate: float = 0.2
    model_error: float = 1e-3
    force_error: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("fault_rate", "model_error", "force_error"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"ObserverTuning.{name} = {value!r}: expected a finite value > 0")


@functools.lru_cache(maxsize=64)
def observer_gain(params: VehicleParams, noise: NoiseSpec, tuning: ObserverTuning, dt: float) -> np.ndarray:
    """Steady-state Kalman gain of the discretised 20-state hover model, shape (20, 12), read-only.

    Measurement noise: `noise`'s variances (a variance of 0 is floored at 1e-10 so
    the Riccati equation stays well posed). Solved once per process and arguments (a
    campaign builds every flight's observer, and validates every flight, from a few).
    """
    a16, b16 = full_jacobians(params, hover_trim(params))
    n = OBSERVER_STATES
    a = np.zeros((n, n))
    a[:16, :16] = a16
    a[:16, 16:] = b16  # d enters where the command does: u_eff = u + d
    ad = scipy.linalg.expm(a * dt)
    q = np.zeros(n)
    q[3:6] = q[9:12] = tuning.model_error
    q[12:16] = tuning.force_error
    q[16:] = tuning.fault_rate
    qd = np.diag(q) * dt  # first-order discretisation of the process-noise intensity
    c = np.zeros((STATE_SIZE, n))
    c[:, :STATE_SIZE] = np.eye(STATE_SIZE)
    r = np.diag(np.maximum(noise.variances(), 1e-10))
    p = scipy.linalg.solve_discrete_are(ad.T, c.T, qd, r)
    gain: np.ndarray = p @ c.T @ np.linalg.inv(c @ p @ c.T + r)
    gain.setflags(write=False)  # shared by every observer of these arguments
    return gain


class ObserverEstimate(NamedTuple):
    """One observer output (a named tuple: one per sample, it costs half a frozen dataclass).

    Attributes
    ----------
    state : tuple of 12 float
        Estimated rigid-body state, in the state order of quad_msgs_py/README.md, Conventions.
    rotor_forces : tuple of 4 float
        Estimated delivered forces f1..f4 [N].
    residuals : tuple of 4 float
        Estimated input faults d_i [N] (delivered minus commanded effective input).
    """

    state: tuple[float, ...]
    rotor_forces: tuple[float, ...]
    residuals: tuple[float, ...]


class ActuatorObserver:
    """Runs the observer at a fixed sample time.

    The 20-entry estimate ``z = [x (12), f (4), d (4)]`` is a float64 array. Per sample
    the compiled kernels of :mod:`quad_fdd.observer_kernel` do the arithmetic when numpy's
    BLAS can be bound (``observer_kernel.ENABLED``, read at construction); otherwise the
    readable numpy form below (:meth:`_correct_numpy`, :meth:`_predict_numpy`) runs, which
    is the definition of the numbers: both give the same estimate bit for bit.

    Parameters
    ----------
    params : VehicleParams
        Vehicle model (the observer's prediction uses the plant's equations).
    noise : NoiseSpec
        Sensor noise the gain is designed for.
    dt : float
        Sample time [s] (the control period).
    tuning : ObserverTuning
        Gain design knobs.
    physics_steps : int
        RK4 sub-steps per sample for the prediction.
    """

    def __init__(self, params: VehicleParams, noise: NoiseSpec, dt: float, tuning: ObserverTuning | None = None, physics_steps: int = 2) -> None:
        if not (math.isfinite(dt) and 0 < dt <= 0.1):
            raise ValueError(f"ActuatorObserver: dt = {dt!r} s, expected 0 < dt <= 0.1")
        self.params = params
        self.dt = dt
        self.tuning = tuning or ObserverTuning()
        self.gain = observer_gain(params, noise, self.tuning, dt)
        self._integrate = make_rk4_integrator(params)
        self._steps = int(physics_steps)
        self._h = self.dt / self._steps
        self._low, self._high = params.min_rotor_force, params.max_rotor_force
        call = blas_kernel.gemv_call(self.gain) if observer_kernel.ENABLED and self.gain.flags.c_contiguous else None
        self._gain_call = call
        if call is not None:
            self._innovation, self._correction = np.empty(STATE_SIZE), np.empty(OBSERVER_STATES)  # kernel scratch
            self._constants = rk4_kernel.model_constants(params)  # the integration's, for the prediction kernel
        self.reset()

    def reset(self, state: Sequence[float] | None = None) -> None:
        """Start from `state` (12,) at hover trim forces with no fault; hover at the origin by default."""
        x = np.zeros(STATE_SIZE) if state is None else np.asarray(state, dtype=float)
        if x.shape != (STATE_SIZE,):
            raise ValueError(f"ActuatorObserver.reset: expected a state of shape ({STATE_SIZE},), got {x.shape}")
        self._z = np.array(x.tolist() + [self.params.hover_force] * ROTOR_COUNT + [0.0] * ROTOR_COUNT)

    def correct(self, measurement: Sequence[float]) -> ObserverEstimate:
        """Correct the prediction with the measurement (12,) of the current sample; returns the estimate."""
        y = np.ascontiguousarray(measurement, dtype=float)
        if y.shape != (STATE_SIZE,):
            raise ValueError(f"ActuatorObserver.correct: expected a measurement of shape ({STATE_SIZE},), got {y.shape}")
        if self._gain_call is None:
            z = self._correct_numpy(y)
        else:
            z = observer_kernel.correct(self.gain, self._gain_call, self._z, y, self._innovation, self._correction)
        return ObserverEstimate(z[:STATE_SIZE], z[STATE_SIZE:FULL_STATE_SIZE], z[FULL_STATE_SIZE:])

    def _correct_numpy(self, y: np.ndarray) -> tuple[float, ...]:
        """The correction, readably: ``z + K (y - z[:12])``, the yaw innovation wrapped; the new z as a tuple."""
        innovation = y - self._z[:STATE_SIZE]
        innovation[_PSI] = wrap_angle(float(innovation[_PSI]))
        self._z = self._z + self.gain @ innovation
        return tuple(self._z.tolist())

    def predict(self, command: Sequence[float]) -> None:
        """Propagate one sample ahead with the rotor command (4) [N] sent for this period."""
        if self._gain_call is None:
            self._predict_numpy(command)
            return
        u = command if type(command) is tuple else tuple(map(float, command))  # the kernel takes a tuple's numbers as float() does
        if not (len(u) == ROTOR_COUNT and observer_kernel.predict(self._z, u, self._low, self._high, self._constants, self._h, self._steps)):
            raise ValueError(f"ActuatorObserver.predict: expected 4 finite forces, got {command!r}")

    def _predict_numpy(self, command: Sequence[float]) -> None:
        """The prediction, readably: RK4 on the rotor speeds from the estimate, with the clipped command plus d."""
        low, high = self._low, self._high
        u = [clip(c, low, high) for c in map(float, command)]
        # A finite sum means finite entries; only a sum that overflowed needs each entry checked.
        if len(u) != ROTOR_COUNT or not (math.isfinite(sum(u)) or all(map(math.isfinite, u))):
            raise ValueError(f"ActuatorObserver.predict: expected 4 finite forces, got {command!r}")
        z = self._z.tolist()
        d = z[FULL_STATE_SIZE:]
        u_eff = [a + b for a, b in zip(u, d)]
        x = list(self._integrate(z[:STATE_SIZE] + speeds_from_forces(z[STATE_SIZE:FULL_STATE_SIZE]), u_eff, self._h, self._steps))
        x[_PSI] = wrap_angle(x[_PSI])
        self._z = np.array(x[:STATE_SIZE] + forces_from_speeds(x[STATE_SIZE:]) + d)

    def update(self, measurement: Sequence[float], command: Sequence[float]) -> ObserverEstimate:
        """:meth:`correct` with the sample's measurement, then :meth:`predict` with its command."""
        estimate = self.correct(measurement)
        self.predict(command)
        return estimate
