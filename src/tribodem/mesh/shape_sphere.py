"""Geodesic unit sphere: the icosahedron with each face split into ν² triangles.

The class-I geodesic subdivision of frequency ν has 20 ν² triangles and
10 ν² + 2 vertices, all on the unit sphere and outward wound. It is the base
grid of the shape generator (:mod:`tribodem.mesh.shape_family`) and, scaled,
the ``sphere`` preset. The grid is point-symmetric (every vertex has its
antipode), so its D_max is exactly twice its circumradius.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from tribodem.errors import ShapeError

__all__ = ["geodesic_sphere"]

_GOLDEN = (1.0 + 5.0**0.5) / 2.0

_ICOSAHEDRON_VERTICES = np.array(
    [
        [-1, _GOLDEN, 0], [1, _GOLDEN, 0], [-1, -_GOLDEN, 0], [1, -_GOLDEN, 0],
        [0, -1, _GOLDEN], [0, 1, _GOLDEN], [0, -1, -_GOLDEN], [0, 1, -_GOLDEN],
        [_GOLDEN, 0, -1], [_GOLDEN, 0, 1], [-_GOLDEN, 0, -1], [-_GOLDEN, 0, 1],
    ],
    dtype=np.float64,
)  # fmt: skip

_ICOSAHEDRON_FACES = np.array(
    [
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ],
    dtype=np.int64,
)  # fmt: skip
"""Counter-clockwise seen from outside, so normals point outward."""


def _face_grid(frequency: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Barycentric grid of one face: (m, 3) weights and (ν², 3) local triangles."""
    n = frequency
    ij = [(i, j) for i in range(n + 1) for j in range(n + 1 - i)]
    index = {key: k for k, key in enumerate(ij)}
    tris = []
    for i in range(n):
        for j in range(n - i):
            tris.append((index[i, j], index[i + 1, j], index[i, j + 1]))
            if i + j < n - 1:
                tris.append((index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]))
    uv = np.array(ij, dtype=np.float64) / n
    weights = np.column_stack([1.0 - uv.sum(axis=1), uv[:, 0], uv[:, 1]])
    return weights, np.array(tris, dtype=np.int64)


@lru_cache(maxsize=8)
def _geodesic_cached(frequency: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    weights, local = _face_grid(frequency)
    unit = _ICOSAHEDRON_VERTICES / np.linalg.norm(_ICOSAHEDRON_VERTICES, axis=1, keepdims=True)
    points = np.concatenate([weights @ unit[face] for face in _ICOSAHEDRON_FACES])
    faces = np.concatenate([local + k * len(weights) for k in range(len(_ICOSAHEDRON_FACES))])
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    # Points on shared edges appear once per face: merge them (grid spacing >> 1e-9).
    key = np.round(points * 1e9).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    vertices, faces = points[first], inverse.reshape(-1)[faces]
    vertices.flags.writeable = False
    faces.flags.writeable = False
    return vertices, faces


def geodesic_sphere(frequency: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Unit geodesic sphere of the given frequency ν.

    Parameters
    ----------
    frequency : int
        Subdivisions ν ≥ 1 of each icosahedron edge.

    Returns
    -------
    vertices : (10 ν² + 2, 3) float
        Unit vectors (read-only) [-].
    faces : (20 ν², 3) int
        Vertex indices, counter-clockwise seen from outside (read-only).

    Raises
    ------
    ShapeError
        If ``frequency`` is not a positive integer.
    """
    if int(frequency) != frequency or frequency < 1:
        raise ShapeError(f"geodesic frequency {frequency!r}: must be an integer >= 1")
    return _geodesic_cached(int(frequency))
