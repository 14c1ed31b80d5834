"""Particle geometry of one case kind: mesh, descriptors, mass properties, primary spheres.

Mass and inertia come from the polyhedron (Mirtich 1996, docs/model.md#particle-shape), never from
the
sphere union; the primary spheres come from :func:`tribodem.spheretree.build_sphere_tree`
(docs/spheretree.md) in the polyhedron's centre-of-mass frame. A kind with ``spheres = 1`` is one
sphere of the volume-equivalent diameter D_v at the centre of mass.

Sphere-tree fits take seconds to tens of seconds, so each fit is cached on disk under
``$TRIBODEM_CACHE`` (default ``~/.cache/tribodem``), keyed by a hash of the mesh, every
fit parameter and the sphere-tree source code: a cached fit is the same fit, not an
approximation, and a change to the fitting code invalidates it.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

from tribodem.case.model import ParticleKind
from tribodem.errors import CaseError
from tribodem.mesh.descriptors import Descriptors, descriptors
from tribodem.mesh.mass import mass_properties

__all__ = ["KindGeometry", "cache_dir", "kind_geometry", "particle_mesh"]

CACHE_VERSION = 1
"""Bump when the cached arrays change meaning."""


@dataclass(frozen=True)
class KindGeometry:
    """Geometry of one particle kind in its centre-of-mass frame (SI units).

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The polyhedron, translated so its centre of mass is the origin [m].
    descriptors : Descriptors
        V_p, A_p, D_max, D_32, sphericity, D_v (docs/model.md#particle-shape).
    inertia_per_density : (3, 3) float
        Polyhedron inertia tensor about the centre of mass at unit density [m⁵],
        products with a minus sign (I_xy = −∫ x y dV).
    spheres : (n, 4) float
        Primary spheres ``x y z r`` in the centre-of-mass frame [m].
    """

    mesh: trimesh.Trimesh
    descriptors: Descriptors
    inertia_per_density: NDArray
    spheres: NDArray

    @property
    def nspheres(self) -> int:
        """Primary spheres per particle n_p."""
        return len(self.spheres)

    @property
    def a_sp(self) -> float:
        """Charged area per primary sphere A_sp = A_p / n_p [m²] (docs/model.md#condenser-model)."""
        return self.descriptors.area / self.nspheres

    @functools.cached_property
    def exposed_shares(self) -> NDArray:
        """(n,) A_sp,i of the ``"exposed"`` rule, merged by radius [m²]
        (:func:`a_sp_spheres`; computed once per geometry)."""
        from tribodem.physics.area_share import area_shares, merge_by_radius

        r = self.spheres[:, 3]
        shares = area_shares(self.spheres[:, :3], r, self.descriptors.area)
        return merge_by_radius(r, shares)

    def a_sp_spheres(self, rule: str = "equal") -> NDArray:
        """(n,) charged area A_sp,i of each primary sphere under ``[charge] area_share`` [m²].

        ``"equal"``: A_p / n_p for every sphere (:attr:`a_sp`, Eq. 3). ``"exposed"``:
        A_p e_i / Σ e_j, e_i = max(exposed area of sphere i in the union, 0.01 · 4π r_i²)
        (docs/model.md#area-share-of-a-primary-sphere, :mod:`tribodem.physics.area_share`).
        LIGGGHTS tells the spheres of a template apart only by their radius (fix
        tribocharge ``a_sp_radius``), so spheres whose radii agree within 1e-9 (relative)
        get the mean of their shares, in both engines; the shares still sum to A_p.
        """
        if rule == "equal":
            return np.full(self.nspheres, self.a_sp)
        if rule == "exposed":
            return self.exposed_shares.copy()
        raise CaseError(f"[charge] area_share = {rule!r}: must be one of 'equal', 'exposed'")

    def contact_radius(self, rule: str = "sphere") -> float:
        """Curvature radius ρ of the fresh-area inputs under ``[charge] contact_radius`` [m]
        (docs/model.md#contact-radius-of-the-fresh-area-law): ``"particle"``: D_v/2, the
        same for every primary sphere (a single sphere: its own radius, exactly);
        ``"sphere"``: 0, each sphere's own radius (fix tribocharge ``contact_radius``)."""
        if rule == "sphere":
            return 0.0
        if rule == "particle":
            return 0.5 * self.descriptors.dv
        raise CaseError(f"[charge] contact_radius = {rule!r}: must be one of 'sphere', 'particle'")

    @property
    def r_min(self) -> float:
        """Smallest primary-sphere radius [m] (sets the Rayleigh time)."""
        return float(self.spheres[:, 3].min())

    @property
    def bounding_radius(self) -> float:
        """Radius about the centre of mass enclosing every primary sphere [m]."""
        return float(np.max(np.linalg.norm(self.spheres[:, :3], axis=1) + self.spheres[:, 3]))

    def mass(self, density: float) -> float:
        """Particle mass ρ V_p [kg]."""
        return density * self.descriptors.volume

    def inertia(self, density: float) -> NDArray:
        """(3, 3) inertia tensor about the centre of mass at ``density`` [kg m²]."""
        return density * self.inertia_per_density


def cache_dir() -> Path:
    """Directory of cached sphere-tree fits (``$TRIBODEM_CACHE`` or ``~/.cache/tribodem``)."""
    root = os.environ.get("TRIBODEM_CACHE") or Path.home() / ".cache" / "tribodem"
    return Path(root) / "spheretrees"


def particle_mesh(kind: ParticleKind, seed: int) -> trimesh.Trimesh:
    """The polyhedron of ``kind``: the preset generated with ``seed``, or the mesh file.

    Raises
    ------
    CaseError
        If the shape generator is not available for a preset.
    """
    if not kind.is_preset:
        from tribodem.mesh.io import load_mesh

        return load_mesh(kind.shape, scale=kind.scale)
    try:
        from tribodem.mesh.shapes import make_shape
    except ImportError:
        raise CaseError(
            f"[particles] shape = {kind.shape!r}: the shape generator "
            "tribodem.mesh.shapes is not installed in this checkout; give a mesh "
            "file path instead"
        ) from None
    mesh = make_shape(kind.shape, seed=seed)
    if kind.scale != 1.0:
        mesh = mesh.copy()
        mesh.apply_scale(kind.scale)
    return mesh


@functools.cache
def _spheretree_code_hash() -> str:
    """Hash of the sphere-tree sources: a changed fitting code invalidates the cache."""
    import tribodem.spheretree

    h = hashlib.sha256()
    for path in sorted(Path(tribodem.spheretree.__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _fit_key(mesh: trimesh.Trimesh, kind: ParticleKind, seed: int) -> str:
    h = hashlib.sha256()
    h.update(_spheretree_code_hash().encode())
    h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(
        f"{CACHE_VERSION}|{kind.spheres}|{kind.sphere_fit}|{kind.sphere_seeds}|{seed}"
        f"|{kind.sphere_min_radius!r}".encode()
    )
    return h.hexdigest()[:32]


def _fit_spheres(mesh: trimesh.Trimesh, kind: ParticleKind, seed: int, use_cache: bool) -> NDArray:
    """(n, 4) primary spheres in the frame of the polyhedron's centre of mass [m]."""
    from tribodem.spheretree import build_sphere_tree

    path = cache_dir() / f"{_fit_key(mesh, kind, seed)}.npy"
    if use_cache and path.is_file():
        return np.load(path)
    tree = build_sphere_tree(
        mesh,
        kind.spheres,
        fit=kind.sphere_fit,
        seeds=kind.sphere_seeds,
        rng=seed,
        min_radius=kind.sphere_min_radius,
    )
    spheres = np.asarray(tree.spheres, dtype=np.float64)
    if use_cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp.npy")
        np.save(tmp, spheres)
        tmp.replace(path)
    return spheres


def kind_geometry(kind: ParticleKind, seed: int, use_cache: bool = True) -> KindGeometry:
    """Mesh, descriptors, mass properties and primary spheres of one particle kind.

    Parameters
    ----------
    kind : ParticleKind
    seed : int
        Seed of the shape generator and of the sphere-tree fit.
    use_cache : bool
        Read and write the on-disk sphere-tree cache.
    """
    mesh = particle_mesh(kind, seed)
    mp = mass_properties(mesh.vertices, mesh.faces, density=1.0)
    centred = mesh.copy()
    centred.apply_translation(-np.asarray(mp.center_of_mass))
    desc = descriptors(centred)
    if kind.spheres == 1:
        spheres = np.array([[0.0, 0.0, 0.0, 0.5 * desc.dv]])
    else:
        # the fit returns centres about the centre of mass of the mesh it was given
        spheres = _fit_spheres(centred, kind, seed, use_cache)
    inertia = np.asarray(mp.inertia, dtype=np.float64)
    if not (
        np.all(np.isfinite(spheres))
        and np.all(spheres[:, 3] > 0)
        and math.isfinite(desc.volume)
        and desc.volume > 0
    ):
        raise CaseError(
            f"[particles] {kind.name}: shape {kind.shape!r} gave no valid spheres "
            "or volume; check the mesh with tribodem describe"
        )
    return KindGeometry(
        mesh=centred, descriptors=desc, inertia_per_density=inertia, spheres=spheres
    )
