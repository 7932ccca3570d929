"""Campaign specs and their deterministic expansion into flights.

A spec is a base scenario plus axes; the flights are the product of the axes, each a
complete scenario mapping (:mod:`quad_bringup.scenario` schema). Schema::

    name: fault_space              # [a-z0-9][a-z0-9_-]{0,47}; flight i is named <name>-<i>
    description: free text
    base: default                  # a scenario file (relative to this spec) or a shipped scenario name
    set: {duration_s: 20.0}        # keys set on the base before the axes (dotted keys, see below)
    kpi: {band_m_s: 0.1, hold_s: 1.0}   # recovery band [m/s] and hold [s] (quad report's defaults)
    axes:                          # product of the axes, the first varying slowest
      - name: motor                # [a-z][a-z0-9_]*: the table's column axis.<name>
        key: faults[0].motor       # or keys: [k1, k2], every key set to the same value
        values: [1, 2, 3, 4]       # a grid, or exactly one of:
        # range: {start: 0.5, stop: 2.0, step: 0.5}       stop excluded, like Python's range
        # linspace: {start: 0.1, stop: 1.0, num: 10}      stop included
        # random: {distribution: uniform, low: 0.1, high: 1.0, seed: 7, count: 20}
      - name: scheme               # points: several keys move together (a zip), one label each
        points:
          - {label: ch6, set: {controller: switched, inner_design: ch6_ilom_inner}, vars: {kind: ilom}}
          - {label: ch7, set: {controller: min_switching, inner_design: ch7_switched_hinf_min, detector: null}}
      - name: seeds                # zip: equally long lists, point i sets every key to its i-th value
        zip: {seed: [1, 2, 3], faults.0.random.seed: [11, 12, 13]}
        labels: [a, b, c]          # optional (default: the first key's values)

Keys are dotted paths into the scenario mapping, ``name(.name|[index])*`` (``.index`` also,
for YAML flow mappings, where ``[`` is special)
(``faults[0].random.min_dwell``, ``vehicle.mass``, ``detector.decision_delay_s``): missing
mapping keys are created, list indices must exist, and ``null`` removes a key. A value
``{template: "ch6_{family[kind]}_inner{motor[suffix]}"}`` is a Python format string
evaluated once every axis has its point: ``{axis}`` is that axis's label, ``{axis[var]}``
one of its point's ``vars``; ``as: int`` (or ``float``) converts the formatted string
(``{template: "{motor[opposite]}", as: int}`` is a motor number). Within a flight the axes are applied in the listed order
(a later axis overrides an earlier one on the same key), then the templates.

Random draws use ``numpy.random.default_rng(seed)``, ``count`` values at once:
``uniform`` and ``loguniform`` (``low``, ``high``), ``normal`` (``mean``, ``std``),
``integers`` (``low``, ``high``, high excluded), ``choice`` (``values``). Range and
linspace values are rounded to 12 significant digits (0.1 + 2 * 0.1 is 0.3). So the
expansion is a pure function of the spec and the base file: the same spec gives the
same flights, in the same order.
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from quad_bringup.kpi import DEFAULT_BAND_M_S, DEFAULT_HOLD_S

_NAME = re.compile(r"^[a-z0-9][a-z0-9_-]{0,47}$")
_AXIS_NAME = re.compile(r"^[a-z][a-z0-9_]{0,47}$")
_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*|\[\d+\]|\.\d+)*$")
_PATH_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]|\.(\d+)")
_KEYS = {"name", "description", "base", "set", "kpi", "axes"}
_FORMS = ("values", "range", "linspace", "random", "points", "zip")
_DISTRIBUTIONS = {
    "uniform": ("low", "high"),
    "loguniform": ("low", "high"),
    "normal": ("mean", "std"),
    "integers": ("low", "high"),
    "choice": ("values",),
}
#: Largest expansion accepted (a typo in a grid should fail, not fill the disk).
MAX_FLIGHTS = 1_000_000

Scalar = str | int | float | bool


class CampaignError(ValueError):
    """A campaign spec, or one of its flights, is invalid; the message names the file, the axis and the value."""


@dataclass(frozen=True)
class AxisPoint:
    """One point of an axis.

    Attributes
    ----------
    label : str, int, float or bool
        Its value in the table's ``axis.<name>`` column.
    assignments : tuple of (str, object)
        (dotted key, value) set on the scenario.
    vars : mapping of str to object
        Values the templates may read as ``{axis[var]}``.
    """

    label: Scalar
    assignments: tuple[tuple[str, Any], ...]
    vars: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Axis:
    """A named list of points (grid values, draws or zipped assignments)."""

    name: str
    points: tuple[AxisPoint, ...]


@dataclass(frozen=True)
class KpiOptions:
    """How recovery is judged: velocity-error band [m/s] held for `hold_s` [s] (:func:`quad_bringup.kpi.flight_kpis`)."""

    band_m_s: float = DEFAULT_BAND_M_S
    hold_s: float = DEFAULT_HOLD_S


@dataclass(frozen=True)
class CampaignSpec:
    """A validated campaign spec.

    Attributes
    ----------
    name, description : str
    source : str
        The spec file.
    base_source : str
        The base scenario file.
    base : mapping
        The base scenario with the spec's ``set`` applied (templates not yet evaluated).
    base_dir : pathlib.Path
        Directory of the base scenario (anchors its relative ``gains_dir``).
    axes : tuple of Axis
    kpi : KpiOptions
    """

    name: str
    description: str
    source: str
    base_source: str
    base: Mapping[str, Any]
    base_dir: Path
    axes: tuple[Axis, ...]
    kpi: KpiOptions

    @property
    def size(self) -> int:
        """Number of flights."""
        return math.prod(len(a.points) for a in self.axes)


@dataclass(frozen=True)
class PlannedFlight:
    """One flight of a campaign, before it is validated or flown.

    Attributes
    ----------
    index : int
        Position in the expansion (the table's row order).
    name : str
        ``<campaign>-<index>``, the scenario's name.
    labels : tuple of (str, label)
        (axis name, point label) for every axis.
    params : tuple of (str, object)
        (dotted key, value) every axis set, after templates, in axis order.
    scenario : mapping
        The complete scenario mapping.
    """

    index: int
    name: str
    labels: tuple[tuple[str, Scalar], ...]
    params: tuple[tuple[str, Any], ...]
    scenario: Mapping[str, Any]

    def describe(self) -> str:
        """``flight 12 (motor=1, scheme=ch6)``."""
        return f"flight {self.index} (" + ", ".join(f"{a}={v}" for a, v in self.labels) + ")"


# -- dotted paths -------------------------------------------------------------------------


def parse_path(path: Any) -> tuple[str | int, ...]:
    """``"faults[0].random.seed"`` (or ``"faults.0.random.seed"``) -> ``("faults", 0, "random", "seed")``.

    Raises
    ------
    CampaignError
        Not of the form ``name(.name|[index]|.index)*``.
    """
    if not isinstance(path, str) or not _PATH.match(path):
        raise CampaignError(f"key {path!r}: expected a dotted key such as faults[0].motor")
    return tuple(name if name else int(index or dotted) for name, index, dotted in _PATH_PART.findall(path))


def canonical_path(path: str) -> str:
    """The one spelling of a key: ``faults.0.motor`` -> ``faults[0].motor``."""
    return "".join(f"[{p}]" if isinstance(p, int) else (f".{p}" if i else p) for i, p in enumerate(parse_path(path)))


def set_path(data: dict, path: str, value: Any) -> None:
    """Set `path` in `data` to a copy of `value` (None removes the key); creates missing mapping keys.

    Raises
    ------
    CampaignError
        A list index out of range, or a step through something that is not a mapping or list.
    """
    parts = parse_path(path)
    node: Any = data
    for depth, part in enumerate(parts[:-1]):
        nxt = parts[depth + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                raise CampaignError(f"key {path!r}: no entry [{part}] (the list has {len(node) if isinstance(node, list) else 0})")
        elif not isinstance(node, dict):
            raise CampaignError(f"key {path!r}: {part!r} is not inside a mapping")
        elif node.get(part) is None:
            if isinstance(nxt, int):
                raise CampaignError(f"key {path!r}: no list {part!r} to index")
            node[part] = {}
        node = node[part]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise CampaignError(f"key {path!r}: no entry [{last}] (the list has {len(node) if isinstance(node, list) else 0})")
        if value is None:
            raise CampaignError(f"key {path!r}: null cannot remove a list entry")
        node[last] = copy.deepcopy(value)
    elif not isinstance(node, dict):
        raise CampaignError(f"key {path!r}: {last!r} is not inside a mapping")
    elif value is None:
        node.pop(last, None)
    else:
        node[last] = copy.deepcopy(value)


# -- templates --------------------------------------------------------------------------


class _Label:
    """What ``{axis}`` and ``{axis[var]}`` see in a template."""

    def __init__(self, point: AxisPoint) -> None:
        self._point = point

    def __format__(self, spec: str) -> str:
        return format(self._point.label, spec)

    def __getitem__(self, var: str) -> Any:
        return self._point.vars[var]


#: What a template's ``as:`` may convert its formatted string to (a motor number must be an int).
_TEMPLATE_TYPES = {"str": str, "int": int, "float": float}


def _is_template(value: Any) -> bool:
    return isinstance(value, Mapping) and "template" in value and set(value) <= {"template", "as"}


def _evaluate(value: Any, namespace: Mapping[str, _Label], where: str) -> Any:
    """`value` with every ``{template: ...}`` formatted from `namespace`."""
    if _is_template(value):
        template = value["template"]
        if not isinstance(template, str):
            raise CampaignError(f"{where}: template {template!r}: expected a string")
        kind = value.get("as", "str")
        if kind not in _TEMPLATE_TYPES:
            raise CampaignError(f"{where}: template {template!r}: as {kind!r}: expected one of {sorted(_TEMPLATE_TYPES)}")
        try:
            text = template.format(**namespace)
        except (KeyError, IndexError, ValueError, AttributeError) as exc:
            raise CampaignError(f"{where}: template {template!r}: {type(exc).__name__} {exc}; axes are {sorted(namespace)}") from None
        try:
            return _TEMPLATE_TYPES[kind](text)
        except ValueError:
            raise CampaignError(f"{where}: template {template!r} gives {text!r}: not an {kind}") from None
    if isinstance(value, dict):
        return {k: _evaluate(v, namespace, where) for k, v in value.items()}
    if isinstance(value, list):
        return [_evaluate(v, namespace, where) for v in value]
    return value


# -- loading ------------------------------------------------------------------------------


def _plain(value: Any, where: str) -> Any:
    """`value` if it is plain YAML data with finite numbers (what a scenario file can hold)."""
    if isinstance(value, bool) or value is None or isinstance(value, (str, int)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise CampaignError(f"{where}: {value!r}: expected a finite number")
        return value
    if isinstance(value, list):
        return [_plain(v, where) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _plain(v, where) for k, v in value.items()}
    raise CampaignError(f"{where}: {value!r}: expected plain data (numbers, strings, lists, mappings)")


def _number(spec: Mapping[str, Any], key: str, where: str, *, integer: bool = False) -> float | int:
    value = spec.get(key)
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds) or not math.isfinite(value):
        raise CampaignError(f"{where}: '{key}' = {value!r}: expected {'an integer' if integer else 'a finite number'}")
    return value


def _only(spec: Any, keys: set[str], where: str) -> Mapping[str, Any]:
    if not isinstance(spec, Mapping):
        raise CampaignError(f"{where}: expected a mapping, got {spec!r}")
    unknown = sorted(set(spec) - keys)
    if unknown:
        raise CampaignError(f"{where}: unknown key(s) {unknown}; expected some of {sorted(keys)}")
    return spec


def _round(value: float) -> float:
    return float(f"{value:.12g}")


def _grid(form: str, spec: Any, where: str) -> list:
    """The values of a ``values``, ``range``, ``linspace`` or ``random`` axis."""
    if form == "values":
        if not isinstance(spec, list) or not spec:
            raise CampaignError(f"{where}: 'values' = {spec!r}: expected a non-empty list")
        return spec
    if form == "range":
        _only(spec, {"start", "stop", "step"}, f"{where}.range")
        start, stop, step = (_number(spec, k, f"{where}.range") for k in ("start", "stop", "step"))
        if step <= 0 or stop <= start:
            raise CampaignError(f"{where}.range: expected start < stop and step > 0, got {start}, {stop}, {step}")
        count = math.ceil((stop - start) / step - 1e-9)
        integral = all(isinstance(v, int) for v in (start, step))
        return [start + i * step if integral else _round(start + i * step) for i in range(count)]
    if form == "linspace":
        _only(spec, {"start", "stop", "num"}, f"{where}.linspace")
        start, stop = _number(spec, "start", f"{where}.linspace"), _number(spec, "stop", f"{where}.linspace")
        num = _number(spec, "num", f"{where}.linspace", integer=True)
        if num < 1:
            raise CampaignError(f"{where}.linspace: 'num' = {num}: expected >= 1")
        return [_round(float(v)) for v in np.linspace(start, stop, num)]
    distribution = spec.get("distribution") if isinstance(spec, Mapping) else None
    if distribution not in _DISTRIBUTIONS:
        raise CampaignError(f"{where}.random: 'distribution' = {distribution!r}: expected one of {sorted(_DISTRIBUTIONS)}")
    params = _DISTRIBUTIONS[distribution]
    _only(spec, {"distribution", "seed", "count", *params}, f"{where}.random")
    seed = _number(spec, "seed", f"{where}.random", integer=True)
    count = _number(spec, "count", f"{where}.random", integer=True)
    if seed < 0 or count < 1:
        raise CampaignError(f"{where}.random: expected seed >= 0 and count >= 1, got {seed}, {count}")
    rng = np.random.default_rng(seed)
    if distribution == "choice":
        choices = spec.get("values")
        if not isinstance(choices, list) or not choices:
            raise CampaignError(f"{where}.random: 'values' = {choices!r}: expected a non-empty list")
        return [copy.deepcopy(choices[int(i)]) for i in rng.integers(0, len(choices), count)]
    if distribution == "integers":
        low, high = (_number(spec, k, f"{where}.random", integer=True) for k in ("low", "high"))
        if high <= low:
            raise CampaignError(f"{where}.random: expected low < high, got {low}, {high}")
        return [int(v) for v in rng.integers(low, high, count)]
    a, b = (float(_number(spec, k, f"{where}.random")) for k in params)
    if distribution == "normal":
        if b < 0:
            raise CampaignError(f"{where}.random: 'std' = {b}: expected >= 0")
        return [float(v) for v in rng.normal(a, b, count)]
    if not a < b or (distribution == "loguniform" and a <= 0):
        raise CampaignError(f"{where}.random: expected {'0 < ' if distribution == 'loguniform' else ''}low < high, got {a}, {b}")
    if distribution == "loguniform":
        return [float(v) for v in np.exp(rng.uniform(math.log(a), math.log(b), count))]
    return [float(v) for v in rng.uniform(a, b, count)]


def _label(value: Any, where: str) -> Scalar:
    if isinstance(value, (str, int, float, bool)):
        return value
    raise CampaignError(f"{where}: label {value!r}: expected a string or a number (give 'labels' or use points with a 'label')")


def _keys_of(spec: Mapping[str, Any], where: str) -> list[str]:
    if ("key" in spec) == ("keys" in spec):
        raise CampaignError(f"{where}: expected exactly one of 'key' or 'keys'")
    keys = [spec["key"]] if "key" in spec else spec["keys"]
    if not isinstance(keys, list) or not keys:
        raise CampaignError(f"{where}: 'keys' = {keys!r}: expected a non-empty list of dotted keys")
    try:
        return [canonical_path(key) for key in keys]
    except CampaignError as exc:
        raise CampaignError(f"{where}: {exc}") from None


def _assignments(mapping: Any, where: str) -> tuple[tuple[str, Any], ...]:
    if not isinstance(mapping, Mapping) or not mapping:
        raise CampaignError(f"{where}: expected a mapping of dotted keys to values, got {mapping!r}")
    try:
        return tuple((canonical_path(k), _plain(v, f"{where}.{k}")) for k, v in mapping.items())
    except CampaignError as exc:
        raise CampaignError(f"{where}: {exc}") from None


def _axis(spec: Any, index: int, source: str) -> Axis:
    where = f"{source}: axes[{index}]"
    if not isinstance(spec, Mapping):
        raise CampaignError(f"{where}: expected a mapping, got {spec!r}")
    forms = [f for f in _FORMS if f in spec]
    if len(forms) != 1:
        raise CampaignError(f"{where}: expected exactly one of {list(_FORMS)}, got {forms or 'none'}")
    form = forms[0]
    name = spec.get("name", spec.get("key") if form not in ("points", "zip") else None)
    if isinstance(name, str) and form not in ("points", "zip") and "name" not in spec:
        name = re.sub(r"[^a-z0-9_]+", "_", name.lower()).strip("_")
    if not isinstance(name, str) or not _AXIS_NAME.match(name):
        raise CampaignError(f"{where}: 'name' = {name!r}: expected [a-z][a-z0-9_]* (<= 48 characters)")
    where = f"{source}: axis '{name}'"
    if form == "points":
        _only(spec, {"name", "points"}, where)
        if not isinstance(spec["points"], list) or not spec["points"]:
            raise CampaignError(f"{where}: 'points' = {spec['points']!r}: expected a non-empty list")
        points = []
        for i, point in enumerate(spec["points"]):
            here = f"{where}: points[{i}]"
            _only(point, {"label", "set", "vars"}, here)
            if "label" not in point:
                raise CampaignError(f"{here}: missing 'label'")
            variables = point.get("vars") or {}
            if not isinstance(variables, Mapping):
                raise CampaignError(f"{here}: 'vars' = {variables!r}: expected a mapping")
            points.append(AxisPoint(_label(point["label"], here), _assignments(point.get("set"), f"{here}.set"), _plain(variables, f"{here}.vars")))
    elif form == "zip":
        _only(spec, {"name", "zip", "labels"}, where)
        columns = _assignments(spec["zip"], f"{where}.zip")
        lengths = {len(v) if isinstance(v, list) else -1 for _, v in columns}
        if len(lengths) != 1 or min(lengths) < 1:
            raise CampaignError(f"{where}: 'zip' needs non-empty lists of one length, got lengths {sorted(lengths)}")
        (count,) = lengths
        labels = spec.get("labels", columns[0][1])
        if not isinstance(labels, list) or len(labels) != count:
            raise CampaignError(f"{where}: 'labels' = {labels!r}: expected a list of {count} labels")
        points = [AxisPoint(_label(labels[i], f"{where}: labels[{i}]"), tuple((k, v[i]) for k, v in columns)) for i in range(count)]
    else:
        _only(spec, {"name", "key", "keys", form}, where)
        keys = _keys_of(spec, where)
        values = [_plain(v, f"{where}: {form}") for v in _grid(form, spec[form], where)]
        points = [AxisPoint(_label(v, where), tuple((k, v) for k in keys)) for v in values]
    labels = [p.label for p in points]
    duplicates = sorted({str(x) for x in labels if labels.count(x) > 1})
    if duplicates:
        raise CampaignError(f"{where}: repeated label(s) {duplicates}: every point of an axis must be told apart")
    return Axis(name, tuple(points))


def _resolve_base(base: Any, spec_dir: Path, source: str) -> Path:
    if not isinstance(base, str) or not base:
        raise CampaignError(f"{source}: 'base' = {base!r}: expected a scenario file or a shipped scenario name")
    from quad_bringup.run import resolve_scenario  # lazy: run pulls in the launcher

    path = Path(base)
    if path.suffix in (".yaml", ".yml") or "/" in base:
        path = path if path.is_absolute() else spec_dir / path
    else:
        path = resolve_scenario(base)
    if not path.is_file():
        raise CampaignError(f"{source}: 'base' = {base!r}: no scenario file {path}")
    return path


def _absolute_gains_dir(base: dict, base_dir: Path) -> None:
    """A relative ``gains_dir`` of the base anchored at its file (flights are validated away from it)."""
    gains_dir = base.get("gains_dir")
    if isinstance(gains_dir, str) and gains_dir and not Path(gains_dir).is_absolute():
        base["gains_dir"] = str((base_dir / gains_dir).resolve())


def spec_from_mapping(data: Any, source: str, spec_dir: Path) -> CampaignSpec:
    """Validate a spec given as a mapping; `source` prefixes every error, `spec_dir` anchors ``base``.

    Raises
    ------
    CampaignError
        Naming `source`, the key or axis and the offending value.
    """
    if not isinstance(data, Mapping):
        raise CampaignError(f"{source}: expected a mapping at the top level, got {type(data).__name__}")
    unknown = sorted(set(map(str, data)) - _KEYS)
    if unknown:
        raise CampaignError(f"{source}: unknown key(s) {unknown}; expected some of {sorted(_KEYS)}")
    name = data.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise CampaignError(f"{source}: 'name' = {name!r}: expected [a-z0-9][a-z0-9_-]* (<= 48 characters)")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise CampaignError(f"{source}: 'description' = {description!r}: expected text")
    base_path = _resolve_base(data.get("base"), spec_dir, source)
    try:
        base = yaml.safe_load(base_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise CampaignError(f"{source}: base scenario {base_path}: unreadable: {' '.join(str(exc).split())}") from None
    if not isinstance(base, Mapping):
        raise CampaignError(f"{source}: base scenario {base_path}: expected a mapping")
    base = _plain(base, f"{source}: base scenario {base_path}")
    _absolute_gains_dir(base, base_path.parent)
    for key, value in _assignments(data["set"], f"{source}: set") if data.get("set") else ():
        try:
            set_path(base, key, value)
        except CampaignError as exc:
            raise CampaignError(f"{source}: set: {exc}") from None
    kpi = _only(data.get("kpi") or {}, {"band_m_s", "hold_s"}, f"{source}: kpi")
    options = KpiOptions(
        band_m_s=float(_number(kpi, "band_m_s", f"{source}: kpi")) if "band_m_s" in kpi else DEFAULT_BAND_M_S,
        hold_s=float(_number(kpi, "hold_s", f"{source}: kpi")) if "hold_s" in kpi else DEFAULT_HOLD_S,
    )
    if not (options.band_m_s > 0 and options.hold_s >= 0):
        raise CampaignError(f"{source}: kpi: expected band_m_s > 0 and hold_s >= 0, got {options}")
    axes_data = data.get("axes") or []
    if not isinstance(axes_data, list):
        raise CampaignError(f"{source}: 'axes' = {axes_data!r}: expected a list of axes")
    axes = tuple(_axis(a, i, source) for i, a in enumerate(axes_data))
    names = [a.name for a in axes]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise CampaignError(f"{source}: axis name(s) {repeated} used twice")
    spec = CampaignSpec(name, description, source, str(base_path), base, base_path.parent, axes, options)
    if spec.size > MAX_FLIGHTS:
        raise CampaignError(f"{source}: {spec.size} flights: more than {MAX_FLIGHTS}")
    return spec


def load_spec(path: str | Path) -> CampaignSpec:
    """Read and validate a campaign spec file.

    Raises
    ------
    CampaignError
        Unreadable file, invalid YAML or spec (naming the file, the key or axis and the value).
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise CampaignError(f"{path}: cannot read campaign spec: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise CampaignError(f"{path}: not a valid YAML file: {' '.join(str(exc).split())}") from None
    return spec_from_mapping(data, str(path), path.parent)


def expand(spec: CampaignSpec) -> tuple[PlannedFlight, ...]:
    """Every flight of `spec`, in expansion order (the first axis varying slowest).

    Raises
    ------
    CampaignError
        An axis's key cannot be set on the scenario, or a template fails; naming the
        spec, the axis and the value. (Whether a flight's scenario is valid is checked
        later, by :func:`quad_bringup.scenario.scenario_from_mapping` on the workers.)
    """
    flights = []
    width = max(5, len(str(spec.size - 1)))
    for index, points in enumerate(itertools.product(*(a.points for a in spec.axes))):
        scenario = copy.deepcopy(dict(spec.base))
        params: list[tuple[str, Any]] = []
        for axis, point in zip(spec.axes, points):
            for key, value in point.assignments:
                try:
                    set_path(scenario, key, value)
                except CampaignError as exc:
                    raise CampaignError(f"{spec.source}: axis '{axis.name}' = {point.label!r}: {exc}") from None
                params.append((key, value))
        namespace = {a.name: _Label(p) for a, p in zip(spec.axes, points)}
        labels = tuple((a.name, p.label) for a, p in zip(spec.axes, points))
        where = f"{spec.source}: flight {index} (" + ", ".join(f"{a}={v}" for a, v in labels) + ")"
        scenario = _evaluate(scenario, namespace, where)
        params = [(k, _evaluate(v, namespace, where)) for k, v in params]
        name = f"{spec.name}-{index:0{width}d}"
        scenario["name"] = name
        scenario["description"] = f"{spec.name} " + ", ".join(f"{a}={v}" for a, v in labels) if labels else spec.name
        flights.append(PlannedFlight(index, name, labels, tuple(params), scenario))
    return tuple(flights)


def describe_axes(spec: CampaignSpec) -> Sequence[str]:
    """One line per axis: ``motor: 4 points (1, 2, 3, 4)``."""
    lines = []
    for axis in spec.axes:
        shown = ", ".join(str(p.label) for p in axis.points[:6]) + (", ..." if len(axis.points) > 6 else "")
        lines.append(f"{axis.name}: {len(axis.points)} point(s) ({shown})")
    return lines
