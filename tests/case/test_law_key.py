"""The ``[charge] law`` key: default collision, choices, the fresh-area law's combinations."""

from __future__ import annotations

import tomllib

import pytest

from tribodem.case import case_to_toml, load_case
from tribodem.errors import CaseError


def test_default_is_the_collision_law(write_case):
    case = load_case(write_case())
    assert case.charge.law == "collision"
    assert case.area_correction == "impact"  # stiffness_scale 1e-3, the default correction


def test_fresh_area_is_read_and_written_back(write_case):
    case = load_case(write_case(extra='\n[charge]\nlaw = "fresh_area"\n'))
    assert case.charge.law == "fresh_area"
    assert tomllib.loads(case_to_toml(case))["charge"]["law"] == "fresh_area"


def test_fresh_area_uses_the_impact_correction_even_at_the_real_modulus(write_case):
    text = write_case().read_text().replace("stiffness_scale = 1e-3", "stiffness_scale = 1.0")
    plain = load_case(write_case(text))
    fresh = load_case(write_case(text + '\n[charge]\nlaw = "fresh_area"\n'))
    assert plain.area_correction == "none"
    assert fresh.area_correction == "impact"  # the real moduli reach the engines


def test_unknown_law_is_refused_with_the_choices(write_case):
    with pytest.raises(CaseError) as info:
        load_case(write_case(extra='\n[charge]\nlaw = "fresh"\n'))
    msg = str(info.value)
    assert "law" in msg and "fresh_area" in msg and "collision" in msg


@pytest.mark.parametrize(
    ("extra", "key"),
    [
        ("rolling_renewal = 1.0", "rolling_renewal"),
        ('stiffness_correction = "quasistatic"', "stiffness_correction"),
        ('stiffness_correction = "hybrid"', "stiffness_correction"),
        ('stiffness_correction = "none"', "stiffness_correction"),
    ],
)
def test_fresh_area_refuses_collision_law_devices_in_one_line(write_case, extra, key):
    path = write_case(extra=f'\n[charge]\nlaw = "fresh_area"\n{extra}\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    lines = [ln for ln in str(info.value).splitlines() if "fresh_area" in ln]
    assert len(lines) == 1
    assert "[charge]" in lines[0] and key in lines[0] and "law" in lines[0]


def test_collision_law_keeps_renewal_and_every_correction(write_case):
    extra = '\n[charge]\nlaw = "collision"\nrolling_renewal = 1.0\n'
    extra += 'stiffness_correction = "hybrid"\n'
    case = load_case(write_case(extra=extra))
    assert case.charge.rolling_renewal == 1.0 and case.area_correction == "hybrid"
