"""The simulator node's ROS parameters (names, defaults, ranges) and the :class:`SimConfig` they give.

:class:`quad_sim.node.SimNode` declares :data:`SIM_PARAMETERS`; the scenario loader
checks a scenario's simulator values against the same table, and the ROS-free
flight harness builds its :class:`~quad_sim.simulation.Simulation` with
:func:`sim_config_from_parameters`, as the node does.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

import yaml

from quad_msgs_py.parameters import ParameterSpec, check_parameters, field_default, parameter_table
from quad_sim.envelope import DEFAULT_MAX_SPEED_M_S, FlightEnvelope
from quad_sim.errors import ParameterError
from quad_sim.faults import FaultSchedule
from quad_sim.params import VEHICLE_PARAM_RANGES, VehicleParams
from quad_sim.sensors import NoiseSpec
from quad_sim.simulation import SimConfig, SimMode

NODE_NAME = "quad_sim"
#: Largest noise variance a node accepts (a 1 rad or 1 m/s standard deviation).
MAX_VARIANCE = 1.0
#: Largest sensor delay [s].
MAX_SENSOR_DELAY_S = 10.0


def vehicle_parameters(description: str) -> list[ParameterSpec]:
    """``vehicle.*``: one parameter per :class:`~quad_sim.params.VehicleParams` field, with its range."""
    return [ParameterSpec(f"vehicle.{f.name}", field_default(f), description, *VEHICLE_PARAM_RANGES[f.name]) for f in fields(VehicleParams)]


def noise_parameters(description: str) -> list[ParameterSpec]:
    """``noise.*``: one variance per :class:`~quad_sim.sensors.NoiseSpec` field, in [0, :data:`MAX_VARIANCE`]."""
    return [ParameterSpec(f"noise.{f.name}", field_default(f), description, 0.0, MAX_VARIANCE) for f in fields(NoiseSpec)]


def group(values: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    """The values named ``<prefix>.<field>`` as ``{field: value}``."""
    return {name.split(".", 1)[1]: value for name, value in values.items() if name.startswith(prefix + ".")}


def checked_parameters(table: Mapping[str, ParameterSpec], values: Mapping[str, Any], where: str, noun: str) -> tuple[dict[str, Any], VehicleParams, NoiseSpec]:
    """`values` checked against a node's `table`, and the vehicle and noise their ``vehicle.*`` / ``noise.*`` give.

    Raises
    ------
    quad_sim.errors.ParameterError
        An unknown name, a wrong type, a value out of range; the message names `where`.
    """
    try:
        checked = check_parameters(table, values, where, ignore=("use_sim_time",), noun=noun)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    vehicle = VehicleParams.from_mapping(group(checked, "vehicle"), source=f"{where} vehicle.*")
    noise = NoiseSpec.from_mapping(group(checked, "noise"), source=f"{where} noise.*")
    return checked, vehicle, noise


SIM_PARAMETERS = parameter_table(
    [
        ParameterSpec("mode", "lockstep", "lockstep | realtime"),
        ParameterSpec("seed", 0, "sensor-noise seed", 0, 2**31 - 1),
        ParameterSpec("control_rate_hz", 250, "sensor/command rate [Hz]", 1, 10000),
        ParameterSpec("physics_rate_hz", 1000, "RK4 rate [Hz], a multiple of control_rate_hz, >= 1000", 1000, 100000),
        ParameterSpec("duration_s", 0.0, "run length [s]; 0 = until stopped", 0.0, 1e6),
        ParameterSpec("sensor_delay_s", 0.0, "measurement delay [s], whole control periods", 0.0, MAX_SENSOR_DELAY_S),
        ParameterSpec("initial_state", (0.0,) * 12, "[phi theta psi p q r x y z vx vy vz] (rad, rad/s, m, m/s)"),
        ParameterSpec("faults", "[]", "fault list as YAML text (see quad_sim.faults.FaultSchedule.from_config)"),
        ParameterSpec("wait_for_sensor_subscribers", 1, "start once this many subscriptions match the sensor topic", 0, 100),
        ParameterSpec("wait_for_command_publishers", 1, "start once this many publishers match the command topic", 0, 100),
        ParameterSpec(
            "wait_for_all_topics", False, "also wait until every published topic has a matched subscription (set when a recorder must see everything)"
        ),
        ParameterSpec(
            "start_file", "", "also wait until this file exists (a launcher creates it once the rest of the graph is connected; empty: no such wait)"
        ),
        ParameterSpec(
            "max_recorder_lag_s",
            0.0,
            "lockstep: start once a recorder's progress is matched, and hold a sample while the bag is more than this far behind "
            "[simulated s] (0 = no recorder to follow)",
            0.0,
            1000.0,
        ),
        ParameterSpec(
            "trusted_publishers",
            ("",),
            "'TOPIC=/node,/node' per topic the vehicle depends on: any other publisher ends a lockstep flight (real time: reported)",
        ),
        ParameterSpec("realtime_factor", 1.0, "real-time mode: simulated seconds per wall second", 0.01, 100.0, read_only=False),
        ParameterSpec("stall_warning_s", 5.0, "lockstep: warn when a command is awaited this long [wall s]", 0.1, 3600.0, read_only=False),
        ParameterSpec(
            "envelope.max_tilt_deg",
            0.0,
            "tilt [deg] beyond which the vehicle is lost; 0 = where full thrust no longer holds the weight, arccos(m g / 4 F_max) (quad_sim.envelope)",
            0.0,
            89.0,
        ),
        ParameterSpec("envelope.max_speed_m_s", DEFAULT_MAX_SPEED_M_S, "speed [m/s] beyond which the vehicle is lost (quad_sim.envelope)", 0.01, 1000.0),
        ParameterSpec("linger_s", 5.0, "after the end, wait up to this long [wall s] for subscribers to acknowledge the last messages", 0.0, 60.0),
        *vehicle_parameters("simulated vehicle, see quad_sim.VehicleParams"),
        *noise_parameters("sensor-noise variance, see quad_sim.sensors.NoiseSpec"),
    ]
)


def sim_config_from_parameters(values: Mapping[str, Any], where: str = f"{NODE_NAME} parameters", *, noun: str = "parameter") -> SimConfig:
    """The simulation the node's parameter values describe.

    Parameters
    ----------
    values : mapping of str to object
        Values by parameter name (missing ones take their defaults).
    where : str
        Where they come from, prefixing every error.
    noun : str
        What errors call a name ("parameter"; a scenario file says "key").

    Raises
    ------
    quad_sim.errors.ParameterError
        A value of the wrong type, out of range, or inconsistent (see :class:`SimConfig`).
    """
    checked, vehicle, noise = checked_parameters(SIM_PARAMETERS, values, where, noun)
    try:
        entries = yaml.safe_load(checked["faults"])
    except yaml.YAMLError as exc:
        raise ParameterError(f"{where}: {noun} 'faults': not valid YAML: {exc}") from None
    faults = FaultSchedule.from_config(entries, source=f"{where}: {noun} 'faults'")
    try:
        mode = SimMode(checked["mode"])
    except ValueError:
        raise ParameterError(f"{where}: {noun} 'mode' = {checked['mode']!r}: expected 'lockstep' or 'realtime'") from None
    if len(checked["initial_state"]) != 12:
        raise ParameterError(f"{where}: {noun} 'initial_state' = {list(checked['initial_state'])!r}: expected 12 numbers")
    try:
        return SimConfig(
            params=vehicle,
            faults=faults,
            noise=noise,
            seed=checked["seed"],
            mode=mode,
            control_rate_hz=checked["control_rate_hz"],
            physics_rate_hz=checked["physics_rate_hz"],
            sensor_delay_s=checked["sensor_delay_s"],
            duration_s=checked["duration_s"] if checked["duration_s"] > 0 else math.inf,
            initial_state=tuple(checked["initial_state"]),
            envelope=FlightEnvelope(checked["envelope.max_tilt_deg"] or None, checked["envelope.max_speed_m_s"]),
        )
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
