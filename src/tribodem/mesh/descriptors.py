"""Shape descriptors of a particle (docs/model.md#particle-shape): size, sphericity, fill ratio."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import ArrayLike
from scipy.spatial import ConvexHull

from tribodem.mesh.mass import mass_properties

__all__ = ["Descriptors", "descriptors", "fill_ratio", "max_diameter"]


@dataclass(frozen=True)
class Descriptors:
    """Descriptors of a closed particle mesh (docs/model.md#particle-shape table).

    Attributes
    ----------
    volume : float
        V_p [m³] (Mirtich 1996).
    area : float
        A_p, sum of triangle areas [m²].
    d_max : float
        Largest vertex-to-vertex distance [m].
    d32 : float
        Sauter diameter 6 V_p / A_p [m].
    sphericity : float
        π^(1/3) (6 V_p)^(2/3) / A_p [-], 1 for a sphere.
    dv : float
        Equivalent-volume diameter (6 V_p / π)^(1/3) [m].
    """

    volume: float
    area: float
    d_max: float
    d32: float
    sphericity: float
    dv: float


def max_diameter(points: ArrayLike) -> float:
    """Largest distance between two of ``points`` [m], exact.

    The farthest pair lies on the convex hull, so only hull vertices are
    compared, in blocks to bound memory.
    """
    p = np.asarray(points, dtype=np.float64)
    try:
        p = p[ConvexHull(p).vertices]
    except Exception:  # flat or degenerate point sets: compare them all
        p = np.unique(p, axis=0)
    best = 0.0
    for start in range(0, len(p), 512):
        block = p[start : start + 512]
        d2 = np.sum((block[:, None, :] - p[None, :, :]) ** 2, axis=2)
        best = max(best, float(d2.max()))
    return math.sqrt(best)


def descriptors(mesh: trimesh.Trimesh) -> Descriptors:
    """Descriptors of a closed, outward-oriented mesh in metres (docs/model.md#particle-shape)."""
    volume = mass_properties(mesh.vertices, mesh.faces).volume
    area = float(mesh.area)
    return Descriptors(
        volume=volume,
        area=area,
        d_max=max_diameter(mesh.vertices),
        d32=6.0 * volume / area,
        sphericity=math.pi ** (1.0 / 3.0) * (6.0 * volume) ** (2.0 / 3.0) / area,
        dv=(6.0 * volume / math.pi) ** (1.0 / 3.0),
    )


def fill_ratio(count: int, particle_volume: float, drum_volume: float) -> float:
    """Fill ratio N · V_p / V_drum [-] (docs/model.md#particle-shape)."""
    return count * particle_volume / drum_volume
