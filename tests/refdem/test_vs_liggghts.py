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
from liggghts_scenes import Body, clump3, oblique_clump_pair, on_a_wall, plate, run_both

from tribodem.impact import ImpactParameters, impact_experiment

pytestmark = pytest.mark.liggghts

R = 1e-4  # largest primary-sphere radius [m]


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
    both = run_both(oblique_clump_pair(R), tmp_path, driver)
    dumps, ref = both.dumps, both.ref
    last = max(ref)
    lig = dumps[last]
    q = ref[last].q
    assert lig[:, 12].sum() >= 1  # they collided (pair collisions of atoms)
    assert np.abs(lig[:, 6:9] - dumps[min(dumps)][:, 6:9]).max() > 0.05  # velocities changed
    for step, r in ref.items():
        lig = dumps[step]
        x, v, q, npair = r.x, r.v, r.q, r.n_pair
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
    q = (math.cos(0.3), 0.3 * math.sin(0.3), 0.9 * math.sin(0.3), 0.3 * math.sin(0.3))
    start = Body((0.0, 0.0, 2.5 * R), (0.05, 0.0, -0.3), q)
    setup = on_a_wall(clump3(R), start, plate(30 * R), 40000, restitution=0.1, rolling_renewal=0.0)
    both = run_both(setup, tmp_path, driver)
    dumps, ref = both.dumps, both.ref
    last = max(ref)
    assert dumps[last][:, 11].sum() >= 4  # several wall collisions, all three spheres
    assert np.all(dumps[last][:, 11] >= 1)
    for step, r in ref.items():
        lig = dumps[step]
        x, q_ref, nwall = r.x, r.q, r.n_wall
        print(
            f"step {step}: |dx|/r = {np.abs(x - lig[:, 3:6]).max() / R:.2e}, |dq|/q = "
            f"{np.abs(q_ref - lig[:, 10]).max() / max(np.abs(lig[:, 10]).max(), 1e-300):.2e}"
        )
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.array_equal(nwall, lig[:, 11]), step
        assert np.allclose(q_ref, lig[:, 10], rtol=1e-9, atol=1e-9 * np.abs(lig[:, 10]).max())
