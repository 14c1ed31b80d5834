"""``tribodem advise``'s largest gain under ``[charge] area_share``: A_p/N ("equal", as
before) or the smallest A_sp,i ("exposed"); g = k_s S_m ξ z/(ε0 A_sp) ∝ 1/A_sp."""

from __future__ import annotations

import pytest
import trimesh

from tribodem.advise import case_wall_gain, settings_from_case
from tribodem.case import loads_case, resolve_case


@pytest.fixture
def resolved(tmp_path):
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    mesh.apply_scale((1.2e-4, 1.0e-4, 0.8e-4))
    mesh.export(tmp_path / "e.stl")

    def _make(rule: str):
        text = (
            '[case]\nname = "t"\nseed = 3\n[particles]\nshape = "e.stl"\ncount = 4\n'
            'spheres = 4\nsphere_fit = "cover"\nsphere_seeds = 300\n'
            f'[charge]\narea_share = "{rule}"\n'
        )
        return resolve_case(loads_case(text, source="t.toml", base_dir=tmp_path))

    return _make


def test_exposed_gain_uses_the_smallest_share(resolved):
    equal, exposed = resolved("equal"), resolved("exposed")
    g = equal.kinds[0].geometry
    ratio = g.a_sp / float(g.a_sp_spheres("exposed").min())
    assert ratio > 1.0
    assert case_wall_gain(exposed) == pytest.approx(ratio * case_wall_gain(equal), rel=1e-12, abs=0)
    assert settings_from_case(exposed).wall_gain == case_wall_gain(exposed)


def test_equal_gain_is_that_of_a_p_over_n(resolved):
    from tribodem.advise import wall_gain_hertz

    res = resolved("equal")
    c, k = res.case, res.kinds[0]
    g = wall_gain_hertz(
        c.charge.k_s,
        k.geometry.descriptors.area / k.geometry.nspheres,
        float(k.geometry.spheres[:, 3].max()),
        k.mass,
        res.impact_speed,
        k.kind.youngs_modulus,
        k.kind.poisson_ratio,
        c.drum.youngs_modulus,
        c.drum.poisson_ratio,
        c.run.stiffness_scale,
        c.area_correction,
        c.charge.gap_wall,
        c.charge.image_factor,
    )
    assert case_wall_gain(res) == g
