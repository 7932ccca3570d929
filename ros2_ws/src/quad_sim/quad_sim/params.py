"""Vehicle parameters of the quadcopter model (seed Table 4.1).

Geometry (seed Fig. 4.1, REP-103 body FLU): M1 front (+x), M2 right (-y),
M3 rear (-x), M4 left (+y). Torques (eq. 4.18)::

    tau_p = L (f4 - f2),  tau_q = L (f3 - f1),  tau_r = d (f1 - f2 + f3 - f4)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from quad_sim.errors import ParameterError


@dataclass(frozen=True)
class VehicleParams:
    """Physical parameters of the quadcopter, SI units.

    Defaults are the seed's Table 4.1.

    Parameters
    ----------
    mass : float
        Vehicle mass m [kg].
    gravity : float
        Gravitational acceleration g [m/s^2], acting along world -z.
    arm_length : float
        Distance L from the centre of mass to each rotor axis [m].
    yaw_moment_coefficient : float
        d [m]: reaction torque per unit rotor thrust, tau_r = d * (f1 - f2 + f3 - f4).
    inertia_xx, inertia_yy, inertia_zz : float
        Principal moments of inertia I_xx, I_yy, I_zz [kg m^2] (body FLU axes).
    rotational_drag : float
        k_r [N m s/rad]: drag torque per body angular rate (Table 4.1 prints the
        unit N/rad/s; in the rotational dynamics (4.36)-(4.44) it multiplies an angular rate in a moment
        balance, so it is a torque per rate).
    translational_drag : float
        k_t [N s/m]: drag force per world-frame velocity.
    rotor_time_constant : float
        tau [s] of the rotor-speed lag w = w_d / (tau s + 1), f = k w^2 (seed 4.2
        and below eq. 4.44; :mod:`quad_sim.dynamics`).
    min_rotor_force, max_rotor_force : float
        Per-rotor thrust limits [N]; commands are clipped to this range.
    """

    mass: float = 0.468
    gravity: float = 9.81
    arm_length: float = 0.255
    yaw_moment_coefficient: float = 3.793e-2
    inertia_xx: float = 4.9e-3
    inertia_yy: float = 4.9e-3
    inertia_zz: float = 8.8e-3
    rotational_drag: float = 5.8e-2
    translational_drag: float = 5.8e-2
    rotor_time_constant: float = 0.2
    min_rotor_force: float = 0.0
    max_rotor_force: float = 5.0

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"VehicleParams.{field.name}: expected a real number, got {value!r}")
            object.__setattr__(self, field.name, float(value))
            low, high = VEHICLE_PARAM_RANGES[field.name]
            if not (math.isfinite(value) and low <= value <= high):
                raise ParameterError(f"VehicleParams.{field.name} = {value!r}: expected a finite value in [{low:g}, {high:g}]")
        if self.max_rotor_force <= self.min_rotor_force:
            raise ParameterError(f"VehicleParams.max_rotor_force = {self.max_rotor_force:g} must exceed min_rotor_force = {self.min_rotor_force:g}")
        if not (self.min_rotor_force <= self.hover_force <= self.max_rotor_force):
            raise ParameterError(
                f"VehicleParams: hover force m g / 4 = {self.hover_force:g} N is outside the "
                f"rotor limits [{self.min_rotor_force:g}, {self.max_rotor_force:g}] N; "
                "the vehicle cannot hover"
            )

    @property
    def weight(self) -> float:
        """m g [N]."""
        return self.mass * self.gravity

    @property
    def hover_force(self) -> float:
        """Per-rotor thrust at hover, m g / 4 [N] (eq. 5.41)."""
        return self.weight / 4.0

    @property
    def lost_motor_yaw_rate(self) -> float:
        """Yaw-rate equilibrium with M3 (or M1) lost, r_eq = -m g d / k_r [rad/s].

        With M3 lost and M1 off to balance pitch, M2 and M4 each carry m g / 2 and
        the unbalanced reaction torque -d m g spins the vehicle (seed 6.2.2).
        """
        return -self.weight * self.yaw_moment_coefficient / self.rotational_drag

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = "<mapping>") -> VehicleParams:
        """Build parameters from a mapping, defaults for missing keys.

        Raises
        ------
        ParameterError
            Unknown key, wrong type or out-of-range value; the message names `source`.
        """
        if not isinstance(data, Mapping):
            raise ParameterError(f"{source}: expected a mapping of vehicle parameters, got {type(data).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ParameterError(f"{source}: unknown vehicle parameter(s) {unknown}; expected some of {sorted(known)}")
        try:
            return cls(**dict(data))
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from None

    @classmethod
    def from_yaml(cls, path: str | Path, key: str | None = "vehicle") -> VehicleParams:
        """Load parameters from a YAML file.

        Parameters
        ----------
        path : path-like
            YAML file.
        key : str or None
            Top-level key holding the parameters; ``None`` reads the whole document.
        """
        path = Path(path)
        try:
            document = yaml.safe_load(path.read_text(encoding="utf-8"))
        except UnicodeDecodeError as exc:
            raise ParameterError(f"{path}: cannot read vehicle parameters: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
        except (OSError, yaml.YAMLError) as exc:
            raise ParameterError(f"{path}: cannot read vehicle parameters: {' '.join(str(exc).split())}") from None
        source = str(path)
        if key is not None:
            if not isinstance(document, Mapping) or key not in document:
                raise ParameterError(f"{path}: missing top-level key '{key}' (vehicle parameters)")
            document = document[key]
            source = f"{path}: key '{key}'"
        return cls.from_mapping(document or {}, source)

    def to_mapping(self) -> dict[str, float]:
        """Plain dict of every field (for YAML and ROS parameters)."""
        return dataclasses.asdict(self)


# Accepted ranges: wide enough for any small multirotor, narrow enough to catch
# unit mistakes (grams for kilograms, degrees for radians).
VEHICLE_PARAM_RANGES: dict[str, tuple[float, float]] = {
    "mass": (1e-3, 100.0),
    "gravity": (0.1, 100.0),
    "arm_length": (1e-3, 10.0),
    "yaw_moment_coefficient": (1e-6, 1.0),
    "inertia_xx": (1e-7, 100.0),
    "inertia_yy": (1e-7, 100.0),
    "inertia_zz": (1e-7, 100.0),
    "rotational_drag": (1e-6, 100.0),
    "translational_drag": (0.0, 100.0),
    "rotor_time_constant": (1e-4, 10.0),
    "min_rotor_force": (0.0, 1e4),
    "max_rotor_force": (1e-3, 1e4),
}
