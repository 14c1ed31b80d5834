"""Hertz impacts of the reference DEM against the closed-form Hertz solution."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.physics.hertz import (
    effective_mass,
    effective_modulus,
    effective_radius,
    hertz_contact_time,
    hertz_max_overlap,
)
from tribodem.refdem import Material, Scene, Simulation
from tribodem.refdem.builders import plane_wall, sphere_template

R = 1.0e-3  # sphere radius [m]
RHO = 2500.0  # density [kg/m³]
E = 1.0e7  # Young's modulus [Pa]
NU = 0.3
V0 = 0.5  # impact speed [m/s]


def _scene(e: float, walls: bool, friction: float = 0.0, dt: float = 2e-7) -> Scene:
    tpl = sphere_template(R, RHO)
    tables = {(1, 1): e, (1, 2): e, (2, 2): e}
    fr = {(1, 1): friction, (1, 2): friction, (2, 2): friction}
    common = dict(
        materials={1: Material(E, NU), 2: Material(E, NU)},
        restitution=tables,
        friction=fr,
        timestep=dt,
        gravity=(0.0, 0.0, 0.0),
    )
    if walls:
        return Scene(
            templates=[tpl],
            body_template=np.array([0]),
            position=np.array([[1e-4, 2e-4, R + 1e-7]]),
            quaternion=np.array([[1.0, 0, 0, 0]]),
            velocity=np.array([[0.0, 0.0, -V0]]),
            walls=[plane_wall(5e-3)],
            **common,
        )
    return Scene(
        templates=[tpl],
        body_template=np.array([0, 0]),
        position=np.array([[0.0, 0.0, 0.0], [2 * R + 1e-7, 0.0, 0.0]]),
        quaternion=np.array([[1.0, 0, 0, 0]] * 2),
        velocity=np.array([[V0 / 2, 0.0, 0.0], [-V0 / 2, 0.0, 0.0]]),
        **common,
    )


def _run_impact(sim: Simulation, gap) -> tuple[float, float]:
    """Step until the contact ends; return (largest overlap, contact duration)."""
    max_overlap, t_in, steps = 0.0, 0, 0
    while steps < 20000:
        sim.step()
        steps += 1
        g = gap(sim)
        if g < 0.0:
            t_in += 1
            max_overlap = max(max_overlap, -g)
        elif t_in:
            break
    return max_overlap, t_in * sim.dt


@pytest.mark.parametrize("walls", [True, False], ids=["wall", "pair"])
def test_elastic_impact_matches_hertz(walls):
    sim = Simulation(_scene(1.0, walls))
    m = sim.mass[0]
    if walls:
        m_eff, r_eff, e_eff = m, R, effective_modulus(E, NU, E, NU)

        def gap(s):
            return s.xcm[0, 2] - R
    else:
        m_eff, r_eff = effective_mass(m, m), effective_radius(R, R)
        e_eff = effective_modulus(E, NU, E, NU)

        def gap(s):
            return s.xcm[1, 0] - s.xcm[0, 0] - 2 * R

    overlap, duration = _run_impact(sim, gap)
    # dt is ~1/1300 of the contact time: sampling and O(dt²) errors are < 1e-4
    assert overlap == pytest.approx(hertz_max_overlap(m_eff, V0, e_eff, r_eff), rel=2e-3, abs=0)
    assert duration == pytest.approx(
        hertz_contact_time(m_eff, V0, e_eff, r_eff), abs=2 * sim.dt, rel=2e-3
    )
    # e = 1: all kinetic energy comes back
    trans, rot = sim.kinetic_energy()
    ke0 = 0.5 * m * V0**2 if walls else 2 * 0.5 * m * (V0 / 2) ** 2
    assert trans + rot == pytest.approx(ke0, rel=1e-6, abs=0)


@pytest.mark.parametrize("e", [0.3, 0.6, 0.9])
def test_restitution_of_liggghts_damping(e):
    """LIGGGHTS' β = ln e/√(ln²e + π²) with √(5/6)-scaled Hertz damping returns
    the input e to within 1 % at any speed (Antypov & Elliott 2011 give the
    small deviation of the nonlinear dashpot)."""
    sim = Simulation(_scene(e, True))
    _run_impact(sim, lambda s: s.xcm[0, 2] - R)
    for _ in range(20):
        sim.step()
    assert sim.vcm[0, 2] / V0 == pytest.approx(e, rel=1e-2, abs=0)


def test_oblique_impact_respects_coulomb_limit():
    """A fast spin-free oblique impact with μ = 0.1 slides throughout: the
    tangential impulse is μ times the normal impulse (Coulomb limit)."""
    sc = _scene(1.0, True, friction=0.1)
    sc.velocity = np.array([[2.0, 0.0, -V0]])
    sim = Simulation(sc)
    _run_impact(sim, lambda s: s.xcm[0, 2] - R)
    m = sim.mass[0]
    normal_impulse = m * (sim.vcm[0, 2] + V0)
    tangential_impulse = m * (2.0 - sim.vcm[0, 0])
    assert tangential_impulse == pytest.approx(0.1 * normal_impulse, rel=1e-3, abs=0)
    # friction acts along -x at the contact radius c = R - δ/2 below the centre
    # (LIGGGHTS' lever arm): torque (0, c F_t, 0), so R (1 - δ_max/2R) ≤ I ω_y / J_t ≤ R
    moment = 0.4 * m * R * R
    arm = sim.omega[0, 1] * moment / tangential_impulse
    dmax = hertz_max_overlap(m, V0, effective_modulus(E, NU, E, NU), R)
    assert R - 0.5 * dmax <= arm <= R


def test_hertz_max_overlap_formula_is_energy_balance():
    """Independent check of the reference formula: ∫F dδ = ½ m v² at δ_max."""
    m, es = 1e-5, 5e6
    dmax = hertz_max_overlap(m, V0, es, R)
    work = 4.0 / 3.0 * es * math.sqrt(R) * dmax**2.5 / 2.5
    assert work == pytest.approx(0.5 * m * V0 * V0, rel=1e-12, abs=0)
