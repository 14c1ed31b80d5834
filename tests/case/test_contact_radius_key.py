"""The ``[charge] contact_radius`` key: default sphere, choices, only with the fresh-area law,
and the radius a kind gives (docs/model.md#contact-radius-of-the-fresh-area-law)."""

from __future__ import annotations

import tomllib

import pytest

from tribodem.case import case_to_toml, load_case, resolve_case
from tribodem.errors import CaseError

FRESH = '\n[charge]\nlaw = "fresh_area"\n'


def test_default_is_the_sphere_radius(write_case):
    assert load_case(write_case()).charge.contact_radius == "sphere"


def test_particle_is_read_and_written_back(write_case):
    case = load_case(write_case(extra=FRESH + 'contact_radius = "particle"\n'))
    assert case.charge.contact_radius == "particle"
    assert tomllib.loads(case_to_toml(case))["charge"]["contact_radius"] == "particle"


def test_unknown_value_is_refused_naming_the_key_and_the_choices(write_case):
    with pytest.raises(CaseError) as info:
        load_case(write_case(extra=FRESH + 'contact_radius = "curvature"\n'))
    lines = [ln for ln in str(info.value).splitlines() if "contact_radius" in ln]
    print(lines)
    assert len(lines) == 1
    assert "[charge]" in lines[0] and "'sphere'" in lines[0] and "'particle'" in lines[0]


@pytest.mark.parametrize("law", ["", 'law = "collision"\n'])
def test_particle_is_refused_with_the_collision_law_in_one_line(write_case, law):
    with pytest.raises(CaseError) as info:
        load_case(write_case(extra=f'\n[charge]\n{law}contact_radius = "particle"\n'))
    lines = [ln for ln in str(info.value).splitlines() if "contact_radius" in ln]
    print(lines)
    assert len(lines) == 1
    assert "[charge]" in lines[0] and "fresh_area" in lines[0] and "collision" in lines[0]


def test_a_single_sphere_kind_gives_its_own_radius_exactly(write_case):
    res = resolve_case(load_case(write_case(extra=FRESH + 'contact_radius = "particle"\n')))
    g = res.kinds[0].geometry
    assert g.nspheres == 1
    assert g.contact_radius("particle") == g.spheres[0, 3]  # bit for bit: N = 1 unchanged
    assert g.contact_radius("particle") == 0.5 * g.descriptors.dv
    assert g.contact_radius("sphere") == 0.0
    with pytest.raises(CaseError, match="contact_radius"):
        g.contact_radius("curvature")
