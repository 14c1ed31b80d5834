"""Verlet-style candidate lists for sphere-sphere and sphere-triangle contacts.

Candidates are built with a k-d tree (``scipy.spatial.cKDTree``) and a skin:
a pair (i, j) of spheres of *different* bodies is a candidate if
|x_i - x_j| < r_i + r_j + skin; a (sphere, triangle) pair if the sphere's
distance to the triangle is below r + skin. Lists stay valid while no sphere
has moved more than skin/2 (and, for walls, sphere plus wall motion stays
below the skin); the engine checks that and rebuilds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from tribodem.refdem.walls import closest_points

__all__ = ["pair_candidates", "wall_candidates"]

IntArray = NDArray[np.int64]


def pair_candidates(x: NDArray[np.float64], radius: NDArray[np.float64], body: IntArray,
                    skin: float) -> tuple[IntArray, IntArray]:
    """Candidate sphere pairs (i < j, different bodies), sorted by i then j.

    ``x`` (n, 3) [m], ``radius`` (n,) [m], ``body`` (n,) body index, ``skin`` [m].
    """
    if x.shape[0] < 2:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * float(radius.max()) + skin, output_type="ndarray")
    if pairs.size == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    i = np.minimum(pairs[:, 0], pairs[:, 1]).astype(np.int64)
    j = np.maximum(pairs[:, 0], pairs[:, 1]).astype(np.int64)
    d = x[i] - x[j]
    cut = radius[i] + radius[j] + skin
    keep = (np.einsum("ij,ij->i", d, d) < cut * cut) & (body[i] != body[j])
    i, j = i[keep], j[keep]
    order = np.lexsort((j, i))
    return i[order], j[order]


def wall_candidates(x: NDArray[np.float64], radius: NDArray[np.float64],
                    tri: NDArray[np.float64], bound: NDArray[np.float64],
                    group: IntArray, skin: float) -> tuple[IntArray, IntArray]:
    """Candidate (sphere, triangle) pairs sorted by sphere, coplanar group, triangle.

    ``tri`` (m, 3, 3) current triangle vertices [m], ``bound`` (m,) bounding
    radii about the centroids [m], ``group`` (m,) coplanar group ids.
    """
    empty = np.zeros(0, dtype=np.int64)
    if x.shape[0] == 0 or tri.shape[0] == 0:
        return empty, empty
    tree = cKDTree(x)
    centroid = tri.mean(axis=1)
    lists = tree.query_ball_point(centroid, bound + float(radius.max()) + skin)
    counts = np.fromiter((len(c) for c in lists), dtype=np.int64, count=len(lists))
    if counts.sum() == 0:
        return empty, empty
    t = np.repeat(np.arange(tri.shape[0], dtype=np.int64), counts)
    s = np.concatenate([np.asarray(c, dtype=np.int64) for c in lists if len(c)])
    cp, _ = closest_points(x[s], tri[t, 0], tri[t, 1], tri[t, 2])
    d = x[s] - cp
    cut = radius[s] + skin
    keep = np.einsum("ij,ij->i", d, d) < cut * cut
    s, t = s[keep], t[keep]
    order = np.lexsort((t, group[t], s))
    return s[order], t[order]
