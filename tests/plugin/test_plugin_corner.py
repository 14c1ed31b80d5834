"""A sphere in the corner of two perpendicular plates (docs/model.md#corners-of-a-mesh).

Frictionless, restitution 1, gravity along the corner's diagonal: the sphere starts at rest
pressed into the floor (z = 0) by δ_z and into the side (x = 0) by δ_x and then bounces on
each plate independently, never deeper than at the start (each direction is a conservative
1D oscillator starting at its turning point). As TWO meshes each contact touches one facet
at one spot: the fresh-area law moves only the two first-contact areas S_0 = π R δ each, in
the first step, when both charges are 0. As ONE (L-shaped) mesh the sphere has one contact
whose normal is the overlap-weighted mean of the two facets': it swings, the law counts it
as travel, and fix tribocharge warns at the end of the run.
"""

from __future__ import annotations

import math

import pytest
from plugin_decks import HEADER, materials, num, thermo_rows, write_stl

from tribodem.engine import run_deck
from tribodem.physics import charge as charge_law

pytestmark = pytest.mark.liggghts

E_P, E_W = 8.7e6, 2.1e8  # the moduli, simulated = real (no area correction) [Pa]
K_S, DPHI, GAP, XI = 2e-6, 4.70 - 4.52, 130e-9, 2.0  # [C m^-2 V^-1] (gain << 1), [V], [m], [1]
A_SP = 5.03e-7  # [m^2]
R = 2e-4  # sphere radius [m]
DX, DZ = 1.0e-6, 1.5e-6  # initial overlaps with the side and the floor [m]
G = 2000.0  # gravity along (-1, 0, -1)/sqrt(2) [m/s^2]
DT, STEPS = 1e-8, 60000  # ~ T/8000 of the contact's vibration; 0.6 ms, several bounces
HALF = 1e-3
FLOOR = [
    ((0.0, -HALF, 0.0), (2 * HALF, -HALF, 0.0), (2 * HALF, HALF, 0.0)),
    ((0.0, -HALF, 0.0), (2 * HALF, HALF, 0.0), (0.0, HALF, 0.0)),
]
SIDE = [
    ((0.0, -HALF, 0.0), (0.0, HALF, 2 * HALF), (0.0, HALF, 0.0)),
    ((0.0, -HALF, 0.0), (0.0, -HALF, 2 * HALF), (0.0, HALF, 2 * HALF)),
]
WARNING = "split the mesh at its sharp edges into separate meshes (docs/model.md#corners-of-a-mesh)"


def _corner(work, meshes: dict[str, list]) -> tuple[dict[str, float], str]:
    work.mkdir(parents=True, exist_ok=True)
    for name, tris in meshes.items():
        write_stl(work / f"{name}.stl", tris)
    ids = " ".join(meshes)
    n = len(meshes)
    wall = "".join(f"fix {m} all mesh/surface file {m}.stl type 2\n" for m in meshes)
    deck = (
        HEADER
        + "region domain block -5e-4 2e-3 -1e-3 1e-3 -5e-4 2e-3 units box\ncreate_box 2 domain\n"
        + "neighbor 5e-5 bin\nneigh_modify delay 0\n"
        + materials((E_P, E_W), 1.0, 0.0)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + f"timestep {num(DT)}\n"
        + wall
        + f"fix wall all wall/gran model hertz tangential history mesh n_meshes {n} meshes {ids}\n"
        + f"fix tribo all tribocharge k_s {num(K_S)} work_function 4.52 4.70 "
        + f"a_sp {num(A_SP)} {num(A_SP)} n_meshes {n} meshes {ids} wall_work_function "
        + " ".join(["4.70"] * n)
        + f" law fresh_area stiffness_correction impact youngs_real {E_P!r} {E_W!r}\n"
        + f"create_atoms 1 single {num(R - DX)} 0 {num(R - DZ)} units box\n"
        + f"set atom 1 diameter {num(2 * R)} density 1500\n"
        + "fix integr all nve/sphere\n"
        + f"fix grav all gravity {num(G)} vector -1 0 -1\n"
        + "thermo_style custom step f_tribo[1] f_tribo[2] f_tribo[3]\n"
        + f"thermo_modify format float %.17g\nthermo {STEPS // 10}\nrun {STEPS}\n"
    )
    (work / "in.corner").write_text(deck, encoding="ascii")
    out = run_deck(work / "in.corner").stdout
    rows = [r for r in thermo_rows(out) if "tribo[2]" in r]
    return rows[-1], out


def _first_areas() -> float:
    """The charge of the two first-contact areas S_0 = π R δ, moved in one step from q = 0
    (each Eq. 4 transfer from the charges at the start of the step) [C]."""
    return sum(
        float(charge_law.wall_transfer(0.0, A_SP, math.pi * R * d, K_S, DPHI, GAP, XI))
        for d in (DX, DZ)
    )


def test_two_meshes_move_only_the_two_first_areas(tmp_path, driver):
    row, out = _corner(tmp_path / "two", {"floor": FLOOR, "side": SIDE})
    q0 = _first_areas()
    print(f"two meshes: q = {row['tribo[2]']:.15e} C, two first areas {q0:.15e} C")
    assert row["tribo[2]"] == pytest.approx(q0, rel=1e-6, abs=0.0)
    assert row["tribo[1]"] == -row["tribo[2]"]
    assert row["tribo[3]"] == 2  # one episode per mesh
    assert WARNING not in out


def test_one_mesh_counts_the_swinging_normal_and_warns(tmp_path, driver):
    row, out = _corner(tmp_path / "one", {"lshape": FLOOR + SIDE})
    q0 = _first_areas()
    print(f"one mesh: q = {row['tribo[2]']:.15e} C, two first areas {q0:.15e} C")
    assert row["tribo[2]"] > 1.5 * q0  # the swing of the mean normal counted as travel
    assert row["tribo[1]"] == -row["tribo[2]"]
    lines = [ln for ln in out.splitlines() if WARNING in ln]
    assert len(lines) == 1 and "mesh 'lshape'" in lines[0], out[-2000:]
