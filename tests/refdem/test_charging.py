"""Condenser charging in the reference DEM against docs/model.md#condenser-model and
tribodem.physics.charge."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from tribodem.constants import EPSILON_0
from tribodem.physics.charge import (
    equilibrium_charge_density,
    pair_transfer,
    wall_gain,
    wall_transfer,
)
from tribodem.physics.hertz import effective_modulus, hertz_max_overlap
from tribodem.refdem import BodyTemplate, ChargeModel, Material, Scene, Simulation, WallMesh
from tribodem.refdem.builders import plane_wall, sphere_template

R, RHO, E, NU, V0 = 1.0e-3, 2500.0, 1.0e7, 0.3, 0.5
PHI_P, PHI_W = 4.52, 4.70
GAP_W, XI = 130e-9, 2.0
A_SP = 4.0 * math.pi * R * R
H_TOP = 2.05 * R  # ceiling height of the two-wall bouncer [m]


def _tables(e: float = 1.0, mu: float = 0.0) -> dict:
    return dict(
        materials={1: Material(E, NU), 2: Material(E, NU)},
        restitution={(1, 1): e, (1, 2): e, (2, 2): e},
        friction={(1, 1): mu, (1, 2): mu, (2, 2): mu},
    )


def _bouncer(k_s: float, ceiling: bool, dt: float = 2e-7, **charge) -> Simulation:
    """One sphere moving down onto z = 0 (and, with ``ceiling``, bouncing back
    from z = H_TOP), no gravity, e = 1."""
    walls = [plane_wall(5e-3, work_function=PHI_W)]
    if ceiling:
        top = plane_wall(5e-3, height=H_TOP, work_function=PHI_W)
        walls.append(
            WallMesh(
                vertices=top.vertices,
                faces=top.faces[:, ::-1].copy(),
                atom_type=2,
                work_function=PHI_W,
            )
        )
    sc = Scene(
        templates=[sphere_template(R, RHO, a_sp=A_SP, work_function=PHI_P)],
        body_template=np.array([0]),
        position=np.array([[1e-4, 2e-4, R + 1e-7]]),
        quaternion=np.array([[1.0, 0, 0, 0]]),
        velocity=np.array([[0.0, 0.0, -V0]]),
        walls=walls,
        timestep=dt,
        gravity=(0.0, 0.0, 0.0),
        charge=ChargeModel(k_s=k_s, gap_wall=GAP_W, image_factor=XI, **charge),
        **_tables(),
    )
    return Simulation(sc)


def _largest_overlap_of_next_impact(sim: Simulation) -> float:
    deepest, inside = 0.0, False
    for _ in range(20000):
        sim.step()
        z = sim.xcm[0, 2]
        gap = min(z - R, H_TOP - R - z) if sim.walls.n > 1 else z - R
        if gap < 0.0:
            inside, deepest = True, max(deepest, -gap)
        elif inside:
            return deepest
    raise AssertionError("no impact")


def test_single_wall_impact_moves_k_s_S_m_dV():
    sim = _bouncer(1e-4, ceiling=False)
    delta = _largest_overlap_of_next_impact(sim)
    area = math.pi * R * delta
    expected = wall_transfer(0.0, A_SP, area, 1e-4, PHI_W - PHI_P, GAP_W, XI)
    tr = sim.tracker
    assert tr.q[0] == pytest.approx(float(expected), rel=1e-12, abs=0)
    assert tr.q[0] > 0.0  # φ_wall > φ_particle: the particle charges positive
    # (docs/model.md#condenser-model)
    assert tr.wall_charge[0] == pytest.approx(-tr.q[0], rel=1e-15, abs=0)
    assert tr.n_wall[0] == 1 and tr.total_wall_collisions == 1
    # S_m is the Hertz area of the analytic peak overlap
    m_eff = sim.mass[0]
    assert delta == pytest.approx(
        hertz_max_overlap(m_eff, V0, effective_modulus(E, NU, E, NU), R), rel=2e-3, abs=0
    )
    g = tr.gain_max
    assert g == pytest.approx(float(wall_gain(1e-4, area, GAP_W, XI, A_SP)), rel=1e-12, abs=0)


def test_repeated_impacts_approach_equilibrium_geometrically():
    """q_n = q∞ (1 - (1 - g)^n) with q∞ = A_sp ε0 ΔW/(ξ z) (Matsusaka et al. 2000)."""
    sim = _bouncer(2e-3, ceiling=True)
    q_inf = float(equilibrium_charge_density(PHI_W - PHI_P, GAP_W, XI)) * A_SP
    history = []
    for _ in range(6):
        _largest_overlap_of_next_impact(sim)
        sim.step(3)
        history.append(sim.tracker.q[0])
    # the same S_m every impact (e = 1): g from the first transfer
    area = history[0] / (2e-3 * (PHI_W - PHI_P))
    g = float(wall_gain(2e-3, area, GAP_W, XI, A_SP))
    assert 0.1 < g < 0.9
    n = np.arange(1, 7)
    assert np.allclose(history, q_inf * (1.0 - (1.0 - g) ** n), rtol=1e-5, atol=0)
    assert sim.tracker.n_overshoot == 0
    total = sim.tracker.q.sum() + sim.tracker.wall_charge.sum()
    assert abs(total) <= 1e-12 * q_inf


def test_gain_guard_caps_overshooting_transfers():
    """From q = 0 one transfer gives q = g q∞: with g ≈ 2.5 it overshoots
    (g > 2 diverges on repeat); ``gain_cap = 1`` scales it onto q∞ exactly."""
    k_s = 7.5e-3  # g ≈ 2.5 for this impact
    free = _bouncer(k_s, ceiling=False)
    capped = _bouncer(k_s, ceiling=False, gain_cap=1.0)
    for sim in (free, capped):
        _largest_overlap_of_next_impact(sim)
        sim.step(3)
    q_inf = float(equilibrium_charge_density(PHI_W - PHI_P, GAP_W, XI)) * A_SP
    g = free.tracker.gain_max
    assert g > 2.0
    assert free.tracker.q[0] == pytest.approx(g * q_inf, rel=1e-9, abs=0)
    assert capped.tracker.q[0] == pytest.approx(q_inf, rel=1e-9, abs=0)
    assert free.tracker.n_overshoot == capped.tracker.n_overshoot == 1


def test_stiffness_correction_scales_area_by_modulus_ratio():
    """'impact' correction: S_real = S_sim (E*_sim/E*_real)^(2/5)
    (docs/model.md#condenser-model)."""
    plain = _bouncer(1e-4, ceiling=False)
    corrected = _bouncer(
        1e-4, ceiling=False, stiffness_correction="impact", youngs_real={1: 100 * E, 2: 100 * E}
    )
    for sim in (plain, corrected):
        _largest_overlap_of_next_impact(sim)
    ratio = corrected.tracker.q[0] / plain.tracker.q[0]
    assert ratio == pytest.approx(100.0**-0.4, rel=1e-12, abs=0)


def test_pair_collision_transfers_by_charge_density_difference():
    """Two spheres of one material, unequal charges: Δq_i = -k_s S_m z/ε0 (σ_i - σ_j)."""
    tpl = sphere_template(R, RHO, a_sp=A_SP, work_function=PHI_P)
    q0 = np.array([3e-13, -1e-13])
    sc = Scene(
        templates=[tpl],
        body_template=np.array([0, 0]),
        position=np.array([[0.0, 0.0, 0.0], [2 * R + 1e-7, 0.0, 0.0]]),
        quaternion=np.array([[1.0, 0, 0, 0]] * 2),
        velocity=np.array([[V0 / 2, 0, 0], [-V0 / 2, 0, 0]]),
        timestep=2e-7,
        gravity=(0.0, 0.0, 0.0),
        charge=ChargeModel(k_s=1e-3),
        charge_initial=q0,
        **_tables(),
    )
    sim = Simulation(sc)
    deepest, inside = 0.0, False
    while True:
        sim.step()
        gap = sim.xcm[1, 0] - sim.xcm[0, 0] - 2 * R
        if gap < 0:
            inside, deepest = True, max(deepest, -gap)
        elif inside:
            break
    area = math.pi * (R / 2) * deepest
    dq = float(pair_transfer(q0[0], A_SP, 0.0, q0[1], A_SP, 0.0, area, 1e-3, 260e-9))
    assert dq < 0.0
    assert sim.tracker.q == pytest.approx(q0 + np.array([dq, -dq]), rel=1e-12, abs=0)
    assert sim.tracker.q.sum() == pytest.approx(q0.sum(), rel=1e-14, abs=0)
    assert sim.tracker.total_pair_collisions == 1
    assert np.array_equal(sim.tracker.n_pair, [1.0, 1.0])
    expected_gain = 1e-3 * area * 260e-9 / EPSILON_0 * 2.0 / A_SP
    assert sim.tracker.gain_max == pytest.approx(expected_gain, rel=1e-12, abs=0)


def test_charge_is_conserved_in_a_box_of_clumps():
    """Three-sphere clumps tumbling in a closed box: Σq_particles + q_wall = 0,
    and primary spheres of one body end with different charges."""
    box = trimesh.creation.box(extents=(10 * R, 10 * R, 10 * R))
    wall = WallMesh(
        vertices=np.asarray(box.vertices),
        faces=np.asarray(box.faces),
        atom_type=2,
        work_function=PHI_W,
    )
    offsets = np.array([[-1.3 * R, 0.0, 0.0], [0.0, 0.4 * R, 0.0], [1.3 * R, -0.2 * R, 0.3 * R]])
    mass = 3 * 4.0 / 3.0 * math.pi * R**3 * RHO
    tpl = BodyTemplate(
        offsets=offsets,
        radii=np.full(3, R),
        mass=mass,
        principal_moments=np.array([1.0e-12, 3.0e-12, 3.4e-12]),
        atom_type=1,
        a_sp=A_SP,
        work_function=PHI_P,
    )
    rng = np.random.default_rng(7)
    pos = np.array([[-2.2, -2.2, -2.2], [2.2, 2.2, -2.2], [-2.2, 2.2, 2.2], [2.2, -2.2, 2.2]]) * R
    q = rng.normal(size=(4, 4))
    sc = Scene(
        templates=[tpl],
        body_template=np.zeros(4, dtype=np.int64),
        position=pos,
        quaternion=q / np.linalg.norm(q, axis=1)[:, None],
        velocity=rng.normal(0, 1.0, (4, 3)),
        omega=rng.normal(0, 100, (4, 3)),
        walls=[wall],
        timestep=1e-6,
        charge=ChargeModel(k_s=5e-4),
        **_tables(0.7, 0.3),
    )
    sim = Simulation(sc)
    assert np.abs(sim.x).max() < 4 * R  # no initial overlap with the walls
    sim.step(5000)
    tr = sim.tracker
    assert tr.total_wall_collisions > 10
    scale = np.abs(tr.q).max()
    assert abs(tr.q.sum() + tr.wall_charge.sum()) <= 1e-12 * scale * tr.q.size
    assert np.ptp(tr.q.reshape(4, 3), axis=1).min() > 0.0
    # all bodies are still inside the box
    assert np.abs(sim.x).max() < 5 * R
