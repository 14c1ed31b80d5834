"""Drum STL: exact triangle count, watertight, outward, readable by the loader."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.errors import MeshError
from tribodem.mesh.drum import drum_layouts, make_drum, write_ascii_stl
from tribodem.mesh.io import load_mesh


def test_paper_drum():
    d = make_drum(3e-3, 5e-3, 504)
    m = d.mesh
    assert len(m.faces) == 504
    assert m.is_watertight and m.is_winding_consistent and m.volume > 0
    assert (d.segments, d.rings) == (126, 1)
    # Volume of an inscribed n-gon prism: n/2 R² sin(2π/n) L
    expect = 0.5 * 126 * 1.5e-3**2 * math.sin(2 * math.pi / 126) * 5e-3
    assert d.volume == pytest.approx(expect, rel=1e-12, abs=0)
    assert d.area_deficit == pytest.approx(1 - expect / d.cylinder_volume, rel=1e-9, abs=0)
    assert d.max_radial_gap == pytest.approx(
        1.5e-3 * (1 - math.cos(math.pi / 126)), rel=1e-12, abs=0
    )
    # axis x, centred: the bounding box is symmetric about the origin
    np.testing.assert_allclose(m.bounds[0], -m.bounds[1], atol=1e-15)
    assert m.bounds[1][0] == pytest.approx(2.5e-3, rel=1e-6, abs=0)


def test_normals_point_outward():
    m = make_drum(3e-3, 5e-3, 504).mesh
    centres = m.triangles_center
    radial = centres.copy()
    radial[:, 0] = 0.0
    side = np.abs(np.abs(centres[:, 0]) - 2.5e-3) > 1e-12
    n = m.face_normals
    assert np.all(np.einsum("ij,ij->i", n[side], radial[side]) > 0)
    assert np.all(np.sign(n[~side, 0]) == np.sign(centres[~side, 0]))


@pytest.mark.parametrize("triangles", [96, 200, 504, 1000])
def test_every_layout_is_exact(triangles):
    for n, k in drum_layouts(triangles):
        d = make_drum(3e-3, 5e-3, triangles, segments=n)
        assert len(d.mesh.faces) == triangles and d.rings == k and d.mesh.is_watertight


def test_impossible_count_lists_alternatives():
    with pytest.raises(MeshError, match=r"nearby possible counts: .*504"):
        make_drum(3e-3, 5e-3, 503)


def test_ascii_stl_roundtrip(tmp_path):
    d = make_drum(3e-3, 5e-3, 504)
    path = tmp_path / "drum.stl"
    write_ascii_stl(d.mesh, path)
    assert path.read_text().startswith("solid drum")
    back = load_mesh(path, check_size=False)
    assert len(back.faces) == 504
    assert back.volume == pytest.approx(d.volume, rel=1e-12, abs=0)


@pytest.mark.parametrize(("triangles", "segments"), [(504, None), (96, 12), (1000, 25)])
def test_wall_and_caps_split_the_drum(triangles, segments):
    """The cylinder and the caps hold every face of the drum once: 2 n k and 2 n triangles,
    the caps at x = ±L/2 with normals ±x, the cylinder's faces at radius ≈ R."""
    d = make_drum(3e-3, 5e-3, triangles, segments=segments)
    wall, caps = d.wall(), d.caps()
    n, k = d.segments, d.rings
    assert len(wall.faces) == 2 * n * k and len(caps.faces) == 2 * n
    assert len(wall.faces) + len(caps.faces) == len(d.mesh.faces)
    assert np.allclose(np.abs(caps.vertices[:, 0]), 2.5e-3, rtol=0, atol=1e-15)
    assert np.allclose(np.abs(caps.face_normals[:, 0]), 1.0, atol=1e-12)
    assert np.allclose(wall.face_normals[:, 0], 0.0, atol=1e-12)
    both = np.vstack([wall.triangles, caps.triangles])
    assert np.array_equal(both, d.mesh.triangles)  # the same triangles, the same winding
    assert abs(wall.area + caps.area - d.mesh.area) < 1e-12 * d.mesh.area
