"""Rolling renewal (``fix tribocharge ... rolling_renewal F``) against the reference DEM.

Same scenes and tolerances as test_vs_liggghts.py: the reference starts from LIGGGHTS'
first dump and both codes integrate the same equations, so trajectories agree to
round-off; the per-sphere collision counts (renewals included) must be identical at
every dump and the charges agree to 1e-9 relative. The renewal counts of the global
vector ([7] wall, [8] pair, for any number of meshes) are read from the thermo output.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from liggghts_scenes import (
    Body,
    Both,
    Setup,
    dumbbell,
    oblique_clump_pair,
    on_a_wall,
    plate,
    polygon_drum,
    reference_scene,
    run_both,
    v_groove,
)

from tribodem.refdem import Simulation
from tribodem.tribo_columns import RENEWAL_FIELDS, global_column, global_size

pytestmark = pytest.mark.liggghts

R = 1e-4  # primary-sphere radius [m]


def _both(setup: Setup, tmp_path, driver) -> tuple[Both, dict[int, list[float]]]:
    """:func:`run_both` and LIGGGHTS' thermo renewal counts (f_tribo[7], [8]) per dump step."""
    from tribodem.analysis.thermo import read_thermo

    both = run_both(setup, tmp_path, driver)
    log = read_thermo(tmp_path / "log.liggghts")
    thermo: dict[int, list[float]] = {}
    for name in RENEWAL_FIELDS if setup.rolling_renewal else ():
        st, val = log.series(global_column(name))
        for s, v in zip(st, val, strict=True):
            thermo.setdefault(int(s), []).append(float(v))
    return both, thermo


def _compare(both: Both, thermo, nmesh: int, xtol: float = 1e-9, qtol: float = 1e-9) -> None:
    """Positions within ``xtol`` R, charges within ``qtol`` relative, counts identical."""
    for step, r in both.ref.items():
        lig = both.dumps[step]
        x, q, nwall, npair, gv = r.x, r.q, r.n_wall, r.n_pair, r.gv
        scale = max(np.abs(lig[:, 10]).max(), 1e-300)
        print(
            f"step {step}: |dx|/r = {np.abs(x - lig[:, 3:6]).max() / R:.2e}, "
            f"|dq|/q = {np.abs(q - lig[:, 10]).max() / scale:.2e}, wall "
            f"{nwall.sum():.0f} / {lig[:, 11].sum():.0f}, pair {npair.sum():.0f} / "
            f"{lig[:, 12].sum():.0f}, renewals {gv[6:8]} / {thermo.get(step)}"
        )
        assert np.abs(x - lig[:, 3:6]).max() < xtol * R, step
        assert np.array_equal(nwall, lig[:, 11]), step
        assert np.array_equal(npair, lig[:, 12]), step
        assert np.allclose(q, lig[:, 10], rtol=qtol, atol=qtol * scale), step
        assert gv[6:8] == thermo[step], step  # f_tribo[7], f_tribo[8]
        assert len(gv) == global_size(nmesh), step


def _plate_setup() -> Setup:
    """The dumbbell of :func:`test_dumbbell_rolling_on_a_charging_plate`."""
    start = Body((0.0, -20 * R, 1.05 * R), (0.0, 0.06, -0.05), (1.0, 0.0, 0.0, 0.0))
    return on_a_wall(dumbbell(R), start, plate(35 * R), 40000)  # inside the deck box of ±40 R


def test_dumbbell_rolling_on_a_charging_plate(tmp_path, driver):
    """A two-sphere clump (axle along x) dropped on a plate with a sideways velocity
    skids, spins up by friction and rolls: both spheres renew their wall contacts
    every F 2a of rolled surface, with the body's ω (LIGGGHTS copies it to the atoms)."""
    both, thermo = _both(_plate_setup(), tmp_path, driver)
    sim = both.sim
    tr = sim.tracker
    assert tr.total_wall_renewals >= 10  # it rolled through many contact diameters
    assert np.all(tr.wall_renewals >= 5)  # on both spheres
    assert abs(sim.omega[0, 0]) * R == pytest.approx(abs(sim.vcm[0, 1]), rel=0.02, abs=0)  # rolls
    _compare(both, thermo, nmesh=1)


def _pair_setup() -> Setup:
    """The clumps of test_vs_liggghts' oblique collision with rolling renewal F = 0.02."""
    return oblique_clump_pair(R, rolling_renewal=0.02)


def test_two_clumps_spinning_past_each_other_renew_the_pair_contact(tmp_path, driver):
    """The oblique collision of test_vs_liggghts with F = 0.02: the clumps spin up by
    friction during the contact, which renews several times."""
    both, thermo = _both(_pair_setup(), tmp_path, driver)
    sim = both.sim
    assert sim.tracker.total_pair_renewals >= 2
    _compare(both, thermo, nmesh=0)
    assert sim.charges().sum() == pytest.approx(3e-13, rel=1e-12, abs=0)


def test_dumbbell_rolling_across_a_v_groove(tmp_path, driver):
    """The dumbbell (axle along the groove) rolls down one face of a shallow V-groove
    (faces tilted 4°), across the bottom (where it hits the second face and touches both
    for a few dozen steps) and up the other face. On tilted faces the two codes'
    trajectories part faster than on the flat plate (observed 2e-11 R and 4e-10 in
    charge here, up to 4e-9 R at 10° with F = 0 as well: facet normals differ in the
    last bit), so positions are held to 1e-7 R and charges to 1e-6; counts identical."""
    width = 30 * R
    lift = width * math.tan(math.radians(4.0))
    y0 = -3 * R
    start = Body((0.0, y0, -y0 * lift / width + 1.08 * R), (0.0, 0.1, -0.02), (1, 0, 0, 0))
    setup = on_a_wall(dumbbell(R), start, v_groove(35 * R, width, 4.0), 60000)
    both, thermo = _both(setup, tmp_path, driver)
    sim = both.sim
    ys = [r.x[0, 1] for r in both.ref.values()]
    assert min(ys) < -R and max(ys) > R  # it crossed the groove
    assert sim.tracker.total_wall_renewals >= 10
    _compare(both, thermo, nmesh=1, xtol=1e-7, qtol=1e-6)


def test_ball_rolling_along_a_v_groove_on_both_faces(tmp_path, driver):
    """A ball (a clump of one sphere and a smaller concentric one that never touches
    anything) dropped into a V-groove (faces tilted 10°) slightly off its axis, rolling
    along it and rocking across it: whenever it touches both faces at once (4312 of the
    50000 steps, observed) its contact normal is the overlap-weighted mean of the two
    face normals, which sways as it rocks. Observed: positions 2e-11 R, charges 4e-11."""
    tilt = math.radians(10.0)
    m = 1500.0 * 4.0 / 3.0 * math.pi * R**3
    i_ball = 0.4 * m * R * R
    ball = (
        np.array([[0.0, 0.0, 0.0, R], [0.0, 0.0, 0.0, 0.5 * R]]),
        m,
        (i_ball, 1.01 * i_ball, 1.02 * i_ball),
    )
    start = Body((-20 * R, 0.002 * R, 1.01 * R / math.cos(tilt)), (0.05, 0.0, 0.0), (1, 0, 0, 0))
    setup = on_a_wall(ball, start, v_groove(35 * R, 20 * R, 10.0), 50000)
    both, thermo = _both(setup, tmp_path, driver)
    sim = both.sim
    tr = sim.tracker
    assert tr.total_wall_renewals >= 20 and tr.wall_renewals[1] == 0  # inner sphere: none
    assert sim.xcm[0, 0] > -19 * R  # it rolled along the groove
    _compare(both, thermo, nmesh=1, xtol=1e-7, qtol=1e-6)


def test_dumbbell_in_a_surface_velocity_drum(tmp_path, driver, monkeypatch):
    """A static 12-facet drum (open prism about x) with surface_ang_vel about its axis,
    as the drum decks use it: a dumbbell (axle along x) dropped on the bottom facet is
    dragged and rolls, climbs across a valley onto the next facet and rocks back. With
    the surface-wall rule both codes count the wall travel with omega - Omega_wall: counts identical
    at every dump, charges to 1e-6 (tilted facets, as in the V-groove tests). The same
    reference run without the amendment (Omega_wall forced to 0) counts other renewals."""
    rd, sides = 12 * R, 12
    z_floor = -rd * math.cos(math.pi / sides)
    omega_wall = 100.0  # [rad/s]: the facets move at ~ 0.12 m/s
    start = Body((0.0, 2 * R, z_floor + 1.05 * R), (0.0, 0.0, -0.02), (1.0, 0.0, 0.0, 0.0))
    spin = ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), omega_wall)
    setup = on_a_wall(dumbbell(R), start, polygon_drum(rd, 6 * R, sides), 60000, wall_spin=spin)
    both, thermo = _both(setup, tmp_path, driver)
    sim = both.sim
    tr = sim.tracker
    ys = [r.x[0, 1] for r in both.ref.values()]
    print(f"dumbbell y from {min(ys) / R:.2f} R to {max(ys) / R:.2f} R")
    assert max(ys) > rd * math.sin(math.pi / sides)  # beyond the bottom facet's edge
    assert tr.total_wall_renewals >= 10
    _compare(both, thermo, nmesh=1, xtol=1e-7, qtol=1e-6)

    from tribodem.refdem.wallset import WallSet

    monkeypatch.setattr(WallSet, "surface_spin", lambda self, k: np.zeros(3))
    dumps = both.dumps
    steps = sorted(dumps)
    old = Simulation(reference_scene(setup, dumps[steps[0]]), skin=0.3 * R)
    old.step(steps[-1] - steps[0])
    print(
        f"wall renewals: with the surface-wall rule {tr.total_wall_renewals}, without "
        f"{old.tracker.total_wall_renewals}; LIGGGHTS {thermo[steps[-1]][0]:.0f}"
    )
    assert np.abs(old.x - sim.x).max() < 1e-7 * R  # the same motion
    assert old.tracker.total_wall_renewals != tr.total_wall_renewals


# ---------------------------------------------------------------- stiffness_correction hybrid
# (docs/model.md#hybrid-correction) at E x 1e-3: plain collisions impact-corrected, segments that
# touched a renewal quasi-static, the renewal length from the quasi-static area.


def test_hybrid_dumbbell_on_a_plate_matches_liggghts(tmp_path, driver):
    """The rolling dumbbell with ``stiffness_correction hybrid``: its wall contacts renew
    from the first impact on (every segment touched a renewal: quasi-static factor, and
    the renewal length from the quasi-static a); both codes agree."""
    setup = dataclasses.replace(_plate_setup(), stiffness="hybrid", youngs_real=(1e10, 1e11))
    both, thermo = _both(setup, tmp_path, driver)
    sim = both.sim
    tr = sim.tracker
    print(
        f"hybrid plate: wall collisions {tr.total_wall_collisions}, renewals "
        f"{tr.total_wall_renewals}"
    )
    assert tr.total_wall_renewals >= 10
    _compare(both, thermo, nmesh=1)


def test_hybrid_plain_bounces_take_the_impact_factor_like_liggghts(tmp_path, driver):
    """The dumbbell dropped at 0.3 m/s (e = 0.9, F = 10): short bounces that never
    renew, i.e. plain collisions under ``hybrid`` with renewal on. Both codes agree, the
    reference's charges equal its ``impact`` run's bit for bit and differ from its
    ``quasistatic`` run's (so the agreement checks the plain-collision branch)."""
    setup = dataclasses.replace(
        _plate_setup(),
        stiffness="hybrid",
        youngs_real=(1e10, 1e11),
        restitution=0.9,
        rolling_renewal=10.0,
        bodies=(Body((0.0, -20 * R, 1.05 * R), (0.0, 0.02, -0.3), (1.0, 0.0, 0.0, 0.0)),),
    )
    both, thermo = _both(setup, tmp_path, driver)
    sim = both.sim
    tr = sim.tracker
    assert tr.total_wall_collisions >= 2 and tr.total_wall_renewals == 0
    _compare(both, thermo, nmesh=1)
    dumps = both.dumps
    steps = sorted(dumps)
    other = {}
    for mode in ("impact", "quasistatic"):
        alt = Simulation(
            reference_scene(dataclasses.replace(setup, stiffness=mode), dumps[steps[0]]),
            skin=0.3 * R,
        )
        alt.step(steps[-1] - steps[0])
        other[mode] = alt.charges()
    q = sim.charges()
    print(
        f"hybrid plain bounces: {tr.total_wall_collisions} collisions, q {q.sum():.6e} C; "
        f"impact {other['impact'].sum():.6e}, quasistatic {other['quasistatic'].sum():.6e}"
    )
    assert np.array_equal(q, other["impact"])
    assert abs(other["quasistatic"].sum() - q.sum()) > 0.5 * abs(q.sum())


def test_hybrid_clumps_pair_renewals_match_liggghts(tmp_path, driver):
    """The spinning clumps with ``stiffness_correction hybrid``: a renewed pair contact."""
    setup = dataclasses.replace(_pair_setup(), stiffness="hybrid", youngs_real=(1e10, 1e10))
    both, thermo = _both(setup, tmp_path, driver)
    sim = both.sim
    assert sim.tracker.total_pair_renewals >= 2
    _compare(both, thermo, nmesh=0)
    assert sim.charges().sum() == pytest.approx(3e-13, rel=1e-12, abs=0)
