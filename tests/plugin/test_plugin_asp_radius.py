"""``a_sp_radius``: per primary sphere A_sp by radius within one atom type
(docs/fix_tribocharge.md#per-sphere-charged-area-a_sp_radius).

Each transfer is compared with :mod:`tribodem.physics.charge` evaluated by hand with the
A_sp of the sphere's own radius, and shown to differ from the one of the type's ``a_sp``.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from plugin_decks import (
    GOOD_TRIBO,
    HEADER,
    block,
    fix_error,
    materials,
    num,
    plate_deck,
    read_last_dump,
    template_fix,
    write_sphere_data,
    write_spheres,
    write_stl,
)

from tribodem.engine import run_deck
from tribodem.physics import charge

pytestmark = pytest.mark.liggghts

K_S = 0.02  # [C m^-2 V^-1]
DPHI = 4.70 - 4.52  # wall minus particle work function [V]
GAP_WALL, GAP_PAIR, XI = 130e-9, 260e-9, 2.0  # [m], [m], [1]
A_TYPE = 5e-7  # the type's a_sp [m^2]

R_BIG, R_SMALL = 0.0002, 0.00012  # primary-sphere radii of one type [m]
A_BIG, A_SMALL = 2.1e-7, 6.5e-8  # their A_sp [m^2]
TABLE = f"a_sp_radius 1 2 {num(R_SMALL)} {num(A_SMALL)} {num(R_BIG)} {num(A_BIG)}"


def _dump(every: int, mol: bool = True) -> str:
    """Per-atom dump with q, counts and S_m of the last wall collision, full precision
    (``mol``: the body id, only with fix multisphere)."""
    columns = "id mol type" if mol else "id type"
    formats = "%d %d %d" if mol else "%d %d"
    return (
        f"dump d all custom {every} post/dump.*.txt {columns} radius "
        "f_tribo[1] f_tribo[2] f_tribo[3] f_tribo[4]\n"
        f'dump_modify d format "{formats} %.17g %.17g %.17g %.17g %.17g"\n'
    )


# --------------------------------------------------------------------------- dumbbells on a plate


def dumbbell_deck(workdir: Path, tribo_extra: str, q0: tuple[float, float]) -> Path:
    """Two bodies of one 2-sphere template (radii R_BIG and R_SMALL, one atom type) falling
    at 1 m/s onto a plate z = 0 with their axis vertical: body A big sphere down, body B
    flipped (small sphere down). Only the lower sphere of each body touches the plate, once.
    Every big sphere starts with charge q0[0], every small one with q0[1] [C]."""
    d = 2.6e-4  # centre distance [m]
    v_big, v_small = R_BIG**3, R_SMALL**3
    z_big = -d * v_small / (v_big + v_small)  # centre of volume at the origin (lens ignored)
    z_small = z_big + d
    write_spheres(workdir / "bell.txt", [(0.0, 0.0, z_big, R_BIG), (0.0, 0.0, z_small, R_SMALL)])
    mass = 1500.0 * 4.0 / 3.0 * math.pi * (v_big + v_small)
    ixx = 0.4 * mass * R_BIG**2 + mass * abs(z_big * z_small)
    inertia = (ixx, ixx, 0.4 * mass * R_BIG**2)
    write_stl(
        workdir / "plate.stl",
        [
            ((-1e-3, -1e-3, 0.0), (1e-3, -1e-3, 0.0), (1e-3, 1e-3, 0.0)),
            ((-1e-3, -1e-3, 0.0), (1e-3, 1e-3, 0.0), (-1e-3, 1e-3, 0.0)),
        ],
    )
    gap = 3e-5  # lowest sphere surface above the plate at the start [m]
    z_a = gap + R_BIG - z_big  # body A: big sphere at z_big below its centre
    z_b = gap + R_SMALL + z_small  # body B flipped: the small sphere at -z_small
    eps = 1e-8
    q_big, q_small = q0
    deck = (
        HEADER
        + block("domain", (-1e-3, -1e-3, -2e-4), (1e-3, 1e-3, 1.5e-3))
        + "create_box 2 domain\n"
        + "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((8.7e9, 2.1e11), 0.9, 0.5)
        + "pair_style gran model hertz tangential history\npair_coeff * *\ntimestep 1e-8\n"
        + "fix plate all mesh/surface file plate.stl type 2\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes plate\n"
        + template_fix("pts", "bell.txt", 2, mass, inertia, 15485863)
        + "fix pdd all particledistribution/discrete 32452843 1 pts 1.0\n"
        + block(
            "ra",
            (-5e-4 - eps, -eps, z_a - eps),
            (-5e-4 + eps, eps, z_a + eps),
            " volume_limit 1e-30",
        )
        + block(
            "rb", (5e-4 - eps, -eps, z_b - eps), (5e-4 + eps, eps, z_b + eps), " volume_limit 1e-30"
        )
        + "fix insa all insert/pack seed 49979687 distributiontemplate pdd insert_every once "
        + "overlapcheck no vel constant 0 0 -1 orientation constant 1 0 0 0 "
        + "region ra particles_in_region 1\n"
        + "fix insb all insert/pack seed 67867967 distributiontemplate pdd insert_every once "
        + "overlapcheck no vel constant 0 0 -1 orientation constant 0 1 0 0 "
        + "region rb particles_in_region 1\n"
        + "fix ms all multisphere\n"
        + "run 1\n"
        # atoms 1, 3: the big spheres (first in the template), 2, 4 the small ones
        + f"variable q0 atom ((id==1)+(id==3))*{num(q_big)}+((id==2)+(id==4))*{num(q_small)}\n"
        + f"fix tribo all tribocharge k_s {num(K_S)} work_function 4.52 4.70 "
        + f"a_sp {num(A_TYPE)} {num(A_TYPE)} n_meshes 1 meshes plate wall_work_function 4.70 "
        + f"initial_charge v_q0 {tribo_extra}\n"
        + "run 1\n"
        + _dump(6000)
        + "thermo_style custom step atoms f_tribo[3]\nthermo 1000\n"
        + "run 6000\n"
    )
    (workdir / "post").mkdir(exist_ok=True)
    path = workdir / "in.bells"
    path.write_text(deck, encoding="ascii")
    return path


@pytest.mark.parametrize("law", ["collision", "fresh_area"])
def test_wall_impact_uses_each_spheres_area(tmp_path, driver, law):
    q0 = (4e-13, -2.5e-13)
    run_deck(dumbbell_deck(tmp_path, f"{TABLE} law {law}", q0), driver=driver)
    atoms = read_last_dump(tmp_path / "post")
    assert len(atoms) == 4
    assert [atoms[k]["radius"] for k in (1, 2, 3, 4)] == [R_BIG, R_SMALL, R_BIG, R_SMALL]
    touched = {R_BIG: 0, R_SMALL: 0}
    for atom in atoms.values():
        big = atom["radius"] == R_BIG
        q_start, a_own = (q0[0], A_BIG) if big else (q0[1], A_SMALL)
        if atom["f_tribo[2]"] == 0:  # the upper sphere of its body: untouched
            assert atom["f_tribo[1]"] == q_start
            continue
        assert atom["f_tribo[2]"] == 1
        touched[atom["radius"]] += 1
        s_m = atom["f_tribo[4]"]
        dq = float(charge.wall_transfer(q_start, a_own, s_m, K_S, DPHI, GAP_WALL, XI))
        dq_type = float(charge.wall_transfer(q_start, A_TYPE, s_m, K_S, DPHI, GAP_WALL, XI))
        print(
            f"{law} r = {atom['radius']:.3e} m: S_m {s_m:.6e} m^2, "
            f"dq {atom['f_tribo[1]'] - q_start:.9e} C, by hand with A_sp(r) {dq:.9e} C, "
            f"with the type's a_sp {dq_type:.9e} C"
        )
        assert atom["f_tribo[1]"] == pytest.approx(q_start + dq, rel=1e-9, abs=0)
        assert abs(dq - dq_type) > 0.05 * abs(dq)
    assert touched == {R_BIG: 1, R_SMALL: 1}


# --------------------------------------------------------------------------- a frozen pair


def frozen_pair_deck(workdir: Path, tribo_extra: str, q0: tuple[float, float]) -> Path:
    """Single spheres of one type, radii R_BIG (atom 1, at the origin) and R_SMALL (atom 2,
    above it on +z), overlapping by 1e-6 m and held by ``fix freeze``; charges q0 [C]. After
    100 steps atom 2 is lifted off and 10 more steps end the contact."""
    overlap = 1e-6
    write_sphere_data(
        workdir / "pair.data",
        (-1e-3, 1e-3, -1e-3, 1e-3, -1e-3, 1e-3),
        [
            (1, R_BIG, (0.0, 0.0, 0.0), (0.0,) * 6),
            (1, R_SMALL, (0.0, 0.0, R_BIG + R_SMALL - overlap), (0.0,) * 6),
        ],
    )
    (workdir / "post").mkdir(exist_ok=True)
    deck = (
        HEADER
        + "read_data pair.data\n"
        + "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((8.7e9, 2.1e11), 0.9, 0.0)
        + "pair_style gran model hertz tangential history\npair_coeff * *\ntimestep 1e-8\n"
        + "fix integr all nve/sphere\nfix hold all freeze\n"
        + f"variable q0 atom (id==1)*{num(q0[0])}+(id==2)*{num(q0[1])}\n"
        + f"fix tribo all tribocharge k_s {num(K_S)} work_function 4.52 4.70 "
        + f"a_sp {num(A_TYPE)} {num(A_TYPE)} gap_particle {num(GAP_PAIR)} initial_charge v_q0 "
        + f"{tribo_extra}\n"
        + "run 100\n"
        + "group top id 2\ndisplace_atoms top move 0 0 2e-4 units box\n"
        + _dump(10, mol=False)
        + "run 10\n"
    )
    path = workdir / "in.pair"
    path.write_text(deck, encoding="ascii")
    return path


def _pair_area() -> float:
    """S = π R* δ [m²] as the fix evaluates it for the frozen pair."""
    z2 = R_BIG + R_SMALL - 1e-6
    overlap = (R_BIG + R_SMALL) - z2
    return math.pi * (R_BIG * R_SMALL) / (R_BIG + R_SMALL) * overlap


@pytest.mark.parametrize("law", ["collision", "fresh_area"])
def test_pair_transfer_uses_each_spheres_area(tmp_path, driver, law):
    q0 = (3e-13, -1e-13)
    run_deck(frozen_pair_deck(tmp_path, f"{TABLE} law {law}", q0), driver=driver)
    atoms = read_last_dump(tmp_path / "post")
    s = _pair_area()
    dq = float(charge.pair_transfer(q0[0], A_BIG, 4.52, q0[1], A_SMALL, 4.52, s, K_S, GAP_PAIR))
    dq_type = float(
        charge.pair_transfer(q0[0], A_TYPE, 4.52, q0[1], A_TYPE, 4.52, s, K_S, GAP_PAIR)
    )
    got = atoms[1]["f_tribo[1]"] - q0[0]
    print(f"{law}: dq_1 {got:.9e} C, by hand {dq:.9e} C, with the type's a_sp {dq_type:.9e} C")
    assert atoms[1]["f_tribo[3]"] == 1 and atoms[2]["f_tribo[3]"] == 1
    assert got == pytest.approx(dq, rel=1e-9, abs=0)
    assert atoms[1]["f_tribo[1]"] + atoms[2]["f_tribo[1]"] == pytest.approx(
        q0[0] + q0[1], rel=1e-15, abs=0
    )
    assert abs(dq - dq_type) > 0.5 * abs(dq)


def test_table_of_the_types_own_area_is_bit_identical(tmp_path, driver):
    """A table giving every radius the type's a_sp, and a table for the wall type, leave the
    run bit-identical to the one without the keyword."""
    q0 = (3e-13, -1e-13)
    dumps = []
    for name, extra in [
        ("plain", ""),
        (
            "same",
            f"a_sp_radius 1 2 {num(R_SMALL)} {num(A_TYPE)} {num(R_BIG)} {num(A_TYPE)} "
            "a_sp_radius 2 1 1e-3 1e-9",
        ),
    ]:
        work = tmp_path / name
        work.mkdir()
        run_deck(frozen_pair_deck(work, extra, q0), driver=driver)
        dumps.append(read_last_dump(work / "post"))
    assert dumps[0] == dumps[1]


# --------------------------------------------------------------------------- errors


def test_radius_missing_from_table_names_atom_and_nearest(tmp_path, driver):
    # plate_deck's sphere: atom 1, type 1, radius 2e-4 m
    deck = plate_deck(tmp_path, tribo=GOOD_TRIBO + " a_sp_radius 1 2 1.9e-4 3e-7 5e-4 1e-6")
    text = fix_error(deck, driver)
    assert "atom 1 (type 1) has radius 0.00020000000000000001 m" in text
    assert "not in the 'a_sp_radius' table of type 1 (nearest 0.00019000000000000001 m" in text


BAD = [
    ("a_sp_radius 0 1 2e-4 1e-7", "expects the atom type T as a whole number in 1..2, got 0"),
    ("a_sp_radius 3 1 2e-4 1e-7", "expects the atom type T as a whole number in 1..2, got 3"),
    ("a_sp_radius 1.5 1 2e-4 1e-7", "expects the atom type T as a whole number"),
    ("a_sp_radius 1 0 2e-4 1e-7", "expects the number of radii n as a whole number"),
    ("a_sp_radius 1 2 2e-4 1e-7", "for type 1 expects 2 pairs 'r A' (m, m^2), got fewer"),
    ("a_sp_radius 1 1 -2e-4 1e-7", "keyword 'a_sp_radius' must be > 0 (radius r, m)"),
    ("a_sp_radius 1 1 2e-4 0", "keyword 'a_sp_radius' must be > 0 (area A, m^2)"),
    ("a_sp_radius 1 1 2e-4 x", "keyword 'a_sp_radius' expects a number (area A, m^2), got 'x'"),
    ("a_sp_radius 1 2 2e-4 1e-7 2e-4 2e-7", "lists the radius 0.00020000000000000001 m twice"),
    ("a_sp_radius 1 1 2e-4 1e-7 a_sp_radius 1 1 3e-4 1e-7", "gives type 1 twice"),
]


@pytest.mark.parametrize(("extra", "message"), BAD)
def test_bad_table_gives_clear_error(tmp_path, driver, extra, message):
    deck = plate_deck(tmp_path, tribo=f"{GOOD_TRIBO} {extra}")
    text = fix_error(deck, driver)
    assert "Fix tribocharge (id tribo)" in text
    assert message in text
