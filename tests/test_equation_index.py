"""docs/equations.md, the thesis equation -> code index, is what the code's citations give."""

from pathlib import Path

from quad_bringup import equation_index as ei

ROOT = Path(__file__).resolve().parents[1]
INDEX = ROOT / "docs" / "equations.md"


def test_the_committed_index_is_current():
    # Regenerated from every package module's docstrings and comments; a citation added,
    # moved or removed without `quad equations` fails here.
    expected = ei.render(ei.build_index(ROOT / "ros2_ws" / "src"))
    assert INDEX.read_text(encoding="utf-8") == expected, "docs/equations.md is stale: run `./quad equations`"


def test_check_fails_on_a_drifting_file(tmp_path):
    current = tmp_path / "equations.md"
    assert ei.main(["--out", str(current)]) == 0 and ei.main(["--check", "--out", str(current)]) == 0
    current.write_text(current.read_text().replace("| (6.42) |", "| (6.43) |"))
    assert ei.main(["--check", "--out", str(current)]) == 1
    assert ei.main(["--check", "--out", str(tmp_path / "missing.md")]) == 1


def test_citations_are_attributed_to_the_innermost_definition(tmp_path):
    source = '''"""Module citing Theorem 6.4.2 and eqs. (4.36)-(4.38)."""


class Loop:
    """Remarks 4 and 6; (0.5) and (5.0) are values, (3.2) is outside chapters 4-7."""

    def step(self):
        """Implements (6.61)."""
        return 1  # the bound of eq. 6.42


def free():
    x = 2  # Table 5.2, Fig. 6.14
    return x
'''
    index = ei.module_citations(source, "pkg.mod")
    by_label = {ref.label(): sorted(owners) for ref, owners in index.items()}
    assert by_label == {
        "Theorem 6.4.2": ["pkg.mod"],
        "(4.36)": ["pkg.mod"],
        "(4.37)": ["pkg.mod"],
        "(4.38)": ["pkg.mod"],
        "Remark 4": ["pkg.mod.Loop"],
        "Remark 6": ["pkg.mod.Loop"],
        "(6.61)": ["pkg.mod.Loop.step"],
        "(6.42)": ["pkg.mod.Loop.step"],
        "Table 5.2": ["pkg.mod.free"],
        "Figure 6.14": ["pkg.mod.free"],
    }


def test_the_index_names_the_switching_certificates():
    text = INDEX.read_text(encoding="utf-8")
    row = next(line for line in text.splitlines() if line.startswith("| (6.42) |"))
    assert "`quad_control.gains.switching_certificates.verify_average_dwell_time`" in row
    assert "`quad_control.synthesis.dwell_time.average_dwell_time`" in row
