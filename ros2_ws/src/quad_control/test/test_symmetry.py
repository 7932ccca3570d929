"""The vehicle's symmetries, checked on the plant code, and the per-motor designs they give.

Claims checked numerically (never by construction): each symmetry of
:mod:`quad_control.synthesis.symmetry` maps the linearisation for one faulty motor onto
the linearisation for its image motor; a 90-degree rotation does not; the mirrors need
I_xx = I_yy; the nonlinear plant is symmetric exactly under the rotation, and under a
mirror only with the exact (nonlinear) map of the Euler angles. Then every committed
chapter-7 ``<design>_m<k>`` satisfies the same LMIs as ``<design>``: the LMI matrices
rebuilt with numpy from the stored matrices on motor k's model have the same spectra;
every chapter-6 one flies the same healthy controller and the mirrored faulty one, whose
loop has the same spectrum and H-inf figures, with switching certificates of its own
(re-verified on load like every certificate).
"""

import math

import numpy as np
import pytest

from quad_control.gains.catalogue import GAINS_DIR, MOTORS, design_for_motor, designs_by_motor, load_design
from quad_control.gains.gainfile import GainFileError, load_gain_file, write_gain_file
from quad_control.gains.models import build_model, closed_loop_matrix
from quad_control.gains.switching_certificates import (
    AverageDwellTimeCertificate,
    DwellTimeCertificate,
    switched_loops,
    verify_average_dwell_time,
    verify_dwell_time,
)
from quad_control.synthesis import output_feedback_ch7 as of
from quad_control.synthesis import switched_h2 as h2
from quad_control.synthesis import switched_hinf as hinf
from quad_control.synthesis.augmented_model import weighted_polytope
from quad_control.synthesis.certificates_ch7 import Preconditioner
from quad_control.synthesis.switched_state_feedback import disk_lmi, mu_of_pair, solver_matrices, stored_matrices
from quad_control.synthesis.symmetry import (
    SYMMETRIES,
    SYMMETRY_RTOL,
    VehicleSymmetry,
    derive_for_motor,
    model_symmetry_error,
    symmetry_between,
    transform_design,
)
from quad_control.synthesis.weights import loop_report, weights_from_spec
from quad_sim.dynamics import make_rigid_body_derivative
from quad_sim.params import VehicleParams

P = VehicleParams()
MODELS = {
    "iloc_rotational": {},
    "ilom_rotational": {},
    "ch7_rotational": {"degraded_effectiveness": 0.5},
    "ch7_augmented_rotational": {"degraded_effectiveness": 0.5},
}
PER_MOTOR = [
    "ch6_iloc_inner",
    "ch6_ilom_inner",
    "ch7_switched_hinf_min",
    "ch7_switched_hinf_relaxed",
    "ch7_switched_h2_min",
    "ch7_switched_h2_relaxed",
    "ch7_robust_h2_constant",
    "ch7_switched_hinf_output_feedback",
]
# A quarter turn: the image motor at +x is the one that was at -y (M2), and so on.
ROTATION_Z_90 = VehicleSymmetry(
    "rotation_z_90",
    (2, 3, 4, 1),
    {"phi": ("theta", -1), "theta": ("phi", 1), "psi": ("psi", 1), "p": ("q", -1), "q": ("p", 1), "r": ("r", 1)},
)


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("symmetry", SYMMETRIES, ids=lambda s: s.name)
def test_each_symmetry_maps_every_motor_s_model_onto_its_image_motor_s(model, symmetry):
    for motor in MOTORS:
        assert model_symmetry_error(symmetry, model, P, {**MODELS[model], "faulty_motor": motor}) < 1e-12


def test_the_symmetries_reach_every_motor_and_are_not_trivial():
    assert sorted(s.image_motor(3) for s in SYMMETRIES) == [1, 2, 4]
    for s in SYMMETRIES:
        t = s.state_map(("phi", "theta", "psi", "p", "q", "r"))
        assert np.allclose(t @ t.T, np.eye(6)) and not np.allclose(t, np.eye(6))
        assert not np.allclose(s.motor_map(), np.eye(4))
        assert symmetry_between(3, s.image_motor(3)) is s


def test_a_quarter_turn_is_not_a_symmetry_and_the_mirrors_need_equal_roll_and_pitch_inertia():
    # The quarter turn puts each propeller where one of the other spin was: tau_r flips sign.
    for model in MODELS:
        assert model_symmetry_error(ROTATION_Z_90, model, P, {**MODELS[model], "faulty_motor": 3}) > 0.1
    lopsided = VehicleParams(inertia_xx=1.2 * P.inertia_yy)
    for model in MODELS:
        args = {**MODELS[model], "faulty_motor": 3}
        errors = {s.name: model_symmetry_error(s, model, lopsided, args) for s in SYMMETRIES}
        assert errors["rotation_z_180"] < 1e-12, errors
        assert errors["reflection_x_eq_y"] > 1e-3 and errors["reflection_x_eq_minus_y"] > 1e-3, errors
    # A wrong pairing of state map and motor relabelling is caught as well.
    mixed = VehicleSymmetry("mixed", SYMMETRIES[1].motors, SYMMETRIES[0].rotational)
    assert model_symmetry_error(mixed, "iloc_rotational", P, {"faulty_motor": 3}) > 0.1


def _rotation(phi, theta, psi):
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return (
        np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]]) @ np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]]) @ np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
    )


def _zyx(r):
    return math.atan2(r[2, 1], r[2, 2]), -math.asin(r[2, 0]), math.atan2(r[1, 0], r[0, 0])


def test_the_nonlinear_plant_under_the_half_turn_is_exactly_symmetric():
    f = make_rigid_body_derivative(P)
    rng = np.random.default_rng(7)
    pi = SYMMETRIES[0].motor_map()
    flip = np.array([-1, -1, 1, -1, -1, 1] + [1] * 6, dtype=float)
    for _ in range(50):
        x = np.concatenate([rng.uniform(-1, 1, 3), rng.normal(0, 2, 3), rng.normal(0, 1, 6)])
        u = P.hover_force * (1 + 0.3 * rng.uniform(-1, 1, 4))
        image = flip * x
        image[2] += math.pi  # psi: R Rz(pi) = Rz(psi + pi) Ry(-theta) Rx(-phi)
        np.testing.assert_allclose(f(image, pi @ u), flip * np.array(f(x, u)), rtol=0, atol=1e-12)


def test_the_nonlinear_plant_under_a_mirror_is_symmetric_only_through_the_exact_euler_map():
    f = make_rigid_body_derivative(P)
    rng = np.random.default_rng(8)
    mirror = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    pi = SYMMETRIES[1].motor_map()
    residual = {}
    for eps in (1e-1, 1e-2, 1e-3):
        worst = 0.0
        for _ in range(20):
            x = np.concatenate([eps * rng.normal(size=6), rng.normal(size=6)])
            u = P.hover_force * (1 + 0.1 * rng.normal(size=4))
            dx = np.array(f(x, u))
            rates, world = -mirror @ x[3:6], np.concatenate([mirror @ x[6:9], mirror @ x[9:12]])
            exact = np.concatenate([_zyx(mirror @ _rotation(*x[:3]) @ mirror), rates, world])
            dexact = np.array(f(exact, pi @ u))  # the mirror of the attitude is exact: rates and accelerations mirror exactly
            np.testing.assert_allclose(dexact[3:6], -mirror @ dx[3:6], rtol=0, atol=1e-12)
            np.testing.assert_allclose(dexact[9:12], mirror @ dx[9:12], rtol=0, atol=1e-12)
            linear = np.concatenate([[-x[1], -x[0], -x[2]], rates, world])  # (phi, theta, psi) -> (-theta, -phi, -psi)
            image = np.concatenate([[-dx[1], -dx[0], -dx[2]], -mirror @ dx[3:6], mirror @ dx[6:9], mirror @ dx[9:12]])
            worst = max(worst, float(np.abs(np.array(f(linear, pi @ u)) - image).max()))
        residual[eps] = worst
    # Second order in the angles and rates: not zero, and ~100x smaller per decade.
    assert residual[1e-1] > 1e-3 and residual[1e-1] / residual[1e-2] > 20 and residual[1e-2] / residual[1e-3] > 20, residual


# --- the committed per-motor designs ----------------------------------------------------------


def _spectra(design):
    """Every certificate inequality of a chapter-7 `design`, rebuilt with numpy on its own motor's model: label -> eigenvalues."""
    modeset = build_model(design.model, P, **design.model_args)
    out = {}
    measured = design.model == "ch7_rotational"
    poly = weighted_polytope(modeset.models, modeset.modes, design.settings["weights"], measured=measured)
    pre = Preconditioner.from_settings(design.settings["preconditioner"])
    ps = pre.polytope(poly)
    scalar = lambda key: float(design.certificates[key])  # noqa: E731
    pairs = [(i, j) for i in range(len(design.modes)) for j in range(len(design.modes))]
    if measured:
        v = of._certificates_to_variables(design, ps)
        rho, gamma, eps = scalar("rho"), scalar("gamma"), scalar("epsilon")
        for i, j in pairs:
            out[f"(7.47) {i},{j}"] = of.output_feedback_lmi(ps, i, j, v, rho, gamma, eps, design.settings["young_bound"], pre.state_scale, np.block)
            out[f"(7.18) {i},{j}"] = of.exact_condition(ps, i, j, v, rho, gamma)
    elif design.kind.value == "state_feedback":
        (s,), (y,) = solver_matrices(pre, [design.controllers["healthy"].d], [design.certificates["lyapunov/common"]])
        for j in range(len(design.modes)):
            for k, m in enumerate(
                h2._robust_lmis(
                    ps,
                    j,
                    h2.WEIGHT_MODES.index(design.settings["weights_mode"]),
                    s,
                    y,
                    float(design.settings["decay_rate"]),
                    design.settings["pole_radius"],
                    np.block,
                )
            ):
                out[f"robust {k} on {j}"] = m
    else:
        gains, lyapunov = stored_matrices(design, poly.n, poly.m)
        s, y = solver_matrices(pre, gains, lyapunov)
        mu, gamma, radius = scalar("mu"), scalar("gamma"), float(design.settings["pole_radius"])
        on_diagonal = bool(design.settings.get("mu_on_diagonal", True))
        for i, j in pairs:
            mu_ij = mu_of_pair(i, j, mu, on_diagonal)
            if "rho" in design.certificates:
                out[f"H-inf {i},{j}"] = hinf.hinf_lmi(ps, i, j, s, y, scalar("rho"), gamma, mu_ij, np.block)
            else:
                out[f"H2 {i},{j}"] = h2.h2_lmi(ps, i, j, s, y, gamma, mu_ij, np.block)
            out[f"disk {i},{j}"] = disk_lmi(ps, i, j, s, y, radius, np.block)
    for key, m in list(out.items()):
        out[key] = np.linalg.eigvalsh(0.5 * (m + m.T))
    for (i, j), a in _cross_loops(modeset, design).items():
        out[f"closed loop vertex {i} / controller {j}"] = np.sort_complex(np.linalg.eigvals(a))
    return out


def _cross_loops(modeset, design):
    loops = {}
    for i, plant in zip(modeset.modes, modeset.models):
        for j, controller in design.controllers.items():
            state_feedback = design.kind.value in ("state_feedback", "switched_state_feedback")
            loops[(i, j)] = plant.a + plant.b @ controller.d if state_feedback else closed_loop_matrix(plant, controller)
    return loops


def _same(reference, got, what):
    reference, got = np.asarray(reference), np.asarray(got)
    assert got.shape == reference.shape, what
    assert np.abs(got - reference).max() <= 1e-9 * max(1.0, float(np.abs(reference).max())), what


@pytest.mark.parametrize("name", [n for n in PER_MOTOR if n.startswith("ch7_")])
def test_every_motor_s_chapter7_design_satisfies_the_same_lmis_on_its_own_model(name):
    designs = designs_by_motor(name, P)  # each loaded: digest, model and certificate re-checked on its own motor's model
    reference = _spectra(designs[3])
    assert reference
    for motor in (1, 2, 4):
        spectra = _spectra(designs[motor])
        assert spectra.keys() == reference.keys()
        for key, values in reference.items():
            _same(values, spectra[key], f"{name} motor {motor}: {key}")


@pytest.mark.parametrize("name", ["ch6_iloc_inner", "ch6_ilom_inner"])
def test_every_motor_s_chapter6_design_shares_the_healthy_controller_and_mirrors_the_faulty_one(name):
    designs = designs_by_motor(name, P)  # each loaded: its own dwell-time / ADT certificates re-verified with numpy
    base = designs[3]
    for motor in (1, 2, 4):
        design = designs[motor]
        for key in "abcd":
            np.testing.assert_array_equal(getattr(design.controllers["healthy"], key), getattr(base.controllers["healthy"], key))
            np.testing.assert_array_equal(getattr(design.discrete_controllers["healthy"], key), getattr(base.discrete_controllers["healthy"], key))
        assert not np.allclose(design.controllers["faulty"].d, base.controllers["faulty"].d)
        own, source = build_model(design.model, P, **design.model_args), build_model(base.model, P, **base.model_args)
        for mode in design.modes:  # each matched loop: same spectrum (the healthy one trivially, the faulty one by the symmetry)
            _same(
                np.sort_complex(np.linalg.eigvals(closed_loop_matrix(source[mode], base.controllers[mode]))),
                np.sort_complex(np.linalg.eigvals(closed_loop_matrix(own[mode], design.controllers[mode]))),
                f"{design.name} {mode} loop",
            )
        # The mirrored faulty loop's H-inf figures, recomputed on motor k's model (the file copies the source's).
        figures = {}
        for d, plants in ((base, source), (design, own)):
            spec = d.settings["modes"]["faulty"]
            weights = weights_from_spec([spec["weights"][o] for o in plants["faulty"].outputs], spec["w2"], 4)
            figures[d.name] = loop_report(plants["faulty"], weights, d.controllers["faulty"])
        for key, value in figures[base.name].items():
            assert figures[design.name][key] == pytest.approx(value, rel=1e-6), key
            assert design.achieved[f"faulty/{key}"] == pytest.approx(value, rel=1e-6), key
        # The pair is new: its certificates are its own, verified on its own closed loops.
        loops = switched_loops(own, design.controllers)
        verify_dwell_time(DwellTimeCertificate.from_entries(design.certificates, design.modes), loops.matched)
        verify_average_dwell_time(AverageDwellTimeCertificate.from_entries(design.certificates, design.modes), loops.matched, loops.mismatched)
        assert design.settings["symmetry"]["shared"] == ["healthy"] and design.settings["symmetry"]["mirrored"] == ["faulty"]


def test_the_healthy_plant_does_not_depend_on_the_faulty_motor():
    for model in ("iloc_rotational", "ilom_rotational"):
        healthy = [build_model(model, P, faulty_motor=m)["healthy"] for m in MOTORS]
        for other in healthy[1:]:
            for key in "abcd":
                np.testing.assert_array_equal(getattr(other, key), getattr(healthy[0], key))


@pytest.mark.parametrize("name", PER_MOTOR)
def test_the_committed_variants_are_the_symmetry_images_of_the_committed_design(tmp_path, name):
    base = load_design(name, P)
    for motor in (1, 2, 4):
        variant = design_for_motor(name, motor)
        committed = load_design(variant, P)
        symmetry = symmetry_between(3, motor)
        assert committed.settings["symmetry"]["name"] == symmetry.name and committed.settings["symmetry"]["model_error"] <= SYMMETRY_RTOL
        if name.startswith("ch6_"):  # the controllers; re-solving the switching certificates takes ~20 s (test_synth_cli, --check)
            image = transform_design(base, symmetry, P, variant)
            for mode in base.modes:
                for key in "abcd":
                    np.testing.assert_array_equal(getattr(committed.controllers[mode], key), getattr(image.controllers[mode], key))
            continue
        copy = tmp_path / f"{variant}.yaml"
        copy.write_bytes((GAINS_DIR / f"{variant}.yaml").read_bytes())
        assert not write_gain_file(derive_for_motor(base, motor, P, variant), P, copy), f"{variant} is not the {symmetry.name} image of {name}"


def test_an_image_placed_on_the_wrong_motor_fails_its_certificate(tmp_path):
    # The verification is what makes the variants trustworthy: the half-turn image of the
    # motor-3 design (a design for motor 1), filed as a design for motor 2, is refused.
    import dataclasses

    base = load_design("ch7_switched_hinf_min", P)
    image = transform_design(base, SYMMETRIES[0], P, "ch7_switched_hinf_min_m2")
    wrong = dataclasses.replace(image, model_args={**image.model_args, "faulty_motor": 2}, settings={**image.settings, "faulty_motor": 2})
    path = tmp_path / "ch7_switched_hinf_min_m2.yaml"
    write_gain_file(wrong, P, path)
    with pytest.raises(GainFileError, match="certificate check failed"):
        load_gain_file(path, P)
