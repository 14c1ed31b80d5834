"""Scene building helpers: random insertion and pose recovery from primary spheres."""

from __future__ import annotations

import numpy as np
import pytest

from tribodem.refdem._vector import cross
from tribodem.refdem.case_scene import bodies_from_spheres, insert_bodies
from tribodem.refdem.rigid import quat_to_matrix


def test_pose_and_velocity_are_recovered_from_sphere_positions():
    rng = np.random.default_rng(3)
    offsets = rng.normal(size=(8, 3)) * 1e-4
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    rot = quat_to_matrix(q[None])[0]
    xcm, vcm, w = np.array([1e-3, 2e-3, -1e-3]), np.array([0.1, 0.0, 0.2]), np.array([30.0, -10, 5])
    rel = offsets @ rot.T
    x = xcm + rel
    v = vcm + cross(np.repeat(w[None], 8, axis=0), rel)
    xc, qc, vc, wc = bodies_from_spheres(offsets, x, v)
    assert np.allclose(xc, xcm, rtol=0, atol=1e-15)
    assert min(np.abs(qc - q).max(), np.abs(qc + q).max()) < 1e-12  # q and -q: same rotation
    assert np.allclose(vc, vcm, rtol=0, atol=1e-12)
    assert np.allclose(wc, w, rtol=1e-9)


def test_insertion_places_bodies_without_overlap_inside_the_cylinder():
    rng = np.random.default_rng(11)
    r = 1e-4
    shape = np.array([[-r, 0, 0, r], [r, 0, 0, r], [0, r, 0, 0.8 * r]])
    n = 60
    q = rng.normal(size=(n, 4))
    rots = quat_to_matrix(q / np.linalg.norm(q, axis=1)[:, None])
    radius, half = 1.5e-3, 1.0e-3
    pos = insert_bodies([shape] * n, rots, radius, half, rng)
    pts = np.concatenate([p + shape[:, :3] @ m.T for p, m in zip(pos, rots, strict=True)])
    rad = np.tile(shape[:, 3], n)
    body = np.repeat(np.arange(n), 3)
    assert np.all(np.hypot(pts[:, 1], pts[:, 2]) + rad <= radius)
    assert np.all(np.abs(pts[:, 0]) + rad <= half)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    other = body[:, None] != body[None, :]
    assert np.all(d[other] >= (rad[:, None] + rad[None, :])[other])
    assert pytest.approx(pos[:, 0].mean(), abs=0.3 * half) == 0.0


@pytest.mark.parametrize("factor", [0.0, 0.75])
def test_scene_from_case_reads_the_rolling_renewal_factor(factor):
    """``[charge] rolling_renewal`` reaches the reference charge model and its tracker."""
    from pathlib import Path

    from tribodem.case import load_case, resolve_case
    from tribodem.refdem import Simulation
    from tribodem.refdem.case_scene import scene_from_case

    root = Path(__file__).resolve().parents[2]
    sets = ["particles.shape=sphere", "particles.spheres=1", "particles.count=4"]
    sets.append(f"charge.rolling_renewal={factor}")
    res = resolve_case(load_case(root / "cases" / "quick.toml", sets), check=False)
    assert res.case.charge.rolling_renewal == factor
    scene = scene_from_case(res)
    assert scene.charge is not None and scene.charge.rolling_renewal == factor
    sim = Simulation(scene, charging=False)
    assert sim.tracker is not None and sim.tracker.renewal == factor
    assert sim.tracker.dt == scene.timestep
