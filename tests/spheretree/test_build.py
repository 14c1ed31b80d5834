"""build_sphere_tree: exact N, frames, invariance, failure cases (issue 3 item 7)."""

from __future__ import annotations

import manifold3d as m3d
import numpy as np
import pytest
import trimesh
from tests.spheretree.conftest import FAST, from_manifold

from tribodem.errors import SphereTreeError
from tribodem.mesh.mass import mass_properties
from tribodem.spheretree import build_sphere_tree, fit_report


def assert_sound(tree, n):
    assert tree.nspheres == n
    assert tree.centers.shape == (n, 3)
    assert np.all(np.isfinite(tree.centers)) and np.all(np.isfinite(tree.radii))
    assert np.all(tree.radii > 0)


@pytest.mark.parametrize("fit", ["cover", "volume"])
def test_ball_at_n1_is_the_ball(ball, fit):
    # the volume fit is as exact as its sampled volume: default sample count here
    tree = build_sphere_tree(ball, 1, fit=fit, seeds=600)
    assert_sound(tree, 1)
    r_mesh = 1e-3  # circumradius; the tessellation's inradius is 0.9963 mm
    # the volume fit sees the ball through ~12k jittered samples: centre noise ≲ 0.5 %
    assert np.linalg.norm(tree.centers[0]) < (2e-3 if fit == "cover" else 5e-3) * r_mesh
    if fit == "cover":  # covers every seed: at least the circumradius
        assert r_mesh * 0.999 <= tree.radii[0] <= r_mesh * 1.03
    else:  # the ball of the tessellation's volume
        v = mass_properties(ball.vertices, ball.faces).volume
        assert tree.radii[0] == pytest.approx(np.cbrt(3 * v / (4 * np.pi)), rel=3e-3, abs=0)


def test_exact_n_and_body_frame(ellipsoid):
    shifted = ellipsoid.copy().apply_translation([1e-3, -2e-3, 5e-4])
    for n in (2, 5, 8):
        tree = build_sphere_tree(shifted, n, **FAST)
        assert_sound(tree, n)
        assert np.allclose(tree.center_of_mass, [1e-3, -2e-3, 5e-4], atol=1e-12)
        # spheres live around the centre of mass, not the input origin
        assert np.all(np.abs(tree.centers) < 2.5e-4)


def test_units_do_not_matter(ellipsoid):
    # the fit runs in units of D_v: a power-of-two rescaling is exact in floating
    # point, so the spheres must scale exactly; metres → millimetres (×1000) only
    # to round-off, which the optimiser may amplify, so compare the fit metrics
    a = build_sphere_tree(ellipsoid, 4, rng=3, **FAST)
    b = build_sphere_tree(ellipsoid.copy().apply_scale(1024.0), 4, rng=3, **FAST)
    assert np.allclose(b.spheres, a.spheres * 1024.0, rtol=1e-9, atol=1e-12)
    mm = ellipsoid.copy().apply_scale(1e3)
    c = build_sphere_tree(mm, 4, rng=3, **FAST)
    ra, rc = fit_report(a, ellipsoid, mc_samples=2000), fit_report(c, mm, mc_samples=2000)
    assert rc.iou == pytest.approx(ra.iou, abs=2e-3)
    assert rc.volume_error == pytest.approx(ra.volume_error, abs=2e-3)


def test_volume_fit_quality_on_ellipsoid(ellipsoid):
    tree = build_sphere_tree(ellipsoid, 8)
    rep = fit_report(tree, ellipsoid, mc_samples=20_000)
    assert abs(rep.volume_error) <= 0.01
    assert rep.iou >= 0.90
    assert rep.inertia_error <= 0.03


def test_cover_fit_covers(ellipsoid):
    tree = build_sphere_tree(ellipsoid, 8, fit="cover", **FAST)
    rep = fit_report(tree, ellipsoid, mc_samples=20_000)
    assert rep.coverage >= 0.97
    assert rep.volume_error > 0.05  # conservative: encloses, volume high


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"n": 0}, "-n"),
        ({"n": 65}, "-n"),
        ({"n": 2.5}, "-n"),
        ({"n": 4, "fit": "best"}, "--fit"),
        ({"n": 4, "seeds": 10}, "--seeds"),
    ],
)
def test_bad_requests_raise(ellipsoid, kwargs, field):
    n = kwargs.pop("n")
    with pytest.raises(SphereTreeError, match=field):
        build_sphere_tree(ellipsoid, n, **kwargs)


def test_open_mesh_raises(ellipsoid):
    open_mesh = trimesh.Trimesh(ellipsoid.vertices, ellipsoid.faces[:-3], process=False)
    with pytest.raises(SphereTreeError, match="closed"):
        build_sphere_tree(open_mesh, 4, **FAST)


def _case(name):
    if name == "thin plate":
        return trimesh.creation.box((4e-4, 4e-4, 2e-5))
    if name == "needle":
        return from_manifold(m3d.Manifold.cylinder(8e-4, 2e-5, 2e-5, 24))  # aspect ratio 20
    if name == "tetrahedron (4 faces)":
        v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float) * 3e-4
        return trimesh.Trimesh(v, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    if name == "box with duplicate vertices":
        box = trimesh.creation.box((3e-4, 2e-4, 1e-4))
        # every corner stored once per triangle: exact duplicate seeds, coplanar faces
        return trimesh.Trimesh(
            box.triangles.reshape(-1, 3),
            np.arange(3 * len(box.faces)).reshape(-1, 3),
            process=False,
        )
    if name == "many faces":
        return from_manifold(m3d.Manifold.sphere(2e-4, 140).scale([1.0, 0.6, 0.6]))
    raise KeyError(name)


@pytest.mark.parametrize(
    "name",
    ["thin plate", "needle", "tetrahedron (4 faces)", "box with duplicate vertices", "many faces"],
)
@pytest.mark.parametrize("n", [1, 8])
def test_hard_shapes_give_sound_result_and_honest_report(name, n):
    mesh = _case(name)
    if name == "box with duplicate vertices":
        mesh.merge_vertices()  # what load_mesh does; the seeds still duplicate
    tree = build_sphere_tree(mesh, n, **FAST)
    assert_sound(tree, n)
    rep = fit_report(tree, mesh, samples=5000, mc_samples=20_000)
    for value in (
        rep.volume_error,
        rep.iou,
        rep.coverage,
        rep.max_out,
        rep.max_in,
        rep.inertia_error,
    ):
        assert np.isfinite(value)
    assert 0.0 < rep.iou <= 1.0
    mc_tol = 6 * rep.volume_union_mc_stderr + 1e-3 * rep.volume_union
    assert abs(rep.volume_union_mc - rep.volume_union) < mc_tol


def test_dumbbell(dumbbell):
    tree = build_sphere_tree(dumbbell, 2, **FAST)
    assert_sound(tree, 2)
    # one sphere per bulb: centres near x = ±0.15 mm
    assert np.allclose(np.sort(tree.centers[:, 0]), [-1.5e-4, 1.5e-4], atol=2e-5)
    rep = fit_report(tree, dumbbell, mc_samples=20_000)
    assert rep.iou > 0.9


def test_more_spheres_than_the_medial_axis_supports(ball):
    # a ball's medial axis is one point: N = 64 still gives 64 sound spheres
    tree = build_sphere_tree(ball, 64, **FAST)
    assert_sound(tree, 64)
    rep = fit_report(tree, ball, samples=5000, mc_samples=20_000)
    assert rep.iou > 0.97 and abs(rep.volume_error) < 0.01
    cover = build_sphere_tree(ball, 64, fit="cover", **FAST)
    assert_sound(cover, 64)  # inner medial spheres fill up the count
    assert cover.radii.max() == pytest.approx(1e-3, rel=2e-3, abs=0)  # the covering one
