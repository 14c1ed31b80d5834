"""``ChargeModel.contact_radius`` in the reference DEM (docs/model.md#contact-radius-of-the-
fresh-area-law): the factor helper, a sphere rolling on a plate with rho = 2R charges
2^(4/3) times as fast per distance as with rho = R, rho == R is bit-identical to no
contact radius, the collision law refuses it, and ``scene_from_case`` passes D_v/2."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from tribodem.constants import EPSILON_0
from tribodem.errors import EngineError
from tribodem.refdem import ChargeModel, Material, Scene, Simulation
from tribodem.refdem.builders import plane_wall, sphere_template
from tribodem.refdem.charge_inputs import contact_radii, contact_radius_factor
from tribodem.refdem.charging import ChargeTracker
from tribodem.refdem.rigid import normalize

R = 1.0e-4  # sphere radius [m]
DENSITY = 1500.0  # [kg/m³]
E_P, E_W, NU = 8.7e9, 2.1e11, 0.3  # real moduli of particle and wall [Pa], Poisson [-]
PHI_P, PHI_W = 4.52, 4.70  # work functions [V]
GAP, XI = 130e-9, 2.0
A_SP = 4.0 * math.pi * R * R
Q_INF = EPSILON_0 * (PHI_W - PHI_P) / (XI * GAP) * A_SP  # equilibrium charge [C]
SCALE = 1e-3  # stiffness scale of the rolling runs
V_ROLL, L_ROLL = 0.5, 1.0e-3  # rolling speed [m/s], distance compared [m]
MASS = DENSITY * 4.0 / 3.0 * math.pi * R**3  # [kg]


def test_factor_is_exactly_one_for_equal_radii_and_the_cube_root_otherwise():
    f = contact_radius_factor(np.array([R, 2.0 * R, 0.5 * R]), np.array([R, R, R]))
    assert f[0] == 1.0
    assert f[1] == pytest.approx(2.0 ** (1.0 / 3.0), rel=1e-15)
    assert f[2] == pytest.approx(0.5 ** (1.0 / 3.0), rel=1e-15)


def test_per_type_radii_replace_only_their_type_and_zero_keeps_the_own_radius():
    radius = np.array([1e-4, 2e-4, 3e-4])
    types = np.array([1, 2, 3])
    rho = contact_radii(radius, types, {1: 5e-4, 2: 0.0})
    assert rho.tolist() == [5e-4, 2e-4, 3e-4]
    assert contact_radii(radius, types, None).tolist() == radius.tolist()


def _scene(contact_radius: dict[int, float] | None, law: str = "fresh_area") -> Scene:
    """One sphere rolling without slip on a plate at its static overlap (E × SCALE)."""
    e_p = SCALE * E_P
    g = e_p / (2.0 * (1.0 + NU))
    t_ray = math.pi * R * math.sqrt(DENSITY / g) / (0.1631 * NU + 0.8766)
    e_sim = 1.0 / ((1 - NU**2) / e_p + (1 - NU**2) / (SCALE * E_W))
    overlap = (3.0 * MASS * 9.81 / (4.0 * e_sim * math.sqrt(R))) ** (2.0 / 3.0)
    return Scene(
        templates=[sphere_template(R, DENSITY, a_sp=A_SP, work_function=PHI_P)],
        body_template=np.array([0]),
        position=np.array([[0.0, 0.0, R - overlap]]),
        quaternion=normalize(np.array([[0.3, 0.5, -0.2, 0.7]])),
        velocity=np.array([[V_ROLL, 0.0, 0.0]]),
        omega=np.array([[0.0, V_ROLL / R, 0.0]]),
        walls=[plane_wall(2e-2, work_function=PHI_W)],
        timestep=0.2 * t_ray,
        materials={1: Material(e_p, NU), 2: Material(SCALE * E_W, NU)},
        restitution={(1, 1): 0.5, (1, 2): 0.5, (2, 2): 0.5},
        friction={(1, 1): 0.5, (1, 2): 0.5, (2, 2): 0.5},
        gravity=(0.0, 0.0, -9.81),
        charge=ChargeModel(
            k_s=0.005,
            gap_wall=GAP,
            image_factor=XI,
            stiffness_correction="impact",
            youngs_real={1: E_P, 2: E_W},
            law=law,  # type: ignore[arg-type]
            contact_radius=contact_radius,
        ),
    )


@functools.cache
def _roll(rho: float | None) -> tuple[float, float, tuple[float, ...]]:
    """(q at L_ROLL [C], q after the first step [C], every step's charge) of the rolling
    sphere with contact radius ``rho`` [m] (None: none given)."""
    sim = Simulation(_scene(None if rho is None else {1: rho}))
    xs, qs = [0.0], [0.0]
    while sim.xcm[0, 0] < 1.1 * L_ROLL:
        sim.step()
        xs.append(float(sim.xcm[0, 0]))
        qs.append(float(sim.tracker.q[0]))
    return float(np.interp(L_ROLL, xs, qs)), qs[1], tuple(qs)


def _rate(rho: float | None) -> float:
    """Charging rate per distance rolled, ln((q∞ − q_1)/(q∞ − q_L))/L [1/m]."""
    q, q1, _ = _roll(rho)
    return math.log((Q_INF - q1) / (Q_INF - q)) / L_ROLL


def test_rolling_with_twice_the_radius_charges_2_to_the_4_3_per_distance():
    """a ∝ ρ^(1/3) and travel ρ |Δn̂| ∝ ρ: the rate per distance rolled × 2^(4/3) within 1 %."""
    ratio = _rate(2.0 * R) / _rate(None)
    print(f"rate {_rate(None):.6e} 1/m (rho = R), ratio {ratio:.6f}, 2^(4/3) = {2 ** (4 / 3):.6f}")
    assert ratio == pytest.approx(2.0 ** (4.0 / 3.0), rel=0.01)


def test_rho_equal_to_the_radius_is_bit_identical_to_none():
    assert _roll(R)[2] == _roll(None)[2]
    assert _roll(None)[0] > 0.0


def test_the_collision_law_refuses_a_contact_radius():
    model = ChargeModel(k_s=0.02, law="collision", contact_radius={1: R})
    with pytest.raises(EngineError, match="contact_radius belongs to law 'fresh_area'"):
        ChargeTracker(model, np.array([A_SP]), np.array([PHI_P]), np.array([PHI_W]))
