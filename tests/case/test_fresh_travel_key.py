"""The ``[charge] fresh_travel`` key (docs/model.md#travel-at-the-footprints-resolution):
default path, choices, only with the fresh-area law, written back (the reference DEM's
side: tests/refdem/test_fresh_travel.py)."""

from __future__ import annotations

import tomllib

import pytest

from tribodem.case import case_to_toml, load_case
from tribodem.errors import CaseError

FRESH = '\n[charge]\nlaw = "fresh_area"\n'


def test_default_is_the_path_rule(write_case):
    assert load_case(write_case()).charge.fresh_travel == "path"
    assert load_case(write_case(extra=FRESH)).charge.fresh_travel == "path"


def test_footprint_is_read_and_written_back(write_case):
    case = load_case(write_case(extra=FRESH + 'fresh_travel = "footprint"\n'))
    assert case.charge.fresh_travel == "footprint"
    assert tomllib.loads(case_to_toml(case))["charge"]["fresh_travel"] == "footprint"


def test_unknown_rule_is_refused_in_one_line_with_the_choices(write_case):
    path = write_case(extra=FRESH + 'fresh_travel = "foot"\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    (line,) = str(info.value).splitlines()
    assert path.name in line and 'fresh_travel = "foot"' in line
    assert "'path', 'footprint'" in line


def test_footprint_with_the_collision_law_is_refused(write_case):
    path = write_case(extra='\n[charge]\nfresh_travel = "footprint"\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert 'fresh_travel = "footprint" with law = "collision"' in msg
    assert 'law = "fresh_area"' in msg
