"""Sphere-wall contacts: the candidate list, its tangential histories and forces (SI units).

The (sphere, triangle) candidates of :meth:`~tribodem.refdem.wallset.WallSet.candidates`
are kept with one history slot per (sphere, coplanar group), as LIGGGHTS' mesh contact
history, and the constants of the sphere's and the wall's types (Y*, G*, β, μ; m* is
the sphere's body mass). Each step the touching ones
(:meth:`~tribodem.refdem.wallset.WallSet.contacts`: one per sphere and group) get the
Hertz-Mindlin force of :func:`~tribodem.refdem.contact.hertz_mindlin` with
v_rel = v_s - v_wall(contact point); a slot that does not touch is reset to zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tribodem.refdem.contact import carry_history, hertz_mindlin
from tribodem.refdem.neighbors import wall_list_stale
from tribodem.refdem.type_tables import TypeTables
from tribodem.refdem.wallset import WallSet

__all__ = ["TouchingWalls", "WallContactList"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass
class TouchingWalls:
    """The touching sphere-wall contacts of one step (k of them), sorted by sphere."""

    sphere: IntArray
    """(k,) sphere of each contact."""
    mesh: IntArray
    """(k,) wall mesh of each contact."""
    en: Array
    """(k, 3) unit normals from the wall's contact point to the sphere centre [-]."""
    deltan: Array
    """(k,) overlaps δ [m]."""
    area_factor: Array
    """(k,) contact-area factors of the type pairs [-] (``TypeTables.area_factor``)."""
    force: Array
    """(k, 3) force on the sphere [N]."""
    torque: Array
    """(k, 3) torque on the sphere about its centre [N m]."""


class WallContactList:
    """Candidate (sphere, triangle) pairs of all walls with their histories.

    Parameters
    ----------
    walls : WallSet
        The scene's wall meshes.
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
        walls: WallSet,
        radius: Array,
        atom_type: IntArray,
        body: IntArray,
        mass: Array,
        tables: TypeTables,
        skin: float,
    ) -> None:
        self.walls, self.radius, self.atom_type = walls, radius, atom_type
        self.body, self.mass, self.tables, self.skin = body, mass, tables, skin
        self.s = self.t = np.zeros(0, dtype=np.int64)
        self.slot = np.zeros(0, dtype=np.int64)
        self.slot_keys = np.zeros(0, dtype=np.int64)
        self.shear = np.zeros((0, 3))
        self.rebuilds = 0

    def rebuild(self, x: Array) -> None:
        """New candidates at sphere centres ``x`` (n, 3) [m], histories carried over."""
        wl = self.walls
        self.rebuilds += 1
        ws, wt = wl.candidates(x, self.radius, self.skin)
        ukeys, slot = np.unique(ws * wl.ngroups + wl.group[wt], return_inverse=True)
        self.shear = carry_history(self.slot_keys, self.shear, ukeys)
        self.s, self.t, self.slot = ws, wt, slot.reshape(-1).astype(np.int64)
        self.slot_keys = ukeys
        tb = self.tables
        tw = np.array([w.atom_type for w in wl.walls], dtype=np.int64)[wl.mesh[wt]]
        ts = self.atom_type[ws]
        self.par = np.column_stack(
            [
                tb.y_eff[ts, tw],
                tb.g_eff[ts, tw],
                tb.beta[ts, tw],
                tb.mu[ts, tw],
                self.mass[self.body[ws]],
                tb.area_factor[ts, tw],
            ]
        )
        self.x_built = [wl.to_frame(x, k).copy() for k in range(wl.n)]

    def stale(self, x: Array) -> bool:
        """Whether the list must be rebuilt at ``x`` (:func:`wall_list_stale`)."""
        return wall_list_stale(self.walls, x, self.x_built, self.skin)

    def forces(
        self, x: Array, v: Array, omega: Array, dt: float, update_history: bool
    ) -> TouchingWalls | None:
        """Contacts and Hertz-Mindlin forces at centres ``x`` [m], velocities ``v`` [m/s]
        and angular velocities ``omega`` [rad/s] of the spheres (n, 3); ξ advanced by
        ``dt`` [s] if ``update_history``. None where nothing touches."""
        ws, wt = self.s, self.t
        if ws.size == 0:
            return None
        wl = self.walls
        wc = wl.contacts(x, self.radius, ws, wt)
        new_shear = np.zeros_like(self.shear)
        out = None
        if wc.cand.size:
            c = wc.cand
            s = ws[c]
            slot = self.slot[c]
            par = self.par[c]
            y, g, b, mu, meff, af = (par[:, k] for k in range(6))
            vw = wl.velocity(wc.point, wt[c])
            res = hertz_mindlin(
                wc.en,
                wc.deltan,
                v[s] - vw,
                omega[s],
                None,
                self.radius[s],
                None,
                meff,
                y,
                g,
                b,
                mu,
                self.shear[slot],
                dt,
                update_history,
            )
            new_shear[slot] = res.shear
            out = TouchingWalls(s, wl.mesh[wt[c]], wc.en, wc.deltan, af, res.force_i, res.torque_i)
        self.shear = new_shear
        return out
