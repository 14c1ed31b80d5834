"""The fresh-area charge law in the reference DEM against closed forms
(docs/model.md#fresh-area-law): one impact is Eq. 4 with the real S_m, rolling charges by
distance whatever the stiffness scale, chatter adds nothing, a carried particle charges the
same on a rotating and on a surface-velocity mesh."""

from __future__ import annotations

import functools
import math
from dataclasses import replace

import numpy as np
import pytest

from tribodem.constants import EPSILON_0
from tribodem.physics.hertz import effective_modulus, hertz_contact_area, hertz_max_overlap
from tribodem.refdem import ChargeModel, Material, Scene, Simulation
from tribodem.refdem.builders import plane_wall, sphere_template
from tribodem.refdem.rigid import normalize

R = 1.0e-4  # sphere radius [m]
RHO = 1500.0  # density [kg/m³]
E_P, E_W, NU = 8.7e9, 2.1e11, 0.3  # real moduli of particle and wall [Pa], Poisson [-]
E_REAL = effective_modulus(E_P, NU, E_W, NU)
PHI_P, PHI_W = 4.52, 4.70  # work functions [V]
GAP, XI = 130e-9, 2.0
A_SP = 4.0 * math.pi * R * R
Q_INF = EPSILON_0 * (PHI_W - PHI_P) / (XI * GAP) * A_SP  # equilibrium charge [C]


def _model(law: str = "fresh_area", k_s: float = 0.02) -> ChargeModel:
    return ChargeModel(
        k_s=k_s,
        gap_wall=GAP,
        image_factor=XI,
        stiffness_correction="impact",
        youngs_real={1: E_P, 2: E_W},
        law=law,  # type: ignore[arg-type]
    )


def _plate_scene(
    scale: float,
    position,
    velocity,
    omega=(0.0, 0.0, 0.0),
    quat=(1.0, 0.0, 0.0, 0.0),
    dt: float = 0.0,
    restitution: float = 1.0,
    friction: float = 0.0,
    gravity: bool = False,
    law: str = "fresh_area",
) -> Scene:
    """One sphere over a plate z = 0 at E × ``scale`` (timestep 0.1 Rayleigh unless dt)."""
    tpl = sphere_template(R, RHO, a_sp=A_SP, work_function=PHI_P)
    e_p = scale * E_P
    g = e_p / (2.0 * (1.0 + NU))
    t_ray = math.pi * R * math.sqrt(RHO / g) / (0.1631 * NU + 0.8766)
    return Scene(
        templates=[tpl],
        body_template=np.array([0]),
        position=np.array([position], dtype=float),
        quaternion=normalize(np.array([quat], dtype=float)),
        velocity=np.array([velocity], dtype=float),
        omega=np.array([omega], dtype=float),
        walls=[plane_wall(2e-2, work_function=PHI_W)],
        timestep=dt if dt > 0.0 else 0.1 * t_ray,
        materials={1: Material(e_p, NU), 2: Material(scale * E_W, NU)},
        restitution={(1, 1): restitution, (1, 2): restitution, (2, 2): restitution},
        friction={(1, 1): friction, (1, 2): friction, (2, 2): friction},
        gravity=(0.0, 0.0, -9.81) if gravity else (0.0, 0.0, 0.0),
        charge=_model(law),
    )


def _e_sim(scale: float) -> float:
    return effective_modulus(scale * E_P, NU, scale * E_W, NU)


# ---------------------------------------------------------------- (a) one impact
@pytest.mark.parametrize("scale", [1e-4, 1e-2])
def test_one_impact_moves_eq4_with_the_real_peak_area(scale):
    """An undamped, frictionless head-on impact at 0.1 m/s: the charge is Eq. 4,
    k_s S_m Δφ, with S_m = π R δ_max(E*_real) (physics.hertz), to 1e-6; one episode."""
    speed = 0.1
    mass = RHO * 4.0 / 3.0 * math.pi * R**3
    from tribodem.physics.hertz import hertz_contact_time

    t_c = hertz_contact_time(mass, speed, _e_sim(scale), R)
    sim = Simulation(
        _plate_scene(scale, (0.0, 0.0, R + 1e-10), (0.0, 0.0, -speed), dt=t_c / 2000.0)
    )
    sim.step(2200)  # the contact lasts 2000 steps
    tr = sim.tracker
    assert sim.vcm[0, 2] == pytest.approx(speed, rel=1e-4, abs=0.0)  # it bounced off
    s_m = hertz_contact_area(R, hertz_max_overlap(mass, speed, E_REAL, R))
    assert tr.q[0] == pytest.approx(0.02 * s_m * (PHI_W - PHI_P), rel=1e-6, abs=0.0)
    assert tr.total_wall_collisions == 1 and tr.n_wall[0] == 1.0
    assert tr.wall_charge[0] == -tr.q[0]
    assert tr.fresh_wall[0][0][0] == 0.0  # the episode is closed (kept for a re-contact)


@pytest.mark.parametrize("scale", [1e-4, 1e-2])
def test_one_pair_impact_moves_eq4_with_the_real_peak_area(scale):
    """Two spheres (φ 4.52 and 4.61 V, one precharged) meet head on at 0.1 m/s, undamped and
    frictionless: sphere 0 gains k_s S_m ΔV_0 (Eq. 4, pair form), S_m = π R* δ_max(E*_real)
    with R* = R/2, m* = m/2, to 1e-6; sphere 1 loses exactly that; one episode, which is
    dropped when the pair leaves the neighbour list."""
    from tribodem.physics.charge import pair_transfer
    from tribodem.physics.hertz import hertz_contact_time

    speed, q0, phi_1 = 0.1, 3.0e-15, 4.61
    e_pp = effective_modulus(scale * E_P, NU, scale * E_P, NU)
    t_c = hertz_contact_time(MASS / 2.0, speed, e_pp, R / 2.0)
    templates = [
        sphere_template(R, RHO, a_sp=A_SP, work_function=PHI_P),
        sphere_template(R, RHO, a_sp=A_SP, work_function=phi_1),
    ]
    scene = Scene(
        templates=templates,
        body_template=np.array([0, 1]),
        position=np.array([[0.0, 0.0, 0.0], [2.0 * R + 1e-10, 0.0, 0.0]]),
        quaternion=normalize(np.array([[0.3, 0.5, -0.2, 0.7], [0.9, -0.1, 0.3, 0.2]])),
        velocity=np.array([[speed / 2.0, 0.0, 0.0], [-speed / 2.0, 0.0, 0.0]]),
        walls=[],
        timestep=t_c / 2000.0,
        materials={1: Material(scale * E_P, NU)},
        restitution={(1, 1): 1.0},
        friction={(1, 1): 0.0},
        gravity=(0.0, 0.0, 0.0),
        charge=replace(_model(), youngs_real={1: E_P}),
        charge_initial=np.array([q0, 0.0]),
    )
    sim = Simulation(scene)
    sim.step(2200)
    tr = sim.tracker
    s_m = hertz_contact_area(
        R / 2.0, hertz_max_overlap(MASS / 2.0, speed, effective_modulus(E_P, NU, E_P, NU), R / 2.0)
    )
    dq = float(pair_transfer(q0, A_SP, PHI_P, 0.0, A_SP, phi_1, s_m, 0.02, 260e-9))
    assert tr.q[0] - q0 == pytest.approx(dq, rel=1e-6, abs=0.0)
    assert tr.q[0] + tr.q[1] == pytest.approx(q0, rel=1e-14, abs=0.0)  # conserved
    assert tr.total_pair_collisions == 1 and list(tr.n_pair) == [1.0, 1.0]
    assert len(tr.fresh_pair) == 1  # the closed episode is kept while the pair is listed
    sim.set_body_state(1, np.array([10.0 * R, 0.0, 0.0]), sim.vcm[1].copy())  # list rebuilt
    sim.step()
    assert sim.pair_i.size == 0 and tr.fresh_pair == {}


# ---------------------------------------------------------------- (b) rolling on a plate
V_ROLL, L_ROLL = 0.5, 1.0e-3  # rolling speed [m/s], distance compared [m]
MASS = RHO * 4.0 / 3.0 * math.pi * R**3  # [kg]


def _static_overlap(scale: float, weight: float) -> float:
    """Hertz overlap under a normal force ``weight`` at E × ``scale`` [m]:
    (3 F/(4 E* √R))^(2/3)."""
    return (3.0 * weight / (4.0 * _e_sim(scale) * math.sqrt(R))) ** (2.0 / 3.0)


@functools.cache
def _rolled_charge(scale: float) -> tuple[float, float, int]:
    """Charge of a sphere rolling without slip on the plate (v = ω R, resting at its static
    overlap, random orientation) after ``L_ROLL`` of rolling [C], its first-step charge
    [C], and its wall episodes."""
    g_p = scale * E_P / (2.0 * (1.0 + NU))
    t_ray = math.pi * R * math.sqrt(RHO / g_p) / (0.1631 * NU + 0.8766)
    scene = _plate_scene(
        scale,
        (0.0, 0.0, R - _static_overlap(scale, MASS * 9.81)),
        (V_ROLL, 0.0, 0.0),
        omega=(0.0, V_ROLL / R, 0.0),
        quat=(0.3, 0.5, -0.2, 0.7),
        dt=0.2 * t_ray,
        restitution=0.5,
        friction=0.5,
        gravity=True,
    )
    sim = Simulation(scene)
    xs, qs = [0.0], [0.0]
    while sim.xcm[0, 0] < 1.1 * L_ROLL:
        sim.step()
        xs.append(float(sim.xcm[0, 0]))
        qs.append(float(sim.tracker.q[0]))
    return float(np.interp(L_ROLL, xs, qs)), qs[1], sim.tracker.total_wall_collisions


@pytest.mark.parametrize("scale", [1e-4, 1e-2, pytest.param(1e-1, marks=pytest.mark.slow), 1e-3])
def test_rolling_charges_by_distance_whatever_the_stiffness(scale):
    """Rolling charges as q∞ − q = (q∞ − q_1) exp(−k_s 2a L ξ z/(ε0 A_sp)) with a = (3 m g
    R/(4 E*_real))^(1/3), the weight's contact radius at the real modulus, the same at
    every scale (the DEM overlap varies 100× from 1e-4 to 1e-1): within 0.5 % of the
    closed form (so any two scales within 1 %), one episode."""
    q, q1, episodes = _rolled_charge(scale)
    a_real = (3.0 * MASS * 9.81 * R / (4.0 * E_REAL)) ** (1.0 / 3.0)
    rate = 0.02 * 2.0 * a_real * XI * GAP / (EPSILON_0 * A_SP)  # [1/m]
    assert 0.5 < rate * L_ROLL < 1.0  # a sizeable approach to q∞ over L
    expected = Q_INF - (Q_INF - q1) * math.exp(-rate * L_ROLL)
    assert q == pytest.approx(expected, rel=5e-3, abs=0.0)
    assert q1 < 1e-2 * q  # the growth of the first contact is negligible beside rolling
    assert episodes == 1


def test_rolling_charge_is_the_same_at_1e_4_and_1e_2():
    """The property itself: charge against distance rolled does not depend on the
    stiffness scale (the collision law's does, docs/model.md#stiffness-dependence)."""
    assert _rolled_charge(1e-4)[0] == pytest.approx(_rolled_charge(1e-2)[0], rel=1e-2, abs=0.0)


@pytest.mark.slow
def test_rolling_charge_at_the_real_modulus_is_that_at_1e_4():
    assert _rolled_charge(1.0)[0] == pytest.approx(_rolled_charge(1e-4)[0], rel=1e-2, abs=0.0)


# ---------------------------------------------------------------- (c) chatter
@pytest.mark.parametrize("law", ["fresh_area", "collision"])
def test_a_shaken_resting_sphere_gains_nothing_after_its_first_contact(law):
    """A sphere dropped at 5 cm/s (e = 0.5, g = 100 m/s², random orientation) bounces
    to rest and is then thrown up at 2 cm/s four times: every re-contact is at the same
    spot with a smaller area, so the fresh-area law keeps the charge of the first contact
    exactly and counts one episode; the collision law charges at every bounce (the
    chatter is real)."""
    scene = _plate_scene(
        1e-3,
        (0.0, 0.0, R + 1e-9),
        (0.0, 0.0, -0.05),
        quat=(0.3, 0.5, -0.2, 0.7),
        restitution=0.5,
        friction=0.5,
        law=law,
    )
    scene.gravity = (0.0, 0.0, -100.0)
    sim = Simulation(scene)
    sim.step(2500)
    tr = sim.tracker
    first, bounces = float(tr.q[0]), tr.total_wall_collisions
    for _ in range(4):
        sim.set_body_state(0, sim.xcm[0].copy(), np.array([0.0, 0.0, 0.02]))
        sim.step(1200)
    if law == "fresh_area":
        assert first > 0.0 and tr.q[0] == first
        assert tr.total_wall_collisions == 1
    else:
        assert tr.total_wall_collisions >= bounces + 8
        assert tr.q[0] > 2.0 * first


# ---------------------------------------------------------------- (d) carried by the wall
SIDES = 12
R_DRUM = 12.0 * R  # circumradius of the drum [m]


def _carried(motion: str, omega: float, steps: int) -> Simulation:
    """A sphere at rest on the middle of the bottom facet of a ``SIDES``-gon drum about x
    (gravity −z, E × 1e-3, static overlap), spinning at ω = Ω and moving so that its
    contact point has the wall's velocity (no slip); ``motion`` "rotate": the mesh turns
    at Ω, the wall velocity at the contact is Ω × r (magnitude Ω floor); "surface": it
    stays put with that surface velocity (LIGGGHTS ``surface_ang_vel``, whose node
    velocities are rescaled to |Ω × node|: Ω R_DRUM at the facet's middle)."""
    from liggghts_scenes import _merge, polygon_drum

    from tribodem.refdem.scene import WallMesh

    floor = R_DRUM * math.cos(math.pi / SIDES)
    z = -(floor - R + _static_overlap(1e-3, MASS * 9.81))
    verts, faces = _merge(polygon_drum(R_DRUM, 6.0 * R, SIDES))
    scene = _plate_scene(
        1e-3,
        (0.0, 0.0, z),
        (0.0, omega * ((floor if motion == "rotate" else R_DRUM) - R), 0.0),
        omega=(omega, 0.0, 0.0),
        quat=(0.3, 0.5, -0.2, 0.7),
        restitution=0.5,
        friction=0.5,
        gravity=True,
    )
    scene.walls = [
        WallMesh(
            vertices=verts,
            faces=faces,
            atom_type=2,
            work_function=PHI_W,
            angular_velocity=omega,
            move_mesh=motion == "rotate",
        )
    ]
    sim = Simulation(scene, skin=0.3 * R)
    sim.step(steps)
    return sim


def test_a_carried_sphere_charges_the_same_on_a_rotating_and_a_surface_velocity_mesh():
    """Carried with the wall within its facet (1.1 ms at 2 rad/s, 0.12° of the 30° facet):
    in the co-rotating frame the contact point stands still on both meshes, so both
    charge only the first contact's area, within 1 % of each other (the residue: the
    rotating facet tilts, so gravity rolls the sphere back, ω − Ω = 4 % of Ω). Without the
    co-rotating frame (docs/model.md#inputs-per-step) the static mesh would count R Ω t of
    travel, 2a R Ω t ≈ a quarter of the contact area more."""
    omega, steps = 2.0, 1500
    rot, surf = _carried("rotate", omega, steps), _carried("surface", omega, steps)
    q_rot, q_surf = float(rot.tracker.q[0]), float(surf.tracker.q[0])
    assert rot.walls.angle[0] == pytest.approx(omega * steps * rot.dt, rel=1e-12, abs=0.0)
    assert surf.surface_angle[0] == pytest.approx(omega * steps * surf.dt, rel=1e-12, abs=0.0)
    t = steps * rot.dt
    # surface: carried without slip, it spins with the wall; rotate: the facet tilts by Ω t,
    # so the sphere rolls back with angular acceleration (5/7) g sin(Ω t)/R
    assert surf.omega[0] == pytest.approx([omega, 0.0, 0.0], rel=1e-4, abs=1e-9)
    spin_up = 5.0 / 7.0 * 9.81 * omega * t * t / (2.0 * R)
    assert rot.omega[0, 0] - omega == pytest.approx(spin_up, rel=2e-2, abs=0.0)
    assert q_surf == pytest.approx(q_rot, rel=1e-2, abs=0.0)
    assert rot.tracker.total_wall_collisions == surf.tracker.total_wall_collisions == 1
    # what the lab-frame point would have added on the static mesh
    (state,) = surf.tracker.fresh_wall[0].values()
    a = state[4]  # a at the last step [m]
    s_max = state[3]
    assert 2.0 * a * R * omega * steps * surf.dt > 0.2 * s_max


# ---------------------------------------------------------------- the CLI, end to end
def test_tribodem_run_with_the_fresh_area_law_on_the_reference_engine(tmp_path, capsys):
    """``tribodem run cases/quick.toml --engine reference --set charge.law=fresh_area``
    (small): the deck passes ``law fresh_area``, run.json records it, the analysis runs,
    and the charge the particles gain is what the wall lost."""
    import json
    from pathlib import Path

    from tribodem.analysis.base import RunData
    from tribodem.cli import main

    root = Path(__file__).resolve().parents[2]
    run = tmp_path / "run"
    sets = [
        "charge.law=fresh_area",
        "particles.shape=sphere",
        "particles.spheres=1",
        "particles.count=12",
        "run.duration=0.01",
        "run.settle_max_time=0.03",
        "run.dump_interval=0.005",
    ]
    argv = ["run", str(root / "cases" / "quick.toml"), "--engine", "reference", "-o", str(run)]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    manifest = json.loads((run / "run.json").read_text())
    assert manifest["charge"]["law"] == "fresh_area" and manifest["status"] == "complete"
    assert "    law fresh_area &\n" in (run / "in.tribodem").read_text()
    assert (run / "analysis" / "fit.json").is_file()
    data = RunData(run)
    end = np.array([manifest["end_step"]])
    q_p = data.thermo_at("particle_charge", end)[0]
    q_w = data.thermo_at("wall_charge", end)[0]
    assert q_p > 0.0 and abs(q_p + q_w) <= 1e-12 * q_p


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"law": "fresh"}, ("law", "'fresh'", "fresh_area")),
        ({"rolling_renewal": 1.0}, ("rolling_renewal 1.0", "fresh_area")),
        ({"stiffness_correction": "quasistatic"}, ("'quasistatic'", "'impact'")),
        ({"stiffness_correction": "hybrid"}, ("'hybrid'", "'impact'")),
    ],
)
def test_the_tracker_refuses_what_the_law_does_not_define(changes, words):
    from tribodem.errors import EngineError
    from tribodem.refdem.charging import ChargeTracker

    model = replace(_model(), **changes)
    one = np.ones(1)
    with pytest.raises(EngineError) as info:
        ChargeTracker(model, one, one, one, dt=1e-6)
    msg = str(info.value)
    assert "\n" not in msg and all(w in msg for w in words)
