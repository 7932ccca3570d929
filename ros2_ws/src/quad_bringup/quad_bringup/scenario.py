"""Scenario files: one YAML describes a whole flight; it becomes each node's parameter file.

Schema (every key optional except ``name``)::

    name: ilom_motor3            # [a-z0-9_-]+, names the run directory
    description: free text
    duration_s: 10.0             # simulated seconds
    seed: 1                      # sensor-noise seed
    mode: lockstep               # lockstep | realtime
    control_rate_hz: 250
    physics_rate_hz: 1000
    sensor_delay_s: 0.0
    vehicle: {mass: 0.468, ...}  # overrides of Table 4.1 (quad_sim.VehicleParams fields)
    noise: {roll: 6.0e-5, ...}   # variances (quad_sim.sensors.NoiseSpec fields)
    initial_state: [12 numbers]  # [phi theta psi p q r x y z vx vy vz]
    faults: [...]                # quad_sim.faults.FaultSchedule.from_config entries
    controller: switched         # switched | healthy_only | min_switching | feedforward (open-loop hover)
    inner_design: ch6_ilom_inner # inner-loop gain file: ch6_* (switched, healthy_only) or ch7_* (min_switching)
    reinitialise: true           # bumpless re-initialisation (6.61) at each switch (chapter 6)
    switching_rule: ""           # chapter 7 and the fallback: "" (the design's own), min, relaxed, constant
    fallback_design: ch7_switched_hinf_relaxed  # flown if the detector goes silent (switched); "" = none
    reference: [[0, 0, 0, 0]]    # world velocity steps [[t, vx, vy, vz], ...] [s, m/s]
    detector: {}                 # quad_fdd.detector.DetectorConfig overrides (switched only)

Loading validates everything by building the core objects the nodes will build,
so a bad file fails here, naming the file and the key, before any process starts.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import yaml

from quad_sim.errors import ParameterError
from quad_sim.faults import FaultSchedule
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec
from quad_sim.simulation import SimConfig, SimMode

CONTROLLERS = ("switched", "healthy_only", "min_switching", "feedforward")
#: Gain-file model of the chapter-7 designs (the min-switching controllers and the fallback).
CH7_MODEL = "ch7_augmented_rotational"
DEFAULT_INNER = {"switched": "ch6_ilom_inner", "healthy_only": "ch6_ilom_inner", "min_switching": "ch7_switched_hinf_min", "feedforward": ""}
RULES = ("", "min", "relaxed", "constant")
_NAME = re.compile(r"^[a-z0-9][a-z0-9_-]{0,63}$")
_KEYS = {
    "name", "description", "duration_s", "seed", "mode", "control_rate_hz", "physics_rate_hz",
    "sensor_delay_s", "vehicle", "noise", "initial_state", "faults", "controller",
    "inner_design", "reinitialise", "switching_rule", "fallback_design", "reference", "detector",
}

#: How far [simulated s] a recorded lockstep flight may run ahead of its bag. The recorder's
#: queues hold 40 s per stream (the contract's depth 10000 at 250 Hz); 2 s keeps a recorder in
#: another process, short of CPU, far from overflowing them, at the cost of a pause now and then.
RECORDER_LAG_S = 2.0


class ScenarioError(ParameterError):
    """A scenario file is unreadable or invalid; the message names the file and the key."""


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Attributes
    ----------
    name, description : str
    sim : SimConfig
        The simulator's whole configuration.
    controller : str
        Which command source flies the vehicle.
    source : str
        Where it was loaded from.
    raw_faults : tuple
        The fault entries as written (passed verbatim to the sim node).
    """

    name: str
    description: str
    sim: SimConfig
    controller: str
    source: str
    raw_faults: tuple
    inner_design: str = "ch6_ilom_inner"
    reinitialise: bool = True
    switching_rule: str = ""
    fallback_design: str = "ch7_switched_hinf_relaxed"
    reference: tuple = ((0.0, 0.0, 0.0, 0.0),)
    detector: Mapping[str, Any] | None = None

    def node_parameters(self, recording: bool) -> dict[str, dict[str, Any]]:
        """``{node_name: {"ros__parameters": {...}}}`` for the simulator and the command source.

        With `recording`, the simulator also waits for the recorder to subscribe
        to every topic before its first sample, and never runs more than
        :data:`RECORDER_LAG_S` ahead of the bag.
        """
        sim = self.sim
        quad_sim = {
            "mode": sim.mode.value,
            "seed": sim.seed,
            "control_rate_hz": sim.control_rate_hz,
            "physics_rate_hz": sim.physics_rate_hz,
            "duration_s": float(sim.duration_s),
            "sensor_delay_s": float(sim.sensor_delay_s),
            "initial_state": [float(v) for v in sim.initial_state],
            "faults": yaml.safe_dump(list(self.raw_faults), default_flow_style=True).strip(),
            "wait_for_command_publishers": 1,
            "wait_for_all_topics": recording,
            "max_recorder_lag_s": RECORDER_LAG_S if recording else 0.0,
        }
        quad_sim.update({f"vehicle.{k}": v for k, v in sim.params.to_mapping().items()})
        quad_sim.update({f"noise.{k}": v for k, v in asdict(sim.noise).items()})
        vehicle = {f"vehicle.{k}": v for k, v in sim.params.to_mapping().items()}
        nodes = {"quad_sim": quad_sim}
        # The controller and the detector work on the stamps of the samples they answer,
        # never on their node clock, so they do not follow /clock (use_sim_time would cost
        # each of them one /clock callback per period; their log lines carry wall time).
        if self.controller == "feedforward":
            nodes["feedforward"] = {"use_sim_time": True, "hover_force": sim.params.hover_force}
        else:
            nodes["quad_control"] = {
                "use_sim_time": False,
                "always_publish_evaluation": recording,
                "inner_design": self.inner_design,
                "mode_source": "fdd" if self.controller == "switched" else "healthy_only",
                "reinitialise": self.reinitialise,
                "switching_rule": self.switching_rule,
                "fallback_design": self.fallback_design,
                "reference": yaml.safe_dump([list(r) for r in self.reference], default_flow_style=True).strip(),
                **vehicle,
            }
        if self.controller == "switched":
            nodes["quad_fdd"] = {
                "use_sim_time": False,
                "always_publish_evaluation": recording,
                "control_rate_hz": sim.control_rate_hz,
                **vehicle,
                **{f"noise.{k}": v for k, v in asdict(sim.noise).items()},
                **{f"detector.{k}": v for k, v in (self.detector or {}).items()},
            }
        quad_sim["wait_for_sensor_subscribers"] = (2 if self.controller == "switched" else 1) + int(recording)
        return {name: {"ros__parameters": p} for name, p in nodes.items()}


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Raises
    ------
    ScenarioError
        Unreadable YAML, unknown keys, wrong types or values out of range.
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read scenario: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from None
    return scenario_from_mapping(data, str(path))


def scenario_from_mapping(data: Any, source: str) -> Scenario:
    """Validate a scenario given as a mapping; `source` prefixes every error."""
    if not isinstance(data, Mapping):
        raise ScenarioError(f"{source}: expected a mapping at the top level, got {type(data).__name__}")
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise ScenarioError(f"{source}: unknown key(s) {unknown}; expected some of {sorted(_KEYS)}")
    name = data.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise ScenarioError(f"{source}: key 'name' = {name!r}: expected lower-case letters, digits, '_' or '-' (<= 64)")

    def typed(key: str, kind: type | tuple[type, ...], default: Any) -> Any:
        value = data.get(key, default)
        if isinstance(value, bool) and kind is not bool or not isinstance(value, kind):
            raise ScenarioError(f"{source}: key '{key}' = {value!r}: expected {getattr(kind, '__name__', kind)}")
        return value

    controller = typed("controller", str, "switched")
    if controller not in CONTROLLERS:
        raise ScenarioError(f"{source}: key 'controller' = {controller!r}: expected one of {list(CONTROLLERS)}")
    mode_text = typed("mode", str, "lockstep")
    try:
        mode = SimMode(mode_text)
    except ValueError:
        raise ScenarioError(f"{source}: key 'mode' = {mode_text!r}: expected 'lockstep' or 'realtime'") from None
    raw_faults = data.get("faults") or []
    try:
        vehicle = VehicleParams.from_mapping(data.get("vehicle") or {}, source=f"{source}: key 'vehicle'")
        noise = NoiseSpec.from_mapping(data.get("noise") or {}, source=f"{source}: key 'noise'")
        initial = data.get("initial_state", [0.0] * 12)
        if not isinstance(initial, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in initial):
            raise ScenarioError(f"{source}: key 'initial_state' = {initial!r}: expected a list of 12 numbers")
        duration = float(typed("duration_s", (int, float), 10.0))
        if not (0.0 < duration < math.inf):
            raise ScenarioError(f"{source}: key 'duration_s' = {duration!r}: expected a finite duration > 0 s")
        sim = SimConfig(
            params=vehicle,
            faults=FaultSchedule.from_config(raw_faults, source=f"{source}: key 'faults'"),
            noise=noise,
            seed=typed("seed", int, 0),
            mode=mode,
            control_rate_hz=typed("control_rate_hz", int, 250),
            physics_rate_hz=typed("physics_rate_hz", int, 1000),
            sensor_delay_s=float(typed("sensor_delay_s", (int, float), 0.0)),
            duration_s=duration,
            initial_state=tuple(float(v) for v in initial),
        )
    except ScenarioError:
        raise
    except ParameterError as exc:
        message = str(exc)
        raise ScenarioError(message if message.startswith(source) else f"{source}: {message}") from None
    inner_design = typed("inner_design", str, DEFAULT_INNER[controller])
    fallback = typed("fallback_design", str, "ch7_switched_hinf_relaxed")
    rule = typed("switching_rule", str, "")
    if rule not in RULES:
        raise ScenarioError(f"{source}: key 'switching_rule' = {rule!r}: expected one of {list(RULES)}")
    if controller != "feedforward":
        chapter7 = _is_chapter7(inner_design, source, "inner_design")
        if chapter7 != (controller == "min_switching"):
            want = "a chapter-7 design (ch7_*)" if controller == "min_switching" else "a chapter-6 design (ch6_*_inner)"
            raise ScenarioError(f"{source}: key 'inner_design' = {inner_design!r}: controller {controller!r} needs {want}")
        if fallback and not _is_chapter7(fallback, source, "fallback_design"):
            raise ScenarioError(f"{source}: key 'fallback_design' = {fallback!r}: the fallback must be a chapter-7 design (ch7_*)")
    reference = data.get("reference", [[0.0, 0.0, 0.0, 0.0]])
    if not isinstance(reference, list) or not reference or any(
        not isinstance(r, list) or len(r) != 4 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in r) for r in reference
    ):
        raise ScenarioError(f"{source}: key 'reference' = {reference!r}: expected a list of [t, vx, vy, vz] rows")
    detector = data.get("detector") or {}
    if not isinstance(detector, Mapping):
        raise ScenarioError(f"{source}: key 'detector': expected a mapping of DetectorConfig fields")
    return Scenario(
        name=name,
        description=typed("description", str, ""),
        sim=sim,
        controller=controller,
        source=source,
        raw_faults=tuple(raw_faults),
        inner_design=inner_design,
        reinitialise=bool(typed("reinitialise", bool, True)),
        switching_rule=rule,
        fallback_design=fallback,
        reference=tuple(tuple(float(v) for v in r) for r in reference),
        detector=dict(detector),
    )


def _is_chapter7(design: str, source: str, key: str) -> bool:
    """Whether gain file `design` is a chapter-7 design (read from its ``model``); a missing file fails here."""
    from quad_control.synthesis.cli import GAINS_DIR  # pure module: the gain-file directory

    path = GAINS_DIR / f"{design}.yaml"
    if not path.exists():
        raise ScenarioError(f"{source}: key {key!r} = {design!r}: no gain file {path}")
    try:
        model = (yaml.safe_load(path.read_text()) or {}).get("model") or {}
    except (OSError, yaml.YAMLError, AttributeError) as exc:
        raise ScenarioError(f"{source}: key {key!r} = {design!r}: cannot read gain file {path}: {exc}") from None
    return isinstance(model, dict) and model.get("name") == CH7_MODEL
