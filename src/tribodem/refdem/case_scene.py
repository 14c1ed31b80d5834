"""Build a reference-DEM :class:`~tribodem.refdem.scene.Scene` from a tribodem case.

The same numbers the LIGGGHTS deck receives (``tribodem.deck.render.deck_context``):
atom type k for particle kind k and the drum as the last type; simulated Young's
moduli E × ``run.stiffness_scale``; restitution and friction of two kinds the mean of
the two, of a kind and the drum the drum's value; the polyhedron's mass and inertia
with the primary spheres of the sphere tree; the drum STL of the case. The bed is
inserted by random sequential addition in the deck's insertion cylinder, checking
the primary spheres for overlap (LIGGGHTS' ``insert/pack ... all_in yes overlapcheck
yes`` does the same with its own random numbers, so the two engines start from
different but statistically equivalent beds).
"""

from __future__ import annotations

import math

import numpy as np

from tribodem.errors import EngineError
from tribodem.refdem.scene import ChargeModel, Material, Scene, WallMesh, body_template

__all__ = ["insert_bodies", "scene_from_case"]

MAX_TRIES = 20000
"""Random positions tried per body before insertion gives up [-]."""


def insert_bodies(spheres: list[np.ndarray], rotations: np.ndarray, radius: float,
                  half_length: float, rng: np.random.Generator) -> np.ndarray:
    """Centres (n, 3) [m] for n bodies whose primary spheres do not overlap.

    ``spheres[k]`` (m_k, 4) holds body k's sphere centres about its centre of mass and
    radii [m], ``rotations`` (n, 3, 3) its orientation. Every sphere must lie inside
    the cylinder about x of ``radius`` and half length ``half_length`` [m]. Bodies are
    placed one by one at uniform random positions, largest first, checking the
    primary spheres themselves (as ``insert/pack ... overlapcheck yes all_in yes``).

    Raises
    ------
    EngineError
        If a body finds no free place in :data:`MAX_TRIES` attempts.
    """
    from scipy.spatial import cKDTree

    n = len(spheres)
    size = np.array([float(np.max(np.linalg.norm(s[:, :3], axis=1) + s[:, 3])) for s in spheres])
    order = np.argsort(-size)
    r_all = max(float(s[:, 3].max()) for s in spheres)
    placed_x, placed_r = np.zeros((0, 3)), np.zeros(0)
    tree = None
    out = np.zeros((n, 3))
    batch = 64
    for count, k in enumerate(order):
        local = spheres[k][:, :3] @ rotations[k].T
        rad = spheres[k][:, 3]
        for _attempt in range(MAX_TRIES // batch):
            r = radius * np.sqrt(rng.random(batch))
            phi = 2.0 * math.pi * rng.random(batch)
            cand = np.column_stack([half_length * (2.0 * rng.random(batch) - 1.0),
                                    r * np.cos(phi), r * np.sin(phi)])
            found = None
            for c in cand:
                pts = c + local
                if (np.any(np.hypot(pts[:, 1], pts[:, 2]) + rad > radius)
                        or np.any(np.abs(pts[:, 0]) + rad > half_length)):
                    continue
                if tree is not None:
                    hits = tree.query_ball_point(pts, rad + r_all)
                    if any(np.any(np.linalg.norm(placed_x[h] - p, axis=1) < placed_r[h] + rp)
                           for h, p, rp in zip(hits, pts, rad, strict=True) if h):
                        continue
                found = pts
                out[k] = c
                break
            if found is not None:
                placed_x = np.vstack([placed_x, found])
                placed_r = np.concatenate([placed_r, rad])
                tree = cKDTree(placed_x)
                break
        else:
            raise EngineError(f"reference insertion: placed only {count} of {n} particles; "
                              "lower particles.count or enlarge the drum")
    return out


def _random_quaternions(n: int, rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def scene_from_case(res, seed: int | None = None, rotating: bool = False,
                    charge: bool = True) -> Scene:
    """The reference scene of a resolved case (``tribodem.case.resolve_case``).

    Parameters
    ----------
    res : tribodem.case.resolve.ResolvedCase
        The case with geometry.
    seed : int, optional
        Seed of the insertion (default: the case's seed).
    rotating : bool
        Start with the drum turning at the case's rpm (else at rest: the settling
        phase; :meth:`Simulation.set_wall_rotation` starts it).
    charge : bool
        Attach the charge model of the case.
    """
    c, drum = res.case, res.case.drum
    rng = np.random.default_rng(c.seed if seed is None else seed)
    tdrum = c.drum_type
    materials = {k.atom_type: Material(c.sim_modulus(k.kind.youngs_modulus), k.kind.poisson_ratio)
                 for k in res.kinds}
    materials[tdrum] = Material(c.sim_modulus(drum.youngs_modulus), drum.poisson_ratio)
    restitution, friction = {}, {}
    for a in res.kinds:
        for b in res.kinds:
            key = (a.atom_type, b.atom_type)
            restitution[key] = 0.5 * (a.kind.restitution + b.kind.restitution)
            friction[key] = 0.5 * (a.kind.friction + b.kind.friction)
        restitution[(a.atom_type, tdrum)] = drum.restitution
        friction[(a.atom_type, tdrum)] = drum.friction
    restitution[(tdrum, tdrum)] = drum.restitution
    friction[(tdrum, tdrum)] = drum.friction

    templates, body_tpl, shapes = [], [], []
    for i, k in enumerate(res.kinds):
        g = k.geometry
        templates.append(body_template(g.spheres[:, :3], g.spheres[:, 3], k.mass, np.zeros(3),
                                       k.inertia, k.atom_type, a_sp=g.a_sp,
                                       work_function=k.kind.work_function, name=k.kind.name))
        body_tpl += [i] * k.kind.count
        shapes += [np.column_stack([templates[-1].offsets, templates[-1].radii])] * k.kind.count
    bt = np.asarray(body_tpl, dtype=np.int64)
    quat = _random_quaternions(bt.size, rng)
    from tribodem.refdem.rigid import quat_to_matrix

    pos = insert_bodies(shapes, quat_to_matrix(quat), res.insert_radius,
                        0.5 * drum.length * 0.99, rng)

    mesh = res.drum_mesh.mesh
    wall = WallMesh(vertices=np.asarray(mesh.vertices, dtype=float),
                    faces=np.asarray(mesh.faces, dtype=np.int64), atom_type=tdrum,
                    work_function=drum.work_function,
                    angular_velocity=drum.omega if rotating else 0.0, move_mesh=False)
    model = None
    if charge:
        ch = c.charge
        youngs_real = {k.atom_type: k.kind.youngs_modulus for k in res.kinds}
        youngs_real[tdrum] = drum.youngs_modulus
        model = ChargeModel(k_s=ch.k_s, gap_wall=ch.gap_wall, gap_particle=ch.gap_particle,
                            image_factor=ch.image_factor, gain_cap=ch.gain_cap,
                            stiffness_correction=c.area_correction,
                            youngs_real=youngs_real)
    from tribodem.constants import GRAVITY

    return Scene(templates=templates, body_template=bt, position=pos, quaternion=quat,
                 materials=materials, restitution=restitution, friction=friction,
                 timestep=res.timestep, walls=[wall], gravity=(0.0, 0.0, -GRAVITY), charge=model)
