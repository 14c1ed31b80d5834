"""The ``[charge] area_share`` key: default equal, choices, one-line error, written back."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from tribodem.case import case_to_toml, load_case
from tribodem.errors import CaseError

CASES = Path(__file__).resolve().parents[2] / "cases"


def test_default_is_the_papers_equal_share(write_case):
    assert load_case(write_case()).charge.area_share == "equal"


def test_exposed_is_read_and_written_back(write_case):
    case = load_case(write_case(extra='\n[charge]\narea_share = "exposed"\n'))
    assert case.charge.area_share == "exposed"
    assert tomllib.loads(case_to_toml(case))["charge"]["area_share"] == "exposed"


def test_unknown_rule_is_refused_in_one_line_with_the_choices(write_case):
    path = write_case(extra='\n[charge]\narea_share = "exposd"\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    (line,) = str(info.value).splitlines()
    assert path.name in line and "[charge]" in line and 'area_share = "exposd"' in line
    assert "'equal', 'exposed'" in line and "did you mean 'exposed'" in line


@pytest.mark.parametrize("path", sorted(CASES.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_cases_keep_the_equal_share(path):
    assert load_case(path).charge.area_share == "equal"
