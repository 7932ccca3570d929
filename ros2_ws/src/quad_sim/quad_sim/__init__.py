"""quad_sim: nonlinear quadcopter plant, faults, sensors and linearisation (seed chapter 4).

The core (this package minus :mod:`quad_sim.node`) never imports rclpy.
"""

from quad_sim.dynamics import Plant, validate_rotor_command
from quad_sim.errors import CommandError, ParameterError, QuadSimError, SingularAttitudeError
from quad_sim.faults import (
    EffectivenessProfile,
    FaultKind,
    FaultSchedule,
    IntermittentSchedule,
    Interval,
    LossOfControl,
    LossOfEffectiveness,
    LossOfMotor,
    MotorFaultState,
)
from quad_sim.params import VehicleParams

__all__ = [
    "CommandError",
    "EffectivenessProfile",
    "FaultKind",
    "FaultSchedule",
    "IntermittentSchedule",
    "Interval",
    "LossOfControl",
    "LossOfEffectiveness",
    "LossOfMotor",
    "MotorFaultState",
    "ParameterError",
    "Plant",
    "QuadSimError",
    "SingularAttitudeError",
    "VehicleParams",
    "validate_rotor_command",
]
