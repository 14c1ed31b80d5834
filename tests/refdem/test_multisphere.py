"""Rigid multi-sphere dynamics of the reference DEM against analytic results."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.physics.hertz import effective_modulus
from tribodem.refdem import BodyTemplate, Material, Scene, Simulation
from tribodem.refdem.builders import plane_wall
from tribodem.refdem.rigid import quat_to_matrix

E, NU, RHO = 1.0e7, 0.3, 1000.0
R = 1.0e-3


def _tables(e: float, mu: float) -> dict:
    return dict(
        materials={1: Material(E, NU), 2: Material(E, NU)},
        restitution={(1, 1): e, (1, 2): e, (2, 2): e},
        friction={(1, 1): mu, (1, 2): mu, (2, 2): mu},
    )


def _clump(moments, offsets) -> BodyTemplate:
    offsets = np.asarray(offsets, dtype=float)
    mass = len(offsets) * 4.0 / 3.0 * math.pi * R**3 * RHO
    return BodyTemplate(
        offsets=offsets,
        radii=np.full(len(offsets), R),
        mass=mass,
        principal_moments=np.asarray(moments, dtype=float),
        atom_type=1,
    )


def test_torque_free_symmetric_top_precesses_at_euler_rate():
    """I1 = I2 ≠ I3, no contacts: in the body frame ω precesses about e3 at
    Ω = (I3 - I1)/I1 ω3 (Euler's equations); L, ω3 and the energy stay constant."""
    i1, i3 = 2.0e-12, 3.2e-12
    tpl = _clump([i1, i1, i3], [[0.0, 0.0, 0.0]])
    w0 = np.array([[30.0, 0.0, 50.0]])
    dt = 2e-5
    sim = Simulation(
        Scene(
            templates=[tpl],
            body_template=np.array([0]),
            position=np.zeros((1, 3)),
            quaternion=np.array([[1.0, 0, 0, 0]]),
            omega=w0,
            timestep=dt,
            gravity=(0.0, 0.0, 0.0),
            **_tables(1.0, 0.0),
        )
    )
    l0 = sim.angmom.copy()
    ke0 = sim.kinetic_energy()[1]
    nsteps = 2000
    sim.step(nsteps)
    wb = sim.rot[0].T @ sim.omega[0]
    rate = (i3 - i1) / i1 * 50.0
    expected = rate * nsteps * dt  # body-frame ω turns by +Ω t from the x axis
    angle = math.atan2(wb[1], wb[0])
    assert np.allclose(sim.angmom, l0, rtol=0, atol=1e-24)
    assert wb[2] == pytest.approx(50.0, rel=1e-6, abs=0)
    assert math.hypot(wb[0], wb[1]) == pytest.approx(30.0, rel=1e-6, abs=0)
    assert (angle - expected + math.pi) % (2 * math.pi) - math.pi == pytest.approx(0.0, abs=1e-4)
    assert sim.kinetic_energy()[1] == pytest.approx(ke0, rel=1e-6, abs=0)


def test_elastic_frictionless_clump_collision_conserves_energy_and_momenta():
    """Two asymmetric 3-sphere clumps collide off-centre with e = 1 and μ = 0:
    linear and angular momentum (about the origin) are conserved to round-off,
    kinetic energy to the O(dt²) error of velocity Verlet."""
    tpl = _clump(
        [1.1e-12, 2.3e-12, 2.9e-12],
        [[-1.2 * R, 0.1 * R, 0.0], [0.3 * R, -0.4 * R, 0.2 * R], [1.0 * R, 0.5 * R, -0.3 * R]],
    )
    q1 = np.array([1.0, 0.2, -0.3, 0.1])
    q2 = np.array([0.7, -0.1, 0.5, 0.4])
    q = np.array([q1 / np.linalg.norm(q1), q2 / np.linalg.norm(q2)])
    sc = Scene(
        templates=[tpl],
        body_template=np.array([0, 0]),
        position=np.array([[0.0, 0.0, 0.0], [3.1 * R, 0.9 * R, -0.4 * R]]),
        quaternion=q,
        velocity=np.array([[0.5, 0.0, 0.0], [-0.5, 0.05, 0.0]]),
        omega=np.array([[0.0, 20.0, -10.0], [15.0, 0.0, 5.0]]),
        timestep=2e-7,
        gravity=(0.0, 0.0, 0.0),
        **_tables(1.0, 0.0),
    )
    sim = Simulation(sc)

    def momenta(s):
        p = (s.mass[:, None] * s.vcm).sum(axis=0)
        lz = (np.cross(s.xcm, s.mass[:, None] * s.vcm) + s.angmom).sum(axis=0)
        return p, lz

    p0, l0 = momenta(sim)
    ke0 = sum(sim.kinetic_energy())
    sim.step(4000)
    p1, l1 = momenta(sim)
    # the bodies must have exchanged momentum: the collision happened
    assert abs(sim.vcm[0, 0] - 0.5) > 0.05
    assert np.allclose(p1, p0, rtol=0, atol=1e-12 * np.abs(p0).max())
    assert np.allclose(l1, l0, rtol=0, atol=1e-9 * np.abs(l0).max())
    assert sum(sim.kinetic_energy()) == pytest.approx(ke0, rel=1e-6, abs=0)


def test_tetrahedral_clump_settles_at_hertz_static_height():
    """A regular 4-sphere tetrahedron dropped on a plane comes to rest on a face:
    each lower sphere carries M g / 3, so the centre of mass sits at
    r - δ_s + h/4 with δ_s = (3 M g / (3 · 4 E* √r))^(2/3) and h = a √(2/3)."""
    a = 2.0 * R
    base = np.array(
        [
            [0.0, 0.0, 0.0],
            [a, 0.0, 0.0],
            [a / 2, a * math.sqrt(3) / 2, 0.0],
            [a / 2, a * math.sqrt(3) / 6, a * math.sqrt(2.0 / 3.0)],
        ]
    )
    offsets = base - base.mean(axis=0)
    m = 4 * 4.0 / 3.0 * math.pi * R**3 * RHO
    # isotropic: Σ 2/5 m_s r² + (2/3) Σ m_s |c_s|², circumradius |c_s|² = 3a²/8
    moment = 4 * 0.4 * (m / 4) * R * R + (m / 4) * a * a
    tpl = BodyTemplate(
        offsets=offsets,
        radii=np.full(4, R),
        mass=m,
        principal_moments=np.full(3, moment),
        atom_type=1,
    )
    tilt = np.array([math.cos(0.01), math.sin(0.01), 0.0, 0.0])
    h = a * math.sqrt(2.0 / 3.0)
    z0 = R + h / 4 + 0.01 * R
    sc = Scene(
        templates=[tpl],
        body_template=np.array([0]),
        position=np.array([[0.0, 0.0, z0]]),
        quaternion=tilt[None, :],
        walls=[plane_wall(4 * R, divisions=3)],
        timestep=2e-6,
        **_tables(0.2, 0.5),
    )
    sim = Simulation(sc)
    sim.step(12000)
    e_eff = effective_modulus(E, NU, E, NU)
    delta = (3.0 * m * 9.81 / 3.0 / (4.0 * e_eff * math.sqrt(R))) ** (2.0 / 3.0)
    assert np.abs(sim.vcm).max() < 1e-6
    assert sim.xcm[0, 2] == pytest.approx(R - delta + h / 4, abs=0.01 * delta)
    # resting on a face: body z axis points up (or the tetrahedron would roll)
    down = quat_to_matrix(sim.quat)[0] @ (offsets[3] - offsets[:3].mean(axis=0))
    assert down[2] / np.linalg.norm(down) == pytest.approx(1.0, abs=1e-3)
