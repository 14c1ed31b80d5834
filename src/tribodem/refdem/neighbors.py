"""Verlet-style candidate list of sphere-sphere contacts.

Candidates are built with a k-d tree (``scipy.spatial.cKDTree``) and a skin: a pair
(i, j) of spheres of *different* bodies is a candidate if |x_i - x_j| < r_i + r_j +
skin. The list stays valid while no sphere has moved more than skin/2
(:func:`pair_list_stale`); the engine checks that every step and rebuilds.
Sphere-triangle candidates are built by :meth:`tribodem.refdem.wallset.WallSet.candidates`
and stay valid while no sphere has moved more than skin in a mesh's own frame
(:func:`wall_list_stale`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from tribodem.refdem.wallset import WallSet

__all__ = ["max_displacement", "pair_candidates", "pair_list_stale", "wall_list_stale"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


def max_displacement(a: Array, b: Array) -> float:
    """Largest |a_i - b_i| over the rows of two (n, 3) arrays [m] (0 for none)."""
    d = a - b
    return math.sqrt(float(np.einsum("ij,ij->i", d, d).max())) if d.size else 0.0


def pair_list_stale(x: Array, x_built: Array, skin: float) -> bool:
    """Whether the pair list built at ``x_built`` must be rebuilt at ``x``: some sphere
    moved more than skin/2 (two may have closed in by skin)."""
    return 2.0 * max_displacement(x, x_built) > skin


def wall_list_stale(walls: WallSet, x: Array, x_built: list[Array], skin: float) -> bool:
    """Whether the wall list built at ``x_built`` (positions in each mesh's frame) must be
    rebuilt at ``x`` (space frame): some sphere moved more than skin in a mesh's frame."""
    return any(max_displacement(walls.to_frame(x, k), x_built[k]) > skin for k in range(walls.n))


def pair_candidates(
    x: NDArray[np.float64], radius: NDArray[np.float64], body: IntArray, skin: float
) -> tuple[IntArray, IntArray]:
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
