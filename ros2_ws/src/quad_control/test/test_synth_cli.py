"""`quad synth`: committed gain files load and re-certify; regeneration is byte for byte; CLI errors."""

from pathlib import Path

import pytest
import yaml

from quad_control.synthesis import cli
from quad_control.synthesis.gainfile import load_gain_file
from quad_control.synthesis.registry import DESIGNS, load_specs
from quad_sim.params import VehicleParams

GAINS = cli.GAINS_DIR


def test_every_design_in_designs_yaml_is_registered_and_committed():
    specs = load_specs(cli.SPECS_FILE)
    assert specs, "designs.yaml lists no design"
    for name in specs:
        assert name in DESIGNS
        assert (GAINS / f"{name}.yaml").exists(), f"gains/{name}.yaml is not committed; run ./quad synth --only {name}"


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


def test_cli_errors(tmp_path, capsys):
    assert cli.main(["--only", "nope"]) == 2
    assert "unknown design(s) ['nope']" in capsys.readouterr().err
    bad = tmp_path / "designs.yaml"
    bad.write_text("designs: {ghost: {}}\n")
    assert cli.main(["--specs", str(bad)]) == 2
    assert "unknown design(s) ['ghost']" in capsys.readouterr().err
    assert cli.main(["--list"]) == 0


def _tamper(doc):
    """Break the certificate: scale one Lyapunov matrix by 10, or flip the controller's sign."""
    from quad_control.synthesis.gainfile import is_lyapunov_key

    lyapunov = sorted(k for k in doc.get("certificates", {}) if is_lyapunov_key(k))
    if lyapunov:
        key = lyapunov[0]
        doc["certificates"][key] = [[10.0 * v for v in row] for row in doc["certificates"][key]]
        return f"certificates.{key} x 10"
    for controller in doc["controllers"].values():
        controller["d"] = [[-v for v in row] for row in controller["d"]]
        controller["c"] = [[-v for v in row] for row in controller["c"]]
    doc.pop("discrete_controllers", None)
    return "controller sign flipped"


@pytest.mark.parametrize("path", sorted(GAINS.glob("*.yaml")), ids=lambda p: p.stem)
def test_a_tampered_certificate_is_refused(tmp_path, path):
    from quad_control.synthesis.gainfile import GainFileError

    doc = yaml.safe_load(path.read_text())
    what = _tamper(doc)
    target = tmp_path / path.name
    target.write_text(yaml.safe_dump(doc))
    with pytest.raises(GainFileError, match=str(target)):
        load_gain_file(target, VehicleParams())
    assert what
