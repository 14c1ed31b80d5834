"""Fast descriptors of a closed triangle mesh, for the shape generator's inner loops.

The generator evaluates hundreds of candidate meshes, so these work on raw
arrays and skip validation. The final mesh is always re-measured with
:func:`tribodem.mesh.descriptors.descriptors` (Mirtich volume, hull D_max).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull
from scipy.spatial.distance import pdist

__all__ = ["farthest_pair", "fast_max_diameter", "shape_ratios", "volume_area"]

_HULL_ABOVE = 400
"""Candidate count above which candidates are first reduced to their convex hull."""


def volume_area(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> tuple[float, float]:
    """Enclosed volume [m³] and surface area [m²] of a closed, outward mesh.

    V = Σ a·(b × c) / 6 over faces (divergence theorem; the zeroth Mirtich
    (1996) integral), A = Σ |(b − a) × (c − a)| / 2.
    """
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    volume = float(np.einsum("ij,ij->", a, np.cross(b, c))) / 6.0
    area = 0.5 * float(np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())
    return volume, area


def farthest_pair(points: NDArray[np.float64]) -> tuple[int, int, float]:
    """Indices (i, j) and length [m] of the farthest pair of ``points``, exact.

    A lower bound L comes from farthest-point sweeps. With c the midpoint of
    that pair and R_max the largest distance to c, a point p can belong to a pair of
    length ≥ L only if |p − c| ≥ L − R_max (triangle inequality), so only those
    points (reduced to their convex hull when many) are compared pairwise.
    """
    i1 = int(np.argmax(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    d1 = np.linalg.norm(points - points[i1], axis=1)
    i2 = int(np.argmax(d1))
    d2 = np.linalg.norm(points - points[i2], axis=1)
    i3 = int(np.argmax(d2))
    best = (i1, i2, float(d1[i2])) if d1[i2] >= d2[i3] else (i2, i3, float(d2[i3]))
    lower = best[2]
    # Any centre works in the bound; the best pair's midpoint suits elongated sets.
    centre = 0.5 * (points[best[0]] + points[best[1]])
    radius = np.linalg.norm(points - centre, axis=1)
    keep = np.flatnonzero(radius >= lower - radius.max() - 1e-12 * lower)
    if len(keep) > _HULL_ABOVE:
        keep = keep[ConvexHull(points[keep]).vertices]
    if len(keep) < 2:
        return best
    dist = pdist(points[keep])
    k = int(np.argmax(dist))
    if dist[k] <= lower:
        return best
    n = len(keep)
    # Row a of the condensed matrix holds pairs (a, a+1..n-1): invert the offset.
    starts = np.cumsum(np.r_[0, np.arange(n - 1, 0, -1)])
    a = int(np.searchsorted(starts, k, side="right") - 1)
    b = a + 1 + k - int(starts[a])
    return int(keep[a]), int(keep[b]), float(dist[k])


def fast_max_diameter(points: NDArray[np.float64]) -> float:
    """Largest pairwise distance of ``points`` [m], exact (see :func:`farthest_pair`)."""
    return farthest_pair(points)[2]


def shape_ratios(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> tuple[float, float]:
    """Scale-free shape ratios (ρ, ψ) of a closed mesh.

    ρ = D_max / D_v with D_v = (6 V / π)^(1/3), and the sphericity
    ψ = π^(1/3) (6 V)^(2/3) / A (docs/model.md#particle-shape). Both are invariant under uniform
    scaling, so a shape that matches them is scaled once to the target volume.
    """
    volume, area = volume_area(vertices, faces)
    dv = (6.0 * volume / math.pi) ** (1.0 / 3.0)
    rho = fast_max_diameter(vertices) / dv
    psi = math.pi ** (1.0 / 3.0) * (6.0 * volume) ** (2.0 / 3.0) / area
    return rho, psi
