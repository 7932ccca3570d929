"""Switching certificates of seed 6.4: Theorem 6.4.1 (minimum dwell time) and 6.4.2 (ADT with delay).

Exactness is tested on a 2x2 pair whose minimum dwell time under (6.27)-(6.28) is
known in closed form (:func:`rotation_pair`); the real ILOC/ILOM models are closed
with our own observer-based LQ-integral controllers (stand-ins for the structured H-inf
designs), for which we check re-verification, tampering and simulations.
"""

import dataclasses
import math

import control as ct
import numpy as np
import pytest

from quad_control.gains import models
from quad_control.gains import switching_certificates as sc
from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.synthesis import dwell_time as dt
from quad_control.synthesis import lmi
from quad_control.synthesis import switched_simulation as sim
from quad_sim.params import VehicleParams

PARAMS = VehicleParams()


# --- an analytic example -------------------------------------------------------------------------


def rotation_pair(lam: float = 1.0, omega: float = 2 * math.pi, half_turns: int = 1):
    """Two stable 2x2 loops whose least T_d satisfying (6.27)-(6.28) is T* = half_turns pi / omega.

    A_1 = -lam I + omega J (J the 90 degree rotation) and A_2 = D A_1 D^-1 with
    D = diag(1/k, k). The Lyapunov matrices of A_1 are s (I + M), M symmetric
    traceless with |M| < rho = lam / sqrt(lam^2 + omega^2) (the eigenvalues of
    A_1' S + S A_1 are -2 lam s +- 2 sqrt(lam^2 + omega^2) s |M|); those of A_2 are
    D^-1 (.) D^-1. Comparing largest and smallest eigenvalues, (6.28) both ways
    implies exp(-4 lam T) k^4 ((1 - rho) / (1 + rho))^2 < 1, i.e.
    T > (ln k - atanh rho) / lam. Choosing ln k = lam T* + atanh rho makes that bound
    T*, and at T* exp(A_1 T*) = +-exp(-lam T*) I, where diagonal S_i on the edge of
    their cones reach it; so the infimum of certified T_d is exactly T*. Switching
    faster (a quarter turn in each mode) is unstable.
    """
    rho = lam / math.hypot(lam, omega)
    t_star = half_turns * math.pi / omega
    k = math.exp(lam * t_star + math.atanh(rho))
    a1 = -lam * np.eye(2) + omega * np.array([[0.0, 1.0], [-1.0, 0.0]])
    d = np.diag([1 / k, k])
    return (a1, d @ a1 @ np.linalg.inv(d)), t_star


@pytest.fixture(scope="module")
def analytic():
    loops, t_star = rotation_pair()
    return loops, t_star, dt.minimum_dwell_time(loops, modes=("one", "two"), tolerance_s=1e-3)


def adt_example():
    """The rotation pair as matched loops; mismatched loops A_ij = A_i + 1.5 I grow at 0.5 1/s."""
    (a1, a2), _ = rotation_pair()
    return (a1, a2), {(0, 1): a1 + 1.5 * np.eye(2), (1, 0): a2 + 1.5 * np.eye(2)}


@pytest.fixture(scope="module")
def analytic_adt():
    matched, mismatched = adt_example()
    return matched, mismatched, dt.average_dwell_time(matched, mismatched, 0.1, mu=4.0, beta=2.0)


# --- stand-in controllers on the real models -----------------------------------------------------


def lq_integral(plant, q_int: float, r: float, v: float) -> StateSpace:
    """Observer-based LQ controller with output integrators: input e = r - y, output u (seed 6.23).

    States [x_hat; integral of e]: x_hat' = (A - L C - B K_x) x_hat - B K_i x_i - L e,
    x_i' = e, u = -K_x x_hat - K_i x_i. Kalman gain with unit process noise on every
    state and measurement noise variance `v`; LQR weights diag(1, q_int) and r I.
    """
    n, m, p = plant.a.shape[0], plant.b.shape[1], plant.c.shape[0]
    a_aug = np.block([[plant.a, np.zeros((n, p))], [-plant.c, np.zeros((p, p))]])
    b_aug = np.vstack([plant.b, np.zeros((p, m))])
    k, _, _ = ct.lqr(a_aug, b_aug, np.diag([1.0] * n + [q_int] * p), r * np.eye(m))
    kx, ki = k[:, :n], k[:, n:]
    gain, _, _ = ct.lqe(plant.a, np.eye(n), plant.c, np.eye(n), v * np.eye(p))
    a_k = np.block([[plant.a - gain @ plant.c - plant.b @ kx, -plant.b @ ki], [np.zeros((p, n)), np.zeros((p, p))]])
    return StateSpace(a_k, np.vstack([-gain, np.eye(p)]), np.hstack([-kx, -ki]), np.zeros((m, p)))


# Healthy: fast (heavy integral weight, cheap input); faulty: sluggish. Such a pair has no
# common quadratic Lyapunov function, so the dwell time is not trivially zero.
STAND_INS = {
    "iloc_rotational": {"healthy": (30.0, 0.1, 1e-3), "faulty": (1.0, 10.0, 0.3)},
    "ilom_rotational": {"healthy": (100.0, 0.01, 1e-3), "faulty": (1.0, 100.0, 10.0)},
}


def stand_in_design(model: str) -> Design:
    mode_set = models.build_model(model, PARAMS, faulty_motor=3)
    controllers = {mode: lq_integral(mode_set[mode], *STAND_INS[model][mode]) for mode in mode_set.modes}
    return Design(
        name=f"test_{model}",
        kind=DesignKind.SWITCHED_OUTPUT_FEEDBACK,
        description="LQ-integral stand-in",
        model=model,
        model_args={"faulty_motor": 3},
        modes=mode_set.modes,
        controllers=controllers,
    )


def loops_of(design: Design) -> sc.SwitchedLoops:
    return sc.switched_loops(models.build_model(design.model, PARAMS, **design.model_args), design.controllers)


@pytest.fixture(scope="module")
def iloc():
    """The ILOC stand-in design certified by the pipeline step (one (mu, beta) pair to keep it fast)."""
    spec = {**dt.DEFAULT_SPECS["iloc_rotational"], "mu": [3.0], "beta": [2.0], "dwell_tolerance_s": 2e-3, "alpha_rtol": 0.02}
    design = dt.certify_switched_design(stand_in_design("iloc_rotational"), PARAMS, spec)
    return design, loops_of(design)


# --- (6.42) and the seed's numbers ---------------------------------------------------------------


def test_seed_average_dwell_times_come_out_only_with_alpha_and_beta_swapped():
    # Seed 6.4.2 prints alpha = 0.01 with beta = 0.21 (ILOC) and beta = 0.04 (ILOM).
    assert round(sc.average_dwell_time_bound(alpha=0.21, beta=0.01, mu=1.04, detection_delay_s=0.5), 4) == 0.7106
    assert round(sc.average_dwell_time_bound(alpha=0.04, beta=0.01, mu=1.04, detection_delay_s=0.1), 4) == 1.1055
    assert round(1 / sc.average_dwell_time_bound(0.04, 0.01, 1.04, 0.1), 4) == 0.9046  # "less than 0.9046 Hz"
    literal_iloc = sc.average_dwell_time_bound(alpha=0.01, beta=0.21, mu=1.04, detection_delay_s=0.5)
    literal_ilom = sc.average_dwell_time_bound(alpha=0.01, beta=0.04, mu=1.04, detection_delay_s=0.1)
    assert literal_iloc == pytest.approx(14.922, abs=1e-3) and literal_ilom == pytest.approx(4.422, abs=1e-3)
    for model, t_a in (("iloc_rotational", 0.7106), ("ilom_rotational", 1.1055)):
        spec = dt.DEFAULT_SPECS[model]
        ref = spec["seed_reference"]
        assert ref["beta"] == 0.01 and ref["average_dwell_time_s"] == t_a
        assert round(sc.average_dwell_time_bound(ref["alpha"], ref["beta"], ref["mu"], spec["detection_delay_s"]), 4) == t_a


@pytest.mark.parametrize("alpha, beta, mu, t_d", [(1.0, 0.1, 1.1, 0.1), (0.1, 0.0, 1.1, 0.1), (0.1, 0.1, 1.0, 0.1), (0.1, 0.1, 1.1, -0.1)])
def test_average_dwell_time_bound_enforces_the_theorem_hypotheses(alpha, beta, mu, t_d):
    with pytest.raises(ValueError, match="Theorem 6.4.2 needs"):
        sc.average_dwell_time_bound(alpha, beta, mu, t_d)


def test_seed_parameters_read_with_the_swap_are_feasible_on_an_iloc_loop():
    # With equal LQ-integral controllers in both ILOC modes (a gentle pair), the seed's
    # (alpha, beta, mu) = (0.21, 0.01, 1.04) at T_D = 0.5 s is feasible and gives 0.7106 s.
    mode_set = models.iloc_rotational(PARAMS, 3)
    loops = sc.switched_loops(mode_set, {m: lq_integral(mode_set[m], 10.0, 1.0, 1e-2) for m in mode_set.modes})
    cert = dt.average_dwell_time(loops.matched, loops.mismatched, 0.5, alpha=0.21, beta=0.01, mu=1.04, modes=loops.modes)
    assert round(cert.average_dwell_time_s, 4) == 0.7106
    sc.verify_average_dwell_time(cert, loops.matched, loops.mismatched)


# --- Theorem 6.4.1 on the analytic pair ---------------------------------------------------------


def test_bisection_finds_the_analytic_minimum_dwell_time(analytic):
    _, t_star, cert = analytic
    tol = cert.bisection["tolerance_s"]
    assert t_star <= cert.dwell_time_s <= t_star + tol
    assert cert.bisection["infeasible_below_s"] <= t_star + 1e-6
    assert cert.dwell_time_s - cert.bisection["infeasible_below_s"] <= tol
    assert cert.solver["solver"] == "clarabel" and cert.solver["status"] == "optimal"


def test_bisection_is_exact_for_a_second_analytic_pair():
    loops, t_star = rotation_pair(lam=0.5, omega=math.pi, half_turns=2)  # T* = 2 s, first bracket infeasible
    cert = dt.minimum_dwell_time(loops, tolerance_s=5e-3)
    assert t_star <= cert.dwell_time_s <= t_star + 5e-3
    assert cert.bisection["infeasible_below_s"] >= 1.0  # the doubling from initial_s = 1 s was exercised


def test_a_common_lyapunov_function_gives_a_dwell_time_within_the_tolerance():
    a1 = np.array([[-1.0, 2.0], [-2.0, -1.0]])  # A + A' < 0 for both: S = I works for every T > 0
    a2 = np.array([[-3.0, 0.5], [-0.5, -0.2]])
    cert = dt.minimum_dwell_time([a1, a2], tolerance_s=1e-3)
    assert cert.dwell_time_s <= 1e-3


def test_verification_accepts_the_certificate_and_reports_every_inequality(analytic):
    loops, _, cert = analytic
    margins = sc.verify_dwell_time(cert, loops)
    assert set(margins) == {"(6.27) one", "(6.27) two", "(6.28) one->two", "(6.28) two->one"}
    assert all(v < 0 for v in margins.values())
    assert min(float(np.linalg.eigvalsh(s).min()) for s in cert.lyapunov) == pytest.approx(1.0)


def test_verification_rejects_a_shorter_dwell_time(analytic):
    loops, t_star, cert = analytic
    with pytest.raises(sc.CertificateError, match=r"\(6\.28\).*T_d = 0\.45.*largest eigenvalue"):
        sc.verify_dwell_time(dataclasses.replace(cert, dwell_time_s=0.9 * t_star), loops)  # below the infimum: no S works


def test_verification_rejects_perturbed_lyapunov_matrices(analytic):
    loops, _, cert = analytic
    s1, s2 = cert.lyapunov
    with pytest.raises(sc.CertificateError, match=r"\(6\.28\).*i = 'one', j = 'two'"):
        sc.verify_dwell_time(dataclasses.replace(cert, lyapunov=(s1, 1.5 * s2)), loops)
    # Condition number 2 > (1 + rho) / (1 - rho) = 1.37: outside A_1's Lyapunov cone.
    stretched = s1 + np.linalg.eigvalsh(s1).max() * np.diag([1.0, 0.0])
    with pytest.raises(sc.CertificateError, match=r"\(6\.27\).*mode i = 'one'"):
        sc.verify_dwell_time(dataclasses.replace(cert, lyapunov=(stretched, s2)), loops)
    with pytest.raises(sc.CertificateError, match="not symmetric"):
        sc.verify_dwell_time(dataclasses.replace(cert, lyapunov=(s1 + np.array([[0.0, 1e-3], [0.0, 0.0]]), s2)), loops)
    with pytest.raises(sc.CertificateError, match=r"S_i > 0 violated for mode 'two'"):
        sc.verify_dwell_time(dataclasses.replace(cert, lyapunov=(s1, -s2)), loops)
    with pytest.raises(sc.CertificateError, match="shape"):
        sc.verify_dwell_time(cert, [np.eye(3) * -1.0, np.eye(3) * -2.0])


def test_minimum_dwell_time_rejects_bad_loops():
    stable = -np.eye(2)
    with pytest.raises(ValueError, match="at least two modes"):
        dt.minimum_dwell_time([stable])
    with pytest.raises(ValueError, match=r"mode 'b' is not Hurwitz"):
        dt.minimum_dwell_time([stable, np.array([[0.1, 0.0], [0.0, -1.0]])], modes=("a", "b"))
    with pytest.raises(ValueError, match="shape"):
        dt.minimum_dwell_time([stable, -np.eye(3)])


def test_switching_that_respects_the_dwell_time_converges_and_v_decreases(analytic):
    loops, _, cert = analytic
    schedule = sim.periodic_schedule(2, cert.dwell_time_s, 10.0)
    traj = sim.simulate_switched(loops, schedule, np.array([1.0, 0.3]), t_end_s=10.0, lyapunov=cert.lyapunov)
    starts = np.concatenate([[0.0], traj.switch_times])
    at_switch = traj.lyapunov[np.searchsorted(traj.t, starts)]
    assert np.all(np.diff(at_switch) < 0)  # V(t_{k+1}) < V(t_k), the proof of Theorem 6.4.1
    for k, t0 in enumerate(starts):  # and V decreases while a mode is active
        inside = (traj.t >= t0) & (traj.t < (starts[k + 1] if k + 1 < starts.size else np.inf))
        assert np.all(np.diff(traj.lyapunov[inside]) <= 0)
    assert np.linalg.norm(traj.x[-1]) < 1e-3 * np.linalg.norm(traj.x[0])


def test_switching_faster_than_the_dwell_time_diverges(analytic):
    loops, _, cert = analytic
    schedule = sim.periodic_schedule(2, 0.25, 10.0)  # a quarter turn in each mode
    traj = sim.simulate_switched(loops, schedule, np.array([1.0, 0.3]), t_end_s=10.0, lyapunov=cert.lyapunov)
    assert np.linalg.norm(traj.x[-1]) > 1e3 * np.linalg.norm(traj.x[0])


# --- Theorem 6.4.2 on the analytic pair -----------------------------------------------------------


def test_average_dwell_time_certificate_verifies_and_matches_6_42(analytic_adt):
    matched, mismatched, cert = analytic_adt
    assert cert.settings["alpha"] == "bisected"
    assert 0.9 < cert.alpha < 1.0  # capped by the theorem's alpha < 1 (both loops decay at 1 1/s)
    assert cert.average_dwell_time_s == pytest.approx((0.1 * (cert.alpha + 2.0) + math.log(4.0)) / cert.alpha, rel=1e-12)
    margins = sc.verify_average_dwell_time(cert, matched, mismatched)
    assert all(v <= 0 for v in margins.values()) and len(margins) == 6


def test_average_dwell_time_verification_rejects_tampering(analytic_adt):
    matched, mismatched, cert = analytic_adt
    p1, p2 = cert.lyapunov
    with pytest.raises(sc.CertificateError, match=r"\(6\.42\)"):
        sc.verify_average_dwell_time(dataclasses.replace(cert, average_dwell_time_s=0.9 * cert.average_dwell_time_s), matched, mismatched)
    # (6.45)-(6.46) are homogeneous in P_2; shrinking it only breaks P_1 <= mu P_2 (P_1 >= P_2 / mu by (6.47)).
    with pytest.raises(sc.CertificateError, match=r"\(6\.47\).*i = '0', j = '1'"):
        sc.verify_average_dwell_time(dataclasses.replace(cert, lyapunov=(p1, p2 / (2 * cert.mu**2))), matched, mismatched)
    # A_ij grows at 0.5 1/s, so beta < 1 cannot bound the growth of any quadratic V.
    with pytest.raises(sc.CertificateError, match=r"\(6\.46\).*beta = 0\.9"):
        sc.verify_average_dwell_time(dataclasses.replace(cert, beta=0.9), matched, mismatched)


def test_average_dwell_time_at_given_alpha_and_infeasible_parameters():
    matched, mismatched = adt_example()
    cert = dt.average_dwell_time(matched, mismatched, 0.1, mu=4.0, beta=2.0, alpha=0.5)
    assert cert.alpha == 0.5 and cert.settings["alpha"] == "given"
    with pytest.raises(lmi.LmiInfeasible, match="alpha_min"):
        dt.average_dwell_time(matched, mismatched, 0.1, mu=4.0, beta=0.5)  # beta below the growth of A_ij
    with pytest.raises(ValueError, match="mismatched"):
        dt.average_dwell_time(matched, {(0, 1): mismatched[0, 1]}, 0.1, mu=4.0, beta=2.0)


def test_switching_that_respects_the_average_dwell_time_stays_under_the_lemma_bound(analytic_adt):
    matched, mismatched, cert = analytic_adt
    period = 1.01 * cert.average_dwell_time_s
    schedule = sim.periodic_schedule(2, period, 40.0)
    traj = sim.simulate_switched(
        matched, schedule, np.array([1.0, 0.3]), t_end_s=40.0, lyapunov=cert.lyapunov, mismatched=mismatched, detection_delay_s=cert.detection_delay_s
    )
    delayed = traj.plant_mode != traj.controller_mode  # the mismatched controller runs T_D after each switch
    assert np.mean(delayed) == pytest.approx(cert.detection_delay_s / period, abs=0.01)
    bound = cert.envelope(traj.t, traj.switch_count(), traj.lyapunov[0])
    assert np.all(traj.lyapunov <= bound * (1 + 1e-9))  # (6.43)-(6.44) hold pointwise
    assert traj.lyapunov[-1] < 1e-6 * traj.lyapunov[0]


def test_fast_switching_with_detection_delay_diverges(analytic_adt):
    matched, mismatched, cert = analytic_adt
    schedule = sim.periodic_schedule(2, 0.25, 10.0)
    traj = sim.simulate_switched(
        matched, schedule, np.array([1.0, 0.3]), t_end_s=10.0, lyapunov=cert.lyapunov, mismatched=mismatched, detection_delay_s=cert.detection_delay_s
    )
    assert np.linalg.norm(traj.x[-1]) > 1e3 * np.linalg.norm(traj.x[0])


def test_search_keeps_the_smallest_average_dwell_time():
    matched, mismatched = adt_example()
    cert = dt.search_average_dwell_time(matched, mismatched, 0.1, mus=[4.0, 8.0], betas=[0.5, 2.0])
    grid = {(g["mu"], g["beta"]): g["average_dwell_time_s"] for g in cert.settings["grid"]}
    assert grid[4.0, 0.5] is None and grid[8.0, 0.5] is None  # beta below the growth rate of A_ij
    feasible = {k: v for k, v in grid.items() if v is not None}
    assert (cert.mu, cert.beta) == min(feasible, key=feasible.get) == (4.0, 2.0)


# --- the real ILOC / ILOM models with stand-in controllers -----------------------------------------


def test_certified_iloc_design_reverifies_from_its_entries(iloc):
    design, loops = iloc
    dwell = sc.DwellTimeCertificate.from_entries(design.certificates, design.modes)
    adt = sc.AverageDwellTimeCertificate.from_entries(design.certificates, design.modes)
    assert all(v < 0 for v in sc.verify_dwell_time(dwell, loops.matched).values())
    assert all(v <= 0 for v in sc.verify_average_dwell_time(adt, loops.matched, loops.mismatched).values())
    assert 0.1 < design.achieved["dwell_time_s"] < 0.5  # 0.239 s with these stand-ins (seed: 0.63 s)
    assert adt.detection_delay_s == 0.5 and (adt.mu, adt.beta) == (3.0, 2.0)
    assert design.seed_reference["dwell_time_s"] == 0.63 and design.seed_reference["adt_alpha"] == 0.21
    assert design.solver["switching_certificates"]["dwell_time"]["status"] == "optimal"
    with pytest.raises(sc.CertificateError, match=r"\(6\.45\)"):  # alpha above twice the slowest decay (0.40 1/s)
        sc.verify_average_dwell_time(dataclasses.replace(adt, alpha=0.9), loops.matched, loops.mismatched)


def test_certified_design_passes_the_load_time_verifier_and_a_tampered_one_fails(iloc):
    design, _ = iloc
    mode_set = models.build_model(design.model, PARAMS, **design.model_args)
    sc.verify_switched_design(design, mode_set)
    shorter = dataclasses.replace(design, certificates={**design.certificates, "dwell_time_s": 0.5 * design.achieved["dwell_time_s"]})
    with pytest.raises(sc.CertificateError, match=r"\(6\.28\)"):
        sc.verify_switched_design(shorter, mode_set)
    bare = dataclasses.replace(design, certificates={})
    with pytest.raises(sc.CertificateError, match="lack"):
        sc.verify_switched_design(bare, mode_set)


def test_iloc_switching_at_the_dwell_time_converges(iloc):
    design, loops = iloc
    dwell = sc.DwellTimeCertificate.from_entries(design.certificates, design.modes)
    x0 = np.random.default_rng(1).normal(size=loops.matched[0].shape[0])
    traj = sim.simulate_switched(loops.matched, sim.periodic_schedule(2, dwell.dwell_time_s, 30.0), x0, t_end_s=30.0, lyapunov=dwell.lyapunov)
    at_switch = traj.lyapunov[np.searchsorted(traj.t, np.concatenate([[0.0], traj.switch_times]))]
    assert np.all(np.diff(at_switch) < 0)
    assert traj.lyapunov[-1] < 1e-3 * traj.lyapunov[0]


def test_iloc_switching_at_the_average_dwell_time_with_delay_stays_under_the_bound(iloc):
    design, loops = iloc
    adt = sc.AverageDwellTimeCertificate.from_entries(design.certificates, design.modes)
    x0 = np.random.default_rng(2).normal(size=loops.matched[0].shape[0])
    schedule = sim.periodic_schedule(2, 1.01 * adt.average_dwell_time_s, 60.0)
    traj = sim.simulate_switched(
        loops.matched, schedule, x0, t_end_s=60.0, lyapunov=adt.lyapunov, dt_s=0.02, mismatched=loops.mismatched, detection_delay_s=adt.detection_delay_s
    )
    assert np.all(traj.lyapunov <= adt.envelope(traj.t, traj.switch_count(), traj.lyapunov[0]) * (1 + 1e-9))


def test_ilom_certificates_on_the_stand_in_controllers():
    loops = loops_of(stand_in_design("ilom_rotational"))
    dwell = dt.minimum_dwell_time(loops.matched, modes=loops.modes, tolerance_s=4e-3)
    assert 0.1 < dwell.dwell_time_s < 0.5  # 0.258 s with these stand-ins (seed: 0.85 s)
    sc.verify_dwell_time(dwell, loops.matched)
    # Healthy plant + faulty controller is unstable (eigenvalue +0.40 1/s): beta must exceed 0.8.
    assert np.linalg.eigvals(loops.mismatched[0, 1]).real.max() > 0.3
    adt = dt.average_dwell_time(loops.matched, loops.mismatched, 0.1, mu=30.0, beta=50.0, modes=loops.modes, alpha_rtol=0.05)
    sc.verify_average_dwell_time(adt, loops.matched, loops.mismatched)
    with pytest.raises(sc.CertificateError, match=r"\(6\.46\).*plant i = 'healthy', controller j = 'faulty'"):
        sc.verify_average_dwell_time(dataclasses.replace(adt, beta=0.5), loops.matched, loops.mismatched)


def test_switched_loops_and_certify_reject_inconsistent_designs():
    design = stand_in_design("iloc_rotational")
    mode_set = models.iloc_rotational(PARAMS, 3)
    short = dict(design.controllers, faulty=StateSpace.gain(np.zeros((4, 3))))
    with pytest.raises(ValueError, match="controller orders differ"):
        sc.switched_loops(mode_set, short)
    with pytest.raises(ValueError, match=r"no controller for mode\(s\) \['faulty'\]"):
        sc.switched_loops(mode_set, {"healthy": design.controllers["healthy"]})
    with pytest.raises(ValueError, match="expected switched_output_feedback"):
        dt.certify_switched_design(dataclasses.replace(design, kind=DesignKind.OUTPUT_FEEDBACK), PARAMS)
