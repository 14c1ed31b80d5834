"""The reference DEM engine: multi-sphere clumps, Hertz-Mindlin contacts, mesh walls,
condenser charging; vectorised numpy (SI units).

One :meth:`Simulation.step` follows LIGGGHTS 3.8's Verlet order with one
``fix multisphere``:

1. initial integrate: v_cm += dt/2 F/M, x_cm += dt v_cm, L += dt/2 T,
   quaternion by Richardson iteration (:func:`tribodem.refdem.rigid.richardson`);
   primary spheres are placed at x_cm + R e and moved with v_cm + ω × (R e);
   rotating walls turn by ω_wall dt;
2. sphere-sphere and sphere-wall forces (:mod:`tribodem.refdem.contact`) with
   the half-step velocities, then the charge model (``post_force``);
3. final integrate: forces and torques summed on the bodies (+ M g),
   v_cm += dt/2 F/M, L += dt/2 T, ω from L.

The charge and collision counters behave like ``fix tribocharge``
(:mod:`tribodem.refdem.charging`). Under the fresh-area law (``ChargeModel.law``) the
engine hands every touching contact's inputs to the tracker each step
(docs/model.md#inputs-per-step): S = π R* δ (E*_sim/E*_real)^(2/5), a = √(R* δ)
(E*_sim/E*_real)^(1/3) (the elastic Hertz force's contact radius at the real modulus),
p = R_i Q_iᵀ n̂ with Q_i the body's rotation matrix (a static mesh with a surface angular
velocity: p = R_i Q_iᵀ R_wall(t) n̂, R_wall(t) the rotation by Ω_wall t about the drum
axis, t counted from the first step it turns). The engine has no restart files, so the
episode state lives only in memory.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tribodem.errors import EngineError
from tribodem.refdem._vector import cross
from tribodem.refdem.charging import ChargeTracker, mean_wall_normal
from tribodem.refdem.contact import (
    beta_from_restitution,
    hertz_mindlin,
    shear_modulus_eff,
    youngs_modulus_eff,
)
from tribodem.refdem.neighbors import pair_candidates
from tribodem.refdem.rigid import angmom_to_omega, normalize, quat_to_matrix, richardson
from tribodem.refdem.scene import Scene
from tribodem.refdem.wallset import WallSet

__all__ = ["Simulation"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _axis_rotation(axis: Array, angle: float) -> Array:
    """Rotation matrix (3, 3) about unit ``axis`` by ``angle`` [rad] (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * kx @ kx


class Simulation:
    """Integrates a :class:`~tribodem.refdem.scene.Scene`.

    Parameters
    ----------
    scene : Scene
        Bodies, materials, walls and charge model.
    skin : float, optional
        Neighbour-list skin [m]; default half the smallest sphere radius.
    charging : bool
        Track charge from the start (else call :meth:`start_charging`).
    """

    def __init__(self, scene: Scene, skin: float | None = None, charging: bool = True) -> None:
        scene.validate()
        self.scene = scene
        self.dt = float(scene.timestep)
        tpl = scene.templates
        bt = np.asarray(scene.body_template, dtype=np.int64)
        nsph = np.array([tpl[t].nspheres for t in bt], dtype=np.int64)
        self.body = np.repeat(np.arange(bt.size), nsph)
        self.disp = np.concatenate([tpl[t].offsets for t in bt]) if bt.size else np.zeros((0, 3))
        self.radius = np.concatenate([tpl[t].radii for t in bt]) if bt.size else np.zeros(0)
        self.atom_type = np.concatenate([np.full(tpl[t].nspheres, tpl[t].atom_type) for t in bt])
        self.mass = np.array([tpl[t].mass for t in bt], dtype=float)
        self.moments = np.array([tpl[t].principal_moments for t in bt], dtype=float)
        self.body_type = bt
        self.nspheres = int(self.radius.size)
        self.skin = float(skin) if skin is not None else 0.5 * float(self.radius.min())
        self.gravity = np.asarray(scene.gravity, dtype=float)

        self.xcm = np.array(scene.position, dtype=float)
        self.quat = normalize(np.array(scene.quaternion, dtype=float))
        self.rot = quat_to_matrix(self.quat)
        nb = bt.size
        self.vcm = np.zeros((nb, 3)) if scene.velocity is None else np.array(scene.velocity, float)
        omega0 = np.zeros((nb, 3)) if scene.omega is None else np.array(scene.omega, float)
        # L = R diag(I) R^T ω
        self.angmom = np.einsum(
            "nik,nk->ni", self.rot, self.moments * np.einsum("nki,nk->ni", self.rot, omega0)
        )
        self.omega = angmom_to_omega(self.angmom, self.rot, self.moments)
        self.fcm = np.zeros((nb, 3))
        self.tcm = np.zeros((nb, 3))
        self.step_count = 0
        self.time = 0.0

        self._build_type_tables()
        self.walls = WallSet(scene.walls)
        self.surface_angle = np.zeros(self.walls.n)
        """Ω_wall t of each static mesh with a surface angular velocity [rad] (fresh-area
        law: the co-rotating frame of its contact points); 0 for moving meshes."""
        self._set_x()
        self.v = self.sphere_velocities()
        self.pair_i = self.pair_j = np.zeros(0, dtype=np.int64)
        self.pair_shear = np.zeros((0, 3))
        self.wall_s = self.wall_t = np.zeros(0, dtype=np.int64)
        self.wall_slot = np.zeros(0, dtype=np.int64)
        self.wall_slot_keys = np.zeros(0, dtype=np.int64)
        self.wall_shear = np.zeros((0, 3))
        self.rebuilds = 0
        self.wall_rebuilds = 0

        ch = scene.charge
        self.tracker: ChargeTracker | None = None
        self._hybrid_wall_cache: dict[int, tuple[Array, Array]] = {}
        if ch is not None:
            a_sp = np.concatenate([np.full(tpl[t].nspheres, tpl[t].a_sp) for t in bt])
            phi = np.concatenate([np.full(tpl[t].nspheres, tpl[t].work_function) for t in bt])
            wall_phi = np.array([w.work_function for w in scene.walls], dtype=float)
            self.tracker = ChargeTracker(ch, a_sp, phi, wall_phi, scene.charge_initial, self.dt)
        self.charging = bool(charging) and self.tracker is not None
        self._rebuild_pairs()
        self._rebuild_walls()
        self._forces(update_history=False)

    # ------------------------------------------------------------------ setup
    def _build_type_tables(self) -> None:
        sc = self.scene
        nt = max(sc.materials) + 1
        self.y_eff = np.zeros((nt, nt))
        self.g_eff = np.zeros((nt, nt))
        self.beta = np.zeros((nt, nt))
        self.mu = np.zeros((nt, nt))
        self.area_factor = np.ones((nt, nt))
        # hybrid (docs/model.md#hybrid-correction): areas stay uncorrected (area_factor 1) and the
        # tracker scales each transfer by one of these two tables
        self.area_factor_impact = np.ones((nt, nt))
        self.area_factor_quasi = np.ones((nt, nt))
        # fresh-area law: a = √(R* δ) (E*_sim/E*_real)^(1/3), the elastic force's contact
        # radius at the real modulus (docs/model.md#inputs-per-step)
        self.radius_factor = np.ones((nt, nt))
        ch = sc.charge
        exponent = {"none": 0.0, "impact": 0.4, "quasistatic": 2.0 / 3.0}
        hybrid = ch is not None and ch.stiffness_correction == "hybrid"
        for a, ma in sc.materials.items():
            for b, mb in sc.materials.items():
                e_, n_ = (
                    (ma.youngs_modulus, ma.poisson_ratio),
                    (mb.youngs_modulus, mb.poisson_ratio),
                )
                self.y_eff[a, b] = youngs_modulus_eff(*e_, *n_)
                self.g_eff[a, b] = shear_modulus_eff(*e_, *n_)
                rest = sc.restitution.get((a, b), sc.restitution.get((b, a)))
                fric = sc.friction.get((a, b), sc.friction.get((b, a)))
                if rest is None or fric is None:
                    continue
                if not 0.0 < rest <= 1.0:
                    raise EngineError(
                        f"reference scene: restitution {rest} for types ({a}, {b}) "
                        "must be in (0, 1]"
                    )
                self.beta[a, b] = beta_from_restitution(rest)
                self.mu[a, b] = fric
                if ch is not None and ch.stiffness_correction != "none":
                    if ch.youngs_real is None or a not in ch.youngs_real or b not in ch.youngs_real:
                        raise EngineError(
                            "reference scene: stiffness_correction needs "
                            "'youngs_real' for every atom type, walls included"
                        )
                    real = youngs_modulus_eff(
                        ch.youngs_real[a], ma.poisson_ratio, ch.youngs_real[b], mb.poisson_ratio
                    )
                    self.radius_factor[a, b] = (real / self.y_eff[a, b]) ** (-1.0 / 3.0)
                    if hybrid:
                        self.area_factor_impact[a, b] = (real / self.y_eff[a, b]) ** (-0.4)
                        self.area_factor_quasi[a, b] = (real / self.y_eff[a, b]) ** (-2.0 / 3.0)
                        continue
                    p = exponent[ch.stiffness_correction]
                    self.area_factor[a, b] = (real / self.y_eff[a, b]) ** (-p)

    def start_charging(self) -> None:
        """Begin tracking collisions and moving charge from the next step on."""
        if self.tracker is None:
            raise EngineError("reference scene has no charge model; set Scene.charge")
        self.charging = True

    def set_body_state(
        self, body: int, position: Array, velocity: Array, omega: Array | None = None
    ) -> None:
        """Reset one body's centre of mass, velocity and angular velocity (LIGGGHTS ``set``)."""
        self.xcm[body] = position
        self.vcm[body] = velocity
        w = np.zeros(3) if omega is None else np.asarray(omega, dtype=float)
        r = self.rot[body]
        self.angmom[body] = r @ (self.moments[body] * (r.T @ w))
        self.omega = angmom_to_omega(self.angmom, self.rot, self.moments)
        self._set_x()
        self.v = self.sphere_velocities()
        self._check_lists()

    def max_sphere_speed(self) -> float:
        """Largest primary-sphere speed [m/s] (the settling criterion)."""
        v = self.sphere_velocities()
        return math.sqrt(float(np.einsum("ij,ij->i", v, v).max())) if v.size else 0.0

    def set_wall_rotation(self, angular_velocity: float, mesh: int = 0) -> None:
        """Set the rotation rate of wall ``mesh`` [rad/s]."""
        self.walls.omega[mesh] = float(angular_velocity)

    # ------------------------------------------------------------------ state
    def _set_x(self) -> None:
        rot_b = self.rot[self.body]
        self.rdisp = np.einsum("nij,nj->ni", rot_b, self.disp)
        self.x = self.xcm[self.body] + self.rdisp

    def sphere_velocities(self) -> Array:
        """Primary-sphere velocities v_cm + ω × (R e) (n, 3) [m/s]."""
        return self.vcm[self.body] + cross(self.omega[self.body], self.rdisp)

    # ------------------------------------------------------------------ lists
    def _rebuild_pairs(self) -> None:
        self.rebuilds += 1
        n = self.nspheres
        pi, pj = pair_candidates(self.x, self.radius, self.body, self.skin)
        keys = pi * n + pj
        shear = np.zeros((pi.size, 3))
        old = self.pair_i * n + self.pair_j
        if old.size and keys.size:
            pos = np.minimum(np.searchsorted(old, keys), old.size - 1)
            hit = old[pos] == keys
            shear[hit] = self.pair_shear[pos[hit]]
        self.pair_i, self.pair_j, self.pair_shear = pi, pj, shear
        self.pair_rsum = self.radius[pi] + self.radius[pj]
        ti, tj = self.atom_type[pi], self.atom_type[pj]
        mi, mj = self.mass[self.body[pi]], self.mass[self.body[pj]]
        self.pair_rsum2 = self.pair_rsum * self.pair_rsum
        # per-candidate constants, gathered once per step for the touching ones
        self.pair_par = np.column_stack(
            [
                self.y_eff[ti, tj],
                self.g_eff[ti, tj],
                self.beta[ti, tj],
                self.mu[ti, tj],
                mi * mj / (mi + mj),
                self.area_factor[ti, tj],
                self.radius[pi],
                self.radius[pj],
                self.pair_rsum,
                self.area_factor_impact[ti, tj],
                self.area_factor_quasi[ti, tj],
            ]
        )
        if self.tracker is not None:
            self.tracker.remap_pairs(keys)
        self.x_pairs = self.x.copy()

    def _rebuild_walls(self) -> None:
        wl = self.walls
        self.wall_rebuilds += 1
        ws, wt = wl.candidates(self.x, self.radius, self.skin)
        ukeys, slot = np.unique(ws * wl.ngroups + wl.group[wt], return_inverse=True)
        wshear = np.zeros((ukeys.size, 3))
        if self.wall_slot_keys.size and ukeys.size:
            old = self.wall_slot_keys
            pos = np.minimum(np.searchsorted(old, ukeys), old.size - 1)
            hit = self.wall_slot_keys[pos] == ukeys
            wshear[hit] = self.wall_shear[pos[hit]]
        self.wall_s, self.wall_t, self.wall_slot = ws, wt, slot.reshape(-1).astype(np.int64)
        self.wall_slot_keys, self.wall_shear = ukeys, wshear
        tw = np.array([w.atom_type for w in wl.walls], dtype=np.int64)[wl.mesh[wt]]
        ts = self.atom_type[ws]
        self.wall_par = np.column_stack(
            [
                self.y_eff[ts, tw],
                self.g_eff[ts, tw],
                self.beta[ts, tw],
                self.mu[ts, tw],
                self.mass[self.body[ws]],
                self.area_factor[ts, tw],
            ]
        )
        self.x_walls = [wl.to_frame(self.x, k).copy() for k in range(wl.n)]

    @staticmethod
    def _moved(a: Array, b: Array) -> float:
        d = a - b
        return math.sqrt(float(np.einsum("ij,ij->i", d, d).max())) if d.size else 0.0

    def _check_lists(self) -> None:
        if 2.0 * self._moved(self.x, self.x_pairs) > self.skin:
            self._rebuild_pairs()
        wl = self.walls
        if any(
            self._moved(wl.to_frame(self.x, k), self.x_walls[k]) > self.skin for k in range(wl.n)
        ):
            self._rebuild_walls()

    # ------------------------------------------------------------------ forces
    def _forces(self, update_history: bool = True) -> None:
        x, v, dt = self.x, self.v, self.dt
        omega_s = self.omega[self.body]
        ends_s, ends_f, ends_t = [], [], []
        tracker = self.tracker
        track = self.charging and update_history and tracker is not None
        renew = track and tracker is not None and tracker.renewal > 0.0
        fresh = track and tracker is not None and tracker.law == "fresh_area"
        if track:
            assert tracker is not None
            tracker.begin_step()

        # sphere-sphere
        pi, pj = self.pair_i, self.pair_j
        d = x[pi]
        d -= x[pj]
        r2 = np.einsum("ij,ij->i", d, d)
        touch = r2 < self.pair_rsum2
        idx = np.flatnonzero(touch)
        area = np.zeros(0)
        if idx.size:
            ii, jj = pi[idx], pj[idx]
            r = np.sqrt(r2[idx])
            en = d[idx] / r[:, None]
            par = self.pair_par[idx]
            y, g, b, mu, meff, af, ri, rj = (par[:, k] for k in range(8))
            deltan = par[:, 8] - r
            res = hertz_mindlin(
                en,
                deltan,
                v[ii] - v[jj],
                omega_s[ii],
                omega_s[jj],
                ri,
                rj,
                meff,
                y,
                g,
                b,
                mu,
                self.pair_shear[idx],
                dt,
                update_history,
            )
            new_shear = np.zeros_like(self.pair_shear)
            new_shear[idx] = res.shear
            self.pair_shear = new_shear
            ends_s += [ii, jj]
            ends_f += [res.force_i, -res.force_i]
            ends_t += [res.torque_i, res.torque_j]
            if track:
                area = math.pi * (ri * rj / (ri + rj)) * deltan * af
        elif self.pair_shear.size:
            self.pair_shear = np.zeros_like(self.pair_shear)
        # hybrid: the impact and quasi-static factors of every candidate
        hyb = (
            (self.pair_par[:, 9], self.pair_par[:, 10])
            if track and tracker is not None and tracker.hybrid
            else None
        )
        if tracker is not None and fresh:
            if idx.size:
                self._fresh_pair_inputs(tracker, idx, en, deltan, area)
            else:
                self._fresh_pair_inputs(tracker, idx, np.zeros((0, 3)), area, area)
        elif tracker is not None and renew and idx.size:
            # rolling renewal: normal from i to j, body ω of both spheres
            tracker.pairs(
                pi, pj, touch, idx, area, -en, omega_s[ii], omega_s[jj], ri, rj, factors=hyb
            )
        elif tracker is not None and track:
            tracker.pairs(pi, pj, touch, idx, area, factors=hyb)

        # sphere-wall
        ws, wt = self.wall_s, self.wall_t
        walls_done = False
        if ws.size:
            wl = self.walls
            wc = wl.contacts(x, self.radius, ws, wt)
            new_wshear = np.zeros_like(self.wall_shear)
            if wc.cand.size:
                c = wc.cand
                s = ws[c]
                slot = self.wall_slot[c]
                par = self.wall_par[c]
                y, g, b, mu, meff, af = (par[:, k] for k in range(6))
                vw = wl.velocity(wc.point, wt[c])
                res = hertz_mindlin(
                    wc.en,
                    wc.deltan,
                    v[s] - vw,
                    omega_s[s],
                    None,
                    self.radius[s],
                    None,
                    meff,
                    y,
                    g,
                    b,
                    mu,
                    self.wall_shear[slot],
                    dt,
                    update_history,
                )
                new_wshear[slot] = res.shear
                ends_s.append(s)
                ends_f.append(res.force_i)
                ends_t.append(res.torque_i)
                if fresh:
                    self._fresh_wall_inputs(s, wl.mesh[wt[c]], wc.deltan, af, wc.en)
                    walls_done = True
                elif track:
                    self._wall_charging(
                        s, wl.mesh[wt[c]], wc.deltan, af, wc.en if renew else None, omega_s
                    )
                    walls_done = True
            self.wall_shear = new_wshear
        if tracker is not None and track:
            if not walls_done and fresh:
                empty = np.zeros(0, dtype=np.int64)
                for k in range(self.walls.n):
                    tracker.fresh_walls(k, empty, np.zeros(0), np.zeros(0), np.zeros((0, 3)))
            elif not walls_done:
                for k in range(self.walls.n):
                    tracker.walls(
                        k,
                        np.zeros(0, dtype=np.int64),
                        np.zeros(0),
                        np.zeros(0),
                        factors=self._hybrid_wall_factors(k),
                    )
            tracker.end_step()

        # sum on bodies (gravity added in final integrate)
        nb = self.mass.size
        self.fcm = np.zeros((nb, 3))
        self.tcm = np.zeros((nb, 3))
        if ends_s:
            s = np.concatenate(ends_s)
            f = np.concatenate(ends_f)
            t = np.concatenate(ends_t) + cross(self.rdisp[s], f)
            bid = self.body[s]
            for k in range(3):
                self.fcm[:, k] = np.bincount(bid, f[:, k], minlength=nb)
                self.tcm[:, k] = np.bincount(bid, t[:, k], minlength=nb)
        self.fcm += self.mass[:, None] * self.gravity

    def _wall_charging(
        self,
        s: NDArray[np.int64],
        mesh: NDArray[np.int64],
        deltan: Array,
        af: Array,
        en: Array | None = None,
        omega_s: Array | None = None,
    ) -> None:
        """Largest overlap per (sphere, mesh) this step -> tracker (contacts sorted by sphere).

        With ``en`` (wall -> sphere unit normals of the contacts) and ``omega_s``
        (sphere angular velocities), for rolling renewal: each sphere's contact
        normal, from its centre towards the wall, is the overlap-weighted mean
        Σ δ_c (-e_n,c) / |Σ δ_c (-e_n,c)| over its contacts with the mesh (as
        ``fix tribocharge`` takes it over the touched facets), and its ω relative to
        the wall's surface rotation, ω - Ω_wall (:meth:`WallSet.surface_spin`: nonzero
        only for a static mesh with a surface angular velocity). Where that sum cancels
        (opposite facets, :func:`~tribodem.refdem.charging.mean_wall_normal`) the normal
        is zero and the tracker makes no rolling update for the sphere this step.
        """
        assert self.tracker is not None
        for k in range(self.walls.n):
            sel = mesh == k
            sk, dk, ak = s[sel], deltan[sel], af[sel]
            if sk.size:
                start = np.flatnonzero(np.r_[True, sk[1:] != sk[:-1]])
                dmax = np.maximum.reduceat(dk, start)
                us = sk[start]
                area = math.pi * self.radius[us] * dmax * ak[start]
            else:
                us, area, dmax = sk, dk, dk
            hyb = self._hybrid_wall_factors(k)
            if en is None or omega_s is None:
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

    def _body_points(self, s: IntArray, normal: Array) -> Array:
        """Contact points R_s Q_sᵀ n̂ (k, 3) in the bodies' frames [m] of spheres ``s`` with
        unit vectors ``normal`` (k, 3) from their centres towards the contacts (space)."""
        return self.radius[s, None] * np.einsum("kji,kj->ki", self.rot[self.body[s]], normal)

    def _fresh_pair_inputs(
        self, tracker: ChargeTracker, idx: IntArray, en: Array, deltan: Array, area: Array
    ) -> None:
        """Fresh-area inputs of the touching candidates ``idx`` (unit vectors ``en`` from
        j to i, overlaps ``deltan`` [m], impact-corrected ``area`` [m²]) ->
        :meth:`ChargeTracker.fresh_pairs`."""
        pi, pj = self.pair_i[idx], self.pair_j[idx]
        if idx.size == 0:  # nothing touches: only the open episodes close
            empty = np.zeros(0)
            tracker.fresh_pairs(pi, pi, pj, empty, empty, np.zeros((0, 3)), np.zeros((0, 3)))
            return
        ri, rj = self.radius[pi], self.radius[pj]
        reff = ri * rj / (ri + rj)
        rf = self.radius_factor[self.atom_type[pi], self.atom_type[pj]]
        tracker.fresh_pairs(
            pi * self.nspheres + pj,
            pi,
            pj,
            area,
            np.sqrt(reff * deltan) * rf,
            self._body_points(pi, -en),
            self._body_points(pj, en),
        )

    def _fresh_wall_inputs(
        self, s: IntArray, mesh: IntArray, deltan: Array, af: Array, en: Array
    ) -> None:
        """Fresh-area inputs per (sphere, mesh) -> :meth:`ChargeTracker.fresh_walls`.

        Contacts sorted by sphere: S = π R δ_max af (the largest over the facets), a from
        δ_max, n̂ the overlap-weighted mean of the unit vectors towards the facets' closest
        points (:func:`mean_wall_normal`; where it cancels, the deepest facet's). On a
        static mesh with a surface angular velocity n̂ is turned by R_wall(Ω_wall t) into
        the drum's co-rotating frame first (docs/model.md#inputs-per-step).
        """
        assert self.tracker is not None
        wl = self.walls
        for k in range(wl.n):
            sel = mesh == k
            sk, dk, ak, ek = s[sel], deltan[sel], af[sel], en[sel]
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
            if self.surface_angle[k] != 0.0:
                normal = normal @ _axis_rotation(wl.axis[k], self.surface_angle[k]).T
            rf = self.radius_factor[self.atom_type[us], wl.walls[k].atom_type]
            self.tracker.fresh_walls(
                k,
                us,
                math.pi * rad * dmax * ak[start],
                np.sqrt(rad * dmax) * rf,
                self._body_points(us, normal),
            )

    def _hybrid_wall_factors(self, mesh: int) -> tuple[Array, Array] | None:
        """Impact and quasi-static area factors (n,) of every sphere against wall ``mesh``
        under ``stiffness_correction hybrid`` [-]; None for the other modes."""
        if self.tracker is None or not self.tracker.hybrid:
            return None
        cache = self._hybrid_wall_cache
        if mesh not in cache:
            tw = self.walls.walls[mesh].atom_type
            cache[mesh] = (
                self.area_factor_impact[self.atom_type, tw],
                self.area_factor_quasi[self.atom_type, tw],
            )
        return cache[mesh]

    # ------------------------------------------------------------------ integrate
    def step(self, n: int = 1) -> None:
        """Advance ``n`` timesteps."""
        dt, dtf = self.dt, 0.5 * self.dt
        minv = 1.0 / self.mass[:, None]
        for _ in range(n):
            self.vcm += dtf * self.fcm * minv
            self.xcm += dt * self.vcm
            self.angmom += dtf * self.tcm
            self.omega = angmom_to_omega(self.angmom, self.rot, self.moments)
            self.quat, self.omega = richardson(self.quat, self.angmom, self.omega, self.moments, dt)
            self.rot = quat_to_matrix(self.quat)
            self._set_x()
            self.v = self.sphere_velocities()
            self.walls.advance(dt)
            self.surface_angle += dt * np.where(self.walls.moves, 0.0, self.walls.omega)
            self.step_count += 1
            self.time += dt
            self._check_lists()
            self._forces(update_history=True)
            self.vcm += dtf * self.fcm * minv
            self.angmom += dtf * self.tcm
            self.omega = angmom_to_omega(self.angmom, self.rot, self.moments)
        self.v = self.sphere_velocities()

    # ------------------------------------------------------------------ observables
    def kinetic_energy(self) -> tuple[float, float]:
        """Translational and rotational kinetic energy of all bodies [J]."""
        trans = 0.5 * float(np.sum(self.mass * np.einsum("ij,ij->i", self.vcm, self.vcm)))
        rot = 0.5 * float(np.sum(np.einsum("ij,ij->i", self.angmom, self.omega)))
        return trans, rot

    def charges(self) -> Array:
        """Primary-sphere charges (n,) [C] (zeros without a charge model)."""
        return np.zeros(self.nspheres) if self.tracker is None else self.tracker.q.copy()
