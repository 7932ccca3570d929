"""Scenario files: one YAML describes a whole flight; it becomes each node's parameters.

Schema (every key optional except ``name``)::

    name: ilom_motor3            # [a-z0-9_-]+, names the run directory
    description: free text
    duration_s: 10.0             # simulated seconds
    seed: 1                      # sensor-noise seed
    mode: lockstep               # lockstep | realtime
    control_rate_hz: 250
    physics_rate_hz: 1000
    sensor_delay_s: 0.0
    vehicle: {mass: 0.468, ...}  # the SIMULATED vehicle: overrides of Table 4.1 (quad_sim.VehicleParams fields)
    noise: {roll: 6.0e-5, ...}   # the simulated sensors' variances (quad_sim.sensors.NoiseSpec fields)
    model: {vehicle: {}, noise: {}}  # what the controller and the detector are designed for (default: Table 4.1, the seed's noise)
    initial_state: [12 numbers]  # [phi theta psi p q r x y z vx vy vz]
    envelope: {max_tilt_deg: 0, max_speed_m_s: 10}  # beyond either the vehicle is lost (quad_sim.envelope;
                                 # tilt 0 = where full thrust no longer holds the weight)
    faults: [...]                # quad_sim.faults.FaultSchedule.from_config entries
    controller: switched         # switched | healthy_only | min_switching | feedforward (open-loop hover)
    inner_design: ch6_ilom_inner # inner-loop gain file: ch6_* (switched, healthy_only) or ch7_* (min_switching)
    reinitialise: true           # bumpless re-initialisation (6.61) at each switch (chapter 6)
    switching_rule: ""           # chapter 7 and the fallback: "" (the design's own), min, relaxed, constant
    fallback_design: ch7_switched_hinf_relaxed  # flown once the detector is gone (switched); "" = none
    gains_dir: ""                # directory of the gain files ("" = the committed ones); relative to the scenario file
    controller_options: {}       # other quad_control parameters: outer_design, rotor_lag_compensation_s,
                                 # ch7_rotor_lag_compensation (auto | off | fixed: chapter 7 and the fallback),
                                 # ch7_switching_hysteresis (band mu_h >= 1 of the chapter-7 rule, certified; 0 = plain),
                                 # yaw_rate_reference_time_constant_s, lost_motor_probe_n, detector_timeout_samples,
                                 # monitor_detector (min_switching: a detector flies beside it, for the unrecoverable verdict)
    reference: [[0, 0, 0, 0]]    # world velocity steps [[t, vx, vy, vz], ...] [s, m/s], times increasing
    detector: {}                 # quad_fdd.detector.DetectorConfig overrides (switched, or min_switching with monitor_detector)
    ideal_detector_delay_s: 0.1  # instead of the residual detector, the seed's assumption (6.4.2): the true faulty
                                 # motors, this late [s] (switched only; for studies of the controllers alone)
    node_modules: {}             # run a node from another importable module: {quad_fdd|quad_control|feedforward: module}
                                 # (your own node on the contract topics, with the node's name and parameters)
    command_source: ""           # controller external: your controller, 'package.module:factory' (quad_bringup.command_source);
                                 # it flies in every kind of flight, with the detector when it reads its decisions
    command_source_options: {}   # any mapping, handed to that factory

A scenario file is a regular UTF-8 file of at most :data:`MAX_SCENARIO_BYTES`,
one YAML mapping in which no key is given twice (``1e9`` reads as a number, as in
YAML 1.2). Loading validates everything by building, from the very parameter
values the nodes will get, the core objects the nodes will build (the simulation,
the detector's observer and rules, the controller with its gain files loaded and
re-certified), so a bad file fails here, naming the file and the key, before any
process starts; ``quad run --check FILE`` does only that and prints what the file
resolves to (:meth:`Scenario.resolved`, every node's parameters). The ROS-free flight harness builds the same cores from the same
values.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from quad_control.configuration import ModeSource, build_flight_controller, controller_config_from_parameters, design_path
from quad_control.inner_loop import InnerLoop
from quad_fdd.detector import Recovery
from quad_fdd.pipeline import cores_from_parameters
from quad_sim.errors import ParameterError
from quad_sim.faults import FaultKind, LossOfControl, LossOfEffectiveness
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec
from quad_sim.sim_parameters import sim_config_from_parameters
from quad_sim.simulation import SimConfig

CONTROLLERS = ("switched", "healthy_only", "min_switching", "feedforward", "external")
DEFAULT_INNER = {"switched": "ch6_ilom_inner", "healthy_only": "ch6_ilom_inner", "min_switching": "ch7_switched_hinf_min", "feedforward": "", "external": ""}
#: The node that flies an ``external`` controller (``command_source``) under the controller's name.
COMMAND_SOURCE_NODE = "quad_bringup.command_source_node"
#: Scenario keys that are quad_control parameters of the same name.
CONTROLLER_KEYS = ("inner_design", "reinitialise", "switching_rule", "fallback_design")
#: quad_control parameters a scenario may set through ``controller_options``.
CONTROLLER_OPTIONS = (
    "outer_design",
    "rotor_lag_compensation_s",
    "ch7_rotor_lag_compensation",
    "ch7_switching_hysteresis",
    "yaw_rate_reference_time_constant_s",
    "lost_motor_probe_n",
    "detector_timeout_samples",
    "monitor_detector",
)
_NAME = re.compile(r"^[a-z0-9][a-z0-9_-]{0,63}$")
_KEYS = {
    "name",
    "description",
    "duration_s",
    "seed",
    "mode",
    "control_rate_hz",
    "physics_rate_hz",
    "sensor_delay_s",
    "vehicle",
    "noise",
    "model",
    "initial_state",
    "envelope",
    "faults",
    "controller",
    "inner_design",
    "reinitialise",
    "switching_rule",
    "fallback_design",
    "gains_dir",
    "controller_options",
    "reference",
    "detector",
    "ideal_detector_delay_s",
    "node_modules",
    "command_source",
    "command_source_options",
}
#: The module each node runs by default (``node_modules`` replaces them).
NODE_MODULES = {"feedforward": "quad_bringup.feedforward_node", "quad_fdd": "quad_fdd.node", "quad_control": "quad_control.node", "quad_sim": "quad_sim.node"}
_MODULE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
_SIM_KEYS = ("duration_s", "seed", "mode", "control_rate_hz", "physics_rate_hz", "sensor_delay_s", "initial_state")

#: How far [simulated s] a recorded lockstep flight may run ahead of its bag. The recorder's
#: queues hold 40 s per stream (the contract's depth 10000 at 250 Hz); 2 s keeps a recorder in
#: another process, short of CPU, far from overflowing them, at the cost of a pause now and then.
RECORDER_LAG_S = 2.0


#: Largest scenario file read [bytes] (the shipped ones are ~1 kB; a bigger file is not a scenario).
MAX_SCENARIO_BYTES = 1 << 20


class ScenarioError(ParameterError):
    """A scenario file is unreadable or invalid; the message names the file and the key."""


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Attributes
    ----------
    name, description : str
    sim : SimConfig
        The simulator's whole configuration (the simulated vehicle and sensors).
    controller : str
        Which command source flies the vehicle (:data:`CONTROLLERS`).
    source : str
        Where it was loaded from.
    raw_faults : tuple
        The fault entries as written (passed verbatim to the sim node).
    model_vehicle : VehicleParams
        What the controller and the detector are designed for (Table 4.1 unless ``model.vehicle``).
    model_noise : NoiseSpec
        The sensor noise the detector is designed for (the seed's unless ``model.noise``).
    controller_parameters : mapping of str to object
        The quad_control parameters the scenario sets (empty for ``feedforward``).
    detector : mapping of str to object
        ``DetectorConfig`` overrides (``detector.*`` parameters of quad_fdd).
    ideal_detector_delay_s : float or None
        T_D [s] of the ideal detector flown instead of the residual one (None: the residual detector).
    node_modules : mapping of str to str
        The Python module each node of the graph runs (:data:`NODE_MODULES` unless replaced).
    gain_files : mapping of str to Path
        The gain file each design parameter (``inner_design``, ``outer_design``, ``fallback_design``)
        resolved to, as validated (empty for ``feedforward``).
    command_source_reads_decisions : bool
        ``external``: the command source reads the detector's decisions (a detector flies), as built at load.
    """

    name: str
    description: str
    sim: SimConfig
    controller: str
    source: str
    raw_faults: tuple
    model_vehicle: VehicleParams = field(default_factory=VehicleParams)
    model_noise: NoiseSpec = field(default_factory=NoiseSpec)
    controller_parameters: Mapping[str, Any] = field(default_factory=dict)
    detector: Mapping[str, Any] = field(default_factory=dict)
    ideal_detector_delay_s: float | None = None
    node_modules: Mapping[str, str] = field(default_factory=lambda: dict(NODE_MODULES))
    gain_files: Mapping[str, Path] = field(default_factory=dict)
    command_source_reads_decisions: bool = False

    @property
    def inner_design(self) -> str:
        """The inner-loop gain file ("" for ``feedforward``)."""
        return str(self.controller_parameters.get("inner_design", ""))

    @property
    def reinitialise(self) -> bool:
        """Whether (6.61) re-initialises the controller state at each switch."""
        return bool(self.controller_parameters.get("reinitialise", True))

    @property
    def reads_detector(self) -> bool:
        """The flight has a detector node (the chapter-6 switched scheme, or a command source reading its decisions)."""
        if self.controller == "min_switching":  # a detector beside the chapter-7 loop, for its unrecoverable verdict
            return bool(self.controller_parameters.get("monitor_detector", False))
        return self.controller == "switched" or (self.controller == "external" and self.command_source_reads_decisions)

    @property
    def replaced_nodes(self) -> tuple[str, ...]:
        """The nodes that run another module than the scenario's own (``node_modules``), sorted."""
        own = _default_modules(self.controller)
        return tuple(sorted(n for n, m in self.node_modules.items() if own.get(n) != m))

    def node_parameters(self, recording: bool) -> dict[str, dict[str, Any]]:
        """``{node_name: {"ros__parameters": {...}}}`` for the simulator, the detector and the command source.

        With `recording`, every node waits for the recorder to match its per-sample
        topics before its first message, and the simulator never runs more than
        :data:`RECORDER_LAG_S` ahead of the bag.
        """
        sim = self.sim
        recorder = int(recording)
        detector = int(self.reads_detector)
        quad_sim = {
            "mode": sim.mode.value,
            "seed": sim.seed,
            "control_rate_hz": sim.control_rate_hz,
            "physics_rate_hz": sim.physics_rate_hz,
            "duration_s": float(sim.duration_s),
            "sensor_delay_s": float(sim.sensor_delay_s),
            "initial_state": [float(v) for v in sim.initial_state],
            "faults": yaml.safe_dump(list(self.raw_faults), default_flow_style=True, width=1 << 16).strip(),
            "wait_for_sensor_subscribers": 1 + detector + recorder,
            "wait_for_command_publishers": 1,
            "wait_for_all_topics": recording,
            "max_recorder_lag_s": RECORDER_LAG_S if recording else 0.0,
            **{f"vehicle.{k}": v for k, v in sim.params.to_mapping().items()},
            **{f"noise.{k}": v for k, v in _fields(sim.noise).items()},
            "envelope.max_tilt_deg": float(sim.envelope.max_tilt_deg or 0.0),
            "envelope.max_speed_m_s": float(sim.envelope.max_speed_m_s),
        }
        model = {f"vehicle.{k}": v for k, v in self.model_vehicle.to_mapping().items()}
        nodes = {"quad_sim": quad_sim}
        # The controller and the detector work on the stamps of the samples they answer,
        # never on their node clock, so they do not follow /clock (use_sim_time would cost
        # each of them one /clock callback per period; their log lines carry wall time).
        if self.controller == "feedforward":
            nodes["feedforward"] = {
                "use_sim_time": True,
                "hover_force": self.model_vehicle.hover_force,
                "wait_for_command_subscribers": 1 + detector + recorder,
            }
        else:
            nodes["quad_control"] = {
                "use_sim_time": False,
                "always_publish_evaluation": recording,
                "control_rate_hz": sim.control_rate_hz,
                "timing": sim.mode.value,
                "wait_for_command_subscribers": 1 + detector + recorder,
                **self.controller_parameters,
                **model,
            }
        if self.reads_detector:
            nodes["quad_fdd"] = {
                "use_sim_time": False,
                "always_publish_evaluation": recording,
                "control_rate_hz": sim.control_rate_hz,
                "wait_for_decision_subscribers": 1 + recorder,
                **model,
                **{f"noise.{k}": v for k, v in _fields(self.model_noise).items()},
                **{f"detector.{k}": v for k, v in self.detector.items()},
            }
            if self.ideal_detector_delay_s is not None:
                nodes["quad_fdd"]["ideal_decision_delay_s"] = float(self.ideal_detector_delay_s)
                nodes["quad_fdd"]["true_faults"] = quad_sim["faults"]
        return {name: {"ros__parameters": p} for name, p in nodes.items()}

    def resolved(self) -> dict[str, Any]:
        """What the scenario resolves to, as plain data (``quad run --check`` prints it as YAML).

        The gain file of each design with its path, the simulated vehicle and sensors
        beside the design model the controller and detector are built for (and the
        fields that differ), and the fault schedule as it will act (random schedules
        drawn, intervals [s], effectiveness knots [s, -]).
        """
        simulated, design = self.sim.params.to_mapping(), self.model_vehicle.to_mapping()
        return {
            "scenario": {"name": self.name, "description": self.description, "source": self.source, "controller": self.controller},
            "gain_files": {key: {"design": path.stem, "path": str(path)} for key, path in self.gain_files.items()},
            "vehicle": {"simulated": simulated, "design": design, "differs": sorted(k for k in simulated if simulated[k] != design[k])},
            "noise": {"simulated": _fields(self.sim.noise), "design": _fields(self.model_noise)},
            "faults": [_fault_summary(f) for f in self.sim.faults.faults],
        }


class _ResolvedDumper(yaml.SafeDumper):
    """Block style, but a list of scalars on one line (a state, an interval, a knot)."""

    def represent_sequence(self, tag, sequence, flow_style=None):
        flat = all(not isinstance(v, (list, tuple, dict)) for v in sequence)
        return super().represent_sequence(tag, sequence, flow_style=flat)


_ResolvedDumper.add_representer(tuple, _ResolvedDumper.represent_list)


def dump_resolved(document: Mapping[str, Any]) -> str:
    """`document` (e.g. :meth:`Scenario.resolved`) as YAML text: block style, scalar lists inline, no line wrapping."""
    return yaml.dump(dict(document), Dumper=_ResolvedDumper, sort_keys=False, width=1 << 16)


def _fault_summary(fault) -> dict[str, Any]:
    """One fault as it acts: motor, type and its intervals [s] or effectiveness knots [[t, k], ...]."""
    if isinstance(fault, LossOfEffectiveness):
        return {
            "motor": fault.motor,
            "type": FaultKind.LOSS_OF_EFFECTIVENESS.value,
            "effectiveness": [[t, k] for t, k in zip(fault.profile.times, fault.profile.values)],
        }
    kind = FaultKind.LOSS_OF_CONTROL if isinstance(fault, LossOfControl) else FaultKind.LOSS_OF_MOTOR
    summary: dict[str, Any] = {"motor": fault.motor, "type": kind.value}
    if isinstance(fault, LossOfControl):
        summary["force_n"] = fault.force
    summary["intervals"] = [[iv.start, iv.end] for iv in fault.schedule.intervals]
    return summary


def _fields(noise: NoiseSpec) -> dict[str, float]:
    return {k: float(v) for k, v in vars(noise).items()}


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Raises
    ------
    ScenarioError
        Unreadable file or YAML, unknown keys, wrong types or values out of range.
    """
    path = Path(path)
    try:
        if path.exists() and not path.is_file():
            raise ScenarioError(f"{path}: cannot read scenario: not a regular file ({'a directory' if path.is_dir() else 'a device, pipe or socket'})")
        with path.open("rb") as stream:
            raw = stream.read(MAX_SCENARIO_BYTES + 1)
        if len(raw) > MAX_SCENARIO_BYTES:
            raise ScenarioError(f"{path}: cannot read scenario: larger than {MAX_SCENARIO_BYTES} bytes")
        data = yaml.load(raw.decode("utf-8"), Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader)
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read scenario: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML{_yaml_problem(exc)}") from None
    except RecursionError:
        raise ScenarioError(f"{path}: not valid YAML: nested too deeply") from None
    return scenario_from_mapping(data, str(path), base_dir=path.parent)


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """`` at line L, column C: problem`` of a YAML error (one line, without PyYAML's excerpt of the text)."""
    mark = getattr(exc, "problem_mark", None)
    at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    text = f"{context}: {problem}" if context else problem
    return f"{at}: {' '.join(text.split())}"


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader refusing a key given twice in one mapping (it would keep the last one silently),
    reading ``1e9`` and ``1.0e9`` as numbers, as YAML 1.2 does (PyYAML's YAML 1.1 reads them as strings)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                key = self.construct_object(key_node)
                if key in seen:
                    raise yaml.constructor.ConstructorError(None, None, f"key {key!r} given twice", key_node.start_mark)
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def scenario_from_mapping(data: Any, source: str, *, base_dir: Path | None = None) -> Scenario:
    """Validate a scenario given as a mapping; `source` prefixes every error, `base_dir` anchors a relative ``gains_dir``."""
    if not isinstance(data, Mapping):
        raise ScenarioError(f"{source}: expected a mapping at the top level, got {type(data).__name__}")
    _refuse_huge_integers(data, source)
    unknown = sorted(set(map(str, data)) - _KEYS)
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

    def mapping(key: str, where: Mapping[str, Any] = data) -> Mapping[str, Any]:
        value = where.get(key) or {}
        if not isinstance(value, Mapping):
            raise ScenarioError(f"{source}: key '{key}' = {value!r}: expected a mapping")
        return value

    controller = typed("controller", str, "switched")
    if controller not in CONTROLLERS:
        raise ScenarioError(f"{source}: key 'controller' = {controller!r}: expected one of {list(CONTROLLERS)}")
    duration = typed("duration_s", (int, float), 10.0)
    if not (0.0 < duration < math.inf):
        raise ScenarioError(f"{source}: key 'duration_s' = {float(duration)!r}: expected a finite duration > 0 s")
    raw_faults = data.get("faults") or []
    if not isinstance(raw_faults, list):
        raise ScenarioError(f"{source}: key 'faults' = {raw_faults!r}: expected a list of faults")
    sim_values = {key: data[key] for key in _SIM_KEYS if key in data}
    sim_values["faults"] = yaml.safe_dump(raw_faults, default_flow_style=True, width=1 << 16)
    model = mapping("model")
    extra = sorted(set(model) - {"vehicle", "noise"})
    if extra:
        raise ScenarioError(f"{source}: key 'model': unknown key(s) {extra}; expected 'vehicle' and/or 'noise'")
    try:
        vehicle = VehicleParams.from_mapping(mapping("vehicle"), source=f"{source}: key 'vehicle'")
        noise = NoiseSpec.from_mapping(mapping("noise"), source=f"{source}: key 'noise'")
        model_vehicle = VehicleParams.from_mapping(mapping("vehicle", model), source=f"{source}: key 'model.vehicle'")
        model_noise = NoiseSpec.from_mapping(mapping("noise", model), source=f"{source}: key 'model.noise'")
        sim_values.update({f"vehicle.{k}": v for k, v in vehicle.to_mapping().items()})
        sim_values.update({f"noise.{k}": v for k, v in _fields(noise).items()})
        sim_values.update(_envelope(mapping("envelope"), source))
        sim = sim_config_from_parameters(_sim_parameters(sim_values, source), where=source, noun="key")
    except ScenarioError:
        raise
    except ParameterError as exc:
        raise ScenarioError(_keyed(str(exc), source)) from None
    scenario = Scenario(
        name=name,
        description=typed("description", str, ""),
        sim=sim,
        controller=controller,
        source=source,
        raw_faults=tuple(raw_faults),
        model_vehicle=model_vehicle,
        model_noise=model_noise,
        controller_parameters=_controller_parameters(data, controller, source, base_dir, typed, mapping),
        detector=_detector(mapping("detector"), source),
        ideal_detector_delay_s=_optional_delay(data, "ideal_detector_delay_s", source),
        node_modules=_node_modules(mapping("node_modules"), source, controller),
    )
    if controller == "external":
        scenario = replace(scenario, command_source_reads_decisions=_command_source(scenario).reads_decisions)
    for key in ("detector", "ideal_detector_delay_s"):
        if data.get(key) is not None and not scenario.reads_detector:
            raise ScenarioError(f"{source}: key '{key}': the {controller!r} controller reads no detector; remove the key")
    return replace(scenario, gain_files=_check_nodes(scenario))


def _envelope(given: Mapping[str, Any], source: str) -> dict[str, Any]:
    """The ``envelope`` keys as the simulator's ``envelope.*`` parameters (ranges checked by its table)."""
    unknown = sorted(set(map(str, given)) - {"max_tilt_deg", "max_speed_m_s"})
    if unknown:
        raise ScenarioError(f"{source}: key 'envelope': unknown key(s) {unknown}; expected 'max_tilt_deg' and/or 'max_speed_m_s'")
    return {f"envelope.{k}": v for k, v in given.items()}


def _detector(given: Mapping[str, Any], source: str) -> dict[str, Any]:
    """The ``detector`` overrides; a ``recovery`` that is no :class:`~quad_fdd.detector.Recovery` is named here
    (the detector's table holds it as a free string)."""
    recovery = given.get("recovery", Recovery.RESIDUAL.value)
    if recovery not in {r.value for r in Recovery}:
        raise ScenarioError(f"{source}: key 'detector.recovery' = {recovery!r}: expected one of {[r.value for r in Recovery]}")
    return {str(k): v for k, v in given.items()}


def _optional_delay(data: Mapping[str, Any], key: str, source: str) -> float | None:
    value = data.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (0.0 <= value <= 10.0):
        raise ScenarioError(f"{source}: key '{key}' = {value!r}: expected a delay in [0, 10] s")
    return float(value)


def _refuse_huge_integers(value: Any, source: str, key: str = "") -> None:
    """Refuse an integer outside int64 anywhere in the scenario: no parameter holds one (ROS integers are
    int64) and, where a number is wanted, it is beyond the double range or meaningless."""
    if isinstance(value, Mapping):
        for k, v in value.items():
            _refuse_huge_integers(v, source, f"{key}.{k}" if key else str(k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _refuse_huge_integers(v, source, f"{key}[{i}]")
    elif isinstance(value, int) and not -(2**63) <= value < 2**63:
        digits = str(abs(value))
        raise ScenarioError(f"{source}: key '{key}' = {'-' if value < 0 else ''}{digits[:6]}...({len(digits)} digits): beyond the 64-bit integer range")


def _default_modules(controller: str) -> dict[str, str]:
    """The module each node runs unless ``node_modules`` says otherwise: an external controller flies in the generic node."""
    return {**NODE_MODULES, **({"quad_control": COMMAND_SOURCE_NODE} if controller == "external" else {})}


def _command_source(scenario: Scenario):
    """The scenario's command source, built from the very parameters its node gets (the first refusal is the scenario's error)."""
    from quad_bringup.command_source import build_command_source, parameters_from_values

    values = scenario.node_parameters(recording=False)["quad_control"]["ros__parameters"]
    try:
        return build_command_source(parameters_from_values(values, scenario.source, noun="key"), f"{scenario.source}: key 'command_source'")
    except ParameterError as exc:
        raise ScenarioError(_keyed(str(exc), scenario.source)) from None


def _node_modules(given: Mapping[str, Any], source: str, controller: str = "switched") -> dict[str, str]:
    """The scenario's default modules (:func:`_default_modules`) with its replacements, each an importable module."""
    import importlib.util

    unknown = sorted(set(given) - (set(NODE_MODULES) - {"quad_sim"}))
    if unknown:
        raise ScenarioError(f"{source}: key 'node_modules': unknown node(s) {unknown}; expected some of {sorted(set(NODE_MODULES) - {'quad_sim'})}")
    for node, module in given.items():
        if not isinstance(module, str) or not _MODULE.match(module):
            raise ScenarioError(f"{source}: key 'node_modules.{node}' = {module!r}: expected a dotted Python module name")
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            raise ScenarioError(f"{source}: key 'node_modules.{node}' = {module!r}: no such importable module here")
    return {**_default_modules(controller), **given}


def _sim_parameters(values: dict[str, Any], source: str) -> dict[str, Any]:
    """Scenario values as the simulator's parameters (integers where the node wants a double, as YAML writes them)."""
    out = dict(values)
    for key in ("duration_s", "sensor_delay_s", "envelope.max_tilt_deg", "envelope.max_speed_m_s"):
        if isinstance(out.get(key), int) and not isinstance(out[key], bool):
            out[key] = float(out[key])
    if isinstance(out.get("initial_state"), list):
        state = out["initial_state"]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in state):
            raise ScenarioError(f"{source}: key 'initial_state' = {state!r}: expected a list of 12 numbers")
    return out


def _controller_parameters(data, controller: str, source: str, base_dir: Path | None, typed, mapping) -> dict[str, Any]:
    """The quad_control parameters the scenario's keys give (type-checked here, range-checked with the node's table)."""
    stray = sorted(k for k in ("command_source", "command_source_options") if k in data and controller != "external")
    if stray:
        raise ScenarioError(f"{source}: key(s) {stray}: only with 'controller: external' (controller is {controller!r})")
    if controller == "feedforward":
        given = sorted(k for k in (*CONTROLLER_KEYS, "gains_dir", "controller_options", "reference") if k in data)
        if given:
            raise ScenarioError(f"{source}: key(s) {given}: the open-loop 'feedforward' controller takes none")
        return {}
    if controller == "external":
        given = sorted(k for k in (*CONTROLLER_KEYS, "gains_dir", "controller_options") if k in data)
        if given:
            raise ScenarioError(f"{source}: key(s) {given}: the 'external' controller (command_source) takes none")
        spec = typed("command_source", str, "")
        if not spec:
            raise ScenarioError(f"{source}: key 'command_source': 'controller: external' needs one ('package.module:factory')")
        options = mapping("command_source_options")
        params = {"command_source": spec, "command_source_options": yaml.safe_dump(dict(options), default_flow_style=True, width=1 << 16).strip()}
        reference = data.get("reference", [[0.0, 0.0, 0.0, 0.0]])
        if not isinstance(reference, list) or any(not isinstance(r, list) for r in reference):
            raise ScenarioError(f"{source}: key 'reference' = {reference!r}: expected a list of [t, vx, vy, vz] rows")
        params["reference"] = yaml.safe_dump(reference, default_flow_style=True, width=1 << 16).strip()
        return params
    params: dict[str, Any] = {
        "inner_design": typed("inner_design", str, DEFAULT_INNER[controller]),
        "reinitialise": typed("reinitialise", bool, True),
        "switching_rule": typed("switching_rule", str, ""),
        "fallback_design": typed("fallback_design", str, "ch7_switched_hinf_relaxed") if controller == "switched" else "",
        "mode_source": ModeSource.FDD.value if controller == "switched" else ModeSource.HEALTHY_ONLY.value,
    }
    gains_dir = typed("gains_dir", str, "")
    if gains_dir:
        path = Path(gains_dir)
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        if not path.is_dir():
            raise ScenarioError(f"{source}: key 'gains_dir' = {gains_dir!r}: no directory {path}")
        params["gains_dir"] = str(path.resolve())
    options = mapping("controller_options")
    unknown = sorted(set(options) - set(CONTROLLER_OPTIONS))
    if unknown:
        raise ScenarioError(f"{source}: key 'controller_options': unknown option(s) {unknown}; expected some of {list(CONTROLLER_OPTIONS)}")
    params.update(options)
    reference = data.get("reference", [[0.0, 0.0, 0.0, 0.0]])
    if not isinstance(reference, list) or any(not isinstance(r, list) for r in reference):
        raise ScenarioError(f"{source}: key 'reference' = {reference!r}: expected a list of [t, vx, vy, vz] rows")
    params["reference"] = yaml.safe_dump(reference, default_flow_style=True, width=1 << 16).strip()
    return params


def _check_nodes(scenario: Scenario) -> dict[str, Path]:
    """Build every core the nodes would build from their parameters; the first refusal is the scenario's error.

    Returns the gain file of each design parameter. The cheap checks (every parameter's
    type and range, the detector) come before the gain files are loaded and re-certified.
    """
    source = scenario.source
    params = {name: p["ros__parameters"] for name, p in scenario.node_parameters(recording=False).items()}
    gain_files: dict[str, Path] = {}
    try:
        external = scenario.controller == "external"  # its command source was built at load (_command_source)
        config = controller_config_from_parameters(params["quad_control"], where=source, noun="key") if "quad_control" in params and not external else None
        if "quad_fdd" in params:
            cores_from_parameters(params["quad_fdd"], source, noun="key")
        if config is not None:
            controller = build_flight_controller(config, where=source, noun="key")
            chapter7 = not isinstance(controller.inner, InnerLoop)
            if chapter7 != (scenario.controller == "min_switching"):
                want = "a chapter-7 design (ch7_*)" if scenario.controller == "min_switching" else "a chapter-6 design (ch6_*_inner)"
                raise ScenarioError(f"{source}: key 'inner_design' = {config.inner_design!r}: controller {scenario.controller!r} needs {want}")
            if scenario.reads_detector and not chapter7:
                _check_gains_cover_faults(scenario, config.inner_design, controller.inner.motors)
            for key in ("inner_design", "outer_design", "fallback_design"):
                if getattr(config, key):
                    gain_files[key] = design_path(getattr(config, key), config.gains_dir, source, key, "key").resolve()
    except ScenarioError:
        raise
    except ParameterError as exc:
        raise ScenarioError(_keyed(str(exc), source)) from None
    return gain_files


def _check_gains_cover_faults(scenario: Scenario, design: str, motors: tuple[int, ...]) -> None:
    """A chapter-6 controller flies the gain set of the motor its detector isolates: every faulted motor needs one."""
    missing = sorted({f.motor for f in scenario.sim.faults.faults} - set(motors))
    if missing:
        raise ScenarioError(
            f"{scenario.source}: key 'faults': a fault on motor(s) {missing}, but inner design {design!r} has gain files for "
            f"motor(s) {list(motors)} only ({design}_m<k>.yaml; `quad synth` makes them)"
        )


#: How the cores name a value (``Class.field``) -> the scenario key it comes from (prefix of the field).
_CORE_KEYS = {"DetectorConfig": "detector.", "SimConfig": ""}
_CORE_FIELD = re.compile(r"\b(" + "|".join(_CORE_KEYS) + r")(?:\.|: )(\w+)")
_GROUP_FIELD = re.compile(r"key '((?:model\.)?(?:vehicle|noise))': (?:VehicleParams|NoiseSpec)\.(\w+)")
_OPTION = re.compile(r"key '(" + "|".join(CONTROLLER_OPTIONS) + r")'")


def _keyed(message: str, source: str) -> str:
    """`message` prefixed with `source` unless it already names it, with the names the nodes and cores give a value
    (``Class.field``, a ``controller_options`` parameter) as the scenario keys it comes from."""
    message = _CORE_FIELD.sub(lambda m: f"key '{_CORE_KEYS[m.group(1)]}{m.group(2)}'", message)
    message = _GROUP_FIELD.sub(lambda m: f"key '{m.group(1)}.{m.group(2)}'", message)
    message = _OPTION.sub(lambda m: f"key 'controller_options.{m.group(1)}'", message)
    return message if message.startswith(source) else f"{source}: {message}"
