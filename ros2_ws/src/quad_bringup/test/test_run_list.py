"""``quad run --list`` (and the help) name every shipped scenario, each runnable by that name."""

import pytest

from quad_bringup.run import main as quad_run
from quad_bringup.run import resolve_scenario, scenarios_dir, shipped_scenarios


def test_list_names_every_shipped_scenario_with_its_description(capsys):
    assert quad_run(["--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    files = sorted(scenarios_dir().rglob("*.yaml"))
    assert len(lines) == len(files) and len(files) >= 11  # the top level and scenarios/thesis/
    names = [line.split()[0] for line in lines]
    assert "default" in names and "thesis/iloc_switched" in names
    for name, line in zip(names, lines):
        assert resolve_scenario(name).is_file(), name  # `quad run NAME` takes exactly what is listed
        assert line.split(maxsplit=1)[1] == shipped_scenarios()[name] != "", line


def test_the_help_lists_them_too(capsys):
    with pytest.raises(SystemExit) as exit_:
        quad_run(["--help"])
    assert exit_.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "shipped scenarios: default," in out and "thesis/loe_hinf_min" in out
