"""``--set table.key=value`` overrides: parsing, addressing kinds, errors."""

from __future__ import annotations

import pytest

from tribodem.case import apply_overrides, load_case
from tribodem.case.overrides import parse_value
from tribodem.errors import CaseError


def test_values_are_read_as_toml_or_as_text():
    assert parse_value("3e-3") == 3e-3 and isinstance(parse_value("40"), int)
    assert parse_value("true") is True
    assert parse_value('"x y"') == "x y"
    assert parse_value("0.1 rayleigh") == "0.1 rayleigh"


def test_overrides_apply_before_validation_and_are_recorded(write_case):
    opts = ["drum.rpm=20", "particles.count=7", "run.timestep=0.1 rayleigh", "case.name=renamed"]
    case = load_case(write_case(), overrides=opts)
    assert case.drum.rpm == 20.0 and case.particles[0].count == 7
    assert case.run.timestep_rayleigh == 0.1 and case.name == "renamed"
    assert case.overrides == tuple(opts)


def test_an_override_is_validated_like_the_file(write_case):
    with pytest.raises(CaseError, match=r"diameter = 3\.0 m: implausible"):
        load_case(write_case(), overrides=["drum.diameter=3.0"])


def test_kinds_by_number_or_name():
    doc = {"particles": [{"name": "a", "count": 1}, {"name": "b", "count": 2}]}
    out = apply_overrides(doc, ["particles.2.count=5", "particles.a.spheres=4"])
    assert out["particles"] == [{"name": "a", "count": 1, "spheres": 4}, {"name": "b", "count": 5}]
    assert doc["particles"][1]["count"] == 2  # the input is not modified
    every = apply_overrides(doc, ["particles.count=9"])
    assert [k["count"] for k in every["particles"]] == [9, 9]


@pytest.mark.parametrize(
    ("opt", "match"),
    [
        ("drum.rpm", "expected table.key=value"),
        ("drums.rpm=2", "unknown table 'drums' \\(did you mean 'drum'\\?\\)"),
        ("drum.rmp=2", "unknown key 'rmp' in \\[drum\\] \\(did you mean 'rpm'\\?\\)"),
        ("particles.3.count=2", "particle kind #3 does not exist"),
        ("particles.c.count=2", "no particle kind named 'c'"),
        ("drum.1.rpm=2", "only particles takes an index"),
    ],
)
def test_bad_overrides(opt, match):
    doc = {"particles": [{"name": "a"}, {"name": "b"}], "drum": {}}
    with pytest.raises(CaseError, match=match):
        apply_overrides(doc, [opt])
