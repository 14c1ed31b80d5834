"""Mirtich mass properties against closed forms and trimesh (independent code)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from tribodem.mesh.mass import mass_properties

RHO = 1500.0


def _rotated(mesh: trimesh.Trimesh, rng: np.random.Generator, offset) -> trimesh.Trimesh:
    m = mesh.copy()
    t = trimesh.transformations.random_rotation_matrix(rng.random(3))
    t[:3, 3] = offset
    m.apply_transform(t)
    return m


def test_box_closed_form():
    a, b, c = 2e-4, 3e-4, 5e-4
    mp = mass_properties(*_arrays(trimesh.creation.box((a, b, c))), density=RHO)
    m = RHO * a * b * c
    assert mp.volume == pytest.approx(a * b * c, rel=1e-12, abs=0)
    expected = m / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    np.testing.assert_allclose(mp.inertia, expected, rtol=1e-12, atol=1e-12 * expected.max())
    np.testing.assert_allclose(mp.center_of_mass, 0.0, atol=1e-18)


def test_cube_isotropic():
    s = 1e-3
    mp = mass_properties(*_arrays(trimesh.creation.box((s, s, s))), density=RHO)
    np.testing.assert_allclose(mp.principal_moments, RHO * s**5 / 6.0, rtol=1e-12)


def test_tetrahedron_closed_form():
    # Unit right tetrahedron: V = 1/6, COM = (1/4,1/4,1/4); about the origin
    # ∫x² dV = 1/60 and ∫xy dV = 1/120 (exact integrals over the simplex).
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    mp = mass_properties(v, f, density=1.0)
    assert mp.volume == pytest.approx(1.0 / 6.0, rel=1e-14, abs=0)
    np.testing.assert_allclose(mp.center_of_mass, 0.25, rtol=1e-14)
    x2, xy = 1.0 / 60.0, 1.0 / 120.0
    j_origin = np.array([[2 * x2, -xy, -xy], [-xy, 2 * x2, -xy], [-xy, -xy, 2 * x2]])
    com = mp.center_of_mass
    j_com = j_origin - mp.mass * (com @ com * np.eye(3) - np.outer(com, com))
    np.testing.assert_allclose(mp.inertia, j_com, rtol=1e-12)


def test_fine_sphere_converges_to_closed_form():
    # An icosphere is inscribed: its volume and moments approach the sphere's
    # from below with error O(h²); at subdivision 6 (81,920 faces) the volume is 1.4e-4 low
    # and the moments (∝ r⁵) 2.3e-4 low.
    r = 2e-4
    mesh = trimesh.creation.icosphere(subdivisions=6, radius=r)
    mp = mass_properties(*_arrays(mesh), density=RHO)
    v = 4.0 / 3.0 * math.pi * r**3
    assert mp.volume == pytest.approx(v, rel=2e-4, abs=0)
    np.testing.assert_allclose(mp.principal_moments, 0.4 * RHO * v * r * r, rtol=3e-4)


@pytest.mark.parametrize("offset", [(0, 0, 0), (3e-3, -2e-3, 7e-3), (10.0, 20.0, -5.0)])
@pytest.mark.parametrize("shape", ["box", "cylinder", "hull"])
def test_against_trimesh_rotated_and_off_origin(shape, offset, rng):
    base = {
        "box": trimesh.creation.box((1e-4, 2e-4, 3e-4)),
        # built at unit size: trimesh merges vertices closer than 1e-8 (absolute)
        "cylinder": trimesh.creation.cylinder(radius=1.0, height=3.0, sections=48).apply_scale(
            1e-4
        ),
        "hull": trimesh.convex.convex_hull(rng.normal(size=(60, 3)) * 1e-4),
    }[shape]
    mesh = _rotated(base, rng, offset)
    mp = mass_properties(*_arrays(mesh), density=RHO)
    ref = trimesh.triangles.mass_properties(mesh.triangles, density=RHO)
    assert mp.volume == pytest.approx(ref.volume, rel=1e-9, abs=0)
    scale = np.abs(ref.inertia).max()
    np.testing.assert_allclose(mp.inertia, ref.inertia, rtol=0, atol=1e-9 * scale)
    size = np.ptp(mesh.vertices, axis=0).max()
    np.testing.assert_allclose(mp.center_of_mass, ref.center_mass, rtol=0, atol=1e-9 * size)


def test_principal_axes_right_handed_and_diagonalise(rng):
    mesh = _rotated(trimesh.creation.box((1e-4, 2e-4, 3e-4)), rng, (0, 0, 0))
    mp = mass_properties(*_arrays(mesh), density=RHO)
    axes = mp.principal_axes
    assert np.linalg.det(axes) == pytest.approx(1.0, abs=1e-12)
    diag = axes.T @ mp.inertia @ axes
    np.testing.assert_allclose(diag, np.diag(mp.principal_moments), atol=1e-12 * diag.max())
    assert np.all(np.diff(mp.principal_moments) >= 0)


def test_inside_out_mesh_rejected():
    mesh = trimesh.creation.box((1, 1, 1))
    mesh.invert()
    with pytest.raises(ValueError, match="inside-out"):
        mass_properties(*_arrays(mesh))


def _arrays(mesh: trimesh.Trimesh):
    return mesh.vertices, mesh.faces
