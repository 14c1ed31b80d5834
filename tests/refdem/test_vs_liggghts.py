"""Regression of the reference DEM against LIGGGHTS 3.8 + fix tribocharge.

Small deterministic scenes run in both engines; the reference starts from LIGGGHTS'
first dump. Both integrate the same equations with the same scheme (velocity Verlet
with Richardson quaternions, the same Hertz-Mindlin law, the same charge rule), so
they agree to round-off until contact chaos amplifies the ~1e-16 differences in
summation order; the tolerances below are set from that: a few 1e-9 of a sphere
radius in position and 1e-7 relative in charge over one or a few collisions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from liggghts_scenes import (
    Body,
    Setup,
    oblique_clump_pair,
    read_dumps,
    reference_scene,
    write_deck,
)

from tribodem.impact import ImpactParameters, impact_experiment
from tribodem.refdem import Simulation

pytestmark = pytest.mark.liggghts

R = 1e-4  # largest primary-sphere radius [m]
SPHERES = np.array(
    [
        [-0.9 * R, 0.0, 0.0, R],
        [0.6 * R, 0.5 * R, 0.0, 0.8 * R],
        [0.3 * R, -0.5 * R, 0.4 * R, 0.7 * R],
    ]
)
MASS = 1500.0 * 4.0 / 3.0 * math.pi * float(np.sum(SPHERES[:, 3] ** 3))
MOMENTS = (0.9 * MASS * R * R, 1.3 * MASS * R * R, 1.6 * MASS * R * R)


@pytest.fixture(scope="module")
def driver():
    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        return find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")


def _both(setup: Setup, tmp_path, driver):
    from tribodem.engine import run_deck

    deck = write_deck(setup, tmp_path)
    run_deck(deck, workdir=tmp_path, driver=driver)
    dumps = read_dumps(tmp_path / "post")
    steps = sorted(dumps)
    first = dumps[steps[0]]
    sim = Simulation(reference_scene(setup, first), skin=0.3 * R)
    out = {}
    for s in steps[1:]:
        sim.step(s - steps[0] - sim.step_count)
        out[s] = (
            sim.x.copy(),
            sim.sphere_velocities(),
            sim.charges(),
            sim.tracker.n_wall.copy(),
            sim.tracker.n_pair.copy(),
        )
    return dumps, out


@pytest.mark.parametrize("restitution", [1.0, 0.7])
def test_impact_experiment_agrees_to_round_off(restitution):
    params = ImpactParameters()
    a = impact_experiment(
        3e-4, 0.5, impacts=3, restitution=restitution, params=params, engine="reference"
    )
    b = impact_experiment(
        3e-4, 0.5, impacts=3, restitution=restitution, params=params, engine="liggghts"
    )
    for ra, rb in zip(a["impacts"], b["impacts"], strict=True):
        for key in ("charge", "max_overlap", "max_area"):
            assert ra[key] == pytest.approx(rb[key], rel=1e-12, abs=0)


def test_two_clumps_oblique_collision(tmp_path, driver):
    """Two 3-sphere clumps, off-centre, spinning up by friction; body 1 charged."""
    setup = oblique_clump_pair(R)
    dumps, ref = _both(setup, tmp_path, driver)
    last = max(ref)
    lig = dumps[last]
    q = ref[last][2]
    assert lig[:, 12].sum() >= 1  # they collided (pair collisions of atoms)
    assert np.abs(lig[:, 6:9] - dumps[min(dumps)][:, 6:9]).max() > 0.05  # velocities changed
    for step, (x, v, q, _nwall, npair) in ref.items():
        lig = dumps[step]
        print(
            f"step {step}: |dx|/r = {np.abs(x - lig[:, 3:6]).max() / R:.2e}, |dv| = "
            f"{np.abs(v - lig[:, 6:9]).max():.2e} m/s, "
            f"|dq| = {np.abs(q - lig[:, 10]).max():.2e} C"
        )
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.abs(v - lig[:, 6:9]).max() < 1e-7, step
        assert np.allclose(q, lig[:, 10], rtol=1e-7, atol=1e-7 * 1e-13), step
        assert np.array_equal(npair, lig[:, 12]), step
    assert q.sum() == pytest.approx(3e-13, rel=1e-12, abs=0)
    assert np.count_nonzero(q[3:]) >= 1  # charge moved to the second body


def test_clump_bouncing_on_a_charging_plane(tmp_path, driver):
    """A tilted 3-sphere clump falls on a charging plate, bounces and rocks (gravity,
    friction, e = 0.1): trajectory, wall collisions and charges agree."""
    half = 30 * R
    tris = np.array(
        [
            [[-half, -half, 0.0], [half, -half, 0.0], [half, half, 0.0]],
            [[-half, -half, 0.0], [half, half, 0.0], [-half, half, 0.0]],
        ]
    )
    q = (math.cos(0.3), 0.3 * math.sin(0.3), 0.9 * math.sin(0.3), 0.3 * math.sin(0.3))
    setup = Setup(
        spheres=SPHERES,
        mass=MASS,
        moments=MOMENTS,
        bodies=(Body((0.0, 0.0, 2.5 * R), (0.05, 0.0, -0.3), q),),
        youngs=(1e7, 1e8),
        restitution=0.1,
        friction=0.5,
        timestep=1e-7,
        steps=40000,
        dump_every=5000,
        gravity=True,
        wall_triangles=tris,
        k_s=0.002,
    )
    dumps, ref = _both(setup, tmp_path, driver)
    last = max(ref)
    assert dumps[last][:, 11].sum() >= 4  # several wall collisions, all three spheres
    assert np.all(dumps[last][:, 11] >= 1)
    for step, (x, _v, q_ref, nwall, _npair) in ref.items():
        lig = dumps[step]
        print(
            f"step {step}: |dx|/r = {np.abs(x - lig[:, 3:6]).max() / R:.2e}, |dq|/q = "
            f"{np.abs(q_ref - lig[:, 10]).max() / max(np.abs(lig[:, 10]).max(), 1e-300):.2e}"
        )
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.array_equal(nwall, lig[:, 11]), step
        assert np.allclose(q_ref, lig[:, 10], rtol=1e-9, atol=1e-9 * np.abs(lig[:, 10]).max())
