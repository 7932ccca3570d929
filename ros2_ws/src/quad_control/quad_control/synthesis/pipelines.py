"""Build functions of ``designs.yaml``: each design, then its certificates and its discretisation.

A pipeline takes the vehicle parameters and the design's mapping from
``designs.yaml`` (sub-mappings ``design``, ``certificates``, ``discretisation``)
and returns the finished :class:`Design` that ``quad synth`` writes.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from quad_control.synthesis.design import Design
from quad_control.synthesis.discretisation import discretise_design
from quad_sim.params import VehicleParams


def _section(spec: Mapping[str, Any], key: str, design: str) -> Mapping[str, Any]:
    if key not in spec or not isinstance(spec[key], Mapping):
        raise ValueError(f"designs.yaml: design '{design}' needs a '{key}' mapping")
    return spec[key]


def ch6_outer_pi(params: VehicleParams, spec: Mapping[str, Any]) -> Design:
    """Outer velocity PI (6.3.3), discretised for the outer-loop rate."""
    from quad_control.synthesis.outer_pi import design_outer_pi

    design = design_outer_pi(params, _section(spec, "design", "ch6_outer_pi"))
    return discretise_design(design, params, _section(spec, "discretisation", "ch6_outer_pi"))
