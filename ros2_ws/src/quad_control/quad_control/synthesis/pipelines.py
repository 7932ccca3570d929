"""Build functions of ``designs.yaml``: each design, then its certificates and its discretisation.

A pipeline takes the vehicle parameters and the design's mapping from
``designs.yaml`` (sub-mappings ``design``, ``certificates``, ``discretisation``)
and returns the finished :class:`Design` that ``quad synth`` writes.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Mapping
from typing import Any

from quad_control.gains.design import Design
from quad_control.gains.discretisation import discretise_design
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


def ch7_outer_pi(params: VehicleParams, spec: Mapping[str, Any]) -> Design:
    """Outer velocity PI of chapter 7 (7.5: the chapter-6 procedure, 6.3.3, for the chapter-7 inner loops' bandwidth), discretised."""
    from quad_control.synthesis.outer_pi import design_outer_pi

    design = design_outer_pi(params, _section(spec, "design", "ch7_outer_pi"))
    design = dataclasses.replace(
        design,
        name="ch7_outer_pi",
        description="Outer translational-velocity PI loop of chapter 7 (7.5), bandwidth-separated from the chapter-7 inner loops (seed 6.3.3)",
    )
    return discretise_design(design, params, _section(spec, "discretisation", "ch7_outer_pi"))


def _direct(module: str, name: str, what: str):
    """A design whose build function needs nothing after it (no certificate step, no discretisation)."""

    def build(params: VehicleParams, spec: Mapping[str, Any]) -> Design:
        designs = importlib.import_module(f"quad_control.synthesis.{module}").DESIGNS
        return designs[name](params, _section(spec, "design", name))

    build.__doc__ = f"{what} '{name}'."
    return build


ch5_glover_doyle = _direct("ch5_designs", "ch5_glover_doyle", "Chapter 5 comparison design")
ch5_lmi_full_order = _direct("ch5_designs", "ch5_lmi_full_order", "Chapter 5 comparison design")
ch5_structured = _direct("ch5_designs", "ch5_structured", "Chapter 5 comparison design")
ch7_switched_hinf_min = _direct("ch7", "ch7_switched_hinf_min", "Chapter 7 design")
ch7_switched_hinf_relaxed = _direct("ch7", "ch7_switched_hinf_relaxed", "Chapter 7 design")
ch7_switched_h2_min = _direct("ch7", "ch7_switched_h2_min", "Chapter 7 design")
ch7_switched_h2_relaxed = _direct("ch7", "ch7_switched_h2_relaxed", "Chapter 7 design")
ch7_robust_h2_constant = _direct("ch7", "ch7_robust_h2_constant", "Chapter 7 design")
ch7_switched_hinf_output_feedback = _direct("ch7", "ch7_switched_hinf_output_feedback", "Chapter 7 design")


def ch7_switched_hinf_output_feedback_poles(params: VehicleParams, spec: Mapping[str, Any]) -> Design:
    """Chapter 7 design: Theorem 7.3.4 with every frozen closed-loop pole in a disk (``design.pole_radius``), beside the seed's problem."""
    from quad_control.synthesis.output_feedback_ch7 import design_ch7_switched_hinf_output_feedback

    settings = _section(spec, "design", "ch7_switched_hinf_output_feedback_poles")
    if settings.get("pole_radius") is None:
        raise ValueError("designs.yaml: design 'ch7_switched_hinf_output_feedback_poles' needs design.pole_radius [rad/s]")
    design = design_ch7_switched_hinf_output_feedback(params, settings)
    return dataclasses.replace(
        design,
        name="ch7_switched_hinf_output_feedback_poles",
        description=design.description + f", closed-loop poles in |s| < {float(settings['pole_radius']):g} rad/s",
    )


def _ch6_inner(name: str):
    def build(params: VehicleParams, spec: Mapping[str, Any]) -> Design:
        from quad_control.synthesis import ch6_inner
        from quad_control.synthesis.dwell_time import certify_switched_design

        design = ch6_inner.DESIGNS[name](params, _section(spec, "design", name))
        design = certify_switched_design(design, params, _section(spec, "certificates", name))
        return discretise_design(design, params, _section(spec, "discretisation", name))

    build.__doc__ = f"Chapter 6 switched inner loop '{name}': structured H-infinity per mode, dwell-time and ADT certificates, discretised."
    return build


ch6_iloc_inner = _ch6_inner("ch6_iloc_inner")
ch6_ilom_inner = _ch6_inner("ch6_ilom_inner")
