"""Every design `quad synth` knows: its build function, its load-time verifier, its seed section.

Entries name their functions as ``"module:function"`` strings, resolved on use,
so importing the registry (as the gain-file loader does) stays cheap. The
settings each design is built with live in ``designs.yaml`` next to the gains.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from quad_control.synthesis.design import Design, DesignKind
from quad_control.synthesis.models import ModeSet, closed_loop_matrix

STABILITY_MARGIN = 1e-6  # [1/s]; closed-loop eigenvalues must have Re < -margin


@dataclass(frozen=True)
class DesignEntry:
    """How to build and check one design.

    Attributes
    ----------
    name : str
        Design (and gain file) name.
    build : str
        ``"module:function"``; ``function(params, spec) -> Design``.
    verify : str or None
        ``"module:function"``; ``function(design, modeset)`` raising ValueError;
        None uses :func:`verify_modes_stable`.
    """

    name: str
    build: str
    verify: str | None = None


def _resolve(ref: str) -> Callable:
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


DESIGNS: dict[str, DesignEntry] = {}


def register(entry: DesignEntry) -> None:
    """Add a design to :data:`DESIGNS` (names are unique)."""
    if entry.name in DESIGNS:
        raise ValueError(f"design {entry.name!r} registered twice")
    DESIGNS[entry.name] = entry


def builder(name: str) -> Callable[..., Design]:
    """The build function of design `name`."""
    if name not in DESIGNS:
        raise KeyError(f"unknown design {name!r}; known: {sorted(DESIGNS)}")
    return _resolve(DESIGNS[name].build)


def verify_modes_stable(design: Design, modeset: ModeSet) -> None:
    """Default check: each mode's controller stabilises that mode's model (continuous and, if stored, discrete).

    Output-feedback and PI designs close the loop of seed (6.24) (negative
    feedback of the measured outputs); state feedback closes ``A + B K``.
    """
    for mode, plant in zip(modeset.modes, modeset.models):
        controller = design.controllers[mode]
        if design.kind in (DesignKind.STATE_FEEDBACK, DesignKind.SWITCHED_STATE_FEEDBACK):
            if controller.order or controller.d.shape != (plant.b.shape[1], plant.a.shape[0]):
                raise ValueError(f"controllers.{mode}: a state-feedback gain must be {plant.b.shape[1]}x{plant.a.shape[0]} with no states")
            closed = plant.a + plant.b @ controller.d
        else:
            if controller.d.shape != (plant.b.shape[1], plant.c.shape[0]):
                raise ValueError(f"controllers.{mode}: controller maps {controller.d.shape[1]} inputs to {controller.d.shape[0]} outputs; the plant needs {plant.c.shape[0]} -> {plant.b.shape[1]}")
            closed = closed_loop_matrix(plant, controller)
        worst = float(np.linalg.eigvals(closed).real.max())
        if not worst < -STABILITY_MARGIN:
            raise ValueError(f"controllers.{mode}: closed loop not stable (max Re(eig) = {worst:.4g} 1/s)")
    for mode, controller in design.discrete_controllers.items():
        _verify_discrete(mode, modeset[mode], controller, design.kind)


def _verify_discrete(mode: str, plant, controller, kind: DesignKind) -> None:
    from scipy.signal import cont2discrete

    if controller.dt is None:
        raise ValueError(f"discrete_controllers.{mode}: discrete controller without a sample time")
    ad, bd, cd, _, _ = cont2discrete((plant.a, plant.b, plant.c, plant.d), controller.dt, method="zoh")
    discrete_plant = type(plant)(ad, bd, cd, plant.d, plant.states, plant.inputs, plant.outputs, plant.trim)
    if kind in (DesignKind.STATE_FEEDBACK, DesignKind.SWITCHED_STATE_FEEDBACK):
        closed = ad + bd @ controller.d
    else:
        closed = closed_loop_matrix(discrete_plant, controller)
    radius = float(np.abs(np.linalg.eigvals(closed)).max())
    if not radius < 1.0:
        raise ValueError(f"discrete_controllers.{mode}: discrete closed loop at dt = {controller.dt} s not stable (spectral radius {radius:.6f})")


def verifier_for(design: Design) -> Callable[[Design, ModeSet], None]:
    """The load-time check of `design`: its registered verifier, or the per-mode stability check.

    Switched state feedback has no per-mode default (its modes need not be
    stable alone; the min-switching certificate is what counts): such a design
    must be registered with its own verifier.
    """
    entry = DESIGNS.get(design.name)
    if entry is not None and entry.verify is not None:
        return _resolve(entry.verify)
    if design.kind is DesignKind.SWITCHED_STATE_FEEDBACK:
        raise ValueError(f"design '{design.name}' (switched state feedback) has no registered certificate verifier")
    return verify_modes_stable


def load_specs(path) -> dict[str, Mapping]:
    """``designs.yaml``: ``{design name: spec mapping}`` in file order; every name must be registered."""
    import yaml

    with open(path) as handle:
        doc = yaml.safe_load(handle)
    if not isinstance(doc, Mapping) or not isinstance(doc.get("designs"), Mapping):
        raise ValueError(f"{path}: expected a top-level 'designs' mapping of design name -> settings")
    unknown = sorted(set(doc["designs"]) - set(DESIGNS))
    if unknown:
        raise ValueError(f"{path}: unknown design(s) {unknown}; registered: {sorted(DESIGNS)}")
    return {name: dict(spec or {}) for name, spec in doc["designs"].items()}


register(DesignEntry("ch6_outer_pi", "quad_control.synthesis.pipelines:ch6_outer_pi"))
for _name in ("ch5_glover_doyle", "ch5_lmi_full_order", "ch5_structured"):
    register(DesignEntry(_name, f"quad_control.synthesis.pipelines:{_name}"))
for _name in ("ch6_iloc_inner", "ch6_ilom_inner"):
    register(DesignEntry(_name, f"quad_control.synthesis.pipelines:{_name}", "quad_control.synthesis.dwell_time:verify_switched_design"))


def _register_chapter7() -> None:
    # Build through the pipelines (designs.yaml's "design" section); verify with the
    # chapter-7 certificate checks (min-switching modes need not be stable alone).
    entries = {
        "ch7_switched_hinf_min": "quad_control.synthesis.switched_hinf:verify_switched_hinf",
        "ch7_switched_hinf_relaxed": "quad_control.synthesis.switched_hinf:verify_switched_hinf",
        "ch7_switched_h2_min": "quad_control.synthesis.switched_h2:verify_switched_h2",
        "ch7_switched_h2_relaxed": "quad_control.synthesis.switched_h2:verify_switched_h2",
        "ch7_robust_h2_constant": "quad_control.synthesis.switched_h2:verify_robust_h2_constant",
        "ch7_switched_hinf_output_feedback": "quad_control.synthesis.output_feedback_ch7:verify_switched_hinf_output_feedback",
    }
    for name, verify in entries.items():
        register(DesignEntry(name, f"quad_control.synthesis.pipelines:{name}", verify))


_register_chapter7()
