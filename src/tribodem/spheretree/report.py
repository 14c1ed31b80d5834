"""Fit report of a sphere tree, computed independently of the fitting code.

The sphere union is built as an exact mesh boolean (manifold3d) of tessellated
spheres. Each sphere is tessellated three ways: inscribed (vertices on the
sphere: union ⊂ true union), circumscribed (the inscribed mesh scaled until its
faces are tangent: union ⊃ true union) and volume-equivalent (scaled to the
sphere's exact volume). The reported volumes use the volume-equivalent meshes;
the inscribed/circumscribed unions bound the tessellation error rigorously
(``*_bounds``). A Monte-Carlo estimate (uniform points, winding-number /
ray-parity inside test) cross-checks volume and IoU with its standard error.

Metrics (docs/spheretree.md): volume error (V_U − V_P)/V_P; IoU = |U∩P| / |U∪P|;
coverage = fraction of area-uniform surface samples of P inside U; max_out =
largest distance from the union's boundary outside P to P's surface [m];
max_in = largest distance from a surface point of P outside U to U [m]
(surface samples and the mesh vertices);
inertia_error = ‖I_U − I_P‖_F / ‖I_P‖_F, both about P's centre of mass in the
body frame at equal density.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import manifold3d as m3d
import numpy as np
import trimesh
from numpy.typing import NDArray

from tribodem.mesh.mass import mass_properties
from tribodem.spheretree._geometry import inside_mesh, sphere_union_depth, surface_distance
from tribodem.spheretree.tree import SphereTree

__all__ = ["FitReport", "fit_report", "sphere_union_volume"]

SEGMENTS = 64
"""Circular segments of each tessellated sphere (relative volume deficit ≈ 2e-3
inscribed, removed by the volume-equivalent scaling) [-]."""


@dataclass(frozen=True)
class FitReport:
    """Fit metrics; lengths [m], volumes [m³], fractions [-], time [s]."""

    volume_polyhedron: float
    volume_union: float
    volume_union_bounds: tuple[float, float]
    volume_error: float
    volume_union_mc: float
    volume_union_mc_stderr: float
    iou: float
    iou_bounds: tuple[float, float]
    iou_mc: float
    coverage: float
    max_out: float
    max_in: float
    max_out_rel: float
    max_in_rel: float
    inertia_error: float
    com_offset: float
    time_s: float
    report_time_s: float

    def metrics(self) -> dict[str, float]:
        """The JSON ``metrics`` block (issue 3 keys first, then the extras)."""
        d = asdict(self)
        d["volume_union_bounds"] = list(self.volume_union_bounds)
        d["iou_bounds"] = list(self.iou_bounds)
        return d


def _unit_sphere(segments: int) -> tuple[NDArray, NDArray, float, float]:
    """Tessellated unit sphere: vertices, faces, its volume, its face inradius."""
    mesh = m3d.Manifold.sphere(1.0, segments).to_mesh()
    v = np.asarray(mesh.vert_properties[:, :3], dtype=np.float64)
    v /= np.linalg.norm(v, axis=1)[:, None]
    f = np.asarray(mesh.tri_verts, dtype=np.int64)
    vol = mass_properties(v, f).volume
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    inradius = float(np.abs((n * v[f[:, 0]]).sum(axis=1)).min())
    return v, f, float(vol), inradius


def _manifold(v: NDArray, f: NDArray) -> m3d.Manifold:
    return m3d.Manifold(
        m3d.Mesh(
            vert_properties=np.asarray(v, dtype=np.float32),
            tri_verts=np.asarray(f, dtype=np.uint32),
        )
    )


def _union(centers: NDArray, radii: NDArray, factor: float, unit: tuple) -> m3d.Manifold:
    v, f = unit[0], unit[1]
    parts = [_manifold(c + r * factor * v, f) for c, r in zip(centers, radii, strict=True)]
    return m3d.Manifold.batch_boolean(parts, m3d.OpType.Add) if len(parts) > 1 else parts[0]


def _props(man: m3d.Manifold) -> tuple[float, NDArray, NDArray]:
    mesh = man.to_mesh()
    v = np.asarray(mesh.vert_properties[:, :3], dtype=np.float64)
    f = np.asarray(mesh.tri_verts, dtype=np.int64)
    if len(f) == 0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    mp = mass_properties(v, f)
    # inertia about the body origin (P's COM): parallel-axis shift from the union's COM
    c = mp.center_of_mass
    shift = mp.volume * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    return mp.volume, c, mp.inertia + shift


def sphere_union_volume(
    centers: NDArray, radii: NDArray, segments: int = SEGMENTS
) -> tuple[float, float, float]:
    """Volume of a union of spheres by exact mesh booleans.

    Returns (estimate, lower bound, upper bound), same units cubed.
    """
    unit = _unit_sphere(segments)
    s_true = 4.0 / 3.0 * np.pi
    vals = [
        _union(centers, radii, k, unit).volume()
        for k in ((s_true / unit[2]) ** (1 / 3), 1.0, 1.0 / unit[3])
    ]
    return float(vals[0]), float(vals[1]), float(vals[2])


def fit_report(
    tree: SphereTree,
    mesh: trimesh.Trimesh,
    samples: int = 20000,
    mc_samples: int = 200_000,
    rng: np.random.Generator | int | None = 12345,
) -> FitReport:
    """Measure how well the sphere union matches the polyhedron.

    Parameters
    ----------
    tree : SphereTree
        Result of :func:`build_sphere_tree` on ``mesh``.
    mesh : trimesh.Trimesh
        The polyhedron, in its own (input) frame [m].
    samples : int
        Surface samples for coverage / max_in and for max_out.
    mc_samples : int
        Monte-Carlo points for the volume / IoU cross-check.
    rng : numpy.random.Generator or int or None

    Returns
    -------
    FitReport
    """
    t0 = time.perf_counter()
    rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    scale = float(np.cbrt(6.0 * tree.volume / np.pi))  # D_v: work in O(1) numbers
    v = (np.asarray(mesh.vertices, dtype=np.float64) - tree.center_of_mass) / scale
    f = np.asarray(mesh.faces, dtype=np.int64)
    tri = v[f]
    c, r = tree.centers / scale, tree.radii / scale
    mp = mass_properties(v, f)
    poly = _manifold(v, f)
    unit = _unit_sphere(SEGMENTS)
    factors = ((4.0 / 3.0 * np.pi / unit[2]) ** (1 / 3), 1.0, 1.0 / unit[3])
    unions = [_union(c, r, k, unit) for k in factors]
    vu = [u.volume() for u in unions]
    vi = [(u ^ poly).volume() for u in unions]
    vp = mp.volume
    iou = [i / (u + vp - i) for u, i in zip(vu, vi, strict=True)]
    # inner union: smaller U, smaller U∩P; outer: larger both. IoU bounds from the extremes
    iou_lo = min(vi[1] / (vu[2] + vp - vi[1]), iou[1], iou[2])
    iou_hi = max(vi[2] / (vu[1] + vp - vi[2]), iou[1], iou[2])
    vol_u, _, inertia_u = _props(unions[0])
    # Monte-Carlo cross-check
    lo = np.minimum(tri.reshape(-1, 3).min(axis=0), (c - r[:, None]).min(axis=0))
    hi = np.maximum(tri.reshape(-1, 3).max(axis=0), (c + r[:, None]).max(axis=0))
    box = float(np.prod(hi - lo))
    x = lo + rng.random((mc_samples, 3)) * (hi - lo)
    in_u = sphere_union_depth(x, c, r) >= 0.0
    in_p = inside_mesh(x, tri)
    p_u = in_u.mean()
    mc_vu = box * p_u
    mc_se = box * np.sqrt(p_u * (1.0 - p_u) / mc_samples)
    iou_mc = float((in_u & in_p).sum() / max(1, (in_u | in_p).sum()))
    # surface coverage and inward gap
    surf, _ = trimesh.sample.sample_surface(
        trimesh.Trimesh(v, f, process=False), samples, seed=int(rng.integers(2**31))
    )
    depth = sphere_union_depth(surf, c, r)
    coverage = float((depth >= -1e-9).mean())
    # the mesh vertices join the samples for the gap: corners are where it peaks
    max_in = float(max(0.0, -depth.min(), -sphere_union_depth(v, c, r).min()))
    max_out = _max_outward(c, r, tri, samples, rng)
    i_p = mp.inertia
    inertia_error = float(np.linalg.norm(inertia_u - i_p) / np.linalg.norm(i_p))
    com_u = _props(unions[0])[1]
    return FitReport(
        volume_polyhedron=tree.volume,
        volume_union=vol_u * scale**3,
        volume_union_bounds=(vu[1] * scale**3, vu[2] * scale**3),
        volume_error=float((vol_u - vp) / vp),
        volume_union_mc=float(mc_vu * scale**3),
        volume_union_mc_stderr=float(mc_se * scale**3),
        iou=float(iou[0]),
        iou_bounds=(float(iou_lo), float(iou_hi)),
        iou_mc=iou_mc,
        coverage=coverage,
        max_out=max_out * scale,
        max_in=max_in * scale,
        max_out_rel=max_out,
        max_in_rel=max_in,
        inertia_error=inertia_error,
        com_offset=float(np.linalg.norm(com_u)) * scale,
        time_s=tree.time_s,
        report_time_s=time.perf_counter() - t0,
    )


def _max_outward(
    c: NDArray, r: NDArray, tri: NDArray, samples: int, rng: np.random.Generator
) -> float:
    """Largest distance from a union-boundary point outside P to P's surface."""
    counts = np.maximum(16, np.round(samples * r**2 / (r**2).sum())).astype(int)
    pts = []
    for ci, ri, k in zip(c, r, counts, strict=True):
        u = rng.normal(size=(k, 3))
        pts.append(ci + ri * u / np.linalg.norm(u, axis=1)[:, None])
    p = np.vstack(pts)
    on_boundary = sphere_union_depth(p, c, r) <= 1e-9 * r.max()
    p = p[on_boundary]
    if len(p) == 0:
        return 0.0
    p = p[~inside_mesh(p, tri)]
    return float(surface_distance(p, tri).max()) if len(p) else 0.0
