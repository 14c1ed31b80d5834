"""Geometric kernels on raw arrays: inside tests, distances, sphere unions.

Pure functions on NumPy arrays, shared by the fitter and the fit report. All
lengths are in the caller's units (the fitter works in units of D_v).

References
----------
.. [1] A. Jacobson, L. Kavan, O. Sorkine-Hornung, "Robust inside-outside
   segmentation using generalized winding numbers", ACM TOG 32(4), 2013.
.. [2] A. van Oosterom, J. Strackee, "The solid angle of a plane triangle",
   IEEE Trans. Biomed. Eng. 30(2):125-126, 1983.
.. [3] C. Ericson, *Real-Time Collision Detection*, §5.1.5 (closest point on
   a triangle), Morgan Kaufmann, 2005.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "inside_mesh",
    "point_triangle_distance",
    "sphere_union_depth",
    "surface_distance",
    "winding_number",
]

_PAIRS_PER_CHUNK = 2_000_000
"""Point-triangle pairs evaluated per vectorised block (memory ≈ 0.5 GB peak)."""


def winding_number(points: NDArray, triangles: NDArray) -> NDArray:
    """Generalized winding number of a closed triangle surface at each point.

    w(p) = Σ_f Ω_f(p) / 4π, with the signed solid angle Ω_f of triangle f seen
    from p by van Oosterom & Strackee [2]: tan(Ω/2) = a·(b×c) / (abc + (a·b)c
    + (b·c)a + (c·a)b). w ≈ 1 inside an outward-wound closed surface, 0 outside;
    the test w > 1/2 is robust to seams and near-degenerate faces [1].

    Parameters
    ----------
    points : (m, 3) float
        Query points.
    triangles : (f, 3, 3) float
        Triangle corners, outward (counter-clockwise seen from outside).

    Returns
    -------
    (m,) float
        Winding numbers [-].
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    tri = np.asarray(triangles, dtype=np.float64)
    out = np.empty(len(points))
    step = max(1, _PAIRS_PER_CHUNK // max(1, len(tri)))
    t0, t1, t2 = tri[:, 0][None], tri[:, 1][None], tri[:, 2][None]
    for s in range(0, len(points), step):
        p = points[s : s + step, None, :]
        a, b, c = t0 - p, t1 - p, t2 - p
        la = np.sqrt(np.einsum("ijk,ijk->ij", a, a))
        lb = np.sqrt(np.einsum("ijk,ijk->ij", b, b))
        lc = np.sqrt(np.einsum("ijk,ijk->ij", c, c))
        det = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("ijk,ijk->ij", a, b) * lc
            + np.einsum("ijk,ijk->ij", b, c) * la
            + np.einsum("ijk,ijk->ij", c, a) * lb
        )
        out[s : s + step] = np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)
    return out


def inside_mesh(points: NDArray, triangles: NDArray) -> NDArray:
    """Boolean inside test of a closed surface, robust and fast.

    Parity of the crossings of a ray from each point, cast along a generic
    (irrational) direction so that hitting an edge or vertex exactly has measure
    zero; triangles are bucketed on a 2-D grid across the ray direction, so the
    cost is about O(m + f). The test is done for two ray directions, and points
    where they disagree (a numerically grazing hit) are settled by the
    generalized winding number (w > 1/2, [1]).

    Parameters
    ----------
    points : (m, 3) float
    triangles : (f, 3, 3) float

    Returns
    -------
    (m,) bool
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    tri = np.asarray(triangles, dtype=np.float64)
    first = _ray_parity(points @ _ROT_A.T, tri @ _ROT_A.T)
    second = _ray_parity(points @ _ROT_B.T, tri @ _ROT_B.T)
    bad = first != second
    if np.any(bad):
        first[bad] = winding_number(points[bad], tri) > 0.5
    return first


def _rotation(q: tuple[float, float, float, float]) -> NDArray:
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


# two fixed generic ray directions (rotations by irrational quaternions)
_ROT_A = _rotation((0.9238795, 0.2182178, 0.1414214 * np.sqrt(3.0), 0.1 * np.e))
_ROT_B = _rotation((0.7071068, -0.3 * np.sqrt(2.0), 0.1 * np.pi, 0.2 * np.sqrt(5.0)))


def _ray_parity(points: NDArray, tri: NDArray) -> NDArray:
    """Odd number of triangle crossings of the ray p + t·ẑ, t > 0, per point."""
    n_tri = len(tri)
    xy = tri[:, :, :2]
    lo, hi = xy.min(axis=1), xy.max(axis=1)
    origin = lo.min(axis=0)
    extent = np.maximum(hi.max(axis=0) - origin, 1e-300)
    g = int(np.clip(np.sqrt(n_tri), 4, 512))
    h = extent / g
    c0 = np.clip(((lo - origin) / h).astype(np.int64), 0, g - 1)
    c1 = np.clip(((hi - origin) / h).astype(np.int64), 0, g - 1)
    nx, ny = c1[:, 0] - c0[:, 0] + 1, c1[:, 1] - c0[:, 1] + 1
    count = nx * ny
    tri_of = np.repeat(np.arange(n_tri), count)
    k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    cell = (c0[tri_of, 0] + k % nx[tri_of]) * g + c0[tri_of, 1] + k // nx[tri_of]
    order = np.argsort(cell, kind="stable")
    cell_tris = tri_of[order]
    start = np.searchsorted(cell[order], np.arange(g * g + 1))
    # points: their cell, candidates = triangles bucketed there
    rel = (points[:, :2] - origin) / h
    in_grid = np.all((rel >= 0) & (rel < g), axis=1)
    result = np.zeros(len(points), dtype=bool)
    pid = np.nonzero(in_grid)[0]
    if len(pid) == 0:
        return result
    pc = rel[pid].astype(np.int64)
    pcell = pc[:, 0] * g + pc[:, 1]
    ncand = start[pcell + 1] - start[pcell]
    pair_p = np.repeat(pid, ncand)
    off = np.arange(ncand.sum()) - np.repeat(np.cumsum(ncand) - ncand, ncand)
    pair_t = cell_tris[np.repeat(start[pcell], ncand) + off]
    p = points[pair_p]
    a, b, c = tri[pair_t, 0], tri[pair_t, 1], tri[pair_t, 2]

    def edge(u: NDArray, v: NDArray) -> NDArray:
        return (v[:, 0] - u[:, 0]) * (p[:, 1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (p[:, 0] - u[:, 0])

    e_ab, e_bc, e_ca = edge(a, b), edge(b, c), edge(c, a)
    hit = ((e_ab > 0) & (e_bc > 0) & (e_ca > 0)) | ((e_ab < 0) & (e_bc < 0) & (e_ca < 0))
    total = e_ab + e_bc + e_ca
    with np.errstate(divide="ignore", invalid="ignore"):
        z = (e_bc * a[:, 2] + e_ca * b[:, 2] + e_ab * c[:, 2]) / total
    above = hit & (z > p[:, 2])
    crossings = np.bincount(pair_p[above], minlength=len(points))
    result[:] = crossings % 2 == 1
    return result


def point_triangle_distance(points: NDArray, triangles: NDArray) -> NDArray:
    """Unsigned distance from each point to the nearest of the triangles.

    Closest point on a triangle by Voronoi-region classification [3], vectorised
    over all point-triangle pairs in blocks.

    Parameters
    ----------
    points : (m, 3) float
    triangles : (f, 3, 3) float

    Returns
    -------
    (m,) float
        Distances, same units as the input.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    tri = np.asarray(triangles, dtype=np.float64)
    out = np.empty(len(points))
    step = max(1, _PAIRS_PER_CHUNK // max(1, len(tri)))
    A, B, C = tri[:, 0][None], tri[:, 1][None], tri[:, 2][None]
    ab, ac = B - A, C - A
    for s in range(0, len(points), step):
        p = points[s : s + step, None, :]
        out[s : s + step] = np.sqrt(_closest_sq(p, A, B, C, ab, ac).min(axis=1))
    return out


def surface_distance(points: NDArray, triangles: NDArray, k: int = 8) -> NDArray:
    """Exact unsigned distance from each point to a triangle surface, pruned.

    An upper bound d⁺ comes from the k triangles with the nearest centroids;
    then every triangle whose centroid lies within d⁺ + ρ_max (ρ_max: largest
    centroid-to-corner distance) is tested exactly, so the result equals the
    brute-force minimum of :func:`point_triangle_distance`.

    Parameters
    ----------
    points : (m, 3) float
    triangles : (f, 3, 3) float
    k : int
        Triangles in the first, bounding pass.

    Returns
    -------
    (m,) float
    """
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    tri = np.asarray(triangles, dtype=np.float64)
    if len(points) == 0:
        return np.zeros(0)
    cent = tri.mean(axis=1)
    rho = float(np.linalg.norm(tri - cent[:, None], axis=2).max())
    tree = cKDTree(cent)
    k = min(k, len(tri))
    _, near = tree.query(points, k=k)
    near = np.asarray(near).reshape(len(points), k)
    upper = np.sqrt(
        _pair_sq(points, tri, np.repeat(np.arange(len(points)), k), near.ravel())
        .reshape(len(points), k)
        .min(axis=1)
    )
    lists = tree.query_ball_point(points, upper + rho)
    sizes = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(points))
    pair_p = np.repeat(np.arange(len(points)), sizes)
    pair_t = np.fromiter((t for x in lists for t in x), dtype=np.int64, count=int(sizes.sum()))
    sq = _pair_sq(points, tri, pair_p, pair_t)
    best = np.full(len(points), np.inf)
    np.minimum.at(best, pair_p, sq)
    return np.sqrt(np.minimum(best, upper * upper))


def _pair_sq(points: NDArray, tri: NDArray, pair_p: NDArray, pair_t: NDArray) -> NDArray:
    """Squared point-triangle distances for explicit (point, triangle) pairs."""
    out = np.empty(len(pair_p))
    for s in range(0, len(pair_p), _PAIRS_PER_CHUNK):
        pp, tt = pair_p[s : s + _PAIRS_PER_CHUNK], pair_t[s : s + _PAIRS_PER_CHUNK]
        A, B, C = tri[tt, 0][None], tri[tt, 1][None], tri[tt, 2][None]
        out[s : s + len(pp)] = _closest_sq(points[pp][None], A, B, C, B - A, C - A)[0]
    return out


def _closest_sq(p, A, B, C, ab, ac):
    """Squared distance from p (m,1,3) to triangles (1,f,3), Ericson (2005) §5.1.5."""
    dot = lambda u, v: np.einsum("ijk,ijk->ij", *np.broadcast_arrays(u, v))  # noqa: E731
    ap = p - A
    d1, d2 = dot(ab, ap), dot(ac, ap)
    bp = p - B
    d3, d4 = dot(ab, bp), dot(ac, bp)
    cp = p - C
    d5, d6 = dot(ab, cp), dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = 1.0 / (va + vb + vc)
        v = vb * denom
        w = vc * denom
        # edge regions
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    v = np.where(np.isfinite(v), v, 0.0)
    w = np.where(np.isfinite(w), w, 0.0)
    # face region by default
    cv = v.copy()
    cw = w.copy()
    edge_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    edge_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    edge_bc = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
    cv = np.where(edge_bc, 1.0 - np.nan_to_num(t_bc), cv)
    cw = np.where(edge_bc, np.nan_to_num(t_bc), cw)
    cv = np.where(edge_ac, 0.0, cv)
    cw = np.where(edge_ac, np.nan_to_num(t_ac), cw)
    cv = np.where(edge_ab, np.nan_to_num(t_ab), cv)
    cw = np.where(edge_ab, 0.0, cw)
    vert_a = (d1 <= 0) & (d2 <= 0)
    vert_b = (d3 >= 0) & (d4 <= d3)
    vert_c = (d6 >= 0) & (d5 <= d6)
    cv = np.where(vert_c, 0.0, cv)
    cw = np.where(vert_c, 1.0, cw)
    cv = np.where(vert_b, 1.0, cv)
    cw = np.where(vert_b, 0.0, cw)
    cv = np.where(vert_a, 0.0, cv)
    cw = np.where(vert_a, 0.0, cw)
    q = A + ab * cv[..., None] + ac * cw[..., None]
    d = p - q
    return np.einsum("ijk,ijk->ij", d, d)


def sphere_union_depth(points: NDArray, centers: NDArray, radii: NDArray) -> NDArray:
    """Signed depth into a union of spheres: max_i (r_i − |p − c_i|).

    Positive inside the union; for a point outside, minus the value is its exact
    Euclidean distance to the union.

    Parameters
    ----------
    points : (m, 3) float
    centers : (n, 3) float
    radii : (n,) float

    Returns
    -------
    (m,) float
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    radii = np.asarray(radii, dtype=np.float64).reshape(-1)
    out = np.empty(len(points))
    step = max(1, _PAIRS_PER_CHUNK // max(1, len(centers)))
    for s in range(0, len(points), step):
        d = np.linalg.norm(points[s : s + step, None, :] - centers[None], axis=2)
        out[s : s + step] = (radii[None] - d).max(axis=1)
    return out
