"""A sphere in the corner of two perpendicular plates in the reference DEM
(docs/model.md#corners-of-a-mesh), the scene of ``tests/plugin/test_plugin_corner.py``:
frictionless, restitution 1, gravity along the corner's diagonal, at rest pressed into the
floor by δ_z and the side by δ_x. As TWO meshes the fresh-area law moves only the two
first-contact areas S_0 = π R δ (each from q = 0 in the first step; 1e-6); as ONE
L-shaped mesh its one contact's mean normal swings and the law counts it as travel.
``scene_from_case`` splits the drum as the deck does (``[drum] end_caps``)."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from tribodem.physics import charge as charge_law
from tribodem.refdem import ChargeModel, Material, Scene, Simulation, WallMesh
from tribodem.refdem.builders import sphere_template

E_P, E_W, NU = 8.7e6, 2.1e8, 0.3  # moduli, simulated = real [Pa], Poisson [-]
PHI_P, PHI_W = 4.52, 4.70  # [V]
K_S, GAP, XI = 2e-6, 130e-9, 2.0  # [C m^-2 V^-1] (gain << 1), [m], [-]
A_SP = 5.03e-7  # [m^2]
R = 2e-4  # [m]
DX, DZ = 1.0e-6, 1.5e-6  # initial overlaps with the side (x = 0) and the floor (z = 0) [m]
G = 2000.0  # gravity along (-1, 0, -1)/sqrt(2) [m/s^2]
DT, STEPS = 1e-8, 30000
H = 1e-3
FLOOR = [((0, -H, 0), (2 * H, -H, 0), (2 * H, H, 0)), ((0, -H, 0), (2 * H, H, 0), (0, H, 0))]
SIDE = [((0, -H, 0), (0, H, 2 * H), (0, H, 0)), ((0, -H, 0), (0, -H, 2 * H), (0, H, 2 * H))]


def _wall(tris) -> WallMesh:
    verts = np.array([p for t in tris for p in t], dtype=float)
    faces = np.arange(len(verts), dtype=np.int64).reshape(-1, 3)
    # merged vertices (WallMesh: faces index shared vertices)
    uniq, inv = np.unique(verts, axis=0, return_inverse=True)
    return WallMesh(vertices=uniq, faces=inv.reshape(-1)[faces], atom_type=2, work_function=PHI_W)


@functools.cache
def _run(meshes: str) -> tuple[float, float]:
    """(particle charge, total wall charge) after STEPS [C]."""
    walls = [_wall(FLOOR), _wall(SIDE)] if meshes == "two" else [_wall(FLOOR + SIDE)]
    g = G / math.sqrt(2.0)
    scene = Scene(
        templates=[sphere_template(R, 1500.0, a_sp=A_SP, work_function=PHI_P)],
        body_template=np.array([0]),
        position=np.array([[R - DX, 0.0, R - DZ]]),
        quaternion=np.array([[1.0, 0.0, 0.0, 0.0]]),
        walls=walls,
        timestep=DT,
        materials={1: Material(E_P, NU), 2: Material(E_W, NU)},
        restitution={(1, 1): 1.0, (1, 2): 1.0, (2, 2): 1.0},
        friction={(1, 1): 0.0, (1, 2): 0.0, (2, 2): 0.0},
        gravity=(-g, 0.0, -g),
        charge=ChargeModel(
            k_s=K_S,
            gap_wall=GAP,
            image_factor=XI,
            stiffness_correction="impact",
            youngs_real={1: E_P, 2: E_W},
            law="fresh_area",
        ),
    )
    sim = Simulation(scene)
    sim.step(STEPS)
    return float(sim.tracker.q.sum()), float(sim.tracker.wall_charge.sum())


def _first_areas() -> float:
    return sum(
        float(charge_law.wall_transfer(0.0, A_SP, math.pi * R * d, K_S, PHI_W - PHI_P, GAP, XI))
        for d in (DX, DZ)
    )


def test_two_meshes_move_only_the_two_first_areas():
    q, wall = _run("two")
    print(f"two meshes: q = {q:.15e} C, two first areas {_first_areas():.15e} C")
    assert q == pytest.approx(_first_areas(), rel=1e-6, abs=0.0)
    assert wall == pytest.approx(-q, rel=1e-12, abs=0.0)


def test_one_mesh_counts_the_swinging_normal():
    q, wall = _run("one")
    print(f"one mesh: q = {q:.15e} C, two first areas {_first_areas():.15e} C")
    assert q > 1.5 * _first_areas()
    assert wall == pytest.approx(-q, rel=1e-12, abs=0.0)


@pytest.mark.parametrize(("law", "n"), [("fresh_area", 2), ("collision", 1)])
def test_scene_from_case_splits_the_drum_as_the_deck(law, n):
    from tribodem.case import load_case, resolve_case
    from tribodem.refdem.case_scene import scene_from_case

    root = Path(__file__).resolve().parents[2]
    sets = ["particles.shape=sphere", "particles.spheres=1", "particles.count=4"]
    res = resolve_case(load_case(root / "cases" / "quick.toml", [*sets, f"charge.law={law}"]))
    walls = scene_from_case(res, rotating=True).walls
    assert len(walls) == n
    assert sum(len(w.faces) for w in walls) == len(res.drum_mesh.mesh.faces)
    if n == 2:
        cyl, caps = walls
        assert np.allclose(np.abs(caps.vertices[:, 0]), 0.5 * res.case.drum.length, atol=1e-15)
        assert len(cyl.faces) == res.drum_mesh.wall_triangles
        assert all(w.angular_velocity == res.case.drum.omega and w.move_mesh for w in walls)
