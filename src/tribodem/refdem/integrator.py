"""Rigid multi-sphere bodies and their velocity-Verlet step (LIGGGHTS 3.8 ``fix multisphere``).

A body b has mass M, principal moments I (body frame), centre of mass x_cm, velocity
v_cm, quaternion q (rotation matrix Q) and angular momentum L; ω = Q diag(1/I) Qᵀ L
(:func:`~tribodem.refdem.rigid.angmom_to_omega`). Its primary sphere s sits at
x_s = x_cm + Q e_s (e_s its offset in the body frame) and moves with
v_s = v_cm + ω × (Q e_s). One step of dt (SI units):

1. :meth:`RigidBodies.initial_integrate`: v_cm += dt/2 F/M, x_cm += dt v_cm,
   L += dt/2 T, q advanced a full step by Richardson iteration
   (:func:`~tribodem.refdem.rigid.richardson`), spheres placed;
2. the forces (the engine), summed on the bodies by :meth:`RigidBodies.sum_forces`:
   F = Σ f_s + M g, T = Σ (t_s + (Q e_s) × f_s);
3. :meth:`RigidBodies.final_integrate`: v_cm += dt/2 F/M, L += dt/2 T, ω from L.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tribodem.refdem._vector import cross
from tribodem.refdem.rigid import angmom_to_omega, normalize, quat_to_matrix, richardson
from tribodem.refdem.scene import Scene

__all__ = ["RigidBodies", "per_sphere"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


def per_sphere(scene: Scene, attribute: str) -> NDArray[Any]:
    """A template attribute, one value per template (``"atom_type"``, ``"a_sp"``) or per
    sphere (``"radii"``), for every primary sphere of every body in sphere order (n,)."""
    tpl = scene.templates
    parts = [
        np.broadcast_to(getattr(tpl[t], attribute), tpl[t].nspheres)
        for t in np.asarray(scene.body_template, dtype=np.int64)
    ]
    return np.concatenate(parts) if parts else np.zeros(0)


class RigidBodies:
    """State of a scene's clumps and of their primary spheres (space frame, SI units).

    Attributes
    ----------
    body : (n,) int
        Body of each primary sphere.
    disp : (n, 3) float
        Sphere offsets e_s in the body frame [m].
    mass : (nb,) float
        Body masses M [kg].
    moments : (nb, 3) float
        Principal moments I [kg m²].
    xcm, vcm, angmom, omega : (nb, 3) float
        Centre of mass [m], its velocity [m/s], angular momentum L [kg m²/s] and
        angular velocity ω [rad/s].
    quat, rot : (nb, 4), (nb, 3, 3) float
        Orientation q = (w, x, y, z) and its rotation matrix Q (body -> space).
    fcm, tcm : (nb, 3) float
        Force (gravity included) [N] and torque [N m] of the last force evaluation.
    rdisp, x, v : (n, 3) float
        Rotated offsets Q e_s [m], sphere centres [m] and velocities [m/s].
    """

    def __init__(self, scene: Scene) -> None:
        tpl = scene.templates
        bt = np.asarray(scene.body_template, dtype=np.int64)
        nsph = np.array([tpl[t].nspheres for t in bt], dtype=np.int64)
        self.body_type = bt
        self.body = np.repeat(np.arange(bt.size), nsph)
        self.disp = np.concatenate([tpl[t].offsets for t in bt]) if bt.size else np.zeros((0, 3))
        self.mass = np.array([tpl[t].mass for t in bt], dtype=float)
        self.moments = np.array([tpl[t].principal_moments for t in bt], dtype=float)
        self._minv = 1.0 / self.mass[:, None]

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
        self.place_spheres()

    # ------------------------------------------------------------------ spheres
    def place_spheres(self) -> None:
        """Sphere centres x_s = x_cm + Q e_s and velocities from the bodies' state."""
        rot_b = self.rot[self.body]
        self.rdisp = np.einsum("nij,nj->ni", rot_b, self.disp)
        self.x = self.xcm[self.body] + self.rdisp
        self.v = self.sphere_velocities()

    def sphere_velocities(self) -> Array:
        """Primary-sphere velocities v_cm + ω × (Q e_s) (n, 3) [m/s]."""
        return self.vcm[self.body] + cross(self.omega[self.body], self.rdisp)

    def max_sphere_speed(self) -> float:
        """Largest primary-sphere speed [m/s]."""
        v = self.sphere_velocities()
        return math.sqrt(float(np.einsum("ij,ij->i", v, v).max())) if v.size else 0.0

    def set_state(
        self, body: int, position: Array, velocity: Array, omega: Array | None = None
    ) -> None:
        """Reset one body's centre of mass [m], velocity [m/s] and ω [rad/s] (L = Q I Qᵀ ω)."""
        self.xcm[body] = position
        self.vcm[body] = velocity
        w = np.zeros(3) if omega is None else np.asarray(omega, dtype=float)
        r = self.rot[body]
        self.angmom[body] = r @ (self.moments[body] * (r.T @ w))
        self.omega = angmom_to_omega(self.angmom, self.rot, self.moments)
        self.place_spheres()

    # ------------------------------------------------------------------ Verlet
    def initial_integrate(self, dt: float) -> None:
        """Half kick, drift and Richardson rotation over ``dt`` [s]; spheres placed."""
        dtf = 0.5 * dt
        self.vcm += dtf * self.fcm * self._minv
        self.xcm += dt * self.vcm
        self.angmom += dtf * self.tcm
        self.omega = angmom_to_omega(self.angmom, self.rot, self.moments)
        self.quat, self.omega = richardson(self.quat, self.angmom, self.omega, self.moments, dt)
        self.rot = quat_to_matrix(self.quat)
        self.place_spheres()

    def final_integrate(self, dt: float) -> None:
        """Second half kick over ``dt`` [s] with the new forces; ω from L."""
        dtf = 0.5 * dt
        self.vcm += dtf * self.fcm * self._minv
        self.angmom += dtf * self.tcm
        self.omega = angmom_to_omega(self.angmom, self.rot, self.moments)

    def sum_forces(
        self, spheres: list[IntArray], forces: list[Array], torques: list[Array], gravity: Array
    ) -> None:
        """F = Σ f + M g and T = Σ (t + (Q e_s) × f) per body, from per-contact forces
        ``forces`` [N] and torques about the sphere centres ``torques`` [N m] acting on
        ``spheres`` (lists of arrays, concatenated in order); ``gravity`` (3,) [m/s²]."""
        nb = self.mass.size
        self.fcm = np.zeros((nb, 3))
        self.tcm = np.zeros((nb, 3))
        if spheres:
            s = np.concatenate(spheres)
            f = np.concatenate(forces)
            t = np.concatenate(torques) + cross(self.rdisp[s], f)
            bid = self.body[s]
            for k in range(3):
                self.fcm[:, k] = np.bincount(bid, f[:, k], minlength=nb)
                self.tcm[:, k] = np.bincount(bid, t[:, k], minlength=nb)
        self.fcm += self.mass[:, None] * gravity

    def kinetic_energy(self) -> tuple[float, float]:
        """Translational ½ Σ M v_cm² and rotational ½ Σ L·ω kinetic energy [J]."""
        trans = 0.5 * float(np.sum(self.mass * np.einsum("ij,ij->i", self.vcm, self.vcm)))
        rot = 0.5 * float(np.sum(np.einsum("ij,ij->i", self.angmom, self.omega)))
        return trans, rot
