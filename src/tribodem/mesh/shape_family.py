"""A random two-parameter family of irregular, star-shaped particles.

Each vertex u of a geodesic unit sphere is moved to radius r(u), then the
solid is stretched along one axis:

    r(u) = min( exp( a_L min(s, 1) L(u) + a_B t B(u) ),  min_k d_k(t) / (u · n_k) )
    x    = r(u) u + (max(s, 1) − 1) (r(u) u · e) e

- L: a few broad random lumps (von Mises-Fisher kernels exp(κ (u·m − 1)),
  κ ~ 1.5-4, i.e. degree ≤ ~3 spherical-harmonic content), fixed per seed;
- B: many narrow kernels (κ ~ 15-50, 8-15° wide), mostly dimples;
- facets: planes with random normals n_k cut at a depth proportional to t
  below the current support value, giving the flat faces of a crushed grain;
- e: the D_max direction of the fully lumpy shape (s = 1, t = 0).

``t`` (roughness) mainly lowers the sphericity ψ; ``s`` (elongation) mainly
raises ρ = D_max / D_v: from s = 0 (no lumps) to s = 1 (full lumps) and then
by an axial stretch of factor s. Dimples and facets cost little D_max per unit
of extra area, so ψ can be lowered without overshooting ρ.

Any positive radius on the sphere grid gives an embedded, watertight surface
whose faces all have positive signed volume about the origin (every ray from
the origin crosses it once), and a stretch has a positive determinant, so the
mesh is outward-oriented for every (t, s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tribodem.mesh.shape_metrics import farthest_pair
from tribodem.mesh.shape_sphere import geodesic_sphere

__all__ = ["RadialFamily", "random_family"]

GRID_FREQUENCY = 15
"""Geodesic frequency ν: 20 ν² = 4,500 triangles (limit 5,000, issue 2)."""

LUMP_COUNT = 5
LUMP_KAPPA = (1.5, 4.0)
LUMP_AMPLITUDE = 0.10
"""Largest log-radius excursion of the lumps L at s ≥ 1 [-]."""

BUMP_COUNT = 24
BUMP_KAPPA = (15.0, 50.0)
BUMP_HEIGHTS = (-1.0, 0.25)
"""Range of kernel heights before normalising B to max |B| = 1: mostly dimples."""
BUMP_AMPLITUDE = 0.06
"""Largest log-radius excursion of B per unit roughness t [-]."""

FACET_COUNT = 10
FACET_SPREAD = (0.3, 1.0)
FACET_DEPTH = 0.10
"""Deepest facet cut per unit roughness t, as a fraction of the support value [-]."""

_COS_EPS = 1e-9


@dataclass(frozen=True, eq=False)
class RadialFamily:
    """Fixed random fields of one particle family; see the module docstring.

    Attributes
    ----------
    directions : (n, 3) float
        Unit vertex directions u of the geodesic grid [-].
    faces : (m, 3) int
        Triangles of the grid, outward.
    lumps, bumps : (n,) float
        Fields L(u) and B(u), each scaled to max |.| = 1 [-].
    facet_normals : (k, 3) float
        Unit normals n_k of the facet planes [-].
    facet_depths : (k,) float
        Relative depth of each facet per unit t [-].
    axis : (3,) float
        Unit stretch direction e [-].
    """

    directions: NDArray[np.float64]
    faces: NDArray[np.int64]
    lumps: NDArray[np.float64]
    bumps: NDArray[np.float64]
    facet_normals: NDArray[np.float64]
    facet_depths: NDArray[np.float64]
    axis: NDArray[np.float64]

    def vertices(self, roughness: float, elongation: float) -> NDArray[np.float64]:
        """Vertices (n, 3) of the member (t, s) = (roughness, elongation), radius ~1 [-]."""
        u = self.directions
        log_r = LUMP_AMPLITUDE * min(elongation, 1.0) * self.lumps
        log_r = log_r + BUMP_AMPLITUDE * roughness * self.bumps
        r = np.exp(log_r)
        cosines = u @ self.facet_normals.T
        support = ((u * r[:, None]) @ self.facet_normals.T).max(axis=0)
        distance = (1.0 - FACET_DEPTH * roughness * self.facet_depths) * support
        facing = cosines > _COS_EPS
        plane_r = np.where(facing, distance / np.where(facing, cosines, 1.0), np.inf)
        r = np.minimum(r, plane_r.min(axis=1))
        x = u * r[:, None]
        stretch = max(elongation, 1.0) - 1.0
        return x + stretch * (x @ self.axis)[:, None] * self.axis[None, :]


def _unit_vectors(rng: np.random.Generator, count: int) -> NDArray[np.float64]:
    v = rng.normal(size=(count, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _kernel_field(
    u: NDArray[np.float64],
    rng: np.random.Generator,
    count: int,
    kappa: tuple[float, float],
    heights: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Σ_k h_k exp(κ_k (u · m_k − 1)) over random centres m_k, scaled to max |.| = 1."""
    centres = _unit_vectors(rng, count)
    kappas = rng.uniform(*kappa, size=count)
    field = np.exp(kappas[None, :] * (u @ centres.T - 1.0)) @ heights
    return field / np.abs(field).max()


def random_family(rng: np.random.Generator, frequency: int = GRID_FREQUENCY) -> RadialFamily:
    """Draw one :class:`RadialFamily` from ``rng`` (the only source of randomness)."""
    u, faces = geodesic_sphere(frequency)
    lump_heights = rng.normal(size=LUMP_COUNT)
    lumps = _kernel_field(u, rng, LUMP_COUNT, LUMP_KAPPA, lump_heights)
    lumps = lumps - lumps.mean()
    lumps /= np.abs(lumps).max()
    bump_heights = rng.uniform(*BUMP_HEIGHTS, size=BUMP_COUNT)
    bumps = _kernel_field(u, rng, BUMP_COUNT, BUMP_KAPPA, bump_heights)
    normals = _unit_vectors(rng, FACET_COUNT)
    depths = rng.uniform(*FACET_SPREAD, size=FACET_COUNT)
    base = u * np.exp(LUMP_AMPLITUDE * lumps)[:, None]
    axis = _diameter_direction(base)
    return RadialFamily(u, faces, lumps, bumps, normals, depths, axis)


def _diameter_direction(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit vector along the farthest pair of ``points``."""
    i, j, _ = farthest_pair(points)
    e = points[j] - points[i]
    return e / np.linalg.norm(e)
