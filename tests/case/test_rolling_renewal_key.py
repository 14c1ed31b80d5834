"""The ``[charge] rolling_renewal`` key: default off, range, round trip through case.toml."""

from __future__ import annotations

import tomllib

import pytest

from tribodem.case import case_to_toml, load_case
from tribodem.errors import CaseError


def test_default_is_off(write_case):
    assert load_case(write_case()).charge.rolling_renewal == 0.0


def test_value_is_read_and_written_back(write_case):
    case = load_case(write_case(extra="\n[charge]\nrolling_renewal = 1.5\n"))
    assert case.charge.rolling_renewal == 1.5
    doc = tomllib.loads(case_to_toml(case))
    assert doc["charge"]["rolling_renewal"] == 1.5


def test_negative_factor_is_refused_with_the_key(write_case):
    path = write_case(extra="\n[charge]\nrolling_renewal = -1.0\n")
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert "[charge]" in msg and "rolling_renewal" in msg and "≥ 0" in msg
