"""A sphere between two opposite plates: the rolling renewal's zero wall normal in the
reference DEM (the rule of ``fix tribocharge``, docs/refdem.md).

Centred in a slot, a sphere touches both plates of one mesh with the same overlap; the
overlap-weighted mean of its contact normals cancels. Such a step makes no rolling
update (no NaN in the state, no renewal); the next step with a defined normal starts
the contact's rolled length afresh. The numbers of the tracker test are those of
``tests/plugin/test_plugin_slot.py``, so both engines give the same renewal count.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.physics.charge import equilibrium_charge_density, transfer_gain, wall_transfer
from tribodem.refdem import ChargeModel, Material, Scene, Simulation, WallMesh
from tribodem.refdem.builders import plane_wall, sphere_template
from tribodem.refdem.charging import NORMAL_CANCEL, ChargeTracker, mean_wall_normal

PHI_P, PHI_W = 4.52, 4.70  # [V]
GAP, XI = 130e-9, 2.0  # [m], [1]
K_S, A_SP = 0.02, 5.03e-7  # [C m^-2 V^-1], [m^2]
R = 2e-4  # sphere radius [m]
DT = 1e-7  # [s]
SPIN = 5000.0  # [rad/s]
FACTOR = 0.5
STEPS_PER_RENEWAL = 37.3
OVERLAP_SHIFTED = (STEPS_PER_RENEWAL * R * SPIN * DT / (2.0 * FACTOR)) ** 2 / R
OVERLAP = OVERLAP_SHIFTED / 2.5  # centred [m]
HALF_GAP = R - OVERLAP  # plates at z = +-HALF_GAP [m]
SHIFT = 1.5 * OVERLAP  # up: the upper plate only [m]
N_CENTRED, N_SHIFTED = 1000, 1000


def test_mean_wall_normal_is_zero_where_the_facet_normals_cancel():
    nsum = np.array(
        [
            [0.0, 0.0, 0.0],  # two opposite facets, exactly
            [1e-30, 0.0, 0.0],  # cancelled to round-off
            [0.0, 3.0e-8, 4.0e-8],  # one facet (or a wedge)
            [np.nan, 0.0, 0.0],
        ]
    )
    weight = np.array([2e-8, 2e-8, 5e-8, 1e-8])
    n = mean_wall_normal(nsum, weight)
    assert np.array_equal(n[[0, 1, 3]], np.zeros((3, 3)))
    assert np.array_equal(n[2], [0.0, 0.6, 0.8])
    # the threshold: |sum| above NORMAL_CANCEL of the weights gives a direction
    edge = mean_wall_normal(np.array([[2.0 * NORMAL_CANCEL * 2e-8, 0.0, 0.0]]), weight[:1])
    assert np.array_equal(edge, [[1.0, 0.0, 0.0]])


def _tracker() -> ChargeTracker:
    model = ChargeModel(k_s=K_S, gap_wall=GAP, image_factor=XI, rolling_renewal=FACTOR)
    return ChargeTracker(model, np.array([A_SP]), np.array([PHI_P]), np.array([PHI_W]), dt=DT)


def _step(tr, area, overlap, normal, omega) -> None:
    tr.begin_step()
    if area > 0.0:
        tr.walls(
            0,
            np.array([0]),
            np.array([area]),
            np.array([overlap]),
            normal[None, :],
            omega[None, :],
            np.array([R]),
        )
    else:
        tr.walls(0, np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0))
    tr.end_step()


def test_centred_contact_waits_and_then_renews_as_a_fresh_contact():
    """The plugin test's sequence: N centred steps (no normal), N steps against the upper
    plate only (normal +z), separation. floor((N - 1)/ceil(37.3)) renewals, then
    q = q_inf (1 - (1 - g)^(k + 1)) with the shifted contact's S for every transfer."""
    tr = _tracker()
    omega = np.array([0.0, SPIN, 0.0])
    overlap1 = R - HALF_GAP
    area1 = math.pi * R * overlap1
    no_normal = mean_wall_normal(np.zeros((1, 3)), np.array([2.0 * overlap1]))[0]
    for _ in range(N_CENTRED):
        _step(tr, area1, overlap1, no_normal, omega)
    assert np.isfinite(tr.wall_normal).all() and np.isfinite(tr.wall_rolled).all()
    assert not tr.wall_normal.any() and tr.wall_rolled[0, 0] == 0.0
    assert tr.total_wall_renewals == 0 and tr.total_wall_collisions == 0 and tr.q[0] == 0.0
    assert tr.wall_area[0, 0] == area1  # the collision goes on

    overlap2 = R - (HALF_GAP - SHIFT)
    area2 = math.pi * R * overlap2
    for _ in range(N_SHIFTED):
        _step(tr, area2, overlap2, np.array([0.0, 0.0, 1.0]), omega)
    _step(tr, 0.0, 0.0, no_normal, omega)  # separation
    k = math.floor((N_SHIFTED - 1) / math.ceil(STEPS_PER_RENEWAL))
    g = float(transfer_gain(K_S, area2, GAP, XI, A_SP))
    q_inf = float(equilibrium_charge_density(PHI_W - PHI_P, GAP, XI)) * A_SP
    q = q_inf * (1.0 - (1.0 - g) ** (k + 1))
    print(f"renewals {tr.total_wall_renewals} (expected {k}), q {tr.q[0]:.15e} C ({q:.15e} C)")
    assert k >= 20
    assert tr.total_wall_renewals == k and tr.total_wall_collisions == k + 1
    assert tr.q[0] == pytest.approx(q, rel=1e-12, abs=0)
    assert tr.wall_charge[0] == pytest.approx(-tr.q[0], rel=1e-14, abs=0)
    # separated: the state is cleared for the next collision
    assert not tr.wall_normal.any() and tr.wall_rolled[0, 0] == 0.0


def _slot(speed: float, spin: tuple[float, float, float]) -> Simulation:
    """The centred sphere sliding along +x between two 2 mm square plates of ONE mesh at
    z = +-HALF_GAP, no gravity, no friction: the two contact forces cancel exactly, so it
    stays at z = 0 until it slides off the plates' ends at x = 1 mm."""
    lower, upper = plane_wall(1e-3, -HALF_GAP), plane_wall(1e-3, HALF_GAP)
    slot = WallMesh(
        vertices=np.vstack([lower.vertices, upper.vertices]),
        faces=np.vstack([lower.faces, upper.faces + lower.vertices.shape[0]]),
        atom_type=2,
        work_function=PHI_W,
    )
    return Simulation(
        Scene(
            templates=[sphere_template(R, 1500.0, a_sp=A_SP, work_function=PHI_P)],
            body_template=np.array([0]),
            position=np.array([[-0.9e-3, 0.0, 0.0]]),
            quaternion=np.array([[1.0, 0.0, 0.0, 0.0]]),
            velocity=np.array([[speed, 0.0, 0.0]]),
            omega=np.array([spin]),
            walls=[slot],
            gravity=(0.0, 0.0, 0.0),
            timestep=DT,
            charge=ChargeModel(k_s=K_S, gap_wall=GAP, image_factor=XI, rolling_renewal=FACTOR),
            materials={1: Material(8.7e9, 0.3), 2: Material(2.1e11, 0.3)},
            restitution={(1, 1): 0.9, (1, 2): 0.9, (2, 2): 0.9},
            friction={(1, 1): 0.0, (1, 2): 0.0, (2, 2): 0.0},
        ),
        skin=0.25 * R,
    )


def test_engine_slides_a_sphere_through_a_slot_without_nan_and_charges_once():
    """Spinning about its direction of motion (x): while centred no normal (no rolling
    update); over the plates' end the mean normal is +x, parallel to omega (no travel).
    One collision, no renewal, q = k_s S dV of S = pi R (R - HALF_GAP), from zero."""
    sim = _slot(2.0, (SPIN, 0.0, 0.0))
    tr = sim.tracker
    assert tr is not None
    touching = 0
    for _ in range(20000):
        sim.step(1)
        assert np.isfinite(tr.wall_normal).all() and np.isfinite(tr.wall_rolled).all()
        assert np.isfinite(tr.q).all()
        if tr.wall_area[0, 0] > 0.0:
            touching += 1
            if sim.x[0, 0] < 0.9e-3:  # on the faces: centred, no normal stored
                assert sim.x[0, 2] == 0.0 and not tr.wall_normal.any()
        elif tr.total_wall_collisions:
            break
    area = math.pi * R * (R - HALF_GAP)
    dq = float(wall_transfer(0.0, A_SP, area, K_S, PHI_W - PHI_P, GAP, XI))
    print(f"{touching} touching steps, x = {sim.x[0, 0]:.4e} m: q = {tr.q[0]:.15e} C ({dq:.15e})")
    assert touching > 9000  # about 1.9 mm at 2 m/s, dt = 0.1 us
    assert tr.total_wall_collisions == 1 and tr.total_wall_renewals == 0
    assert tr.last_area[0] == pytest.approx(area, rel=1e-12, abs=0)
    assert tr.q[0] == pytest.approx(dq, rel=1e-12, abs=0)
    assert tr.wall_charge[0] == -tr.q[0]
