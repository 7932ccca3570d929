"""`quad synth`: committed gain files load and re-certify; regeneration is byte for byte; other vehicles; CLI errors."""

import pytest
import yaml

from quad_control.gains import gainfile
from quad_control.gains.catalogue import designs_by_motor, load_design
from quad_control.gains.gainfile import GainFileError, load_gain_file
from quad_control.gains.registry import DESIGNS, load_specs, spec_motors
from quad_control.synthesis import cli
from quad_sim.params import VehicleParams

GAINS = cli.GAINS_DIR


def test_every_design_in_designs_yaml_is_registered_and_committed():
    specs = load_specs(cli.SPECS_FILE)
    assert specs, "designs.yaml lists no design"
    per_motor = []
    for name in specs:
        assert name in DESIGNS
        motors, own = spec_motors(specs[name])
        for stem in [name] + [f"{name}_m{m}" for m in motors if m != own]:
            assert (GAINS / f"{stem}.yaml").exists(), f"gains/{stem}.yaml is not committed; run ./quad synth --only {name}"
        if motors:
            per_motor.append(name)
            assert motors == (1, 2, 3, 4) and own == 3
    # Every inner loop has a design per faulty motor; the outer loops (ch6_outer_pi, ch7_outer_pi) are motor-independent.
    inner = {n for n in specs if (n.startswith("ch7_") and n != "ch7_outer_pi") or n in ("ch6_iloc_inner", "ch6_ilom_inner")}
    assert sorted(per_motor) == sorted(inner)
    assert sorted(p.stem for p in GAINS.glob("*.yaml")) == sorted(cli._variant_files(list(specs), specs)), "a gain file no design writes"


@pytest.mark.parametrize("path", sorted(GAINS.glob("*.yaml")), ids=lambda p: p.stem)
def test_committed_gain_files_load_and_recertify(path):
    design = load_gain_file(path, VehicleParams())
    assert design.name == path.stem


def test_regenerating_is_byte_for_byte(tmp_path, capsys):
    name = "ch6_outer_pi"
    committed = (GAINS / f"{name}.yaml").read_bytes()
    (tmp_path / f"{name}.yaml").write_bytes(committed)
    assert cli.main(["--only", name, "--out", str(tmp_path)]) == 0
    assert (tmp_path / f"{name}.yaml").read_bytes() == committed
    assert cli.main(["--only", name, "--out", str(tmp_path), "--check"]) == 0
    report = (tmp_path / "REPORT.md").read_text()
    assert f"| {name} | pi |" in report


def test_check_fails_when_a_file_is_stale(tmp_path, capsys):
    name = "ch6_outer_pi"
    doc = yaml.safe_load((GAINS / f"{name}.yaml").read_text())
    doc["controllers"]["healthy"]["d"][0][0] += 0.1  # hand-edited gain
    (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(doc))
    assert cli.main(["--only", name, "--out", str(tmp_path), "--check"]) == 1
    assert "would change ['ch6_outer_pi']" in capsys.readouterr().err


def test_a_per_motor_design_regenerates_its_variants_byte_for_byte(tmp_path, capsys):
    name = "ch7_robust_h2_constant"
    stems = [name, f"{name}_m1", f"{name}_m2", f"{name}_m4"]
    for stem in stems:
        (tmp_path / f"{stem}.yaml").write_bytes((GAINS / f"{stem}.yaml").read_bytes())
    assert cli.main(["--only", name, "--out", str(tmp_path), "--check", "--jobs", "1"]) == 0
    doc = yaml.safe_load((tmp_path / f"{name}_m4.yaml").read_text())
    doc["certificates"]["J"] = 8.0
    (tmp_path / f"{name}_m4.yaml").write_text(gainfile.dump(gainfile.sealed(doc)))
    assert cli.main(["--only", name, "--out", str(tmp_path), "--check", "--jobs", "1"]) == 1
    assert f"would change ['{name}_m4']" in capsys.readouterr().err


def vehicle_file(tmp_path, **changes):
    params = VehicleParams()
    path = tmp_path / "vehicle.yaml"
    path.write_text(yaml.safe_dump({"vehicle": {**params.to_mapping(), **changes}}))
    return path, VehicleParams(**{**params.to_mapping(), **changes})


def test_a_gain_set_for_another_vehicle(tmp_path, capsys):
    heavier = 1.2 * VehicleParams().mass
    path, params = vehicle_file(tmp_path, mass=heavier)
    committed = {p.name: p.read_bytes() for p in GAINS.glob("*.yaml")}
    out = tmp_path / "heavy"
    names = ["ch6_outer_pi", "ch7_robust_h2_constant"]
    assert cli.main(["--only", *names, "--vehicle", str(path), "--out", str(out), "--jobs", "1"]) == 0
    assert {p.name: p.read_bytes() for p in GAINS.glob("*.yaml")} == committed  # the default set is untouched
    outer, default = load_design("ch6_outer_pi", params, gains_dir=out), load_design("ch6_outer_pi", VehicleParams())
    assert outer.achieved["bandwidth_rad_s"] == pytest.approx(default.achieved["bandwidth_rad_s"], rel=1e-9)  # same loop ...
    assert outer.achieved["kp"] > 1.1 * default.achieved["kp"] and outer.achieved["ki"] > 1.1 * default.achieved["ki"]  # ... for more mass
    designs = designs_by_motor("ch7_robust_h2_constant", params, gains_dir=out)
    assert [d.model_args["faulty_motor"] for d in designs.values()] == [1, 2, 3, 4]
    assert all(d.settings["symmetry"]["source"] == "ch7_robust_h2_constant" for k, d in designs.items() if k != 3)
    with pytest.raises(GainFileError, match="designed for other parameters"):
        load_design("ch6_outer_pi", VehicleParams(), gains_dir=out)
    report = (out / "REPORT.md").read_text()
    assert "| ch7_robust_h2_constant | 2 | ch7_robust_h2_constant_m2 | reflection_x_eq_y image of ch7_robust_h2_constant" in report
    assert cli.main(["--only", *names, "--vehicle", str(path), "--out", str(out), "--check", "--jobs", "1"]) == 0


def test_a_vehicle_without_the_mirror_symmetry_gets_its_mirror_motors_synthesised(tmp_path, capsys):
    path, params = vehicle_file(tmp_path, inertia_xx=1.2 * VehicleParams().inertia_yy)
    out = tmp_path / "lopsided"
    assert cli.main(["--only", "ch7_robust_h2_constant", "--vehicle", str(path), "--out", str(out), "--jobs", "1"]) == 0
    designs = designs_by_motor("ch7_robust_h2_constant", params, gains_dir=out)
    assert designs[1].settings["symmetry"]["name"] == "rotation_z_180" and designs[1].settings["symmetry"]["source"] == "ch7_robust_h2_constant"
    assert "symmetry" not in designs[2].settings and designs[2].settings["no_exact_symmetry"]  # no mirror is exact: synthesised for motor 2
    assert designs[4].settings["symmetry"]["source"] == "ch7_robust_h2_constant_m2"  # and motor 4 is its half-turn image
    assert "synthesised for motor 2 (no exact symmetry: ch7_robust_h2_constant: reflection_x_eq_y does not map" in (out / "REPORT.md").read_text()


def test_cli_errors(tmp_path, capsys):
    assert cli.main(["--only", "nope"]) == 2
    assert "unknown design(s) ['nope']" in capsys.readouterr().err
    bad = tmp_path / "designs.yaml"
    bad.write_text("designs: {ghost: {}}\n")
    assert cli.main(["--specs", str(bad)]) == 2
    assert "unknown design(s) ['ghost']" in capsys.readouterr().err
    bad.write_text("designs: {ch7_robust_h2_constant: {motors: [1, 2], design: {faulty_motor: 3}}}\n")
    assert cli.main(["--specs", str(bad)]) == 2
    assert "key 'motors' = [1, 2] must include design.faulty_motor = 3" in capsys.readouterr().err
    assert cli.main(["--list"]) == 0
    assert "ch6_ilom_inner  (files: ch6_ilom_inner, ch6_ilom_inner_m1, ch6_ilom_inner_m2, ch6_ilom_inner_m4)" in capsys.readouterr().out
    path, _ = vehicle_file(tmp_path, mass=0.5)
    assert cli.main(["--vehicle", str(path)]) == 2
    assert "--vehicle needs --out DIR" in capsys.readouterr().err
    path.write_text("vehicle: {mass: -1.0}\n")
    assert cli.main(["--vehicle", str(path), "--out", str(tmp_path / "x")]) == 2
    assert "VehicleParams.mass = -1.0" in capsys.readouterr().err


def _tamper(doc):
    """Break the certificate: scale one Lyapunov matrix by 10, or flip the controller's sign (continuous and discrete alike)."""
    from quad_control.gains.gainfile import is_lyapunov_key

    lyapunov = sorted(k for k in doc.get("certificates", {}) if is_lyapunov_key(k))
    if lyapunov:
        key = lyapunov[0]
        doc["certificates"][key] = [[10.0 * v for v in row] for row in doc["certificates"][key]]
        return f"certificates.{key} x 10"
    for section in ("controllers", "discrete_controllers"):
        for controller in doc[section].values():
            controller["d"] = [[-v for v in row] for row in controller["d"]]
            controller["c"] = [[-v for v in row] for row in controller["c"]]
    return "controller sign flipped"


@pytest.mark.parametrize("path", sorted(GAINS.glob("*.yaml")), ids=lambda p: p.stem)
def test_a_tampered_certificate_is_refused_even_when_resealed(tmp_path, path):
    doc = yaml.safe_load(path.read_text())
    what = _tamper(doc)
    target = tmp_path / path.name
    target.write_text(gainfile.dump(gainfile.sealed(doc)))
    with pytest.raises(GainFileError, match="certificate check failed") as info:
        load_gain_file(target, VehicleParams())
    assert str(target) in str(info.value) and what


def test_a_progress_bar_counts_the_gain_files_on_request_only(tmp_path, capsys):
    name = "ch6_outer_pi"
    (tmp_path / f"{name}.yaml").write_bytes((GAINS / f"{name}.yaml").read_bytes())
    assert cli.main(["--only", name, "--out", str(tmp_path), "--check", "--progress"]) == 0
    err = capsys.readouterr().err
    assert "quad synth: 100%" in err and "1/1" in err, err  # tqdm's bar over the one gain file
    assert f"[1/1] {name} done in" in err  # the per-design line, written above the bar
    # Without --progress the bar is on only when stderr is a terminal (here a capture), and --no-progress forces it off.
    for flags in ([], ["--no-progress"]):
        assert cli.main(["--only", name, "--out", str(tmp_path), "--check", *flags]) == 0
        err = capsys.readouterr().err
        assert "quad synth: 100%" not in err and f"[1/1] {name} done in" in err, err
