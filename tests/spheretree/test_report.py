"""Fit-report metrics against analytic values."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from tribodem.mesh.mass import mass_properties
from tribodem.spheretree import SphereTree, fit_report, sphere_union_volume


def lens_union(r1: float, r2: float, d: float) -> float:
    """Exact volume of the union of two spheres at centre distance d."""
    v = 4.0 / 3.0 * np.pi * (r1**3 + r2**3)
    if d >= r1 + r2:
        return v
    if d <= abs(r1 - r2):
        return 4.0 / 3.0 * np.pi * max(r1, r2) ** 3
    lens = (
        np.pi
        * (r1 + r2 - d) ** 2
        * (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r1 * r2 - 3 * r1 * r1)
        / (12 * d)
    )
    return v - lens


@pytest.mark.parametrize(
    ("r1", "r2", "d"), [(1.0, 1.0, 1.0), (1.0, 0.5, 1.2), (2.0, 0.7, 0.4), (1.0, 1.0, 2.5)]
)
def test_two_sphere_union_volume(r1, r2, d):
    exact = lens_union(r1, r2, d)
    est, lo, hi = sphere_union_volume(np.array([[0, 0, 0], [d, 0, 0]]), np.array([r1, r2]))
    assert lo <= exact <= hi  # rigorous tessellation bounds bracket the truth
    assert est == pytest.approx(exact, rel=1e-3, abs=0)


def _tree(mesh: trimesh.Trimesh, centers, radii) -> SphereTree:
    mp = mass_properties(mesh.vertices, mesh.faces)
    return SphereTree(
        np.atleast_2d(centers),
        np.atleast_1d(radii),
        mp.volume,
        mesh.area,
        mp.center_of_mass,
        mp.inertia,
        "test",
        0,
        0.0,
    )


def test_inscribed_ball_in_cube():
    a, r = 1.0, 0.8  # half-side, radius < a
    cube = trimesh.creation.box((2 * a, 2 * a, 2 * a))
    rep = fit_report(_tree(cube, [0, 0, 0], r), cube, mc_samples=50_000)
    v_ball, v_cube = 4 / 3 * np.pi * r**3, 8 * a**3
    assert rep.volume_error == pytest.approx(v_ball / v_cube - 1, abs=1e-3)
    assert rep.iou == pytest.approx(v_ball / v_cube, abs=1e-3)
    assert rep.iou_bounds[0] <= v_ball / v_cube <= rep.iou_bounds[1]
    assert abs(rep.volume_union_mc - v_ball) < 5 * rep.volume_union_mc_stderr
    assert rep.coverage == 0.0
    assert rep.max_out == 0.0
    assert rep.max_in == pytest.approx(a * np.sqrt(3) - r, rel=1e-6, abs=0)  # the corners
    # inertia: ball (2/5) V r² vs cube (2/3) a² V on the diagonal, unit density
    i_ball, i_cube = 0.4 * v_ball * r**2, 2 / 3 * a**2 * v_cube
    assert rep.inertia_error == pytest.approx(abs(i_ball - i_cube) / i_cube, rel=3e-3, abs=0)


def test_circumscribing_ball_of_cube():
    a = 1.0
    r = a * np.sqrt(3) * 1.05
    cube = trimesh.creation.box((2 * a, 2 * a, 2 * a))
    rep = fit_report(_tree(cube, [0, 0, 0], r), cube, samples=40_000, mc_samples=20_000)
    assert rep.coverage == 1.0 and rep.max_in == 0.0
    # the farthest point of the ball from the cube lies over a face centre: r − a
    assert rep.max_out == pytest.approx(r - a, rel=2e-3, abs=0)
    assert rep.iou == pytest.approx(8 * a**3 / (4 / 3 * np.pi * r**3), rel=1e-3, abs=0)


def test_report_is_unit_and_translation_invariant():
    box = trimesh.creation.box((2.0, 1.0, 0.6))
    rep1 = fit_report(_tree(box, [[-0.4, 0, 0], [0.4, 0, 0]], [0.45, 0.45]), box)
    small = box.copy().apply_scale(1e-4).apply_translation([3e-4, -1e-4, 2e-4])
    tree = _tree(small, [[-0.4e-4, 0, 0], [0.4e-4, 0, 0]], [0.45e-4, 0.45e-4])
    rep2 = fit_report(tree, small)
    assert rep2.iou == pytest.approx(rep1.iou, rel=1e-6, abs=0)
    assert rep2.volume_error == pytest.approx(rep1.volume_error, rel=1e-6, abs=1e-9)
    assert rep2.max_in == pytest.approx(rep1.max_in * 1e-4, rel=1e-6, abs=0)
    assert rep2.inertia_error == pytest.approx(rep1.inertia_error, rel=1e-6, abs=0)
