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

import itertools
import math

import numpy as np

from tribodem.errors import EngineError
from tribodem.refdem.scene import ChargeModel, Material, Scene, WallMesh, body_template

__all__ = ["bodies_from_spheres", "insert_bodies", "scene_from_case", "scene_from_dump"]

MAX_TRIES = 20000
"""Random positions tried per body before insertion gives up [-]."""


def insert_bodies(
    spheres: list[np.ndarray],
    rotations: np.ndarray,
    radius: float,
    half_length: float,
    rng: np.random.Generator,
) -> np.ndarray:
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
            cand = np.column_stack(
                [half_length * (2.0 * rng.random(batch) - 1.0), r * np.cos(phi), r * np.sin(phi)]
            )
            found = None
            for c in cand:
                pts = c + local
                if np.any(np.hypot(pts[:, 1], pts[:, 2]) + rad > radius) or np.any(
                    np.abs(pts[:, 0]) + rad > half_length
                ):
                    continue
                if tree is not None:
                    hits = tree.query_ball_point(pts, rad + r_all)
                    if any(
                        np.any(np.linalg.norm(placed_x[h] - p, axis=1) < placed_r[h] + rp)
                        for h, p, rp in zip(hits, pts, rad, strict=True)
                        if h
                    ):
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
            raise EngineError(
                f"reference insertion: placed only {count} of {n} particles; "
                "lower particles.count or enlarge the drum"
            )
    return out


def _random_quaternions(n: int, rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def scene_from_case(
    res, seed: int | None = None, rotating: bool = False, charge: bool = True
) -> Scene:
    """The reference scene of a resolved case (``tribodem.case.resolve_case``).

    Parameters
    ----------
    res : tribodem.case.resolve.ResolvedCase
        The case with geometry.
    seed : int, optional
        Seed of the insertion (default: the case's seed).
    rotating : bool
        Start with the drum turning at the case's rpm (else at rest: the settling
        phase; :meth:`Simulation.set_wall_rotation` starts it). With ``drum.motion =
        "rotate"`` the mesh turns from its STL pose at that moment (as ``fix move/mesh``
        declared at the charge start), with ``"surface"`` it stays put.
    charge : bool
        Attach the charge model of the case.
    """
    c, drum = res.case, res.case.drum
    rng = np.random.default_rng(c.seed if seed is None else seed)
    tdrum = c.drum_type
    materials = {
        k.atom_type: Material(c.sim_modulus(k.kind.youngs_modulus), k.kind.poisson_ratio)
        for k in res.kinds
    }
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

    ch_rule = c.charge.area_share
    templates, body_tpl, shapes = [], [], []
    for i, k in enumerate(res.kinds):
        g = k.geometry
        templates.append(
            body_template(
                g.spheres[:, :3],
                g.spheres[:, 3],
                k.mass,
                np.zeros(3),
                k.inertia,
                k.atom_type,
                # area_share "equal": A_p / N for all; "exposed": one share per sphere, merged
                # by radius as the deck's a_sp_radius tables (the engines stay in parity)
                a_sp=g.a_sp if ch_rule == "equal" else g.a_sp_spheres(ch_rule),
                work_function=k.kind.work_function,
                name=k.kind.name,
            )
        )
        body_tpl += [i] * k.kind.count
        shapes += [np.column_stack([templates[-1].offsets, templates[-1].radii])] * k.kind.count
    bt = np.asarray(body_tpl, dtype=np.int64)
    quat = _random_quaternions(bt.size, rng)
    from tribodem.refdem.rigid import quat_to_matrix

    pos = insert_bodies(
        shapes, quat_to_matrix(quat), res.insert_radius, 0.5 * drum.length * 0.99, rng
    )

    # the deck's wall meshes: the whole drum, or (Case.separate_caps) the cylinder and the
    # end caps, each its own contact with a sphere (docs/model.md#corners-of-a-mesh)
    dm = res.drum_mesh
    parts = [dm.wall(), dm.caps()] if c.separate_caps else [dm.mesh]
    walls = [
        WallMesh(
            vertices=np.asarray(mesh.vertices, dtype=float),
            faces=np.asarray(mesh.faces, dtype=np.int64),
            atom_type=tdrum,
            work_function=drum.work_function,
            angular_velocity=drum.omega if rotating else 0.0,
            # drum.motion: "rotate" turns the triangles (fix move/mesh rotate), "surface"
            # keeps them static with the surface velocity of surface_ang_vel
            move_mesh=drum.motion == "rotate",
        )
        for mesh in parts
    ]
    model = None
    if charge:
        ch = c.charge
        youngs_real = {k.atom_type: k.kind.youngs_modulus for k in res.kinds}
        youngs_real[tdrum] = drum.youngs_modulus
        model = ChargeModel(
            k_s=ch.k_s,
            gap_wall=ch.gap_wall,
            gap_particle=ch.gap_particle,
            image_factor=ch.image_factor,
            gain_cap=ch.gain_cap,
            stiffness_correction=c.area_correction,
            youngs_real=youngs_real,
            rolling_renewal=ch.rolling_renewal,
            law=ch.law,
            fresh_travel=ch.fresh_travel,
            wall_travel=ch.wall_travel,
            # contact_radius "particle": each kind's D_v/2 (the deck's contact_radius)
            contact_radius=(
                None
                if ch.contact_radius == "sphere"
                else {k.atom_type: k.geometry.contact_radius(ch.contact_radius) for k in res.kinds}
            ),
        )
    from tribodem.constants import GRAVITY

    return Scene(
        templates=templates,
        body_template=bt,
        position=pos,
        quaternion=quat,
        materials=materials,
        restitution=restitution,
        friction=friction,
        timestep=res.timestep,
        walls=walls,
        gravity=(0.0, 0.0, -GRAVITY),
        charge=model,
    )


def bodies_from_spheres(
    offsets: np.ndarray, x: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pose and velocity of one rigid body from its primary spheres.

    ``offsets`` (n, 3) are the sphere centres in the principal frame, ``x`` and ``v``
    (n, 3) their positions [m] and velocities [m/s] in space. Returns the centre of
    mass, the quaternion of the principal frame (Kabsch 1976 fit of the rotation),
    v_cm and ω (least squares of v = v_cm + ω × (x - x_cm); for one sphere ω = 0, for
    two the component along their axis is left at zero).
    """
    from tribodem.refdem.rigid import quat_from_matrix

    n = offsets.shape[0]
    if n == 1:
        return x[0], np.array([1.0, 0.0, 0.0, 0.0]), v[0], np.zeros(3)
    cx, cd = x.mean(axis=0), offsets.mean(axis=0)
    h = (offsets - cd).T @ (x - cx)
    u, _, vt = np.linalg.svd(h)
    dfix = np.diag([1.0, 1.0, np.sign(np.linalg.det(vt.T @ u.T))])
    rot = vt.T @ dfix @ u.T
    xcm = cx - rot @ cd
    rel = x - xcm
    # v_k = v_cm + ω × rel_k = v_cm - [rel_k]_× ω
    a = np.zeros((3 * n, 6))
    for k in range(n):
        rx, ry, rz = rel[k]
        a[3 * k : 3 * k + 3, :3] = np.eye(3)
        a[3 * k : 3 * k + 3, 3:] = -np.array([[0.0, -rz, ry], [rz, 0.0, -rx], [-ry, rx, 0.0]])
    sol = np.linalg.lstsq(a, v.reshape(-1), rcond=None)[0]
    return xcm, quat_from_matrix(rot), sol[:3], sol[3:]


def scene_from_dump(res, frame, charge: bool = True) -> Scene:
    """The scene of a resolved case with the bed of a LIGGGHTS dump frame.

    ``frame`` is a :class:`tribodem.analysis.dump.DumpFrame` with ``id mol type x y z
    vx vy vz``; atom ids are consecutive within a body in template order (run-directory
    contract). Tangential contact histories are not in a dump: they restart at zero.
    The drum turns at the case's rpm (the frame is the charge start).
    """
    base = scene_from_case(res, rotating=True, charge=charge)
    ids, mol, typ = frame.ints("id"), frame.ints("mol"), frame.ints("type")
    xyz = np.column_stack([frame["x"], frame["y"], frame["z"]])
    vel = np.column_stack([frame["vx"], frame["vy"], frame["vz"]])
    order = np.lexsort((ids, mol))
    by_type = {t.atom_type: k for k, t in enumerate(base.templates)}
    bodies = np.unique(mol[order], return_index=True)[1]
    bt, pos, quat, v_cm, omega = [], [], [], [], []
    bounds = [*list(bodies), order.size]
    for b0, b1 in itertools.pairwise(bounds):
        sel = order[b0:b1]
        k = by_type[int(typ[sel[0]])]
        tpl = base.templates[k]
        if tpl.nspheres != sel.size:
            raise EngineError(
                f"dump {frame.source}: body mol {int(mol[sel[0]])} has {sel.size} "
                f"spheres, its template {tpl.name!r} has {tpl.nspheres}"
            )
        xc, q, vc, w = bodies_from_spheres(tpl.offsets, xyz[sel], vel[sel])
        bt.append(k)
        pos.append(xc)
        quat.append(q)
        v_cm.append(vc)
        omega.append(w)
    base.body_template = np.asarray(bt, dtype=np.int64)
    base.position, base.quaternion = np.array(pos), np.array(quat)
    base.velocity, base.omega = np.array(v_cm), np.array(omega)
    return base
