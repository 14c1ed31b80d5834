"""Each primary sphere's share of the particle surface, A_sp,i [m²].

The ``"exposed"`` rule of ``[charge] area_share`` (docs/model.md#area-share-of-a-primary-sphere)
gives primary sphere i of a particle

    A_sp,i = A_p e_i / Σ_j e_j,   e_i = max(E_i, f 4π r_i²)   [m²]

with E_i the area of sphere i's surface that lies inside no other sphere of the particle
(its exposed area in the union) and f the floor (:data:`FLOOR`, 0.01): a buried sphere keeps
a small capacity, so its gain stays finite. Σ_i A_sp,i = A_p, so the particle's equilibrium
charge σ_∞ A_p is that of the ``"equal"`` rule A_sp = A_p / N (Eq. 3 of the paper).

E_i is measured on a deterministic Fibonacci point set of ``n_points`` equal-area points on
each sphere: E_i = 4π r_i² (points outside every other sphere) / n_points. Measured against
the closed form of a spherical cap over 200 random two-sphere overlaps (radius ratio 0.5-1.5,
every depth and direction; tests/physics/test_area_share.py), the largest error |ΔE_i|/(4π r_i²)
is 1.6e-2, 5.6e-3, 1.9e-3 and 6.1e-4 at n_points = 256, 1024, 4096 and 16384 (mean about a
quarter of that): it falls about as n_points^(-0.8). The default :data:`N_POINTS` = 4096 gives
E_i to 0.2 % of the sphere's area.

LIGGGHTS knows a primary sphere of a multisphere atom type only by its radius (the fix's
``a_sp_radius`` table), so :func:`merge_by_radius` gives spheres of one particle whose radii
agree within :data:`RADIUS_RTOL` the mean of their shares (the sum stays A_p).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "FLOOR",
    "N_POINTS",
    "RADIUS_RTOL",
    "area_shares",
    "exposed_areas",
    "fibonacci_sphere",
    "merge_by_radius",
    "radius_table",
]

N_POINTS = 4096
"""Fibonacci points per sphere of :func:`exposed_areas` [-]."""
FLOOR = 0.01
"""Floor f of e_i as a fraction of the sphere's own area 4π r² [-]."""
RADIUS_RTOL = 1e-9
"""Relative tolerance within which two radii are one table radius (the fix's lookup) [-]."""

Array = NDArray[np.float64]


def fibonacci_sphere(n_points: int) -> Array:
    """(n, 3) unit vectors of the Fibonacci lattice: z_k = 1 − (2k + 1)/n, azimuth k·π(3 − √5).

    Each point stands for the same area 4π/n of the unit sphere (Swinbank & Purser 2006).
    """
    if n_points < 1:
        raise ValueError(f"n_points = {n_points}: must be at least 1")
    k = np.arange(n_points, dtype=np.float64)
    z = 1.0 - (2.0 * k + 1.0) / n_points
    rho = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = k * (math.pi * (3.0 - math.sqrt(5.0)))
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])


def _spheres(centers: ArrayLike, radii: ArrayLike) -> tuple[Array, Array]:
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    r = np.asarray(radii, dtype=np.float64).reshape(-1)
    if c.shape[0] != r.shape[0]:
        raise ValueError(f"{c.shape[0]} centres but {r.shape[0]} radii: give one radius per centre")
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r)) and np.all(r > 0.0)):
        raise ValueError("sphere centres and radii must be finite, radii > 0 [m]")
    return c, r


def exposed_areas(centers: ArrayLike, radii: ArrayLike, n_points: int = N_POINTS) -> Array:
    """(N,) area of each sphere's surface that lies inside no other sphere [m²].

    E_i = 4π r_i² · #{points p of sphere i : |p − c_j| ≥ r_j for every j ≠ i} / n_points, on
    the :func:`fibonacci_sphere` lattice scaled to sphere i. A point on another sphere's
    surface counts as exposed. Of two identical spheres (same centre and radius) the one with
    the lower index keeps the surface, the other is buried.

    Parameters
    ----------
    centers : (N, 3) float
        Sphere centres [m].
    radii : (N,) float
        Sphere radii [m], > 0.
    n_points : int
        Lattice points per sphere (error ≤ 0.2 % of 4π r² at 4096, module docstring).
    """
    c, r = _spheres(centers, radii)
    unit = fibonacci_sphere(n_points)
    out = np.empty(r.shape[0])
    for i in range(r.shape[0]):
        d = np.linalg.norm(c - c[i], axis=1)
        others = np.flatnonzero(d < r + r[i])
        others = others[others != i]
        same = others[(d[others] == 0.0) & (r[others] == r[i])]
        if same.size and same.min() < i:
            out[i] = 0.0
            continue
        others = np.setdiff1d(others, same)
        area = 4.0 * math.pi * r[i] ** 2
        if others.size == 0:
            out[i] = area
            continue
        pts = c[i] + r[i] * unit  # (n, 3)
        diff = pts[:, None, :] - c[others][None, :, :]  # (n, m, 3)
        inside = np.einsum("nmk,nmk->nm", diff, diff) < r[others] ** 2
        out[i] = area * np.count_nonzero(~inside.any(axis=1)) / n_points
    return out


def area_shares(
    centers: ArrayLike,
    radii: ArrayLike,
    particle_area: float,
    floor: float = FLOOR,
    n_points: int = N_POINTS,
) -> Array:
    """(N,) A_sp,i = A_p e_i / Σ e_j, e_i = max(E_i, f 4π r_i²) [m²] (module docstring).

    ``particle_area`` is the polyhedron's A_p [m²]; ``floor`` f ≥ 0 [-] (f > 0 keeps the gain
    of a buried sphere finite); E_i from :func:`exposed_areas`. The shares sum to A_p.
    """
    c, r = _spheres(centers, radii)
    if not (math.isfinite(particle_area) and particle_area > 0.0):
        raise ValueError(f"particle_area = {particle_area!r}: must be a positive area [m²]")
    if not (math.isfinite(floor) and 0.0 <= floor <= 1.0):
        raise ValueError(f"floor = {floor!r}: must be a fraction in [0, 1] of 4π r²")
    e = np.maximum(exposed_areas(c, r, n_points), floor * 4.0 * math.pi * r * r)
    total = float(e.sum())
    if total <= 0.0:
        raise ValueError("no sphere has an exposed area and the floor is 0: give floor > 0")
    return particle_area * e / total


def _radius_groups(radii: Array, rtol: float) -> list[NDArray[np.int64]]:
    """Indices of the spheres per group of radii within ``rtol`` of the group's smallest."""
    order = np.argsort(radii, kind="stable")
    groups: list[list[int]] = []
    top = -math.inf
    for i in order:
        if groups and radii[i] <= top:
            groups[-1].append(int(i))
        else:
            groups.append([int(i)])
            top = radii[i] * (1.0 + rtol)
    return [np.asarray(g, dtype=np.int64) for g in groups]


def merge_by_radius(radii: ArrayLike, values: ArrayLike, rtol: float = RADIUS_RTOL) -> Array:
    """(N,) ``values`` with every group of radii within ``rtol`` replaced by its mean.

    Groups run from their smallest radius r_0 to r_0 (1 + rtol). The sum is unchanged (up to
    round-off), so merged shares still sum to A_p.
    """
    r = np.asarray(radii, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if r.shape != v.shape:
        raise ValueError(f"{r.size} radii but {v.size} values: give one value per sphere")
    out = v.copy()
    for g in _radius_groups(r, rtol):
        out[g] = v[g].mean()
    return out


def radius_table(
    radii: ArrayLike, values: ArrayLike, rtol: float = RADIUS_RTOL
) -> list[tuple[float, float]]:
    """Distinct (radius [m], mean value) pairs by increasing radius, radii as given.

    Each group of :func:`merge_by_radius` gives one pair: its smallest radius (the exact
    double of the sphere file) and the mean of its values.
    """
    r = np.asarray(radii, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if r.shape != v.shape:
        raise ValueError(f"{r.size} radii but {v.size} values: give one value per sphere")
    return [(float(r[g[0]]), float(v[g].mean())) for g in _radius_groups(r, rtol)]
