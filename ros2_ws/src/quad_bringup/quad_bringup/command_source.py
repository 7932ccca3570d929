"""Bring your own controller: a command source named by a scenario, flown through the same graph, faults and KPIs.

A scenario with ``controller: external`` names a Python callable::

    controller: external
    command_source: my_package.my_module:make_controller   # importable here (and on every campaign worker)
    command_source_options: {gain: 2.0}                     # any mapping, handed to the factory

``make_controller(parameters)`` gets a :class:`CommandSourceParameters` and returns the
controller: an object with the interface of :class:`quad_control.pipeline.ControllerPipeline`:

- ``add_sensor(stamp_ns, measured) -> list[Answer]``: the sensor sample stamped
  `stamp_ns` [ns], `measured` the 12-state ``[phi theta psi p q r x y z vx vy vz]`` (rad,
  rad/s, m, m/s; world velocity) as every node decodes it; returns the answers it
  completes (:class:`quad_control.pipeline.Answer`: the stamp answered, a
  :class:`quad_control.flight_controller.ControlOutput` with the rotor demands f1..f4 [N]
  and the controller state in :data:`quad_msgs_py.topics.CONTROL_STATE_FIELDS` order, and
  a fallback reason or "");
- ``add_decision(stamp_ns, faulty_motors, residuals) -> list[Answer]``: the detector's
  decision on a sample (motors 1..4 declared faulty; residuals d_1..d_4 [N]);
- ``detector_gone(reason) -> list[Answer]``: the detector left the graph;
- ``reads_decisions`` (bool): whether its answers wait for the detector's decisions. A
  source that reads them flies with the thesis's detector in the graph, and in lockstep
  answers the sample t_k once it has the decision on t_{k-1}, as the shipped controller does;
- optionally ``status() -> Mapping[str, str]``: values for its ``/diagnostics`` status and
  the report.

In lockstep every sample must be answered (once its decision, if any, is in): the
simulator waits for the answer. The same object flies in every kind of flight:
:func:`quad_bringup.harness.fly` (in-process and campaign flights) calls it directly, and
``quad run`` runs it in the generic node :mod:`quad_bringup.command_source_node` under the
controller's name (``quad_control``), on the contract topics: recorded, checked for lost
samples and reported like the thesis's schemes. ``command_source`` is a scenario key like
any other, so a campaign axis can set it (with ``controller: external``) beside the
thesis's schemes.

The scenario loader imports the callable and calls it (:func:`build_command_source`), so a
bad name, a factory that raises, or an object without the interface is refused at load,
naming the file and the key. :func:`source_files` lists the user's code behind a callable
(what a campaign's resume key hashes, :mod:`quad_bringup.campaign.identity`).
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import re
import sys
import sysconfig
from collections.abc import Callable, Collection, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from quad_control.pipeline import PipelineTiming
from quad_control.reference import VelocityReference
from quad_msgs_py.parameters import ParameterSpec, check_parameters, parameter_table
from quad_msgs_py.topics import CONTROL_STATE_FIELDS
from quad_sim.errors import ParameterError
from quad_sim.params import VehicleParams
from quad_sim.sim_parameters import group, vehicle_parameters

_SPEC = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")
#: What the controller object must have (see the module docstring).
INTERFACE = ("add_sensor", "add_decision", "detector_gone")

#: Parameters of the generic node (:mod:`quad_bringup.command_source_node`), as the scenario sets them.
COMMAND_SOURCE_PARAMETERS = parameter_table(
    [
        ParameterSpec("command_source", "", "the controller factory, 'package.module:callable' (importable in this process)"),
        ParameterSpec("command_source_options", "{}", "YAML mapping handed to the factory (CommandSourceParameters.options)"),
        ParameterSpec("reference", "[[0, 0, 0, 0]]", "velocity reference [[t, vx, vy, vz], ...] [s, m/s] (YAML), times increasing"),
        ParameterSpec("control_rate_hz", 250, "sensor/command rate [Hz]", 1, 10000),
        ParameterSpec("timing", PipelineTiming.LOCKSTEP.value, "lockstep: the simulator waits for every answer; realtime: it does not"),
        ParameterSpec("wait_for_command_subscribers", 1, "hold the first command until this many subscriptions match the command topic", 0, 100),
        ParameterSpec("always_publish_evaluation", False, "publish the controller state every sample even with no subscriber yet (set when recording)"),
        ParameterSpec("trusted_publishers", ("",), "'TOPIC=/node,/node' per input topic: with more publishers than listed, its messages are refused"),
        *vehicle_parameters("design model the controller is given (CommandSourceParameters.vehicle)"),
    ]
)


@dataclass(frozen=True)
class CommandSourceParameters:
    """What a command-source factory is given.

    Attributes
    ----------
    spec : str
        The ``module:callable`` it was named by.
    control_rate_hz : int
        Sensor and command rate [Hz]; the samples come every ``period_ns``.
    period_ns : int
        Sample period [ns].
    timing : PipelineTiming
        Lockstep (the simulator waits for each answer) or real time.
    reference : VelocityReference
        The scenario's world velocity reference [m/s] against time [s].
    vehicle : VehicleParams
        The design model (the scenario's ``model.vehicle``, Table 4.1 by default), not the simulated vehicle.
    options : mapping
        The scenario's ``command_source_options`` (read-only).
    """

    spec: str
    control_rate_hz: int
    period_ns: int
    timing: PipelineTiming
    reference: VelocityReference
    vehicle: VehicleParams
    options: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))


class CommandSourceError(ParameterError):
    """A command source that cannot be loaded or lacks the interface; the message names where it was given."""


def load_factory(spec: str, where: str) -> Callable[[CommandSourceParameters], Any]:
    """The callable named ``module:attribute`` (dotted attributes allowed), imported.

    Raises
    ------
    CommandSourceError
        Not of that form, the module does not import, or the attribute is missing or not callable.
    """
    if not isinstance(spec, str) or not _SPEC.match(spec):
        raise CommandSourceError(f"{where} = {spec!r}: expected 'package.module:callable'")
    module_name, _, attribute = spec.partition(":")
    try:
        target: Any = importlib.import_module(module_name)
    except Exception as exc:  # noqa: BLE001 - any import failure of a user's module is its error, one line
        raise CommandSourceError(f"{where} = {spec!r}: cannot import {module_name}: {type(exc).__name__}: {exc}") from None
    for part in attribute.split("."):
        target = getattr(target, part, None)
        if target is None:
            raise CommandSourceError(f"{where} = {spec!r}: {module_name} has no attribute {attribute!r}")
    if not callable(target):
        raise CommandSourceError(f"{where} = {spec!r}: {attribute} is not callable")
    return target


def source_files(spec: str, *, covered: Collection[str] = ()) -> tuple[tuple[str, Path], ...]:
    """The user's code behind the callable ``module:callable`` `spec`: (module name, source file) pairs, sorted.

    That is the named module; every source file of its top-level package (of the module alone
    when it is at top level), so that what the package reads by name (``importlib``) is
    covered too; and, transitively, every module those files import (``import`` and
    ``from ... import`` statements anywhere in them, relative ones included) whose source is a
    ``.py`` file outside the standard library and the installed ``site-packages`` /
    ``dist-packages`` (installed packages change with their version, not with an edit). The
    top-level packages in `covered` (hashed elsewhere) are left out. Modules are located, not
    run: a module is imported only when its parent package is needed to locate it (as
    :func:`importlib.util.find_spec` does); an import that cannot be located (an optional
    dependency that is absent) is skipped.
    """
    module = spec.partition(":")[0]
    named = _located(module)
    if named is None:
        raise CommandSourceError(f"command source {spec!r}: no Python source file for module {module}")
    top = module.partition(".")[0]
    pending = [(module, named)]
    package = _located(top) if top not in covered else None
    if package is not None and package.name == "__init__.py" and not _installed(package):
        pending += list(_package_files(top, package.parent))
    found: dict[str, Path] = {}
    while pending:
        name, path = pending.pop()
        if name in found:
            continue
        found[name] = path
        for imported in sorted(_imports(name, path)):
            if imported.partition(".")[0] in covered or imported in found:
                continue
            source = _located(imported)
            if source is not None and not _installed(source):
                pending.append((imported, source))
    return tuple(sorted(found.items()))


def _located(name: str) -> Path | None:
    """The ``.py`` source file of module `name`, or None (not found, built in, compiled, namespace package)."""
    loaded = sys.modules.get(name)
    spec = getattr(loaded, "__spec__", None)
    if spec is None:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError, AttributeError):  # a parent that is no package, or __main__ without a spec
            return None
    origin = getattr(spec, "origin", None)
    return Path(origin).resolve() if isinstance(origin, str) and origin.endswith(".py") else None


def _installed(path: Path) -> bool:
    """True for a file of the standard library or of an installed distribution."""
    if {"site-packages", "dist-packages"} & set(path.parts):
        return True
    roots = {sysconfig.get_paths()[key] for key in ("stdlib", "platstdlib")}
    return any(path.is_relative_to(Path(root).resolve()) for root in roots)


def _package_files(top: str, root: Path) -> Iterator[tuple[str, Path]]:
    """(module name, file) of every ``.py`` file under the package directory `root` of top-level package `top`."""
    for path in root.rglob("*.py"):
        if "__pycache__" in path.parts:
            continue
        parts = path.relative_to(root).with_suffix("").parts
        parts = parts[:-1] if parts[-1] == "__init__" else parts
        yield ".".join((top, *parts)), path.resolve()


def _imports(name: str, path: Path) -> set[str]:
    """Absolute names of every module the source file `path` of module `name` may import (parents included)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    try:
        tree = ast.parse(path.read_bytes(), filename=str(path))
    except (SyntaxError, ValueError):
        return set()  # not this function's to judge: the module imported when the scenario was loaded
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            bases = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            try:
                base = importlib.util.resolve_name("." * node.level + (node.module or ""), package) if node.level else node.module or ""
            except (ImportError, ValueError):
                continue
            bases = [base, *(f"{base}.{alias.name}" for alias in node.names if alias.name != "*")]  # `from pkg import submodule`
        else:
            continue
        for base in bases:
            parts = base.split(".")
            names.update(".".join(parts[: k + 1]) for k in range(len(parts)) if parts[0])
    return names


def parameters_from_values(values: Mapping[str, Any], where: str, *, noun: str = "parameter") -> CommandSourceParameters:
    """The factory's :class:`CommandSourceParameters` from the generic node's parameter values.

    Raises
    ------
    quad_sim.errors.ParameterError
        A value the table refuses, options that are not a YAML mapping, a bad reference or timing.
    """
    try:
        v = check_parameters(COMMAND_SOURCE_PARAMETERS, values, where, ignore=("use_sim_time",), noun=noun)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    if v["timing"] not in {t.value for t in PipelineTiming}:
        raise ParameterError(f"{where}: {noun} 'timing' = {v['timing']!r}: expected one of {[t.value for t in PipelineTiming]}")
    try:
        options, rows = yaml.safe_load(v["command_source_options"]), yaml.safe_load(v["reference"])
    except yaml.YAMLError as exc:
        raise ParameterError(f"{where}: {noun} 'command_source_options' or 'reference': not valid YAML: {exc}") from None
    if not isinstance(options, Mapping):
        raise ParameterError(f"{where}: {noun} 'command_source_options' = {options!r}: expected a mapping")
    return CommandSourceParameters(
        spec=v["command_source"],
        control_rate_hz=v["control_rate_hz"],
        period_ns=1_000_000_000 // v["control_rate_hz"],
        timing=PipelineTiming(v["timing"]),
        reference=VelocityReference.from_rows(rows, f"{where}: {noun} 'reference'"),
        vehicle=VehicleParams.from_mapping(group(v, "vehicle"), source=f"{where} vehicle.*"),
        options=MappingProxyType(dict(options)),
    )


def build_command_source(parameters: CommandSourceParameters, where: str) -> CommandSource:
    """Import the factory, call it and check what it returns (see the module docstring).

    Raises
    ------
    CommandSourceError
        The factory cannot be loaded, raises, or returns an object without the interface.
    """
    factory = load_factory(parameters.spec, where)
    try:
        source = factory(parameters)
    except Exception as exc:  # noqa: BLE001 - the user's factory refusing its parameters: one line naming it
        raise CommandSourceError(f"{where} = {parameters.spec!r}: the factory raised {type(exc).__name__}: {exc}") from None
    missing = [name for name in INTERFACE if not callable(getattr(source, name, None))]
    if missing or not isinstance(getattr(source, "reads_decisions", None), bool):
        lacks = missing + ([] if isinstance(getattr(source, "reads_decisions", None), bool) else ["reads_decisions (bool)"])
        raise CommandSourceError(f"{where} = {parameters.spec!r}: the factory returned {type(source).__name__}, which lacks {lacks}")
    return CommandSource(source, parameters.spec)


class CommandSource:
    """A user's controller behind the pipeline interface the harness and the generic node fly.

    Delegates every call to `source`, counts the samples answered and the switches
    (``ControlOutput.switched``) for the status, and exposes that status as
    ``controller.status()``, the shape :func:`quad_bringup.harness.fly` reports.
    """

    def __init__(self, source: Any, spec: str) -> None:
        self.source = source
        self.spec = spec
        self.samples = 0
        self.switches = 0
        self.controller = self  # the harness reports ``pipeline.controller.status()``

    @property
    def reads_decisions(self) -> bool:
        """The source's answers wait for (lockstep) or use the detector's decisions."""
        return bool(self.source.reads_decisions)

    @property
    def awaited_decision_ns(self) -> int | None:
        """The stamp of the decision the source waits for, if it says (for error messages)."""
        return getattr(self.source, "awaited_decision_ns", None)

    def _counted(self, answers):
        for answer in answers:
            forces, state = answer.output.forces, answer.output.state
            if len(forces) != 4 or len(state) != len(CONTROL_STATE_FIELDS):
                raise CommandSourceError(
                    f"command source {self.spec}: the answer to {answer.stamp_ns} ns has {len(forces)} rotor demands and a state of "
                    f"{len(state)} values; expected 4 and {len(CONTROL_STATE_FIELDS)} ({', '.join(CONTROL_STATE_FIELDS)})"
                )
            self.samples += 1
            self.switches += bool(answer.output.switched)
        return answers

    def add_sensor(self, stamp_ns: int, measured):
        """Hand the sample to the source; the answers it completes."""
        return self._counted(self.source.add_sensor(stamp_ns, measured))

    def add_decision(self, stamp_ns: int, faulty_motors: tuple[int, ...], residuals: tuple[float, ...] | None = None):
        """Hand the detector's decision to the source; the answers it completes."""
        return self._counted(self.source.add_decision(stamp_ns, faulty_motors, residuals))

    def detector_gone(self, reason: str):
        """Tell the source the detector has left the graph; the answers it completes."""
        return self._counted(self.source.detector_gone(reason))

    def status(self) -> dict[str, str]:
        """Status values (``/diagnostics`` and the report): the source, samples, switches, and the source's own ``status()``."""
        own = self.source.status() if callable(getattr(self.source, "status", None)) else {}
        return {
            "command_source": self.spec,
            "samples": str(self.samples),
            "switches": str(self.switches),
            **{str(k): str(v) for k, v in dict(own).items()},
        }


def controller_pipeline(values: Mapping[str, Any], where: str = "quad_control parameters"):
    """The controller a flight's ``quad_control`` parameters describe: the command source they name, else the thesis's.

    The one place a flight builds its controller from parameters (the harness; the nodes
    build theirs from the same values).
    """
    if values.get("command_source"):
        return build_command_source(parameters_from_values(values, where), where)
    from quad_control.configuration import build_controller_pipeline, controller_config_from_parameters

    return build_controller_pipeline(controller_config_from_parameters(values, where))
