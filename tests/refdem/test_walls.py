"""Triangle closest points and mesh topology of the reference walls."""

from __future__ import annotations

import numpy as np
import trimesh

from tribodem.mesh.drum import make_drum
from tribodem.refdem.walls import closest_points, mesh_topology


def test_closest_points_match_dense_sampling():
    """No sampled point of the triangle is closer than the returned one, and the
    region code is consistent with the barycentric position of that point."""
    rng = np.random.default_rng(1234)
    n = 2000
    a, b, c = rng.normal(size=(3, n, 3))
    p = 2.0 * rng.normal(size=(n, 3))
    q, region = closest_points(p, a, b, c)
    best = np.full(n, np.inf)
    for u in np.linspace(0.0, 1.0, 61):
        for v in np.linspace(0.0, 1.0 - u, max(2, int(61 * (1.0 - u)))):
            best = np.minimum(best, np.linalg.norm(p - (a + u * (b - a) + v * (c - a)), axis=1))
    d = np.linalg.norm(p - q, axis=1)
    assert np.all(d <= best + 1e-12)
    corners = {1: a, 2: b, 3: c}
    for code, pt in corners.items():
        sel = region == code
        assert sel.any() and np.allclose(q[sel], pt[sel], atol=1e-12)
    # face points: p - q is along the normal
    face = region == 0
    nrm = np.cross(b - a, c - a)
    assert np.allclose(np.linalg.norm(np.cross(p[face] - q[face], nrm[face]), axis=1), 0.0,
                       atol=1e-9 * np.linalg.norm(nrm[face], axis=1).max())


def test_cube_topology_counts_each_edge_and_corner_once():
    cube = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    topo = mesh_topology(np.asarray(cube.vertices), np.asarray(cube.faces))
    assert topo.group.max() + 1 == 6  # six coplanar pairs
    # 12 cube edges, each active on one triangle; the 6 face diagonals inactive
    assert topo.active[:, 4:].sum() == 12
    # 8 corners, each active on exactly one triangle
    assert topo.active[:, 1:4].sum() == 8


def test_drum_lateral_strips_are_coplanar_groups():
    drum = make_drum(3e-3, 5e-3, 504)
    topo = mesh_topology(np.asarray(drum.mesh.vertices), np.asarray(drum.mesh.faces))
    # one group per side segment plus the two end caps
    assert topo.group.max() + 1 == drum.segments + 2
    # vertices on the side lie on straight axial lines: their corners are inactive;
    # only the rim vertices (cap-side junction) can have an active corner
    assert topo.active[:, 1:4].sum() <= 2 * drum.segments
