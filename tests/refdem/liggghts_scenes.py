"""Deterministic small scenes run in both engines (LIGGGHTS decks as plain strings, SI).

Bodies are inserted by ``insert/pack`` into tiny boxes with ``orientation constant``,
so their start differs from the nominal one by < 1e-3 r; the reference engine starts
from LIGGGHTS' own first dump (step 1, after insertion), read at full precision
(:func:`run_both`). The parity tests (test_*vs_liggghts.py) share the scenes, bodies and
walls below and the ``driver`` fixture of conftest.py (:func:`liggghts_driver`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from tribodem.mesh.io import write_ascii_stl
from tribodem.refdem import BodyTemplate, ChargeModel, Material, Scene, Simulation, WallMesh

HEADER = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
hard_particles yes
"""

COLUMNS = "id mol type x y z vx vy vz radius f_tribo[1] f_tribo[2] f_tribo[3]"


def num(x: float) -> str:
    return repr(float(x))


@dataclass(frozen=True)
class Body:
    """A body of the scene: template frame = principal frame (diagonal inertia)."""

    centre: tuple[float, float, float]
    velocity: tuple[float, float, float]
    quat: tuple[float, float, float, float]  # (w, x, y, z) template -> space
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)  # angular velocity [rad/s]


@dataclass(frozen=True)
class Setup:
    spheres: np.ndarray  # (n, 4) x y z r about the COM [m]
    mass: float  # [kg]
    moments: tuple[float, float, float]  # diagonal inertia [kg m²]
    bodies: tuple[Body, ...]
    youngs: tuple[float, float]  # particle, wall [Pa]
    restitution: float
    friction: float
    timestep: float
    steps: int
    dump_every: int
    gravity: bool
    wall_triangles: np.ndarray | None  # (m, 3, 3) [m]
    k_s: float = 0.005
    a_sp: float = 6.3e-8
    work_functions: tuple[float, float] = (4.52, 4.70)
    q_first: float = 0.0  # initial charge of each sphere of body 1 [C]
    rolling_renewal: float = 0.0  # fix tribocharge rolling_renewal F (0: keyword omitted)
    # static wall with a surface angular velocity (LIGGGHTS surface_ang_vel): origin [m],
    # axis [-], omega [rad/s]; None: the wall has no surface velocity
    wall_spin: tuple[tuple[float, float, float], tuple[float, float, float], float] | None = None
    # the wall mesh itself turns (LIGGGHTS fix move/mesh rotate from step 0, so that the
    # reference starts from step 1 with the mesh turned by omega dt): origin [m], axis
    # [-], omega [rad/s]; None: it stays put
    wall_rotation: tuple[tuple[float, float, float], tuple[float, float, float], float] | None = (
        None
    )
    # fix tribocharge stiffness_correction MODE youngs_real E_particle E_wall [Pa]
    stiffness: str = "none"
    youngs_real: tuple[float, float] | None = None
    # fix tribocharge law (collision: keyword omitted) and fresh_travel (path: omitted)
    law: str = "collision"
    fresh_travel: str = "path"
    # fix tribocharge wall_travel (sphere: omitted; either: with mesh_rotation for a turning
    # mesh, from wall_rotation)
    wall_travel: str = "sphere"


def clump3(r: float) -> tuple[np.ndarray, float, tuple[float, float, float]]:
    """A 3-sphere clump of largest radius ``r`` [m] (density 1500 kg/m³, spheres' volume):
    spheres (x y z r about the COM), mass [kg] and diagonal inertia [kg m²]."""
    spheres = np.array(
        [
            [-0.9 * r, 0.0, 0.0, r],
            [0.6 * r, 0.5 * r, 0.0, 0.8 * r],
            [0.3 * r, -0.5 * r, 0.4 * r, 0.7 * r],
        ]
    )
    mass = 1500.0 * 4.0 / 3.0 * np.pi * float(np.sum(spheres[:, 3] ** 3))
    return spheres, mass, (0.9 * mass * r * r, 1.3 * mass * r * r, 1.6 * mass * r * r)


def on_a_wall(
    body: tuple[np.ndarray, float, tuple[float, float, float]],
    start: Body,
    wall: np.ndarray,
    steps: int,
    **changes,
) -> Setup:
    """One ``body`` (spheres, mass, moments) starting as ``start`` above the triangles
    ``wall`` [m] under gravity, run ``steps`` steps of 1e-7 s with the wall-contact
    tests' values (E 1e7/1e8 Pa, e = 0.3, μ = 0.5, k_s = 0.002, rolling renewal F = 0.5,
    a dump every 5000 steps); ``changes`` replace fields of the :class:`Setup`."""
    spheres, mass, moments = body
    setup = Setup(
        spheres=spheres,
        mass=mass,
        moments=moments,
        bodies=(start,),
        youngs=(1e7, 1e8),
        restitution=0.3,
        friction=0.5,
        timestep=1e-7,
        steps=steps,
        dump_every=5000,
        gravity=True,
        wall_triangles=wall,
        k_s=0.002,
        rolling_renewal=0.5,
    )
    return replace(setup, **changes)


def plate(half: float) -> np.ndarray:
    """(2, 3, 3) triangles of the square z = 0, |x|, |y| <= ``half`` [m], normal +z."""
    return np.array(
        [
            [[-half, -half, 0.0], [half, -half, 0.0], [half, half, 0.0]],
            [[-half, -half, 0.0], [half, half, 0.0], [-half, half, 0.0]],
        ]
    )


def oblique_clump_pair(r: float = 1e-4, **changes) -> Setup:
    """Two 3-sphere clumps (largest radius ``r``) colliding off-centre and spinning up by
    friction, body 1 charged; ``changes`` replace fields of the :class:`Setup`."""
    spheres, mass, moments = clump3(r)
    setup = Setup(
        spheres=spheres,
        mass=mass,
        moments=moments,
        bodies=(
            Body((-2.4 * r, 0.0, 0.0), (0.5, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)),
            Body((2.4 * r, 0.5 * r, 0.3 * r), (-0.5, 0.05, 0.0), (0.8, 0.2, -0.3, 0.4)),
        ),
        youngs=(1e7, 1e7),
        restitution=0.7,
        friction=0.5,
        timestep=5e-8,
        steps=8000,
        dump_every=1000,
        gravity=False,
        wall_triangles=None,
        q_first=1e-13,
    )
    return replace(setup, **changes)


def v_groove(half: float, width: float, tilt_deg: float) -> np.ndarray:
    """(4, 3, 3) triangles of a V-groove along x: two faces of half-width ``width``
    [m], tilted ``tilt_deg`` up from the bottom line, spanning x in [-half, half]."""
    lift = width * np.tan(np.radians(tilt_deg))
    a, b = (-half, -width, lift), (half, -width, lift)
    c, d = (half, 0.0, 0.0), (-half, 0.0, 0.0)
    e, f = (half, width, lift), (-half, width, lift)
    return np.array([[a, b, c], [a, c, d], [d, c, e], [d, e, f]])


def polygon_drum(radius: float, half_length: float, sides: int) -> np.ndarray:
    """Open prism of ``sides`` facets about x, one facet flat at the bottom (its middle at
    angle -90° about x), inward normals [m]."""
    tris = []
    for k in range(sides):
        a0 = -0.5 * math.pi + (k - 0.5) * 2.0 * math.pi / sides
        a1 = a0 + 2.0 * math.pi / sides
        p0 = (radius * math.cos(a0), radius * math.sin(a0))
        p1 = (radius * math.cos(a1), radius * math.sin(a1))
        a, b = (-half_length, *p0), (half_length, *p0)
        c, d = (half_length, *p1), (-half_length, *p1)
        tris += [[a, c, b], [a, d, c]]
    return np.array(tris)


def dumbbell(r: float) -> tuple[np.ndarray, float, tuple[float, float, float]]:
    """Two spheres of radius ``r`` on the x axis, 1.8 r apart (axle along x): spheres, mass
    and principal moments (axle smallest; the two others split by 2 % to fix the frame)."""
    spheres = np.array([[-0.9 * r, 0.0, 0.0, r], [0.9 * r, 0.0, 0.0, r]])
    m1 = 1500.0 * 4.0 / 3.0 * math.pi * r**3
    i_axis = 2 * 0.4 * m1 * r * r
    i_perp = i_axis + 2 * m1 * (0.9 * r) ** 2
    return spheres, 2 * m1, (i_axis, i_perp, 1.02 * i_perp)


def carried_dumbbell(
    motion: str, renewal: float, r: float = 1e-4, sides: int = 12, omega: float = 150.0
) -> Setup:
    """A dumbbell in the middle of the bottom facet of a ``sides``-gon drum of
    circumradius 12 r turning at ``omega`` [rad/s] about x (``motion`` "rotate": the mesh
    turns; "surface": it stays put with that surface velocity), moving and spinning with
    the wall (v = Ω × r, ω = Ω), no gravity: the centrifugal force presses it on. It
    starts 1 nm off the facet, so that its contact (and tangential history) begins after
    the reference has taken over from LIGGGHTS' step-1 dump; it lands at ~1e-4 m/s."""
    rd = 12 * r
    spheres, mass, moments = dumbbell(r)
    youngs = (1e7, 1e8)
    floor = rd * math.cos(math.pi / sides)  # distance of a facet from the axis [m]
    z = -(floor - r - 1e-9)
    wall = ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), omega)
    return Setup(
        spheres=spheres,
        mass=mass,
        moments=moments,
        bodies=(
            Body(
                (0.0, 0.0, z),
                (0.0, -omega * z, 0.0),
                (1.0, 0.0, 0.0, 0.0),
                omega=(omega, 0.0, 0.0),
            ),
        ),
        youngs=youngs,
        restitution=0.3,
        friction=0.5,
        timestep=5e-7,
        steps=20000,
        dump_every=4000,
        gravity=False,
        wall_triangles=polygon_drum(rd, 6 * r, sides),
        k_s=0.002,
        rolling_renewal=renewal,
        wall_rotation=wall if motion == "rotate" else None,
        wall_spin=wall if motion == "surface" else None,
    )


def _stl(path: Path, tris: np.ndarray) -> None:
    write_ascii_stl(np.asarray(tris), path, name="walls")


def write_deck(setup: Setup, workdir: Path) -> Path:
    """The LIGGGHTS deck of ``setup`` in ``workdir`` (dumps in ``workdir/post``)."""
    s = setup
    (workdir / "post").mkdir(exist_ok=True)
    (workdir / "spheres.txt").write_text(
        "\n".join(" ".join(num(v) for v in row) for row in s.spheres) + "\n"
    )
    r = float(s.spheres[:, 3].max())
    box = 40 * r
    e, f = num(s.restitution), num(s.friction)
    lines = [
        HEADER,
        f"region domain block {-box} {box} {-box} {box} {-box} {box} units box",
        "create_box 2 domain",
        f"neighbor {num(0.3 * r)} bin",
        "neigh_modify delay 0",
        f"fix m1 all property/global youngsModulus peratomtype {num(s.youngs[0])} "
        f"{num(s.youngs[1])}",
        "fix m2 all property/global poissonsRatio peratomtype 0.3 0.3",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 2 {e} {e} {e} {e}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 2 {f} {f} {f} {f}",
        "pair_style gran model hertz tangential history",
        "pair_coeff * *",
        f"timestep {num(s.timestep)}",
    ]
    mesh_ids = []
    if s.wall_triangles is not None:
        _stl(workdir / "walls.stl", s.wall_triangles)
        spin = ""
        if s.wall_spin is not None:
            (ox, oy, oz), (ax, ay, az), w = s.wall_spin
            spin = (
                f" surface_ang_vel origin {num(ox)} {num(oy)} {num(oz)} axis {num(ax)} "
                f"{num(ay)} {num(az)} omega {num(w)}"
            )
        lines += [
            f"fix walls all mesh/surface file walls.stl type 2{spin}",
            "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes walls",
        ]
        mesh_ids = ["walls"]
    if s.gravity:
        lines.append("fix gravi all gravity 9.81 vector 0 0 -1")
    ixx, iyy, izz = s.moments
    lines.append(
        f"fix pts all particletemplate/multisphere 15485863 atom_type 1 density constant "
        f"1500 nspheres {len(s.spheres)} ntry 1000000 spheres file spheres.txt scale 1.0 "
        f"type 1 mass {num(s.mass)} inertia_tensor {num(ixx)} 0 0 {num(iyy)} 0 "
        f"{num(izz)} use_density"
    )
    lines.append("fix pdd all particledistribution/discrete 32452843 1 pts 1.0")
    eps = 1e-4 * r
    seeds = [49979687, 67867967, 86028121, 104395301]
    for k, b in enumerate(s.bodies):
        quat = np.asarray(b.quat, dtype=float) / np.linalg.norm(b.quat)
        lo = " ".join(f"{num(c - eps)} {num(c + eps)}" for c in b.centre)
        spin = f" omega constant {' '.join(num(w) for w in b.omega)}" if any(b.omega) else ""
        lines.append(f"region r{k} block {lo} units box volume_limit 1e-30")
        lines.append(
            f"fix ins{k} all insert/pack seed {seeds[k]} distributiontemplate pdd "
            f"insert_every once overlapcheck no vel constant "
            f"{' '.join(num(v) for v in b.velocity)}{spin} orientation constant "
            f"{' '.join(num(q) for q in quat)} region r{k} particles_in_region 1"
        )
    lines.append("fix ms all multisphere")
    meshes = (
        f" n_meshes 1 meshes walls wall_work_function {num(s.work_functions[1])}"
        if mesh_ids
        else ""
    )
    if mesh_ids and s.wall_spin is not None:  # fix tribocharge: the same spin as the mesh's
        _, (ax, ay, az), w = s.wall_spin
        meshes += f" mesh_spin walls {num(w)} {num(ax)} {num(ay)} {num(az)}"
    if s.wall_rotation is not None:
        (ox, oy, oz), (ax, ay, az), w = s.wall_rotation
        lines.append(
            f"fix turn all move/mesh mesh walls rotate origin {num(ox)} {num(oy)} {num(oz)} "
            f"axis {num(ax)} {num(ay)} {num(az)} period {num(2.0 * np.pi / w)}"
        )
    lines.append("run 1")
    init = ""
    if s.q_first:
        lines.append(f"variable qinit atom (id<={len(s.spheres)})*{num(s.q_first)}")
        init = " initial_charge v_qinit"
    renew = f" rolling_renewal {num(s.rolling_renewal)}" if s.rolling_renewal else ""
    if s.stiffness != "none":
        assert s.youngs_real is not None
        renew += (
            f" stiffness_correction {s.stiffness} youngs_real {num(s.youngs_real[0])} "
            f"{num(s.youngs_real[1])}"
        )
    if s.law != "collision":
        renew += f" law {s.law}"
    if s.fresh_travel != "path":
        renew += f" fresh_travel {s.fresh_travel}"
    if s.wall_travel != "sphere":
        renew += f" wall_travel {s.wall_travel}"
        if s.wall_rotation is not None:
            _, (ax, ay, az), w = s.wall_rotation
            renew += f" mesh_rotation walls {num(w)} {num(ax)} {num(ay)} {num(az)}"
    lines.append(
        f"fix tribo all tribocharge k_s {num(s.k_s)} work_function "
        f"{num(s.work_functions[0])} {num(s.work_functions[1])} a_sp {num(s.a_sp)} "
        f"{num(s.a_sp)} gap_particle 260e-9{meshes}{init}{renew}"
    )
    lines.append(f"dump d all custom {s.dump_every} post/dump.*.txt {COLUMNS}")
    lines.append('dump_modify d first yes sort id format "%d %d %d' + " %.17g" * 10 + '"')
    # with renewal the whole global vector: [1..6], mesh charges, wall and pair renewals
    nglobal = 8 + len(mesh_ids) if s.rolling_renewal else 4
    cols = " ".join(f"f_tribo[{k}]" for k in range(1, nglobal + 1))
    lines.append(f"thermo_style custom step atoms {cols}")
    lines.append("thermo_modify format float %.17g")
    lines.append(f"thermo {s.dump_every}")
    lines.append(f"run {s.steps}")
    deck = workdir / "in.scene"
    deck.write_text("\n".join(lines) + "\n")
    return deck


def read_dumps(post: Path) -> dict[int, np.ndarray]:
    """step -> (natoms, 13) array of the dump columns, sorted by id."""
    from tribodem.analysis.dump import iter_dump_frames

    out = {}
    for frame in iter_dump_frames(sorted(post.glob("dump.*.txt"))):
        cols = [frame[c] for c in COLUMNS.split()]
        arr = np.column_stack(cols)
        out[frame.step] = arr[np.argsort(arr[:, 0])]
    return out


def reference_scene(setup: Setup, first: np.ndarray) -> Scene:
    """The reference scene starting from LIGGGHTS' dump ``first`` (step 1)."""
    s = setup
    n = len(s.spheres)
    offs = s.spheres[:, :3]
    tpl = BodyTemplate(
        offsets=offs.copy(),
        radii=s.spheres[:, 3].copy(),
        mass=s.mass,
        principal_moments=np.asarray(s.moments, dtype=float),
        atom_type=1,
        a_sp=s.a_sp,
        work_function=s.work_functions[0],
    )
    from tribodem.refdem.rigid import quat_to_matrix

    pos, vel, quat = [], [], []
    mols = np.unique(first[:, 1])
    for k, b in enumerate(s.bodies):
        rows = first[first[:, 1] == mols[k]]
        q = np.asarray(b.quat, dtype=float)
        q = q / np.linalg.norm(q)
        rot = quat_to_matrix(q[None, :])[0]
        pos.append(np.mean(rows[:, 3:6] - offs @ rot.T, axis=0))
        vel.append(rows[:, 6:9].mean(axis=0))
        quat.append(q)
    walls = []
    if s.wall_triangles is not None:
        verts, faces = _merge(s.wall_triangles)
        spin = {}
        if s.wall_spin is not None:
            origin, axis, w = s.wall_spin
            spin = {"angular_velocity": w, "axis": axis, "origin": origin, "move_mesh": False}
        if s.wall_rotation is not None:
            origin, axis, w = s.wall_rotation
            spin = {"angular_velocity": w, "axis": axis, "origin": origin, "move_mesh": True}
            verts = _rotated(verts, origin, axis, w * s.timestep)  # the pose at step 1
        walls.append(
            WallMesh(
                vertices=verts,
                faces=faces,
                atom_type=2,
                work_function=s.work_functions[1],
                **spin,
            )
        )
    return Scene(
        templates=[tpl],
        body_template=np.zeros(len(s.bodies), dtype=np.int64),
        position=np.array(pos),
        quaternion=np.array(quat),
        velocity=np.array(vel),
        omega=np.array([b.omega for b in s.bodies], dtype=float),
        materials={1: Material(s.youngs[0], 0.3), 2: Material(s.youngs[1], 0.3)},
        restitution={(1, 1): s.restitution, (1, 2): s.restitution, (2, 2): s.restitution},
        friction={(1, 1): s.friction, (1, 2): s.friction, (2, 2): s.friction},
        timestep=s.timestep,
        walls=walls,
        gravity=(0.0, 0.0, -9.81) if s.gravity else (0.0, 0.0, 0.0),
        charge=ChargeModel(
            k_s=s.k_s,
            gap_particle=260e-9,
            rolling_renewal=s.rolling_renewal,
            stiffness_correction=s.stiffness,  # type: ignore[arg-type]
            youngs_real=None if s.youngs_real is None else dict(enumerate(s.youngs_real, 1)),
            law=s.law,  # type: ignore[arg-type]
            fresh_travel=s.fresh_travel,  # type: ignore[arg-type]
            wall_travel=s.wall_travel,  # type: ignore[arg-type]
        ),
        charge_initial=np.r_[np.full(n, s.q_first), np.zeros(n * (len(s.bodies) - 1))],
    )


def _rotated(verts: np.ndarray, origin, axis, angle: float) -> np.ndarray:
    """``verts`` (n, 3) turned by ``angle`` [rad] about ``axis`` through ``origin``."""
    from tribodem.refdem.wallset import axis_rotation

    k = np.asarray(axis, dtype=float)
    o = np.asarray(origin, dtype=float)
    return (verts - o) @ axis_rotation(k / np.linalg.norm(k), angle).T + o


def _merge(tris: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pts = tris.reshape(-1, 3)
    uniq, inv = np.unique(np.round(pts, 15), axis=0, return_inverse=True)
    return uniq, inv.reshape(-1, 3).astype(np.int64)


# ---------------------------------------------------------------- running both engines


def liggghts_driver():
    """The ``liggghts-tribo`` driver, or skip the test where it is not built."""
    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        return find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")


@dataclass(frozen=True)
class Snapshot:
    """The reference engine at one of LIGGGHTS' dump steps."""

    x: np.ndarray  # (n, 3) sphere centres [m]
    v: np.ndarray  # (n, 3) sphere velocities [m/s]
    q: np.ndarray  # (n,) charges [C]
    n_wall: np.ndarray  # (n,) wall collisions
    n_pair: np.ndarray  # (n,) pair collisions
    gv: list[float]  # the global vector f_tribo[1..]


@dataclass(frozen=True)
class Both:
    """A scene run by LIGGGHTS and followed by the reference from LIGGGHTS' first dump."""

    dumps: dict[int, np.ndarray]  # step -> LIGGGHTS dump (read_dumps)
    ref: dict[int, Snapshot]  # the later dump steps -> the reference there
    sim: Simulation  # the reference at the last dump step


def run_both(setup: Setup, workdir: Path, driver, skin: float | None = None) -> Both:
    """Run ``setup`` in LIGGGHTS (deck, log and dumps in ``workdir``), then the reference
    from its first dump (skin 0.3 of the largest radius unless given), stopping at every
    later dump step."""
    from tribodem.engine import run_deck

    deck = write_deck(setup, workdir)
    run_deck(deck, workdir=workdir, driver=driver)
    dumps = read_dumps(workdir / "post")
    steps = sorted(dumps)
    if skin is None:
        skin = 0.3 * float(setup.spheres[:, 3].max())
    sim = Simulation(reference_scene(setup, dumps[steps[0]]), skin=skin)
    ref = {}
    for s in steps[1:]:
        sim.step(s - steps[0] - sim.step_count)
        tr = sim.tracker
        assert tr is not None
        ref[s] = Snapshot(
            sim.x.copy(),
            sim.sphere_velocities(),
            sim.charges(),
            tr.n_wall.copy(),
            tr.n_pair.copy(),
            tr.global_vector(),
        )
    return Both(dumps, ref, sim)
