"""``ChargeModel.wall_travel`` in the reference DEM (docs/model.md#travel-over-the-wall): a
sphere sliding without rotation on a plate charges Σ ΔS_fresh = S_0 + 2aL under ``either``
(1 %) and only S_0 under ``sphere``; rolling without slip charges the same under both; the
collision law refuses it; ``scene_from_case`` passes the case key; the wall frame of a
turning or surface-spinning mesh (``WallSet.material_points``)."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from tribodem.constants import EPSILON_0
from tribodem.errors import EngineError
from tribodem.refdem import ChargeModel, Material, Scene, Simulation, WallMesh
from tribodem.refdem.builders import plane_wall, sphere_template
from tribodem.refdem.charging import ChargeTracker
from tribodem.refdem.rigid import normalize
from tribodem.refdem.wallset import WallSet, axis_rotation

R = 1.0e-4  # sphere radius [m]
DENSITY = 1500.0  # [kg/m³]
E_P, E_W, NU = 8.7e9, 2.1e11, 0.3  # real moduli of particle and wall [Pa], Poisson [-]
PHI_P, PHI_W = 4.52, 4.70  # work functions [V]
K_S, GAP, XI = 0.005, 130e-9, 2.0
A_SP = 4.0 * math.pi * R * R
Q_INF = EPSILON_0 * (PHI_W - PHI_P) / (XI * GAP) * A_SP  # equilibrium charge [C]
SCALE = 1e-3  # stiffness scale of the runs
V, L = 0.5, 1.0e-3  # speed [m/s], distance compared [m]
MASS = DENSITY * 4.0 / 3.0 * math.pi * R**3  # [kg]


def _overlap() -> float:
    """Static overlap under the sphere's weight at E × SCALE [m]."""
    e_sim = 1.0 / ((1 - NU**2) / (SCALE * E_P) + (1 - NU**2) / (SCALE * E_W))
    return (3.0 * MASS * 9.81 / (4.0 * e_sim * math.sqrt(R))) ** (2.0 / 3.0)


def _scene(wall_travel: str, rolling: bool, law: str = "fresh_area") -> Scene:
    """One sphere at its static overlap on a plate moving along +x at V: rolling without
    slip (ω = V/R, friction 0.5), or sliding without rotation (ω = 0, no friction)."""
    e_p = SCALE * E_P
    g = e_p / (2.0 * (1.0 + NU))
    t_ray = math.pi * R * math.sqrt(DENSITY / g) / (0.1631 * NU + 0.8766)
    mu = 0.5 if rolling else 0.0
    return Scene(
        templates=[sphere_template(R, DENSITY, a_sp=A_SP, work_function=PHI_P)],
        body_template=np.array([0]),
        position=np.array([[0.0, 0.0, R - _overlap()]]),
        quaternion=normalize(np.array([[0.3, 0.5, -0.2, 0.7]])),
        velocity=np.array([[V, 0.0, 0.0]]),
        omega=np.array([[0.0, V / R if rolling else 0.0, 0.0]]),
        walls=[plane_wall(2e-2, work_function=PHI_W)],
        timestep=0.2 * t_ray,
        materials={1: Material(e_p, NU), 2: Material(SCALE * E_W, NU)},
        restitution={(1, 1): 0.5, (1, 2): 0.5, (2, 2): 0.5},
        friction={(1, 1): mu, (1, 2): mu, (2, 2): mu},
        gravity=(0.0, 0.0, -9.81),
        charge=ChargeModel(
            k_s=K_S,
            gap_wall=GAP,
            image_factor=XI,
            stiffness_correction="impact",
            youngs_real={1: E_P, 2: E_W},
            law=law,  # type: ignore[arg-type]
            wall_travel=wall_travel,  # type: ignore[arg-type]
        ),
    )


@functools.cache
def _run(wall_travel: str, rolling: bool) -> tuple[float, float, float, float]:
    """(q at x = L [C], q after the first step [C], a at the last step [m], |ω| [rad/s])."""
    sim = Simulation(_scene(wall_travel, rolling))
    xs, qs = [0.0], [0.0]
    while sim.xcm[0, 0] < 1.1 * L:
        sim.step()
        xs.append(float(sim.xcm[0, 0]))
        qs.append(float(sim.tracker.q[0]))
    a = sim.tracker.fresh_wall[0][0][4]  # A_LAST of the sphere's wall episode
    spin = float(np.linalg.norm(sim.bodies.omega[0]))
    return float(np.interp(L, xs, qs)), qs[1], a, spin


def _fresh_area(q: float) -> float:
    """Σ ΔS_fresh [m²] that takes a wall contact from 0 to ``q`` [C] (small steps)."""
    return -math.log(1.0 - q / Q_INF) * EPSILON_0 * A_SP / (K_S * XI * GAP)


def test_sliding_counts_2aL_under_either_and_only_the_spin_under_sphere():
    """Sliding over L: ``either`` Σ ΔS_fresh = S_0 + 2aL (1 %). Without friction the
    tangential damping of the contact's first step (no shear history yet, as in LIGGGHTS)
    leaves the sphere a small spin ω (3 % of V/R), so ``sphere`` counts its travel over
    the sphere, S_0 + 2a R ω L/V (1 %), 30 times less."""
    q_e, q1_e, a, _ = _run("either", False)
    q_s, q1_s, _, spin = _run("sphere", False)
    s0 = _fresh_area(q1_s)
    print(f"either {q_e:.9e} C, sphere {q_s:.9e} C; fresh {_fresh_area(q_e):.6e} m², ")
    print(f"S_0 + 2aL = {s0 + 2 * a * L:.6e} m² (a = {a:.4e} m); spin {spin:.4f} rad/s")
    assert q1_e == q1_s  # the first step: no travel yet
    assert _fresh_area(q_e) == pytest.approx(s0 + 2.0 * a * L, rel=0.01)
    assert spin < 0.05 * V / R
    assert _fresh_area(q_s) == pytest.approx(s0 + 2.0 * a * R * spin * L / V, rel=0.01)


def test_rolling_without_slip_is_the_same_under_either():
    q_e, _, _, _ = _run("either", True)
    q_s, _, _, _ = _run("sphere", True)
    print(f"either {q_e:.12e} C, sphere {q_s:.12e} C, relative {q_e / q_s - 1:.3e}")
    assert q_e == pytest.approx(q_s, rel=1e-5, abs=0.0)
    assert q_e > 10.0 * _run("sphere", False)[0]  # it did travel


def test_the_collision_law_refuses_either():
    model = ChargeModel(k_s=0.02, law="collision", wall_travel="either")
    with pytest.raises(EngineError, match="wall_travel = 'either' with law 'collision'"):
        ChargeTracker(model, np.array([A_SP]), np.array([PHI_P]), np.array([PHI_W]))
    bad = ChargeModel(k_s=0.02, law="fresh_area", wall_travel="wall")  # type: ignore[arg-type]
    with pytest.raises(EngineError, match="give 'sphere' or 'either'"):
        ChargeTracker(bad, np.array([A_SP]), np.array([PHI_P]), np.array([PHI_W]))


@pytest.mark.parametrize("move_mesh", [True, False])
def test_material_points_turn_back_with_the_wall(move_mesh):
    """A point carried with a wall turning at Ω about z through o stays where it is in the
    wall's frame, whether the mesh turns or only its surface (R^T (x - o) + o)."""
    wall = plane_wall(1e-2)
    spin = WallMesh(
        vertices=wall.vertices,
        faces=wall.faces,
        atom_type=2,
        angular_velocity=3.0,
        axis=(0.0, 0.0, 1.0),
        origin=(1e-3, 0.0, 0.0),
        move_mesh=move_mesh,
    )
    ws = WallSet([spin])
    x0 = np.array([[2e-3, 5e-4, 0.0]])
    for _ in range(7):
        ws.advance(0.01)
    o = np.array([1e-3, 0.0, 0.0])
    x = (x0 - o) @ axis_rotation(np.array([0.0, 0.0, 1.0]), 7 * 3.0 * 0.01).T + o  # carried: Ω t
    assert np.allclose(ws.material_points(x, 0), x0, rtol=0, atol=1e-18)
    still = WallSet([plane_wall(1e-2)])
    assert still.material_points(x, 0) is x
