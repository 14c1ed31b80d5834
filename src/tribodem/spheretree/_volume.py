"""Volume-matching refinement of a sphere set ("beyond the toolkit").

Moves the centres and adjusts the radii of N spheres to minimise the symmetric
volume difference between their union U and the polyhedron P,

    |U Δ P| = ∫ [χ_P (1 − χ_U) + (1 − χ_P) χ_U] dV,

estimated on a fixed jittered-grid sample set. χ_U is smoothed so L-BFGS-B can
use an exact gradient: with z_i(x) = (r_i − |x − c_i|)/τ, the probability that x
lies outside U is smoothed as 1 − u(x) = σ(−max_i z_i), which tends to
1 − χ_U as τ → 0 (τ is annealed). Two extra terms:

- a *surface tolerance*: samples outside P farther than ``surface_tol`` from its
  surface weigh ``1 + PROTRUSION_WEIGHT`` instead of 1, so spheres do not bulge
  out more than the stated tolerance;
- a *volume term* κ ((V_U − V_P)/V_P)² V_P that pins the union volume to the
  polyhedron's (the DEM uses the polyhedron's mass, so volume errors show up
  as wrong bulk density of the packed bed).

Normalised units (lengths / D_v).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from tribodem.spheretree._geometry import inside_mesh

__all__ = [
    "VolumeSamples",
    "kmeans_spheres",
    "match_volume",
    "objective_samples",
    "refine_volume",
    "volume_samples",
]

PROTRUSION_WEIGHT = 30.0
"""Extra weight of samples beyond the surface tolerance (a soft constraint) [-]."""
VOLUME_WEIGHT = 200.0
"""κ of the volume term [-]: 1 % volume error costs 2 % of V_P."""
TAU_SCHEDULE = (0.04, 0.015, 0.006)
"""Smoothing lengths τ of the union's indicator, annealed [D_v]."""
INTERIOR_THIN = 8
"""One deep-interior sample in INTERIOR_THIN is kept, weighted by it [-]."""
MIN_ACTIVE = 3
"""A sphere shaping fewer boundary samples than this is re-seeded [-]."""


@dataclass(frozen=True)
class VolumeSamples:
    """Jittered-grid samples of the bounding box with inside labels.

    points : (q, 3) float; inside : (q,) bool; distance : (q,) float, distance to
    the nearest surface seed (≈ distance to the surface, within the seed spacing);
    weight : (q,) float, cells each sample stands for; cell_volume : float,
    volume of one cell.
    """

    points: NDArray
    inside: NDArray
    distance: NDArray
    weight: NDArray
    cell_volume: float

    def subset(self, keep: NDArray, weight: NDArray) -> VolumeSamples:
        """The samples where ``keep`` holds, with new weights."""
        return VolumeSamples(
            self.points[keep], self.inside[keep], self.distance[keep], weight, self.cell_volume
        )


def volume_samples(
    tri: NDArray, seeds: NDArray, n_points: int, pad: float, rng: np.random.Generator
) -> VolumeSamples:
    """Stratified samples: one uniform point in each cell of a grid over the box."""
    lo = tri.reshape(-1, 3).min(axis=0) - pad
    hi = tri.reshape(-1, 3).max(axis=0) + pad
    size = hi - lo
    h = float(np.cbrt(np.prod(size) / n_points))
    counts = np.maximum(1, np.ceil(size / h).astype(int))
    h_axis = size / counts
    idx = np.stack(np.meshgrid(*[np.arange(c) for c in counts], indexing="ij"), -1).reshape(-1, 3)
    pts = lo + (idx + rng.random(idx.shape)) * h_axis
    inside = inside_mesh(pts, tri)
    dist, _ = cKDTree(seeds).query(pts)
    return VolumeSamples(pts, inside, dist, np.ones(len(pts)), float(np.prod(h_axis)))


def objective_samples(
    samples: VolumeSamples, surface_tol: float, band: float, rng: np.random.Generator
) -> VolumeSamples:
    """Samples the objective needs, importance-weighted.

    Keeps every sample within ``band`` of the surface inside and within
    ``surface_tol + band`` outside (where |U Δ P| lives and the protrusion
    penalty acts), and one in INTERIOR_THIN of the deep interior samples with
    weight INTERIOR_THIN (unbiased for the volume there). Samples farther out are
    dropped: a sphere reaching them has crossed the penalised band already.
    """
    near_in = samples.inside & (samples.distance <= band)
    deep = samples.inside & ~near_in
    near_out = (~samples.inside) & (samples.distance <= surface_tol + band)
    thin = deep & (rng.random(len(deep)) < 1.0 / INTERIOR_THIN)
    keep = near_in | near_out | thin
    weight = np.where(thin, float(INTERIOR_THIN), 1.0)[keep]
    return samples.subset(keep, weight)


def kmeans_spheres(
    samples: VolumeSamples, seeds: NDArray, n: int, rng: np.random.Generator, iterations: int = 25
) -> tuple[NDArray, NDArray]:
    """Starting spheres from k-means of the inside samples (Lloyd's algorithm).

    Centres are the cluster means (moved inside if needed); each radius is the
    distance from its centre to the nearest surface seed (the inscribed sphere).
    """
    pts = samples.points[samples.inside]
    if len(pts) < n:
        pts = np.vstack([pts, seeds])
    # k-means++ seeding
    centers = [pts[rng.integers(len(pts))]]
    d2 = ((pts - centers[0]) ** 2).sum(axis=1)
    for _ in range(1, n):
        centers.append(
            pts[rng.choice(len(pts), p=d2 / d2.sum())]
            if d2.sum() > 0
            else pts[rng.integers(len(pts))]
        )
        d2 = np.minimum(d2, ((pts - centers[-1]) ** 2).sum(axis=1))
    c = np.array(centers)
    for _ in range(iterations):
        _, lab = cKDTree(c).query(pts)
        counts = np.bincount(lab, minlength=n)
        sums = np.stack([np.bincount(lab, weights=pts[:, k], minlength=n) for k in range(3)], 1)
        filled = counts > 0
        c[filled] = sums[filled] / counts[filled, None]
    # a mean can fall outside a non-convex cluster: snap it to its nearest member
    _, idx = cKDTree(pts).query(c)
    c = pts[idx]
    r, _ = cKDTree(seeds).query(c)
    return c, r


def match_volume(
    centers: NDArray, radii: NDArray, samples: VolumeSamples, r_min: float, r_max: float
) -> NDArray:
    """Offset all radii by one δ so the sampled union volume equals the sampled V_P.

    The smoothed objective pins a smoothed volume; this last step removes the
    smoothing bias. Both volumes are counted on the *same* samples, so their
    sampling errors cancel as U approaches P (matching the exact V_P instead
    would leave the full sampling error of V_U). V_U(δ) is monotone in δ, so
    bisection finds it; radii stay in [r_min, r_max].
    """
    x = samples.points
    d = np.sqrt(
        (x[:, 0, None] - centers[None, :, 0]) ** 2
        + (x[:, 1, None] - centers[None, :, 1]) ** 2
        + (x[:, 2, None] - centers[None, :, 2]) ** 2
    )
    v_target = samples.cell_volume * float((samples.weight * samples.inside).sum())

    def vol(delta: float) -> float:
        r = np.clip(radii + delta, r_min, r_max)
        inside = (r[None] - d).max(axis=1) >= 0
        return samples.cell_volume * float((samples.weight * inside).sum())

    lo, hi = -float(radii.max()), 0.2
    if not vol(lo) <= v_target <= vol(hi):
        return radii
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if vol(mid) < v_target else (lo, mid)
    return np.clip(radii + 0.5 * (lo + hi), r_min, r_max)


def revive_hidden(params: NDArray, samples: VolumeSamples, tau: float, r_min: float) -> NDArray:
    """Move spheres that no longer shape the union to where it misses most volume.

    A sphere is *hidden* when it is the deepest sphere at fewer than
    MIN_ACTIVE samples within 3τ of the union's boundary: its gradient is then
    (nearly) zero and the optimiser cannot bring it back. Each hidden sphere is
    re-seeded, one at a time, at the uncovered inside sample (inside P, outside
    U) deepest inside P, with the radius of the ball inscribed there (its
    distance to the surface seeds, at least ``r_min``). Spheres are never
    dropped, so N stays exact.
    """
    n = params.size // 4
    c = params[: 3 * n].reshape(n, 3).copy()
    r = params[3 * n :].copy()
    x = samples.points
    d = np.sqrt(((x[:, None, :] - c[None]) ** 2).sum(axis=2))
    depth = r[None] - d
    arg = np.argmax(depth, axis=1)
    best = depth[np.arange(len(x)), arg]
    near = np.abs(best) < 3.0 * tau
    active = np.bincount(arg[near], minlength=n)
    for i in np.nonzero(active < MIN_ACTIVE)[0]:
        hole = samples.inside & (best < 0.0)  # inside P, outside U
        if not np.any(hole):
            break
        k = int(np.argmax(np.where(hole, samples.distance, -np.inf)))
        c[i], r[i] = x[k], max(r_min, float(samples.distance[k]))
        best = np.maximum(best, r[i] - np.sqrt(((x - c[i]) ** 2).sum(axis=1)))
    return np.concatenate([c.ravel(), r])


def _objective(
    params: NDArray,
    x: NDArray,
    sign: NDArray,
    weight: NDArray,
    tau: float,
    cell: float,
    v_target: float,
) -> tuple[float, NDArray]:
    """Smoothed |U Δ P| + volume term and its gradient; params = [c (n,3), r (n)].

    1 − u(x) = σ(−z_max(x)), z_max = max_i (r_i − |x − c_i|)/τ: the union's
    indicator smoothed across its true boundary (no bias where spheres overlap).
    """
    n = params.size // 4
    c = params[: 3 * n].reshape(n, 3)
    r = params[3 * n :]
    # element-wise on purpose: tiny BLAS calls are slow when threads contend
    d2 = (
        (x[:, 0, None] - c[None, :, 0]) ** 2
        + (x[:, 1, None] - c[None, :, 1]) ** 2
        + (x[:, 2, None] - c[None, :, 2]) ** 2
    )
    d = np.sqrt(d2) + 1e-12
    depth = r[None] - d
    arg = np.argmax(depth, axis=1)
    rows = np.arange(len(x))
    z = depth[rows, arg] / tau
    q = 0.5 * (1.0 - np.tanh(0.5 * z))  # σ(−z) = 1 − u(x), overflow-free
    v_union = cell * float((weight * (1.0 - q)).sum())
    rel = (v_union - v_target) / v_target
    value = cell * float((sign * weight * q).sum()) + VOLUME_WEIGHT * rel * rel * v_target
    # dL/dq = cell w (s − 2κ rel); dq/dz = −q(1 − q); dz/dr = 1/τ, dz/dc = (x − c)/(d τ)
    g = -cell * weight * (sign - 2.0 * VOLUME_WEIGHT * rel) * q * (1.0 - q) / tau
    grad_r = np.bincount(arg, weights=g, minlength=n)
    gd = g / d[rows, arg]
    grad_c = np.stack(
        [np.bincount(arg, weights=gd * (x[:, k] - c[arg, k]), minlength=n) for k in range(3)],
        axis=1,
    )
    return value, np.concatenate([grad_c.ravel(), grad_r])


def refine_volume(
    centers: list[NDArray],
    radii: list[NDArray],
    samples: VolumeSamples,
    v_target: float,
    surface_tol: float,
    r_min: float,
    r_max: float,
    max_iter: int = 150,
) -> tuple[NDArray, NDArray]:
    """Minimise the smoothed symmetric difference from one or more starting sets.

    Every start is optimised at the coarsest τ; the best is carried through the
    rest of the schedule.

    Parameters
    ----------
    centers, radii : lists of (n, 3), (n,) float
        Starting sphere sets (e.g. the merged covering spheres, k-means spheres).
    samples : VolumeSamples
    v_target : float
        Polyhedron volume V_P.
    surface_tol : float
        Protrusion allowed beyond the surface before the penalty applies.
    r_min, r_max : float
        Bounds on every radius (r_min > 0 keeps the DEM time step sane).

    Returns
    -------
    centers, radii : (n, 3), (n,) float
        Refined spheres; radii within [r_min, r_max], never NaN.
    """
    x = samples.points
    far = (~samples.inside) & (samples.distance > surface_tol)
    sign = np.where(samples.inside, 1.0, -1.0) - PROTRUSION_WEIGHT * far
    weight = samples.weight
    n = len(radii[0])
    inner = x[samples.inside]  # centres stay within the polyhedron's box
    lo, hi = inner.min(axis=0), inner.max(axis=0)
    bounds = [(lo[k], hi[k]) for _ in range(n) for k in range(3)] + [(r_min, r_max)] * n
    starts = [
        np.concatenate([np.clip(ci, lo, hi).ravel(), np.clip(ri, r_min, r_max)])
        for ci, ri in zip(centers, radii, strict=True)
    ]
    best = starts[0]
    for k, tau in enumerate(TAU_SCHEDULE):
        results = []
        for p in starts:
            res = minimize(
                _objective,
                p,
                args=(x, sign, weight, tau, samples.cell_volume, v_target),
                jac=True,
                method="L-BFGS-B",
                bounds=bounds,
                options={
                    "maxiter": max_iter if k == 0 else max_iter // 2,
                    "ftol": 1e-9,
                    "gtol": 1e-8,
                },
            )
            ok = np.all(np.isfinite(res.x)) and np.isfinite(res.fun)
            # rank the starts by the sharp objective (finest τ): the smooth one misleads
            sharp = (
                _objective(res.x, x, sign, weight, TAU_SCHEDULE[-1], samples.cell_volume, v_target)[
                    0
                ]
                if ok
                else np.inf
            )
            results.append((sharp, res.x if ok else p))
        results.sort(key=lambda t: t[0])  # after the coarsest stage keep the best start
        best = results[0][1]
        if k < len(TAU_SCHEDULE) - 1:
            revived = revive_hidden(best, samples, tau, r_min)
            if not np.array_equal(revived, best):  # re-optimise at this τ after moving
                res = minimize(
                    _objective,
                    revived,
                    args=(x, sign, weight, tau, samples.cell_volume, v_target),
                    jac=True,
                    method="L-BFGS-B",
                    bounds=bounds,
                    options={"maxiter": max_iter, "ftol": 1e-9, "gtol": 1e-8},
                )
                sharp = _objective(
                    res.x, x, sign, weight, TAU_SCHEDULE[-1], samples.cell_volume, v_target
                )[0]
                if np.all(np.isfinite(res.x)) and sharp < results[0][0]:
                    best = res.x
        starts = [best]
    p = best
    return p[: 3 * n].reshape(n, 3).copy(), p[3 * n :].copy()
