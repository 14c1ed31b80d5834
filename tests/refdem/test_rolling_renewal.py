"""Rolling renewal of enduring contacts in the reference DEM.

The tracker is driven directly with prescribed normals, angular velocities and areas
(a sphere rolling on a plate, sliding on it, two spheres rolling on each other), and
the engine is checked on a ball rolling down an incline against its own trajectory.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from tribodem.constants import EPSILON_0
from tribodem.physics.charge import equilibrium_charge_density, pair_gain, transfer_gain
from tribodem.refdem import BodyTemplate, ChargeModel, Material, Scene, Simulation, WallMesh
from tribodem.refdem.builders import plane_wall, sphere_template
from tribodem.refdem.charging import ChargeTracker
from tribodem.refdem.rigid import quat_to_matrix
from tribodem.tribo_columns import GLOBAL_INDEX, MESH_CHARGE_OFFSET, global_size

PHI_P, PHI_W = 4.52, 4.70
GAP_W, GAP_P, XI = 130e-9, 260e-9, 2.0


def _rotation(seed: int) -> np.ndarray:
    """A random proper rotation (3, 3), so no test relies on axis-aligned vectors."""
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _wall_tracker(k_s: float, f: float, dt: float, a_sp: float) -> ChargeTracker:
    model = ChargeModel(k_s=k_s, gap_wall=GAP_W, image_factor=XI, rolling_renewal=f)
    return ChargeTracker(model, np.array([a_sp]), np.array([PHI_P]), np.array([PHI_W]), dt=dt)


def _wall_step(tr, touching, area, overlap, normal, omega, radius) -> None:
    tr.begin_step()
    if touching:
        tr.walls(
            0,
            np.array([0]),
            np.array([area]),
            np.array([overlap]),
            normal[None, :],
            omega[None, :],
            np.array([radius]),
        )
    else:
        tr.walls(0, np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0))
    tr.end_step()


# rolling on a plate: R = 0.1 mm, δ = 0.1 µm (a = √(R δ) = 3.16 µm), v = 0.5 m/s, dt = 1 µs
R_ROLL, DELTA, V_ROLL, DT = 1.0e-4, 1.0e-7, 0.5, 1.0e-6
A_ROLL = math.sqrt(R_ROLL * DELTA)
STEP_TRAVEL = V_ROLL * DT  # surface rolled through the contact per step [m]


@pytest.mark.parametrize(
    "factor",
    [
        # F 2a just under 13 steps' travel: the continuum count floor(v T / (F 2a)) is exact
        (13.0 - 1e-6) * STEP_TRAVEL / (2.0 * A_ROLL),
        # F = 1: 2a = 12.65 steps' travel; L restarts from 0 at each renewal, so 13 steps each
        1.0,
    ],
)
def test_sphere_rolling_on_a_plate_renews_every_F_contact_diameters(factor):
    """Rolling without slip at constant overlap: floor(N / ceil(F 2a / (v dt))) renewals
    over N steps of persisting contact (= floor(v T / (F 2a)) when F 2a is a whole
    number of steps' travel), +1 at separation; q_k = q∞ (1 - (1 - g)^k) to 1e-12."""
    rot = _rotation(1)
    area = math.pi * R_ROLL * DELTA
    a_sp = 4.0 * math.pi * R_ROLL**2
    normal = rot @ np.array([0.0, 0.0, -1.0])  # centre -> contact point (plate below)
    omega = rot @ np.array([0.0, V_ROLL / R_ROLL, 0.0])  # rolling towards +x
    k_s = 2e-3
    g = float(transfer_gain(k_s, area, GAP_W, XI, a_sp))
    assert 0.01 < g < 0.2
    q_inf = a_sp * float(equilibrium_charge_density(PHI_W - PHI_P, GAP_W, XI))
    tr = _wall_tracker(k_s, factor, DT, a_sp)

    nsteps = 13 * 31 + 7  # steps after the first touch
    per_renewal = math.ceil(factor * 2.0 * A_ROLL / STEP_TRAVEL)
    expected = nsteps // per_renewal
    if factor < 1.0:
        assert expected == math.floor(nsteps * DT * V_ROLL / (factor * 2.0 * A_ROLL))
    since = 0
    for step in range(nsteps + 1):
        _wall_step(tr, True, area, DELTA, normal, omega, R_ROLL)
        done = tr.total_wall_collisions
        assert done == (step // per_renewal if step else 0)
        since = 0 if step == 0 or step % per_renewal == 0 else since + 1
        assert tr.wall_rolled[0, 0] == pytest.approx(since * STEP_TRAVEL, rel=1e-12, abs=0)
        assert tr.q[0] == pytest.approx(q_inf * (1.0 - (1.0 - g) ** done), rel=1e-12, abs=0)
    assert tr.total_wall_renewals == expected
    _wall_step(tr, False, 0.0, 0.0, normal, omega, R_ROLL)  # separation
    k = expected + 1
    assert tr.total_wall_collisions == k and tr.n_wall[0] == k
    assert tr.wall_renewals[0] == expected
    assert tr.q[0] == pytest.approx(q_inf * (1.0 - (1.0 - g) ** k), rel=1e-12, abs=0)
    assert tr.wall_charge[0] == pytest.approx(-tr.q[0], rel=1e-14, abs=0)
    assert tr.gain_max == pytest.approx(g, rel=1e-14, abs=0)
    gv = tr.global_vector()  # f_tribo[k] = gv[k - 1], names of tribodem.tribo_columns
    assert gv[GLOBAL_INDEX["wall_collisions"] - 1] == k
    assert gv[MESH_CHARGE_OFFSET + 1 - 1] == tr.wall_charge[0]  # f_tribo[9]: mesh 1
    assert gv[6] == expected and gv[7] == 0.0  # f_tribo[7], [8]: wall, pair renewals
    assert len(gv) == global_size(1)


def test_sphere_sliding_without_rotation_never_renews():
    """Translation at constant normal, ω = 0: the surface of the sphere does not pass
    the contact (travel 0), so the whole slide is one collision with S_m the largest area."""
    rot = _rotation(2)
    normal = rot @ np.array([0.0, 0.0, -1.0])
    a_sp = 4.0 * math.pi * R_ROLL**2
    tr = _wall_tracker(2e-3, 0.01, DT, a_sp)
    areas = math.pi * R_ROLL * DELTA * (1.0 + 0.1 * np.sin(np.arange(2000) / 50.0))
    for s in areas:
        _wall_step(tr, True, s, s / (math.pi * R_ROLL), normal, np.zeros(3), R_ROLL)
        assert tr.total_wall_collisions == 0
    assert tr.wall_rolled[0, 0] == 0.0
    _wall_step(tr, False, 0.0, 0.0, normal, np.zeros(3), R_ROLL)
    g = float(transfer_gain(2e-3, areas.max(), GAP_W, XI, a_sp))
    q_inf = a_sp * float(equilibrium_charge_density(PHI_W - PHI_P, GAP_W, XI))
    assert tr.total_wall_collisions == 1 and tr.total_wall_renewals == 0
    assert tr.q[0] == pytest.approx(g * q_inf, rel=1e-12, abs=0)


def test_sphere_sliding_on_a_frictionless_plate_in_the_engine_never_renews():
    """μ = 0 and e = 1 (no tangential damping either): no torque, ω stays 0 and the
    plate normal is constant, so a sphere sliding over the plate at its static overlap
    (and across the inner edge of its two triangles) makes no renewal."""
    r, rho, e = 1.0e-3, 2500.0, 1.0e7
    tpl = sphere_template(r, rho, a_sp=4 * math.pi * r * r, work_function=PHI_P)
    y_eff = 1.0 / (2.0 * (1.0 - 0.3**2) / e)
    delta_s = (3.0 * tpl.mass * 9.81 / (4.0 * y_eff * math.sqrt(r))) ** (2 / 3)
    sim = Simulation(
        Scene(
            templates=[tpl],
            body_template=np.array([0]),
            position=np.array([[-2e-3, 0.3e-3, r - delta_s]]),
            quaternion=np.array([[1.0, 0, 0, 0]]),
            velocity=np.array([[0.2, 0.05, 0.0]]),
            walls=[plane_wall(5e-3, work_function=PHI_W)],
            timestep=5e-6,
            charge=ChargeModel(k_s=1e-4, rolling_renewal=0.1),
            materials={1: Material(e, 0.3), 2: Material(e, 0.3)},
            restitution={(1, 1): 1.0, (1, 2): 1.0, (2, 2): 1.0},
            friction={(1, 1): 0.0, (1, 2): 0.0, (2, 2): 0.0},
        )
    )
    sim.step(4000)
    tr = sim.tracker
    assert sim.xcm[0, 0] > 1.5e-3  # it slid 3.5 mm (across the diagonal y = x)
    assert tr.wall_area[0, 0] > 0.0  # still touching
    assert np.all(sim.omega == 0.0)
    assert tr.total_wall_collisions == 0 and tr.total_wall_renewals == 0


def test_two_spheres_rolling_on_each_other_renew_with_the_larger_travel():
    """Sphere j orbits sphere i at rate Ω (contact normal n = (cos Ωt, sin Ωt, 0) in a
    rotated frame), both spinning about the orbit axis. Per step the chord gives
    dn - dt ω × n = (1 - cos θ) n + (sin θ - ω dt) t̂ (θ = Ω dt, t̂ ⊥ n in the orbit
    plane), so travel = R √((1 - cos θ)² + (sin θ - ω dt)²) for each sphere; L grows
    by the larger. The candidate list is rebuilt mid-contact (L carried over). Each
    transfer moves σ_i - σ_j the fraction g = k_s S z (1/A_i + 1/A_j)/ε0 of the way
    to ε0 (φ_j - φ_i)/z, charge conserved."""
    rot = _rotation(3)
    ri, rj = 1.0e-4, 0.6e-4
    reff = ri * rj / (ri + rj)
    delta = 2e-7
    area = math.pi * reff * delta
    a2 = 2.0 * math.sqrt(area / math.pi)
    big_omega, dt = 300.0, 1e-6
    wi = 100.0
    wj = -big_omega * (1.0 + ri / rj) * 1.2  # slips: j's surface travels farther
    theta = big_omega * dt
    c, s = math.cos(theta), math.sin(theta)
    travel_i = ri * math.hypot(1.0 - c, s - wi * dt)
    travel_j = rj * math.hypot(1.0 - c, s - wj * dt)
    assert travel_j > 1.5 * travel_i
    factor = 2.0
    per_renewal = math.ceil(factor * a2 / travel_j)
    assert abs(factor * a2 / travel_j - round(factor * a2 / travel_j)) > 0.05

    a_i, a_j, phi_i, phi_j = 1.1e-7, 0.7e-7, 4.52, 4.61
    k_s = 5e-3
    q0 = np.array([2e-14, -5e-14, 0.0])
    model = ChargeModel(k_s=k_s, gap_particle=GAP_P, rolling_renewal=factor)
    tr = ChargeTracker(
        model,
        np.array([a_i, a_j, 1e-7]),
        np.array([phi_i, phi_j, 4.52]),
        np.zeros(0),
        charge=q0,
        dt=dt,
    )
    g = float(pair_gain(k_s, area, GAP_P, a_i, a_j))
    d_eq = EPSILON_0 * (phi_j - phi_i) / GAP_P
    d0 = q0[0] / a_i - q0[1] / a_j
    total = q0[0] + q0[1]

    def charges(k: int) -> tuple[float, float]:
        d = d_eq + (1.0 - g) ** k * (d0 - d_eq)
        qi = (d + total / a_j) / (1.0 / a_i + 1.0 / a_j)
        return qi, total - qi

    ci, cj = np.array([0]), np.array([1])
    tr.remap_pairs(np.array([0 * 3 + 1]))
    nsteps = 25 * per_renewal + 3
    w_i = rot @ np.array([0.0, 0.0, wi])
    w_j = rot @ np.array([0.0, 0.0, wj])
    for step in range(nsteps + 1):
        if step == 40:  # list rebuild: a far candidate (0, 2) joins
            tr.remap_pairs(np.array([1, 2]))
            ci, cj = np.array([0, 0]), np.array([1, 2])
        n = rot @ np.array([math.cos(step * theta), math.sin(step * theta), 0.0])
        touch = np.zeros(ci.size, dtype=bool)
        touch[0] = True
        tr.begin_step()
        tr.pairs(
            ci,
            cj,
            touch,
            np.array([0]),
            np.array([area]),
            n[None, :],
            w_i[None, :],
            w_j[None, :],
            np.array([ri]),
            np.array([rj]),
        )
        tr.end_step()
        done = tr.total_pair_collisions
        assert done == (step // per_renewal if step else 0)
        since = step % per_renewal if step else 0
        assert tr.pair_rolled[0] == pytest.approx(since * travel_j, rel=1e-9, abs=1e-30)
        qi, qj = charges(done)
        assert tr.q[:2] == pytest.approx([qi, qj], rel=1e-12, abs=1e-12 * abs(q0).max())
    tr.begin_step()
    tr.pairs(ci, cj, np.zeros(2, dtype=bool), np.zeros(0, dtype=np.int64), np.zeros(0))
    tr.end_step()
    k = nsteps // per_renewal + 1
    assert tr.total_pair_collisions == k and tr.total_pair_renewals == k - 1
    assert np.array_equal(tr.n_pair, [k, k, 0]) and np.array_equal(
        tr.pair_renewals, [k - 1] * 2 + [0]
    )
    qi, qj = charges(k)
    assert tr.q == pytest.approx([qi, qj, 0.0], rel=1e-12, abs=1e-12 * abs(q0).max())
    assert tr.q.sum() == pytest.approx(q0.sum(), rel=1e-13, abs=0)
    assert tr.global_vector()[6:] == [0.0, float(k - 1)]  # f_tribo[7], [8]: renewals


def _box_of_clumps(factor: float, stiffness: str = "none") -> Simulation:
    r, rho = 1.0e-3, 2500.0
    box = trimesh.creation.box(extents=(10 * r, 10 * r, 10 * r))
    wall = WallMesh(
        vertices=np.asarray(box.vertices),
        faces=np.asarray(box.faces),
        atom_type=2,
        work_function=PHI_W,
    )
    offsets = np.array([[-1.3 * r, 0.0, 0.0], [0.0, 0.4 * r, 0.0], [1.3 * r, -0.2 * r, 0.3 * r]])
    tpl = BodyTemplate(
        offsets=offsets,
        radii=np.full(3, r),
        mass=3 * 4.0 / 3.0 * math.pi * r**3 * rho,
        principal_moments=np.array([1.0e-12, 3.0e-12, 3.4e-12]),
        atom_type=1,
        a_sp=4 * math.pi * r * r,
        work_function=PHI_P,
    )
    rng = np.random.default_rng(7)
    pos = np.array([[-2.2, -2.2, -2.2], [2.2, 2.2, -2.2], [-2.2, 2.2, 2.2], [2.2, -2.2, 2.2]]) * r
    q = rng.normal(size=(4, 4))
    return Simulation(
        Scene(
            templates=[tpl],
            body_template=np.zeros(4, dtype=np.int64),
            position=pos,
            quaternion=q / np.linalg.norm(q, axis=1)[:, None],
            velocity=rng.normal(0, 1.0, (4, 3)),
            omega=rng.normal(0, 100, (4, 3)),
            walls=[wall],
            timestep=1e-6,
            charge=ChargeModel(
                k_s=5e-4,
                rolling_renewal=factor,
                stiffness_correction=stiffness,  # type: ignore[arg-type]
                youngs_real=None if stiffness == "none" else {1: 1e10, 2: 1e11},
            ),
            materials={1: Material(1e7, 0.3), 2: Material(1e7, 0.3)},
            restitution={(1, 1): 0.7, (1, 2): 0.7, (2, 2): 0.7},
            friction={(1, 1): 0.3, (1, 2): 0.3, (2, 2): 0.3},
        )
    )


def test_factor_zero_is_the_spec_model_bit_for_bit():
    """Clumps tumbling in a box (wall, edge and pair contacts, list rebuilds): F = 0 and a
    factor too large to ever fire (the renewal bookkeeping runs) give identical charges,
    counters and trajectories; F = 1 renews (collisions added, charge still conserved)."""
    runs = {}
    for factor in (0.0, 1e200, 1.0):
        sim = _box_of_clumps(factor)
        sim.step(5000)
        runs[factor] = sim
    off, idle, on = runs[0.0].tracker, runs[1e200].tracker, runs[1.0].tracker
    assert off.total_wall_collisions > 10 and off.total_pair_collisions > 2
    for name in ("q", "n_wall", "n_pair", "last_area", "last_overlap", "wall_charge"):
        assert np.array_equal(getattr(off, name), getattr(idle, name)), name
    assert np.array_equal(runs[0.0].x, runs[1e200].x)
    assert off.global_vector() == idle.global_vector()
    assert off.total_wall_renewals == idle.total_wall_renewals == 0
    assert off.total_pair_renewals == 0 and np.all(off.pair_rolled == 0.0)
    assert np.array_equal(runs[0.0].x, runs[1.0].x)  # charge never acts on motion
    assert on.total_wall_renewals > 0 and on.total_pair_renewals > 0
    assert on.total_wall_collisions == off.total_wall_collisions + on.total_wall_renewals
    assert on.total_pair_collisions == off.total_pair_collisions + on.total_pair_renewals
    assert np.array_equal(on.n_wall, off.n_wall + on.wall_renewals)
    assert np.array_equal(on.n_pair, off.n_pair + on.pair_renewals)
    scale = np.abs(on.q).max()
    assert abs(on.q.sum() + on.wall_charge.sum()) <= 1e-12 * scale * on.q.size


def test_ball_rolling_down_an_incline_renews_as_its_rotation_says():
    """A ball on a plate with gravity tilted by 20° (μ = 0.5 > 2/7 tan θ) rolls without
    slip, a = 5/7 g sin θ. Every renewal must come when the ball has turned through
    F 2a/R since the previous one (quaternion angle; a = √(R δ), δ = R - z), give or
    take one step's rotation, and the count must match the rolled distance ½ a t²."""
    r, rho, e, nu = 1.0e-3, 2500.0, 1.0e7, 0.3
    theta, grav = math.radians(20.0), 9.81
    tpl = sphere_template(r, rho, a_sp=4 * math.pi * r * r, work_function=PHI_P)
    mass = tpl.mass
    y_eff = 1.0 / (2.0 * (1.0 - nu * nu) / e)
    delta_s = (3.0 * mass * grav * math.cos(theta) / (4.0 * y_eff * math.sqrt(r))) ** (2 / 3)
    dt, factor = 5e-6, 1.0
    sim = Simulation(
        Scene(
            templates=[tpl],
            body_template=np.array([0]),
            position=np.array([[-3e-3, 0.2e-3, r - delta_s]]),
            quaternion=np.array([[1.0, 0, 0, 0]]),
            walls=[plane_wall(5e-3, work_function=PHI_W)],
            timestep=dt,
            gravity=(grav * math.sin(theta), 0.0, -grav * math.cos(theta)),
            charge=ChargeModel(k_s=1e-4, rolling_renewal=factor),
            materials={1: Material(e, nu), 2: Material(e, nu)},
            restitution={(1, 1): 0.5, (1, 2): 0.5, (2, 2): 0.5},
            friction={(1, 1): 0.5, (1, 2): 0.5, (2, 2): 0.5},
        )
    )
    tr = sim.tracker
    rot_prev = quat_to_matrix(sim.quat)[0]
    angle = 0.0  # rotation since the last renewal [rad]
    gaps = []
    for _ in range(8000):
        before = tr.total_wall_renewals
        sim.step()
        rot_now = quat_to_matrix(sim.quat)[0]
        rel = rot_now @ rot_prev.T
        angle += math.acos(min(1.0, 0.5 * (np.trace(rel) - 1.0)))
        rot_prev = rot_now
        if tr.total_wall_renewals > before:
            a = math.sqrt(r * (r - sim.xcm[0, 2]))
            step_turn = abs(sim.omega[0, 1]) * dt
            gaps.append((r * angle - factor * 2.0 * a, r * step_turn))
            angle = 0.0
    t = 8000 * dt
    accel = 5.0 / 7.0 * grav * math.sin(theta)
    dist = sim.xcm[0, 0] + 3e-3
    assert dist == pytest.approx(0.5 * accel * t * t, rel=0.02, abs=0)
    assert sim.vcm[0, 0] == pytest.approx(sim.omega[0, 1] * (r - 0.5 * delta_s), rel=1e-3, abs=0)
    a_s = math.sqrt(r * delta_s)
    assert len(gaps) == pytest.approx(dist / (factor * 2.0 * a_s), abs=1.5)
    assert len(gaps) > 20 and tr.total_wall_collisions == tr.total_wall_renewals
    over = np.array(gaps)
    assert np.all(over[1:, 0] >= -1e-3 * over[1:, 1])
    assert np.all(over[1:, 0] <= 1.001 * over[1:, 1])


@pytest.mark.parametrize(("factor", "dt"), [(-0.5, 1e-6), (math.nan, 1e-6), (1.0, 0.0)])
def test_bad_renewal_settings_are_rejected(factor, dt):
    from tribodem.errors import EngineError

    with pytest.raises(EngineError, match="rolling_renewal"):
        _wall_tracker(1e-3, factor, dt, 1e-7)


def _spinning_on_a_plate(sphere_spin: float, wall_spin: float, steps: int) -> Simulation:
    """A ball resting at its static overlap on a static plate, spinning about y; the
    plate has a surface angular velocity ``wall_spin`` about +y through (0, 0, 5 mm)
    [rad/s] (LIGGGHTS surface_ang_vel). μ = 0 and e = 1: the wall's velocity exerts no
    force, so every case moves identically (the ball stays put, ω constant)."""
    from dataclasses import replace

    r, rho, e = 1.0e-3, 2500.0, 1.0e7
    tpl = sphere_template(r, rho, a_sp=4 * math.pi * r * r, work_function=PHI_P)
    y_eff = 1.0 / (2.0 * (1.0 - 0.3**2) / e)
    delta_s = (3.0 * tpl.mass * 9.81 / (4.0 * y_eff * math.sqrt(r))) ** (2 / 3)
    wall = replace(
        plane_wall(5e-3, work_function=PHI_W),
        angular_velocity=wall_spin,
        axis=(0.0, 1.0, 0.0),
        origin=(0.0, 0.0, 5e-3),
        move_mesh=False,
    )
    sim = Simulation(
        Scene(
            templates=[tpl],
            body_template=np.array([0]),
            position=np.array([[0.4e-3, 0.3e-3, r - delta_s]]),
            quaternion=np.array([[1.0, 0, 0, 0]]),
            omega=np.array([[0.0, sphere_spin, 0.0]]),
            walls=[wall],
            timestep=5e-6,
            charge=ChargeModel(k_s=1e-4, rolling_renewal=0.1),
            materials={1: Material(e, 0.3), 2: Material(e, 0.3)},
            restitution={(1, 1): 1.0, (1, 2): 1.0, (2, 2): 1.0},
            friction={(1, 1): 0.0, (1, 2): 0.0, (2, 2): 0.0},
        )
    )
    sim.step(steps)
    return sim


def test_ball_turning_with_a_surface_velocity_wall_makes_no_renewals():
    """the surface-wall rule: against a static mesh with a surface angular velocity Ω_wall the
    travel is R |dn - dt (ω - Ω_wall) × n|. A ball spinning with the wall (ω = Ω_wall,
    flat plate: dn = 0) never renews; the same ball on the plate without surface velocity
    rolls R Ω t through its contact (the old rule), as does a ball at rest on the
    spinning wall (identical counts), and one spinning against it twice as far."""
    spin, steps, r = 5.0, 4000, 1.0e-3
    runs = {
        "carried": _spinning_on_a_plate(spin, spin, steps),
        "plain": _spinning_on_a_plate(spin, 0.0, steps),
        "wall only": _spinning_on_a_plate(0.0, spin, steps),
        "against": _spinning_on_a_plate(spin, -spin, steps),
    }
    ref = runs["plain"]
    a = math.sqrt(r * (r - ref.xcm[0, 2]))  # contact radius at the static overlap [m]
    once = r * spin * steps * 5e-6 / (0.1 * 2.0 * a)  # R Ω T / (F 2a)
    counts = {k: s.tracker.total_wall_renewals for k, s in runs.items()}
    print(f"renewals {counts}; R Ω T / (F 2a) = {once:.2f}")
    for sim in runs.values():
        assert np.array_equal(sim.x, ref.x)  # the wall velocity exerts no force
        assert sim.tracker.wall_area[0, 0] > 0.0  # still touching
    assert abs(ref.xcm[0, 0] - 0.4e-3) < 1e-12  # the ball stayed put, spinning as set
    assert runs["carried"].omega[0] == pytest.approx([0.0, spin, 0.0], rel=1e-12, abs=1e-12)
    assert counts["carried"] == 0 and runs["carried"].tracker.wall_rolled[0, 0] < 1e-12 * a
    assert counts["plain"] == counts["wall only"] == pytest.approx(once, abs=1.0)
    assert counts["against"] == pytest.approx(2.0 * once, abs=1.0)
    assert once > 15


# ---------------------------------------------------------------- stiffness_correction hybrid


def test_hybrid_renews_with_the_quasistatic_area_and_a_plain_collision_takes_the_impact_one():
    """docs/model.md#hybrid-correction, on the tracker: areas come uncorrected with the impact
    and quasi-static factors. Rolling at constant overlap renews every
    ceil(F 2a_qs / (v dt)) steps (a_qs = √(S f_qs / π)) and every transfer of that
    contact, the separation after the renewals included, has g(S f_qs); a later contact
    that never renews is a plain collision with g(S f_imp)."""
    rot = _rotation(3)
    area = math.pi * R_ROLL * DELTA  # uncorrected Hertz S [m²]
    f_imp, f_qs = 1e-3**0.4, 1e-3 ** (2.0 / 3.0)  # E x 1e-3
    a_sp = 4.0 * math.pi * R_ROLL**2
    normal = rot @ np.array([0.0, 0.0, -1.0])
    omega = rot @ np.array([0.0, V_ROLL / R_ROLL, 0.0])
    k_s, factor = 2e-2, 10.0
    g_qs = float(transfer_gain(k_s, area * f_qs, GAP_W, XI, a_sp))
    g_imp = float(transfer_gain(k_s, area * f_imp, GAP_W, XI, a_sp))
    q_inf = a_sp * float(equilibrium_charge_density(PHI_W - PHI_P, GAP_W, XI))
    model = ChargeModel(
        k_s=k_s,
        gap_wall=GAP_W,
        image_factor=XI,
        rolling_renewal=factor,
        stiffness_correction="hybrid",
    )
    tr = ChargeTracker(model, np.array([a_sp]), np.array([PHI_P]), np.array([PHI_W]), dt=DT)
    fac = (np.array([f_imp]), np.array([f_qs]))

    def step(touching: bool, spin: np.ndarray) -> None:
        tr.begin_step()
        if touching:
            tr.walls(
                0,
                np.array([0]),
                np.array([area]),
                np.array([DELTA]),
                normal[None, :],
                spin[None, :],
                np.array([R_ROLL]),
                factors=fac,
            )
        else:
            tr.walls(0, np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0), factors=fac)
        tr.end_step()

    per_renewal = math.ceil(factor * 2.0 * math.sqrt(area * f_qs / math.pi) / STEP_TRAVEL)
    per_impact = math.ceil(factor * 2.0 * math.sqrt(area * f_imp / math.pi) / STEP_TRAVEL)
    assert per_renewal < per_impact  # the quasi-static a is the smaller one
    nsteps = 5 * per_renewal + 2
    for _ in range(nsteps + 1):
        step(True, omega)
    assert tr.total_wall_renewals == nsteps // per_renewal == 5
    step(False, omega)  # separation of a contact that renewed: quasi-static too
    k = 6
    assert tr.total_wall_collisions == k
    q_k = q_inf * (1.0 - (1.0 - g_qs) ** k)
    assert tr.q[0] == pytest.approx(q_k, rel=1e-12, abs=0)
    assert tr.last_area[0] == pytest.approx(area * f_qs, rel=1e-15, abs=0)
    # a new contact that never rolls (no spin, fixed normal): a plain collision
    for _ in range(3):
        step(True, np.zeros(3))
    step(False, np.zeros(3))
    assert tr.total_wall_renewals == 5 and tr.total_wall_collisions == k + 1
    q_plain = q_k + g_imp * (q_inf - q_k)
    print(f"hybrid tracker: q after the plain collision {tr.q[0]:.15e} C, expected {q_plain:.15e}")
    assert tr.q[0] == pytest.approx(q_plain, rel=1e-12, abs=0)
    assert tr.last_area[0] == pytest.approx(area * f_imp, rel=1e-15, abs=0)
    assert tr.gain_max == pytest.approx(max(g_qs, g_imp), rel=1e-14, abs=0)


def test_hybrid_without_renewal_is_impact_bit_for_bit():
    """Clumps tumbling in a box at F = 0: ``hybrid`` and ``impact`` give identical
    charges, counters and areas (every segment is a plain collision); with F = 1 the
    hybrid run renews and conserves charge."""
    runs = {}
    for mode, factor in (("impact", 0.0), ("hybrid", 0.0), ("hybrid", 1.0)):
        sim = _box_of_clumps(factor, mode)
        sim.step(5000)
        runs[mode, factor] = sim.tracker
    imp, hyb, on = runs["impact", 0.0], runs["hybrid", 0.0], runs["hybrid", 1.0]
    assert imp.total_wall_collisions > 10 and imp.total_pair_collisions > 2
    for name in ("q", "n_wall", "n_pair", "last_area", "last_overlap", "wall_charge"):
        assert np.array_equal(getattr(imp, name), getattr(hyb, name)), name
    assert imp.global_vector() == hyb.global_vector()
    none = _box_of_clumps(0.0).tracker
    assert not np.array_equal(none.q, imp.q)  # the correction acts at all
    assert on.total_wall_renewals > 0 and on.total_pair_renewals > 0
    scale = np.abs(on.q).max()
    assert abs(on.q.sum() + on.wall_charge.sum()) <= 1e-12 * scale * on.q.size
