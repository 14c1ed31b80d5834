"""Drum motion (``[drum] motion``) in both engines: a rotating mesh against a static mesh
with a surface velocity, on polygonal drums (open prisms about x) small enough to run
deterministically. The reference starts from LIGGGHTS' first dump (step 1), when the
mesh starts turning (``fix move/mesh rotate``, declared after ``run 1``), and must follow
LIGGGHTS to round-off (positions within 1e-7 r on tilted facets, as the V-groove and
surface-velocity drum tests of test_renewal_vs_liggghts.py), with identical per-sphere
collision counts at every dump and charges within 1e-6.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from liggghts_scenes import (
    Body,
    Both,
    carried_dumbbell,
    dumbbell,
    on_a_wall,
    polygon_drum,
    reference_scene,
    run_both,
)

from tribodem.refdem import Simulation

pytestmark = pytest.mark.liggghts

R = 1e-4  # primary-sphere radius [m]
SIDES = 12  # facets of the drum: 30° each, one flat at the bottom
RD = 12 * R  # drum circumradius [m]
AXIS = ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0))  # origin [m], axis of the drum
STEPS_CARRY = 20000  # at 5e-7 s and 150 rad/s the drum turns 1.5 rad (86°), past 3 vertices


def _compare(both: Both) -> None:
    for step, r in both.ref.items():
        lig = both.dumps[step]
        x, q, nwall = r.x, r.q, r.n_wall
        scale = max(np.abs(lig[:, 10]).max(), 1e-300)
        print(
            f"step {step}: |dx|/r = {np.abs(x - lig[:, 3:6]).max() / R:.2e}, |dq|/q = "
            f"{np.abs(q - lig[:, 10]).max() / scale:.2e}, wall {nwall} / {lig[:, 11]}"
        )
        assert np.abs(x - lig[:, 3:6]).max() < 1e-7 * R, step
        assert np.array_equal(nwall, lig[:, 11]), step
        assert np.allclose(q, lig[:, 10], rtol=1e-6, atol=1e-6 * scale), step


# ---------------------------------------------------------------- carried without slip


def _vertices_passed(x: np.ndarray) -> int:
    """Facet vertices between the bottom facet's middle (-90°) and the body's angle."""
    y, z = x[:, 1].mean(), x[:, 2].mean()
    turned = math.atan2(z, y) + 0.5 * math.pi  # [rad] about +x since the start
    return math.floor(turned / (2.0 * math.pi / SIDES) + 0.5)


@pytest.mark.parametrize(
    ("motion", "renewal"), [("rotate", 0.0), ("rotate", 0.5), ("surface", 0.0)]
)
def test_a_particle_carried_by_the_wall(motion, renewal, tmp_path, driver):
    """On the rotating mesh the carried dumbbell keeps its first contact: no wall collision
    ends and none renews (rolling renewal: its normal turns with ω), no charge moves. On
    the static mesh with the surface velocity it passes facet vertices, and each kicks it
    off the wall: one completed collision per vertex (the last one's kick may still be
    under way at the end), in both engines."""
    both = run_both(carried_dumbbell(motion, renewal), tmp_path, driver)
    dumps, sim = both.dumps, both.sim
    _compare(both)
    last = dumps[max(dumps)]
    passed = _vertices_passed(last[:, 3:6])
    print(f"{motion}: vertices passed {passed}, wall collisions {last[:, 11]}")
    assert passed == 3  # 86° on a 30° polygon: the body went round with the wall
    if motion == "rotate":
        assert all(np.all(d[:, 11] == 0) for d in dumps.values())  # the first contact runs
        assert np.all(last[:, 10] == 0.0) and np.all(sim.charges() == 0.0)
        assert sim.tracker.total_wall_renewals == 0
    else:
        # one per vertex; the kick of the last one may still be under way
        assert np.all((last[:, 11] >= passed - 1) & (last[:, 11] <= passed))
        assert np.all(last[:, 10] > 0.0)


# ---------------------------------------------------------------- tumbling in a rotating drum
def test_dumbbell_in_a_rotating_drum(tmp_path, driver):
    """The scene of test_dumbbell_in_a_surface_velocity_drum with the mesh itself turning
    (100 rad/s): the dumbbell (axle along x) dropped on the bottom facet bounces, is
    dragged and rolls, the facets turn under it (51 wall collisions, renewals included).
    Tangential histories on a moving mesh, the wall velocity ω × r and the rolling
    renewal (Ω_wall = 0 on a moving mesh: its normals turn) agree with LIGGGHTS."""
    z_floor = -RD * math.cos(math.pi / SIDES)
    start = Body((0.0, 2 * R, z_floor + 1.05 * R), (0.0, 0.0, -0.02), (1.0, 0.0, 0.0, 0.0))
    drum = polygon_drum(RD, 6 * R, SIDES)
    setup = on_a_wall(dumbbell(R), start, drum, 30000, wall_rotation=(*AXIS, 100.0))
    both = run_both(setup, tmp_path, driver)
    dumps, sim = both.dumps, both.sim
    _compare(both)
    assert sim.tracker.total_wall_renewals >= 10
    assert sim.walls.angle[0] == pytest.approx(100.0 * 1e-7 * (max(dumps) - 1), rel=1e-12, abs=0)
    # the same drop on the static mesh with the surface velocity differs (it is not the
    # same physics: the facets do not turn)
    static = Simulation(
        reference_scene(replace(setup, wall_rotation=None, wall_spin=(*AXIS, 100.0)), dumps[1]),
        skin=0.3 * R,
    )
    static.step(max(dumps) - 1)
    assert np.abs(static.x - sim.x).max() > 1e-3 * R
