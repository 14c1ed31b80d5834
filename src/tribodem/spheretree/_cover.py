"""Coverage-driven sphere selection and merge optimisation down to N spheres.

Bradshaw & O'Sullivan (2004) §5: medial spheres are chosen to cover the surface
seeds (greedy set cover), then pairs of neighbouring spheres are repeatedly
replaced by one parent sphere covering the seeds both covered, choosing the
merge that adds the least error. Here the error of a sphere is the volume it
puts outside the solid, estimated on a fixed sample set; the parent's centre is
optimised (scipy.optimize, Nelder-Mead) to minimise the radius that still
covers the seeds, i.e. the minimum enclosing ball of the merged seed set.
Normalised units (lengths / D_v).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

__all__ = ["covered_seeds", "greedy_cover", "merge_to", "tighten"]

TIE_WEIGHT = 1e-2
"""Weight of the parent's own volume in the merge cost, breaking ties between
merges that add no outside volume (merges deep inside the solid) [-]."""


def covered_seeds(seeds: NDArray, centers: NDArray, radii: NDArray) -> csr_matrix:
    """Sparse (m, s) incidence: sphere j contains seed k (|s_k − c_j| ≤ r_j)."""
    lists = cKDTree(seeds).query_ball_point(centers, radii)
    sizes = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(centers))
    cols = np.fromiter((k for x in lists for k in x), dtype=np.int64, count=int(sizes.sum()))
    rows = np.repeat(np.arange(len(centers)), sizes)
    return csr_matrix((np.ones(len(cols)), (rows, cols)), shape=(len(centers), len(seeds)))


def greedy_cover(cover: csr_matrix, target: float, max_spheres: int) -> tuple[NDArray, NDArray]:
    """Greedy set cover of the seeds by candidate spheres.

    Picks, one at a time, the candidate that covers most still-uncovered seeds,
    until the covered fraction reaches ``target`` or ``max_spheres`` are picked.

    Returns
    -------
    chosen : (k,) int
        Candidate indices in the order picked.
    covered : (s,) bool
        Seeds covered by the chosen spheres.
    """
    n_seeds = cover.shape[1]
    uncovered = np.ones(n_seeds)
    chosen: list[int] = []
    while len(chosen) < max_spheres:
        gain = cover @ uncovered
        j = int(np.argmax(gain))
        if gain[j] <= 0:
            break
        chosen.append(j)
        uncovered[cover[j].indices] = 0.0
        if 1.0 - uncovered.mean() >= target:
            break
    return np.asarray(chosen, dtype=np.int64), uncovered == 0.0


def _enclosing_pair(c1: NDArray, r1: float, c2: NDArray, r2: float) -> tuple[NDArray, float]:
    """Smallest sphere containing two spheres (closed form)."""
    d = float(np.linalg.norm(c2 - c1))
    if d + r2 <= r1:
        return c1.copy(), r1
    if d + r1 <= r2:
        return c2.copy(), r2
    r = 0.5 * (d + r1 + r2)
    return c1 + (c2 - c1) * ((r - r1) / d), r


def _min_enclosing(points: NDArray, c0: NDArray, r0: float) -> tuple[NDArray, float]:
    """Centre minimising max_k |p_k − c| (Nelder-Mead from c0); radius ≤ r0."""
    if len(points) == 0:
        return c0, r0

    def radius(c: NDArray) -> float:
        return float(np.sqrt(((points - c) ** 2).sum(axis=1).max()))

    res = minimize(
        radius,
        c0,
        method="Nelder-Mead",
        options={"xatol": 1e-4 * r0, "fatol": 1e-5 * r0, "maxiter": 400},
    )
    c = res.x if res.fun <= radius(c0) else c0
    return c, min(radius(c), r0)


def merge_to(
    n: int,
    centers: NDArray,
    radii: NDArray,
    seeds: NDArray,
    outside_points: NDArray,
    cell_volume: float,
) -> tuple[NDArray, NDArray]:
    """Merge neighbouring spheres pairwise until n remain.

    Parameters
    ----------
    n : int
        Target count (≤ len(centers)).
    centers, radii : (m, 3), (m,) float
        Covering spheres.
    seeds : (s, 3) float
        Surface seeds; each parent covers the seeds its two children covered.
    outside_points : (q, 3) float
        Samples outside the solid; the count a sphere contains × cell_volume
        estimates the volume it adds outside (the merge error).
    cell_volume : float
        Volume represented by one sample.

    Returns
    -------
    centers, radii : (n, 3), (n,) float
    """
    out_tree = cKDTree(outside_points) if len(outside_points) else None
    seed_tree = cKDTree(seeds)

    def outside_set(c: NDArray, r: float) -> set[int]:
        return set(out_tree.query_ball_point(c, r)) if out_tree is not None else set()

    spheres = {i: (centers[i].copy(), float(radii[i])) for i in range(len(centers))}
    seeds_of = {
        i: set(seed_tree.query_ball_point(c, r * (1 + 1e-9))) for i, (c, r) in spheres.items()
    }
    out_of = {i: outside_set(c, r) for i, (c, r) in spheres.items()}
    costs: dict[tuple[int, int], float] = {}
    next_id = len(centers)

    def pair_cost(i: int, j: int) -> float:
        (ci, ri), (cj, rj) = spheres[i], spheres[j]
        pc, pr = _enclosing_pair(ci, ri, cj, rj)
        added = len(outside_set(pc, pr) - (out_of[i] | out_of[j]))
        return added + TIE_WEIGHT * (4.0 / 3.0 * np.pi * pr**3) / cell_volume

    def neighbours(i: int) -> list[int]:
        ci, ri = spheres[i]
        near = [
            j for j, (cj, rj) in spheres.items() if j != i and np.linalg.norm(cj - ci) <= ri + rj
        ]
        return near or [j for j in spheres if j != i]

    for i in list(spheres):
        for j in neighbours(i):
            if i < j:
                costs[(i, j)] = pair_cost(i, j)
    while len(spheres) > n:
        if not costs:  # every remaining sphere is isolated: allow any pair
            ids = sorted(spheres)
            costs = {(a, b): pair_cost(a, b) for k, a in enumerate(ids) for b in ids[k + 1 :]}
        i, j = min(costs, key=costs.__getitem__)
        (ci, ri), (cj, rj) = spheres[i], spheres[j]
        pc, pr = _enclosing_pair(ci, ri, cj, rj)
        merged = seeds_of[i] | seeds_of[j]
        pc, pr = _min_enclosing(seeds[sorted(merged)], pc, pr) if merged else (pc, pr)
        for k in (i, j):
            del spheres[k], seeds_of[k], out_of[k]
        costs = {key: v for key, v in costs.items() if i not in key and j not in key}
        new = next_id
        next_id += 1
        spheres[new] = (pc, pr)
        seeds_of[new] = set(seed_tree.query_ball_point(pc, pr * (1 + 1e-9)))
        out_of[new] = outside_set(pc, pr)
        for k in neighbours(new):
            costs[(k, new)] = pair_cost(k, new)
    ids = sorted(spheres)
    return (
        np.array([spheres[k][0] for k in ids]).reshape(-1, 3),
        np.array([spheres[k][1] for k in ids]),
    )


def tighten(centers: NDArray, radii: NDArray, seeds: NDArray) -> tuple[NDArray, NDArray]:
    """Shrink each sphere to the minimum enclosing ball of the seeds it covers.

    Every seed covered before stays covered (by the same sphere); radii only
    shrink. A sphere covering no seed is left as it is.
    """
    tree = cKDTree(seeds)
    c_out, r_out = centers.copy(), radii.copy()
    for i, (c, r) in enumerate(zip(centers, radii, strict=True)):
        idx = tree.query_ball_point(c, r * (1 + 1e-9))
        if idx:
            c_out[i], r_out[i] = _min_enclosing(seeds[idx], c, r)
    return c_out, r_out
