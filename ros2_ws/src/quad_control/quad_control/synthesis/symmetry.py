"""Symmetries of the vehicle that carry a design for one faulty motor onto another motor.

Geometry (REP-103 body FLU, :mod:`quad_sim.params`): M1 front (+x), M2 right (-y), M3
rear (-x), M4 left (+y); ``tau_p = L (f4 - f2)``, ``tau_q = L (f3 - f1)``,
``tau_r = d (f1 - f2 + f3 - f4)``, so M1 and M3 spin one way, M2 and M4 the other.

A symmetry is a change of body coordinates ``x' = T x`` (states), ``y' = T_y y``
(outputs) with a relabelling of the motors ``u' = Pi u`` (motor i of the image is
motor ``motors[i - 1]`` of the original) under which the linear model with motor s
faulty becomes the model with motor ``pi(s)`` faulty::

    A_pi(s) = T A_s T',   B_pi(s) = T B_s Pi',   C_pi(s) = T_y C_s T'      (T, T_y, Pi orthogonal)

:data:`SYMMETRIES` holds the three candidates (with the identity they form a group that
takes motor 3, the seed's case, to every motor):

``rotation_z_180``
    x, y -> -x, -y: ``(p, q, r) -> (-p, -q, r)``, ``(phi, theta, psi) -> (-phi, -theta, psi + pi)``
    (exact: ``R Rz(pi) = Rz(psi + pi) Ry(-theta) Rx(-phi)``, and the rotational models do not
    depend on psi), motors 1 <-> 3, 2 <-> 4 (each keeps its spin). Exact for the nonlinear
    plant and any vehicle.
``reflection_x_eq_y``
    the mirror through the vertical plane x = y. The angular velocity is a pseudovector,
    ``w -> det(M) M w``: ``(p, q, r) -> (-q, -p, -r)``; Euler angles to first order
    ``(phi, theta, psi) -> (-theta, -phi, -psi)``; motors 1 <-> 4, 2 <-> 3, which also reverses
    each propeller's spin, as a mirror does. Needs ``I_xx = I_yy``. Exact for the linear
    models (at hover and at the spinning ILOM trim, whose r_eq changes sign with the lost
    motor's spin). The nonlinear plant is mirror-symmetric too, but in Euler coordinates the
    mirror is a nonlinear map (the mirror of a ZYX rotation is a ZXY one) whose linear part is
    the map above: a mirrored design, which feeds back Euler angles, is the exact mirror of
    its source only to first order in the angles (the tests measure the second-order residual).
``reflection_x_eq_minus_y``
    their composition, the mirror through x = -y: ``(p, q, r) -> (q, p, -r)``,
    ``(phi, theta, psi) -> (theta, phi, -psi)``, motors 1 <-> 2, 3 <-> 4; as the other mirror.

A rotation by 90 degrees alone is not one: it puts each propeller where one of the other
spin direction was (``tau_r`` would change sign, r does not).

Nothing is assumed: :func:`model_symmetry_error` compares the transformed model of motor
s with the plant code's linearisation (:func:`quad_control.gains.models.build_model`)
for motor ``pi(s)``, and :func:`derive_for_motor` uses a symmetry only when that error is
below :data:`SYMMETRY_RTOL`; otherwise the caller synthesises that motor's design.

:func:`transform_design` maps a design's controllers, certificates and weights (the whole
problem: the image is the same theorem's certificate for the image problem, whose H-inf /
H2 bounds are equal because T, T_y, Pi and the weight rotations are orthogonal):

- state feedback ``u = K x`` (chapter 7): ``K' = Pi K T'``, Lyapunov ``P' = T P T'``;
- chapter 6 (detector-driven switching, output feedback (6.24)): the faulty controller
  becomes ``(A_k, B_k T_y', Pi C_k, Pi D_k T_y')`` (controller states kept); the healthy
  controller is *kept*, not mirrored: the loop flies one healthy controller before it knows
  which motor will fail, the healthy plant does not depend on the faulty motor (a synthesis
  for motor k gives the same healthy controller), and a switching certificate is only worth
  something for the pair that flies. The pair (healthy, image of faulty) is new, so its
  Theorem 6.4.1 / 6.4.2 certificates are solved for it (:func:`derive_for_motor`, with the
  source's certificate settings), and differ from motor to motor;
- output feedback of Theorem 7.3.4: its LMI variables (``Y, X_i, N_i, Z_ij -> T . T'``,
  ``L_i -> T L_i T_y'``, ``W_i -> Pi W_i T'``), from which the controllers, P~_i and the
  switching matrices are rebuilt by (7.49)-(7.51) on the image plant;
- chapter-7 weights ``E' = T E T'``, ``F' = T F Pi'``, ``G' = T G Q_w'``, ``H' = T H Q_w'``,
  ``D' = T_y D Q_w'`` with ``Q_w`` = Pi for input disturbances (4 columns, H = B_1), T for
  state-aligned ones, else I. For the rotation these are the seed's weights for the image
  motor; a mirror reverses psi but not the collective thrust, so the rows of (7.87) that
  pair psi with the thrust change the sign of that pairing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.gainfile import is_lyapunov_key
from quad_control.gains.models import ModeSet, build_model
from quad_sim.params import VehicleParams

MOTORS = (1, 2, 3, 4)
# Transformed vs re-linearised model, relative to the largest entry: the central-difference
# Jacobians of mirrored trims agree to ~1e-13; a 1 % inertia asymmetry shows as ~1e-2.
SYMMETRY_RTOL = 1e-9
_INTEGRAL_PREFIX = "int_e_"
_CH6_MODELS = ("iloc_rotational", "ilom_rotational")
_SWITCHING_ACHIEVED = ("dwell_time_s", "average_dwell_time_s", "adt_alpha", "adt_beta", "adt_mu")
_STATE_FEEDBACK_MODEL = "ch7_augmented_rotational"
_OUTPUT_FEEDBACK_MODEL = "ch7_rotational"


class SymmetryError(ValueError):
    """A design cannot be carried to another motor by a symmetry (not exact for this vehicle, or an unknown family)."""


@dataclass(frozen=True)
class VehicleSymmetry:
    """One symmetry of the vehicle (see the module notes).

    Attributes
    ----------
    name : str
    motors : tuple of int
        ``motors[i - 1]``: the original motor that is motor i of the image (a permutation of 1..4;
        an involution for the three of :data:`SYMMETRIES`).
    rotational : mapping of str to (str, int)
        Image state -> (original state, sign) for phi, theta, psi, p, q, r (integrated
        attitude errors ``int_e_<angle>`` follow their angle).
    """

    name: str
    motors: tuple[int, int, int, int]
    rotational: Mapping[str, tuple[str, int]]

    def __post_init__(self) -> None:
        if sorted(self.motors) != list(MOTORS):
            raise ValueError(f"VehicleSymmetry {self.name}: motors {self.motors} is not a permutation of 1..4")
        object.__setattr__(self, "rotational", MappingProxyType(dict(self.rotational)))

    def image_motor(self, motor: int) -> int:
        """The motor that motor `motor` (1..4) becomes (the image motor that carries it)."""
        return self.motors.index(motor) + 1

    def state_map(self, names: Sequence[str]) -> np.ndarray:
        """T (or T_y) for the channels `names`: ``x'[i] = sign x[index(source)]``; orthogonal, shape (n, n)."""
        t = np.zeros((len(names), len(names)))
        for i, name in enumerate(names):
            prefix = _INTEGRAL_PREFIX if name.startswith(_INTEGRAL_PREFIX) else ""
            base = name[len(prefix) :]
            if base not in self.rotational:
                raise SymmetryError(f"symmetry {self.name}: no image for the state '{name}' (known: {sorted(self.rotational)} and {_INTEGRAL_PREFIX}<angle>)")
            source, sign = self.rotational[base]
            if prefix + source not in names:
                raise SymmetryError(f"symmetry {self.name}: '{name}' maps to '{prefix + source}', which is not among {list(names)}")
            t[i, list(names).index(prefix + source)] = sign
        return t

    def source_name(self, name: str) -> str:
        """The original channel whose (signed) value is channel `name` of the image."""
        prefix = _INTEGRAL_PREFIX if name.startswith(_INTEGRAL_PREFIX) else ""
        return prefix + self.rotational[name[len(prefix) :]][0]

    def motor_map(self) -> np.ndarray:
        """Pi, shape (4, 4): ``u'[i] = u[motors[i] - 1]``."""
        pi = np.zeros((4, 4))
        for i, source in enumerate(self.motors):
            pi[i, source - 1] = 1.0
        return pi

    def record(self) -> dict[str, Any]:
        """What a derived gain file stores about the symmetry."""
        return {"name": self.name, "motors": list(self.motors), "rotational": {k: [v[0], v[1]] for k, v in self.rotational.items()}}


SYMMETRIES: tuple[VehicleSymmetry, ...] = (
    VehicleSymmetry(
        "rotation_z_180",
        (3, 4, 1, 2),
        {"phi": ("phi", -1), "theta": ("theta", -1), "psi": ("psi", 1), "p": ("p", -1), "q": ("q", -1), "r": ("r", 1)},
    ),
    VehicleSymmetry(
        "reflection_x_eq_y",
        (4, 3, 2, 1),
        {"phi": ("theta", -1), "theta": ("phi", -1), "psi": ("psi", -1), "p": ("q", -1), "q": ("p", -1), "r": ("r", -1)},
    ),
    VehicleSymmetry(
        "reflection_x_eq_minus_y",
        (2, 1, 4, 3),
        {"phi": ("theta", 1), "theta": ("phi", 1), "psi": ("psi", -1), "p": ("q", 1), "q": ("p", 1), "r": ("r", -1)},
    ),
)


def symmetry_between(source_motor: int, target_motor: int) -> VehicleSymmetry:
    """The one symmetry of :data:`SYMMETRIES` taking `source_motor` to `target_motor` (distinct, 1..4)."""
    if source_motor not in MOTORS or target_motor not in MOTORS or source_motor == target_motor:
        raise ValueError(f"symmetry_between({source_motor!r}, {target_motor!r}): expected two distinct motors 1..4")
    return next(s for s in SYMMETRIES if s.image_motor(source_motor) == target_motor)


def transform_model_set(symmetry: VehicleSymmetry, modeset: ModeSet) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], ...]:
    """``(T A T', T B Pi', T_y C T', T_y D Pi')`` of every mode of `modeset`."""
    first = modeset.models[0]
    t, ty, pi = symmetry.state_map(first.states), symmetry.state_map(first.outputs), symmetry.motor_map()
    if tuple(first.inputs) != tuple(f"f{i}" for i in MOTORS):
        raise SymmetryError(f"model {modeset.name}: inputs {first.inputs} are not the rotor forces f1..f4")
    return tuple((_clean(t @ m.a @ t.T), _clean(t @ m.b @ pi.T), _clean(ty @ m.c @ t.T), _clean(ty @ m.d @ pi.T)) for m in modeset.models)


def model_symmetry_error(symmetry: VehicleSymmetry, model: str, params: VehicleParams, model_args: Mapping[str, Any]) -> float:
    """Largest relative difference between the transformed model and the plant code's model for the image motor.

    Compares, per mode, each of A, B, C, D of the model for ``model_args["faulty_motor"]``
    transformed by `symmetry` with the one :func:`build_model` gives for the image motor,
    relative to max(1, largest entry). 0 (or round-off) for an exact symmetry.
    """
    source = build_model(model, params, **model_args)
    image_args = {**model_args, "faulty_motor": symmetry.image_motor(int(model_args["faulty_motor"]))}
    image = build_model(model, params, **image_args)
    worst = 0.0
    for got, lm in zip(transform_model_set(symmetry, source), image.models):
        for mat, want in zip(got, (lm.a, lm.b, lm.c, lm.d)):
            worst = max(worst, float(np.abs(mat - want).max()) / max(1.0, float(np.abs(want).max())) if want.size else 0.0)
    return worst


def derive_for_motor(design: Design, motor: int, params: VehicleParams, name: str) -> Design:
    """The image of `design` (faulty motor s) for `motor`, named `name`, discretised like it.

    ``settings["symmetry"]`` records the source, the symmetry and the measured model error.
    A chapter-6 image (shared healthy controller) gets the Theorem 6.4.1 / 6.4.2
    certificates of its own pair, solved with the source's certificate settings (~10-20 s).

    Raises
    ------
    SymmetryError
        The symmetry taking s to `motor` is not exact for `params` (error above
        :data:`SYMMETRY_RTOL`: synthesise that motor instead), or the design family has
        no transform.
    """
    from quad_control.gains.discretisation import discretise_design

    source_motor = int(design.model_args["faulty_motor"])
    symmetry = symmetry_between(source_motor, motor)
    error = model_symmetry_error(symmetry, design.model, params, design.model_args)
    if not error <= SYMMETRY_RTOL:
        raise SymmetryError(
            f"{design.name}: {symmetry.name} does not map the model '{design.model}' of motor {source_motor} onto motor {motor} "
            f"for this vehicle (relative error {error:.3g} > {SYMMETRY_RTOL:g})"
        )
    image = transform_design(design, symmetry, params, name)
    record = {"source": design.name, "source_motor": source_motor, "model_error": error, **symmetry.record()}
    if design.model in _CH6_MODELS:
        record.update(shared=[m for m in design.modes if _kept(design, m)], mirrored=[m for m in design.modes if not _kept(design, m)])
    image = dataclasses.replace(image, settings={**image.settings, "symmetry": record})
    if design.model in _CH6_MODELS:
        image = _certified_pair(image, design, params)
    if design.discrete_controllers:
        image = discretise_design(image, params, design.settings["discretisation"])
    # The source's layout: its achieved quantities in its order, then any new ones.
    achieved = {k: image.achieved[k] for k in design.achieved if k in image.achieved}
    return dataclasses.replace(image, achieved={**achieved, **image.achieved})


def transform_design(design: Design, symmetry: VehicleSymmetry, params: VehicleParams, name: str) -> Design:
    """The continuous image of `design` under `symmetry` (no discrete controllers), named `name`.

    Its model arguments name the image motor; see the module notes for what each family's
    controllers, certificates and weights become.
    """
    source_motor = int(design.model_args["faulty_motor"])
    motor = symmetry.image_motor(source_motor)
    modeset = build_model(design.model, params, **design.model_args)
    first = modeset.models[0]
    t, ty, pi = symmetry.state_map(first.states), symmetry.state_map(first.outputs), symmetry.motor_map()
    if design.model in _CH6_MODELS:
        controllers, certificates, settings = _chapter6(design, symmetry, ty, pi)
    elif design.model == _STATE_FEEDBACK_MODEL:
        controllers, certificates, settings = _state_feedback(design, t, pi)
    elif design.model == _OUTPUT_FEEDBACK_MODEL:
        controllers, certificates, settings = _output_feedback(design, t, ty, pi, params, motor)
    else:
        raise SymmetryError(f"{design.name}: no symmetry transform for designs on model '{design.model}'")
    achieved = {k: v for k, v in design.achieved.items() if not k.startswith("discrete_spectral_radius/")}
    what = (
        f"faulty controller the {symmetry.name} image of {design.name}'s, healthy controller shared"
        if design.model in _CH6_MODELS
        else f"{symmetry.name} image of {design.name}"
    )
    if design.model in _CH6_MODELS:  # what depends on the pair is re-derived by _certified_pair
        achieved = {k: v for k, v in achieved.items() if not k.startswith("cross/") and k not in _SWITCHING_ACHIEVED}
    return dataclasses.replace(
        design,
        name=name,
        description=f"{design.description.replace(f'motor {source_motor}', f'motor {motor}')} [motor {motor}: {what}]",
        model_args={**design.model_args, "faulty_motor": motor},
        controllers=controllers,
        discrete_controllers={},
        achieved=achieved,
        certificates=certificates,
        settings={**settings, "faulty_motor": motor} if "faulty_motor" in settings else settings,
    )


# --- families ------------------------------------------------------------------------------


def _chapter6(design: Design, symmetry: VehicleSymmetry, ty, pi):
    """Shared healthy controller, mirrored faulty one (module notes); no certificates (the pair is new)."""
    if design.kind is not DesignKind.SWITCHED_OUTPUT_FEEDBACK:
        raise SymmetryError(f"{design.name}: expected a switched output-feedback design, got {design.kind.value}")
    controllers = {m: (c if _kept(design, m) else _output_feedback_image(c, np.eye(c.order), ty, pi)) for m, c in design.controllers.items()}
    settings = _plain_copy(design.settings)
    settings.pop("switching_certificates", None)
    for mode, mode_spec in (settings.get("modes") or {}).items():
        weights = mode_spec.get("weights")
        if isinstance(weights, Mapping) and not _kept(design, mode):
            mode_spec["weights"] = {out: weights[symmetry.source_name(out)] for out in weights}
    return controllers, {}, settings


def _kept(design: Design, mode: str) -> bool:
    """A chapter-6 mode whose plant does not depend on the faulty motor (the healthy one): its controller is shared."""
    return mode == "healthy"


def _certified_pair(image: Design, source: Design, params: VehicleParams) -> Design:
    """Theorem 6.4.1 / 6.4.2 certificates and the cross loops of the image's (healthy, faulty) pair on its own motor's model."""
    from quad_control.synthesis.ch6_inner import cross_abscissas
    from quad_control.synthesis.dwell_time import certify_switched_design

    spec = {k: v for k, v in source.settings["switching_certificates"].items() if k not in ("dwell_time", "average_dwell_time")}
    certified = certify_switched_design(image, params, spec)
    plants = build_model(image.model, params, **image.model_args)
    return dataclasses.replace(certified, achieved={**certified.achieved, **cross_abscissas(plants, image.controllers)})


def _state_feedback(design: Design, t, pi):
    if design.kind not in (DesignKind.STATE_FEEDBACK, DesignKind.SWITCHED_STATE_FEEDBACK):
        raise SymmetryError(f"{design.name}: expected a state-feedback design, got {design.kind.value}")
    controllers = {m: StateSpace.gain(_clean(pi @ c.d @ t.T), c.dt) for m, c in design.controllers.items()}
    certificates = {k: (_congruence(t, v) if is_lyapunov_key(k) else v) for k, v in design.certificates.items()}
    settings = _plain_copy(design.settings)
    _check_preconditioner(design, settings, t)
    settings["weights"] = _weights_image(settings["weights"], t, None, pi)
    return controllers, certificates, settings


def _output_feedback(design: Design, t, ty, pi, params: VehicleParams, motor: int):
    from quad_control.synthesis.augmented_model import weighted_polytope
    from quad_control.synthesis.certificates_ch7 import Preconditioner
    from quad_control.synthesis.output_feedback_ch7 import physical_controllers

    settings = _plain_copy(design.settings)
    _check_preconditioner(design, settings, t)
    settings["weights"] = _weights_image(settings["weights"], t, ty, pi)
    maps = {"Y": (t, t), "X": (t, t), "N": (t, t), "Z": (t, t), "L": (t, ty), "W": (pi, t)}
    certificates = dict(design.certificates)  # scalars kept; every matrix is replaced below, in the same key order
    for key, value in design.certificates.items():
        if key.startswith("lmi/"):
            left, right = maps[key.split("/")[1]]
            certificates[key] = _clean(left @ np.asarray(value) @ right.T)
    # Controllers, P~ and Y^ are functions of the variables and the plant, (7.41), (7.42),
    # (7.49)-(7.51): rebuilt on the image plant, exactly what the loader reconstructs.
    modeset = build_model(design.model, params, **{**design.model_args, "faulty_motor": motor})
    pre = Preconditioner.from_settings(settings["preconditioner"])
    ps = pre.polytope(weighted_polytope(modeset.models, modeset.modes, settings["weights"], measured=True))
    modes = design.modes
    variables = {
        "Y": certificates["lmi/Y"],
        **{k: tuple(certificates[f"lmi/{k}/{m}"] for m in modes) for k in ("X", "N", "L", "W")},
        "Z": {(i, j): certificates[f"lmi/Z/{modes[i]}/{modes[j]}"] for i in range(len(modes)) for j in range(len(modes)) if i != j},
    }
    controllers = {}
    for mode, (controller, p_tilde, y_hat) in zip(modes, physical_controllers(pre, ps, variables)):
        controllers[mode] = controller
        certificates[f"lyapunov/{mode}"] = p_tilde
        certificates[f"switching/{mode}"] = y_hat
    return controllers, certificates, settings


# --- pieces --------------------------------------------------------------------------------


def _output_feedback_image(c: StateSpace, tk: np.ndarray, ty: np.ndarray, pi: np.ndarray) -> StateSpace:
    """Controller e -> u in image coordinates: ``(T_k A_k T_k', T_k B_k T_y', Pi C_k T_k', Pi D_k T_y')``."""
    return StateSpace(_clean(tk @ c.a @ tk.T), _clean(tk @ c.b @ ty.T), _clean(pi @ c.c @ tk.T), _clean(pi @ c.d @ ty.T), c.dt)


def _weights_image(weights: Mapping, t: np.ndarray, ty: np.ndarray | None, pi: np.ndarray) -> dict:
    """Chapter-7 weights ``{h, e, f, g[, d]}`` in image coordinates (module notes); z is state-aligned (Q_z = T)."""
    h = np.asarray(weights["h"], dtype=float)
    n, q = h.shape
    if n != t.shape[0]:
        raise SymmetryError(f"weights.h has {n} rows for {t.shape[0]} states")
    qw = pi if q == pi.shape[0] else (t if q == n else np.eye(q))
    out = {"h": _clean(t @ h @ qw.T)}
    for key, right in (("e", t), ("f", pi), ("g", qw)):
        mats = [np.asarray(m, dtype=float) for m in weights[key]]
        if any(m.shape[0] != n for m in mats):
            raise SymmetryError(f"weights.{key}: performance outputs are not state-aligned ({[m.shape for m in mats]} for {n} states)")
        out[key] = [_clean(t @ m @ right.T) for m in mats]
    if "d" in weights:
        if ty is None:
            raise SymmetryError("weights.d given for a state-feedback design")
        out["d"] = _clean(ty @ np.asarray(weights["d"], dtype=float) @ qw.T)
    return out


def _check_preconditioner(design: Design, settings: Mapping, t: np.ndarray) -> None:
    """The solver scaling must commute with T (equal scales on the channels T exchanges), so the stored one still applies."""
    scale = np.diag(np.asarray(settings["preconditioner"]["state_scale"], dtype=float))
    if scale.shape != t.shape or not np.array_equal(t @ scale, scale @ t):
        raise SymmetryError(f"{design.name}: settings.preconditioner.state_scale does not commute with the symmetry's state map")


def _congruence(t: np.ndarray, value) -> np.ndarray:
    return _clean(t @ np.asarray(value, dtype=float) @ t.T)


def _clean(m: np.ndarray) -> np.ndarray:
    """Products with signed permutations are exact; ``+ 0.0`` turns the -0.0 they make of zeros back into 0.0."""
    return np.asarray(m, dtype=float) + 0.0


def _plain_copy(value: Any) -> Any:
    """A deep, mutable copy of a (frozen) settings mapping."""
    if isinstance(value, Mapping):
        return {k: _plain_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain_copy(v) for v in value]
    return value
