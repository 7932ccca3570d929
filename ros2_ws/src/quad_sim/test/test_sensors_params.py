"""Sensor noise statistics and seeding; vehicle-parameter validation."""

import numpy as np
import pytest

from quad_sim import ParameterError, VehicleParams
from quad_sim.kinematics import wrap_angle
from quad_sim.sensors import NOISE_BLOCK, NoiseSpec, SensorModel


def test_noise_variance_matches_the_seed_per_channel():
    n = 40000
    model = SensorModel(NoiseSpec(), np.random.default_rng(1))
    truth = np.zeros(12)
    samples = np.array([model.measure(truth) for _ in range(n)])
    expected = np.array([6e-5] * 6 + [1e-4] * 6)
    np.testing.assert_array_equal(NoiseSpec().variances(), expected)
    # Sample variance of n Gaussian draws: relative standard error sqrt(2/n) = 0.7 %; allow 4 %.
    np.testing.assert_allclose(samples.var(axis=0), expected, rtol=0.04)
    assert np.all(np.abs(samples.mean(axis=0)) < 4 * np.sqrt(expected / n))
    # Channels are independent.
    corr = np.corrcoef(samples.T)
    assert np.max(np.abs(corr - np.eye(12))) < 0.03


def test_noise_is_seeded():
    def run(seed):
        model = SensorModel(NoiseSpec(), np.random.default_rng(seed))
        return np.array([model.measure(np.ones(12)) for _ in range(10)])

    np.testing.assert_array_equal(run(4), run(4))
    assert not np.array_equal(run(4), run(5))
    with pytest.raises(TypeError, match="Generator"):
        SensorModel(NoiseSpec(), np.random.RandomState(0))


def test_noise_drawn_in_blocks_is_one_draw_per_sample():
    # SensorModel draws NOISE_BLOCK samples ahead; the readings must be those of one draw of 12 per sample.
    rng, reference = np.random.default_rng(8), np.random.default_rng(8)
    sigma = np.sqrt(NoiseSpec().variances())
    model = SensorModel(NoiseSpec(), rng)
    truth = np.linspace(-1.0, 1.0, 12)
    truth[2] = np.pi - 1e-4  # the yaw noise wraps across pi
    for k in range(3 * NOISE_BLOCK + 7):  # across block boundaries
        expected = truth + sigma * reference.standard_normal(12)
        expected[2] = wrap_angle(float(expected[2]))
        assert model.measure(truth).tobytes() == expected.tobytes(), k


def test_measurement_delay_in_samples():
    model = SensorModel(NoiseSpec.noiseless(), np.random.default_rng(0), delay_samples=3)
    out = [model.measure(np.full(12, float(k)))[0] for k in range(8)]
    assert out == [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]


def test_noise_spec_errors_name_the_channel():
    with pytest.raises(ParameterError, match=r"NoiseSpec.velocity = -1"):
        NoiseSpec(velocity=-1.0)
    with pytest.raises(ParameterError, match=r"scenario.yaml: unknown noise channel\(s\) \['altitude'\]"):
        NoiseSpec.from_mapping({"altitude": 1e-3}, source="scenario.yaml")


def test_vehicle_defaults_are_table_4_1():
    p = VehicleParams()
    assert (p.mass, p.gravity, p.arm_length, p.yaw_moment_coefficient) == (0.468, 9.81, 0.255, 3.793e-2)
    assert (p.inertia_xx, p.inertia_yy, p.inertia_zz) == (4.9e-3, 4.9e-3, 8.8e-3)
    assert (p.rotational_drag, p.translational_drag, p.rotor_time_constant) == (5.8e-2, 5.8e-2, 0.2)
    assert (p.min_rotor_force, p.max_rotor_force) == (0.0, 5.0)
    assert p.hover_force == pytest.approx(0.468 * 9.81 / 4)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(mass=-1.0), r"VehicleParams.mass = -1.0: expected a finite value in \[0.001, 100\]"),
        (dict(mass=468.0), r"VehicleParams.mass = 468.0"),
        (dict(inertia_zz=float("nan")), r"inertia_zz = nan"),
        (dict(arm_length="0.25"), r"arm_length: expected a real number, got '0.25'"),
        (dict(max_rotor_force=0.5), r"hover force m g / 4 = 1.14777 N is outside the rotor limits"),
        (dict(min_rotor_force=2.0, max_rotor_force=1.0), r"max_rotor_force = 1 must exceed min_rotor_force = 2"),
    ],
)
def test_bad_vehicle_params_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        VehicleParams(**kwargs)


def test_vehicle_params_from_yaml(tmp_path):
    good = tmp_path / "quad.yaml"
    good.write_text("vehicle:\n  mass: 0.5\n  arm_length: 0.2\n")
    p = VehicleParams.from_yaml(good)
    assert (p.mass, p.arm_length, p.inertia_xx) == (0.5, 0.2, 4.9e-3)
    bad = tmp_path / "bad.yaml"
    bad.write_text("vehicle:\n  mass: 0.5\n  arm: 0.2\n")
    with pytest.raises(ParameterError, match=rf"{bad}: key 'vehicle': unknown vehicle parameter\(s\) \['arm'\]"):
        VehicleParams.from_yaml(bad)
    bad.write_text("vehicle:\n  rotor_time_constant: 0.0\n")
    with pytest.raises(ParameterError, match=rf"{bad}: key 'vehicle': VehicleParams.rotor_time_constant = 0.0"):
        VehicleParams.from_yaml(bad)
    with pytest.raises(ParameterError, match="missing top-level key 'plant'"):
        VehicleParams.from_yaml(good, key="plant")
    with pytest.raises(ParameterError, match="cannot read vehicle parameters"):
        VehicleParams.from_yaml(tmp_path / "missing.yaml")
