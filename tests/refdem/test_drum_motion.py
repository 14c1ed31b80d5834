"""``[drum] motion`` in the reference DEM, without LIGGGHTS: the case key reaches the wall
mesh, and a particle carried with a rotating mesh makes no new collision while the static
mesh with the surface velocity kicks it off at a facet vertex."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from liggghts_scenes import carried_dumbbell, reference_scene

from tribodem.refdem import Simulation

SIDES = 12  # facets of carried_dumbbell's drum (30° each)


@pytest.mark.parametrize(("motion", "moves"), [("rotate", True), ("surface", False)])
def test_scene_from_case_turns_the_mesh_for_rotate(motion, moves):
    from tribodem.case import load_case, resolve_case
    from tribodem.refdem.case_scene import scene_from_case

    root = Path(__file__).resolve().parents[2]
    sets = ["particles.shape=sphere", "particles.spheres=1", "particles.count=4"]
    res = resolve_case(load_case(root / "cases" / "quick.toml", [*sets, f"drum.motion={motion}"]))
    (wall,) = scene_from_case(res, rotating=True).walls
    assert wall.move_mesh is moves
    assert wall.angular_velocity == pytest.approx(2.0 * math.pi * 30.0 / 60.0, rel=1e-15, abs=0)
    sim = Simulation(scene_from_case(res), charging=False)  # settling: the drum at rest
    sim.set_wall_rotation(res.case.drum.omega)
    sim.step(10)
    turned = 10 * res.timestep * res.case.drum.omega
    assert sim.walls.angle[0] == (pytest.approx(turned, rel=1e-12, abs=0) if moves else 0.0)


def _first_rows(setup) -> np.ndarray:
    """The step-1 dump rows (id mol type x y z vx vy vz ...) of the setup's one body."""
    body = setup.bodies[0]
    n = len(setup.spheres)
    rows = np.zeros((n, 13))
    rows[:, 0] = np.arange(1, n + 1)
    rows[:, 1] = 1
    rows[:, 3:6] = np.asarray(body.centre) + setup.spheres[:, :3]  # identity orientation
    rows[:, 6:9] = body.velocity  # ω along x, spheres on the x axis: no ω × r part
    return rows


@pytest.mark.parametrize(("motion", "renewal"), [("rotate", 0.5), ("surface", 0.0)])
def test_a_carried_particle_collides_only_on_the_static_mesh(motion, renewal):
    """``liggghts_scenes.carried_dumbbell`` (v = Ω × r, ω = Ω, centrifugal force)
    over 43°, past the vertex at 15° of the 30° facets: on the rotating mesh its first
    contact never ends (and never renews, F = 0.5); on the static mesh the vertex kicks
    it off once (F = 0: only collisions are counted)."""
    setup = replace(carried_dumbbell(motion, renewal, sides=SIDES), steps=10000)
    sim = Simulation(reference_scene(setup, _first_rows(setup)), skin=0.3e-4)
    sim.step(setup.steps)
    y, z = sim.x[:, 1].mean(), sim.x[:, 2].mean()
    turned = math.degrees(math.atan2(z, y)) + 90.0
    assert 180.0 / SIDES < turned < 3 * 180.0 / SIDES  # past one vertex, short of the next
    tr = sim.tracker
    if motion == "rotate":
        assert np.all(tr.n_wall == 0) and tr.total_wall_renewals == 0
        assert np.all(sim.charges() == 0.0)
    else:
        assert np.all(tr.n_wall == 1)
        assert np.all(sim.charges() > 0.0)
