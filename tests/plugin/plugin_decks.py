"""Small LIGGGHTS decks for the plugin tests (SI units), written as plain strings.

Every deck uses the conventions of docs/fix_tribocharge.md: ``newton off``,
``atom_modify map array``, fix ID ``tribo`` after every ``fix wall/gran``.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import pytest

from tribodem.engine import run_deck
from tribodem.errors import EngineError
from tribodem.mesh.io import write_ascii_stl
from tribodem.tribo_columns import RENEWAL_FIELDS, f_tribo, global_column, global_size

HEADER = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
"""


DUMP = (
    "dump d all custom {every} post/dump.*.txt id mol type x y z radius "
    "f_tribo[1] f_tribo[2] f_tribo[3]\n"
    'dump_modify d first yes format "%d %d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g"\n'
)
"""Per-atom dump with full precision (charge in column f_tribo[1])."""


RENEWALS = " ".join(global_column(n) for n in RENEWAL_FIELDS)
"""Thermo keywords of the wall and pair renewal counts (f_tribo[7], f_tribo[8], for any
number of meshes)."""


def global_columns(nmesh: int) -> str:
    """Thermo keywords of the whole global vector of a fix with ``nmesh`` meshes."""
    return " ".join(f_tribo(k) for k in range(1, global_size(nmesh) + 1))


def num(x: float) -> str:
    """Round-tripping number text."""
    return repr(float(x))


def block(
    name: str, lo: tuple[float, float, float], hi: tuple[float, float, float], extra: str = ""
) -> str:
    """``region NAME block ... units box`` line [m]."""
    bounds = " ".join(f"{num(a)} {num(b)}" for a, b in zip(lo, hi, strict=True))
    return f"region {name} block {bounds} units box{extra}\n"


def mesh_spin(mesh_id: str, mesh_extra: str) -> str:
    """The fix tribocharge keyword ``mesh_spin ID W ax ay az`` that repeats the
    ``surface_ang_vel origin o axis a omega W`` of a mesh line's extra words (W: a number
    or ``v_NAME``), or "" without one (docs/fix_tribocharge.md#drum-motion-drum-motion)."""
    words = mesh_extra.split()
    if "surface_ang_vel" not in words:
        return ""
    k = words.index("surface_ang_vel")
    assert words[k + 1] == "origin" and words[k + 5] == "axis" and words[k + 9] == "omega"
    axis, omega = words[k + 6 : k + 9], words[k + 10]
    return f"mesh_spin {mesh_id} {omega} {' '.join(axis)} "


def materials(youngs: tuple[float, float], restitution: float, friction: float) -> str:
    """property/global tables for type 1 (particles) and 2 (walls)."""
    e, f = num(restitution), num(friction)
    return (
        f"fix m1 all property/global youngsModulus peratomtype {num(youngs[0])} {num(youngs[1])}\n"
        "fix m2 all property/global poissonsRatio peratomtype 0.3 0.3\n"
        f"fix m3 all property/global coefficientRestitution peratomtypepair 2 {e} {e} {e} {e}\n"
        f"fix m4 all property/global coefficientFriction peratomtypepair 2 {f} {f} {f} {f}\n"
    )


def write_stl(path: Path, triangles: list[tuple[tuple[float, float, float], ...]]) -> None:
    """ASCII STL (LIGGGHTS reads only ASCII; :func:`tribodem.mesh.io.write_ascii_stl`)."""
    write_ascii_stl(triangles, path, name="walls")


def square_x(x: float, half: float) -> list[tuple[tuple[float, float, float], ...]]:
    """Two triangles of the square plane at ``x``, |y|, |z| <= half [m]."""
    a, b, c, d = (x, -half, -half), (x, half, -half), (x, half, half), (x, -half, half)
    return [(a, b, c), (a, c, d)]


def box_triangles(lo: tuple[float, float, float], hi: tuple[float, float, float]):
    """12 triangles of an axis-aligned box [m]."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [
        (x0, y0, z0),
        (x1, y0, z0),
        (x1, y1, z0),
        (x0, y1, z0),
        (x0, y0, z1),
        (x1, y0, z1),
        (x1, y1, z1),
        (x0, y1, z1),
    ]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 4, 7, 3)]
    tris = []
    for a, b, c, d in quads:
        tris += [(v[a], v[b], v[c]), (v[a], v[c], v[d])]
    return tris


def write_spheres(path: Path, spheres: list[tuple[float, float, float, float]]) -> None:
    """Multisphere template file: one ``x y z r`` line per sphere [m], about the COM."""
    path.write_text(
        "\n".join(" ".join(num(v) for v in s) for s in spheres) + "\n", encoding="ascii"
    )


def template_fix(
    name: str, spheres_file: str, nspheres: int, mass: float, inertia, seed: int
) -> str:
    """particletemplate/multisphere with explicit mass and inertia (use_density)."""
    ixx, iyy, izz = inertia
    return (
        f"fix {name} all particletemplate/multisphere {seed} atom_type 1 density constant 1500 "
        f"nspheres {nspheres} ntry 1000000 spheres file {spheres_file} scale 1.0 type 1 "
        f"mass {num(mass)} inertia_tensor {num(ixx)} 0 0 {num(iyy)} 0 {num(izz)} use_density\n"
    )


def two_body_deck(
    workdir: Path,
    radius: float,
    velocity: float,
    q_front: float,
    k_s: float,
    a_sp: float,
    steps: int,
    gap: float,
    timestep: float,
    youngs: float = 8.7e9,
) -> dict:
    """Two 2-sphere bodies on the x axis colliding head-on, bouncing between two
    non-charging plates, so they meet again and again (no gravity, restitution 1).

    Template: sphere 1 at +0.6 r, sphere 2 at -0.6 r (x). Body A (atoms 1, 2) sits at
    -x and moves +x, body B (atoms 3, 4) at +x moves -x: atoms 1 and 4 collide, atoms
    2 and 3 face the plates. Atom 1 starts with charge ``q_front`` [C].
    """
    half_len = 1.6 * radius
    xa = -(half_len + 0.5 * gap)
    wall = 2.0 * half_len + 1.5 * gap
    mass = 1500.0 * 2.0 * 4.0 / 3.0 * 3.141592653589793 * radius**3
    inertia = (
        0.4 * mass * radius**2,
        0.4 * mass * radius**2 + mass * (0.6 * radius) ** 2,
        0.4 * mass * radius**2 + mass * (0.6 * radius) ** 2,
    )
    write_spheres(
        workdir / "spheres.txt", [(0.6 * radius, 0, 0, radius), (-0.6 * radius, 0, 0, radius)]
    )
    write_stl(workdir / "plates.stl", square_x(-wall, 4 * radius) + square_x(wall, 4 * radius))
    box = 1.2 * wall
    eps = 1e-3 * radius  # insertion regions: tiny boxes around the body centres
    deck = (
        HEADER
        + block("domain", (-box,) * 3, (box,) * 3)
        + "create_box 2 domain\n"
        + f"neighbor {num(0.3 * radius)} bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((youngs, 2.1e11), 1.0, 0.0)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + f"timestep {num(timestep)}\n"
        + "fix plates all mesh/surface file plates.stl type 2\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes plates\n"
        + template_fix("pts", "spheres.txt", 2, mass, inertia, 15485863)
        + "fix pdd all particledistribution/discrete 32452843 1 pts 1.0\n"
        + block("ra", (xa - eps, -eps, -eps), (xa + eps, eps, eps), " volume_limit 1e-30")
        + block("rb", (-xa - eps, -eps, -eps), (-xa + eps, eps, eps), " volume_limit 1e-30")
        + "fix insa all insert/pack seed 49979687 distributiontemplate pdd insert_every once "
        + f"overlapcheck no vel constant {num(velocity)} 0 0 orientation constant 1 0 0 0 "
        + "region ra particles_in_region 1\n"
        + "fix insb all insert/pack seed 67867967 distributiontemplate pdd insert_every once "
        + f"overlapcheck no vel constant {num(-velocity)} 0 0 orientation constant 1 0 0 0 "
        + "region rb particles_in_region 1\n"
        + "fix ms all multisphere\n"
        + "run 1\n"
        + f"variable qinit atom (id==1)*{num(q_front)}\n"
        + f"fix tribo all tribocharge k_s {num(k_s)} work_function 4.52 4.70 "
        + f"a_sp {num(a_sp)} {num(a_sp)} "
        + "gap_particle 260e-9 initial_charge v_qinit\n"
        + "compute q all property/atom id\n"
        + "thermo_style custom step atoms f_tribo[2] f_tribo[4] f_tribo[5]\n"
        + "thermo_modify format float %.15g\nthermo 1000\n"
        + DUMP.format(every=steps)
        + f"run {steps}\n"
    )
    (workdir / "post").mkdir(exist_ok=True)
    path = workdir / "in.twobody"
    path.write_text(deck, encoding="ascii")
    return {"deck": path, "mass": mass}


CUBE_RADIUS = 1e-4
"""Primary-sphere radius of the 8-sphere cube-corner test body [m]."""


def cube_spheres(radius: float = CUBE_RADIUS) -> list[tuple[float, float, float, float]]:
    """8 spheres of radius r at the corners (±0.6 r)³ of a cube, about the centre."""
    a = 0.6 * radius
    return [(sx * a, sy * a, sz * a, radius) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]


def box_deck(
    workdir: Path,
    stage: str,
    nbodies: int = 40,
    steps_before: int = 3000,
    steps_after: int = 3000,
    k_s: float = 0.005,
    processors: str = "* * *",
    tribo_extra: str = "",
    omega_dump: bool = False,
    stiffness: str = "impact",
) -> Path:
    """Bodies of 8 spheres bouncing in a closed box (gravity, random start velocities),
    charging against the box walls and each other, at E = 8.7e6 Pa with the impact
    stiffness correction to the paper's 8.7e9 Pa (``stiffness``: the correction mode).

    ``stage="init"``: insert, run ``steps_before`` steps, write ``restart/r1``, run
    ``steps_after`` more (the continuous run). ``stage="restart"``: read ``restart/r1``
    and run ``steps_after`` steps. Both dump every atom at the end (with ``omega_dump``
    also ``id mol omegax omegay omegaz`` to ``post/omega.STEP.txt``). ``tribo_extra`` is
    appended to the fix tribocharge line (e.g. ``rolling_renewal 1``).
    """
    r = CUBE_RADIUS
    half = 12.0 * r
    mass = 1500.0 * (2.2 * r) ** 3
    inertia = (mass * (2.2 * r) ** 2 / 6.0,) * 3
    (workdir / "post").mkdir(exist_ok=True)
    (workdir / "restart").mkdir(exist_ok=True)
    common = (
        f"neighbor {num(0.3 * r)} bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((8.7e6, 2.1e8), 0.8, 0.5)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + "timestep 1e-6\n"
        + "fix box all mesh/surface file box.stl type 2\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes box\n"
    )
    physics = (
        "fix ms all multisphere\n"
        "fix grav all gravity 9.81 vector 0 0 -1\n"
        f"fix tribo all tribocharge k_s {num(k_s)} work_function 4.52 4.70 a_sp 6e-8 6e-8 "
        "gap_wall 130e-9 gap_particle 260e-9 image_factor 2 n_meshes 1 meshes box "
        "wall_work_function 4.70 "
        f"stiffness_correction {stiffness} youngs_real 8.7e9 2.1e11 "
        f"{tribo_extra}\n"
        f"thermo_style custom step atoms {global_columns(1)}\n"
        "thermo_modify format float %.17g\nthermo 1000\n"
    )
    if omega_dump:
        physics += (
            f"dump w all custom {steps_after} post/omega.*.txt id mol omegax omegay omegaz\n"
            'dump_modify w format "%d %d %.17g %.17g %.17g"\n'
        )
    if stage == "init":
        write_stl(workdir / "box.stl", box_triangles((-half,) * 3, (half,) * 3))
        write_spheres(workdir / "cube.txt", cube_spheres(r))
        ins = 0.8 * half
        deck = (
            HEADER
            + f"processors {processors}\n"
            + block("domain", (-1.1 * half,) * 3, (1.1 * half,) * 3)
            + "create_box 2 domain\n"
            + common
            + template_fix("pts", "cube.txt", 8, mass, inertia, 15485863)
            + "fix pdd all particledistribution/discrete 32452843 1 pts 1.0\n"
            + block("ins", (-ins,) * 3, (ins,) * 3)
            + "fix ins all insert/pack seed 49979687 distributiontemplate pdd insert_every once "
            + "overlapcheck yes all_in yes vel uniform 0 0 0 1.0 1.0 1.0 orientation random "
            + f"region ins particles_in_region {nbodies} ntry_mc 10000\n"
            + physics
            + f"run {steps_before}\n"
            + "write_restart restart/r1\n"
            + DUMP.format(every=steps_after)
            + f"run {steps_after}\n"
        )
        path = workdir / "in.box_init"
    else:
        deck = (
            "atom_modify map array\nread_restart restart/r1\n"
            + "newton off\ncommunicate single vel yes\n"
            + f"processors {processors}\n" * 0
            + common
            + physics
            + DUMP.format(every=steps_after)
            + f"run {steps_after}\n"
        )
        path = workdir / "in.box_restart"
    path.write_text(deck, encoding="ascii")
    return path


def last_dump(post: Path) -> Path:
    """The ``dump.STEP.txt`` of ``post`` with the largest STEP."""
    return max(post.glob("dump.*.txt"), key=lambda p: int(p.name.split(".")[1]))


def read_last_dump(path: Path) -> dict[int, dict[str, float]]:
    """Atoms of the last ``dump custom`` file by id: {id: {column: value}}.

    ``path`` is a dump file or a directory of ``dump.STEP.txt`` files.
    """
    if path.is_dir():
        path = last_dump(path)
    text = path.read_text(encoding="ascii")
    _, _, body = text.partition("ITEM: ATOMS")
    lines = body.strip().splitlines()
    columns = lines[0].split()
    atoms = {}
    for line in lines[1:]:
        values = [float(v) for v in line.split()]
        row = dict(zip(columns, values, strict=True))
        atoms[int(row["id"])] = row
    return atoms


def thermo_rows(text: str, first_column: str = "Step") -> list[dict[str, float]]:
    """Every numeric thermo row of LIGGGHTS output, keyed by the header names."""
    rows: list[dict[str, float]] = []
    header: list[str] | None = None
    for line in text.splitlines():
        parts = line.split()
        if parts and parts[0] == first_column:
            header = parts
            continue
        if header and len(parts) == len(header):
            try:
                values = [float(p) for p in parts]
            except ValueError:
                header = None
                continue
            rows.append(dict(zip(header, values, strict=True)))
        elif header and parts and not parts[0].lstrip("-").replace(".", "").isdigit():
            header = None
    return rows


GOOD_TRIBO = (
    "fix tribo all tribocharge k_s 0.02 work_function 4.52 4.70 a_sp 5e-7 5e-7 "
    "n_meshes 1 meshes plate wall_work_function 4.70"
)
"""A valid fix line for :func:`plate_deck`."""


def plate_deck(
    workdir: Path,
    tribo: str = GOOD_TRIBO,
    newton: str = "off",
    tribo_first: bool = False,
    steps: int = 10,
    tangential: str = "history",
    xy: tuple[float, float] = (0.0, 0.0),
    z0: float = 3e-4,
    velocity: float = 0.0,
) -> Path:
    """One sphere above a plate; ``tribo`` is the fix tribocharge line under test."""
    write_stl(
        workdir / "plate.stl",
        [
            ((-1e-3, -1e-3, 0), (1e-3, -1e-3, 0), (1e-3, 1e-3, 0)),
            ((-1e-3, -1e-3, 0), (1e-3, 1e-3, 0), (-1e-3, 1e-3, 0)),
        ],
    )
    wall = (
        "fix plate all mesh/surface file plate.stl type 2\n"
        f"fix wall all wall/gran model hertz tangential {tangential} mesh n_meshes 1 meshes plate\n"
    )
    deck = (
        HEADER.replace("newton off", f"newton {newton}")
        + "region domain block -1e-3 1e-3 -1e-3 1e-3 -2e-4 1e-3 units box\ncreate_box 2 domain\n"
        + "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((8.7e9, 2.1e11), 0.9, 0.5)
        + f"pair_style gran model hertz tangential {tangential}\npair_coeff * *\ntimestep 1e-8\n"
        + (tribo + "\n" + wall if tribo_first else wall + tribo + "\n")
        + f"create_atoms 1 single {num(xy[0])} {num(xy[1])} {num(z0)} units box\n"
        + "set atom 1 diameter 4e-4 density 1500\n"
        + f"velocity all set 0 0 {num(-velocity)}\n"
        + "fix integr all nve/sphere\n"
        + "thermo_style custom step f_tribo[1] f_tribo[2] f_tribo[3] f_tribo[5]\n"
        + f"thermo_modify format float %.17g\nthermo {steps}\n"
        + f"run {steps}\n"
    )
    path = workdir / "in.plate"
    path.write_text(deck, encoding="ascii")
    return path


# ----------------------------------------------------------------------------- rolling renewal

ROLL_RADIUS = 2e-4
"""Radius of the rolling test spheres [m]."""


def write_sphere_data(
    path: Path,
    box: tuple[float, float, float, float, float, float],
    atoms: list[tuple[int, float, tuple[float, float, float], tuple[float, ...]]],
    ntypes: int = 2,
) -> None:
    """``read_data`` file of single spheres (atom_style granular), density 1500 kg/m³.

    ``atoms``: (type, radius [m], position [m], (vx, vy, vz, wx, wy, wz) [m/s, rad/s]).
    LIGGGHTS 3.8's ``set`` has no ``omega``, so angular velocities come from here.
    """
    x0, x1, y0, y1, z0, z1 = box
    lines = [
        "tribodem rolling test",
        "",
        f"{len(atoms)} atoms",
        f"{ntypes} atom types",
        "",
        f"{num(x0)} {num(x1)} xlo xhi",
        f"{num(y0)} {num(y1)} ylo yhi",
        f"{num(z0)} {num(z1)} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    for k, (t, r, p, _) in enumerate(atoms, start=1):
        lines.append(f"{k} {t} {num(2 * r)} 1500 {num(p[0])} {num(p[1])} {num(p[2])}")
    lines += ["", "Velocities", ""]
    for k, (_, _, _, vel) in enumerate(atoms, start=1):
        lines.append(f"{k} " + " ".join(num(v) for v in vel))
    path.write_text("\n".join(lines) + "\n", encoding="ascii")


def rolling_plate_deck(
    workdir: Path,
    tribo_extra: str,
    overlap: float,
    velocity: float,
    timestep: float,
    steps: int,
    k_s: float = 0.02,
    a_sp: float = 5.03e-7,
    omega: tuple[float, float, float] | None = None,
    mesh_extra: str = "",
    variables: str = "",
    youngs: tuple[float, float] = (8.7e9, 2.1e11),
) -> Path:
    """One sphere of radius :data:`ROLL_RADIUS` rolling without slip along +x on a flat
    plate (z = 0) at constant overlap: velocity (v, 0, 0), omega (0, v/R, 0), no friction
    and ``fix freeze`` (zero force and torque: v, omega and the overlap stay exactly constant).

    ``run steps`` rolls; then the sphere is lifted off (``displace_atoms``) and ``run 2``
    ends the contact (the separation transfer). ``tribo_extra`` is appended to the fix
    tribocharge line (e.g. ``rolling_renewal 1``), ``mesh_extra`` to the plate's fix
    mesh/surface line (e.g. ``surface_ang_vel ...``); ``omega`` [rad/s] replaces the
    rolling angular velocity (with ``velocity`` 0: a sphere spinning in place);
    ``variables`` (deck lines) come before the plate (e.g. ``variable W equal 5``);
    ``youngs`` [Pa]: the simulated moduli of sphere and plate.
    """
    r = ROLL_RADIUS
    spin = (0.0, velocity / r, 0.0) if omega is None else tuple(float(w) for w in omega)
    # one large triangle: the rolling path (|x| < 1 mm, y = 0) stays on its face
    write_stl(workdir / "plate.stl", [((-4e-3, -1e-3, 0.0), (4e-3, -1e-3, 0.0), (0.0, 3e-3, 0.0))])
    write_sphere_data(
        workdir / "sphere.data",
        (-4.2e-3, 4.2e-3, -1.2e-3, 3.2e-3, -2e-4, 1e-3),
        [(1, r, (-1e-3, 0.0, r - overlap), (velocity, 0.0, 0.0, *spin))],
    )
    deck = (
        HEADER
        + "read_data sphere.data\n"
        + "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials(youngs, 0.9, 0.0)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + f"timestep {num(timestep)}\n"
        + variables
        + f"fix plate all mesh/surface file plate.stl type 2 {mesh_extra}\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes plate\n"
        + f"fix tribo all tribocharge k_s {num(k_s)} work_function 4.52 4.70 "
        + f"a_sp {num(a_sp)} {num(a_sp)} n_meshes 1 meshes plate wall_work_function 4.70 "
        + mesh_spin("plate", mesh_extra)
        + f"{tribo_extra}\n"
        + "fix integr all nve/sphere\n"
        + "fix hold all freeze\n"
        + "variable ox equal omegax[1]\nvariable oy equal omegay[1]\nvariable oz equal omegaz[1]\n"
        + "variable px equal x[1]\nvariable pz equal z[1]\n"
        + f"thermo_style custom step f_tribo[1] f_tribo[2] f_tribo[3] f_tribo[5] {RENEWALS} "
        + "v_px v_pz v_ox v_oy v_oz\n"
        + f"thermo_modify format float %.17g\nthermo {steps}\n"
        + f"run {steps}\n"
        + "displace_atoms all move 0 0 2e-4 units box\n"
        + "run 2\n"
    )
    path = workdir / "in.roll"
    path.write_text(deck, encoding="ascii")
    return path


def spinning_pair_deck(
    workdir: Path,
    tribo_extra: str,
    radii: tuple[float, float],
    overlap: float,
    omegas: tuple[tuple[float, float, float], tuple[float, float, float]],
    timestep: float,
    steps: int,
    q0: float,
    k_s: float,
    a_sp: float,
) -> Path:
    """Two single spheres (atoms 1 at the origin, 2 above it on +z) overlapping by
    ``overlap`` [m], at rest but spinning with ``omegas`` [rad/s]; ``fix freeze`` keeps
    positions, overlap and omegas exactly constant, so the contact endures and its
    surfaces pass through it at R_i |omega_i x n|. Atom 1 starts with charge ``q0`` [C].

    ``run steps``, then atom 2 is lifted off and ``run steps`` more ends the contact.
    Dumps ``id type radius f_tribo[1..3]`` at the end of each run.
    """
    r1, r2 = radii
    write_sphere_data(
        workdir / "pair.data",
        (-1e-3, 1e-3, -1e-3, 1e-3, -1e-3, 1e-3),
        [
            (1, r1, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, *omegas[0])),
            (1, r2, (0.0, 0.0, r1 + r2 - overlap), (0.0, 0.0, 0.0, *omegas[1])),
        ],
    )
    (workdir / "post").mkdir(exist_ok=True)
    deck = (
        HEADER
        + "read_data pair.data\n"
        + "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((8.7e9, 2.1e11), 0.9, 0.0)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + f"timestep {num(timestep)}\n"
        + "fix integr all nve/sphere\n"
        + "fix hold all freeze\n"
        + f"variable q0 atom (id==1)*{num(q0)}\n"
        + f"fix tribo all tribocharge k_s {num(k_s)} work_function 4.52 4.70 "
        + f"a_sp {num(a_sp)} {num(a_sp)} gap_particle 260e-9 initial_charge v_q0 {tribo_extra}\n"
        + f"thermo_style custom step f_tribo[2] f_tribo[4] f_tribo[5] {RENEWALS}\n"
        + f"thermo_modify format float %.17g\nthermo {steps}\n"
        + f"dump d all custom {steps} post/dump.*.txt id type radius f_tribo[1] f_tribo[2] "
        + "f_tribo[3]\n"
        + 'dump_modify d format "%d %d %.17g %.17g %.17g %.17g"\n'
        + f"run {steps}\n"
        + "group top id 2\n"
        + "displace_atoms top move 0 0 2e-4 units box\n"
        + f"run {steps}\n"
    )
    path = workdir / "in.pair"
    path.write_text(deck, encoding="ascii")
    return path


# ----------------------------------------------------------------------------- a sphere in a slot


def _slot_plate(z: float) -> list[tuple[tuple[float, float, float], ...]]:
    """One large triangle in the plane at height ``z`` [m]; its face holds |x| <= 3 mm at
    y = 0. The same vertex order at every height (LIGGGHTS orients the normal by it)."""
    return [((-4e-3, -1e-3, z), (4e-3, -1e-3, z), (0.0, 3e-3, z))]


SLOT_EXIT = 4.5e-3
"""x shift [m] that takes the slot's sphere off both plates (their faces end at |x| = 3 mm)."""


def slot_deck(
    workdir: Path,
    stage: str,
    tribo_extra: str,
    half_gap: float,
    spin: float,
    timestep: float,
    steps_centred: int,
    steps_shifted: int,
    shift: float,
    two_meshes: bool = False,
    k_s: float = 0.02,
    a_sp: float = 5.03e-7,
) -> Path:
    """A sphere of radius :data:`ROLL_RADIUS` centred between two parallel plates at
    z = ±``half_gap`` [m] (< R: it touches both with the same overlap R - half_gap), at
    rest and spinning with (0, ``spin``, 0) [rad/s]; no friction and ``fix freeze``
    (position, overlap and spin stay exactly constant). Both plates are one mesh
    ``slot`` (the overlap-weighted wall normal cancels), or with ``two_meshes`` the
    meshes ``lower`` and ``upper``.

    ``stage="full"``: ``run steps_centred``, ``write_restart slot.restart``; then, if
    ``steps_shifted`` > 0, the sphere is moved up by ``shift`` [m] (it may touch the upper
    plate only) and ``run steps_shifted``; then moved by :data:`SLOT_EXIT` along x, off
    both plates, and ``run 2`` ends the contact (the separation transfer).
    ``stage="restart"``: reads ``slot.restart`` and does what follows it in ``full``.
    Thermo: step, the whole global vector (``f_tribo[1..]``) and ``v_pz``, every
    ``steps_centred`` steps and at the end of each run.
    """
    r = ROLL_RADIUS
    if two_meshes:
        write_stl(workdir / "lower.stl", _slot_plate(-half_gap))
        write_stl(workdir / "upper.stl", _slot_plate(half_gap))
        ids, files = ["lower", "upper"], ["lower.stl", "upper.stl"]
    else:
        write_stl(workdir / "slot.stl", _slot_plate(-half_gap) + _slot_plate(half_gap))
        ids, files = ["slot"], ["slot.stl"]
    meshes = "".join(
        f"fix {i} all mesh/surface file {f} type 2\n" for i, f in zip(ids, files, strict=True)
    )
    n = len(ids)
    # skin > half_gap: with fix freeze and the 5e-5 m skin of the other decks, LIGGGHTS left
    # the lower plate (centre 0.2 mm away, in another bin) out of the mesh contact history
    physics = (
        f"neighbor {num(1.25 * half_gap)} bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((8.7e9, 2.1e11), 0.9, 0.0)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + f"timestep {num(timestep)}\n"
        + meshes
        + f"fix wall all wall/gran model hertz tangential history mesh n_meshes {n} "
        + f"meshes {' '.join(ids)}\n"
        + f"fix tribo all tribocharge k_s {num(k_s)} work_function 4.52 4.70 "
        + f"a_sp {num(a_sp)} {num(a_sp)} n_meshes {n} meshes {' '.join(ids)} "
        + f"wall_work_function {' '.join(['4.70'] * n)} {tribo_extra}\n"
        + "fix integr all nve/sphere\n"
        + "fix hold all freeze\n"
        + "variable pz equal z[1]\n"
        + f"thermo_style custom step {global_columns(n)} v_pz\n"
        + f"thermo_modify format float %.17g\nthermo {steps_centred}\n"
    )
    after = ""
    if steps_shifted > 0:
        after += f"displace_atoms all move 0 0 {num(shift)} units box\nrun {steps_shifted}\n"
    after += f"displace_atoms all move {num(SLOT_EXIT)} 0 0 units box\nrun 2\n"
    if stage == "full":
        write_sphere_data(
            workdir / "slot.data",
            (-5e-3, 5e-3, -1.2e-3, 3.2e-3, -1e-3, 1e-3),
            [(1, r, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0, spin, 0.0))],
        )
        deck = (
            HEADER
            + "read_data slot.data\n"
            + physics
            + f"run {steps_centred}\n"
            + "write_restart slot.restart\n"
            + after
        )
        path = workdir / "in.slot"
    else:
        deck = (
            "atom_modify map array\nread_restart slot.restart\n"
            + "newton off\ncommunicate single vel yes\n"
            + physics
            + "run 0\n"  # consumes the per-atom restart data (displace_atoms refuses before)
            + after
        )
        path = workdir / "in.slot_restart"
    path.write_text(deck, encoding="ascii")
    return path


def load_capi(driver: Path, name: str) -> ctypes.CDLL:
    """The ctypes library ``lib<name>.so`` built beside the driver (a C shim of a kernel
    header), or skip the test when this build has none."""
    path = driver.parent / f"lib{name}.so"
    if not path.is_file():
        pytest.skip(f"{path} is not built (cmake --build of liggghts_plugin builds it)")
    return ctypes.CDLL(str(path))


def fix_error(deck: Path, driver: Path, **run_options) -> str:
    """The text of the EngineError that running ``deck`` must raise (its first part is
    printed for the test log); ``run_options`` go to ``run_deck``."""
    with pytest.raises(EngineError) as info:
        run_deck(deck, driver=driver, **run_options)
    text = str(info.value)
    print(text.split("; see ")[0])
    return text


# ----------------------------------------------------------------------------- wall travel

TURN_RADIUS = 4e-4
"""Distance of the turntable's sphere from the axis (z through 0 0 0) [m]."""


def turntable_deck(
    workdir: Path,
    stage: str,
    tribo_extra: str,
    motion: str,
    omega: float,
    overlap: float,
    timestep: float,
    steps: tuple[int, int],
    youngs: tuple[float, float],
    k_s: float = 0.005,
    a_sp: float = 5.03e-7,
    slide: float = 0.0,
) -> Path:
    """A sphere of radius :data:`ROLL_RADIUS` resting on a plate (z = 0) at
    :data:`TURN_RADIUS` from the axis z through 0 0 0 at the overlap ``overlap`` [m],
    carried round with the plate turning at ``omega`` [rad/s] without slip: ``fix move
    rotate`` about the same axis prescribes its position and v = Ω × x, and its ω = Ω ẑ
    (from the data file; nothing integrates it). A free sphere would not stay carried (the
    friction that holds it on its circle also spins it up: the turntable ball's circles).

    ``motion`` ``"rotate"``: the mesh turns (``fix move/mesh ... rotate origin 0 0 0 axis
    0 0 1 period 2π/Ω``, fix tribocharge ``mesh_rotation plate Ω 0 0 1`` when
    ``tribo_extra`` has ``wall_travel either``); ``"surface"``: it stays put with
    ``surface_ang_vel`` (``mesh_spin plate Ω 0 0 1``); ``"static"``: it stays put and the
    sphere slides over it along +x at ``slide`` [m/s] without rotation (no friction, no
    gravity: ``fix freeze`` keeps v, ω and the overlap). ``stage="full"``:
    ``run steps[0]``, ``write_restart turn.restart``, ``run steps[1]``;
    ``stage="restart"``: reads ``turn.restart`` and runs ``steps[1]``. Thermo: step and
    f_tribo[1..5] at the end of each run.
    """
    r, x0 = ROLL_RADIUS, TURN_RADIUS
    w = float(omega)
    mesh_extra = ""
    if motion == "surface":
        mesh_extra = f"surface_ang_vel origin 0 0 0 axis 0 0 1 omega {num(w)}"
    frame = ""
    if motion == "rotate" and "wall_travel either" in tribo_extra:
        frame = f" mesh_rotation plate {num(w)} 0 0 1"
    friction = 0.0 if motion == "static" else 0.5
    physics = (
        "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials(youngs, 0.9, friction)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + f"timestep {num(timestep)}\n"
        + f"fix plate all mesh/surface file plate.stl type 2 {mesh_extra}\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes plate\n"
        + (
            f"fix turn all move/mesh mesh plate rotate origin 0 0 0 axis 0 0 1 period "
            f"{num(2.0 * 3.141592653589793 / w)}\n"
            if motion == "rotate"
            else ""
        )
        + f"fix tribo all tribocharge k_s {num(k_s)} work_function 4.52 4.70 "
        + f"a_sp {num(a_sp)} {num(a_sp)} n_meshes 1 meshes plate wall_work_function 4.70 "
        + mesh_spin("plate", mesh_extra)
        + f"{tribo_extra}{frame}\n"
        + (
            "fix integr all nve/sphere\nfix hold all freeze\n"
            if motion == "static"
            else f"fix carry all move rotate 0 0 0 0 0 1 {num(2.0 * 3.141592653589793 / w)}\n"
        )
        + "variable wz equal omegaz[1]\n"
        + "variable px equal x[1]\nvariable py equal y[1]\nvariable pz equal z[1]\n"
        + "thermo_style custom step f_tribo[1] f_tribo[2] f_tribo[3] f_tribo[5] v_px v_py v_pz "
        + "v_wz\n"
        + f"thermo_modify format float %.17g\nthermo {max(steps)}\n"
    )
    if stage == "full":
        write_stl(
            workdir / "plate.stl", [((-4e-3, -1e-3, 0.0), (4e-3, -1e-3, 0.0), (0.0, 3e-3, 0.0))]
        )
        velocity = (
            (0.0, w * x0, 0.0, 0.0, 0.0, w)
            if motion != "static"
            else (float(slide), 0.0, 0.0, 0.0, 0.0, 0.0)
        )
        write_sphere_data(
            workdir / "turn.data",
            (-4.2e-3, 4.2e-3, -1.2e-3, 3.2e-3, -2e-4, 1e-3),
            [(1, r, (x0, 0.0, r - overlap), velocity)],
        )
        deck = (
            HEADER
            + "read_data turn.data\n"
            + physics
            + f"run {steps[0]}\n"
            + "write_restart turn.restart\n"
            + f"run {steps[1]}\n"
        )
        path = workdir / "in.turn"
    else:
        deck = (
            "atom_modify map array\nread_restart turn.restart\n"
            + "newton off\ncommunicate single vel yes\n"
            + physics
            + f"run {steps[1]}\n"
        )
        path = workdir / "in.turn_restart"
    path.write_text(deck, encoding="ascii")
    return path
