"""Sphere-sphere contacts: the candidate list, its tangential histories and forces (SI units).

The candidates (i < j, spheres of different bodies within r_i + r_j + skin,
:func:`~tribodem.refdem.neighbors.pair_candidates`) are kept with their constants
(Y*, G*, β, μ of the type pair, the bodies' m* = M_i M_j/(M_i + M_j), radii) and their
tangential displacement ξ. Each step the touching ones (|x_i - x_j| < r_i + r_j, overlap
δ = r_i + r_j - |x_i - x_j|, unit normal e_n from j to i) get the Hertz-Mindlin force of
:func:`~tribodem.refdem.contact.hertz_mindlin`; ξ of a candidate that does not touch is
reset to zero, as LIGGGHTS forgets the history of a separated pair.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tribodem.refdem.contact import ContactForces, carry_history, hertz_mindlin
from tribodem.refdem.neighbors import pair_candidates, pair_list_stale
from tribodem.refdem.type_tables import TypeTables

__all__ = ["PairContacts", "TouchingPairs"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass
class TouchingPairs:
    """The touching candidates of one step (k of them) and their forces."""

    touch: NDArray[np.bool_]
    """(m,) whether each candidate touches."""
    idx: IntArray
    """(k,) indices of the touching candidates."""
    i: IntArray
    """(k,) first sphere of each contact."""
    j: IntArray
    """(k,) second sphere of each contact."""
    en: Array
    """(k, 3) unit normals from j to i [-]."""
    deltan: Array
    """(k,) overlaps δ [m]."""
    radius_i: Array
    """(k,) radii of i [m]."""
    radius_j: Array
    """(k,) radii of j [m]."""
    area_factor: Array
    """(k,) contact-area factors of the type pairs [-] (``TypeTables.area_factor``)."""
    forces: ContactForces | None
    """Hertz-Mindlin forces on i and torques on i, j; None where nothing touches."""


class PairContacts:
    """Candidate sphere pairs with their constants and tangential histories.

    Parameters
    ----------
    radius, atom_type, body : (n,) arrays
        Sphere radii [m], atom types and bodies.
    mass : (nb,) float
        Body masses [kg].
    tables : TypeTables
        Contact constants per type pair.
    skin : float
        Neighbour skin [m].
    """

    def __init__(
        self,
        radius: Array,
        atom_type: IntArray,
        body: IntArray,
        mass: Array,
        tables: TypeTables,
        skin: float,
    ) -> None:
        self.radius, self.atom_type, self.body, self.mass = radius, atom_type, body, mass
        self.tables, self.skin = tables, skin
        self.i = self.j = np.zeros(0, dtype=np.int64)
        self.shear = np.zeros((0, 3))
        self.rebuilds = 0

    @property
    def keys(self) -> IntArray:
        """Sorted pair keys i n + j of the candidates (n spheres)."""
        return self.i * self.radius.size + self.j

    def rebuild(self, x: Array) -> IntArray:
        """New candidates at sphere centres ``x`` (n, 3) [m], histories carried over;
        returns their keys (for :meth:`ChargeTracker.remap_pairs`)."""
        self.rebuilds += 1
        old = self.keys
        pi, pj = pair_candidates(x, self.radius, self.body, self.skin)
        self.i, self.j = pi, pj
        keys = self.keys
        self.shear = carry_history(old, self.shear, keys)
        self.rsum = self.radius[pi] + self.radius[pj]
        self.rsum2 = self.rsum * self.rsum
        tb = self.tables
        ti, tj = self.atom_type[pi], self.atom_type[pj]
        mi, mj = self.mass[self.body[pi]], self.mass[self.body[pj]]
        # per-candidate constants, gathered once per step for the touching ones
        self.par = np.column_stack(
            [
                tb.y_eff[ti, tj],
                tb.g_eff[ti, tj],
                tb.beta[ti, tj],
                tb.mu[ti, tj],
                mi * mj / (mi + mj),
                tb.area_factor[ti, tj],
                self.radius[pi],
                self.radius[pj],
                self.rsum,
                tb.area_factor_impact[ti, tj],
                tb.area_factor_quasi[ti, tj],
            ]
        )
        self.x_built = x.copy()
        return keys

    def stale(self, x: Array) -> bool:
        """Whether the list must be rebuilt at ``x`` (:func:`pair_list_stale`)."""
        return pair_list_stale(x, self.x_built, self.skin)

    def hybrid_factors(self) -> tuple[Array, Array]:
        """Impact and quasi-static area factors (m,) of every candidate [-] (``hybrid``)."""
        return self.par[:, 9], self.par[:, 10]

    def forces(
        self, x: Array, v: Array, omega: Array, dt: float, update_history: bool
    ) -> TouchingPairs:
        """Contacts and Hertz-Mindlin forces at centres ``x`` [m], velocities ``v`` [m/s]
        and angular velocities ``omega`` [rad/s] of the spheres (n, 3); ξ advanced by
        ``dt`` [s] if ``update_history``."""
        pi, pj = self.i, self.j
        d = x[pi]
        d -= x[pj]
        r2 = np.einsum("ij,ij->i", d, d)
        touch = r2 < self.rsum2
        idx = np.flatnonzero(touch)
        if idx.size == 0:
            if self.shear.size:
                self.shear = np.zeros_like(self.shear)
            e0, z = np.zeros((0, 3)), np.zeros(0)
            return TouchingPairs(touch, idx, idx, idx, e0, z, z, z, z, None)
        ii, jj = pi[idx], pj[idx]
        r = np.sqrt(r2[idx])
        en = d[idx] / r[:, None]
        par = self.par[idx]
        y, g, b, mu, meff, af, ri, rj = (par[:, k] for k in range(8))
        deltan = par[:, 8] - r
        res = hertz_mindlin(
            en,
            deltan,
            v[ii] - v[jj],
            omega[ii],
            omega[jj],
            ri,
            rj,
            meff,
            y,
            g,
            b,
            mu,
            self.shear[idx],
            dt,
            update_history,
        )
        new_shear = np.zeros_like(self.shear)
        new_shear[idx] = res.shear
        self.shear = new_shear
        return TouchingPairs(touch, idx, ii, jj, en, deltan, ri, rj, af, res)
