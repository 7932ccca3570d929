"""Campaign specs expand deterministically; keys follow the configuration and the code; the journal survives a kill.

No cluster here (see test_campaign.py for the engine).
"""

import json
import os
from pathlib import Path

import pytest
import yaml

from quad_bringup.campaign import identity
from quad_bringup.campaign.identity import canonical_json, flight_key
from quad_bringup.campaign.journal import Journal
from quad_bringup.campaign.spec import CampaignError, expand, load_spec, parse_path, set_path
from quad_bringup.campaign.table import build_table, describe_scenario

SPEC = {
    "name": "expand",
    "base": "default",
    "set": {
        "duration_s": 2.0,
        "faults": [{"type": "loss_of_motor", "motor": 3, "random": {"seed": 1, "start": 0.5, "end": 1.8, "mean_on": 0.4, "mean_off": 0.4, "min_dwell": 0.2}}],
    },
    "axes": [
        {
            "name": "motor",
            "points": [
                {"label": 1, "set": {"faults.0.motor": 1}, "vars": {"suffix": "_m1"}},
                {"label": 3, "set": {"faults.0.motor": 3}, "vars": {"suffix": ""}},
            ],
        },
        {
            "name": "scheme",
            "points": [
                {"label": "ch6", "set": {"controller": "switched", "inner_design": {"template": "ch6_ilom_inner{motor[suffix]}"}}},
                {
                    "label": "ch7",
                    "set": {"controller": "min_switching", "inner_design": {"template": "ch7_switched_hinf_min{motor[suffix]}"}, "detector": None},
                },
            ],
        },
        {"name": "dwell", "keys": ["faults[0].random.min_dwell", "faults[0].random.mean_on"], "range": {"start": 0.1, "stop": 0.4, "step": 0.1}},
        {"name": "mass", "key": "vehicle.mass", "random": {"distribution": "uniform", "low": 0.45, "high": 0.49, "seed": 7, "count": 2}},
        {"name": "seeds", "zip": {"seed": [1, 2], "faults[0].random.seed": [11, 12]}},
    ],
}


def write(tmp_path: Path, spec: dict, name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def test_the_same_spec_expands_to_the_same_flights_in_product_order(tmp_path):
    first = expand(load_spec(write(tmp_path, SPEC, "a.yaml")))
    again = expand(load_spec(write(tmp_path, SPEC, "b.yaml")))
    assert len(first) == 2 * 2 * 3 * 2 * 2
    assert [canonical_json(f.scenario) for f in first] == [canonical_json(f.scenario) for f in again]
    assert [f.labels for f in first] == [f.labels for f in again]
    # the first axis varies slowest, the last fastest
    assert [dict(f.labels)["motor"] for f in first[:24]] == [1] * 24 and dict(first[24].labels)["motor"] == 3
    assert [dict(f.labels)["seeds"] for f in first[:4]] == [1, 2, 1, 2]
    ch7 = next(f for f in first if dict(f.labels) == {**dict(f.labels), "motor": 1, "scheme": "ch7"})
    assert ch7.scenario["inner_design"] == "ch7_switched_hinf_min_m1"  # the template read the motor's vars
    assert "detector" not in ch7.scenario  # null removes the key
    assert ch7.scenario["faults"][0]["motor"] == 1
    assert [dict(f.labels)["dwell"] for f in first[:12:4]] == [0.1, 0.2, 0.3]  # rounded, not 0.30000000000000004
    assert first[4].scenario["faults"][0]["random"]["mean_on"] == first[4].scenario["faults"][0]["random"]["min_dwell"] == 0.2
    masses = sorted({f.scenario["vehicle"]["mass"] for f in first})
    assert len(masses) == 2 and all(0.45 <= m < 0.49 for m in masses)
    assert first[1].scenario["seed"] == 2 and first[1].scenario["faults"][0]["random"]["seed"] == 12


def test_a_different_draw_seed_gives_other_values(tmp_path):
    other = json.loads(json.dumps(SPEC))
    other["axes"][3]["random"]["seed"] = 8
    mass = lambda spec, name: sorted({f.scenario["vehicle"]["mass"] for f in expand(load_spec(write(tmp_path, spec, name)))})  # noqa: E731
    assert mass(SPEC, "a.yaml") != mass(other, "b.yaml")


def test_the_flight_key_covers_configuration_kpi_options_code_and_gains_but_not_labels(tmp_path):
    flight = expand(load_spec(write(tmp_path, SPEC)))[0]
    kpi = {"band_m_s": 0.1, "hold_s": 1.0}
    key = flight_key(flight.scenario, kpi, "code-a")
    assert flight_key({**flight.scenario, "name": "other", "description": "x"}, kpi, "code-a") == key
    assert flight_key({**flight.scenario, "seed": 99}, kpi, "code-a") != key
    assert flight_key(flight.scenario, {**kpi, "hold_s": 0.5}, "code-a") != key
    assert flight_key(flight.scenario, kpi, "code-b") != key
    gains = tmp_path / "gains"
    gains.mkdir()
    (gains / "d.yaml").write_text("a: 1\n")
    with_gains = {**flight.scenario, "gains_dir": str(gains)}
    before = flight_key(with_gains, kpi, "code-a")
    (gains / "d.yaml").write_text("a: 2\n")
    assert flight_key(with_gains, kpi, "code-a") != before


def test_the_code_digest_follows_the_flight_code(tmp_path, monkeypatch):
    digest = identity.code_digest()
    assert len(digest) == 64 and identity.code_digest() == digest
    # Hash a copy of a flight package with one byte changed: another digest.
    fake = tmp_path / "quad_fake"
    fake.mkdir()
    (fake / "__init__.py").write_text("X = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(identity, "FLIGHT_PACKAGES", (*identity.FLIGHT_PACKAGES, "quad_fake"))
    identity.code_digest.cache_clear()
    try:
        with_fake = identity.code_digest()
        (fake / "__init__.py").write_text("X = 2\n")
        identity.code_digest.cache_clear()
        assert identity.code_digest() != with_fake
    finally:
        identity.code_digest.cache_clear()


@pytest.mark.parametrize(
    "change, expected",
    [
        ({"axes": [{"name": "motor", "key": "faults[3].motor", "values": [1]}]}, "axis 'motor' = 1: key 'faults[3].motor': no entry [3]"),
        ({"axes": [{"name": "m", "key": "faults[0]..motor", "values": [1]}]}, "expected a dotted key"),
        ({"axes": [{"name": "m", "key": "seed", "values": [1], "range": {"start": 0, "stop": 1, "step": 1}}]}, "expected exactly one of"),
        ({"axes": [{"name": "m", "key": "seed", "random": {"distribution": "gamma", "seed": 1, "count": 2}}]}, "'distribution' = 'gamma'"),
        ({"axes": [{"name": "m", "key": "seed", "values": [1, 1]}]}, "repeated label"),
        ({"axes": [{"name": "s", "points": [{"label": "a", "set": {"inner_design": {"template": "x{nope}"}}}]}]}, "template 'x{nope}'"),
        ({"base": "no_such_scenario"}, "'base' = 'no_such_scenario'"),
        ({"colour": 1}, "unknown key(s) ['colour']"),
    ],
)
def test_a_bad_spec_fails_in_one_line_naming_the_file_and_the_axis(tmp_path, change, expected):
    path = write(tmp_path, {**SPEC, **change})
    with pytest.raises(CampaignError) as info:
        expand(load_spec(path))
    message = str(info.value)
    assert message.startswith(str(path)) and expected in message and "\n" not in message


def test_set_path_creates_mappings_and_removes_keys():
    data = {"faults": [{"motor": 3}], "detector": {"a": 1}}
    set_path(data, "vehicle.mass", 0.5)
    set_path(data, "faults[0].random.seed", 4)
    set_path(data, "detector", None)
    assert data == {"faults": [{"motor": 3, "random": {"seed": 4}}], "vehicle": {"mass": 0.5}}
    assert parse_path("faults.0.random") == parse_path("faults[0].random") == ("faults", 0, "random")


def test_the_descriptors_come_from_the_scenario_whatever_the_axes(tmp_path):
    flights = expand(load_spec(write(tmp_path, SPEC)))
    described = describe_scenario(flights[4].scenario)
    assert described["motor"] == 1 and described["family"] == "loss_of_motor" and described["scheme"] == "switched"
    assert described["dwell_s"] == 0.2 and described["inner_design"] == "ch6_ilom_inner_m1"
    assert described["shortest_period_s"] is not None and described["shortest_period_s"] <= 2.0
    assert (
        describe_scenario({"controller": "switched", "faults": [{"type": "loss_of_motor", "motor": 2, "intervals": [[1, 3], [4, 9]]}], "duration_s": 6})[
            "dwell_s"
        ]
        == 1.0
    )


def test_a_table_of_unflown_flights_has_every_row_pending(tmp_path):
    flights = expand(load_spec(write(tmp_path, SPEC)))[:4]
    table = build_table(flights, {}, [f"k{i}" for i in range(4)])
    assert table.num_rows == 4 and table.column("status").to_pylist() == ["pending"] * 4
    assert json.loads(table.column("scenario")[0].as_py()) == flights[0].scenario


def test_the_journal_keeps_every_complete_record_across_a_torn_line(tmp_path):
    journal = Journal(tmp_path)
    journal.append("a", {"status": "flown", "x": 1})
    journal.append("b", {"status": "error", "error": "boom"})
    journal.close()
    with open(tmp_path / "journal.jsonl", "ab") as stream:
        stream.write(b'{"key": "c", "status": "fl')  # a kill -9 in the middle of a write
    contents = Journal(tmp_path).read()
    assert sorted(contents.records) == ["a", "b"] and contents.skipped == 1
    journal = Journal(tmp_path)
    journal.append("d", {"status": "flown"})
    journal.close()
    contents = Journal(tmp_path).read()
    assert sorted(contents.records) == ["a", "b", "d"] and contents.skipped == 1


def test_one_campaign_at_a_time_owns_a_directory(tmp_path):
    owner = Journal(tmp_path)
    owner.lock()
    try:
        with pytest.raises(CampaignError, match="another campaign is running"):
            Journal(tmp_path).lock()
    finally:
        owner.close()
    again = Journal(tmp_path)
    again.lock()
    again.close()
    assert os.path.exists(tmp_path / "journal.lock")


def test_the_shipped_specs_expand_to_distinct_flights():
    from quad_bringup.campaign.cli import campaigns_dir

    sizes = {}
    for path in sorted(campaigns_dir().glob("*.yaml")):
        flights = expand(load_spec(path))
        sizes[path.stem] = len(flights)
        assert len({canonical_json(f.scenario) for f in flights}) == len(flights), f"{path.stem}: two flights are the same"
    assert sizes == {"certificate_boundary": 72, "fault_matrix": 64, "fault_space": 120, "thesis_random_ilom": 100}


def test_a_check_sorts_flights_into_ok_refused_and_invalid():
    from quad_bringup.campaign.flight import check_flight

    base = yaml.safe_load((Path(__file__).parents[1] / "scenarios" / "default.yaml").read_text())
    base["duration_s"] = 1.0
    code = identity.code_digest()
    cases = {
        "ok": ({}, code),
        "no gains": ({"inner_design": "ch6_no_such_inner"}, code),
        "another vehicle's gains": ({"model": {"vehicle": {"mass": 0.6}}}, code),
        "a replaced node": ({"node_modules": {"quad_fdd": "json"}}, code),
        "a bad value": ({"faults": [{"type": "loss_of_motor", "motor": 7, "intervals": [[0.2, 0.5]]}]}, code),
        "other code": ({}, "0" * 64),
    }
    got = {name: check_flight({**base, **change}, "c: flight 0", digest) for name, (change, digest) in cases.items()}
    assert {name: c.status for name, c in got.items()} == {
        "ok": "ok",
        "no gains": "refused",
        "another vehicle's gains": "refused",
        "a replaced node": "refused",
        "a bad value": "invalid",
        "other code": "invalid",
    }
    assert got["ok"].scenario is not None and got["no gains"].scenario is None
    assert all(c.message.startswith("c: flight 0") for name, c in got.items() if name != "ok")
