"""Every design by name: its build function (offline) and the load-time check of its gain files (runtime).

Entries name their functions as ``"module:function"`` strings, resolved on use, so
importing the registry (as the gain-file loader does) imports neither a build function
nor a solver: :func:`builder` resolves the :mod:`quad_control.synthesis` function that
``quad synth`` runs; :func:`verifier_for` the check every load runs (solver-free: the
per-mode stability check here, the switching certificates of
:mod:`quad_control.gains.switching_certificates`, the outer PI's of
:mod:`quad_control.gains.outer_pi`, and the chapter-7 certificate checks, which still sit
beside their syntheses in :mod:`quad_control.synthesis`).
The settings each design is built with live in ``designs.yaml`` next to the gains
(:func:`load_specs`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.models import ModeSet, closed_loop_matrix
from quad_sim.linearisation import LinearModel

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


def _resolve(ref: str) -> Callable[..., Any]:
    module, _, attr = ref.partition(":")
    function: Callable[..., Any] = getattr(importlib.import_module(module), attr)
    if not callable(function):
        raise TypeError(f"design registry: {ref} is not a function")
    return function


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


def base_design(name: str) -> tuple[str, int | None]:
    """(registered design, motor) of a gain-file name: ``ch6_ilom_inner_m1`` -> ("ch6_ilom_inner", 1).

    A per-motor variant is ``<design>_m<k>`` (k = 1..4) of a registered design; any other
    name is returned as is with motor None.
    """
    head, sep, tail = name.rpartition("_m")
    if sep and tail in ("1", "2", "3", "4") and head in DESIGNS:
        return head, int(tail)
    return name, None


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
                raise ValueError(
                    f"controllers.{mode}: controller maps {controller.d.shape[1]} inputs to {controller.d.shape[0]} outputs; the plant needs "
                    f"{plant.c.shape[0]} -> {plant.b.shape[1]}"
                )
            closed = closed_loop_matrix(plant, controller)
        worst = float(np.linalg.eigvals(closed).real.max())
        if not worst < -STABILITY_MARGIN:
            raise ValueError(f"controllers.{mode}: closed loop not stable (max Re(eig) = {worst:.4g} 1/s)")
    for mode, controller in design.discrete_controllers.items():
        _verify_discrete(mode, modeset[mode], controller, design.kind)


def _verify_discrete(mode: str, plant: LinearModel, controller: StateSpace, kind: DesignKind) -> None:
    from quad_control.gains.discretisation import zoh_plant

    if controller.dt is None:
        raise ValueError(f"discrete_controllers.{mode}: discrete controller without a sample time")
    discrete_plant = zoh_plant(plant, controller.dt)
    if kind in (DesignKind.STATE_FEEDBACK, DesignKind.SWITCHED_STATE_FEEDBACK):
        closed = discrete_plant.a + discrete_plant.b @ controller.d
    else:
        closed = closed_loop_matrix(discrete_plant, controller)
    radius = float(np.abs(np.linalg.eigvals(closed)).max())
    if not radius < 1.0:
        raise ValueError(f"discrete_controllers.{mode}: discrete closed loop at dt = {controller.dt} s not stable (spectral radius {radius:.6f})")


def verifier_for(design: Design) -> Callable[[Design, ModeSet], None]:
    """The load-time check of `design`: its registered verifier, or the per-mode stability check.

    Switched state feedback has no per-mode default (its modes need not be
    stable alone; the min-switching certificate is what counts): such a design
    must be registered with its own verifier. A per-motor variant ``<design>_m<k>``
    is checked by its design's verifier (on its own motor's model).
    """
    entry = DESIGNS.get(base_design(design.name)[0])
    if entry is not None and entry.verify is not None:
        return _resolve(entry.verify)
    if design.kind is DesignKind.SWITCHED_STATE_FEEDBACK:
        raise ValueError(f"design '{design.name}' (switched state feedback) has no registered certificate verifier")
    return verify_modes_stable


def load_specs(path: str | Path) -> dict[str, dict[str, Any]]:
    """``designs.yaml``: ``{design name: spec mapping}`` in file order; every name must be registered.

    A spec's optional ``motors`` (e.g. ``[1, 2, 3, 4]``) asks for the design for a fault of
    each listed motor: ``<name>`` is built for ``design.faulty_motor``, which must be listed,
    and ``<name>_m<k>`` for each other k (see :func:`spec_motors`).
    """
    import yaml

    with open(path) as handle:
        doc = yaml.safe_load(handle)
    if not isinstance(doc, Mapping) or not isinstance(doc.get("designs"), Mapping):
        raise ValueError(f"{path}: expected a top-level 'designs' mapping of design name -> settings")
    unknown = sorted(set(doc["designs"]) - set(DESIGNS))
    if unknown:
        raise ValueError(f"{path}: unknown design(s) {unknown}; registered: {sorted(DESIGNS)}")
    specs = {name: dict(spec or {}) for name, spec in doc["designs"].items()}
    for name, spec in specs.items():
        try:
            spec_motors(spec)
        except ValueError as exc:
            raise ValueError(f"{path}: design '{name}': {exc}") from None
    return specs


def spec_motors(spec: Mapping[str, Any]) -> tuple[tuple[int, ...], int | None]:
    """(motors, the synthesised design's motor) of a ``designs.yaml`` spec; ((), None) for a design without ``motors``."""
    if "motors" not in spec:
        return (), None
    motors = spec["motors"]
    if not isinstance(motors, list) or not motors or any(isinstance(m, bool) or m not in (1, 2, 3, 4) for m in motors) or len(set(motors)) != len(motors):
        raise ValueError(f"key 'motors' = {motors!r}: expected a list of distinct motors among 1, 2, 3, 4")
    base = (spec.get("design") or {}).get("faulty_motor")
    if isinstance(base, bool) or not isinstance(base, int) or base not in motors:
        raise ValueError(f"key 'motors' = {motors!r} must include design.faulty_motor = {base!r}, the motor the design itself is built for")
    return tuple(motors), int(base)


register(DesignEntry("ch6_outer_pi", "quad_control.synthesis.pipelines:ch6_outer_pi", "quad_control.gains.outer_pi:verify_outer_pi"))
register(DesignEntry("ch7_outer_pi", "quad_control.synthesis.pipelines:ch7_outer_pi", "quad_control.gains.outer_pi:verify_outer_pi"))
for _name in ("ch5_glover_doyle", "ch5_lmi_full_order", "ch5_structured"):
    register(DesignEntry(_name, f"quad_control.synthesis.pipelines:{_name}"))
for _name in ("ch6_iloc_inner", "ch6_ilom_inner"):
    register(DesignEntry(_name, f"quad_control.synthesis.pipelines:{_name}", "quad_control.gains.switching_certificates:verify_switched_design"))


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
        "ch7_switched_hinf_output_feedback_poles": "quad_control.synthesis.output_feedback_ch7:verify_switched_hinf_output_feedback",
    }
    for name, verify in entries.items():
        register(DesignEntry(name, f"quad_control.synthesis.pipelines:{name}", verify))


_register_chapter7()
