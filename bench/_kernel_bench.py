"""Shared by the compiled-vs-readable benchmarks (bench_harness, bench_controller, bench_detector).

- :func:`shipped_scenario`: a shipped scenario, optionally cut to a duration;
- :func:`kernels_off`: compiled kernels switched off for a block, so the cores built in it
  run their readable numpy / Python forms (each core reads its kernel module's ``ENABLED``
  when it is constructed).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import yaml

from quad_bringup import harness
from quad_bringup.scenario import scenario_from_mapping

SCENARIOS = Path(harness.__file__).resolve().parents[1] / "scenarios"


def shipped_scenario(name: str, duration: float | None = None) -> tuple[Any, float]:
    """(scenario, its duration [s]) of ``scenarios/<name>.yaml``, cut to `duration` s if given."""
    path = SCENARIOS / f"{name}.yaml"
    data = yaml.safe_load(path.read_text())
    if duration is not None:
        data["duration_s"] = duration
    return scenario_from_mapping(data, str(path), base_dir=path.parent), float(data.get("duration_s", 10.0))


@contextlib.contextmanager
def kernels_off(*modules: ModuleType) -> Iterator[None]:
    """Set ``ENABLED = False`` on each kernel module for the block; restore every value on exit."""
    saved = [m.ENABLED for m in modules]
    for m in modules:
        m.ENABLED = False
    try:
        yield
    finally:
        for m, value in zip(modules, saved):
            m.ENABLED = value
