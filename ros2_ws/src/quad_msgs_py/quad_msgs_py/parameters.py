"""Node parameters as data: name, type, default, range and meaning of each ROS parameter a node declares.

A node declares its parameters from its table (:func:`quad_msgs_py.runtime.declare_parameters`,
with descriptors and ranges), and the scenario loader checks a scenario's values
against the same tables before any process starts (:func:`check_parameters`), so a
value a node would refuse is refused at load, with the node's own range.

Types follow ROS 2 parameter types: ``bool``, ``int`` (int64), ``float`` (double,
an int is accepted and converted, as a YAML ``10`` for ``10.0``), ``str``, and
arrays of floats or of strings (a tuple default; an empty string array is declared
as ``("",)`` because ROS infers an array's type from its default).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import MISSING, Field, dataclass
from typing import Any

Value = bool | int | float | str | tuple[Any, ...]
# A checked table of values is a dict[str, Any]: its values differ in type by name, and each
# reader knows the type of the key it reads (the spec it declared).


def field_default(f: Field[Any]) -> Any:
    """The default of dataclass field `f` (a table built from a dataclass needs every field to have one)."""
    if f.default is MISSING:
        raise TypeError(f"dataclass field {f.name!r} has no default to declare as a parameter")
    return f.default


class ParameterValueError(ValueError):
    """A parameter value has the wrong type or lies outside its range; the message names the parameter."""


@dataclass(frozen=True)
class ParameterSpec:
    """One ROS parameter of a node.

    Attributes
    ----------
    name : str
        Parameter name (dotted for groups, e.g. ``vehicle.mass``).
    default : bool, int, float, str or tuple
        Default value; its type is the parameter's type (a tuple of floats or of strings is an array).
    description : str
        What it means, with units.
    low, high : float, optional
        Inclusive range of a number (also of every element of a float array); None for none.
    read_only : bool
        Fixed once the node has started (most are: the flight is configured once).
    """

    name: str
    default: Value
    description: str
    low: float | None = None
    high: float | None = None
    read_only: bool = True

    def __post_init__(self) -> None:
        if isinstance(self.default, list):
            raise TypeError(f"ParameterSpec {self.name}: give an array default as a tuple")
        self.check(self.default, "default")

    @property
    def kind(self) -> type:
        """``bool``, ``int``, ``float``, ``str`` or ``tuple``."""
        return type(self.default)

    def check(self, value: Any, where: str, *, noun: str = "parameter") -> Value:
        """`value` converted to this parameter's type, or :class:`ParameterValueError` naming `where` and the parameter.

        `noun` is what the message calls the name (a scenario file says "key").
        """
        kind = self.kind
        expected = self._expected()
        if kind is tuple:
            if not isinstance(value, (list, tuple)):
                raise ParameterValueError(f"{where}: {noun} '{self.name}' = {value!r}: expected {expected}")
            strings = isinstance(self.default, tuple) and bool(self.default) and isinstance(self.default[0], str)
            return tuple(self._scalar(v, str if strings else float, where, expected, noun, value) for v in value)
        return self._scalar(value, kind, where, expected, noun, value)

    def _expected(self) -> str:
        kind = self.kind
        if kind is tuple:
            element = "strings" if isinstance(self.default, tuple) and self.default and isinstance(self.default[0], str) else "numbers"
            return f"a list of {element}" + self._range_text()
        names = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
        return names[kind] + self._range_text()

    def _range_text(self) -> str:
        if self.low is None and self.high is None:
            return ""

        def text(x: float) -> str:
            return str(int(x)) if self.kind is int else f"{x:g}"

        low = "-inf" if self.low is None else text(self.low)
        high = "inf" if self.high is None else text(self.high)
        return f" in [{low}, {high}]"

    def _scalar(self, value: Any, kind: type, where: str, expected: str, noun: str, whole: Any) -> Value:
        def refuse(finite: bool = False) -> ParameterValueError:
            wanted = expected.replace("a number", "a finite number", 1).replace("of numbers", "of finite numbers", 1) if finite else expected
            return ParameterValueError(f"{where}: {noun} '{self.name}' = {whole!r}: expected {wanted}")

        if kind is bool:
            if not isinstance(value, bool):
                raise refuse()
            return value
        if kind is str:
            if not isinstance(value, str):
                raise refuse()
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise refuse()
        if kind is int and not isinstance(value, int):
            raise refuse()
        try:
            number = int(value) if kind is int else float(value)
        except OverflowError:  # an int beyond the double range
            raise refuse(finite=True) from None
        if kind is float and not math.isfinite(number):
            raise refuse(finite=True)
        if (self.low is not None and number < self.low) or (self.high is not None and number > self.high):
            raise refuse()
        return number


def parameter_table(specs: Iterable[ParameterSpec]) -> dict[str, ParameterSpec]:
    """The specs by name; a name given twice is a programming error."""
    table: dict[str, ParameterSpec] = {}
    for spec in specs:
        if spec.name in table:
            raise ValueError(f"parameter {spec.name!r} is declared twice")
        table[spec.name] = spec
    return table


def defaults(table: Mapping[str, ParameterSpec]) -> dict[str, Any]:
    """Every parameter of `table` at its default."""
    return {name: spec.default for name, spec in table.items()}


def check_parameters(
    table: Mapping[str, ParameterSpec],
    values: Mapping[str, Any],
    where: str,
    *,
    ignore: Sequence[str] = (),
    noun: str = "parameter",
) -> dict[str, Any]:
    """`values` checked against `table` and completed with the defaults.

    Parameters
    ----------
    table : mapping of str to ParameterSpec
        The node's parameters.
    values : mapping of str to object
        Values by parameter name.
    where : str
        Where the values come from (a node name, a scenario file), prefixing every error.
    ignore : sequence of str
        Names accepted without a spec (ROS's own, such as ``use_sim_time``).
    noun : str
        What messages call a name ("parameter"; a scenario file says "key").

    Raises
    ------
    ParameterValueError
        An unknown name, a wrong type or a value out of range.
    """
    unknown = sorted(set(values) - set(table) - set(ignore))
    if unknown:
        raise ParameterValueError(f"{where}: unknown {noun}(s) {unknown}")
    checked = defaults(table)
    for name, value in values.items():
        if name in table:
            checked[name] = table[name].check(value, where, noun=noun)
    return checked
