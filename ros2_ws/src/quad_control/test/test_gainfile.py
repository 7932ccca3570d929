"""Gain files: exact round trip, byte-for-byte rewrite, the digest, and every documented refusal."""

import numpy as np
import pytest
import yaml

from quad_control.gains import gainfile
from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.gainfile import GainFileError, load_gain_file, write_gain_file
from quad_sim.params import VehicleParams

P = VehicleParams()


def velocity_p(gain=0.7, name="toy_velocity_p"):
    """Static output feedback on the translational model (6.15): u_hat = gain * m * (v_ref - v)."""
    k = gain * P.mass * np.eye(3)
    lyap = np.diag([1.0, 2.0, 3.0])
    return Design(
        name=name,
        kind=DesignKind.OUTPUT_FEEDBACK,
        description="toy proportional velocity loop",
        model="translational",
        model_args={},
        modes=("healthy",),
        controllers={"healthy": StateSpace.gain(k)},
        achieved={"bandwidth_rad_s": gain + P.translational_drag / P.mass},
        seed_reference={},
        certificates={"lyapunov/healthy": lyap, "margin": 0.1},
        settings={"gain": gain, "grid": [0.1, 0.2]},
        solver={"solver": "none"},
    )


@pytest.fixture
def gain_file(tmp_path):
    path = tmp_path / "toy_velocity_p.yaml"
    assert write_gain_file(velocity_p(), P, path, today="2026-12-12")
    return path


def test_round_trip_is_exact(gain_file):
    design = load_gain_file(gain_file, P)
    np.testing.assert_array_equal(design.controllers["healthy"].d, 0.7 * P.mass * np.eye(3))
    assert design.controllers["healthy"].order == 0
    np.testing.assert_array_equal(design.certificates["lyapunov/healthy"], np.diag([1.0, 2.0, 3.0]))
    assert design.certificates["margin"] == 0.1
    assert design.settings["grid"] == [0.1, 0.2]
    doc = yaml.safe_load(gain_file.read_text())
    assert doc["model"]["vehicle"]["mass"] == 0.468 and doc["provenance"]["numpy"]


def test_unchanged_design_rewrites_byte_for_byte(gain_file):
    before = gain_file.read_bytes()
    assert not write_gain_file(velocity_p(), P, gain_file, today="2027-01-01")  # only the date would differ
    assert gain_file.read_bytes() == before
    assert write_gain_file(velocity_p(gain=0.8), P, gain_file, today="2027-01-01")
    assert b"2027-01-01" in gain_file.read_bytes()


def edit(path, change, reseal=True):
    """Apply `change` to the document; `reseal` recomputes the digest, as a forger would, so the semantic checks are what refuses."""
    doc = yaml.safe_load(path.read_text())
    change(doc)
    path.write_text(gainfile.dump(gainfile.sealed(doc) if reseal else doc))


CORRUPTIONS = [
    (lambda d: d.update(format="quadft-gains/0"), r"key 'format' = 'quadft-gains/0': expected 'quadft-gains/2'"),
    (lambda d: d.pop("controllers"), r"missing key 'controllers'"),
    (lambda d: d.update(kind="fuzzy"), r"key 'kind' = 'fuzzy'"),
    (
        lambda d: d["controllers"]["healthy"].update(d=[[1.0, 0.0], [0.0, 1.0]]),
        r"certificate check failed: controllers.healthy: controller maps 2 inputs to 2 outputs",
    ),
    (lambda d: d["controllers"]["healthy"].update(d=[[float("nan")] * 3] * 3), r"controllers.healthy.d: non-finite entries"),
    (lambda d: d["controllers"]["healthy"].update(d=(-np.eye(3)).tolist()), r"controllers.healthy: closed loop not stable"),
    (
        lambda d: d["certificates"].update({"lyapunov/healthy": [[1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0]]}),
        r"certificates.lyapunov/healthy: expected a symmetric positive definite matrix",
    ),
    (
        lambda d: d["model"]["matrices"]["healthy"]["b"][0].__setitem__(0, 3.0),
        r"model.matrices.healthy.b: does not match the plant code's model 'translational'",
    ),
    (lambda d: d["model"].update(name="warp_drive"), r"model.name = 'warp_drive'"),
    (lambda d: d["model"]["vehicle"].update(mass=-2.0), r"model.vehicle: VehicleParams.mass = -2.0"),
    (lambda d: d.update(name="other"), r"name = 'other' differs from the file name 'toy_velocity_p'"),
    (lambda d: d["model"].update(modes=["healthy", "faulty"]), r"model.modes = \['healthy', 'faulty'\]"),
]


@pytest.mark.parametrize("change, match", CORRUPTIONS)
def test_corrupt_files_are_refused_naming_file_and_key(gain_file, change, match):
    edit(gain_file, change)
    with pytest.raises(GainFileError, match=match) as info:
        load_gain_file(gain_file, P)
    assert str(gain_file) in str(info.value) and "\n" not in str(info.value)


def test_the_digest_covers_everything_but_itself(gain_file):
    doc = yaml.safe_load(gain_file.read_text())
    assert list(doc)[:2] == ["format", "digest"] and doc["digest"] == gainfile.content_digest(doc)
    assert doc["digest"].startswith("sha256:") and len(doc["digest"]) == len("sha256:") + 64
    # Independent of the YAML layout: the same values in another layout have the same digest.
    assert gainfile.content_digest(yaml.safe_load(yaml.safe_dump(doc, default_flow_style=True))) == doc["digest"]
    for key in doc:
        if key != "digest":
            changed = {**doc, key: "something else"}
            assert gainfile.content_digest(changed) != doc["digest"], key


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda d: d["settings"].update(gain=0.71), r"key 'digest' = 'sha256:.*does not match the content"),
        (lambda d: d.update(generated="1999-01-01"), r"does not match the content"),
        (lambda d: d.pop("digest"), r"missing key 'digest'"),
    ],
    ids=["edited_setting", "edited_date", "digest_removed"],
)
def test_an_unsealed_edit_is_refused_by_the_digest(gain_file, change, match):
    edit(gain_file, change, reseal=False)
    with pytest.raises(GainFileError, match=match) as info:
        load_gain_file(gain_file, P)
    assert str(gain_file) in str(info.value) and "\n" not in str(info.value)


def test_the_fast_loader_is_libyaml_and_reads_what_the_pure_python_one_reads(gain_file):
    # The pinned PyYAML wheel (6.0.4) ships libyaml; the loader must use it (bench/bench_gain_load.py).
    assert yaml.__with_libyaml__ and gainfile._LOADER is yaml.CSafeLoader
    text = gain_file.read_text()
    assert gainfile.parse_yaml(text) == yaml.load(text, Loader=yaml.SafeLoader)


def test_file_for_another_vehicle_is_refused(gain_file):
    with pytest.raises(GainFileError, match=r"designed for other parameters.*'mass': \(0.468, 0.5\)"):
        load_gain_file(gain_file, VehicleParams(mass=0.5))


def test_consistent_but_stale_model_is_refused(tmp_path):
    # A file designed for a heavier vehicle, whose stored model then no longer matches that vehicle.
    path = tmp_path / "toy_velocity_p.yaml"
    write_gain_file(velocity_p(), P, path)
    edit(path, lambda d: d["model"]["vehicle"].update(mass=0.9))
    with pytest.raises(GainFileError, match="stale or edited"):
        load_gain_file(path)


def test_unreadable_and_foreign_files(tmp_path):
    with pytest.raises(GainFileError, match="cannot read gain file"):
        load_gain_file(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [\n  b: 1\n")
    with pytest.raises(GainFileError, match=r"not valid YAML \(.* at line \d+, column \d+\): the file is truncated or edited") as info:
        load_gain_file(bad)
    assert "\n" not in str(info.value)
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(GainFileError, match="key 'format'"):
        load_gain_file(bad)


def discretised(design, dt=0.02):
    from quad_control.gains.discretisation import discretise_design

    return discretise_design(design, P, {"method": "tustin", "dt_s": dt, "prewarp_rad_s": None})


def test_discrete_controllers_must_be_the_recorded_discretisation_of_the_continuous_ones(tmp_path):
    path = tmp_path / "toy_velocity_p.yaml"
    write_gain_file(discretised(velocity_p()), P, path)
    assert load_gain_file(path, P).discrete_controllers["healthy"].dt == 0.02
    edit(path, lambda d: d["discrete_controllers"]["healthy"]["d"][1].__setitem__(1, 0.4))
    with pytest.raises(
        GainFileError, match=r"discrete_controllers.healthy.d is not the tustin discretisation of controllers.healthy at dt = 0.02 s \(max difference"
    ):
        load_gain_file(path, P)
    write_gain_file(discretised(velocity_p()), P, path)
    edit(path, lambda d: d["settings"]["discretisation"].update(dt_s=0.01))
    with pytest.raises(GainFileError, match=r"discrete_controllers.healthy.dt = 0.02 s: settings.discretisation.dt_s is 0.01 s"):
        load_gain_file(path, P)
    edit(path, lambda d: d["settings"].pop("discretisation"))
    with pytest.raises(GainFileError, match=r"discrete_controllers are stored without settings.discretisation"):
        load_gain_file(path, P)
    write_gain_file(discretised(velocity_p()), P, path)
    edit(path, lambda d: d.update(discrete_controllers={}))
    with pytest.raises(GainFileError, match=r"settings.discretisation = .* but the file has no discrete_controllers"):
        load_gain_file(path, P)
