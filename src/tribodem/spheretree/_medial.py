"""Medial-axis approximation: surface seeds, Voronoi vertices, medial spheres.

Bradshaw & O'Sullivan (2004) §4: the Voronoi vertices of dense surface samples
that lie inside the solid approximate its medial axis; the sphere centred on
such a vertex through its nearest seeds touches the surface and is (nearly)
maximal. Works in normalised units (lengths / D_v).

References
----------
.. [1] G. Bradshaw, C. O'Sullivan, "Adaptive medial-axis approximation for
   sphere-tree construction", ACM TOG 23(1):1-26, 2004.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import QhullError, Voronoi, cKDTree

from tribodem.errors import SphereTreeError
from tribodem.spheretree._geometry import inside_mesh

__all__ = ["medial_spheres", "surface_seeds"]

DEDUP_TOL = 1e-9
"""Seeds closer than DEDUP_TOL · D_v are merged (duplicate seeds break Qhull) [-]."""


CELL_FACTOR = 1.5
"""Medial-sphere candidates are thinned to one per cell of CELL_FACTOR · r_floor [-]."""


def surface_seeds(
    tri: NDArray, n_samples: int, rng: np.random.Generator, faces: NDArray | None = None
) -> tuple[NDArray, NDArray]:
    """Seeds on the surface: the triangle corners plus area-weighted samples.

    Parameters
    ----------
    tri : (f, 3, 3) float
        Triangles.
    n_samples : int
        Uniform random samples, distributed over the triangles by area.
    rng : numpy.random.Generator
    faces : (k,) int, optional
        Sample only on these triangles (adaptive refinement); corners then omitted.

    Returns
    -------
    seeds : (s, 3) float
        Unique seed points (duplicates within DEDUP_TOL merged).
    face : (s,) int
        Index of a triangle each seed lies on.
    """
    sub = np.arange(len(tri)) if faces is None else np.asarray(faces)
    t = tri[sub]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    pick = rng.choice(len(t), size=n_samples, p=area / area.sum())
    u, v = rng.random(n_samples), rng.random(n_samples)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    a = t[pick, 0]
    pts = a + u[:, None] * (t[pick, 1] - a) + v[:, None] * (t[pick, 2] - a)
    fid = sub[pick]
    if faces is None:
        pts = np.vstack([t.reshape(-1, 3), pts])
        fid = np.concatenate([np.repeat(sub, 3), fid])
    return unique_points(pts, fid)


def unique_points(pts: NDArray, fid: NDArray) -> tuple[NDArray, NDArray]:
    """Drop points within DEDUP_TOL of an earlier one; keep their face ids aligned."""
    key = np.round(pts / DEDUP_TOL).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    first.sort()
    return pts[first], fid[first]


def medial_spheres(seeds: NDArray, tri: NDArray, r_floor: float) -> tuple[NDArray, NDArray]:
    """Medial spheres from the Voronoi vertices of the seeds inside the solid.

    Parameters
    ----------
    seeds : (s, 3) float
        Surface seeds (unique).
    tri : (f, 3, 3) float
        The closed surface, for the inside test.
    r_floor : float
        Smallest radius kept (tiny spheres hug the surface between seeds).

    Returns
    -------
    centers : (m, 3) float
    radii : (m,) float
        Centre = Voronoi vertex, radius = distance to its nearest seed (equal, by
        construction, for the ≥ 4 seeds whose cells meet there).

    Raises
    ------
    SphereTreeError
        Qhull cannot triangulate the seeds, or no Voronoi vertex lies inside.
    """
    try:
        vor = Voronoi(seeds)
    except QhullError:
        try:  # exactly coplanar/cospherical seed sets: joggle the input
            vor = Voronoi(seeds, qhull_options="QJ Qbb")
        except QhullError as exc:
            raise SphereTreeError(
                f"Voronoi diagram of {len(seeds)} surface seeds failed ({exc}); "
                "raise --seeds or check the mesh is a solid"
            ) from None
    v = vor.vertices
    lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
    v = v[np.all(np.isfinite(v), axis=1) & np.all((v > lo) & (v < hi), axis=1)]
    r, _ = cKDTree(seeds).query(v)
    keep = r >= r_floor
    v, r = v[keep], r[keep]
    if len(v):
        ins = inside_mesh(v, tri)
        v, r = v[ins], r[ins]
    if len(v) == 0:
        raise SphereTreeError(
            "no Voronoi vertex of the surface seeds lies inside the mesh "
            f"with radius ≥ {r_floor:g}·D_v; raise --seeds (the particle may be "
            "too thin for its sampling)"
        )
    # thin out: the largest sphere per cell of a CELL_FACTOR·r_floor grid (near-identical
    # vertices, e.g. of cospherical seeds, carry no extra information)
    order = np.argsort(-r, kind="stable")
    v, r = v[order], r[order]
    key = np.floor(v / (CELL_FACTOR * r_floor)).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    return v[first], r[first]
