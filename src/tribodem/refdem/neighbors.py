"""Verlet-style candidate list of sphere-sphere contacts.

Candidates are built with a k-d tree (``scipy.spatial.cKDTree``) and a skin: a pair
(i, j) of spheres of *different* bodies is a candidate if |x_i - x_j| < r_i + r_j +
skin. The list stays valid while no sphere has moved more than skin/2; the engine
checks that every step and rebuilds. Sphere-triangle candidates are built by
:meth:`tribodem.refdem.wallset.WallSet.candidates`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

__all__ = ["pair_candidates"]

IntArray = NDArray[np.int64]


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
