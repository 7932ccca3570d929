"""Chapter 6 inner-loop controllers: healthy and faulty mode, ILOC and ILOM (seed 6.3.1).

Each design is a two-mode :attr:`~quad_control.gains.design.DesignKind.SWITCHED_OUTPUT_FEEDBACK`
pair ``{"healthy": K1, "faulty": K2}``, each controller a structured H-infinity
mixed-sensitivity design (:mod:`quad_control.synthesis.structured_hinf`) for its
own plant with first-order weights chosen by the procedure of seed 5.2.1
(``M_S = M_T = 2``, small ``A_S``, ``A_T = 0.05``, ``omega_BT = 10 omega_BS``, constant W2):

- ``ch6_iloc_inner``: plants (6.5)/(6.6), y = [phi, theta, psi], loss of control of
  one motor (its controller output is fixed at zero in the faulty controller);
- ``ch6_ilom_inner``: plants (6.8)/(6.10), y = [phi, theta, r], loss of one motor
  (faulty plant linearised at the spinning equilibrium r_eq = -m g d / k_r).

Both controllers of a pair have the same order, so that the closed loops
``A_bar_{i,j}`` (6.24) of every plant i with every controller j have one state
dimension, as the dwell-time conditions (6.27)-(6.28) need. The order is as low
as the problem allows: ILOC needs no controller integrator (every output is an
integrated angle); order 2 matches orders 3-4 (order 1 is ~3 % worse on the
faulty mode, a static gain ~30 %). ILOM's faulty plant has no integrator at all
(phi and theta rotate at r_eq), so each of its three outputs needs a controller
integrator for ``|W1(0) S(0)| < 1``: order 3 (order 2 stays near 9). The seed used
orders 4 (ILOC) and 8 (ILOM).

The seed gives no weight values for chapter 6. Here ``omega_BS`` = 5 rad/s in the
healthy modes (ILOC's S peak then lands at the seed's 11 rad/s) and 3 (ILOC) or
2 (ILOM) rad/s in the faulty modes, which have less control authority; ``A_S`` as
Table 5.2; ``W2 = 0.1`` per N.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping

import numpy as np

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.models import ModeSet, closed_loop_matrix, iloc_rotational, ilom_rotational
from quad_control.synthesis.full_order import reduced_glover_doyle
from quad_control.synthesis.structured_hinf import Parametrisation, StructuredOptions, synthesise
from quad_control.synthesis.weights import loop_report, mixed_sensitivity_plant, weights_from_spec
from quad_sim.params import VehicleParams

MODES = ("healthy", "faulty")


def _channels(outputs: tuple[str, ...], omega_bs: float, a_s: float = 3e-4) -> dict[str, dict[str, float]]:
    """Seed 5.2.1 first-order weights, the same for every output channel."""
    entry = {"A_S": a_s, "A_T": 0.05, "M_S": 2.0, "M_T": 2.0, "omega_BS": omega_bs, "omega_BT": 10.0 * omega_bs}
    return {o: dict(entry) for o in outputs}


_OPTIMISER = {
    "initial": "reduced_glover_doyle",
    "seed": 0,
    "random_starts": 2,
    "init_scale": 1.0,
    "min_decay": 0.5,
    "stabilisation_iterations": 200,
    "bfgs_iterations": 100,
    "polish_iterations": 300,
    "sampling_iterations": 3,
    "sampling_points": 0,
    "sampling_radius": 1e-3,
}

#: Settings per design; ``modes`` holds the weights of each mode's synthesis and
#: ``robust_to``, the other modes whose plants that controller must also handle
#: (multi-model: the worst plant's norm is minimised, so every cross loop
#: A_bar_{i,j} it lists is stable; the seed designs each mode alone, the default),
#: ``min_decay`` [1/s] the slowest admissible closed-loop pole (and the plant shift
#: of the Glover-Doyle controller whose reduction is the first start, ``initial``;
#: ``"none"`` uses random starts only).
DEFAULT_SPECS: dict[str, dict] = {
    "ch6_iloc_inner": {
        "faulty_motor": 3,
        "order": 2,
        "structure": "full",
        "modes": {
            "healthy": {"weights": _channels(("phi", "theta", "psi"), 5.0), "w2": 0.1, "robust_to": []},
            "faulty": {"weights": _channels(("phi", "theta", "psi"), 3.0), "w2": 0.1, "robust_to": []},
        },
        **_OPTIMISER,
    },
    "ch6_ilom_inner": {
        "faulty_motor": 3,
        "order": 3,
        "structure": "full",
        "modes": {
            "healthy": {"weights": _channels(("phi", "theta", "r"), 5.0), "w2": 0.1, "robust_to": []},
            "faulty": {"weights": _channels(("phi", "theta", "r"), 2.0), "w2": 0.1, "robust_to": []},
        },
        **_OPTIMISER,
    },
}

#: Seed 6.3.1: controller orders and the sensitivity peaks of Fig. 6.5 (ILOC).
SEED_REFERENCE: dict[str, dict[str, float]] = {
    "ch6_iloc_inner": {
        "order": 4,
        "healthy/s_peak_db": 2.96,
        "healthy/s_peak_frequency_rad_s": 11.0,
        "faulty/s_peak_db": 3.76,
        "faulty/s_peak_frequency_rad_s": 6.7,
    },
    "ch6_ilom_inner": {"order": 8},
}


def _spec(name: str, spec: Mapping) -> dict:
    """`spec` over the defaults of `name` (shallow), validated."""
    unknown = sorted(set(spec) - set(DEFAULT_SPECS[name]))
    if unknown:
        raise ValueError(f"{name} spec: unknown keys {unknown}; known: {sorted(DEFAULT_SPECS[name])}")
    spec = copy.deepcopy({**DEFAULT_SPECS[name], **spec})
    if spec["initial"] not in ("none", "reduced_glover_doyle"):
        raise ValueError(f"{name} spec: initial = {spec['initial']!r}, expected 'none' or 'reduced_glover_doyle'")
    if sorted(spec["modes"]) != sorted(MODES):
        raise ValueError(f"{name} spec: 'modes' must have exactly the keys {list(MODES)}, got {list(spec['modes'])}")
    for mode, entry in spec["modes"].items():
        if sorted(entry) != ["robust_to", "w2", "weights"]:
            raise ValueError(f"{name} spec: modes.{mode} must have the keys 'weights', 'w2', 'robust_to', got {sorted(entry)}")
        bad = [m for m in entry["robust_to"] if m not in MODES or m == mode]
        if bad:
            raise ValueError(f"{name} spec: modes.{mode}.robust_to {bad}: expected other modes among {list(MODES)}")
    return spec


def cross_closed_loops(plants: ModeSet, controllers: Mapping[str, StateSpace]) -> dict[tuple[str, str], np.ndarray]:
    """Closed-loop evolution matrices ``A_bar_{i,j}`` (6.24): plant mode i with controller j, for every pair."""
    return {(i, j): closed_loop_matrix(plants[i], controllers[j]) for i in plants.modes for j in controllers}


def cross_abscissas(plants: ModeSet, controllers: Mapping[str, StateSpace]) -> dict[str, float]:
    """``achieved`` entries ``cross/<i>_plant/<j>_controller/spectral_abscissa`` [1/s] of every A_bar_{i,j}."""
    return {
        f"cross/{i}_plant/{j}_controller/spectral_abscissa": float(np.linalg.eigvals(a).real.max())
        for (i, j), a in cross_closed_loops(plants, controllers).items()
    }


def _design_pair(name: str, description: str, model_name: str, plants: ModeSet, spec: Mapping) -> Design:
    faulty = int(spec["faulty_motor"]) - 1
    controllers, achieved, records = {}, {}, {}
    for mode in MODES:
        model = plants[mode]
        weights_spec = spec["modes"][mode]
        if sorted(weights_spec["weights"]) != sorted(model.outputs):
            raise ValueError(f"{name} spec: mode {mode} weights must cover the outputs {list(model.outputs)}, got {list(weights_spec['weights'])}")
        weights = weights_from_spec([weights_spec["weights"][o] for o in model.outputs], weights_spec["w2"], len(model.inputs))
        param = Parametrisation(
            int(spec["order"]),
            n_in=len(model.outputs),
            n_out=len(model.inputs),
            structure=spec["structure"],
            zero_outputs=(faulty,) if mode == "faulty" else (),
        )
        initial = [reduced_glover_doyle(model, weights, float(spec["min_decay"]), param.order)] if spec["initial"] == "reduced_glover_doyle" else []
        design_plants = [mixed_sensitivity_plant(plants[m], weights) for m in (mode, *weights_spec["robust_to"])]
        result = synthesise(design_plants, param, StructuredOptions.from_spec(spec), initial)
        controllers[mode] = result.controller
        achieved.update({f"{mode}/{k}": v for k, v in loop_report(model, weights, result.controller).items()})
        records[mode] = result.record()
    achieved.update(cross_abscissas(plants, controllers))
    achieved["order"] = float(spec["order"])
    return Design(
        name=name,
        kind=DesignKind.SWITCHED_OUTPUT_FEEDBACK,
        description=description,
        model=model_name,
        model_args={"faulty_motor": int(spec["faulty_motor"])},
        modes=MODES,
        controllers=controllers,
        achieved=achieved,
        seed_reference=SEED_REFERENCE[name],
        settings=spec,
        solver={"solver": records["healthy"]["solver"], "status": "stabilised", **records},
    )


def design_ch6_iloc_inner(params: VehicleParams, spec: Mapping = DEFAULT_SPECS["ch6_iloc_inner"]) -> Design:
    """ILOC inner-loop pair (seed 6.3.1 case A): attitude [phi, theta, psi] from the rotor forces."""
    spec = _spec("ch6_iloc_inner", spec)
    plants = iloc_rotational(params, int(spec["faulty_motor"]))
    return _design_pair(
        "ch6_iloc_inner", "seed 6.3.1 case A: ILOC healthy/faulty inner-loop structured H-infinity controllers", "iloc_rotational", plants, spec
    )


def design_ch6_ilom_inner(params: VehicleParams, spec: Mapping = DEFAULT_SPECS["ch6_ilom_inner"]) -> Design:
    """ILOM inner-loop pair (seed 6.3.1 case B): [phi, theta, r] from the rotor forces."""
    spec = _spec("ch6_ilom_inner", spec)
    plants = ilom_rotational(params, int(spec["faulty_motor"]))
    return _design_pair(
        "ch6_ilom_inner", "seed 6.3.1 case B: ILOM healthy/faulty inner-loop structured H-infinity controllers", "ilom_rotational", plants, spec
    )


DESIGNS: dict[str, Callable[[VehicleParams, Mapping], Design]] = {
    "ch6_iloc_inner": design_ch6_iloc_inner,
    "ch6_ilom_inner": design_ch6_ilom_inner,
}
