"""Our tunings of the chapter-7 designs beside the seed's problems: the thrust-row weight and the output-feedback pole disk.

The seed's own problems stay reproducible (test_ch7_switched_hinf.py, test_ch7_switched_h2.py: rho 21.703 /
23.057, J 3.057 / 10.845): both settings default to the seed's (None). The committed files set them
(designs.yaml); what that does in flight is quad_bringup/test/test_flight_ch7.py.

*Lift kept under a loss of effectiveness.* With every angle back at its reference, the integrators of the
augmented state (7.83) settle where the three torques balance; the rotors then deliver
``sum Omega (trim + K_z z)``. Its ratio to the commanded lift is what a gain keeps of the lift at effectiveness
k of motor 3 (:func:`lift_kept`): the outer loop must make up the rest, and it took seconds to.
"""

import numpy as np
import pytest

from quad_control.gains.catalogue import GAINS_DIR
from quad_control.gains.gainfile import load_gain_file
from quad_control.gains.models import ch7_augmented_rotational
from quad_control.synthesis.augmented_model import seed_h2_weights, seed_hinf_weights, with_thrust_row_weight
from quad_control.synthesis.certificates_ch7 import CertificateError, Preconditioner, require_negative_definite
from quad_control.synthesis.output_feedback_ch7 import DEFAULT_SPECS as OF_SPECS
from quad_control.synthesis.output_feedback_ch7 import NAME as OF_NAME
from quad_control.synthesis.output_feedback_ch7 import _certificates_to_variables, disk_lmi
from quad_control.synthesis.switched_h2 import DEFAULT_SPECS as H2_SPECS
from quad_control.synthesis.switched_hinf import DEFAULT_SPECS as HINF_SPECS
from quad_sim import VehicleParams

P = VehicleParams()


def lift_kept(gain, effectiveness, faulty_motor=3):
    """Delivered / commanded lift at equilibrium of a (4, 9) gain, motor `faulty_motor` at `effectiveness` (see the module notes)."""
    torques = np.asarray(ch7_augmented_rotational(P).models[0].b)[3:6]  # p', q', r' per unit rotor force
    omega = np.diag([effectiveness if m == faulty_motor else 1.0 for m in (1, 2, 3, 4)])
    k_z = np.asarray(gain)[:, 6:9]
    z = -np.linalg.solve(torques @ omega @ k_z, torques @ omega @ np.ones(4))
    delivered = omega @ (np.ones(4) + k_z @ z)
    assert np.allclose(torques @ delivered, 0.0, atol=1e-9)  # the torques do balance
    return float(delivered.sum() / 4.0)


def test_the_seed_problems_keep_the_seed_weights():
    for specs in (HINF_SPECS, H2_SPECS):
        assert all(spec["thrust_row_faulty_factor"] is None for spec in specs.values())
    assert OF_SPECS[OF_NAME]["pole_radius"] is None
    seed = seed_h2_weights(3)
    same = with_thrust_row_weight(seed, 3, None)
    assert all(np.array_equal(a, b) for a, b in zip(same["f"], seed["f"]))


def test_thrust_row_weight_changes_the_faulty_motors_thrust_entries_only():
    seed = seed_hinf_weights(np.zeros((9, 4)), 3)
    tuned = with_thrust_row_weight(seed, 3, [None, 0.03])
    assert np.array_equal(tuned["f"][0], seed["f"][0])  # None: the healthy mode keeps (7.87)'s F~_1
    changed = np.argwhere(tuned["f"][1] != seed["f"][1])
    assert changed.tolist() == [[2, 2], [5, 2], [8, 2]]  # the thrust row of each block, motor 3's column
    assert np.allclose(tuned["f"][1][[2, 5, 8], 2], 0.03 * seed["f"][1][[2, 5, 8], 0])  # 0.06, was 0.2 (F~_2's 0.1 x 2)
    both = with_thrust_row_weight(seed_h2_weights(1), 1, 0.1)  # motor 1: scaled against motor 2's entry
    assert np.allclose([f[[2, 5, 8], 0] for f in both["f"]], 0.1 * 1.0)
    for bad in (-0.1, float("nan"), [0.1], [0.1, 0.1, 0.1]):
        with pytest.raises(ValueError, match="thrust_row_faulty_factor"):
            with_thrust_row_weight(seed, 3, bad)


@pytest.mark.parametrize("k", [0.9, 0.6, 0.5])
def test_committed_gains_keep_the_lift_under_a_loss_of_effectiveness(k):
    # Seed weights: the constant's healthy-mode weights kept 0.974 / 0.862 / 0.806 (k = 0.9, 0.6, 0.5),
    # the switched H-inf degraded gain 0.998 / 0.985 / 0.978, the switched H2 degraded gain 0.999 / 0.997 / 0.995.
    constant = load_gain_file(GAINS_DIR / "ch7_robust_h2_constant.yaml", P)
    assert lift_kept(constant.controllers["healthy"].d, k) > 0.99  # 0.999 / 0.997 / 0.995
    for name in ("ch7_switched_hinf_min", "ch7_switched_hinf_relaxed", "ch7_switched_h2_min", "ch7_switched_h2_relaxed"):
        degraded = load_gain_file(GAINS_DIR / f"{name}.yaml", P).controllers["degraded"].d
        assert 0.996 < lift_kept(degraded, k) < 1.01, name  # H-inf 0.999-1.000, H2 1.001-1.006


def test_pole_disk_lmi_rejects_the_unconstrained_output_feedback():
    """The committed output feedback (no pole region) has closed-loop poles near -22136 rad/s: its own
    Lyapunov certificate cannot put them in |s| < 100 rad/s, while a disk wide enough holds them."""
    design = load_gain_file(GAINS_DIR / f"{OF_NAME}.yaml", P)
    pre = Preconditioner.from_settings(design.settings["preconditioner"])
    from quad_control.gains.models import ch7_rotational
    from quad_control.synthesis.augmented_model import weighted_polytope

    modeset = ch7_rotational(P)
    ps = pre.polytope(weighted_polytope(modeset.models, modeset.modes, design.settings["weights"], measured=True))
    v = _certificates_to_variables(design, ps)
    eps = float(design.certificates["epsilon"])
    for i in range(2):
        require_negative_definite(disk_lmi(ps, i, i, v, 1e7, eps, np.block), "wide disk")
        with pytest.raises(CertificateError):
            require_negative_definite(disk_lmi(ps, i, i, v, 100.0, eps, np.block), "100 rad/s disk")


def test_pole_constrained_output_feedback_has_implementable_poles():
    """``ch7_switched_hinf_output_feedback_poles`` (designs.yaml): Theorem 7.3.4 plus the disk |s| < 100 rad/s.

    The loader re-verifies every certificate, the disk LMI included; here the poles themselves and the
    level: rho 22.20 against 19.06 without the disk (on the same coarse grid) and the seed's (infeasible) 2.
    """
    from quad_control.gains.models import ch7_rotational, closed_loop_matrix

    constrained = load_gain_file(GAINS_DIR / f"{OF_NAME}_poles.yaml", P)
    free = load_gain_file(GAINS_DIR / f"{OF_NAME}.yaml", P)
    radius = float(constrained.settings["pole_radius"])
    assert radius == 100.0 and free.settings.get("pole_radius") is None
    assert 19.0 < float(free.achieved["rho"]) < float(constrained.achieved["rho"]) < 23.0  # 19.06 < 22.20
    plants = ch7_rotational(P).models
    for mode in constrained.modes:
        controller = constrained.controllers[mode]
        assert np.abs(np.linalg.eigvals(controller.a)).max() < 0.5 * radius  # 38-40 rad/s
        assert np.abs(np.linalg.eigvals(free.controllers[mode].a)).max() > 3000.0  # -22136, -3606 rad/s
        for plant in plants:
            poles = np.linalg.eigvals(closed_loop_matrix(plant, controller))
            assert poles.real.max() < 0.0 and np.abs(poles).max() < radius  # 26-28 rad/s
