"""All wall meshes of a scene, with contacts computed in each mesh's own frame.

A rotating mesh is rigid, so its triangles are fixed in a frame that turns with
it: sphere centres are rotated into that frame, where the per-triangle data
(normals, barycentric dual vectors) are constant and cached per candidate.
Contact normals and points are rotated back into the space frame. A mesh with
``move_mesh = False`` stays fixed in space and only carries the surface
velocity (LIGGGHTS' ``surface_ang_vel``): as ``FixMeshSurface::setAngVel`` sets
it, each node carries the part of ω × (node - origin) tangential to its triangle,
rescaled to the full magnitude |ω × (node - origin)|, and a contact point the
barycentric interpolation of its triangle's three node velocities (as ``fix
wall/gran`` does). Such a static mesh turns the spheres' frame of reference for
the rolling renewal: :meth:`WallSet.surface_spin` gives its Ω_wall.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tribodem.refdem._vector import cross
from tribodem.refdem.scene import WallMesh
from tribodem.refdem.walls import REGION_FACE, closest_points, mesh_topology

__all__ = ["WallContacts", "WallSet", "axis_rotation"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


def axis_rotation(axis: Array, angle: float) -> Array:
    """Rotation matrix about unit ``axis`` by ``angle`` [rad] (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * kx @ kx


class WallContacts:
    """Touching (sphere, triangle) contacts of one step, one per (sphere, coplanar group)."""

    def __init__(self, cand: IntArray, en: Array, deltan: Array, point: Array) -> None:
        self.cand = cand  # indices into the candidate list
        self.en = en  # (n, 3) unit normal wall -> sphere centre, space frame
        self.deltan = deltan  # (n,) overlap [m]
        self.point = point  # (n, 3) contact point on the triangle, space frame [m]


class WallSet:
    """Triangles of all walls, their topology and rigid motion."""

    def __init__(self, walls: list[WallMesh]) -> None:
        self.walls = list(walls)
        self.n = len(self.walls)
        tris, mesh_of, active, group, off = [], [], [], [], 0
        for k, w in enumerate(self.walls):
            topo = mesh_topology(w.vertices, w.faces)
            tris.append(np.asarray(w.vertices, dtype=float)[topo.faces])
            mesh_of.append(np.full(topo.faces.shape[0], k, dtype=np.int64))
            active.append(topo.active)
            group.append(topo.group + off)
            off += int(topo.group.max()) + 1
        self.ngroups = max(off, 1)
        self.tri = np.concatenate(tris) if tris else np.zeros((0, 3, 3))
        self.mesh = np.concatenate(mesh_of) if tris else np.zeros(0, dtype=np.int64)
        self.active = np.concatenate(active) if tris else np.zeros((0, 7), dtype=bool)
        self.group = np.concatenate(group) if tris else np.zeros(0, dtype=np.int64)
        a, b, c = self.tri[:, 0], self.tri[:, 1], self.tri[:, 2]
        e0, e1 = b - a, c - a
        nrm = cross(e0, e1)
        nrm /= np.linalg.norm(nrm, axis=1)[:, None]
        g00 = np.einsum("ij,ij->i", e0, e0)
        g01 = np.einsum("ij,ij->i", e0, e1)
        g11 = np.einsum("ij,ij->i", e1, e1)
        det = g00 * g11 - g01 * g01
        self.normal = nrm
        self.dual0 = (g11[:, None] * e0 - g01[:, None] * e1) / det[:, None]
        self.dual1 = (g00[:, None] * e1 - g01[:, None] * e0) / det[:, None]
        # heights over the edges opposite vertices a, b, c: a barycentric coordinate
        # -λ_k times h_k is the in-plane distance outside that edge
        area2 = np.sqrt(det)
        self.heights = np.column_stack(
            [
                area2 / np.linalg.norm(c - b, axis=1),
                area2 / np.linalg.norm(c - a, axis=1),
                area2 / np.linalg.norm(b - a, axis=1),
            ]
        )
        self.centroid = self.tri.mean(axis=1)
        self.bound = np.linalg.norm(self.tri - self.centroid[:, None, :], axis=2).max(axis=1)
        self.omega = np.array([w.angular_velocity for w in self.walls], dtype=float)
        self.axis = np.array(
            [np.asarray(w.axis, float) / np.linalg.norm(w.axis) for w in self.walls]
        ).reshape(-1, 3)
        self.origin = np.array([w.origin for w in self.walls], dtype=float).reshape(-1, 3)
        self.moves = np.array([w.move_mesh for w in self.walls], dtype=bool)
        self.angle = np.zeros(self.n)
        """Angle each moving mesh has turned by [rad]."""
        self.rot = np.repeat(np.eye(3)[None], self.n, axis=0)
        self.surface_angle = np.zeros(self.n)
        """Ω_wall t of each static mesh with a surface angular velocity [rad] (fresh-area
        law: the co-rotating frame of its contact points); 0 for moving meshes."""

    # ------------------------------------------------------------------ motion
    def advance(self, dt: float) -> None:
        """Turn the moving meshes by ω dt; the static ones' surface angles grow by ω dt."""
        for k in range(self.n):
            if self.omega[k] != 0.0 and self.moves[k]:
                self.angle[k] += self.omega[k] * dt
                self.rot[k] = axis_rotation(self.axis[k], self.angle[k])
        self.surface_angle += dt * np.where(self.moves, 0.0, self.omega)

    def surface_rotation(self, k: int) -> Array:
        """R_wall (3, 3): the rotation by the surface angle of mesh k about its axis."""
        return axis_rotation(self.axis[k], self.surface_angle[k])

    def material_points(self, x: Array, k: int) -> Array:
        """Space positions (n, 3) [m] as points of the wall material of mesh k, in its own
        frame (docs/model.md#travel-over-the-wall): R^T (x - o) + o with R the rotation of a
        moving mesh by its angle, or of a static mesh's surface by its surface angle
        (``surface_ang_vel``), o its origin; a static mesh without one: ``x``."""
        if self.moves[k]:
            return self.to_frame(x, k)
        if self.surface_angle[k] == 0.0:
            return x
        o = self.origin[k]
        return (x - o) @ self.surface_rotation(k) + o

    def to_frame(self, x: Array, k: int) -> Array:
        """Space positions (n, 3) into the frame of mesh k: R^T (x - o) + o."""
        if self.angle[k] == 0.0:
            return x
        o = self.origin[k]
        return (x - o) @ self.rot[k] + o

    # ------------------------------------------------------------------ lists
    def candidates(self, x: Array, radius: Array, skin: float) -> tuple[IntArray, IntArray]:
        """(sphere, triangle) pairs with distance < r + skin, sorted by sphere, group, triangle.

        Plane distances and centroid distances of all (sphere, triangle) pairs come
        from two matrix products (dense, n × m); the survivors get the exact test.
        """
        empty = np.zeros(0, dtype=np.int64)
        if self.n == 0 or x.shape[0] == 0:
            return empty, empty
        ss, ts = [], []
        for k in range(self.n):
            tri_k = np.flatnonzero(self.mesh == k)
            xf = self.to_frame(x, k)
            reach = radius + skin
            nrm, a0 = self.normal[tri_k], self.tri[tri_k, 0]
            h = xf @ nrm.T - np.einsum("ij,ij->i", a0, nrm)[None, :]
            cen = self.centroid[tri_k]
            d2 = (
                np.einsum("ij,ij->i", xf, xf)[:, None]
                + np.einsum("ij,ij->i", cen, cen)[None, :]
                - 2.0 * (xf @ cen.T)
            )
            lim = self.bound[tri_k][None, :] + reach[:, None]
            s, j = np.nonzero((np.abs(h) < reach[:, None]) & (d2 < lim * lim))
            t = tri_k[j]
            cp, _ = closest_points(xf[s], self.tri[t, 0], self.tri[t, 1], self.tri[t, 2])
            d = xf[s] - cp
            cut = radius[s] + skin
            keep = np.einsum("ij,ij->i", d, d) < cut * cut
            ss.append(s[keep])
            ts.append(t[keep])
        s, t = np.concatenate(ss), np.concatenate(ts)
        order = np.lexsort((t, self.group[t], s))
        return s[order], t[order]

    # ------------------------------------------------------------------ contacts
    def contacts(self, x: Array, radius: Array, ws: IntArray, wt: IntArray) -> WallContacts:
        """Contacts of candidate list (ws, wt) at sphere positions ``x`` (space frame)."""
        k = self.mesh[wt]
        single = self.n == 1
        if single:
            p = self.to_frame(x[ws], 0)
        else:
            o = self.origin[k]
            p = np.einsum("nj,nji->ni", x[ws] - o, self.rot[k]) + o
        w = p - self.tri[wt, 0]
        nrm = self.normal[wt]
        h = np.einsum("ij,ij->i", w, nrm)
        rad = radius[ws]
        near = np.flatnonzero(np.abs(h) < rad)
        if near.size == 0:
            z = np.zeros(0)
            return WallContacts(near, np.zeros((0, 3)), z, np.zeros((0, 3)))
        t = wt[near]
        wn, hn = w[near], h[near]
        s0 = np.einsum("ij,ij->i", wn, self.dual0[t])
        s1 = np.einsum("ij,ij->i", wn, self.dual1[t])
        face = (s0 >= 0.0) & (s1 >= 0.0) & (s0 + s1 <= 1.0)
        pn = p[near]
        cp = pn - hn[:, None] * nrm[near]
        ok = face.copy()
        other = np.flatnonzero(~face)
        if other.size:
            # lower bound of the distance: plane distance and distance outside an edge
            to = t[other]
            lam = np.column_stack([1.0 - s0[other] - s1[other], s0[other], s1[other]])
            outside = np.max(-lam * self.heights[to], axis=1)
            rr = rad[near][other]
            other = other[hn[other] ** 2 + outside**2 < rr * rr]
        if other.size:
            to = t[other]
            q, region = closest_points(pn[other], self.tri[to, 0], self.tri[to, 1], self.tri[to, 2])
            cp[other] = q
            ok[other] = self.active[to, region] | (region == REGION_FACE)
        dv = pn - cp
        dist2 = np.einsum("ij,ij->i", dv, dv)
        rn = rad[near]
        ok &= dist2 < rn * rn
        sel = np.flatnonzero(ok)
        cand = near[sel]
        # one contact per (sphere, coplanar group): candidates are sorted by both
        key = ws[cand] * self.ngroups + self.group[wt[cand]]
        first = np.ones(cand.size, dtype=bool)
        first[1:] = key[1:] != key[:-1]
        cand, sel = cand[first], sel[first]
        dist = np.sqrt(dist2[sel])
        en_f = dv[sel] / dist[:, None]
        cp_f = cp[sel]
        if single and self.angle[0] == 0.0:
            en, point = en_f, cp_f
        elif single:
            rot = self.rot[0]
            en = en_f @ rot.T
            o = self.origin[0]
            point = (cp_f - o) @ rot.T + o
        else:
            kk = k[cand]
            rot = self.rot[kk]
            o = self.origin[kk]
            en = np.einsum("nij,nj->ni", rot, en_f)
            point = np.einsum("nij,nj->ni", rot, cp_f - o) + o
        return WallContacts(cand, en, radius[ws[cand]] - dist, point)

    def velocity(self, point: Array, tri: IntArray) -> Array:
        """Wall velocity at contact points ``point`` (n, 3) on triangles ``tri`` [m/s].

        A moving mesh: the rigid field ω × (p - origin). A static mesh with a surface
        angular velocity: LIGGGHTS' node velocities (the part of ω × (node - origin)
        tangential to the triangle, rescaled to |ω × (node - origin)|) interpolated with
        the barycentric coordinates of p (``fix mesh/surface surface_ang_vel``).
        """
        k = self.mesh[tri]
        w = self.omega[k][:, None] * self.axis[k]
        out = cross(w, point - self.origin[k])
        static = np.flatnonzero(~self.moves[k] & (self.omega[k] != 0.0))
        if static.size:
            t, ks = tri[static], k[static]
            nodes = self.tri[t]  # (n, 3 nodes, 3) [m], a static mesh's own frame is space
            u = np.repeat(self.axis[ks][:, None, :], 3, axis=1)
            # LIGGGHTS: U = (r x u)(-omega), minus its part along the face normal, rescaled
            big_u = -self.omega[ks][:, None, None] * np.cross(nodes - self.origin[ks][:, None], u)
            nrm = self.normal[t][:, None, :]
            tang = big_u - np.einsum("nkj,nkj->nk", big_u, nrm)[:, :, None] * nrm
            mag_t = np.sqrt(np.einsum("nkj,nkj->nk", tang, tang))
            mag_u = np.sqrt(np.einsum("nkj,nkj->nk", big_u, big_u))
            scale = np.where(mag_t > 0.0, mag_u / np.where(mag_t > 0.0, mag_t, 1.0), 0.0)
            v_node = tang * scale[:, :, None]
            rel = point[static] - nodes[:, 0]
            s0 = np.einsum("ij,ij->i", rel, self.dual0[t])
            s1 = np.einsum("ij,ij->i", rel, self.dual1[t])
            bary = np.column_stack([1.0 - s0 - s1, s0, s1])
            out[static] = np.einsum("nk,nkj->nj", bary, v_node)
        return out

    def surface_spin(self, k: int) -> Array:
        """Ω_wall (3,) [rad/s] of mesh k for the rolling renewal
        (docs/model.md#walls-with-a-surface-angular-velocity): ω times the unit axis for a
        static mesh with a surface angular velocity (its facets stand for the wall in the
        co-rotating frame), zero for a moving mesh."""
        if self.moves[k] or self.omega[k] == 0.0:
            return np.zeros(3)
        return self.omega[k] * self.axis[k]
