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

__all__ = ["VolumeSamples", "objective_samples", "refine_volume", "volume_samples"]

PROTRUSION_WEIGHT = 30.0
"""Extra weight of samples beyond the surface tolerance (a soft constraint) [-]."""
VOLUME_WEIGHT = 30.0
"""κ of the volume term [-]: 1 % volume error costs 0.3 % of V_P."""
TAU_SCHEDULE = (0.04, 0.015, 0.006)
"""Smoothing lengths τ of the union's indicator, annealed [D_v]."""
INTERIOR_THIN = 8
"""One deep-interior sample in INTERIOR_THIN is kept, weighted by it [-]."""
R_MIN = 1e-3
"""Smallest radius the refinement may set [D_v] (keeps radii positive)."""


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
        return VolumeSamples(self.points[keep], self.inside[keep], self.distance[keep],
                             weight, self.cell_volume)


def volume_samples(tri: NDArray, seeds: NDArray, n_points: int, pad: float,
                   rng: np.random.Generator) -> VolumeSamples:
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


def objective_samples(samples: VolumeSamples, surface_tol: float, band: float,
                      rng: np.random.Generator) -> VolumeSamples:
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


def _objective(params: NDArray, x: NDArray, sign: NDArray, weight: NDArray, tau: float,
               cell: float, v_target: float) -> tuple[float, NDArray]:
    """Smoothed |U Δ P| + volume term and its gradient; params = [c (n,3), r (n)].

    1 − u(x) = σ(−z_max(x)), z_max = max_i (r_i − |x − c_i|)/τ: the union's
    indicator smoothed across its true boundary (no bias where spheres overlap).
    """
    n = params.size // 4
    c = params[:3 * n].reshape(n, 3)
    r = params[3 * n:]
    # element-wise on purpose: tiny BLAS calls are slow when threads contend
    d2 = ((x[:, 0, None] - c[None, :, 0]) ** 2 + (x[:, 1, None] - c[None, :, 1]) ** 2
          + (x[:, 2, None] - c[None, :, 2]) ** 2)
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
    grad_c = np.stack([np.bincount(arg, weights=gd * (x[:, k] - c[arg, k]), minlength=n)
                       for k in range(3)], axis=1)
    return value, np.concatenate([grad_c.ravel(), grad_r])


def refine_volume(centers: NDArray, radii: NDArray, samples: VolumeSamples, v_target: float,
                  surface_tol: float, r_max: float, max_iter: int = 200) -> tuple[NDArray, NDArray]:
    """Minimise the smoothed symmetric difference from a starting sphere set.

    Parameters
    ----------
    centers, radii : (n, 3), (n,) float
        Starting spheres (e.g. the merged covering spheres).
    samples : VolumeSamples
    v_target : float
        Polyhedron volume V_P.
    surface_tol : float
        Protrusion allowed beyond the surface before the penalty applies.
    r_max : float
        Upper bound on any radius.

    Returns
    -------
    centers, radii : (n, 3), (n,) float
        Refined spheres; radii within [R_MIN, r_max], never NaN.
    """
    x = samples.points
    far = (~samples.inside) & (samples.distance > surface_tol)
    sign = np.where(samples.inside, 1.0, -1.0) - PROTRUSION_WEIGHT * far
    weight = samples.weight
    n = len(radii)
    lo, hi = x.min(axis=0), x.max(axis=0)
    bounds = ([(lo[k], hi[k]) for _ in range(n) for k in range(3)] + [(R_MIN, r_max)] * n)
    p = np.concatenate([np.clip(centers, lo, hi).ravel(), np.clip(radii, R_MIN, r_max)])
    for tau in TAU_SCHEDULE:
        res = minimize(_objective, p, args=(x, sign, weight, tau, samples.cell_volume, v_target),
                       jac=True, method="L-BFGS-B", bounds=bounds,
                       options={"maxiter": max_iter, "ftol": 1e-10, "gtol": 1e-9})
        if np.all(np.isfinite(res.x)):
            p = res.x
    return p[:3 * n].reshape(n, 3).copy(), p[3 * n:].copy()
