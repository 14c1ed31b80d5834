"""The ``[charge] stiffness_correction`` choice ``hybrid`` (docs/model.md#hybrid-correction)."""

from __future__ import annotations

import tomllib

import pytest

from tribodem.case import case_to_toml, load_case
from tribodem.errors import CaseError


def test_hybrid_is_read_applied_and_written_back(write_case):
    case = load_case(write_case(extra='\n[charge]\nstiffness_correction = "hybrid"\n'))
    assert case.charge.stiffness_correction == "hybrid"
    assert case.area_correction == ("none" if case.run.stiffness_scale == 1.0 else "hybrid")
    doc = tomllib.loads(case_to_toml(case))
    assert doc["charge"]["stiffness_correction"] == "hybrid"


def test_unknown_mode_lists_hybrid_among_the_choices(write_case):
    path = write_case(extra='\n[charge]\nstiffness_correction = "sometimes"\n')
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert "stiffness_correction" in msg and "hybrid" in msg and "quasistatic" in msg


def test_advisor_wall_gain_of_hybrid_is_the_impact_one():
    """A plain wall impact under ``hybrid`` takes the impact factor (E*_sim/E*_real)^(2/5)."""
    from tribodem.advise import wall_gain_hertz

    args = dict(
        k_s=0.02,
        a_sp=5e-7,
        r_sphere=2e-4,
        mass=5e-8,
        speed=0.3,
        e_real=8.7e9,
        nu=0.3,
        e_wall_real=2.1e11,
        nu_wall=0.3,
        stiffness_scale=1e-3,
        gap=130e-9,
        image_factor=2.0,
    )
    g = {mode: wall_gain_hertz(correction=mode, **args) for mode in ("none", "impact", "hybrid")}
    # S ~ E*^(-2/5) from delta_max, corrected back: g(impact) = g(none) (E*_sim/E*_real)^(2/5)
    assert g["impact"] == pytest.approx(g["none"] * 1e-3**0.4, rel=1e-12, abs=0)
    assert g["hybrid"] == g["impact"]
