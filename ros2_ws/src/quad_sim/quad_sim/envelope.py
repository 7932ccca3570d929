"""The flight envelope: where the simulator declares the vehicle lost, beyond the Euler singularity.

A vehicle is *lost* (:attr:`~quad_sim.simulation.Outcome.VEHICLE_LOST`) as soon as its
true state leaves the envelope, checked once per control period on the state the
sensors see:

- **tilt** sqrt(phi^2 + theta^2) beyond ``max_tilt_deg``. By default the tilt at which
  all four rotors at full thrust no longer hold the weight, arccos(m g / (4 F_max))
  (76.7 deg for Table 4.1's vehicle, F_max = 5 N): past it the vehicle falls whatever
  the controller does. Always at most the 89 deg where the ZYX Euler rates (seed 4.36)
  become meaningless, which the plant refuses in any case;
- **speed** |(vx, vy, vz)| beyond ``max_speed_m_s`` [m/s] (default 10 m/s: twenty
  times the largest step of the shipped references, and below the seed's diverging
  healthy-only ILOC flight, which reaches 11 m/s).

A vehicle that stays inside the envelope but does not follow its reference is judged by
the flight's KPIs (a sustained tracking-error bound, ``quad_bringup.kpi``), since the
simulator never sees the reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from quad_msgs_py.vectors import FloatVector
from quad_sim.errors import ParameterError
from quad_sim.kinematics import THETA_LIMIT_RAD
from quad_sim.params import VehicleParams

#: Default speed bound [m/s] (see the module docstring).
DEFAULT_MAX_SPEED_M_S = 10.0


@dataclass(frozen=True)
class FlightEnvelope:
    """Bounds on the true state beyond which the vehicle is lost.

    Parameters
    ----------
    max_tilt_deg : float or None
        Largest tilt sqrt(phi^2 + theta^2) [deg], in (0, 89]; None: the vehicle's
        full-thrust tilt, arccos(m g / (4 F_max)) (:meth:`tilt_limit_rad`).
    max_speed_m_s : float
        Largest speed |(vx, vy, vz)| [m/s], > 0.
    """

    max_tilt_deg: float | None = None
    max_speed_m_s: float = DEFAULT_MAX_SPEED_M_S

    def __post_init__(self) -> None:
        tilt = self.max_tilt_deg
        if tilt is not None and not (isinstance(tilt, (int, float)) and 0.0 < tilt <= math.degrees(THETA_LIMIT_RAD)):
            raise ParameterError(f"FlightEnvelope.max_tilt_deg = {tilt!r}: expected a tilt in (0, 89] deg, or none (the full-thrust tilt)")
        speed = self.max_speed_m_s
        if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0.0):
            raise ParameterError(f"FlightEnvelope.max_speed_m_s = {speed!r}: expected a finite speed > 0 m/s")

    def tilt_limit_rad(self, params: VehicleParams) -> float:
        """The tilt bound [rad] for vehicle `params`: ``max_tilt_deg``, or arccos(m g / (4 F_max)), at most 89 deg."""
        if self.max_tilt_deg is not None:
            return math.radians(self.max_tilt_deg)
        return min(math.acos(min(1.0, params.weight / (4.0 * params.max_rotor_force))), THETA_LIMIT_RAD)

    def violation(self, state: FloatVector, tilt_limit_rad: float) -> str:
        """Why true `state` (12, seed order) is outside the envelope, or "" when inside.

        `tilt_limit_rad` is :meth:`tilt_limit_rad` of the simulated vehicle (computed once per run).
        """
        tilt = math.hypot(state[0], state[1])
        if tilt > tilt_limit_rad:
            return f"tilt {math.degrees(tilt):.1f} deg beyond the envelope's {math.degrees(tilt_limit_rad):.1f} deg"
        speed = math.sqrt(state[9] * state[9] + state[10] * state[10] + state[11] * state[11])
        if speed > self.max_speed_m_s:
            return f"speed {speed:.2f} m/s beyond the envelope's {self.max_speed_m_s:g} m/s"
        return ""
