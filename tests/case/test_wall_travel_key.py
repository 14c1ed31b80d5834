"""The ``[charge] wall_travel`` key: default sphere, choices, only with the fresh-area law
(docs/model.md#travel-over-the-wall); errors name the file, the table and the key."""

from __future__ import annotations

import tomllib

import pytest

from tribodem.case import case_to_toml, load_case
from tribodem.errors import CaseError

FRESH = '\n[charge]\nlaw = "fresh_area"\n'


def test_default_is_the_sphere_rule(write_case):
    assert load_case(write_case()).charge.wall_travel == "sphere"


def test_either_is_read_and_written_back(write_case):
    case = load_case(write_case(extra=FRESH + 'wall_travel = "either"\n'))
    assert case.charge.wall_travel == "either"
    assert tomllib.loads(case_to_toml(case))["charge"]["wall_travel"] == "either"


def test_unknown_value_is_refused_naming_the_file_key_and_choices(write_case):
    path = write_case(extra=FRESH + 'wall_travel = "wall"\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    text = str(info.value)
    lines = [ln for ln in text.splitlines() if "wall_travel" in ln]
    print(text)
    assert len(lines) == 1
    assert "[charge]" in lines[0] and "'sphere'" in lines[0] and "'either'" in lines[0]
    assert str(path) in text or path.name in text


@pytest.mark.parametrize("law", ["", 'law = "collision"\n'])
def test_either_is_refused_with_the_collision_law_in_one_line(write_case, law):
    path = write_case(extra=f'\n[charge]\n{law}wall_travel = "either"\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    text = str(info.value)
    lines = [ln for ln in text.splitlines() if "wall_travel" in ln]
    print(text)
    assert len(lines) == 1
    assert "[charge]" in lines[0] and "fresh_area" in lines[0] and "collision" in lines[0]
    assert 'set law = "fresh_area" or wall_travel = "sphere"' in lines[0]  # the remedy
    assert str(path) in text or path.name in text
