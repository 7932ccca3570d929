"""Tampered committed gain files are refused on load with one line naming the file.

Two layers: the digest refuses any edit that is not re-sealed (an edited number, a
truncated file, a removed digest); the semantic checks refuse what a forger who
re-seals the file could still do (swapped discrete controllers, an outer PI x10).
"""

import re

import pytest
import yaml

from quad_control.gains import gainfile
from quad_control.gains.catalogue import GAINS_DIR
from quad_control.gains.gainfile import GainFileError, load_gain_file
from quad_sim.params import VehicleParams

P = VehicleParams()


def refusal(path) -> str:
    with pytest.raises(GainFileError) as info:
        load_gain_file(path, P)
    message = str(info.value)
    assert str(path) in message and "\n" not in message, message
    return message


def copy_of(tmp_path, name):
    target = tmp_path / f"{name}.yaml"
    target.write_bytes((GAINS_DIR / f"{name}.yaml").read_bytes())
    load_gain_file(target, P)  # the untouched copy loads
    return target


def rewrite(path, change, reseal):
    doc = yaml.safe_load(path.read_text())
    change(doc)
    path.write_text(gainfile.dump(gainfile.sealed(doc) if reseal else doc))


def swap_discrete(doc):
    discrete = doc["discrete_controllers"]
    discrete["healthy"], discrete["faulty"] = discrete["faulty"], discrete["healthy"]


def scale_pi(doc, factor=10.0, figures=False):
    for section in ("controllers", "discrete_controllers"):
        for key in "cd":
            doc[section]["healthy"][key] = [[factor * v for v in row] for row in doc[section]["healthy"][key]]
    if figures:
        doc["achieved"]["kp"] *= factor
        doc["achieved"]["ki"] *= factor


@pytest.mark.parametrize("name", ["ch6_ilom_inner", "ch6_iloc_inner_m2"])
def test_swapped_discrete_controllers_are_refused(tmp_path, name):
    path = copy_of(tmp_path, name)
    rewrite(path, swap_discrete, reseal=False)
    assert re.search(r"key 'digest' = .* does not match the content .* edited or truncated", refusal(path))
    path = copy_of(tmp_path, name)
    rewrite(path, swap_discrete, reseal=True)
    assert re.search(
        r"discrete_controllers.healthy.a is not the tustin discretisation of controllers.healthy at dt = 0.004 s .*not the certified one", refusal(path)
    )


@pytest.mark.parametrize("fraction", [0.9, 0.5, 0.999])
def test_a_truncated_file_is_refused(tmp_path, fraction):
    path = copy_of(tmp_path, "ch6_ilom_inner")
    data = path.read_bytes()
    path.write_bytes(data[: int(fraction * len(data))])
    assert re.search(r"(not valid YAML .*truncated or edited|does not match the content .*edited or truncated)", refusal(path))


def test_an_edited_number_is_refused(tmp_path):
    path = copy_of(tmp_path, "ch6_ilom_inner")
    text = path.read_text()
    gain = re.search(r"controllers:\n  healthy:\n    a:\n    - \[(-?\d+\.\d+)", text)
    edited = text[: gain.start(1)] + str(2 * float(gain.group(1))) + text[gain.end(1) :]
    assert edited != text
    path.write_text(edited)
    assert "does not match the content" in refusal(path)


@pytest.mark.parametrize("figures", [False, True], ids=["gains_only", "gains_and_figures"])
def test_an_outer_pi_times_ten_is_refused_even_when_resealed(tmp_path, figures):
    path = copy_of(tmp_path, "ch6_outer_pi")
    rewrite(path, lambda d: scale_pi(d, figures=figures), reseal=False)
    assert "does not match the content" in refusal(path)
    path = copy_of(tmp_path, "ch6_outer_pi")
    rewrite(path, lambda d: scale_pi(d, figures=figures), reseal=True)
    message = refusal(path)
    if figures:  # consistent gains and figures, but not the loop the settings ask for
        assert re.search(r"certificate check failed: settings.damping = 0.7 but the closed-loop damping .* of the stored gains is", message), message
    else:
        assert re.search(r"certificate check failed: controllers.healthy.c = .* not the PI of achieved kp = 0.214886, ki = 0.0811821", message), message


def test_the_outer_pi_discrete_form_is_tied_to_its_continuous_one(tmp_path):
    path = copy_of(tmp_path, "ch6_outer_pi")
    rewrite(path, lambda d: d["discrete_controllers"]["healthy"]["d"][0].__setitem__(0, 10 * d["discrete_controllers"]["healthy"]["d"][0][0]), reseal=True)
    assert "discrete_controllers.healthy.d is not the tustin discretisation of controllers.healthy at dt = 0.02 s" in refusal(path)


@pytest.mark.parametrize("name", ["ch6_outer_pi", "ch7_switched_hinf_relaxed_m4"])
def test_a_removed_digest_is_refused(tmp_path, name):
    path = copy_of(tmp_path, name)
    path.write_text("".join(line for line in path.read_text().splitlines(keepends=True) if not line.startswith("digest:")))
    assert "missing key 'digest': the file was not sealed by `quad synth`" in refusal(path)


def test_a_per_motor_file_must_be_for_its_motor(tmp_path):
    # The (valid) motor-3 design filed as the motor-1 one.
    path = tmp_path / "ch7_robust_h2_constant_m1.yaml"
    path.write_bytes((GAINS_DIR / "ch7_robust_h2_constant.yaml").read_bytes())
    rewrite(path, lambda d: d.update(name="ch7_robust_h2_constant_m1"), reseal=True)
    assert "model.args.faulty_motor = 3: the per-motor design 'ch7_robust_h2_constant_m1' is for motor 1" in refusal(path)
