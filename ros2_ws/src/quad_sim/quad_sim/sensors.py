"""Sensor model: seeded additive Gaussian noise and an optional measurement delay.

The seed (6.6) adds white noise of variance 6e-5 to phi, theta, psi and r and
1e-4 to the world-frame velocities. We choose 6e-5 for p and q as well (same gyro
as r) and 1e-4 m^2 for position (the seed's loops never read position, so it
only matters to users who close a position loop).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from quad_msgs_py.vectors import FloatVector
from quad_sim import plant_kernel
from quad_sim.dynamics import STATE_SIZE
from quad_sim.errors import ParameterError
from quad_sim.kinematics import wrap_angle

_ANGLE_VARIANCE = 6e-5  # rad^2, seed 6.6
_VELOCITY_VARIANCE = 1e-4  # (m/s)^2, seed 6.6
#: Samples of noise :class:`SensorModel` draws at once (256 x 12 floats, 24 KiB).
NOISE_BLOCK = 256


@dataclass(frozen=True)
class NoiseSpec:
    """Measurement-noise variances per channel, in the state's units squared.

    Parameters
    ----------
    roll, pitch, yaw : float
        [rad^2]; seed 6e-5.
    roll_rate, pitch_rate, yaw_rate : float
        [(rad/s)^2]; seed 6e-5 for r, chosen equal for p and q.
    position : float
        [m^2] on each of x, y, z; chosen 1e-4.
    velocity : float
        [(m/s)^2] on each of vx, vy, vz; seed 1e-4.
    """

    roll: float = _ANGLE_VARIANCE
    pitch: float = _ANGLE_VARIANCE
    yaw: float = _ANGLE_VARIANCE
    roll_rate: float = _ANGLE_VARIANCE
    pitch_rate: float = _ANGLE_VARIANCE
    yaw_rate: float = _ANGLE_VARIANCE
    position: float = 1e-4
    velocity: float = _VELOCITY_VARIANCE

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f"NoiseSpec.{field.name} = {value!r}: expected a finite variance >= 0")
            object.__setattr__(self, field.name, float(value))

    @classmethod
    def noiseless(cls) -> NoiseSpec:
        """All variances zero."""
        return cls(**{f.name: 0.0 for f in fields(cls)})

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = "noise") -> NoiseSpec:
        """Build from a mapping of variances; missing keys keep the seed defaults."""
        if not isinstance(data, Mapping):
            raise ParameterError(f"{source}: expected a mapping of variances, got {type(data).__name__}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ParameterError(f"{source}: unknown noise channel(s) {unknown}; expected some of {sorted(known)}")
        try:
            return cls(**dict(data))
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from None

    def variances(self) -> np.ndarray:
        """Per-state variances, shape (12,), the state order of quad_msgs_py/README.md, Conventions."""
        return np.array([self.roll, self.pitch, self.yaw, self.roll_rate, self.pitch_rate, self.yaw_rate] + [self.position] * 3 + [self.velocity] * 3)


class SensorModel:
    """Turns true states into measurements, one sample per call.

    Parameters
    ----------
    noise : NoiseSpec
        Variances per channel.
    rng : numpy.random.Generator
        The only source of randomness; same seed and call sequence, same samples. The
        model draws from it ahead, in blocks of :data:`NOISE_BLOCK` samples: give it a
        generator of its own.
    delay_samples : int
        Measurement delay in whole samples (>= 0): ``measure`` returns the noisy
        state from that many calls earlier. Until the delay line has filled, the
        first true state is repeated (the sensor's initial reading).
    """

    def __init__(self, noise: NoiseSpec, rng: np.random.Generator, delay_samples: int = 0) -> None:
        if not isinstance(noise, NoiseSpec):
            raise TypeError(f"noise must be NoiseSpec, got {type(noise).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator (seeded randomness only)")
        if isinstance(delay_samples, bool) or not isinstance(delay_samples, int) or delay_samples < 0:
            raise ParameterError(f"SensorModel: delay_samples = {delay_samples!r} must be an integer >= 0")
        self.noise = noise
        self.delay_samples = delay_samples
        self._sigma = np.sqrt(noise.variances())
        self._rng = rng
        self._noise: NDArray[np.float64] = np.empty((0, STATE_SIZE))  # drawn ahead in blocks (see _draw)
        self._next = 0
        self._line: deque[np.ndarray] = deque(maxlen=delay_samples + 1)
        self._compiled = plant_kernel.ENABLED

    def measure(self, true_state: FloatVector) -> np.ndarray:
        """Return the measurement of `true_state` (delayed, noisy), shape (12,).

        Yaw is wrapped to [-pi, pi) after the noise is added.
        """
        x = np.asarray(true_state, dtype=float)
        if x.shape != (STATE_SIZE,):
            raise ValueError(f"SensorModel.measure: expected a state of shape ({STATE_SIZE},), got {x.shape}")
        if self.delay_samples:
            # The line keeps copies: the caller may reuse its array for the next sample.
            if not self._line:
                self._line.extend([x.copy()] * (self.delay_samples + 1))  # the line's maxlen
            else:
                self._line.append(x.copy())
            x = self._line[0]
        if self._next == len(self._noise):
            self._draw()
        measured: NDArray[np.float64] = self._noise[self._next]  # sigma * noise, drawn ahead (see _draw); used once, so written in place
        self._next += 1
        if self._compiled:
            plant_kernel.noisy_reading(x, measured)
        else:
            np.add(x, measured, out=measured)
            measured[2] = wrap_angle(measured.item(2))
        return measured

    def _draw(self) -> None:
        """The noise of the next :data:`NOISE_BLOCK` samples, ``sigma * N(0, 1)`` per row.

        One draw of a (NOISE_BLOCK, 12) block is the same stream as NOISE_BLOCK draws of
        12 (the generator fills element after element), and a Generator call costs ~2 us
        whatever its size: the readings are those of one draw per sample, at a tenth of the cost.
        """
        self._noise = self._sigma * self._rng.standard_normal((NOISE_BLOCK, STATE_SIZE))
        self._next = 0
