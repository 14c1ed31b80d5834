"""The engine's contacts of one step handed to the charge model (``post_force``, SI units).

:class:`ChargeInputs` turns the touching pairs and wall contacts of a step
(:mod:`tribodem.refdem.pair_contacts`, :mod:`tribodem.refdem.wall_contacts`) into the
calls of :class:`~tribodem.refdem.charging.ChargeTracker`, as ``fix tribocharge`` sees them:

- condenser law: contact areas S = π R* δ f (f the ``stiffness_correction`` factor); a
  sphere's wall contact is its largest overlap over the mesh's facets this step; with
  rolling renewal also the contact normals and spins (pairs: the normal from i to j
  and both bodies' ω; walls: the overlap-weighted mean normal and ω - Ω_wall);
- fresh-area law (docs/model.md#inputs-per-step): S, a = √(R* δ) (E*_sim/E*_real)^(1/3)
  and the body-frame contact points p = R_i Q_iᵀ n̂ (a static mesh with a surface
  angular velocity: p = R_i Q_iᵀ R_wall(t) n̂, R_wall(t) the rotation by Ω_wall t); with
  ``ChargeModel.contact_radius`` the curvature radius ρ replaces R
  (docs/model.md#contact-radius-of-the-fresh-area-law): a × (ρ/R)^(1/3), S × (ρ/R)^(2/3)
  (pairs: ρ* = ρ_i ρ_j/(ρ_i + ρ_j) and R*), p = ρ_i Q_iᵀ n̂, as ``fix tribocharge
  contact_radius``; with ``ChargeModel.wall_travel = "either"`` also the wall point
  w = R_wallᵀ (x + R n̂), the contact point in the wall's frame
  (docs/model.md#travel-over-the-wall; ``WallSet.material_points``), as ``fix tribocharge
  wall_travel either``;
- ``stiffness_correction hybrid``: the impact and quasi-static area factors of every
  candidate (docs/model.md#hybrid-correction).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tribodem.errors import EngineError
from tribodem.refdem.charging import ChargeTracker, mean_wall_normal
from tribodem.refdem.pair_contacts import PairContacts, TouchingPairs
from tribodem.refdem.type_tables import TypeTables
from tribodem.refdem.wall_contacts import TouchingWalls
from tribodem.refdem.wallset import WallSet

__all__ = ["ChargeInputs", "contact_radii", "contact_radius_factor"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


def contact_radius_factor(rho: Array, r: Array) -> Array:
    """(ρ/r)^(1/3) [-]: the factor of the contact radius a when the curvature radius ρ [m]
    replaces the sphere's r [m] at the same force (Hertz a ∝ (F r)^(1/3)); its square scales
    S. Exactly 1 where ρ == r (docs/model.md#contact-radius-of-the-fresh-area-law; the fix's
    ``contact_radius_factor``)."""
    rho, r = np.asarray(rho, dtype=float), np.asarray(r, dtype=float)
    out = np.ones(np.broadcast(rho, r).shape)
    differ = rho != r
    out[differ] = np.power((rho / r)[differ], 1.0 / 3.0)
    return out


def contact_radii(radius: Array, atom_type: IntArray, per_type: dict[int, float] | None) -> Array:
    """(n,) the radius ρ of each sphere in the fresh-area inputs [m]: ``per_type[type]``
    where it is given and > 0, else the sphere's own ``radius`` (fix tribocharge
    ``contact_radius``, 0: own radius)."""
    rho = np.array(radius, dtype=float)
    for t, value in (per_type or {}).items():
        if value > 0.0:
            rho[atom_type == t] = float(value)
    return rho


class ChargeInputs:
    """Feeds one step's contacts to ``tracker``.

    Parameters
    ----------
    tracker : ChargeTracker
        The charge model.
    radius, atom_type, body : (n,) arrays
        Sphere radii [m], atom types and bodies.
    tables : TypeTables
        Contact constants per type pair (area and radius factors).
    walls : WallSet
        The scene's wall meshes.
    """

    def __init__(
        self,
        tracker: ChargeTracker,
        radius: Array,
        atom_type: IntArray,
        body: IntArray,
        tables: TypeTables,
        walls: WallSet,
    ) -> None:
        self.tracker, self.radius, self.atom_type, self.body = tracker, radius, atom_type, body
        self.tables, self.walls = tables, walls
        self._hybrid_wall_cache: dict[int, tuple[Array, Array]] = {}
        per_type = getattr(tracker.model, "contact_radius", None)
        self.rho = contact_radii(radius, atom_type, per_type)
        """(n,) ρ of each sphere in the fresh-area inputs [m] (= ``radius`` without
        ``ChargeModel.contact_radius``)."""
        self._rho_given = bool(per_type)

    # ------------------------------------------------------------------ pairs
    def add_pairs(self, lst: PairContacts, tp: TouchingPairs, rot: Array, omega_s: Array) -> None:
        """The touching pairs ``tp`` of candidate list ``lst``; ``rot`` (nb, 3, 3) the
        bodies' rotation matrices, ``omega_s`` (n, 3) the spheres' ω [rad/s]."""
        tr = self.tracker
        idx, ri, rj = tp.idx, tp.radius_i, tp.radius_j
        area = math.pi * (ri * rj / (ri + rj)) * tp.deltan * tp.area_factor
        hyb = lst.hybrid_factors() if tr.hybrid else None
        if tr.law == "fresh_area":
            self._fresh_pairs(lst, tp, area, rot)
        elif tr.renewal > 0.0 and idx.size:
            # rolling renewal: normal from i to j, body ω of both spheres
            tr.pairs(
                lst.i,
                lst.j,
                tp.touch,
                idx,
                area,
                -tp.en,
                omega_s[tp.i],
                omega_s[tp.j],
                ri,
                rj,
                factors=hyb,
            )
        else:
            tr.pairs(lst.i, lst.j, tp.touch, idx, area, factors=hyb)

    def _fresh_pairs(self, lst: PairContacts, tp: TouchingPairs, area: Array, rot: Array) -> None:
        """Fresh-area inputs of the touching pairs -> :meth:`ChargeTracker.fresh_pairs`."""
        pi, pj = tp.i, tp.j
        if tp.idx.size == 0:  # nothing touches: only the open episodes close
            empty = np.zeros(0)
            self.tracker.fresh_pairs(pi, pi, pj, empty, empty, np.zeros((0, 3)), np.zeros((0, 3)))
            return
        ri, rj = tp.radius_i, tp.radius_j
        reff = ri * rj / (ri + rj)
        rf = self.tables.radius_factor[self.atom_type[pi], self.atom_type[pj]]
        a = np.sqrt(reff * tp.deltan) * rf
        if self._rho_given:  # ρ* = ρ_i ρ_j/(ρ_i + ρ_j) in place of R*
            rho_i, rho_j = self.rho[pi], self.rho[pj]
            f = contact_radius_factor(rho_i * rho_j / (rho_i + rho_j), reff)
            area, a = area * (f * f), a * f
        self.tracker.fresh_pairs(
            pi * self.radius.size + pj,
            pi,
            pj,
            area,
            a,
            self._body_points(pi, -tp.en, rot),
            self._body_points(pj, tp.en, rot),
        )

    def _body_points(self, s: IntArray, normal: Array, rot: Array) -> Array:
        """Contact points ρ_s Q_sᵀ n̂ (k, 3) in the bodies' frames [m] of spheres ``s`` with
        unit vectors ``normal`` (k, 3) from their centres towards the contacts (space);
        ρ_s = R_s without ``contact_radius``."""
        return self.rho[s, None] * np.einsum("kji,kj->ki", rot[self.body[s]], normal)

    # ------------------------------------------------------------------ walls
    def add_walls(
        self, tw: TouchingWalls | None, rot: Array, omega_s: Array, x: Array | None = None
    ) -> None:
        """The touching wall contacts ``tw`` (None: none) of every mesh; ``rot`` and
        ``omega_s`` as in :meth:`add_pairs`; ``x`` (n, 3) the sphere centres [m] (needed
        for ``wall_travel = "either"``)."""
        tr = self.tracker
        fresh = tr.law == "fresh_area"
        if tw is not None and fresh:
            self._fresh_walls(tw, rot, x)
        elif tw is not None:
            self._largest_overlaps(tw, tw.en if tr.renewal > 0.0 else None, omega_s)
        elif fresh:
            empty = np.zeros(0, dtype=np.int64)
            for k in range(self.walls.n):
                tr.fresh_walls(k, empty, np.zeros(0), np.zeros(0), np.zeros((0, 3)))
        else:
            for k in range(self.walls.n):
                tr.walls(
                    k,
                    np.zeros(0, dtype=np.int64),
                    np.zeros(0),
                    np.zeros(0),
                    factors=self._hybrid_wall_factors(k),
                )

    def _largest_overlaps(self, tw: TouchingWalls, en: Array | None, omega_s: Array) -> None:
        """Largest overlap per (sphere, mesh) this step -> tracker (contacts sorted by sphere).

        With ``en`` (wall -> sphere unit normals of the contacts), for rolling renewal:
        each sphere's contact normal, from its centre towards the wall, is the
        overlap-weighted mean Σ δ_c (-e_n,c) / |Σ δ_c (-e_n,c)| over its contacts with
        the mesh (as ``fix tribocharge`` takes it over the touched facets), and its ω
        relative to the wall's surface rotation, ω - Ω_wall (:meth:`WallSet.surface_spin`:
        nonzero only for a static mesh with a surface angular velocity). Where that sum
        cancels (opposite facets, :func:`~tribodem.refdem.charging.mean_wall_normal`)
        the normal is zero and the tracker makes no rolling update for the sphere.
        """
        s, deltan, af = tw.sphere, tw.deltan, tw.area_factor
        for k in range(self.walls.n):
            sel = tw.mesh == k
            sk, dk, ak = s[sel], deltan[sel], af[sel]
            if sk.size:
                start = np.flatnonzero(np.r_[True, sk[1:] != sk[:-1]])
                dmax = np.maximum.reduceat(dk, start)
                us = sk[start]
                area = math.pi * self.radius[us] * dmax * ak[start]
            else:
                us, area, dmax = sk, dk, dk
            hyb = self._hybrid_wall_factors(k)
            if en is None:
                self.tracker.walls(k, us, area, dmax, factors=hyb)
                continue
            if sk.size:
                nsum = np.add.reduceat(-dk[:, None] * en[sel], start, axis=0)
                normal = mean_wall_normal(nsum, np.add.reduceat(dk, start))
            else:
                normal = np.zeros((0, 3))
            # spin relative to a static mesh's surface rotation
            # (docs/model.md#walls-with-a-surface-angular-velocity)
            spin = omega_s[us] - self.walls.surface_spin(k)
            self.tracker.walls(k, us, area, dmax, normal, spin, self.radius[us], factors=hyb)

    def _fresh_walls(self, tw: TouchingWalls, rot: Array, x: Array | None = None) -> None:
        """Fresh-area inputs per (sphere, mesh) -> :meth:`ChargeTracker.fresh_walls`.

        Contacts sorted by sphere: S = π R δ_max af (the largest over the facets), a from
        δ_max, n̂ the overlap-weighted mean of the unit vectors towards the facets' closest
        points (:func:`mean_wall_normal`; where it cancels, the deepest facet's). On a
        static mesh with a surface angular velocity n̂ is turned by R_wall(Ω_wall t) into
        the drum's co-rotating frame first (docs/model.md#inputs-per-step). Under
        ``wall_travel = "either"`` the wall point w = R_wallᵀ (x + R n̂) on the undeformed
        sphere (R, not ρ) in the wall's frame goes with them (docs/model.md#travel-over-the-wall).
        """
        wl = self.walls
        either = self.tracker.wall_travel == "either"
        if either and x is None:
            raise EngineError("ChargeInputs.add_walls: wall_travel 'either' needs the centres x")
        for k in range(wl.n):
            sel = tw.mesh == k
            sk, dk, ak, ek = tw.sphere[sel], tw.deltan[sel], tw.area_factor[sel], tw.en[sel]
            if sk.size == 0:
                empty = np.zeros(0)
                self.tracker.fresh_walls(k, sk, empty, empty, np.zeros((0, 3)))
                continue
            start = np.flatnonzero(np.r_[True, sk[1:] != sk[:-1]])
            dmax = np.maximum.reduceat(dk, start)
            us = sk[start]
            rad = self.radius[us]
            normal = mean_wall_normal(
                np.add.reduceat(-dk[:, None] * ek, start, axis=0), np.add.reduceat(dk, start)
            )
            lost = ~(normal != 0.0).any(axis=1)
            if lost.any():  # opposite facets cancel: the deepest facet's direction
                ends = [*start[1:].tolist(), sk.size]
                deepest = np.array(
                    [int(np.argmax(dk[a:b])) + a for a, b in zip(start, ends, strict=True)]
                )
                normal[lost] = -ek[deepest[lost]]
            wall_point = None
            if either:
                assert x is not None
                wall_point = wl.material_points(x[us] + rad[:, None] * normal, k)
            if wl.surface_angle[k] != 0.0:
                normal = normal @ wl.surface_rotation(k).T
            rf = self.tables.radius_factor[self.atom_type[us], wl.walls[k].atom_type]
            area = math.pi * rad * dmax * ak[start]
            a = np.sqrt(rad * dmax) * rf
            if self._rho_given:  # ρ in place of R
                f = contact_radius_factor(self.rho[us], rad)
                area, a = area * (f * f), a * f
            self.tracker.fresh_walls(k, us, area, a, self._body_points(us, normal, rot), wall_point)

    def _hybrid_wall_factors(self, mesh: int) -> tuple[Array, Array] | None:
        """Impact and quasi-static area factors (n,) of every sphere against wall ``mesh``
        under ``stiffness_correction hybrid`` [-]; None for the other modes."""
        if not self.tracker.hybrid:
            return None
        cache = self._hybrid_wall_cache
        if mesh not in cache:
            tw = self.walls.walls[mesh].atom_type
            cache[mesh] = (
                self.tables.area_factor_impact[self.atom_type, tw],
                self.tables.area_factor_quasi[self.atom_type, tw],
            )
        return cache[mesh]
