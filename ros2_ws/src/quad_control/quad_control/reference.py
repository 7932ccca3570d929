"""The velocity reference a flight tracks: piecewise-constant world velocity steps.

A reference is a table of rows ``[t, vx, vy, vz]`` [s, m/s] (world frame, z up):
from each row's time on, the demand is that row's velocity, and before the first
row it is zero. Times are finite, >= 0 and strictly increasing, so the table reads
one way only (an unsorted or repeated time is refused, not sorted silently).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from quad_sim.errors import ParameterError

Row = tuple[float, float, float, float]


@dataclass(frozen=True)
class VelocityReference:
    """Piecewise-constant world velocity demand (see the module docstring).

    Attributes
    ----------
    rows : tuple of (t, vx, vy, vz)
        Step times [s] (strictly increasing, >= 0) and velocities [m/s], world frame.
    """

    rows: tuple[Row, ...] = ((0.0, 0.0, 0.0, 0.0),)

    def __post_init__(self) -> None:
        self.validate(self.rows, "VelocityReference")
        object.__setattr__(self, "_times", tuple(r[0] for r in self.rows))
        object.__setattr__(self, "_values", tuple((r[1], r[2], r[3]) for r in self.rows))

    @staticmethod
    def validate(rows: Any, source: str) -> tuple[Row, ...]:
        """`rows` as a tuple of float rows, or :class:`~quad_sim.errors.ParameterError` naming `source`."""
        shape = "a non-empty list of [t, vx, vy, vz] rows of finite numbers"
        if not isinstance(rows, Sequence) or isinstance(rows, str) or not rows:
            raise ParameterError(f"{source} = {rows!r}: expected {shape}")
        out = []
        for i, row in enumerate(rows):
            if (
                not isinstance(row, Sequence)
                or isinstance(row, str)
                or len(row) != 4
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in row)
            ):
                raise ParameterError(f"{source}: row {i} = {row!r}: expected [t, vx, vy, vz], finite numbers [s, m/s]")
            out.append(tuple(float(v) for v in row))
        times = [r[0] for r in out]
        if times[0] < 0.0 or any(b <= a for a, b in zip(times, times[1:])):
            raise ParameterError(f"{source}: step times {times} [s]: expected >= 0 and strictly increasing")
        return tuple(out)

    @classmethod
    def from_rows(cls, rows: Any, source: str) -> VelocityReference:
        """Validated reference from rows ``[[t, vx, vy, vz], ...]``; errors name `source`."""
        return cls(cls.validate(rows, source))

    def __call__(self, t: float) -> tuple[float, float, float]:
        """Demand ``(vx, vy, vz)`` [m/s] at time `t` [s]."""
        i = bisect.bisect_right(self._times, t)
        return self._values[i - 1] if i else (0.0, 0.0, 0.0)

    def as_lists(self) -> list[list[float]]:
        """The rows as plain lists (YAML, ROS parameters)."""
        return [list(r) for r in self.rows]
