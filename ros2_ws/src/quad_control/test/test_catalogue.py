"""Designs are names, never paths; per-motor sets load as {motor: Design}."""

import os

import pytest

from quad_control.gains.catalogue import GAINS_DIR, MOTORS, design_for_motor, designs_by_motor, load_design, resolve_design
from quad_control.gains.gainfile import GainFileError
from quad_sim.params import VehicleParams

P = VehicleParams()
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


@pytest.mark.parametrize(
    "name",
    [
        "../../../../../elsewhere/ch6_ilom_inner",
        "/etc/passwd",
        "ch6_ilom_inner.yaml",
        "gains/ch6_ilom_inner",
        "..",
        "Ch6_ilom_inner",
        "",
        "ch6 ilom",
        "ch6_ilom_inner\n",
        "x" * 65,
        3,
        None,
    ],
)
def test_anything_but_a_plain_name_is_refused_in_one_line_naming_key_and_value(name):
    with pytest.raises(GainFileError) as info:
        resolve_design(name, GAINS_DIR, key="inner_design")
    message = str(info.value)
    assert message.startswith(f"key 'inner_design' = {name!r}: expected a design name") and "\n" not in message


def test_a_name_resolves_inside_the_gain_directory_only(tmp_path):
    assert resolve_design("ch6_ilom_inner") == GAINS_DIR / "ch6_ilom_inner.yaml"
    with pytest.raises(GainFileError, match=r"key 'outer_design' = 'ch9_magic': no gain file .*ch9_magic.yaml"):
        resolve_design("ch9_magic", key="outer_design")
    with pytest.raises(GainFileError, match="the gain directory .* does not exist"):
        resolve_design("ch6_ilom_inner", tmp_path / "nowhere")
    # A link in the directory that leads out of it is refused too.
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "ch6_ilom_inner.yaml").write_bytes((GAINS_DIR / "ch6_ilom_inner.yaml").read_bytes())
    gains = tmp_path / "gains"
    gains.mkdir()
    os.symlink(outside / "ch6_ilom_inner.yaml", gains / "ch6_ilom_inner.yaml")
    with pytest.raises(GainFileError, match="leads outside"):
        resolve_design("ch6_ilom_inner", gains)


def test_load_design_loads_by_name_from_any_gain_directory(tmp_path):
    assert load_design("ch6_outer_pi", P).name == "ch6_outer_pi"
    (tmp_path / "ch6_outer_pi.yaml").write_bytes((GAINS_DIR / "ch6_outer_pi.yaml").read_bytes())
    assert load_design("ch6_outer_pi", P, gains_dir=tmp_path).name == "ch6_outer_pi"
    with pytest.raises(GainFileError, match="designed for other parameters"):
        load_design("ch6_outer_pi", VehicleParams(mass=0.5), gains_dir=tmp_path)


@pytest.mark.parametrize("name", PER_MOTOR)
def test_every_per_motor_design_exists_for_each_motor(name):
    designs = designs_by_motor(name, P)
    assert tuple(designs) == MOTORS
    for motor, design in designs.items():
        assert design.model_args["faulty_motor"] == motor
        assert design.name == (name if motor == 3 else f"{name}_m{motor}") == design_for_motor(name, motor)
        assert load_design(name, P, motor=motor).name == design.name
    with pytest.raises(TypeError):
        designs[1] = designs[2]  # read-only


def test_a_missing_motor_or_a_design_without_motors_is_refused(tmp_path):
    for motor in MOTORS:
        source = GAINS_DIR / f"{design_for_motor('ch7_robust_h2_constant', motor)}.yaml"
        (tmp_path / source.name).write_bytes(source.read_bytes())
    assert len(designs_by_motor("ch7_robust_h2_constant", P, gains_dir=tmp_path)) == 4
    (tmp_path / "ch7_robust_h2_constant_m2.yaml").unlink()
    with pytest.raises(
        GainFileError, match=r"no design for motor 2 .*no ch7_robust_h2_constant_m2.yaml, and ch7_robust_h2_constant.yaml is for faulty_motor = 3"
    ):
        designs_by_motor("ch7_robust_h2_constant", P, gains_dir=tmp_path)
    with pytest.raises(GainFileError, match="no design for motor 1"):
        load_design("ch6_outer_pi", P, motor=1)
    with pytest.raises(GainFileError, match=r"motor = 5: expected one of \[1, 2, 3, 4\]"):
        load_design("ch6_ilom_inner", P, motor=5)
