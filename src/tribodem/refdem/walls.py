"""Triangle-mesh walls: topology, closest points and contact filtering (SI units).

A sphere touches a triangle at the triangle's point closest to its centre, in
the interior (face), on an edge or at a corner (Ericson 2005, §5.1.5). As in
LIGGGHTS 3.8's ``TriMesh`` / ``SurfaceMesh``, edge and corner contacts are
only taken where that edge or corner is *active*, so that a sphere resting on
a shared edge or vertex is pushed once, not once per triangle:

- an edge shared by two coplanar triangles (|n_a·n_b| ≥ 1 - 1e-5) is inactive
  on both; one shared by non-coplanar triangles is active on the triangle with
  the larger index only; an unshared edge is active;
- a corner is inactive if two of the edges meeting there are colinear (the
  vertex lies on a straight line) or if none of them is active; otherwise it
  is active on the triangle with the largest index that holds it;
- among the face contacts of one sphere with one group of coplanar,
  node-connected triangles only one counts (``coplanarContactAlready``), and
  its tangential history is shared by the group.

References
----------
.. [1] C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann 2005, §5.1.5.
.. [2] LIGGGHTS-PUBLIC 3.8, ``tri_mesh_I.h``, ``surface_mesh_I.h``
   (``handleSharedEdge``, ``handleCorner``), ``fix_contact_history_mesh_I.h``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["REGION_FACE", "MeshTopology", "closest_points", "mesh_topology"]

CURVATURE = 1.0 - 1.0e-5
"""|n_a·n_b| at or above which two triangles count as coplanar (LIGGGHTS default) [-]."""

COLINEAR = 1.0 - 1.0e-10
"""|cos| above which two edges at a vertex count as colinear [-]."""

REGION_FACE = 0
"""Closest-point region codes: 0 face, 1..3 corner of node 0..2, 4..6 edge 0..2
(edge k runs from node k to node k+1)."""


@dataclass(frozen=True)
class MeshTopology:
    """Per-triangle data of a wall mesh that do not change when it moves rigidly.

    Attributes
    ----------
    faces : (m, 3) int
        Vertex indices per triangle.
    active : (m, 7) bool
        Whether a contact in region 0..6 (see :data:`REGION_FACE`) counts.
    group : (m,) int
        Coplanar group id (connected node-neighbours with parallel normals).
    bound_radius : (m,) float
        Radius of the sphere about the centroid that holds the triangle [m].
    """

    faces: NDArray[np.int64]
    active: NDArray[np.bool_]
    group: NDArray[np.int64]
    bound_radius: NDArray[np.float64]


class _UnionFind:
    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def find(self, a: int) -> int:
        while self.parent[a] != a:
            self.parent[a] = self.parent[self.parent[a]]
            a = self.parent[a]
        return a

    def union(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)


def mesh_topology(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> MeshTopology:
    """Edge/corner activity, coplanar groups and bounding radii of a triangle mesh.

    ``vertices`` (nv, 3) [m], ``faces`` (m, 3) int; vertices must be merged
    (shared corners share an index), as ``load_mesh`` returns them.
    """
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    m = f.shape[0]
    tri = v[f]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    centroid = tri.mean(axis=1)
    bound = np.linalg.norm(tri - centroid[:, None, :], axis=2).max(axis=1)

    def coplanar(a: int, b: int) -> bool:
        return abs(float(normal[a] @ normal[b])) >= CURVATURE

    active = np.ones((m, 7), dtype=bool)
    edge_owner: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for t in range(m):
        for k in range(3):
            a, b = int(f[t, k]), int(f[t, (k + 1) % 3])
            edge_owner.setdefault((min(a, b), max(a, b)), []).append((t, k))
    for owners in edge_owner.values():
        if len(owners) < 2:
            continue
        (ta, ka), (tb, kb) = owners[0], owners[1]
        if coplanar(ta, tb):
            active[ta, 4 + ka] = active[tb, 4 + kb] = False
        else:
            lo, hi = ((ta, ka), (tb, kb)) if ta < tb else ((tb, kb), (ta, ka))
            active[lo[0], 4 + lo[1]] = False
            active[hi[0], 4 + hi[1]] = True

    uf = _UnionFind(m)
    node_tris: dict[int, list[tuple[int, int]]] = {}
    for t in range(m):
        for k in range(3):
            node_tris.setdefault(int(f[t, k]), []).append((t, k))
    for node, holders in node_tris.items():
        tris = [t for t, _ in holders]
        for i, ta in enumerate(tris):
            for tb in tris[i + 1 :]:
                if coplanar(ta, tb):
                    uf.union(ta, tb)
        # corner rule (handleCorner): colinear edges or no active edge -> inactive
        dirs, ends, any_active = [], [], False
        for t, k in holders:
            for other, edge in ((int(f[t, (k + 1) % 3]), k), (int(f[t, (k + 2) % 3]), (k + 2) % 3)):
                d = v[other] - v[node]
                dirs.append(d / np.linalg.norm(d))
                ends.append(other)
                any_active |= bool(active[t, 4 + edge])
        colinear = any(
            abs(float(dirs[i] @ dirs[j])) > COLINEAR and ends[i] != ends[j]
            for i in range(len(dirs))
            for j in range(i + 1, len(dirs))
        )
        top = max(tris)
        for t, k in holders:
            active[t, 1 + k] = (not colinear) and any_active and t == top
    roots = np.array([uf.find(t) for t in range(m)])
    _, group = np.unique(roots, return_inverse=True)
    return MeshTopology(faces=f, active=active, group=group.astype(np.int64), bound_radius=bound)


def closest_points(
    p: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Closest points on triangles (a, b, c) to points p, all (n, 3) [m].

    Returns the points (n, 3) and the region code (n,) (0 face, 1..3 corner,
    4..6 edge ab, bc, ca), by Ericson's Voronoi-region tests [1].
    """
    ab = b - a
    ac = c - a
    ap = p - a
    d1 = np.einsum("ij,ij->i", ab, ap)
    d2 = np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3 = np.einsum("ij,ij->i", ab, bp)
    d4 = np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5 = np.einsum("ij,ij->i", ab, cp)
    d6 = np.einsum("ij,ij->i", ac, cp)
    vc = d1 * d4 - d3 * d2
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4

    # region codes, lowest priority first so that Ericson's test order wins
    region = np.zeros(p.shape[0], dtype=np.int64)
    region[(va <= 0.0) & ((d4 - d3) >= 0.0) & ((d5 - d6) >= 0.0)] = 5
    region[(vb <= 0.0) & (d2 >= 0.0) & (d6 <= 0.0)] = 6
    region[(d6 >= 0.0) & (d5 <= d6)] = 3
    region[(vc <= 0.0) & (d1 >= 0.0) & (d3 <= 0.0)] = 4
    region[(d3 >= 0.0) & (d4 <= d3)] = 2
    region[(d1 <= 0.0) & (d2 <= 0.0)] = 1

    # barycentric weights s on b, t on c, per region
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = 1.0 / (va + vb + vc)
        s = vb * denom
        t = vc * denom
        e_ab = region == 4
        s[e_ab], t[e_ab] = d1[e_ab] / (d1[e_ab] - d3[e_ab]), 0.0
        e_ca = region == 6
        s[e_ca], t[e_ca] = 0.0, d2[e_ca] / (d2[e_ca] - d6[e_ca])
        e_bc = region == 5
        w = (d4[e_bc] - d3[e_bc]) / ((d4[e_bc] - d3[e_bc]) + (d5[e_bc] - d6[e_bc]))
        s[e_bc], t[e_bc] = 1.0 - w, w
    corner = (region >= 1) & (region <= 3)
    s[corner] = (region[corner] == 2).astype(float)
    t[corner] = (region[corner] == 3).astype(float)
    q = a + s[:, None] * ab + t[:, None] * ac
    return q, region
