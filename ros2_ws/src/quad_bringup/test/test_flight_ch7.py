"""Chapter-7 inner loop flown on the nonlinear plant (seed 7.6): min vs relaxed switching, no detector, constant baseline.

Every flight goes through :func:`quad_bringup.harness.fly` (the graph's cores in one
loop) on an inline scenario: the time-varying loss of effectiveness of motor 3 of seed
Fig. 7.10 (k = 1, 0.6 from 10 s, 1 from 25 s, 0.9 from 32 s, 0.5 from 40 s;
:data:`FIG_7_10_EFFECTIVENESS`) under the heave demand of Fig. 7.11(a) (levels 0,
+/-0.5 m/s, :data:`FIG_7_11_HEAVE`), 50 s, the seed's sensor noise, outer loop
``ch6_outer_pi`` (the shipped thesis scenarios fly ``ch7_outer_pi``), ``controller: min_switching`` (no fault detector runs). Every
threshold is checked against numbers computed from the flight's
:class:`~quad_bringup.flight_log.FlightLog`; the measured values are in the comments.
What the 0.2 s rotor lag (in no chapter-7 design model) does to each design,
linearised, is quad_control/test/test_ch7_inner_loop.py.
"""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from quad_bringup import fidelity
from quad_bringup.harness import fly
from quad_bringup.scenario import ScenarioError, scenario_from_mapping
from quad_sim.faults import FaultKind
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec

P = VehicleParams()
DT = 0.004
CONSTANT = "ch7_robust_h2_constant"
SWITCHED = ("hinf_min", "h2_min", "hinf_relaxed", "h2_relaxed", "hinf_min_band", "h2_min_band")
THESIS_SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios" / "thesis"
#: Fault-free switches per second that still read as the seed's "not much chattering" (7.6, Figs. 7.12-7.13:
#: no switching transient is visible on the fault-free 0-10 s of the control outputs): at most one per second.
NOT_MUCH_CHATTERING_PER_S = 1.0


def shipped_band(name):
    """``ch7_switching_hysteresis`` of the shipped thesis scenario `name` (the band of the min rule flown there)."""
    return yaml.safe_load((THESIS_SCENARIOS / f"{name}.yaml").read_text())["controller_options"]["ch7_switching_hysteresis"]


#: Length of the seed's chapter-7 flights [s] (its last quoted event is at t = 44 s).
CH7_DURATION_S = 50.0
#: Seed Fig. 7.10, approximated: effectiveness k = 1 - LOE of motor 3 as ``(t [s], k)`` knots (piecewise linear,
#: a repeated time is a step). The figure is not printed; 7.6 names its levels and times only: "LOE = 0.4" at
#: t = 10 s, "a small fault, e.g. LOE = 0.1 at t = 32 s", "LOE = 0.5" at t = 40 s. Read as steps, with a return
#: to fault-free at 25 s in between (the text calls the 0.1 at 32 s a new small fault, not a partial recovery;
#: 25 s is our choice), and the 0.5 (the polytope's degraded vertex) held to the end.
FIG_7_10_EFFECTIVENESS = ((0.0, 1.0), (10.0, 1.0), (10.0, 0.6), (25.0, 0.6), (25.0, 1.0), (32.0, 1.0), (32.0, 0.9), (40.0, 0.9), (40.0, 0.5))
#: Seed Fig. 7.11(a), approximated: the heave demand is not printed either; levels of 0 and +/-0.5 m/s as in
#: chapter 6, each fault change inside a level (onset at 10 s in a climb, recovery at 25 s in a descent, 32 s in
#: a hover, 40 s in a climb). Horizontal demands are 0 (7.6).
FIG_7_11_HEAVE = [[0, 0, 0, 0], [5, 0, 0, 0.5], [15, 0, 0, 0], [20, 0, 0, -0.5], [28, 0, 0, 0], [36, 0, 0, 0.5], [44, 0, 0, 0]]
NOISELESS = {k: 0.0 for k in vars(NoiseSpec())}


def scenario(name, design, **keys):
    return scenario_from_mapping(
        {
            "name": name,
            "seed": 0,
            "duration_s": CH7_DURATION_S,
            "controller": "min_switching",
            "inner_design": design,
            "reference": FIG_7_11_HEAVE,
            "faults": [{"type": "loss_of_effectiveness", "motor": 3, "profile": {"points": [list(p) for p in FIG_7_10_EFFECTIVENESS]}}],
            **keys,
        },
        "inline",
    )


def flight(name, design, **keys):
    """Fly the Fig. 7.10 scenario with `design` (and scenario `keys`) through the harness; the log's columns by name."""
    case = scenario(name, design, **keys)
    log = fly(case).log
    assert len(log.control_t) == len(log.t) and np.array_equal(log.control_t, log.t)  # one answer per sample
    return SimpleNamespace(
        time=log.t,
        state=log.truth,
        velocity_reference=log.control[:, 0:3],
        attitude_reference=log.control[:, 3:6],
        thrust=log.control[:, 6],
        controller=log.control[:, 7].astype(int),
        commands=log.commands,
        forces=log.rotor_forces,
        effectiveness=np.array([case.sim.faults.motor_state(3, t).effectiveness for t in log.t]),
        mode=np.array([1 if case.sim.faults.motor_state(3, t).kind is FaultKind.HEALTHY else 2 for t in log.t]),
        lost=log.sim_status["outcome"] == "vehicle_lost",
        switches=int(np.count_nonzero(np.diff(log.control[:, 7]) != 0)),
        log=log,
    )


# --- what a scenario refuses ----------------------------------------------------------------


def test_a_scenario_refuses_a_loop_of_the_wrong_chapter():
    with pytest.raises(ScenarioError, match="controller 'min_switching' needs a chapter-7 design"):
        scenario("wrong", "ch6_ilom_inner")
    with pytest.raises(ScenarioError, match="controller 'switched' needs a chapter-6 design"):  # it reads the decisions
        scenario("wrong", "ch7_switched_hinf_min", controller="switched")
    with pytest.raises(ScenarioError, match="ideal_detector_delay_s"):  # the chapter-7 loop reads no fault decision
        scenario("wrong", "ch7_switched_hinf_min", ideal_detector_delay_s=0.1)
    with pytest.raises(ScenarioError, match="controller_options.ch7_rotor_lag_compensation"):
        scenario("wrong", "ch7_switched_hinf_min", controller_options={"ch7_rotor_lag_compensation": "sometimes"})
    with pytest.raises(ScenarioError, match="ch7_switching_hysteresis' = 0.5: expected 0 .the rule's own. or a band >= 1"):
        scenario("wrong", "ch7_switched_hinf_min", controller_options={"ch7_switching_hysteresis": 0.5})
    with pytest.raises(ScenarioError, match="constant gain"):  # nothing to switch
        scenario("wrong", CONSTANT, controller_options={"ch7_switching_hysteresis": 1.5})
    with pytest.raises(ScenarioError, match="fixed needs a time constant > 0 s"):
        scenario("wrong", CONSTANT, controller_options={"ch7_rotor_lag_compensation": "fixed", "rotor_lag_compensation_s": 0.0})


# --- seed 7.6 flights ---------------------------------------------------------------------------


FLIGHTS = {
    "hinf_min": ("ch7_switched_hinf_min", {}),
    "hinf_relaxed": ("ch7_switched_hinf_relaxed", {}),
    "hinf_relaxed_gains_min_rule": ("ch7_switched_hinf_relaxed", {"switching_rule": "min"}),
    "hinf_min_uncompensated": ("ch7_switched_hinf_min", {"controller_options": {"ch7_rotor_lag_compensation": "off"}}),
    "h2_min": ("ch7_switched_h2_min", {}),
    "h2_relaxed": ("ch7_switched_h2_relaxed", {}),
    "hinf_min_band": ("ch7_switched_hinf_min", {"controller_options": {"ch7_switching_hysteresis": shipped_band("loe_hinf_min")}}),
    "h2_min_band": ("ch7_switched_h2_min", {"controller_options": {"ch7_switching_hysteresis": shipped_band("loe_h2_min")}}),
    "hinf_min_ch7_outer": ("ch7_switched_hinf_min", {"controller_options": {"outer_design": "ch7_outer_pi"}}),
    "h2_min_ch7_outer": ("ch7_switched_h2_min", {"controller_options": {"outer_design": "ch7_outer_pi"}}),
    "constant": (CONSTANT, {}),
    "constant_noise_free": (CONSTANT, {"noise": NOISELESS}),
    "constant_noise_free_tau_c_0.02": (
        CONSTANT,
        {"noise": NOISELESS, "controller_options": {"ch7_rotor_lag_compensation": "fixed", "rotor_lag_compensation_s": 0.02}},
    ),
}


@pytest.fixture(scope="module")
def flights():
    return {key: flight(key.replace(".", "_"), design, **keys) for key, (design, keys) in FLIGHTS.items()}


def window(record, start, end):
    return (record.time >= start) & (record.time < end)


def attitude_error_deg(record):
    error = record.state[:, :3] - record.attitude_reference
    error[:, 2] = np.remainder(error[:, 2] + math.pi, 2.0 * math.pi) - math.pi
    return np.degrees(error)


def rms(a, axis=0):
    return np.sqrt(np.mean(np.square(a), axis=axis))


def tilt_deg(record):
    return np.degrees(np.hypot(record.state[:, 0], record.state[:, 1]))


def heave_error(record):
    return record.state[:, 11] - record.velocity_reference[:, 2]


def test_scenario_is_the_fig_7_10_profile(flights):
    record = flights["hinf_min"]
    assert len(record.time) == round(CH7_DURATION_S / DT) + 1 and record.time[0] == 0.0  # samples at 0, DT, ..., 50 s
    k = record.effectiveness
    for (t0, k0), (t1, k1) in zip(FIG_7_10_EFFECTIVENESS, FIG_7_10_EFFECTIVENESS[1:]):
        if t1 > t0:  # the approximation is steps: every segment of positive length is flat
            assert k0 == k1 and np.all(k[window(record, t0, t1)] == k0)
    assert np.all(k[record.time >= 40.0] == 0.5) and sorted(set(k)) == [0.5, 0.6, 0.9, 1.0]
    assert np.array_equal(record.mode == 2, k < 1.0)  # the true mode; no controller reads it


@pytest.mark.parametrize("key", SWITCHED)
def test_state_dependent_switching_tracks_without_a_detector(flights, key):
    record = flights[key]
    assert not record.lost and len(record.time) == round(CH7_DURATION_S / DT) + 1
    error = attitude_error_deg(record)
    assert np.all(rms(error) < 0.5)  # whole flight, per axis: hinf_min 0.12/0.15/0.10 deg, h2_min 0.07/0.38/0.33
    for start, end in ((10.0, 25.0), (32.0, 40.0), (40.0, 50.0)):  # every LOE level, LOE 0.5 at the end included
        assert np.all(rms(error[window(record, start, end)]) < 1.0)  # worst: h2_min pitch 0.57 deg over 40-50 s
    assert tilt_deg(record).max() < 5.0  # hinf_min 0.9, h2_min 3.4 deg
    assert np.abs(record.state[:, 9:11]).max() < 0.3  # horizontal demand 0: hinf 0.04, h2 0.16 m/s
    assert rms(heave_error(record)) < 0.2  # 0.151-0.165 m/s
    for t_end in (15.0, 20.0, 28.0, 36.0, 44.0, 50.0):  # last second of each heave level, faults changing inside
        assert abs(heave_error(record)[window(record, t_end - 1.0, t_end)].mean()) < 0.2  # worst hinf_min 0.16 m/s at 44 s
    # The rule, fed the measured state only, runs the degraded vertex's gain through the LOE ...
    for start, end in ((10.0, 25.0), (40.0, 50.0)):
        assert np.mean(record.controller[window(record, start, end)] == 2) > 0.8  # 0.92-1.0
    # ... and the rotors stay within their limits as sent.
    assert record.commands.min() >= P.min_rotor_force and record.commands.max() <= P.max_rotor_force


def test_uncompensated_hinf_loses_lift_to_the_rotor_speed_lag(flights):
    """Why "auto" compensates the H-inf designs too, although their loops tolerate the 0.2 s lag.

    Uncompensated (``ch7_rotor_lag_compensation: off``), the barely damped loop (worst radius
    0.9991) keeps the rotors dithering, and a rotor whose speed lags (f = s^2) delivers the
    square of its mean speed, less than its mean demand: lift is lost and the heave levels end far off.
    """
    bare, compensated = flights["hinf_min_uncompensated"], flights["hinf_min"]
    assert not bare.lost
    deficit = {k: np.mean(r.thrust - r.forces.sum(axis=1)) for k, r in (("bare", bare), ("compensated", compensated))}
    assert deficit["bare"] > deficit["compensated"] + 0.04  # lift demanded but not delivered: 0.085 vs 0.035 N
    ends = {
        k: max(abs(heave_error(r)[window(r, t - 1.0, t)].mean()) for t in (15.0, 20.0, 28.0, 36.0, 44.0, 50.0))
        for k, r in (("bare", bare), ("compensated", compensated))
    }
    assert ends["bare"] > 0.3 and ends["compensated"] < 0.2  # 0.47 vs 0.07 m/s
    assert rms(heave_error(bare)) > 1.2 * rms(heave_error(compensated))  # 0.222 vs 0.171 m/s
    assert tilt_deg(bare).max() > 2.0 * tilt_deg(compensated).max()  # 3.1 vs 0.9 deg
    # The compensator's gain (~3.9) puts more of the commands on the rotor limits (6.1 % vs 0.4 %), at no cost here.
    saturated = {k: ((r.commands <= P.min_rotor_force) | (r.commands >= P.max_rotor_force)).mean() for k, r in (("bare", bare), ("compensated", compensated))}
    assert saturated["bare"] < 0.02 and saturated["compensated"] < 0.1


def test_relaxed_rule_switches_far_less(flights):
    switches = {key: flights[key].switches for key in FLIGHTS if not flights[key].lost}
    # Same gains and Lyapunov matrices (the relaxed H-inf file), only the rule differs: 3127 vs 151.
    assert switches["hinf_relaxed"] < 0.1 * switches["hinf_relaxed_gains_min_rule"]
    # The seed's comparison, min-switching design vs relaxed design: H-inf 2999 vs 151, H2 302 vs 129.
    assert switches["hinf_relaxed"] < 0.1 * switches["hinf_min"]
    assert switches["h2_relaxed"] < 0.7 * switches["h2_min"]
    # Min-switching chatters under the seed's noise: mean time between H-inf switches ~17 ms (4 periods).
    assert CH7_DURATION_S / switches["hinf_min"] < 0.05
    assert switches["hinf_relaxed"] > 0 and switches["h2_relaxed"] > 0  # the relaxed rule does switch


@pytest.mark.parametrize("plain", ["hinf_min", "h2_min"])
def test_the_certified_band_stops_the_fault_free_chattering_at_no_cost_in_heave(flights, plain):
    """Seed 7.6: "switched-state feedback controllers do not produce much chattering in the fault-free case".

    The plain rule (7.12) on the measured state chatters on the seed's sensor noise; the band of the
    shipped thesis scenario (certified when the design loads, quad_control/test/test_min_switching_hysteresis.py)
    brings it under :data:`NOT_MUCH_CHATTERING_PER_S`, with the heave loss of the fidelity table
    (:func:`quad_bringup.fidelity.heave_loss`) at the fault steps no worse and the attitude as still.
    """
    bare, banded = flights[plain], flights[f"{plain}_band"]
    rate = {k: fidelity.fault_free_switch_rate(fidelity.Flight(r.log, None)) for k, r in (("bare", bare), ("banded", banded))}
    assert rate["banded"] <= NOT_MUCH_CHATTERING_PER_S  # hinf 0.06, h2 0 1/s
    assert rate["bare"] > 10.0 * NOT_MUCH_CHATTERING_PER_S  # the plain rule: hinf 96.9, h2 15.9 1/s
    for t_fault in (10.0, 40.0):  # LOE 0.4 and 0.5, both in a climb: hinf 35.6 -> 32.5 %, 30.9 -> 30.2 %; h2 15.7 -> 15.6 %, 15.0 -> 15.1 %
        assert fidelity.heave_loss(banded.log, t_fault) <= fidelity.heave_loss(bare.log, t_fault) + 1.0
    assert rms(heave_error(banded)) <= 1.02 * rms(heave_error(bare))  # 0.152 vs 0.152, 0.165 vs 0.165 m/s
    assert tilt_deg(banded).max() <= tilt_deg(bare).max() + 0.2  # 0.88 vs 0.88, 3.40 vs 3.41 deg


def test_constant_robust_h2_baseline_holds_attitude_and_lift(flights):
    """The seed's conservative baseline (7.6): one robust H2 gain for the whole LOE polytope.

    The committed gain file uses the healthy-mode H2 weights with poles inside |s| < 60 rad/s and
    the faulty motor's entry of the thrust rows of F penalised 10x less (``thrust_row_faulty_factor:
    0.1``, designs.yaml), not the weights that reproduce the seed's H2 norm 2.82 (gains/REPORT.md:
    that gain, up to 1085 N per rad s on motor 3, turned the seed's sensor noise into bang-bang on M3
    and lost the vehicle 2.1 s into the flight). With the seed's thrust rows the gain restored the
    pitch torque of a loss of effectiveness by lowering the opposite rotor: 0.74 and 1.09 N of lift
    lost at LOE 0.4 and 0.5 and a heave error RMS of 0.875 m/s. Now it restores it with motor 3 and
    keeps the lift, as the switched designs do.
    """
    noisy, quiet, harder = flights["constant"], flights["constant_noise_free"], flights["constant_noise_free_tau_c_0.02"]
    assert np.all(noisy.controller == 1) and noisy.switches == 0
    assert not noisy.lost and len(noisy.time) == round(CH7_DURATION_S / DT) + 1
    assert tilt_deg(noisy).max() < 3.0 and np.all(rms(attitude_error_deg(noisy)) < 0.5)  # 2.2 deg; 0.13/0.29/0.13 deg
    saturated = (noisy.commands[:, 2] <= P.min_rotor_force) | (noisy.commands[:, 2] >= P.max_rotor_force)
    assert saturated.mean() < 0.05 and np.abs(noisy.state[:, 5]).max() < 0.5  # M3 on its limits 2.6 % of the time; |r| <= 0.12 rad/s

    def deficit(record, start, end):  # thrust demanded but not delivered [N]
        span = window(record, start, end)
        return np.mean(record.thrust[span] - record.forces[span].sum(axis=1))

    for start, end in ((10.0, 25.0), (40.0, 50.0)):  # LOE 0.4 and 0.5: 0.027 and 0.036 N (seed thrust rows: 0.74, 1.09 N)
        assert deficit(noisy, start, end) < 0.1
    assert deficit(noisy, 0.0, 10.0) < 0.05  # fault-free: 0.01 N
    assert max(fidelity.heave_loss(noisy.log, t) for t in (10.0, 40.0)) < 10.0  # 7.7 %, 8.9 % (this profile, ch6_outer_pi)
    switched = max(rms(heave_error(flights[k])) for k in SWITCHED)
    assert rms(heave_error(noisy)) < 1.1 * switched  # 0.162 m/s vs the switched designs' worst (0.165 m/s)
    assert max(abs(heave_error(noisy)[window(noisy, t - 1.0, t)].mean()) for t in (15.0, 44.0)) < 0.05  # 0.012, 0.016 m/s at the ends of the faulty climbs
    # Neither the noise nor the rotor-lag compensation changes it: noise-free, and with a harder lag
    # inversion (tau_c = 0.02 s, ch7_rotor_lag_compensation: fixed), the heave error is the same (0.161, 0.160 m/s).
    for record in (quiet, harder):
        assert not record.lost and rms(heave_error(record)) == pytest.approx(rms(heave_error(noisy)), rel=0.05)


#: Heave loss (:func:`quad_bringup.fidelity.heave_loss`) [%] at the fault steps of the shipped thesis scenarios,
#: largest allowed: (scenario, t_fault [s]) -> bound; measured values and the seed's numbers (7.6) beside each.
#: The shipped scenarios fly the chapter-7 outer loop ``ch7_outer_pi`` (2.8 rad/s; designs.yaml); with the
#: chapter-6 one (0.7 rad/s) the seed-weight gains lost 25-48 % (constant H2: 191-416 %). Fault-free, the same
#: measure reads 3-4 % at 10 and 40 s and 6 % at 32 s (the sensor noise and the tail of the 28 s demand step).
SHIPPED_HEAVE_LOSS = {
    ("loe_hinf_min", 10.0): 6.0,  # 4.7 % (seed weights, ch6_outer_pi: 48 %); seed "zero" deterioration at LOE 0.4
    ("loe_hinf_min", 40.0): 5.5,  # 4.2 % (47.5 %); seed "very small" at LOE 0.5
    ("loe_h2_min", 10.0): 7.0,  # 5.7 % (25.4 %); seed "zero"
    ("loe_h2_min", 40.0): 8.0,  # 6.7 % (31.1 %); seed "very small"
    ("loe_hinf_relaxed", 10.0): 6.0,  # 4.6 % (44.3 %); seed 10 %
    ("loe_hinf_relaxed", 40.0): 5.5,  # 4.1 % (45.6 %); seed 10 %
    ("loe_h2_relaxed", 10.0): 6.5,  # 5.3 % (25.6 %); seed < 6 %
    ("loe_h2_relaxed", 40.0): 7.5,  # 6.3 % (31.5 %); seed < 6 %
    ("loe_constant_h2", 32.0): 8.5,  # 7.2 % (191 %); seed 4 % (LOE 0.1); fault-free this window reads 6.1 %
    ("loe_constant_h2", 10.0): 9.5,  # 7.9 % (343 %)
    ("loe_constant_h2", 40.0): 12.0,  # 10.8 % (416 %)
}


@pytest.fixture(scope="module")
def shipped():
    from quad_bringup.scenario import load_scenario

    names = sorted({name for name, _ in SHIPPED_HEAVE_LOSS})
    return {name: fly(load_scenario(THESIS_SCENARIOS / f"{name}.yaml")).log for name in names}


@pytest.mark.parametrize("name, t_fault", sorted(SHIPPED_HEAVE_LOSS))
def test_shipped_thesis_flights_keep_the_heave_at_the_fault_steps(shipped, name, t_fault):
    log = shipped[name]
    assert log.sim_status["outcome"] != "vehicle_lost"
    assert fidelity.heave_loss(log, t_fault) <= SHIPPED_HEAVE_LOSS[(name, t_fault)]


def test_the_chapter_7_outer_loop_makes_up_the_lift_sooner(flights):
    """Same gains, same inline flight: ``ch6_outer_pi`` (0.7 rad/s) loses about twice the heave of ``ch7_outer_pi`` (2.8 rad/s)."""
    for key in ("hinf_min", "h2_min"):  # at 10 / 40 s: hinf 6.9 / 10.8 -> 3.8 / 4.5 %, h2 9.1 / 19.9 -> 5.2 / 8.2 %
        for t_fault in (10.0, 40.0):
            assert fidelity.heave_loss(flights[f"{key}_ch7_outer"].log, t_fault) < 0.65 * fidelity.heave_loss(flights[key].log, t_fault)
        assert rms(heave_error(flights[f"{key}_ch7_outer"])) < 0.7 * rms(heave_error(flights[key]))  # 0.094 vs 0.171, 0.094 vs 0.186 m/s
