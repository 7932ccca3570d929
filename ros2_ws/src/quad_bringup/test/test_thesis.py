"""``quad thesis``: the committed fidelity table is current, ``--check`` refuses a stale one, and the verdict rules.

Flying the thesis scenarios takes about a minute; these tests fly nothing. The
table's currency rests on the fingerprint of everything the flights depend on
(:func:`quad_bringup.thesis.fingerprint`): after changing flight code, a gain file,
a thesis scenario or a claim, run ``./quad thesis`` and commit ``docs/``.
"""

from __future__ import annotations

import json
import math

import pytest

from quad_bringup import fidelity, thesis
from quad_bringup.cli import repo_root

DOCS = repo_root() / "docs"


def test_the_committed_fidelity_table_is_current():
    assert thesis.stale(DOCS) == [], "run ./quad thesis and commit docs/"
    document = json.loads((DOCS / "fidelity.json").read_text())
    assert set(document["values"]) == {c.key for c in fidelity.CLAIMS}
    assert set(document["flights"]) == set(thesis.thesis_scenarios())
    for name in thesis.thesis_scenarios():  # every scenario flew, and its figures are there
        assert "error" not in document["flights"][name], document["flights"][name]
    # the replicas of every thesis figure but the output-feedback ones (7.17, 7.18: not flown)
    expected = {f"fig_6_{n}" for n in range(13, 25)} | {f"fig_7_{n}" for n in range(10, 17)}
    assert set(document["figures"]) == expected
    assert {p.stem for p in (DOCS / "figures").glob("fig_*.png")} == expected


@pytest.mark.parametrize("damage", ["fingerprint", "table", "missing"])
def test_check_refuses_a_stale_table(tmp_path, damage, capsys):
    out = tmp_path / "docs"
    out.mkdir()
    document = json.loads((DOCS / "fidelity.json").read_text())  # the committed values, made current here
    document["fingerprint"] = thesis.fingerprint(list(thesis.thesis_scenarios().values()))
    (out / "fidelity.json").write_text(json.dumps(document))
    (out / "fidelity.md").write_text(thesis.render(document))
    assert thesis.main(["--check", "--out", str(out)]) == 0
    if damage == "fingerprint":
        document = json.loads((out / "fidelity.json").read_text())
        document["fingerprint"] = "0" * 64
        (out / "fidelity.json").write_text(json.dumps(document))
        expected = "flown with other code"
    elif damage == "table":
        (out / "fidelity.md").write_text((out / "fidelity.md").read_text().replace("reproduced |", "beaten |", 1))
        expected = "not what fidelity.json renders to"
    else:
        (out / "fidelity.json").unlink()
        expected = "unreadable"
    assert thesis.main(["--check", "--out", str(out)]) == 1
    assert expected in capsys.readouterr().err


def test_target_verdicts():
    within = fidelity.Target("within", rel=0.2)
    assert within.verdict(-0.45, -0.5) is fidelity.Verdict.REPRODUCED
    assert within.verdict(-0.7, -0.5) is fidelity.Verdict.NOT_REACHED
    assert within.verdict(None, -0.5) is within.verdict(math.nan, -0.5) is fidelity.Verdict.NOT_REACHED
    lower = fidelity.Target("within", rel=0.2, better="lower")
    assert lower.verdict(0.1, 0.4) is fidelity.Verdict.BEATEN and lower.verdict(0.6, 0.4) is fidelity.Verdict.NOT_REACHED
    bound = fidelity.Target("at_most", bound=0.1, better="lower")
    assert bound.verdict(0.09, 0.09) is fidelity.Verdict.REPRODUCED
    assert bound.verdict(0.03, 0.09) is fidelity.Verdict.BEATEN
    assert bound.verdict(0.156, 0.09) is fidelity.Verdict.NOT_REACHED
    assert fidelity.Target("at_least", bound=50.0).verdict(-6.5, 70.0) is fidelity.Verdict.NOT_REACHED
    with pytest.raises(ValueError, match="Target.kind = 'about'"):
        fidelity.Target("about")


def test_every_claim_reads_flights_that_exist_or_says_why():
    """A claim on a scenario that is not shipped is n/a; it must explain why (the output-feedback design)."""
    shipped = set(thesis.thesis_scenarios())
    missing = {name for name in fidelity.SCENARIOS if name not in shipped}
    assert missing == {fidelity.OUTPUT}
    values = fidelity.measure_all({})  # nothing flown: every claim is n/a, none raises
    assert set(values) == {c.key for c in fidelity.CLAIMS} and all(v is None for v in values.values())
    for claim in fidelity.CLAIMS:
        if claim.key.startswith("ch7_output"):
            assert "Not flown" in claim.explanation


def test_every_table_row_has_its_columns():
    """A claim's text with |x'| in it must not split its row (the pipes are escaped)."""
    import re

    document = json.loads((DOCS / "fidelity.json").read_text())
    rows = [line for line in thesis.render(document).splitlines() if line.startswith("| ")]
    assert any("\\|x'\\|" in row for row in rows)
    widths = {len(re.split(r"(?<!\\)\|", row)) - 2 for row in rows}
    assert widths == {7, 4}  # claim tables (7 columns) and the flights table (4)
