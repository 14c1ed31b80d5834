"""Build a multi-sphere approximation of a polyhedron: the public entry point.

Pipeline (docs/spheretree.md; Bradshaw & O'Sullivan 2004): surface seeds → Voronoi
vertices inside the mesh → medial spheres → greedy coverage with one adaptive
refinement round → merge optimisation to exactly N → optionally the
volume-matching refinement. All fitting happens in normalised units (lengths
divided by the volume-equivalent diameter D_v, origin at the centre of mass),
so the result does not depend on the mesh's units.
"""

from __future__ import annotations

import time

import numpy as np
import trimesh
from numpy.typing import NDArray

from tribodem.errors import SphereTreeError
from tribodem.mesh.mass import mass_properties
from tribodem.spheretree._blas import single_thread_blas
from tribodem.spheretree._cover import covered_seeds, greedy_cover, merge_to, tighten
from tribodem.spheretree._geometry import surface_distance
from tribodem.spheretree._medial import medial_spheres, surface_seeds, unique_points
from tribodem.spheretree._volume import (
    VolumeSamples,
    kmeans_spheres,
    match_volume,
    objective_samples,
    refine_volume,
    volume_samples,
)
from tribodem.spheretree.tree import SphereTree

__all__ = ["DEFAULT_FIT", "DEFAULT_SEEDS", "FITS", "N_MAX", "build_sphere_tree"]

FITS = ("cover", "volume")
DEFAULT_FIT = "volume"
"""Default fit; see docs/spheretree.md for the accuracy-vs-cost chart behind it."""
DEFAULT_SEEDS = 3000
"""Area-weighted surface samples added to the mesh vertices [-]."""
N_MAX = 64
COVER_TARGET = 0.995
"""Fraction of seeds the greedy selection must cover before merging [-]."""
R_FLOOR = 0.02
"""Smallest medial sphere kept [D_v]."""
SURFACE_TOL = 0.05
"""Protrusion beyond the surface tolerated by the volume fit [D_v]."""
MIN_RADIUS = 0.05
"""Smallest sphere of the volume fit [D_v]: 1/6 of the paper's primary spheres (0.17 D_v)."""
VOLUME_SAMPLES = 40000
"""Jittered-grid samples over the padded bounding box [-]."""
KMEANS_STARTS = 2
"""k-means starts of the volume fit, beside the merged spheres (basins differ) [-]."""
REACH = 0.1
"""r_max = largest inscribed radius + 2·surface_tol + REACH [D_v]."""
BAND = 0.12
"""Half-width of the surface band sampled in full by the volume objective [D_v]."""


def build_sphere_tree(
    mesh: trimesh.Trimesh,
    n: int,
    fit: str = DEFAULT_FIT,
    seeds: int = DEFAULT_SEEDS,
    rng: np.random.Generator | int | None = 0,
    surface_tol: float = SURFACE_TOL,
    volume_samples_count: int = VOLUME_SAMPLES,
    min_radius: float = MIN_RADIUS,
) -> SphereTree:
    """Fit exactly ``n`` spheres to a closed triangle mesh.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Closed, outward-wound particle surface [m] (e.g. from
        :func:`tribodem.mesh.io.load_mesh`).
    n : int
        Number of spheres, 1 to 64.
    fit : {"volume", "cover"}
        ``cover``: covering spheres of the merge optimisation (conservative,
        volume high); ``volume``: then refined to match the polyhedron's volume.
    seeds : int
        Area-weighted surface samples added to the vertices (≥ 100).
    rng : numpy.random.Generator or int or None
        Source of the seed samples (an int seeds a new generator).
    surface_tol : float
        Protrusion tolerated by the volume fit, as a fraction of D_v [-].
    volume_samples_count : int
        Samples of the volume objective.
    min_radius : float
        Smallest radius the volume fit may use, as a fraction of D_v [-] (tiny
        primary spheres would set a tiny DEM time step); capped at half the
        particle's largest inscribed radius for thin particles.

    Returns
    -------
    SphereTree

    Raises
    ------
    SphereTreeError
        ``n`` outside 1..64, unknown ``fit``, too few seeds, an open or
        zero-volume mesh, or a mesh whose medial axis cannot be sampled.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    if not isinstance(n, (int, np.integer)) or not 1 <= n <= N_MAX:
        raise SphereTreeError(f"-n/--nspheres: got {n!r}; must be an integer from 1 to {N_MAX}")
    if fit not in FITS:
        raise SphereTreeError(f"--fit: got {fit!r}; choose one of {', '.join(FITS)}")
    if not isinstance(seeds, (int, np.integer)) or seeds < 100:
        raise SphereTreeError(f"--seeds: got {seeds!r}; use at least 100 surface samples")
    if not 0.0 < surface_tol < 1.0:
        raise SphereTreeError(
            f"surface_tol: got {surface_tol!r}; must be in (0, 1) (a fraction of D_v)"
        )
    if not 0.0 < min_radius < 0.5:
        raise SphereTreeError(
            f"min_radius: got {min_radius!r}; must be in (0, 0.5) (a fraction of D_v)"
        )
    rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if len(faces) < 4 or not mesh.is_watertight:
        raise SphereTreeError(
            "mesh: not a closed surface (watertight, ≥ 4 faces); load it with "
            "tribodem.mesh.io.load_mesh, which says what to repair"
        )
    mp = mass_properties(vertices, faces, density=1.0)
    if not mp.volume > 0.0:
        raise SphereTreeError(
            f"mesh: volume {mp.volume:g} m³ is not positive; the faces must "
            "point outwards (load_mesh fixes inside-out meshes)"
        )
    scale = float(np.cbrt(6.0 * mp.volume / np.pi))  # D_v [m]
    tri = (vertices[faces] - mp.center_of_mass) / scale
    with single_thread_blas():
        centers, radii, n_seeds = _fit_normalised(
            tri, n, fit, seeds, rng, surface_tol, volume_samples_count, min_radius
        )
    if not (np.all(np.isfinite(centers)) and np.all(np.isfinite(radii)) and np.all(radii > 0)):
        raise SphereTreeError(
            "internal: the fit produced non-finite or non-positive radii; "
            "report this mesh (try another --seeds meanwhile)"
        )
    area = float(mesh.area)
    return SphereTree(
        centers=centers * scale,
        radii=radii * scale,
        volume=float(mp.volume),
        area=area,
        center_of_mass=np.asarray(mp.center_of_mass, dtype=np.float64),
        inertia_per_density=np.asarray(mp.inertia, dtype=np.float64),
        fit=fit,
        n_seeds=n_seeds,
        time_s=time.perf_counter() - t0,
        params={
            "seeds": int(seeds),
            "surface_tol": float(surface_tol),
            "min_radius": float(min_radius),
            "volume_samples": int(volume_samples_count),
            "d_v": scale,
            "cpu_s": time.process_time() - c0,
        },
    )


def _fit_normalised(
    tri: NDArray,
    n: int,
    fit: str,
    n_samples: int,
    rng: np.random.Generator,
    surface_tol: float,
    n_vol: int,
    min_radius: float,
) -> tuple[NDArray, NDArray, int]:
    """The pipeline in units of D_v; returns centres, radii and the seed count."""
    seeds, face_of = surface_seeds(tri, n_samples, rng)
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1).sum()
    delta = 0.5 * np.sqrt(area / len(seeds))  # half the mean seed spacing
    max_sel = min(4 * N_MAX, max(3 * n, n + 24))
    for refinement in range(2):
        c_med, r_med = medial_spheres(seeds, tri, R_FLOOR)
        r_cov = r_med + delta
        cover = covered_seeds(seeds, c_med, r_cov)
        chosen, covered = greedy_cover(cover, COVER_TARGET, max_sel)
        if covered.mean() >= COVER_TARGET or len(chosen) >= max_sel or refinement == 1:
            break  # refine only where the medial candidates ran out, not at the cap
        # adaptive refinement: densify the seeds on the faces left uncovered
        bad_faces = np.unique(face_of[~covered])
        extra, extra_f = surface_seeds(
            tri, min(n_samples, 8 * int((~covered).sum())), rng, faces=bad_faces
        )
        seeds, face_of = unique_points(
            np.vstack([seeds, extra]), np.concatenate([face_of, extra_f])
        )
        delta = 0.5 * np.sqrt(area / len(seeds))
    chosen = _fill(chosen, c_med, r_cov, n)
    # a volume-fit sphere stays within r_max = (largest inscribed radius) + reach, so its
    # boundary never leaves the sampled box (there it would have no gradient at all)
    reach = 2.0 * surface_tol + REACH
    samples = volume_samples(tri, seeds, n_vol, pad=reach + 0.02, rng=rng)
    centers, radii = merge_to(
        n, c_med[chosen], r_cov[chosen], seeds, samples.points[~samples.inside], samples.cell_volume
    )
    if fit == "cover":
        centers, radii = tighten(centers, radii, seeds)
    if len(radii) < n:
        if fit == "cover":
            raise SphereTreeError(
                f"-n {n}: the medial axis sampled with {len(seeds)} seeds "
                "supports "
                f"only {len(radii)} distinct covering spheres; lower -n, raise "
                "--seeds or use --fit volume"
            )
        centers, radii = _split(centers, radii, n)
    if fit == "volume":
        v_target = np.pi / 6.0  # V_P in units of D_v³, by definition of D_v
        r_inscribed = _inscribed_radius(samples, tri)
        r_max = r_inscribed + reach
        obj = objective_samples(samples, surface_tol, max(BAND, reach + 0.02 - surface_tol), rng)
        starts = [kmeans_spheres(samples, seeds, n, rng) for _ in range(KMEANS_STARTS)]
        r_min = min(min_radius, 0.5 * r_inscribed)
        centers, radii = refine_volume(
            [centers] + [c for c, _ in starts],
            [radii] + [r for _, r in starts],
            obj,
            v_target,
            surface_tol,
            r_min=r_min,
            r_max=r_max,
        )
        radii = match_volume(centers, radii, samples, r_min, r_max)
    return centers, radii, len(seeds)


def _inscribed_radius(samples: VolumeSamples, tri: NDArray, top: int = 400) -> float:
    """Largest inscribed-ball radius: exact surface distance of the deepest inside samples.

    The seed distance over-estimates depth where seeds are sparse (thin plates), so
    the ``top`` deepest samples by seed distance are re-measured exactly.
    """
    inside = np.nonzero(samples.inside)[0]
    deep = inside[np.argsort(-samples.distance[inside])[:top]]
    return float(surface_distance(samples.points[deep], tri).max())


def _fill(chosen: NDArray, centers: NDArray, radii: NDArray, n: int) -> NDArray:
    """Add non-redundant medial spheres (largest first) until at least n are chosen."""
    if len(chosen) >= n:
        return chosen
    picked = list(chosen)
    for j in np.argsort(-radii):
        if len(picked) >= n:
            break
        if j in picked:
            continue
        d = np.linalg.norm(centers[picked] - centers[j], axis=1)
        if not np.any(d + radii[j] <= radii[picked] * (1 + 1e-6)):
            picked.append(int(j))
    return np.asarray(picked, dtype=np.int64)


def _split(centers: NDArray, radii: NDArray, n: int) -> tuple[NDArray, NDArray]:
    """Split the largest sphere into two overlapping halves until there are n."""
    cs, rs = list(centers), list(radii)
    axes = np.eye(3)
    k = 0
    while len(rs) < n:
        i = int(np.argmax(rs))
        c, r = cs.pop(i), rs.pop(i)
        a = axes[k % 3]
        k += 1
        cs += [c + 0.3 * r * a, c - 0.3 * r * a]
        rs += [0.75 * r, 0.75 * r]
    return np.array(cs), np.array(rs)
