"""Chapter 5 designs: attitude + altitude mixed-sensitivity H-infinity, three ways (seed Table 5.3).

All designs share the plant (5.43)-(5.45), derived from the plant code by
:func:`quad_control.gains.models.attitude_altitude`, and the weights of
Table 5.2 (:data:`quad_control.synthesis.weights.TABLE_5_2`):

- ``ch5_glover_doyle``: full order, Riccati (SLICOT, python-control's backend);
- ``ch5_lmi_full_order``: full order, LMIs (cvxpy + Clarabel);
- ``ch5_structured``: fixed order 6 by the nonsmooth optimiser of
  :mod:`quad_control.synthesis.structured_hinf`, in the role of hinfstruct and HIFOO
  (seeded random starts only, as they use).

``min_decay`` [1/s] makes the three solve one problem: the full-order syntheses
run on the plant shifted left by it (their rank conditions fail on the
integrating plant, see :mod:`quad_control.synthesis.full_order`), the structured
synthesis imposes it on the closed-loop poles. Every reported norm is
``||[W1 S; W2 K S; W3 T]||_inf`` of the loop with the true plant, cross-checked
by :func:`quad_control.synthesis.hinf_norm.hinf_norm`. ``quad synth`` and
``bench/bench_synth.py`` time the designs for the open-source analog of Table 5.3
(times are not part of a :class:`~quad_control.gains.design.Design`, so gain
files stay reproducible).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.models import attitude_altitude
from quad_control.synthesis.full_order import glover_doyle, lmi_full_order
from quad_control.synthesis.structured_hinf import Parametrisation, StructuredOptions, synthesise
from quad_control.synthesis.weights import TABLE_5_2, TABLE_5_2_W2, MixedSensitivityWeights, loop_report, mixed_sensitivity_plant, weights_from_spec
from quad_sim.linearisation import LinearModel
from quad_sim.params import VehicleParams

#: Seed Table 5.3: order, closed-loop H-infinity norm, computing time [s] (MATLAB, 3.2 GHz i5-3470).
TABLE_5_3: dict[str, dict[str, float]] = {
    "hifoo": {"order": 6, "hinf_norm": 3.88, "computing_time_s": 420.0},
    "hinfstruct": {"order": 6, "hinf_norm": 1.936, "computing_time_s": 10.2},
    "lmi": {"order": 11, "hinf_norm": 2.23, "computing_time_s": 4.9},
    "glover_doyle": {"order": 20, "hinf_norm": 1.18, "computing_time_s": 1.6},
}

_COMMON = {"weights": TABLE_5_2, "w2": TABLE_5_2_W2, "min_decay": 1e-2}

#: Settings per design (the seed's Table 5.2 weights and order 6; ``backoff``: the
#: full-order controllers are built at (1 + backoff) gamma_opt).
DEFAULT_SPECS: dict[str, dict] = {
    "ch5_glover_doyle": {**_COMMON, "backoff": 0.01, "gamma_tol": 1e-6},
    "ch5_lmi_full_order": {**_COMMON, "backoff": 0.01, "coupling": 1.5},
    "ch5_structured": {
        **_COMMON,
        "order": 6,
        "structure": "full",
        "seed": 0,
        "random_starts": 4,
        "init_scale": 1.0,
        "stabilisation_iterations": 200,
        "bfgs_iterations": 100,
        "polish_iterations": 300,
        "sampling_iterations": 3,
        "sampling_points": 0,
        "sampling_radius": 1e-3,
    },
}


def _spec(name: str, spec: Mapping) -> dict:
    """`spec` over the defaults of `name` (shallow); unknown keys raise."""
    unknown = sorted(set(spec) - set(DEFAULT_SPECS[name]))
    if unknown:
        raise ValueError(f"{name} spec: unknown keys {unknown}; known: {sorted(DEFAULT_SPECS[name])}")
    return copy.deepcopy({**DEFAULT_SPECS[name], **spec})


def _plant_and_weights(params: VehicleParams, spec: Mapping) -> tuple[LinearModel, MixedSensitivityWeights]:
    model = attitude_altitude(params).models[0]
    table = spec["weights"]
    if sorted(table) != sorted(model.outputs):
        raise ValueError(f"weights: expected one entry per output {list(model.outputs)}, got {list(table)}")
    return model, weights_from_spec([table[o] for o in model.outputs], spec["w2"], len(model.inputs))


def _design(name: str, description: str, controller: StateSpace, achieved: dict, seed: dict, settings: dict, solver: dict) -> Design:
    return Design(
        name=name,
        kind=DesignKind.OUTPUT_FEEDBACK,
        description=description,
        model="attitude_altitude",
        model_args={},
        modes=("healthy",),
        controllers={"healthy": controller},
        achieved=achieved,
        seed_reference=seed,
        settings=settings,
        solver=solver,
    )


def design_ch5_glover_doyle(params: VehicleParams, spec: Mapping = DEFAULT_SPECS["ch5_glover_doyle"]) -> Design:
    """Full-order Glover-Doyle mixed-sensitivity controller (seed 5.3.4, Table 5.3 'Glover-Doyle')."""
    spec = _spec("ch5_glover_doyle", spec)
    model, weights = _plant_and_weights(params, spec)
    result = glover_doyle(model, weights, spec["min_decay"], spec["backoff"], spec["gamma_tol"])
    achieved = loop_report(model, weights, result.controller) | {"gamma_optimal_shifted": result.gamma_optimal, "gamma_design_shifted": result.gamma_design}
    description = "seed 5.3.4: full-order Glover-Doyle (Riccati) mixed-sensitivity H-infinity controller"
    return _design("ch5_glover_doyle", description, result.controller, achieved, dict(TABLE_5_3["glover_doyle"]), spec, result.solver)


def design_ch5_lmi_full_order(params: VehicleParams, spec: Mapping = DEFAULT_SPECS["ch5_lmi_full_order"]) -> Design:
    """Full-order LMI mixed-sensitivity controller (seed 5.3.3, Table 5.3 'LMI')."""
    spec = _spec("ch5_lmi_full_order", spec)
    model, weights = _plant_and_weights(params, spec)
    result = lmi_full_order(model, weights, spec["min_decay"], spec["backoff"], spec["coupling"])
    achieved = loop_report(model, weights, result.controller) | {"gamma_optimal_shifted": result.gamma_optimal, "gamma_design_shifted": result.gamma_design}
    description = "seed 5.3.3: full-order LMI mixed-sensitivity H-infinity controller (cvxpy + Clarabel)"
    return _design("ch5_lmi_full_order", description, result.controller, achieved, dict(TABLE_5_3["lmi"]), spec, result.solver)


def design_ch5_structured(params: VehicleParams, spec: Mapping = DEFAULT_SPECS["ch5_structured"]) -> Design:
    """Fixed-order structured controller (seed 5.3.1-5.3.2, Table 5.3 'hinfstruct' and 'hifoo')."""
    spec = _spec("ch5_structured", spec)
    model, weights = _plant_and_weights(params, spec)
    param = Parametrisation(int(spec["order"]), n_in=len(model.outputs), n_out=len(model.inputs), structure=spec["structure"])
    result = synthesise([mixed_sensitivity_plant(model, weights)], param, StructuredOptions.from_spec(spec))
    seed = dict(TABLE_5_3["hinfstruct"]) | {
        "hifoo_hinf_norm": TABLE_5_3["hifoo"]["hinf_norm"],
        "hifoo_computing_time_s": TABLE_5_3["hifoo"]["computing_time_s"],
    }
    description = "seed 5.3.1-5.3.2: fixed-order H-infinity controller by nonsmooth optimisation (role of hinfstruct / HIFOO)"
    return _design(
        "ch5_structured",
        description,
        result.controller,
        loop_report(model, weights, result.controller),
        seed,
        spec | {"parametrisation": param.as_dict()},
        result.record(),
    )


DESIGNS: dict[str, Callable[[VehicleParams, Mapping], Design]] = {
    "ch5_glover_doyle": design_ch5_glover_doyle,
    "ch5_lmi_full_order": design_ch5_lmi_full_order,
    "ch5_structured": design_ch5_structured,
}
