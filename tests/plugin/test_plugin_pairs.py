"""Sphere-sphere charging between two multisphere bodies (docs/model.md)."""

from __future__ import annotations

import math

import pytest
from plugin_decks import read_last_dump, two_body_deck

from tribodem.engine import run_deck
from tribodem.physics import charge as charge_law
from tribodem.physics import hertz

pytestmark = pytest.mark.liggghts

RADIUS = 1e-4  # primary sphere radius [m]
VELOCITY = 0.5  # speed of each body, head-on [m/s]
Q0 = 1e-13  # initial charge of atom 1 [C]
K_S = 0.005  # [C m^-2 V^-1], keeps the pair gain near 0.36
A_SP = 6.3e-8  # [m^2]


def test_two_bodies_equalise_and_own_spheres_never_exchange(tmp_path, driver):
    e_eff = hertz.effective_modulus(8.7e9, 0.3, 8.7e9, 0.3)
    mass = 1500.0 * 2.0 * 4.0 / 3.0 * math.pi * RADIUS**3
    r_eff = hertz.effective_radius(RADIUS, RADIUS)
    overlap = hertz.hertz_max_overlap(0.5 * mass, 2.0 * VELOCITY, e_eff, r_eff)
    area = hertz.hertz_contact_area(r_eff, overlap)
    g = float(charge_law.pair_gain(K_S, area, 260e-9, A_SP, A_SP))
    dt = 0.05 * hertz.rayleigh_time(RADIUS, 1500.0, 8.7e9, 0.3)
    case = two_body_deck(
        tmp_path, RADIUS, VELOCITY, Q0, K_S, A_SP, steps=6000, gap=2 * overlap, timestep=dt
    )
    run_deck(case["deck"], nprocs=1, driver=driver)
    atoms = read_last_dump(tmp_path / "post")
    q = {i: atoms[i]["f_tribo[1]"] for i in atoms}
    n = atoms[1]["f_tribo[3]"]
    print(f"pair gain g = {g:.6f} (Hertz, m* = M/2, R* = r/2, v = {2 * VELOCITY} m/s)")
    print(f"after {n:.0f} collisions: q = {q}")
    assert n >= 5
    assert atoms[4]["f_tribo[3]"] == n
    # the back spheres touch only their own front sphere (and non-charging plates)
    assert q[2] == 0.0 and q[3] == 0.0
    assert atoms[2]["f_tribo[3]"] == 0 and atoms[3]["f_tribo[3]"] == 0
    # conservation and geometric equalisation of the charge densities
    assert q[1] + q[4] == pytest.approx(Q0, rel=1e-12, abs=0)
    ratio = (q[1] - q[4]) / Q0
    print(f"(q1 - q4)/q0 = {ratio:.6e}, (1-g)^n = {(1 - g) ** n:.6e}")
    assert ratio == pytest.approx((1.0 - g) ** n, rel=5e-3, abs=0)
    assert 0.0 < ratio < 0.1
