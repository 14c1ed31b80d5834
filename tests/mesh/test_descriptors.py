"""Descriptors (docs/model.md#particle-shape) against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from tribodem.mesh.descriptors import descriptors, fill_ratio, max_diameter


def test_box_descriptors():
    a, b, c = 1e-4, 2e-4, 3e-4
    d = descriptors(trimesh.creation.box((a, b, c)))
    v, s = a * b * c, 2 * (a * b + b * c + a * c)
    assert d.volume == pytest.approx(v, rel=1e-12, abs=0)
    assert d.area == pytest.approx(s, rel=1e-12, abs=0)
    assert d.d_max == pytest.approx(math.sqrt(a * a + b * b + c * c), rel=1e-12, abs=0)
    assert d.d32 == pytest.approx(6 * v / s, rel=1e-12, abs=0)
    assert d.sphericity == pytest.approx(
        math.pi ** (1 / 3) * (6 * v) ** (2 / 3) / s, rel=1e-12, abs=0
    )
    assert d.dv == pytest.approx((6 * v / math.pi) ** (1 / 3), rel=1e-12, abs=0)


def test_sphere_descriptors_approach_one():
    d = descriptors(trimesh.creation.icosphere(5).apply_scale(2e-4))
    assert d.sphericity == pytest.approx(1.0, abs=1e-3)
    assert d.d_max == pytest.approx(4e-4, rel=1e-9, abs=0)  # antipodal vertices exist
    assert d.dv == pytest.approx(4e-4, rel=1e-3, abs=0)


def test_cube_sphericity_closed_form():
    # ζ(cube) = π^(1/3) 6^(2/3) / 6 = 0.80600
    d = descriptors(trimesh.creation.box((1e-3, 1e-3, 1e-3)))
    assert d.sphericity == pytest.approx(0.805996, rel=1e-5, abs=0)


def test_max_diameter_brute_force(rng):
    pts = rng.normal(size=(700, 3)) * 1e-4
    brute = math.sqrt(max(np.sum((p - pts) ** 2, axis=1).max() for p in pts))
    assert max_diameter(pts) == pytest.approx(brute, rel=1e-14, abs=0)


def test_fill_ratio_paper_sphere():
    # Paper Table 1, particle V: 300 spheres of 0.4 mm in a 3 mm x 5 mm drum -> 0.284
    vp = math.pi / 6 * (4e-4) ** 3
    vd = math.pi / 4 * (3e-3) ** 2 * 5e-3
    assert fill_ratio(300, vp, vd) == pytest.approx(0.2844, abs=5e-4)
