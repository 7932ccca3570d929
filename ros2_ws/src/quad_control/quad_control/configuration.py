"""The controller's configuration: its ROS parameters, the validated :class:`ControllerConfig`, and the one factory.

Every flight builds its controller here: :class:`quad_control.node.ControllerNode`
from its declared parameters, the ROS-free flight harness and the benchmarks from
the same parameter values, and the scenario loader to validate a scenario before
anything starts. The chain is::

    parameter values --controller_config_from_parameters--> ControllerConfig
                     --build_flight_controller--> FlightController (gain files loaded and re-certified)
                     --build_controller_pipeline--> ControllerPipeline

Inner loop: a chapter-6 gain file (``ch6_*_inner``) gives the switched H-inf loop
that reads the detector's decisions (``mode_source: fdd``) or never switches
(``healthy_only``, the seed's comparison); a chapter-7 one (``ch7_*``) gives the
state-dependent min-switching loop, which reads no decision. Designs are names of
gain files in ``gains_dir``, never paths.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

import yaml

from quad_control.fault_verdict import Polytope
from quad_control.flight_controller import FlightController
from quad_control.gains.catalogue import GAINS_DIR, MOTORS
from quad_control.gains.design import Design
from quad_control.gains.gainfile import load_gain_file
from quad_control.inner_loop import InnerLoop, InnerLoopOptions
from quad_control.min_switching import AUGMENTED_MODEL, AUTO, MinSwitchingInnerLoop, MinSwitchingOptions, SwitchingRule
from quad_control.outer_loop import VelocityLoop
from quad_control.pipeline import ControllerPipeline, PipelineTiming
from quad_control.reference import VelocityReference
from quad_msgs_py.parameters import ParameterSpec, check_parameters, parameter_table
from quad_sim.errors import ParameterError
from quad_sim.params import VehicleParams
from quad_sim.sim_parameters import group, vehicle_parameters

NODE_NAME = "quad_control"
#: Chapter-7 rules by parameter value; "" takes the design's own.
RULES = ("",) + tuple(r.value for r in SwitchingRule)
DEFAULT_FALLBACK = "ch7_switched_hinf_relaxed"


class Ch7RotorLag(Enum):
    """How a chapter-7 inner loop (and the fallback) compensates the rotor lag (``ch7_rotor_lag_compensation``)."""

    AUTO = "auto"  # compensate to AUTO_COMPENSATION_S if that lowers the design's worst frozen-loop radius
    OFF = "off"  # send the demands as they are
    FIXED = "fixed"  # compensate to rotor_lag_compensation_s (> 0)


_DESIGN_NAME = re.compile(r"^[a-z0-9][a-z0-9_]{0,63}$")


class ModeSource(Enum):
    """Where a chapter-6 inner loop takes its fault mode from."""

    FDD = "fdd"  # the detector's decision on the previous sample
    HEALTHY_ONLY = "healthy_only"  # never switch (the seed's comparison controller)


CONTROLLER_PARAMETERS = parameter_table(
    [
        ParameterSpec("inner_design", "ch6_ilom_inner", "inner-loop gain file (name in gains_dir): ch6_* (detector-driven) or ch7_* (min-switching)"),
        ParameterSpec("outer_design", "ch6_outer_pi", "outer-loop gain file (name in gains_dir)"),
        ParameterSpec("gains_dir", "", "directory of the gain files ('' = the gain files installed with quad_control)"),
        ParameterSpec("mode_source", ModeSource.FDD.value, "chapter 6: fdd | healthy_only"),
        ParameterSpec("switching_rule", "", "chapter 7 (and the fallback): '' = the design's own, min, relaxed or constant"),
        ParameterSpec(
            "fallback_design", DEFAULT_FALLBACK, "chapter-7 gain file flown once the detector is gone; '' = none (the flight then depends on the detector)"
        ),
        ParameterSpec("reinitialise", True, "bumpless re-initialisation (6.61) at each switch"),
        ParameterSpec(
            "rotor_lag_compensation_s",
            0.05,
            "target rotor time constant [s] of chapter 6 (0 = off), and of chapter 7 with ch7_rotor_lag_compensation = fixed (then > 0)",
            0.0,
            1.0,
        ),
        ParameterSpec(
            "ch7_rotor_lag_compensation",
            Ch7RotorLag.AUTO.value,
            "chapter 7 (and the fallback): auto = compensate to 0.05 s if that lowers the design's worst frozen-loop radius, off = none, "
            "fixed = to rotor_lag_compensation_s",
        ),
        ParameterSpec(
            "ch7_switching_hysteresis",
            0.0,
            "chapter 7 (and the fallback): band mu_h >= 1 of the switching rule (keep the active gain while its x'P x <= mu_h min), "
            "certified for the design when loaded; 0 = the rule's own (plain min, or the relaxed design's mu)",
            0.0,
            1000.0,
        ),
        ParameterSpec("yaw_rate_reference_time_constant_s", 0.15, "ILOM r_ref filter [s]; 0 = step", 0.0, 10.0),
        ParameterSpec(
            "lost_motor_probe_n",
            0.3,
            "chapter-6 faulty mode: margin [N] by which a faulty motor is commanded above what it delivers, so the detector sees it return; 0 = off",
            0.0,
            2.0,
        ),
        ParameterSpec(
            "monitor_detector",
            False,
            "chapter 7: read the detector's decisions for the unrecoverable verdict (a fault outside the design's polytope; the loop reads none)",
        ),
        ParameterSpec("reference", "[[0, 0, 0, 0]]", "velocity reference [[t, vx, vy, vz], ...] [s, m/s] (YAML), times increasing"),
        ParameterSpec("control_rate_hz", 250, "sensor/command rate [Hz]; must be the rate the gain files were discretised for", 1, 10000),
        ParameterSpec("timing", PipelineTiming.LOCKSTEP.value, "lockstep: each sample waits for the decision on the previous one; realtime: never waits"),
        ParameterSpec("detector_timeout_samples", 25, "realtime timing: samples without a fresh decision before the fallback flies", 1, 100000),
        ParameterSpec(
            "wait_for_command_subscribers",
            1,
            "hold the first command until this many subscriptions match the command topic (simulator, detector, recorder)",
            0,
            100,
        ),
        ParameterSpec("always_publish_evaluation", False, "publish the evaluation-only stream every sample even with no subscriber yet (set when recording)"),
        ParameterSpec(
            "trusted_publishers",
            ("",),
            "'TOPIC=/node,/node' per input topic: with more publishers matched than listed, its messages are refused (the simulator then "
            "ends a lockstep flight)",
        ),
        *vehicle_parameters("design model of the gain files (they must be designed for it)"),
    ]
)


@dataclass(frozen=True)
class ControllerConfig:
    """Everything the flight controller is built from (see the module docstring).

    Attributes
    ----------
    inner_design, outer_design, fallback_design : str
        Gain-file names in `gains_dir` (`fallback_design` "" for none).
    gains_dir : Path
    mode_source : ModeSource
    switching_rule : SwitchingRule or None
        Chapter 7 and the fallback; None takes each design's own.
    inner_options : InnerLoopOptions
        Chapter-6 settings (re-initialisation, rotor-lag compensation, r_ref filter).
    ch7_rotor_lag_compensation_s : float, None or "auto"
        Chapter 7 and the fallback: :attr:`MinSwitchingOptions.rotor_lag_compensation_s
        <quad_control.min_switching.MinSwitchingOptions>` (target rotor time constant [s],
        None uncompensated, ``"auto"`` decided from the design).
    ch7_switching_hysteresis : float or None
        Chapter 7 and the fallback: :attr:`MinSwitchingOptions.hysteresis
        <quad_control.min_switching.MinSwitchingOptions>` (None: the rule's own band).
    lost_motor_probe_n : float
        [N], see :class:`~quad_control.flight_controller.FlightController`.
    reference : VelocityReference
    control_rate_hz : int
    timing : PipelineTiming
    detector_timeout_samples : int
    vehicle : VehicleParams
        The design model (what the gain files are re-certified against), not the simulated vehicle.
    monitor_detector : bool
        Chapter 7: judge the detector's decisions against the design's polytope (:mod:`quad_control.fault_verdict`).
    """

    inner_design: str
    outer_design: str
    fallback_design: str
    gains_dir: Path
    mode_source: ModeSource
    switching_rule: SwitchingRule | None
    inner_options: InnerLoopOptions
    lost_motor_probe_n: float
    reference: VelocityReference
    control_rate_hz: int
    timing: PipelineTiming
    detector_timeout_samples: int
    vehicle: VehicleParams
    ch7_rotor_lag_compensation_s: float | str | None = AUTO
    ch7_switching_hysteresis: float | None = None
    monitor_detector: bool = False


def design_path(name: str, gains_dir: Path, where: str, key: str, noun: str = "parameter") -> Path:
    """The gain file of design `name`: a plain name inside `gains_dir`, never a path.

    Raises
    ------
    quad_sim.errors.ParameterError
        `name` is not a design name, or there is no such gain file; the message names `where` and `key`.
    """
    if not _DESIGN_NAME.match(name):
        raise ParameterError(f"{where}: {noun} '{key}' = {name!r}: expected a gain-file name (lower-case letters, digits, '_'), not a path")
    path = gains_dir / f"{name}.yaml"
    if not path.is_file():
        raise ParameterError(f"{where}: {noun} '{key}' = {name!r}: no gain file {path}")
    return path


def controller_config_from_parameters(values: Mapping[str, Any], where: str = f"{NODE_NAME} parameters", *, noun: str = "parameter") -> ControllerConfig:
    """Validate the controller's parameter values into a :class:`ControllerConfig` (gain files not read yet).

    `noun` is what errors call a name ("parameter"; a scenario file says "key").

    Raises
    ------
    quad_sim.errors.ParameterError
        A wrong type, a value out of range, an unknown choice, a bad reference; the message names `where` and the parameter.
    """
    try:
        v = check_parameters(CONTROLLER_PARAMETERS, values, where, ignore=("use_sim_time",), noun=noun)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    for key, enum in (("mode_source", ModeSource), ("timing", PipelineTiming), ("ch7_rotor_lag_compensation", Ch7RotorLag)):
        if v[key] not in {m.value for m in enum}:
            raise ParameterError(f"{where}: {noun} '{key}' = {v[key]!r}: expected one of {[m.value for m in enum]}")
    if v["switching_rule"] not in RULES:
        raise ParameterError(f"{where}: {noun} 'switching_rule' = {v['switching_rule']!r}: expected one of {list(RULES)}")
    try:
        rows = yaml.safe_load(v["reference"])
    except yaml.YAMLError as exc:
        raise ParameterError(f"{where}: {noun} 'reference': not valid YAML: {exc}") from None
    lag, tc = v["rotor_lag_compensation_s"], v["yaw_rate_reference_time_constant_s"]
    try:
        options = InnerLoopOptions(reinitialise=v["reinitialise"], rotor_lag_compensation_s=lag or None, yaw_rate_reference_time_constant_s=tc or None)
    except ValueError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    ch7_lag = {Ch7RotorLag.AUTO: AUTO, Ch7RotorLag.OFF: None, Ch7RotorLag.FIXED: lag}[Ch7RotorLag(v["ch7_rotor_lag_compensation"])]
    hysteresis = v["ch7_switching_hysteresis"] or None
    if hysteresis is not None and hysteresis < 1.0:
        raise ParameterError(f"{where}: {noun} 'ch7_switching_hysteresis' = {hysteresis!r}: expected 0 (the rule's own) or a band >= 1")
    if ch7_lag == 0.0:
        raise ParameterError(f"{where}: {noun} 'rotor_lag_compensation_s' = 0: 'ch7_rotor_lag_compensation' = fixed needs a time constant > 0 s")
    gains_dir = Path(v["gains_dir"]) if v["gains_dir"] else GAINS_DIR
    for key in ("inner_design", "outer_design") + (("fallback_design",) if v["fallback_design"] else ()):
        design_path(v[key], gains_dir, where, key, noun)
    return ControllerConfig(
        inner_design=v["inner_design"],
        outer_design=v["outer_design"],
        fallback_design=v["fallback_design"],
        gains_dir=gains_dir,
        mode_source=ModeSource(v["mode_source"]),
        switching_rule=SwitchingRule(v["switching_rule"]) if v["switching_rule"] else None,
        inner_options=options,
        lost_motor_probe_n=v["lost_motor_probe_n"],
        reference=VelocityReference.from_rows(rows, f"{where}: {noun} 'reference'"),
        control_rate_hz=v["control_rate_hz"],
        timing=PipelineTiming(v["timing"]),
        detector_timeout_samples=v["detector_timeout_samples"],
        vehicle=VehicleParams.from_mapping(group(v, "vehicle"), source=f"{where} vehicle.*"),
        ch7_rotor_lag_compensation_s=ch7_lag,
        ch7_switching_hysteresis=hysteresis,
        monitor_detector=v["monitor_detector"],
    )


def _load(config: ControllerConfig, key: str, where: str, noun: str, name: str | None = None) -> Design:
    name = getattr(config, key) if name is None else name
    path = design_path(name, config.gains_dir, where, key, noun)
    try:
        return load_gain_file(path, config.vehicle)
    except ValueError as exc:  # GainFileError (or a decoding error): blame the parameter that named this file
        detail = str(exc) if str(path) in str(exc) else f"{path}: {exc}"
        raise ParameterError(f"{where}: {noun} '{key}' = {getattr(config, key)!r}: {detail}") from None


def _load_by_motor(config: ControllerConfig, key: str, where: str, noun: str) -> dict[int, Design]:
    """The design `key` names for a fault of each motor it has a gain file for: ``<name>.yaml`` for its own
    ``faulty_motor``, ``<name>_m<k>.yaml`` for motor k (:mod:`quad_control.gains.catalogue`); each loaded and re-certified."""
    base = _load(config, key, where, noun)
    own = int(base.model_args.get("faulty_motor", 3))
    designs = {own: base}
    for motor in MOTORS:
        variant = f"{getattr(config, key)}_m{motor}"
        if motor != own and (config.gains_dir / f"{variant}.yaml").is_file():
            design = _load(config, key, where, noun, variant)
            designed_for = int(design.model_args.get("faulty_motor", 3))
            if designed_for != motor:
                raise ParameterError(f"{where}: {noun} '{key}' = {getattr(config, key)!r}: {variant}.yaml is for faulty_motor = {designed_for}, not {motor}")
            designs[motor] = design
    return dict(sorted(designs.items()))


def build_flight_controller(config: ControllerConfig, where: str = f"{NODE_NAME} parameters", *, noun: str = "parameter") -> FlightController:
    """The flight controller `config` describes, its gain files loaded and re-certified against ``config.vehicle``.

    Raises
    ------
    quad_sim.errors.ParameterError
        A gain file is missing or refused (:class:`~quad_control.gains.gainfile.GainFileError`),
        a design of the wrong kind for its role, a fallback for a loop that needs none, or a control
        rate the gain files were not discretised for.
    """
    try:
        inner_design, outer = _load(config, "inner_design", where, noun), _load(config, "outer_design", where, noun)
        rule = config.switching_rule.value if config.switching_rule else None
        ch7 = MinSwitchingOptions(rule=rule, rotor_lag_compensation_s=config.ch7_rotor_lag_compensation_s, hysteresis=config.ch7_switching_hysteresis)
        certificate = FlightController.certificate_of(inner_design)
        if inner_design.model == AUGMENTED_MODEL:
            inner = MinSwitchingInnerLoop(inner_design, config.vehicle, ch7)
        else:
            designs = (
                _load_by_motor(config, "inner_design", where, noun)
                if config.mode_source is ModeSource.FDD
                else {int(inner_design.model_args.get("faulty_motor", 3)): inner_design}
            )
            inner = InnerLoop(designs, config.vehicle, config.inner_options, motor=int(inner_design.model_args.get("faulty_motor", 3)))
            certificate = {m: FlightController.certificate_of(d) for m, d in designs.items()}
        fallback = None
        if config.fallback_design and inner.reads_fault_mode and config.mode_source is ModeSource.FDD:
            fallback = _load_by_motor(config, "fallback_design", where, noun)
            for design in fallback.values():
                if design.model != AUGMENTED_MODEL:
                    raise ParameterError(
                        f"{where}: {noun} 'fallback_design' = {config.fallback_design!r}: the fallback must be a chapter-7 design "
                        f"({design.name}: model {design.model!r})"
                    )
        if config.monitor_detector and inner.reads_fault_mode:
            raise ParameterError(f"{where}: {noun} 'monitor_detector' = true: for chapter-7 designs (a chapter-6 loop reads the detector itself)")
        period = 1.0 / config.control_rate_hz
        if abs(inner.dt - period) > 1e-12:
            raise ParameterError(
                f"{where}: {noun} 'control_rate_hz' = {config.control_rate_hz}: the inner design {inner_design.name} is discretised for {1.0 / inner.dt:g} Hz"
            )
        return FlightController(
            VelocityLoop(outer.discrete_controllers["healthy"], config.vehicle),
            inner,
            config.reference,
            config.vehicle,
            certificate,
            fallback,
            ch7,
            config.lost_motor_probe_n,
            Polytope.from_design(inner_design) if config.monitor_detector and not inner.reads_fault_mode else None,
        )
    except ParameterError:
        raise
    except ValueError as exc:  # GainFileError and the loops' own checks
        raise ParameterError(f"{where}: {noun} 'inner_design' = {config.inner_design!r}: {exc}") from None


def build_controller_pipeline(config: ControllerConfig, where: str = f"{NODE_NAME} parameters") -> ControllerPipeline:
    """The per-sample controller pipeline of `config` (see :func:`build_flight_controller`)."""
    controller = build_flight_controller(config, where)
    return ControllerPipeline(
        controller,
        period_ns=1_000_000_000 // config.control_rate_hz,
        # chapter 6 switches on them (mode source fdd); a chapter-7 loop with a polytope judge reads them for its verdict only
        reads_decisions=controller.reads_fault_mode and (config.mode_source is ModeSource.FDD or not controller.inner.reads_fault_mode),
        timing=config.timing,
        detector_timeout_samples=config.detector_timeout_samples,
    )
