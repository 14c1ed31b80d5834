"""Meshes for the sphere-tree tests (trimesh primitives and manifold3d booleans)."""

from __future__ import annotations

import manifold3d as m3d
import numpy as np
import pytest
import trimesh

FAST = {"seeds": 600, "volume_samples_count": 12000}
"""Build options that keep each test fit to about a second."""


def from_manifold(man: m3d.Manifold) -> trimesh.Trimesh:
    mesh = man.to_mesh()
    return trimesh.Trimesh(
        np.asarray(mesh.vert_properties[:, :3], dtype=np.float64),
        np.asarray(mesh.tri_verts, dtype=np.int64),
    )


@pytest.fixture(scope="session")
def ellipsoid() -> trimesh.Trimesh:
    """Ellipsoid with semi-axes 200, 140, 100 µm (1,280 triangles)."""
    return trimesh.creation.icosphere(3).apply_scale([2e-4, 1.4e-4, 1e-4])


@pytest.fixture(scope="session")
def ball() -> trimesh.Trimesh:
    """Tessellated sphere of circumradius 1 mm (5,120 triangles)."""
    return trimesh.creation.icosphere(4, radius=1e-3)


@pytest.fixture(scope="session")
def dumbbell() -> trimesh.Trimesh:
    """Two 0.1 mm balls joined by a thin 0.03 mm neck (non-convex)."""
    a = m3d.Manifold.sphere(1e-4, 48).translate([-1.5e-4, 0, 0])
    b = m3d.Manifold.sphere(1e-4, 48).translate([1.5e-4, 0, 0])
    neck = m3d.Manifold.cylinder(3e-4, 3e-5, 3e-5, 32).rotate([0, 90, 0]).translate([-1.5e-4, 0, 0])
    return from_manifold(a + b + neck)
